from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from lagrangegen.derive import derive
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
ALL_SPECS = sorted(SPECS.glob("*.yaml"))


def equations_of(path: Path):
    return derive(build_model(load_spec(path)))


@pytest.fixture
def write_spec(tmp_path):
    """Write a description (dedented) to a file and return its path."""

    def write(text: str, name: str = "system.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write


@pytest.fixture
def run_cli(monkeypatch, capsys):
    """Run `lagrangegen ARGS...` in this process; returns (exit status, stdout, stderr)."""
    from lagrangegen import cli

    def run(*args) -> tuple[int, str, str]:
        monkeypatch.setattr(sys, "argv", ["lagrangegen", *map(str, args)])
        try:
            cli.main()
            status = 0
        except SystemExit as exit_:
            status = exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
        out = capsys.readouterr()
        return status, out.out, out.err

    return run
