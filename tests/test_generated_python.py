"""The generated Python agrees with the symbolic result, in batches too, and needs numpy only."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXPANDABLE_SPECS, SPECS, code_equations_of, equations_of
from generated import close, import_python, random_parameters, reference_functions


@pytest.mark.parametrize("path", EXPANDABLE_SPECS, ids=lambda p: p.stem)
def test_generated_python_matches_symbolic_result(path, tmp_path):
    eq = equations_of(path)  # the reference: expanded, lambdified by sympy
    module = import_python(code_equations_of(path), tmp_path)
    rng = np.random.default_rng(42)
    n, m = len(eq.model.coordinates), len(eq.model.inputs)
    # three draws of the parameters, four states each (each draw lambdifies the reference anew)
    for trial in range(12):
        if trial % 4 == 0:
            values = random_parameters(eq, rng)
            params = {s.name: v for s, v in values.items()}
            reference = reference_functions(eq, values)
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, n))
        u = rng.uniform(-1, 1, m)
        D = np.asarray(reference["D"](q), dtype=float)
        C = np.asarray(reference["C"](q, qd), dtype=float)
        G = np.asarray(reference["G"](q), dtype=float).ravel()
        F = np.asarray(reference["F"](q, qd), dtype=float).ravel()
        B = np.asarray(reference["B"](q), dtype=float).reshape(n, m)
        assert close(module.D(q, params), D)
        assert close(module.C(q, qd, params), C)
        assert close(module.G(q, params), G)
        together = module.DCG(q, qd, params)
        assert len(together) == 3 and all(close(x, y) for x, y in zip(together, (D, C, G)))
        assert close(module.F(q, qd, params), F)
        assert close(module.B(q, params), B)
        tau = D @ qdd + C @ qd + G + F
        assert close(module.inverse_dynamics(q, qd, qdd, params), tau)
        assert close(module.forward_dynamics(q, qd, u, params), np.linalg.solve(D, B @ u - C @ qd - G - F), 1e-9)


@pytest.mark.parametrize("path", EXPANDABLE_SPECS, ids=lambda p: p.stem)
def test_generated_python_takes_batches(path, tmp_path):
    eq = code_equations_of(path)
    module = import_python(eq, tmp_path)
    n, m = len(eq.model.coordinates), len(eq.model.inputs)
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 4, 3, n))
    u = rng.uniform(-1, 1, (4, 3, m))
    p = {s.name: v for s, v in random_parameters(eq, rng).items()}
    D = module.D(q, p)
    assert D.shape == (4, 3, n, n) and module.C(q, qd, p).shape == (4, 3, n, n)
    assert module.G(q, p).shape == (4, 3, n) and module.F(q, qd, p).shape == (4, 3, n)
    assert module.B(q, p).shape == (4, 3, n, m)
    assert [a.shape for a in module.DCG(q, qd, p)] == [(4, 3, n, n), (4, 3, n, n), (4, 3, n)]
    batched = module.forward_dynamics(q, qd, u, p)
    assert batched.shape == (4, 3, n)
    inverse = module.inverse_dynamics(q, qd, qdd, p)
    for i in range(4):
        for j in range(3):
            assert close(D[i, j], module.D(q[i, j], p))
            assert close(batched[i, j], module.forward_dynamics(q[i, j], qd[i, j], u[i, j], p), 1e-9)
            assert close(inverse[i, j], module.inverse_dynamics(q[i, j], qd[i, j], qdd[i, j], p))


def test_module_constants_and_parameter_errors(tmp_path):
    module = import_python(equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    assert module.NAME == "two_link_planar"
    assert module.COORDINATES == ("q1", "q2") and module.INPUTS == ("tau1", "tau2")
    assert module.PARAMETERS == {"m1": 1.0, "m2": 1.0, "l1": 1.0, "lc1": 0.5, "lc2": 0.5,
                                 "I1": 0.083, "I2": 0.083, "g": 9.81}
    assert module.D([0, 0], {"m2": 2.0})[1, 1] == pytest.approx(0.083 + 2.0 * 0.25)
    with pytest.raises(ValueError, match="unknown parameter 'mass'"):
        module.D([0, 0], {"mass": 1.0})
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 2\)"):
        module.D([0, 0, 0])
    assert module.__doc__.startswith("two_link_planar: equations of motion of Planar 2R manipulator")
    assert "lagrangegen 0.1.0" in module.__doc__


def test_parameter_without_default_must_be_given(write_spec, tmp_path):
    eq = equations_of(write_spec("""
        name: free_mass
        coordinates: [x]
        parameters: {m: null}
        inputs: {f: x}
        bodies: {b: {mass: m, com: [x, 0]}}
    """))
    module = import_python(eq, tmp_path)
    with pytest.raises(ValueError, match="parameter 'm' has no default"):
        module.D([0.0])
    assert module.forward_dynamics([0.0], [0.0], [2.0], {"m": 4.0}) == pytest.approx([0.5])


def test_forward_dynamics_refuses_an_indefinite_inertia(tmp_path):
    module = import_python(equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    with pytest.raises(ValueError, match="not positive definite"):
        module.forward_dynamics([0, 0], [0, 0], [1, 1], {"m1": -10.0, "I1": -1.0})


def test_generated_python_imports_without_sympy(tmp_path):
    import_python(equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    script = ("import sys; sys.modules['sympy'] = None\n"
              "import two_link_planar as m\n"
              "import json; print(json.dumps(m.forward_dynamics([0.1, 0.2], [0.3, 0.4], [1.0, 2.0]).tolist()))")
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert len(json.loads(result.stdout)) == 2


def test_generated_python_is_clean_for_pyflakes(tmp_path):
    pyflakes = pytest.importorskip("pyflakes.api")
    from pyflakes.reporter import Reporter
    for path in EXPANDABLE_SPECS:
        import_python(equations_of(path), tmp_path)
    messages = io.StringIO()
    count = sum(pyflakes.checkPath(str(p), Reporter(messages, messages)) for p in tmp_path.glob("*.py"))
    assert count == 0, messages.getvalue()


def test_the_module_exports_only_its_api(tmp_path):
    """__all__: the functions and constants, not numpy, math or SimpleNamespace, nor helpers."""
    from conftest import SPECS, code_equations_of
    from generated import import_python

    module = import_python(code_equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    assert {"D", "DCG", "forward_dynamics", "linearize", "PARAMETERS", "NQ", "state_derivative"} <= set(module.__all__)
    assert not {"np", "math", "SimpleNamespace"} & set(module.__all__)
    assert all(not name.startswith("_") for name in module.__all__)
