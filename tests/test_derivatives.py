"""Derivatives of the dynamics (issue 15): inverse_dynamics_derivatives against Pinocchio's
computeRNEADerivatives, linearize against computeABADerivatives, and for every spec against
central differences of forward dynamics; the C against the Python."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from conftest import ALL_SPECS, SPECS, code_equations_of
from generated import CModel, import_python
from lagrangegen.derive import derive_for_code
from lagrangegen.examples import pinocchio_model, random_chain_description
from lagrangegen.spec import load_spec

pin = pytest.importorskip("pinocchio")


def _chains():
    return [("puma560", SPECS / "puma560.yaml"), ("panda", SPECS / "panda.yaml")] + [
        (f"random_{convention}_{seed}", (seed, convention)) for seed in (5, 6) for convention in ("dh", "modified_dh")]


def _pointer(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _c_linearize(c, q, v, u, params):
    n, m = c.n, c.m
    A, B = np.zeros(4 * n * n), np.zeros(2 * n * m + 1)
    q, v, u = (np.ascontiguousarray(x, dtype=float) for x in (q, v, np.append(u, 0.0)))
    status = getattr(c.lib, f"{c.prefix}_linearize")(_pointer(q), _pointer(v), _pointer(u), ctypes.byref(params),
                                                     _pointer(A), _pointer(B))
    return status, A.reshape(2 * n, 2 * n), B[:2 * n * m].reshape(2 * n, m)


def _c_derivatives(c, q, v, a, params):
    n = c.n
    dq, dv = np.zeros(n * n), np.zeros(n * n)
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    getattr(c.lib, f"{c.prefix}_inverse_dynamics_derivatives")(_pointer(q), _pointer(v), _pointer(a),
                                                               ctypes.byref(params), _pointer(dq), _pointer(dv))
    return dq.reshape(n, n), dv.reshape(n, n)


@pytest.mark.parametrize("name, source", _chains(), ids=lambda x: x if isinstance(x, str) else "")
def test_derivatives_equal_pinocchios(name, source, tmp_path):
    if isinstance(source, tuple):
        path = tmp_path / f"{name}.yaml"
        path.write_text(random_chain_description(*source))
    else:
        path = source
    equations = derive_for_code(load_spec(path))
    python, c = import_python(equations, tmp_path), CModel(equations, tmp_path)
    params = c.params()
    model = pinocchio_model(path)
    data = model.createData()
    rng = np.random.default_rng(21)
    n = model.nq
    for _ in range(5):
        q, v, a = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        pin.computeRNEADerivatives(model, data, q, v, a)
        dtau_dq, dtau_dv = np.array(data.dtau_dq), np.array(data.dtau_dv)
        # Pinocchio's model has no joint friction: ours adds F (the PUMA's viscous damping)
        h = 1e-6
        dF_dv = np.column_stack([(python.F(q, v + e) - python.F(q, v - e)) / (2 * h) for e in h * np.eye(n)])
        ours = python.inverse_dynamics_derivatives(q, v, a)
        assert np.allclose(ours[0], dtau_dq, rtol=1e-9, atol=1e-9)
        off = ~np.eye(n, dtype=bool)  # (joint friction is on the diagonal; its smoothed Coulomb part is steep)
        assert np.allclose(ours[1][off], dtau_dv[off], rtol=1e-9, atol=1e-9)
        assert np.allclose(np.diag(ours[1]) - np.diag(dF_dv), np.diag(dtau_dv), rtol=1e-5, atol=1e-5)
        c_dq, c_dv = _c_derivatives(c, q, v, a, params)
        assert np.allclose(c_dq, ours[0], rtol=1e-12, atol=1e-12) and np.allclose(c_dv, ours[1], rtol=1e-12, atol=1e-12)
        tau = rng.uniform(-5, 5, n)
        A, B = python.linearize(q, v, tau)
        if not np.any(python.F(q, v)):  # (the same dynamics as Pinocchio's)
            pin.computeABADerivatives(model, data, q, v, tau)
            assert np.allclose(A[n:, :n], data.ddq_dq, rtol=1e-8, atol=1e-8)
            assert np.allclose(A[n:, n:], data.ddq_dv, rtol=1e-8, atol=1e-8)
        status, A_c, B_c = _c_linearize(c, q, v, tau, params)
        assert status == 0 and np.allclose(A_c, A, rtol=1e-10, atol=1e-10) and np.allclose(B_c, B, rtol=1e-10, atol=1e-10)
        D = python.D(q)
        assert np.allclose(B[n:], np.linalg.solve(D, python.B(q)), rtol=1e-10, atol=1e-10) and not B[:n].any()


@pytest.mark.parametrize("path", ALL_SPECS, ids=lambda p: p.stem)
def test_linearize_equals_central_differences_of_forward_dynamics(path, tmp_path):
    equations = code_equations_of(path)
    module = import_python(equations, tmp_path)
    n, m = len(equations.model.coordinates), len(equations.model.inputs)
    values = {p.symbol.name: 1.3 for p in equations.model.parameters if p.default is None}
    rng = np.random.default_rng(4)
    q, v, u = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, m)
    A, B = module.linearize(q, v, u, values)
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, m)
    f = lambda x, w: np.concatenate([x[n:], module.forward_dynamics(x[:n], x[n:], w, values)])
    x, h = np.concatenate([q, v]), 1e-6
    numeric_A = np.column_stack([(f(x + e, u) - f(x - e, u)) / (2 * h) for e in h * np.eye(2 * n)])
    assert np.allclose(A, numeric_A, rtol=1e-5, atol=1e-6), np.abs(A - numeric_A).max()
    if m:
        numeric_B = np.column_stack([(f(x, u + e) - f(x, u - e)) / (2 * h) for e in h * np.eye(m)])
        assert np.allclose(B, numeric_B, rtol=1e-5, atol=1e-6)
