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
