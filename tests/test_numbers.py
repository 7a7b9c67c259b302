"""Numbers (issue 11, classes 2 and 5): no rewrite makes generated code numerically worse than
the expression the user wrote (generated values against the user's own expression, evaluated by
mpmath at 50 digits), and every constant is its correctly rounded double or a located error."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import LONG, require_tool
from generated import CModel, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.spec import load_spec

mpmath.mp.dps = 50
_SETTINGS = settings(max_examples=500 if LONG else 20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

# A potential term: amplitude * f(k1 q1 + phase) * g(k2 q2), with f, g in sin, cos.
_term = st.tuples(st.floats(0.05, 2.0), st.sampled_from(["sin", "cos"]), st.integers(-64, 64),
                  st.sampled_from([0, 0.25, 1.5]), st.sampled_from(["sin", "cos"]), st.integers(0, 9))


def _spec(text: str, folder, name="trig_forces"):
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return load_spec(path)


def _potential_system(terms) -> tuple[str, list[str]]:
    written = [f"{a!r}*{f}({k}*q1 + {c})*{g}({m}*q2)" for a, f, k, c, g, m in terms]
    text = ("name: trig_forces\ncoordinates: [q1, q2]\nbodies:\n  b: {mass: 1, com: [q1, q2]}\n"
            f"potential: [{', '.join(repr(w) for w in written)}]\n")
    return text, written


def _reference_G(terms, q):
    """dV/dq of the user's own expression, by mpmath at 50 digits."""
    functions = {"sin": mpmath.sin, "cos": mpmath.cos}
    potential = lambda x, y: sum(mpmath.mpf(a) * functions[f](k * x + mpmath.mpf(c)) * functions[g](m * y)
                                 for a, f, k, c, g, m in terms)
    x, y = (mpmath.mpf(v) for v in q)
    return np.array([float(mpmath.diff(lambda s: potential(s, y), x)), float(mpmath.diff(lambda s: potential(x, s), y))])


@_SETTINGS
@given(terms=st.lists(_term, min_size=1, max_size=3), q=st.tuples(st.floats(-3, 3), st.floats(-3, 3)))
def test_generated_forces_equal_the_users_own_expression(terms, q, tmp_path_factory):
    folder = tmp_path_factory.mktemp("numbers")
    text, _ = _potential_system(terms)
    equations = derive_for_code(_spec(text, folder))
    scale = sum(a * (abs(k) + m + 1) for a, _, k, _, _, m in terms)
    reference = _reference_G(terms, q)
    python = import_python(equations, folder).G(np.array(q))
    assert np.abs(python - reference).max() <= 1e-12 * scale, (python, reference)
    c = CModel(equations, folder)
    _, compiled = c.call("G", [np.array(q)], 2, c.params())
    assert np.abs(compiled - reference).max() <= 1e-12 * scale, (compiled, reference)


def test_a_high_multiple_angle_stays_one_angle(tmp_path, run_cli):
    """sin(50 q1) used to become a degree-50 polynomial in sin q1, cos q1 (off by 13.6 here)."""
    text, _ = _potential_system([(0.1, "sin", 50, 0, "cos", 0)])
    path = tmp_path / "trig_forces.yaml"
    path.write_text(text)
    status, out, _ = run_cli("derive", path)
    assert status == 0 and "G1 = 5.0*cos(50*q1)" in out.replace("5*cos", "5.0*cos")
    status, out, _ = run_cli("check", path)
    assert status == 0, out


# -- constants at the edges of double range ---------------------------------------------------

def _constant_system(written: str) -> str:
    return ("name: constant\ncoordinates: [x]\nbodies:\n  b: {mass: 1, com: [x, 0]}\n"
            f"potential: [\"({written})*x\"]\n")


def _generated_constant(written: str, folder) -> tuple[float, float]:
    """The constant as the generated Python and C compute it (G = the constant)."""
    equations = derive_for_code(_spec(_constant_system(written), folder, "constant"))
    python = float(import_python(equations, folder).G(np.array([0.3]))[0])
    c = CModel(equations, folder)
    return python, float(c.call("G", [np.array([0.3])], 1, c.params())[1][0])


_numbers = st.one_of(
    st.builds(lambda m, e: f"{m}e{e}", st.integers(1, 999), st.integers(-340, 320)),
    st.builds(lambda a, b: f"(10**{a} + {b})/10**{a}", st.integers(20, 60), st.integers(1, 9)),
    st.builds(lambda d: "0." + "3" * d, st.integers(1, 400)),
    st.builds(lambda e1, e2: f"1e{e1}*1e{e2}", st.integers(-200, 200), st.integers(-200, 200)),
)


@_SETTINGS
@given(written=_numbers)
def test_constants_are_correctly_rounded_or_refused(written, tmp_path_factory, run_cli):
    folder = tmp_path_factory.mktemp("constant")
    exact = _exact_value(written)
    path = folder / "constant.yaml"
    path.write_text(_constant_system(written))
    status, _, err = run_cli("derive", path, "--format", "c", "--output", f"{folder}/out/")
    representable = exact == 0 or (5e-324 <= abs(exact) <= Fraction(1.7976931348623157e308))
    if not representable:
        assert status == 2 and re.match(re.escape(str(path)) + r":5:\d+: ", err), err
        assert not (folder / "out").exists()
        return
    assert status == 0, err
    python, compiled = _generated_constant(written, folder)
    assert python == compiled == float(exact), (written, python, compiled, float(exact))


def _exact_value(written: str) -> Fraction:
    """The number as written, exactly (the test's own reading of these few forms)."""
    if "/" in written:
        top, bottom = written.split("/")
        a = int(re.search(r"10\*\*(\d+)", top).group(1))
        return Fraction(10**a + int(top.split("+")[1].strip(" )")), 10**a)
    if "*" in written:
        left, right = written.split("*")
        return Fraction(left) * Fraction(right)
    return Fraction(written)


def test_yaml_1_1_exponents_are_numbers(write_spec, run_cli, tmp_path):
    path = write_spec("name: c\ncoordinates: [x]\nparameters: {m: 1e-3, k: 1.0e308, h: -2E+2}\n"
                      "bodies:\n  b: {mass: m, com: [x, 0]}\nsprings: [{stiffness: k*1e-300, on: x}]\n")
    status, out, err = run_cli("derive", path, "--format", "python", "--output", f"{tmp_path}/out/")
    assert status == 0, err
    text = (tmp_path / "out" / "c.py").read_text()
    assert "'m': 0.001" in text and "'k': 1e+308" in text and "'h': -200.0" in text
    for default, message in (("1e-400", "smaller than the smallest double"), ("1e400", "finite number")):
        path = write_spec(f"name: c\ncoordinates: [x]\nparameters: {{m: {default}}}\nbodies:\n  b: {{mass: m, com: [x, 0]}}\n")
        status, _, err = run_cli("derive", path)
        assert status == 2 and message in err and ":3:" in err, err


def test_products_beyond_double_range_are_located(write_spec, run_cli):
    for written, column in (("1e300*1e300*x", 14), ("(2**64)**16*x", 14)):
        path = write_spec(_constant_system(written).replace(f"({written})*x", written))
        status, _, err = run_cli("derive", path)
        assert status == 2 and "beyond the range of double precision" in err, err
    path = write_spec(_constant_system("1" * 400))
    status, _, err = run_cli("derive", path)
    assert status == 2 and "beyond the range" in err and ":5:15:" in err, err
    assert math.isfinite(float(Fraction(10**300 + 1, 10**300)))  # the case below is representable


def test_a_parameter_value_outside_a_functions_domain_is_bad_input(write_spec, run_cli):
    """asin(k) with k = 2: the check's numbers (and a constraint's, wherever the values are put in)
    are complex; exit 2 with what to look at, never an internal error (found by hypothesis)."""
    closed = "constraints:\n  - {name: c, holonomic: ['atan2(x, asin(k))']}\n"
    for extra, command in (("", "check"), (closed, "derive"), (closed, "check")):
        path = write_spec("name: c\ncoordinates: [x, y]\nparameters: {m: 1.0, k: 2.0}\n"
                          "bodies:\n  b: {mass: m, com: [x, asin(k)*y]}\ngravity: [0, -9.81]\n" + extra)
        status, _, err = run_cli(command, path)
        assert status == 2 and "is not a real number" in err and "Traceback" not in err, (command, err)
        # pure sympy (no SymEngine): its complex constant is a sum a + b*I, met by the printer
        result = subprocess.run([sys.executable, "-m", "lagrangegen", command, str(path)], capture_output=True,
                                text=True, env=dict(os.environ, LAGRANGEGEN_ENGINE="sympy"), timeout=300)
        assert result.returncode == 2 and "is not a real number" in result.stderr, (command, result.stderr)


_CALL_OF_NUMBERS = re.compile(r"\b(?:fn\.)?(?:sin|cos|tan|sqrt|exp|log|atan2|asin|acos|atan)\(\s*[-+0-9.e, ]*\)")


def test_generated_code_computes_no_function_of_numbers(tmp_path):
    """A chain twisted by 1.14 rad and by pi/5 (whose cosine the engine writes with sqrt(5)): the
    generated Python and C call sin and cos of the coordinates only, every constant is one double
    folded into its products (before, math.cos(1.14) ran at every call, and C's products around
    it could not fold), and their values are the symbolic result's."""
    from lagrangegen.derivation.equations import derive
    from lagrangegen.examples import random_chain_description
    from lagrangegen.model import build_model
    from generated import close, random_parameters, reference_functions

    text = random_chain_description(8, "dh", links=4, general=True)
    alphas = re.findall(r"alpha: (-?[0-9.]+)", text)
    text = text.replace(f"alpha: {alphas[0]},", "alpha: 1.14,").replace(f"alpha: {alphas[1]},", "alpha: pi/5,")
    path = tmp_path / "twisted.yaml"
    path.write_text(text)
    code = derive_for_code(load_spec(path))
    assert code.alternative is not None  # the expanded formulation too, its kinematics in doubles
    assert not re.search(r"\b(sin|cos)\(-?[0-9./]+\)", " ".join(map(str, code.alternative.engine.D)))
    module = import_python(code, tmp_path)
    require_tool("gcc")
    c_model = CModel(code, tmp_path)
    for source in (Path(module.__file__).read_text(), *(p.read_text() for p in tmp_path.glob("*.c"))):
        assert not _CALL_OF_NUMBERS.search(source), _CALL_OF_NUMBERS.search(source).group(0)
        assert "cos(q" in source or "fn.cos(q" in source
    expanded = derive(build_model(load_spec(path)))
    rng = np.random.default_rng(8)
    values = random_parameters(expanded, rng)
    params = {s.name: v for s, v in values.items()}
    reference = reference_functions(expanded, values)
    for _ in range(4):
        q, qd = rng.uniform(-np.pi, np.pi, (2, 4))
        D, C, G = (np.asarray(reference[f](*args), dtype=float) for f, args in (("D", (q,)), ("C", (q, qd)), ("G", (q,))))
        assert close(module.D(q, params), D) and close(module.C(q, qd, params), C)
        assert close(module.G(q, params), G.ravel())
        compiled = c_model.DCG(q, qd, c_model.params(params))
        assert all(close(x, y) for x, y in zip(compiled, (D, C, G.ravel())))
