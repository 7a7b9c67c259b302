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
from pathlib import Path
from unittest import mock

from hypothesis import HealthCheck, example, given, settings, strategies as st

from conftest import LONG, SPECS

settings.register_profile("ci", max_examples=80, deadline=None,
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
def mutated_from(draw, sources):
    lines = draw(st.sampled_from(sources)).splitlines()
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


def mutated():
    return mutated_from(SOURCES)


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


@settings(max_examples=3000 if LONG else 25, deadline=None,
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


# -- issue 23: URDF attributes, cache entries, the options of simulate and linearize -------------

URDF = """<robot name="fuzz">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="1.5708 0 0"/><axis xyz="0 0 1"/><dynamics damping="0.1" friction="0"/></joint>
  <joint name="elbow" type="continuous"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><mimic joint="shoulder" multiplier="2" offset="0.1"/></joint>
</robot>
"""
URDF_GARBAGE = ["", " ", "x", "1 2", "1e999", "-1e999", "nan", "inf", "-1", "0", "0x10", "1,5", "1.5.5",
                "dot(shoulder)", "1+1", "pi/2", "1e-400", "é", "elbow", "shoulder", "base", "world", "floating", "fixed", "prismatic",
                "0 0 0", "1 0 0", "0 0 0 0", "1e308 1e308 1e308", "__import__('os')", "&amp;", "&#0;", "-0", ".5", "5."]


@st.composite
def mutated_urdf(draw):
    """The URDF with one to three attribute values replaced, attributes or elements dropped."""
    import re as regex
    text = URDF
    for _ in range(draw(st.integers(1, 3))):
        values = list(regex.finditer(r'(\w+)="([^"]*)"', text))
        chosen = values[draw(st.integers(0, len(values) - 1))]
        kind = draw(st.sampled_from(["value", "value", "drop attribute", "drop element"]))
        if kind == "value":
            text = text[:chosen.start(2)] + draw(st.sampled_from(URDF_GARBAGE)).replace('"', "") + text[chosen.end(2):]
        elif kind == "drop attribute":
            text = text[:chosen.start()] + text[chosen.end():]
        else:
            elements = list(regex.finditer(r"<(origin|mass|inertia|axis|dynamics|mimic|parent|child)\b[^>]*/>", text))
            gone = elements[draw(st.integers(0, len(elements) - 1))]
            text = text[:gone.start()] + text[gone.end():]
    return text


@given(text=mutated_urdf())
def test_mutated_urdf_attributes_fail_cleanly(text, tmp_path):
    path = tmp_path / "fuzz.urdf"
    path.write_text(text, encoding="utf-8")
    for command in (["derive", str(path)], ["check", str(path)], ["derive", str(path), "--right-angles"]):
        status, err = run_command(command)
        assert status in ((0, 1, 2) if command[0] == "check" else (0, 2)), (command, err, text)
        assert "Traceback" not in err
        if status == 2:
            assert re.match(re.escape(str(path)) + r":\d+:\d+: ", err), (err, text)


def _json_values():
    return st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
                        lambda inner: (st.lists(inner, max_size=3)
                                       | st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                        max_leaves=6)


@given(damage=st.sampled_from(["bytes", "truncate", "signed json"]), position=st.floats(0, 1),
       value=_json_values(), key=st.sampled_from(["files", "notes", "reads", "report", "ok", "other"]))
def test_damaged_or_reshaped_cache_entries_are_misses(damage, position, value, key, tmp_path, monkeypatch):
    """Whatever an entry holds, derive and check never fail on it: damaged bytes are a miss (the
    same answer as without the entry); a signed entry (only the user's own cache can sign) of any
    shape is a miss or, where its shape is valid, its result (a `check` verdict of false: exit 1)."""
    import json as json_module
    from lagrangegen import cache
    monkeypatch.setenv("LAGRANGEGEN_CACHE_DIR", str(tmp_path / "cache"))
    path = tmp_path / "spring_mass.yaml"
    path.write_text((SPECS / "spring_mass.yaml").read_text())
    for command in (["derive", str(path)], ["check", str(path)]):
        from lagrangegen import cli
        out = io.StringIO()
        with mock.patch.object(sys, "argv", ["lagrangegen", *command]), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(io.StringIO()):
            try:
                cli.main()
            except SystemExit:
                pass
        expected = out.getvalue()
        for entry in [p for p in cache.folder().iterdir() if not p.name.startswith(".") and p.name != cache.KEY_FILE]:
            data = entry.read_bytes()
            if damage == "bytes":
                k = int(position * (len(data) - 1))
                data = data[:k] + bytes([data[k] ^ 0x55]) + data[k + 1:]
            elif damage == "truncate":
                data = data[:int(position * len(data))]
            else:
                payload = json_module.loads(data.partition(b"\n")[2])
                payload[key] = value
                encoded = json_module.dumps(payload, sort_keys=True).encode()
                data = cache._signed(cache._secret(cache.folder(), create=False), encoded) + encoded
            entry.write_bytes(data)
        out = io.StringIO()
        err = io.StringIO()
        with mock.patch.object(sys, "argv", ["lagrangegen", *command]), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            try:
                cli.main()
                status = 0
            except SystemExit as exit_:
                status = exit_.code
        if damage == "signed json":
            assert status in (0, 1) and "Traceback" not in err.getvalue(), (command, key, value, err.getvalue())
        else:
            assert status == 0 and out.getvalue() == expected, (command, damage, key, value, err.getvalue())


OPTION_GARBAGE = ["", "0", "-1", "1e308", "1e300", "-1e300", "nan", "inf", "1e-400", "x", "theta", "theta'", "dot(x)",
                  "__import__('os')", "(1", "1)", "1/0", "sqrt(-1)", "acos(2)", "exp(1000)", "exp(1000*t)", "t", "m",
                  "x=1", "x=1, x=2", "x'=1e300", "x=1e300", "theta=pi", "x=", "=1", ",", "x==1", "x=1; y=2",
                  "x=0.1, theta'=0.2", "force=sin(t)", "force=1e308*x", "force=dot(theta)", "m=2", "m=0", "m=-1",
                  "M=1e308", "l=0", "l=1e-300", "b=1e7", "g=nan"]


@settings(max_examples=3000 if LONG else 40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(options=st.lists(st.tuples(st.sampled_from(["--initial", "--input", "--param", "--duration", "--samples",
                                                    "--method", "--rtol", "--atol"]),
                                  st.sampled_from(OPTION_GARBAGE)), min_size=1, max_size=3))
def test_hostile_simulate_options_never_crash(options, tmp_path):
    """The cart-pole (damped, one input) simulated briefly with hostile options: a result or a
    located error, never exit 3, a traceback or a file left behind."""
    import tempfile
    out = Path(tempfile.mkdtemp(dir=tmp_path)) / "out"  # (tmp_path is shared by the examples)
    arguments = ["simulate", str(SPECS / "cart_pole.yaml"), "--duration", "0.05", "--time-limit", "5",
                 "-o", str(out / "run.csv")]
    for option, value in options:
        arguments += [option, value]
    status, err = run_command(arguments)
    assert status in (0, 2), (options, err)
    assert "Traceback" not in err and "internal error" not in err
    if status != 0:
        assert not out.exists() or not list(out.iterdir()), options


@settings(max_examples=3000 if LONG else 25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(at=st.sampled_from(OPTION_GARBAGE), inputs=st.sampled_from(OPTION_GARBAGE),
       format=st.sampled_from(["text", "latex"]))
def test_hostile_linearize_options_never_crash(at, inputs, format):
    status, err = run_command(["linearize", str(SPECS / "cart_pole.yaml"), "--at", at, "--input", inputs, "-f", format])
    assert status in (0, 2), (at, inputs, err)
    assert "Traceback" not in err and "internal error" not in err


CONSTRAINED_SOURCES = [(SPECS / f"{name}.yaml").read_text() for name in ("four_bar", "slider_crank", "five_bar")]


@settings(max_examples=3000 if LONG else 5, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(expression=hostile_expression(), kind=st.sampled_from(["holonomic", "velocity", "point"]),
       command=st.sampled_from(["text", "c", "check", "simulate", "linearize"]))
@example(expression="atan2(x, asin(k))", kind="holonomic", command="text")  # k = 2: complex numbers once put in
def test_hostile_constraints_never_crash(expression, kind, command, tmp_path):
    """Constraints (issue 24) with expressions at the edges, in a holonomic row, a velocity row
    (with rates) or a loop's point, through derive (text, C), check, simulate and linearize: exit
    0, 1 (check) or 2, never an internal error."""
    rows = {"holonomic": f'  - {{name: c, holonomic: ["{expression}"]}}\n',
            "velocity": f'  - {{name: c, velocity: ["({expression})*dot(x) + dot(y)"]}}\n',
            "point": f'  - {{name: c, loop: {{a: {{body: b, point: ["{expression}", 0]}}, '
                     f'b: {{body: world, point: [1, 0]}}}}, axes: [x]}}\n'}
    path = tmp_path / "hostile.yaml"
    path.write_text("name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0, k: 2.0}\nbodies:\n"
                    "  b: {mass: m, com: [x, y]}\ngravity: [0, -9.81]\nconstraints:\n" + rows[kind])
    arguments = {"text": ["derive", str(path)], "c": ["derive", str(path), "-f", "c", "-o", f"{tmp_path}/out/"],
                 "check": ["check", str(path)],
                 "simulate": ["simulate", str(path), "--duration", "0.2", "--time-limit", "20", "-o",
                              f"{tmp_path}/run.csv"],
                 "linearize": ["linearize", str(path), "--at", "x=0.3"]}[command]
    status, err = run_command(arguments)
    assert status in ((0, 1, 2) if command == "check" else (0, 2)), (arguments, expression, err)
    assert "Traceback" not in err


@settings(max_examples=3000 if LONG else 6)
@given(text=mutated_from(CONSTRAINED_SOURCES))
def test_mutated_mechanisms_fail_cleanly(text, tmp_path):
    """The mechanisms of specs/ mutated as the open trees are above (each a derivation of seconds:
    few cases here, more with HYPOTHESIS_PROFILE=long)."""
    path = tmp_path / "mutated.yaml"
    path.write_text(text, encoding="utf-8")
    status, err = run(str(path))
    assert status in (0, 2), (status, err, text)
    if status == 2:
        assert re.match(re.escape(str(path)) + r":\d+:\d+: ", err), err
