"""Golden files: the complete output for the 2R arm in every format, so that any change of
output is a deliberate, reviewed diff. Refresh after an intended change with

    python -m pytest tests/test_golden.py --update-golden
"""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import SPECS, code_equations_of, equations_of
from lagrangegen.algebra import ENGINE_NAME, ENGINE_VERSION, USE_SYMENGINE
from lagrangegen.cli import _render, Format

GOLDEN = Path(__file__).parent / "golden"
CASES = [(Format.text, False), (Format.latex, False), (Format.latex, True), (Format.python, False), (Format.c, False)]


@pytest.mark.parametrize("format, standalone", CASES, ids=lambda v: str(getattr(v, "value", v)))
def test_two_link_planar_matches_golden_files(format, standalone, request):
    if format in (Format.python, Format.c) and not USE_SYMENGINE:
        pytest.skip("the code golden files are SymEngine's (sympy orders terms differently)")
    of = code_equations_of if format in (Format.python, Format.c) else equations_of  # as the command line does
    files = _render(of(SPECS / "two_link_planar.yaml"), format, standalone)
    for name, text in files.items():
        # the engine is named in every file; the rest of text and LaTeX is the same in either
        text = text.replace(f"({ENGINE_NAME} {ENGINE_VERSION})", "(ENGINE VERSION)")
        golden = GOLDEN / (name.replace(".tex", "_standalone.tex") if standalone else name)
        if request.config.getoption("--update-golden"):
            GOLDEN.mkdir(exist_ok=True)
            golden.write_text(text)
        assert golden.exists(), f"{golden} is missing: run with --update-golden"
        assert text == golden.read_text(), f"{name} differs from {golden}: review, then --update-golden"
