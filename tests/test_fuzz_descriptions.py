"""Mutations of valid descriptions (keys dropped or misspelt, values replaced by garbage or
hostile text, files truncated) never crash the tool: each run ends with exit 0 (the mutation was
still a valid description) or exit 2 with a located message, never a traceback or exit 3.

More cases: HYPOTHESIS_PROFILE=long python -m pytest tests/test_fuzz_descriptions.py
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
from unittest import mock

from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import SPECS

settings.register_profile("ci", max_examples=150, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.register_profile("long", max_examples=3000, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

SOURCES = [(SPECS / f"{name}.yaml").read_text() for name in
           ("spring_mass", "two_link_planar", "single_link_gearbox", "cart_pole", "spherical_pendulum", "scara")]
GARBAGE = ["", "0", "-1", "1e999", "null", "[]", "{}", "[1, 2", "x**99999", "__import__('os')", "q1.real",
           "lambda: 0", "'text'", "!!python/object:os.system", "*alias", "&anchor x", "sin(", "dot(dot(q1))",
           "1/0", "yes", "\"\\u0000\"", "q1 if q2 else q3", "m1 @ m2", "é", "{{q1: q2}}", "- - -", ": :",
           # issue 11: numbers at the edges of double range, values that are not real, comments,
           # powers that combine, names the generated code uses, surrogates, zero divisors
           "1e-400", "1e-3", "1.0e308", "1e300*1e300", "(10**300 + 1)/10**300", "2**1023*2", "sqrt(-1)", "acos(2)",
           "log(-1)", "\"q1 # comment\"", "((q1**64)**64)**64", "sin(50*q1)", "unix", "rhs", "ValueError", "numpy",
           "math", "MAXFLOAT", "0*q1", "\"\\ud800\"", "k - k", "sin(a+b+c+d+e+f+g+h+i+j+k+l+m+n+o+p+r+s)"]


def run(path: str) -> tuple[int, str]:
    return run_command(["derive", path])


def run_command(arguments: list[str]) -> tuple[int, str]:
    from lagrangegen import cli
    err = io.StringIO()
    with mock.patch.object(sys, "argv", ["lagrangegen", *arguments]), contextlib.redirect_stderr(err), \
            contextlib.redirect_stdout(io.StringIO()):
        try:
            cli.main()
            status = 0
        except SystemExit as exit_:
            status = exit_.code if isinstance(exit_.code, int) else 1
    return status, err.getvalue()


@st.composite
def mutated(draw):
    lines = draw(st.sampled_from(SOURCES)).splitlines()
    for _ in range(draw(st.integers(1, 3))):
        index = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["drop", "misspell", "value", "truncate", "duplicate", "indent"]))
        line = lines[index]
        if kind == "drop":
            del lines[index]
        elif kind == "misspell" and ":" in line:
            key, rest = line.split(":", 1)
            lines[index] = key + draw(st.sampled_from(["x", "_", "s"])) + ":" + rest
        elif kind == "value" and ":" in line:
            key = line.split(":", 1)[0]
            lines[index] = f"{key}: {draw(st.sampled_from(GARBAGE))}"
        elif kind == "truncate":
            lines = lines[:index] + [line[: draw(st.integers(0, len(line)))]]
        elif kind == "duplicate":
            lines.insert(index, line)
        elif kind == "indent":
            lines[index] = " " * draw(st.integers(1, 3)) + line
        if not lines:
            lines = [""]
    return "\n".join(lines) + "\n"


@given(text=mutated())
def test_mutated_descriptions_fail_cleanly(text, tmp_path):
    path = tmp_path / "mutated.yaml"
    path.write_text(text, encoding="utf-8")
    status, err = run(str(path))
    assert status in (0, 2), (status, err, text)
    assert "Traceback" not in err
    if status == 2:
        assert re.match(re.escape(str(path)) + r":\d+:\d+: ", err), err


_ATOMS = ["x", "y", "m", "0", "1", "-1", "2", "0.5", "pi", "1e308", "1e-308", "3e-320", "64", "-64", "k"]
_FUNCTIONS = ["sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log", "sqrt", "abs", "sign"]


@st.composite
def hostile_expression(draw, depth=3):
    """Random expressions at the edges: domains (log 0, acos 2), huge and tiny numbers, powers."""
    if depth == 0 or draw(st.integers(0, 9)) < 3:
        return draw(st.sampled_from(_ATOMS))
    kind = draw(st.integers(0, 19))
    if kind < 7:
        return f"{draw(st.sampled_from(_FUNCTIONS))}({draw(hostile_expression(depth - 1))})"
    if kind == 7:
        return f"atan2({draw(hostile_expression(depth - 1))}, {draw(hostile_expression(depth - 1))})"
    operator = draw(st.sampled_from(["+", "-", "*", "/", "**"]))
    return f"({draw(hostile_expression(depth - 1))}){operator}({draw(hostile_expression(depth - 1))})"


@settings(max_examples=3000 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(expression=hostile_expression(), where=st.sampled_from(["potential", "mass", "com", "kinetic"]))
def test_hostile_expressions_never_crash(expression, where, tmp_path):
    """Wherever such an expression stands, derive (text and C) and check end in 0, 1 (check only)
    or 2: never an internal error."""
    body = {"mass": f'  b: {{mass: "{expression}", com: [x, y]}}\n',
            "com": f'  b: {{mass: m, com: ["{expression}", y]}}\n'}.get(where, "  b: {mass: m, com: [x, y]}\n")
    extra = {"potential": f'potential: ["{expression}"]\n', "kinetic": f'kinetic: ["({expression})*dot(x)**2"]\n'}
    path = tmp_path / "hostile.yaml"
    path.write_text(f"name: hostile\ncoordinates: [x, y]\nparameters: {{m: 1.0, k: 2.0}}\nbodies:\n{body}"
                    + extra.get(where, ""))
    for command in (["derive", str(path)], ["derive", str(path), "-f", "c", "-o", f"{tmp_path}/out/"],
                    ["check", str(path)]):
        status, err = run_command(command)
        assert status in ((0, 1, 2) if command[0] == "check" else (0, 2)), (command, expression, err)
        assert "Traceback" not in err
