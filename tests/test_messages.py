"""Newcomer mistakes answered at the line of the mistake, with the fix (issue on messages): a
key typo, an undeclared name, a wrong inertia shape, a bad indentation, a bracket left open, a
tab, a mistyped parameter and function name."""

from __future__ import annotations

import pytest

from conftest import SPECS

BASE = """name: ball
coordinates: [q]
parameters: {m: 1, Jb: 0.1}
bodies:
"""


@pytest.mark.parametrize("text, line, column, expected", [
    (BASE + "  b: {mass: m, inertai: Jb, angle: q}\n", 5, 16, "unknown key 'inertai' in body 'b' (did you mean 'inertia'?)"),
    (BASE + "  b: {mass: m, inertia: Jball, angle: q}\n", 5, 25, "undefined name 'Jball' (did you mean 'Jb'?)"),
    (BASE + "  b: {mass: M, inertia: Jb, angle: q}\n", 5, 13, "undefined name 'M' (did you mean 'm'?)"),
    (BASE + "  b: {mass: m, inertia: [1, 2], angle: q}\n", 5, 25, "a planar body (with 'angle') has a scalar inertia"),
    (BASE + "  b:\n    mass: m\n     inertia: Jb\n", 7, 6, "this line is indented deeper than the key above it"),
    (BASE + "  b:\n    mass: m\n   inertia: Jb\n", 7, 4, "this line's indentation matches no key above it"),
    ("name: ball\ncoordinates: [q\nparameters: {m: 1}\n", 3, 1, "a '[' opened on line 2 is not closed before this line"),
    ("name: ball\ncoordinates:\n\t- q\n", 3, 1, "a tab in the indentation: YAML indents with spaces only"),
])
def test_a_mistake_is_answered_at_its_line_with_the_fix(text, line, column, expected, write_spec, run_cli):
    path = write_spec(text)
    status, out, error = run_cli("derive", path, "--no-cache")
    assert status == 2 and out == "" and "Traceback" not in error
    assert f"{path}:{line}:{column}: " in error and expected in error, error


def test_options_suggest_the_name_meant(run_cli, tmp_path):
    status, _, error = run_cli("derive", SPECS / "puma560.yaml", "--format", "c", "--functions", "D,forward_dynamic",
                               "-o", f"{tmp_path}/", "--no-cache")
    assert status == 2 and "'forward_dynamic' (did you mean 'forward_dynamics'?)" in error
    status, _, error = run_cli("simulate", SPECS / "two_link_planar.yaml", "--duration", "0.1", "--param", "m11=2")
    assert status == 2 and "'m11' is not a parameter (did you mean 'm1'?)" in error
    assert not list(tmp_path.iterdir())


def test_integer_parameters_read_as_integers(write_spec, run_cli):
    path = write_spec(BASE.replace("{m: 1, Jb: 0.1}", "{m: 1, Jb: 0.1, n: 20}") + "  b: {mass: m, inertia: Jb*n, angle: q}\n")
    status, out, _ = run_cli("derive", path, "--no-cache")
    assert status == 0 and "  n = 20\n" in out and "  m = 1\n" in out and "  Jb = 0.1\n" in out
