"""Bad descriptions: each gives exit status 2, `FILE:LINE:COLUMN: message` on stderr, no
traceback, no output file, and never runs code from the description."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import SPECS

GOOD_HEAD = """\
name: broken
coordinates: [x]
parameters: {m: 1.0, k: 2.0}
"""

# a one-link chain with the link's last keys to fill in
_LINK = ("name: broken\nparameters: {{g: 9.81}}\nchain:\n  convention: dh\n"
         "  links: [{{joint: revolute, coordinate: q1, {}}}]\n")

# (description, line, column, a fragment of the message); column None = not asserted
CASES = {
    "undefined name": (GOOD_HEAD + "bodies:\n  b: {mass: m, com: [x + lenght, 0]}\n", 5, 26, "undefined name 'lenght'"),
    "unknown top-level key": (GOOD_HEAD + "bodys:\n  b: {mass: m}\n", 4, 1, "unknown key 'bodys'"),
    "unknown body key": (GOOD_HEAD + "bodies:\n  b: {masss: m, com: [x, 0]}\n", 5, 7, "unknown key 'masss' in body 'b'"),
    "yaml syntax error": (GOOD_HEAD + "bodies:\n  b: {mass: m, com: [x, 0}\n", 5, None, "YAML syntax error"),
    "coordinates not a list": ("name: broken\ncoordinates: x\n", 2, 14, "coordinates must be a list"),
    "parameter default not a number": ("name: broken\ncoordinates: [x]\nparameters:\n  m: heavy\n", 4, 6,
                                       "must be a finite number or null"),
    "duplicate name": ("name: broken\ncoordinates: [x]\nparameters: {x: 1.0}\n", 3, 14,
                       "'x' is declared twice: as a coordinate at line 2 and as a parameter here"),
    "duplicate key": ("name: broken\ncoordinates: [x]\nparameters:\n  m: 1\n  m: 2\n", 5, 3, "key 'm' appears twice"),
    "code injection in an expression": (
        GOOD_HEAD + "potential: [\"__import__('os').system('touch INJECTED')\"]\n", 4, 14,
        "only the functions of the expression language may be called"),
    "python object tag": ("name: !!python/object/apply:os.system ['touch INJECTED']\ncoordinates: [x]\n", 1, 7,
                          "YAML tag 'tag:yaml.org,2002:python/object/apply:os.system' is not allowed"),
    "huge power": (GOOD_HEAD + "potential: [k*x**123456789]\n", 4, 18, "exponent 123456789 is too large"),
    "reserved word": ("name: broken\ncoordinates: [x]\nparameters: {int: 1.0}\n", 3, 14, "reserved word"),
    "function name as a name": ("name: broken\ncoordinates: [x]\nparameters: {sin: 1.0}\n", 3, 14,
                                "word of the expression language"),
    "invalid identifier": ("name: broken\ncoordinates: [2x]\n", 2, 15, "not a valid name"),
    "kinetic energy not quadratic": (GOOD_HEAD + "kinetic: [m*dot(x)]\n", 4, 11, "quadratic in the velocities"),
    "gear driven by a parameter": (GOOD_HEAD + "gears:\n  - {driver: m, driven: y, ratio: 2}\n", 5, 14,
                                   "gear driver 'm' is a parameter"),
    "missing name": ("coordinates: [x]\n", 1, 1, "needs the key 'name'"),
    "empty file": ("", 1, 1, "empty"),
    "multiple documents": ("name: a\ncoordinates: [x]\n---\nname: b\n", 3, 1, "YAML syntax error"),
    "alias bomb": ("name: broken\ncoordinates: [x]\n"
                   + "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n"
                   + "".join(f"a{i}: &a{i} [*a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}, *a{i-1}]\n"
                             for i in range(1, 9)), None, None, "more than 100000 nodes"),
    "chain convention unknown": ("name: broken\nparameters: {g: 9.81}\nchain:\n  convention: dhx\n"
                                 "  links: [{joint: revolute, coordinate: q1}]\n", 4, 15, "dh or modified_dh"),
    "chain link needs a joint": ("name: broken\nparameters: {g: 9.81}\nchain:\n  convention: dh\n"
                                 "  links: [{coordinate: q1}]\n", 5, 11, "needs the key 'joint'"),
    "revolute link with theta": ("name: broken\nparameters: {g: 9.81}\nchain:\n  convention: dh\n"
                                 "  links: [{joint: revolute, coordinate: q1, theta: 1}]\n", 5, 52, "give a constant part as 'offset'"),
    "com moving within its link": (_LINK.format("mass: 1, com: [q1, 0, 0]"), 5, 60,
                                   "com must not depend on the coordinates"),
    "first moment and com": (_LINK.format("first_moment: [1, 0, 0], com: [0, 0, 0], mass: 1"), 5, 59,
                             "give 'com' or 'first_moment' (m c), not both"),
    "first moment without a mass": (_LINK.format("first_moment: [1, 0, 0]"), 5, 59, "a first moment m c needs a mass"),
    "first moment of no mass": (_LINK.format("mass: 0, first_moment: [1, 0, 0]"), 5, 69, "the link has none"),
    "first moment with the inertia about the com": (
        _LINK.format("mass: 1, first_moment: [1, 0, 0], inertia_about: com"), 5, 94, "inertia_about: origin"),
    "inertia about an unknown point": (_LINK.format("mass: 1, com: [0, 0, 0], inertia_about: middle"), 5, 85,
                                       "inertia_about must be com or origin, not 'middle'"),
    "chain without gravity": ("name: broken\nchain:\n  convention: dh\n  links: [{joint: revolute, coordinate: q1}]\n",
                              3, 3, "a chain needs 'gravity'"),
    "chain coordinate not listed": ("name: broken\ncoordinates: [x]\nparameters: {g: 9.81}\nchain:\n  convention: dh\n"
                                    "  links: [{joint: revolute, coordinate: q1}]\n", 6, 41, "not among the coordinates"),
    "body on an unknown link frame": ("name: broken\nparameters: {g: 9.81}\nchain:\n  convention: dh\n"
                                      "  links: [{joint: revolute, coordinate: q1}]\nbodies:\n  tool: {frame: link7, mass: 1}\n",
                                      7, 17, "frame 'link7' is not a chain link"),
    "body named like a chain link": ("name: broken\nparameters: {g: 9.81}\nchain:\n  convention: dh\n"
                                     "  links: [{joint: revolute, coordinate: q1}]\nbodies:\n  link1: {mass: 1}\n",
                                     7, 3, "'link1' is declared twice"),
    "definition cycle": (GOOD_HEAD + "definitions:\n  a: b + x\n  b: 2*a\npotential: [a]\n", None, None,
                         "cycle: a -> b -> a"),
    "input used in an expression": (GOOD_HEAD + "inputs: {u: x}\npotential: [u*x]\n", 5, 13, "'u' is an input"),
    "velocity in a position": (GOOD_HEAD + "bodies:\n  b: {mass: m, com: [dot(x), 0]}\n", 5, 22,
                               "must not depend on velocities"),
    "gravity and com sizes differ": (GOOD_HEAD + "gravity: [0, 0, -9.81]\nbodies:\n  b: {mass: m, com: [x, 0]}\n",
                                     4, 10, "gravity has 3 components"),
    "rotation matrix not orthonormal": (
        GOOD_HEAD + "bodies:\n  b:\n    rotation: [[1, 0, 0], [0, 2, 0], [0, 0, 1]]\n    inertia: [m, m, m]\n",
        6, 17, "not orthonormal"),
    "inertia without orientation": (GOOD_HEAD + "bodies:\n  b: {mass: m, inertia: m}\n", 5, 25, "needs an 'angle'"),
    "wrong com length": (GOOD_HEAD + "bodies:\n  b: {mass: m, com: [x]}\n", 5, 21, "must have 2 or 3 entries"),
    "expression where a mapping belongs": (GOOD_HEAD + "bodies: x\n", 4, 9, "bodies must be a mapping"),
    "too many coordinates": ("name: broken\ncoordinates: [" + ", ".join(f"q{i}" for i in range(70)) + "]\n",
                             2, 325, "70 coordinates; the limit is 64"),
    "boolean as an expression": (GOOD_HEAD + "potential: [yes]\n", 4, 13, "must be an expression"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_description_is_located_and_exits_2(case, write_spec, run_cli, tmp_path, monkeypatch):
    text, line, column, fragment = CASES[case]
    monkeypatch.chdir(tmp_path)
    path = write_spec(text, "bad.yaml")
    output = tmp_path / "out.txt"
    status, out, err = run_cli("derive", path, "--output", output)
    assert status == 2, err
    assert fragment in err
    assert "Traceback" not in err
    location = f"{path}:{line}:" if column is None else f"{path}:{line}:{column}:"
    assert err.startswith(location if line else f"{path}:"), err
    assert not output.exists()
    assert not (tmp_path / "INJECTED").exists()


def test_check_reports_bad_input_the_same_way(write_spec, run_cli):
    status, _, err = run_cli("check", write_spec(CASES["undefined name"][0]))
    assert status == 2 and ":5:26: undefined name 'lenght'" in err


def test_missing_file_exits_2(run_cli, tmp_path):
    status, _, err = run_cli("derive", tmp_path / "nowhere.yaml")
    assert status == 2 and "cannot read the description" in err


def test_in_a_fresh_process_no_traceback_and_no_code_runs(write_spec, tmp_path):
    """The same through the installed entry point, as a user runs it."""
    path = write_spec("name: !!python/object/apply:os.system ['touch INJECTED']\ncoordinates: [x]\n")
    result = subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(path)],
                            cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.startswith(f"{path}:1:7: ")
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "INJECTED").exists()


def test_an_internal_error_exits_3_with_a_short_message(run_cli, monkeypatch):
    import lagrangegen.derivation as derive_module

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(derive_module, "derive_for_people", broken)
    status, _, err = run_cli("derive", SPECS / "spring_mass.yaml")
    assert status == 3
    assert "internal error" in err and "Traceback" not in err and "a bug" not in err
    with pytest.raises(RuntimeError, match="a bug"):  # --debug lets the traceback through
        run_cli("--debug", "derive", SPECS / "spring_mass.yaml")


HUGE = """
    name: huge
    coordinates: [a, b, c, d, e, f]
    parameters: {k: 1}
    bodies:
      m: {mass: 1, com: [a, b, c]}
      n: {mass: 1, com: [d, e, f]}
    potential: [k*(a + b + c + d + e + f + 1)**64]
"""


def test_a_derivation_too_large_to_expand_is_shown_and_checked_unexpanded(write_spec, run_cli, tmp_path):
    """(a + ... + f + 1)**64 expands to C(70, 6) = 131 million terms: text, LaTeX and check take
    the recursive formulation at once instead of filling the memory, and so does the code."""
    import time
    path = write_spec(HUGE)
    start = time.perf_counter()
    for command in (["derive", path], ["derive", path, "--format", "latex"], ["check", path]):
        status, out, err = run_cli(*command)
        assert status == 0 and "Traceback" not in err, (command, err)
    assert time.perf_counter() - start < 30
    status, out, _ = run_cli("derive", path)
    assert "t1 = 64*k*(a + b + c + d + e + f + 1)^63" in out and "G6 = t1" in out
    status, _, err = run_cli("derive", path, "--format", "c", "--output", str(tmp_path / "out") + "/")
    assert status == 0, err
    assert "pow(" in (tmp_path / "out" / "huge.c").read_text()


@pytest.mark.parametrize("term", ["k*abs(x)", "k*sign(x)*x**2"])
def test_abs_and_sign_of_coordinates_are_refused_where_they_would_be_differentiated(term, write_spec, run_cli):
    path = write_spec(f"name: s\ncoordinates: [x]\nparameters: {{k: 1}}\nbodies:\n  b: {{mass: 1, com: [x, 0]}}\n"
                      f"potential: [\"{term}\"]\n")
    status, _, err = run_cli("derive", path, "--format", "c", "--output", str(path.parent / "out") + "/")
    assert status == 2 and f"{path}:6:14:" in err and "cannot be differentiated" in err and "Traceback" not in err
    assert not (path.parent / "out").exists()
