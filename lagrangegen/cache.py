"""Finished outputs kept in the user's cache folder, so that the same command on the same
description answers at once (a new process spends most of a small derivation importing sympy).

An entry's key is the hash of everything the output depends on: the command and its options,
the description's bytes and the path it was given by, the versions of lagrangegen, Python and
the algebra engines, and lagrangegen's own files (its code and templates). A file the description reads (a URDF it names) is recorded in the
entry with its hash, and checked on every hit. Entries are written to a temporary file and
renamed into place (concurrent runs never see half an entry), and carry the hash of their
content: a truncated or altered entry is a miss, and is written anew.

The folder: $LAGRANGEGEN_CACHE_DIR, else $XDG_CACHE_HOME/lagrangegen, else ~/.cache/lagrangegen
(%LOCALAPPDATA%\\lagrangegen on Windows). Nothing here imports sympy, numpy or Jinja.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import sys
import tempfile
from pathlib import Path

FORMAT = "lagrangegen-cache 1"
MAX_BYTES = 1 << 24  # of a description (or a file it reads) whose results are cached


def folder() -> Path:
    if os.environ.get("LAGRANGEGEN_CACHE_DIR"):
        return Path(os.environ["LAGRANGEGEN_CACHE_DIR"])
    if sys.platform == "win32" and os.environ.get("LOCALAPPDATA"):
        return Path(os.environ["LOCALAPPDATA"]) / "lagrangegen"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "lagrangegen"


def _versions() -> list[str]:
    """Of everything that shapes an output. Read from the packages' metadata, not by importing them."""
    from importlib import metadata

    from lagrangegen import __version__

    found = [f"lagrangegen {__version__}", f"python {sys.version}", f"engine {os.environ.get('LAGRANGEGEN_ENGINE', '')}"]
    for package in ("sympy", "symengine", "numpy", "jinja2"):
        try:
            found.append(f"{package} {metadata.version(package)}")
        except metadata.PackageNotFoundError:
            found.append(f"{package} none")
    return found


def _own_files() -> str:
    """A hash of lagrangegen's own code and templates: an installation changed in place (an
    editable one) without a new version is a new cache."""
    from lagrangegen.emit.templating import template_folder

    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for folder in (package, template_folder()):
        for path in sorted(folder.rglob("*")):
            if path.suffix in (".py", ".j2", ".txt") and path.is_file():
                digest.update(path.relative_to(folder).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def key(command: list[str], source: str | Path) -> str | None:
    """The entry's key for `command` (its name and options) on the description `source`; None
    where the description cannot be read (the command then says why)."""
    content = _regular_file(source)
    if content is None:
        return None
    digest = hashlib.sha256()
    for part in [FORMAT, *_versions(), _own_files(), *command, str(source)]:
        digest.update(part.encode("utf-8", "surrogateescape") + b"\0")
    digest.update(content)
    return digest.hexdigest()


def _regular_file(path: str | Path) -> bytes | None:
    """The bytes of a regular file of at most MAX_BYTES; None for anything else (a FIFO or a
    device is never read here: that is the description reader's, with its limits)."""
    try:
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except (OSError, ValueError):
        return None
    try:
        status = os.fstat(descriptor)
        if not stat.S_ISREG(status.st_mode) or status.st_size > MAX_BYTES:
            return None
        with os.fdopen(os.dup(descriptor), "rb") as file:
            return file.read(MAX_BYTES + 1)
    except OSError:
        return None
    finally:
        os.close(descriptor)


def _hash_of(path: str) -> str | None:
    content = _regular_file(path)
    return None if content is None else hashlib.sha256(content).hexdigest()


def load(entry_key: str | None) -> dict | None:
    """The stored result, or None: missing, unreadable, corrupt, or a file it read has changed."""
    if entry_key is None:
        return None
    try:
        data = (folder() / entry_key).read_bytes()
        header, _, payload = data.partition(b"\n")
        if header != f"{FORMAT} {hashlib.sha256(payload).hexdigest()}".encode():
            return None
        entry = json.loads(payload)
    except (OSError, ValueError):
        return None
    if not isinstance(entry, dict) or not isinstance(entry.get("files"), dict):
        return None
    if any(_hash_of(path) != digest for path, digest in entry.get("reads", [])):
        return None
    return entry


def store(entry_key: str | None, result: dict, reads: tuple[str, ...] = ()) -> None:
    """Keep `result` (JSON: the outputs by name, ...) under the key; `reads`: the other files it
    depends on. A cache that cannot be written is no error: the next run derives again."""
    if entry_key is None:
        return
    entry = dict(result, reads=[(str(Path(p).resolve()), _hash_of(p)) for p in reads])
    payload = json.dumps(entry, sort_keys=True).encode()
    data = f"{FORMAT} {hashlib.sha256(payload).hexdigest()}\n".encode() + payload
    try:
        where = folder()
        where.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=where, prefix=".part-")
        try:
            with os.fdopen(handle, "wb") as file:
                file.write(data)
            os.replace(temporary, where / entry_key)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError:
        pass
