"""Writing generated files: all or nothing, and only ever over regular files.

A regular file (or a new one) is written to a temporary beside it and renamed over it; if any
step fails, or the run is interrupted (Ctrl-C included), the files already replaced get their old
contents back, so an error never leaves a half-written file nor half of a multi-file output.

A symbolic link is followed: the file it points to is written (replaced as above), the link
stays. What is not a regular file is never replaced: a character device (`/dev/null`, a
terminal) or a FIFO with a reader is written through, after every regular file is in place;
anything else (a block device, a socket, a FIFO nobody reads) is refused. Nor is a file the run
read (the description, a URDF it names) ever an output, nor one file two of them.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path
from typing import Iterable

from lagrangegen.errors import SpecError


def destinations(given: str, files: dict[str, str]) -> dict[Path, str]:
    """Where each generated file goes: into `given` as a folder, or to `given` as a file when
    there is one file and `given` is not an existing folder nor written with a trailing slash."""
    output = Path(given)
    as_folder = output.is_dir() or given.endswith(("/", os.sep)) or len(files) > 1
    if as_folder:
        return {output / name: text for name, text in files.items()}
    (text,) = files.values()
    return {output: text}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _kind(path: Path) -> str:
    """'new', 'regular', 'folder', 'stream' (written through) or 'refused: why' for the file at
    `path`, links followed."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:  # nothing there, or a dangling link: the file it names is made
        return "new"
    except OSError as exc:  # a file where a folder should be, a loop of links, no permission
        return f"refused: {exc.strerror.lower()}"
    if stat.S_ISREG(mode):
        return "regular"
    if stat.S_ISDIR(mode):
        return "folder"
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return "stream"
    what = "a block device" if stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "something else"
    return f"refused: it is {what}, not a regular file"


def _open_stream(path: Path) -> int:
    """A write descriptor on a character device or FIFO; a FIFO without a reader is refused
    (opening it would block until one comes)."""
    try:
        descriptor = os.open(path, os.O_WRONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise SpecError(None, f"cannot write {path}: {exc.strerror}"
                              + (" (a FIFO nobody reads)" if exc.errno == 6 else "")) from None
    os.set_blocking(descriptor, True)
    return descriptor


def _bytes(contents: str | bytes) -> bytes:
    return contents if isinstance(contents, bytes) else contents.encode("utf-8")


def write_files(targets: dict[Path, str | bytes], protected: Iterable[str | Path]) -> None:
    """Write every target (text, or bytes: a picture) or none; `protected`: the files the run
    read, which no output may replace."""
    inputs = {Path(p).resolve() for p in protected}
    regular: dict[Path, str | bytes] = {}  # the real path (links followed) -> contents
    streams: list[tuple[Path, str | bytes]] = []
    for path, text in targets.items():
        real = path.resolve()
        if real in inputs:
            raise SpecError(None, f"refusing to write {path}: it is a file this run reads")
        if real in regular or any(real == p.resolve() for p, _ in streams):
            raise SpecError(None, f"refusing to write {path} twice: two outputs name the same file")
        kind = _kind(path)
        if kind == "folder":
            raise SpecError(None, f"cannot write {path}: it is a folder")
        if kind.startswith("refused"):
            raise SpecError(None, f"cannot write {path}: {kind.split(': ', 1)[1]}")
        if kind == "stream":
            streams.append((path, text))
        else:
            regular[real] = text
    descriptors = [(_open_stream(path), path, text) for path, text in streams]  # before any file changes
    staged: list[tuple[str, Path]] = []  # (temporary, target)
    replaced: list[tuple[Path, str | None]] = []  # (target, backup of its old contents or None)
    try:
        for path, text in regular.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            # a short name of its own: the target's name may be as long as the file system allows
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".lagrangegen-", suffix=".tmp")
            staged.append((temporary, path))
            os.chmod(temporary, 0o666 & ~_umask())  # as an ordinary new file, not mkstemp's 0600
            with os.fdopen(handle, "wb") as stream:
                stream.write(_bytes(text))
        for temporary, path in staged:
            backup = None
            if path.exists():
                backup = temporary + ".old"
                os.link(path, backup)  # the old contents stay reachable until all renames are done
            replaced.append((path, backup))
            os.replace(temporary, path)
        for descriptor, path, text in descriptors:
            data = _bytes(text)
            while data:
                data = data[os.write(descriptor, data):]
    except BaseException as exc:  # an error or an interrupt: every replaced file gets its old contents back
        for path, backup in reversed(replaced):
            if backup is not None:
                os.replace(backup, path)
            elif path.exists():
                path.unlink()
        if isinstance(exc, OSError):
            raise SpecError(None, f"cannot write the output: {exc.strerror or exc}") from None
        raise
    finally:
        for descriptor, _, _ in descriptors:
            os.close(descriptor)
        for temporary, _ in staged:
            for leftover in (temporary, temporary + ".old"):
                if os.path.exists(leftover):
                    os.unlink(leftover)
