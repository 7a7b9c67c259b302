"""Reading a description file into YAML nodes that know where they are.

PyYAML is used only to *compose* the document (scalars, sequences, mappings with their marks);
nothing is ever constructed from a tag, so no `!!python/...` object can come to life. Every
scalar keeps its source text, which the expression parser reads itself.
"""

from __future__ import annotations

import hashlib
import os
import re
import select
import stat
from dataclasses import dataclass
from pathlib import Path

import yaml

from lagrangegen.errors import Location, SpecError

MAX_FILE_BYTES = 1 << 20  # a description is a few kilobytes; a megabyte is hostile
MAX_NODES = 100_000  # visits, aliases counted each time: stops "billion laughs" documents
STREAM_IDLE_SECONDS = 10.0  # a pipe or FIFO that sends nothing for this long is given up on

_STANDARD_TAGS = {
    "tag:yaml.org,2002:" + name
    for name in ("str", "int", "float", "bool", "null", "map", "seq")
}


def location(path: str, node: yaml.Node) -> Location:
    mark = node.start_mark
    return Location(path, mark.line + 1, mark.column + 1)


@dataclass(frozen=True)
class FileRead:
    """A file as a description read it: what the cache checks before it answers for it again."""

    path: str  # as it was named, made absolute (links not followed)
    resolved: str  # the file that name led to
    digest: str  # sha256 of the bytes that were parsed


def read_file(path: Path, shown: str) -> tuple[bytes, FileRead]:
    """A file's bytes (read_bounded) with the record of what was read."""
    data = read_bounded(path, shown)
    return data, FileRead(os.path.abspath(path), os.path.realpath(path), hashlib.sha256(data).hexdigest())


def compose_file(path: Path, data: bytes | None = None) -> tuple[yaml.Node, str]:
    """The root node of the one YAML document in `path` (whose bytes are `data` where the caller
    has read them already), checked for size, tags and aliases, and the sha256 of the file's
    bytes (which names the description in generated files)."""
    shown = str(path)
    if data is None:
        data = read_bounded(path, shown)
    elif len(data) > MAX_FILE_BYTES:
        raise SpecError(Location(shown, 1, 1), f"file is {len(data)} bytes; the limit is {MAX_FILE_BYTES}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(Location(shown, 1, 1), f"file is not UTF-8 text ({exc.reason})") from None
    return compose_text(text, shown), hashlib.sha256(data).hexdigest()


def read_bounded(path: Path, shown: str) -> bytes:
    """The bytes of a file, a pipe or a FIFO, at most MAX_FILE_BYTES of them: a stream that
    sends more (/dev/zero, an endless pipe) or nothing for STREAM_IDLE_SECONDS (a FIFO nobody
    writes to) is an error, not a hang."""
    too_large = lambda size: SpecError(Location(shown, 1, 1), f"file is {size} bytes; the limit is {MAX_FILE_BYTES}")
    try:
        # non-blocking: opening a FIFO must not wait for a writer
        descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise SpecError(None, f"{shown}: cannot read the description: {exc.strerror}") from None
    try:
        status = os.fstat(descriptor)
        mode = status.st_mode
        if stat.S_ISDIR(mode):
            raise SpecError(None, f"{shown}: cannot read the description: it is a folder")
        if stat.S_ISREG(mode) and status.st_size > MAX_FILE_BYTES:
            raise too_large(status.st_size)
        chunks, size = [], 0
        poller = select.poll()
        poller.register(descriptor, select.POLLIN)
        while True:
            if not stat.S_ISREG(mode) and not poller.poll(STREAM_IDLE_SECONDS * 1000):
                raise SpecError(None, f"{shown}: nothing to read for {STREAM_IDLE_SECONDS:g} s "
                                      "(a FIFO or pipe that nobody writes to?)")
            try:
                chunk = os.read(descriptor, 1 << 16)
            except BlockingIOError:
                continue
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > MAX_FILE_BYTES:
                raise too_large(f"more than {size}" if not stat.S_ISREG(mode) else size)
        return b"".join(chunks)
    except OSError as exc:
        raise SpecError(None, f"{shown}: cannot read the description: {exc.strerror}") from None
    finally:
        os.close(descriptor)


def compose_text(text: str, shown: str) -> yaml.Node:
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        where, problem = _yaml_problem(exc, text, shown)
        raise SpecError(where, f"YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise SpecError(Location(shown, 1, 1), f"YAML error: {exc}") from None
    if root is None:
        raise SpecError(Location(shown, 1, 1), "the description is empty")
    _check_nodes(root, shown)
    return root


def _yaml_problem(exc: yaml.MarkedYAMLError, text: str, shown: str) -> tuple[Location, str]:
    """Where a YAML syntax error is and what it is in plain words: PyYAML's own words for the
    common mistakes of indentation and brackets name a symptom, often a line after the cause."""
    mark = exc.problem_mark or exc.context_mark
    if mark is None:
        return Location(shown, 1, 1), exc.problem or exc.context or "invalid YAML"
    lines = text.splitlines()
    line = lines[mark.line] if mark.line < len(lines) else ""
    start = Location(shown, mark.line + 1, len(line) - len(line.lstrip(" ")) + 1)  # the line's first character
    problem = exc.problem or exc.context or "invalid YAML"
    opened = exc.context_mark.line + 1 if exc.context_mark is not None else None
    if problem == "mapping values are not allowed here":
        return start, ("this line is indented deeper than the key above it, which has a value already (or a value "
                       "holds ': ' and needs quotes): indent it as the key it belongs with")
    if problem.startswith("expected <block end>"):
        return start, ("this line's indentation matches no key above it: indent it exactly as the key it belongs "
                       "with (YAML counts the spaces)")
    if problem.startswith("expected ',' or '}'") or problem.startswith("expected ',' or ']'"):
        bracket = "{" if "}" in problem else "["
        return start, (f"a '{bracket}' opened on line {opened} is not closed before this line: a closing "
                       f"'{'}' if bracket == '{' else ']'}' or a ',' is missing, likely at the end of the line before")
    if "'\\t'" in problem:  # (PyYAML writes the tab as an escape)
        return start, "a tab in the indentation: YAML indents with spaces only"
    return Location(shown, mark.line + 1, mark.column + 1), problem


_SURROGATES = re.compile("[\ud800-\udfff]")


def _check_nodes(root: yaml.Node, shown: str) -> None:
    """Reject non-standard tags and duplicate keys; bound the work an alias-heavy file causes."""
    visits = 0
    stack = [root]
    while stack:
        node = stack.pop()
        visits += 1
        if visits > MAX_NODES:
            raise SpecError(location(shown, node),
                            f"the document expands to more than {MAX_NODES} nodes (too many aliases?)")
        if node.tag not in _STANDARD_TAGS:
            raise SpecError(location(shown, node), f"YAML tag {node.tag!r} is not allowed")
        if isinstance(node, yaml.ScalarNode) and _SURROGATES.search(node.value):
            raise SpecError(location(shown, node), "a lone surrogate (an escape such as \\ud800) is not a character; "
                                                   "write the character itself")
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, yaml.Node] = {}
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    if key.value in seen:
                        first = location(shown, seen[key.value])
                        raise SpecError(location(shown, key),
                                        f"key {key.value!r} appears twice in this mapping (first at line {first.line})")
                    seen[key.value] = key
                stack.extend((key, value))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)


def scalar_text_location(path: str, node: yaml.ScalarNode) -> Location:
    """Where the first character of the scalar's text stands (inside the quotes, if quoted)."""
    where = location(path, node)
    if node.style in ("'", '"'):
        return where.shifted(1)
    return where
