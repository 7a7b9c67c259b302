"""Text from a description (its description, its file name) made safe for each output language:
it can never close a docstring or a comment, nor run LaTeX commands."""

from __future__ import annotations

import unicodedata


def _printable(text: str) -> str:
    """One line of printable characters: control characters and line breaks become spaces."""
    return "".join(" " if unicodedata.category(c).startswith("C") else c for c in str(text)).strip()


def clause(text: str) -> str:
    """A description as the templates use it, inside a sentence they end: its own full stop dropped."""
    text = text.rstrip()
    return text[:-1].rstrip() if text.endswith(".") and not text.endswith("..") else text


def terminal_text(text: str) -> str:
    """For a terminal: no control character (an escape sequence could recolour or clear it)."""
    return _printable(text)


def comment_text(text: str) -> str:
    """For a LaTeX comment: one line, so nothing can continue past the %."""
    return _printable(text)


def python_docstring(text: str) -> str:
    return _printable(text).replace("\\", "/").replace('"""', "'''")


def c_comment(text: str) -> str:
    return _printable(text).replace("*/", "* /").replace("/*", "/ *").replace("\\", "/").replace("??", "? ?")


_LATEX = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&", "#": r"\#",
          "^": r"\textasciicircum{}", "_": r"\_", "%": r"\%", "~": r"\textasciitilde{}"}


def latex_text(text: str) -> str:
    return "".join(_LATEX.get(c, c) for c in _printable(text) if c.isascii())
