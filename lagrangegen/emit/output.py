"""Writing generated files: all or nothing. Each file is written to a temporary beside its target
and renamed over it; if any step fails, the files already replaced get their old contents back,
so an error never leaves a half-written file nor half of a multi-file output."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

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


def write_files(targets: dict[Path, str], protected: Path) -> None:
    protected = protected.resolve()
    for path in targets:
        if path.resolve() == protected:
            raise SpecError(None, f"refusing to write {path}: it is the description being read")
        if path.is_dir():
            raise SpecError(None, f"cannot write {path}: it is a folder")
    staged: list[tuple[str, Path]] = []  # (temporary, target)
    replaced: list[tuple[Path, str | None]] = []  # (target, backup of its old contents or None)
    try:
        for path, text in targets.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            staged.append((temporary, path))
            os.chmod(temporary, 0o666 & ~_umask())  # as an ordinary new file, not mkstemp's 0600
            with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
                stream.write(text)
        for temporary, path in staged:
            backup = None
            if path.exists():
                backup = temporary + ".old"
                os.link(path, backup)  # the old contents stay reachable until all renames are done
            replaced.append((path, backup))
            os.replace(temporary, path)
    except OSError as exc:
        for path, backup in reversed(replaced):
            if backup is not None:
                os.replace(backup, path)
            elif path.exists():
                path.unlink()
        raise SpecError(None, f"cannot write the output: {exc}") from None
    finally:
        for temporary, _ in staged:
            for leftover in (temporary, temporary + ".old"):
                if os.path.exists(leftover):
                    os.unlink(leftover)
