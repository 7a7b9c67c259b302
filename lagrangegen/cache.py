"""Finished outputs kept in the user's cache folder, so that the same command on the same
description answers at once (a new process spends most of a small derivation importing sympy).

An entry's key is the hash of everything the output depends on: the command and its options,
the description's bytes (the very bytes that are parsed: the file is read once) and where it is
(its path as given, made absolute, and with links resolved: a description names its URDF relative
to itself), the versions of lagrangegen, Python and the algebra engines, and lagrangegen's own
files (its code and templates). Every other file the description reads (a URDF it names) is
recorded in the entry as it was read: its path as named, the path that named it resolved to and
the sha256 of the bytes parsed; a hit requires all three to hold again.

An entry is trusted for no more than it is: the folder must be the user's own and writable by no
one else (as ssh treats ~/.ssh), otherwise the cache is not used and a note says why. Entries are
signed with HMAC-SHA256 under a secret key that only the user can read (`key` in the folder, made
on first use): an entry anyone else wrote or edited is a miss. A hit's file names must be the ones
the command itself would write (`NAME.txt`, `NAME.h` + `NAME.c`, ...): an entry can never direct
a write outside --output. Only regular files are opened (never a FIFO, a device or a link at an
entry's name), and at most MAX_ENTRY_BYTES of them.

The folder: $LAGRANGEGEN_CACHE_DIR, else $XDG_CACHE_HOME/lagrangegen, else ~/.cache/lagrangegen
(%LOCALAPPDATA%\\lagrangegen on Windows). Nothing here imports sympy, numpy or Jinja.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import re
import secrets
import stat
import sys
import tempfile
from pathlib import Path
from typing import Callable

FORMAT = "lagrangegen-cache 2"
MAX_ENTRY_BYTES = 1 << 29  # the TIAGo dual's C is 30 MB; a larger "entry" is not ours
KEY_FILE = "key"
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_noted: set[str] = set()  # the reasons already said in this process


def folder() -> Path:
    if os.environ.get("LAGRANGEGEN_CACHE_DIR"):
        return Path(os.environ["LAGRANGEGEN_CACHE_DIR"])
    if sys.platform == "win32" and os.environ.get("LOCALAPPDATA"):
        return Path(os.environ["LOCALAPPDATA"]) / "lagrangegen"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "lagrangegen"


def _note(reason: str) -> None:
    """Say once why the cache is not used (on standard error: the output stays the same)."""
    if reason not in _noted:
        _noted.add(reason)
        sys.stderr.write(f"note: the cache is not used: {reason}\n")


def _untrusted(status: os.stat_result, what: str, others: int = 0o022, open_to: str = "writable by others",
               fix: str = "chmod go-w") -> str | None:
    """Why a folder or file with this status is not the user's own, or has any of the mode bits
    `others` (by default: writable by others), or None."""
    if not hasattr(os, "geteuid"):  # Windows: a user's profile folder is private by its ACLs
        return None
    if status.st_uid != os.geteuid():
        return f"{what} belongs to another user (uid {status.st_uid})"
    if status.st_mode & others:
        return f"{what} is {open_to} (mode {stat.S_IMODE(status.st_mode):04o}; {fix} fixes it)"
    return None


def _safe_ancestors(where: Path) -> str | None:
    """Why a folder above the cache lets someone else replace it, or None: each must belong to
    the user or to root, and be writable by no one else unless sticky (/tmp)."""
    if not hasattr(os, "geteuid"):
        return None
    for parent in where.resolve().parents:
        try:
            status = os.stat(parent)
        except OSError:
            return f"{parent} cannot be read"
        if status.st_uid not in (0, os.geteuid()):
            return f"{parent}, a folder above it, belongs to another user (uid {status.st_uid})"
        if status.st_mode & 0o022 and not status.st_mode & stat.S_ISVTX:
            return f"{parent}, a folder above it, is writable by others"
    return None


def _trusted_folder(create: bool) -> Path | None:
    """The cache folder where it is the user's own (made, private, where `create` and missing);
    None, with a note where it exists but others could write to it."""
    where = folder()
    try:
        status = os.stat(where)
    except FileNotFoundError:
        if not create:
            return None
        try:
            where.mkdir(parents=True, mode=0o700)
            status = os.stat(where)
        except OSError:
            return None  # a cache that cannot be written is no error
    except OSError:
        return None
    if not stat.S_ISDIR(status.st_mode):
        return None
    reason = _untrusted(status, f"the folder {where}") or _safe_ancestors(where)
    if reason:
        _note(reason)
        return None
    return where


def _secret(where: Path, create: bool) -> bytes | None:
    """The user's signing key in the folder (32 random bytes, mode 0600), made where `create`."""
    path = where / KEY_FILE
    if create and not os.path.lexists(path):
        try:
            handle = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
            with os.fdopen(handle, "wb") as file:
                file.write(secrets.token_bytes(32))
        except FileExistsError:
            pass  # another run made it just now
        except OSError:
            return None
    content = _regular_file(path, 64)
    if content is None:
        return None
    data, status = content
    reason = _untrusted(status, f"its key {path}", others=0o077, open_to="readable or writable by others",
                        fix="chmod 600")
    if reason:
        _note(reason)
        return None
    return data if len(data) == 32 else None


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


def key(command: list[str], source: str | Path, content: bytes) -> str:
    """The entry's key for `command` (its name and options) on the description `source` whose
    bytes, as read for parsing, are `content`."""
    digest = hashlib.sha256()
    where = [str(source), os.path.abspath(source), os.path.realpath(source)]
    for part in [FORMAT, *_versions(), _own_files(), *command, *where]:
        digest.update(part.encode("utf-8", "surrogateescape") + b"\0")
    digest.update(content)
    return digest.hexdigest()


def _regular_file(path: str | Path, limit: int) -> tuple[bytes, os.stat_result] | None:
    """The bytes and status of a regular file of at most `limit` bytes, not a link; None for
    anything else (a FIFO or a device is never read: opening does not wait for a writer, and
    nothing is read from it)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        descriptor = os.open(path, flags)
    except (OSError, ValueError):
        return None
    try:
        status = os.fstat(descriptor)
        if not stat.S_ISREG(status.st_mode) or status.st_size > limit:
            return None
        with os.fdopen(os.dup(descriptor), "rb") as file:
            data = file.read(limit + 1)
        return (data, status) if len(data) <= limit else None
    except (OSError, MemoryError):
        return None
    finally:
        os.close(descriptor)


def _read_again(record) -> bool:
    """Whether a file the description read is still what it was: the name it was read by
    resolves to the same file, whose bytes have the same hash."""
    if not (isinstance(record, list) and len(record) == 3 and all(isinstance(r, str) for r in record)):
        return False
    named, resolved, digest = record
    if os.path.realpath(named) != resolved:
        return False
    content = _regular_file(resolved, MAX_ENTRY_BYTES)
    return content is not None and hashlib.sha256(content[0]).hexdigest() == digest


def _signed(secret: bytes, payload: bytes) -> bytes:
    return f"{FORMAT} {hmac.new(secret, payload, hashlib.sha256).hexdigest()}\n".encode()


def load(entry_key: str | None, valid: Callable[[dict], bool]) -> dict | None:
    """The stored result, or None: missing, unsigned, corrupt, of a shape `valid` refuses, or a
    file it read has changed."""
    if entry_key is None:
        return None
    where = _trusted_folder(create=False)
    secret = _secret(where, create=False) if where is not None else None
    if secret is None:
        return None
    content = _regular_file(where / entry_key, MAX_ENTRY_BYTES)
    if content is None:
        return None
    data, status = content
    if _untrusted(status, "an entry"):
        return None
    header, _, payload = data.partition(b"\n")
    if not hmac.compare_digest(header + b"\n", _signed(secret, payload)):
        return None
    try:
        entry = json.loads(payload)
    except (ValueError, RecursionError, MemoryError):
        return None
    if not isinstance(entry, dict) or not isinstance(entry.get("reads"), list) or not valid(entry):
        return None
    if not all(_read_again(record) for record in entry["reads"]):
        return None
    return entry


def outputs_named(suffixes: tuple[str, ...], folder: bool = False) -> Callable[[dict], bool]:
    """A check of an entry's files: exactly one `NAME<suffix>` per suffix, NAME an identifier
    (the names `derive` writes), each with text; `folder`: one or more files of the one suffix,
    each an identifier's (Octave's function files)."""

    def valid(entry: dict) -> bool:
        files = entry.get("files")
        if folder and isinstance(files, dict) and files:
            (suffix,) = suffixes
            return all(isinstance(name, str) and name.endswith(suffix) and isinstance(text, str)
                       and _IDENTIFIER.fullmatch(name[: -len(suffix)]) is not None for name, text in files.items())
        if not isinstance(files, dict) or len(files) != len(suffixes):
            return False
        stems = set()
        for suffix in suffixes:
            found = [name for name in files if isinstance(name, str) and name.endswith(suffix)]
            if len(found) != 1 or not isinstance(files[found[0]], str):
                return False
            stems.add(found[0][: -len(suffix)])
        return len(stems) == 1 and _IDENTIFIER.fullmatch(stems.pop()) is not None

    return valid


def store(entry_key: str | None, result: dict, reads=()) -> None:
    """Keep `result` (JSON: the outputs by name, ...) under the key; `reads`: the other files it
    depends on, as read (spec.source.FileRead). A cache that cannot be written is no error: the
    next run derives again."""
    if entry_key is None:
        return
    where = _trusted_folder(create=True)
    secret = _secret(where, create=True) if where is not None else None
    if secret is None:
        return
    entry = dict(result, reads=[[r.path, r.resolved, r.digest] for r in reads])
    payload = json.dumps(entry, sort_keys=True).encode()
    data = _signed(secret, payload) + payload
    try:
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
