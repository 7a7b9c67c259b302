"""Errors that reach the user: every one names the file, line and column it is about."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Location:
    """A place in a description file; line and column count from 1."""

    file: str
    line: int
    column: int

    def shifted(self, columns: int) -> Location:
        return Location(self.file, self.line, self.column + columns)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class SpecError(Exception):
    """A description is wrong: the CLI prints `FILE:LINE:COLUMN: message` and exits with 2."""

    def __init__(self, where: Location | None, message: str):
        super().__init__(message)
        self.where = where
        self.message = message

    def __str__(self) -> str:
        return f"{self.where}: {self.message}" if self.where else self.message


class TooLarge(SpecError):
    """A derivation would exceed a size limit: said before the memory is spent (exit status 2)."""

    def __init__(self, message: str):
        super().__init__(None, message)


class Undefined(SpecError):
    """The derived equations hold log(0) or a division by zero (exit status 2)."""

    def __init__(self, message: str):
        super().__init__(None, message)


def did_you_mean(word: str, candidates) -> str:
    """' (did you mean 'x'?)' for the candidate closest to a mistyped word, or '' where none is
    close: the same letters in another case, a word that begins the other (Jball, Jb), or one
    difflib finds alike (inertai, inertia)."""
    import difflib

    candidates = sorted(set(candidates))
    found = [c for c in candidates if c.lower() == word.lower()]
    found += [c for c in candidates if len(c) >= 2 and (word.startswith(c) or c.startswith(word)) and c != word]
    found += difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return f" (did you mean {found[0]!r}?)" if found else ""
