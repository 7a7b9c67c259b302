"""Newcomer mistakes answered at the line of the mistake, with the fix (issue on messages): a
key typo, an undeclared name, a wrong inertia shape, a bad indentation, a bracket left open, a
tab, a mistyped parameter and function name; a description's own full stop is not doubled."""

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
    # a body's key indented as a body: YAML reads it as a body named 'inertia'
    (BASE + "  b:\n    mass: m\n    angle: q\n  inertia: Jb\n", 8, 3, "'inertia' is a key of a body, not a body: indent"),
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


BALL_AND_BEAM = """name: ballbeam
coordinates: [theta, r]
parameters: {m: 0.1, R: 0.02, J: 0.5, g: 9.81, L: 1, b: 0.1}
gravity: [0, -g]
bodies:
  beam: {angle: theta, inertia: J}
  ball: {mass: m, com: [r*cos(theta), r*sin(theta)], angle: r/R, inertia: 2/5*m*R**2}
dampers:
  - {on: r, coefficient: b}
"""


def test_the_derivations_symbols_print_apart_from_declared_names(write_spec, run_cli):
    """A radius R and a length L declared: Rayleigh's function and the Lagrangian print as R*, L*
    (LaTeX: \\mathcal{R}, \\mathcal{L}) and a note says so; without such names, nothing changes."""
    path = write_spec(BALL_AND_BEAM)
    status, out, _ = run_cli("derive", path, "--steps", "--no-cache")
    assert status == 0 and "  R* = b*r'^2/2" in out and "  L* = " in out and "d/dt dL*/dtheta'" in out
    assert "R* is Rayleigh's dissipation function, L* is the Lagrangian (R, L: the description's own names)" in out
    assert "  R = b" not in out and "  L = -" not in out
    status, out, _ = run_cli("derive", path, "--steps", "--format", "latex", "--no-cache")
    assert status == 0 and r"\mathcal{R} &= \frac{b \dot{r}^{2}}{2}" in out and r"\partial \mathcal{L}" in out
    status, out, _ = run_cli("derive", SPECS / "double_pendulum.yaml", "--steps", "--no-cache")
    assert status == 0 and "Note:" not in out and "\n  L = " in out


def test_short_names_for_robots(run_cli, write_spec):
    """--short-names: a URDF's joint names become q1.. and u1.. in text and LaTeX, with a legend;
    a parameter already named q1 doubles the letter."""
    from lagrangegen.examples import robots_folder

    robots = robots_folder()
    if robots is None:
        pytest.skip("example-robot-data is not installed")
    urdf = robots / "ur_description/urdf/ur5_robot.urdf"
    status, out, _ = run_cli("derive", urdf, "--short-names", "--no-cache")
    assert status == 0 and "  q = (q1, q2, q3, q4, q5, q6)" in out and "  q2 = shoulder_lift_joint" in out
    assert out.count("shoulder_lift_joint") == 2  # the legend's q2 and u2 only
    status, out, _ = run_cli("derive", urdf, "--short-names", "--format", "latex", "--no-cache")
    assert status == 0 and r"$q_{2}$ = shoulder\_lift\_joint" in out and out.count("shoulder") == 4
    path = write_spec("name: a\ncoordinates: [x]\nparameters: {q1: 1}\ninputs: {f: x}\n"
                      "bodies:\n  b: {mass: q1, com: [x, 0]}\n")
    status, out, _ = run_cli("derive", path, "--short-names", "--no-cache")
    assert status == 0 and "  qq1 = x" in out and "  u1 = f" in out
    arm = write_spec("name: arm\ncoordinates: [zeta, alpha]\nparameters: {m: 1, g: 9.81}\ngravity: [0, -g]\nbodies:\n"
                     "  b: {mass: m, com: [cos(zeta) + cos(zeta + alpha), sin(zeta) + sin(zeta + alpha)]}\n", "arm.yaml")
    status, out, _ = run_cli("derive", arm, "--short-names", "--no-cache")
    assert status == 0 and "cos(q1 + q2)" in out and "q2 + q1" not in out  # in the coordinates' order
    status, out, _ = run_cli("derive", arm, "--short-names", "--format", "latex", "--no-cache")
    assert status == 0 and r"\cos{\left(q_{1} + q_{2} \right)}" in out and "q_{2} + q_{1}" not in out
    status, _, err = run_cli("derive", path, "--short-names", "--format", "c", "--no-cache")
    assert status == 2 and "--short-names goes with --format text or latex" in err


def test_a_description_that_ends_a_sentence_is_not_given_a_second_full_stop(write_spec, run_cli, tmp_path):
    path = write_spec("name: ball\ndescription: a ball on a spring.\ncoordinates: [x]\nparameters: {m: 1, k: 2}\n"
                      "bodies:\n  b: {mass: m, com: [x, 0]}\nsprings: [{stiffness: k, on: x}]\n")
    for format, options in [("latex", ["--standalone"]), ("python", []), ("c", []), ("cpp", []), ("octave", []),
                            ("casadi", [])]:
        status, _, err = run_cli("derive", path, "--format", format, *options, "--output", f"{tmp_path / format}/",
                                 "--no-cache")
        assert status == 0, err
        text = "".join(p.read_text() for p in (tmp_path / format).iterdir())
        assert "a ball on a spring" in text.lower() and "spring.." not in text, format
    assert "A ball on a spring." in (tmp_path / "latex" / "ball.tex").read_text()  # prose starts with a capital
