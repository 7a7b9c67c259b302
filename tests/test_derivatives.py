"""Derivatives (issue 15, item 5): inverse_dynamics_derivatives against Pinocchio's
computeRNEADerivatives, linearize against computeABADerivatives on chains in both DH conventions,
in Python and C; and linearize against central differences of the generated forward dynamics for
every spec (explicit bodies, friction, springs, position-dependent inputs)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import generated_and_pinocchio, pinocchio_chains, sweep, ALL_SPECS, SPECS, code_equations_of
from generated import CModel, import_python

pin = pytest.importorskip("pinocchio")


def c_linearize(c: CModel, q, qd, u, params):
    """(status, A, B) from the generated C."""
    n, m = c.n, c.m
    status, (A, B) = c.outputs("linearize", [q, qd, u if m else np.zeros(1)], (4 * n * n, 2 * n * max(m, 1)), params)
    return status, A.reshape(2 * n, 2 * n), B[:2 * n * m].reshape(2 * n, m)


def c_inverse_dynamics_derivatives(c: CModel, q, qd, qdd, params):
    n = c.n
    _, (dq, dqd) = c.outputs("inverse_dynamics_derivatives", [q, qd, qdd], (n * n, n * n), params)
    return dq.reshape(n, n), dqd.reshape(n, n)


@pytest.mark.parametrize("name, source", pinocchio_chains((10, 11)), ids=lambda x: x if isinstance(x, str) else "")
def test_derivatives_equal_pinocchios(name, source, tmp_path):
    python, c, model, data = generated_and_pinocchio(name, source, tmp_path)
    params = c.params()
    n = model.nq
    rng = np.random.default_rng(12)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        dq, dqd, _ = pin.computeRNEADerivatives(model, data, q, qd, qdd)
        friction = python.F(q, qd)  # (Pinocchio has none: its derivatives in q are ours)
        ours = python.inverse_dynamics_derivatives(q, qd, qdd)
        assert np.allclose(ours[0], dq, rtol=1e-9, atol=1e-9)
        h = 1e-6  # the viscous part of F in q', by differences (F is linear in it, the Coulomb part constant)
        friction_rate = np.array([(python.F(q, qd + h * e) - python.F(q, qd - h * e)) / (2 * h) for e in np.eye(n)]).T
        assert np.allclose(ours[1], dqd + friction_rate, rtol=1e-8, atol=1e-8)
        for got, want in zip(c_inverse_dynamics_derivatives(c, q, qd, qdd, params), ours):
            assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
        u = rng.uniform(-5, 5, n)
        pin.computeABADerivatives(model, data, q, qd, u - friction)
        A, B = python.linearize(q, qd, u)
        assert np.allclose(A[:n, n:], np.eye(n)) and not A[:n, :n].any() and not B[:n].any()
        assert np.allclose(A[n:, :n], data.ddq_dq, rtol=1e-8, atol=1e-8)
        Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T  # (its upper triangle is set)
        assert np.allclose(B[n:], Minv, rtol=1e-8, atol=1e-8)
        status, A_c, B_c = c_linearize(c, q, qd, u, params)
        assert status == 0 and np.allclose(A_c, A, rtol=1e-10, atol=1e-10) and np.allclose(B_c, B, rtol=1e-10, atol=1e-10)
    batch = rng.uniform(-1, 1, (3, n))
    A, B = python.linearize(batch, batch, batch[:, :len(python.INPUTS)])
    assert A.shape == (3, 2 * n, 2 * n) and np.allclose(A[1], python.linearize(batch[1], batch[1], batch[1])[0])


@pytest.mark.parametrize("path", sweep(ALL_SPECS, left_out={"panda", "rx90"}), ids=lambda p: p.stem)
def test_linearize_is_the_derivative_of_the_forward_dynamics(path, tmp_path):
    equations = code_equations_of(path)
    python, c = import_python(equations, tmp_path), CModel(equations, tmp_path)
    n, m = len(equations.model.coordinates), len(equations.model.inputs)
    missing = {p.symbol.name: 1.3 for p in equations.model.parameters if p.default is None}
    params = c.params(missing)
    rng = np.random.default_rng(13)
    f = lambda x, u: python.state_derivative(0.0, x, u, missing)
    h = 1e-6
    for _ in range(3):
        x, u = rng.uniform(-1, 1, 2 * n), rng.uniform(-1, 1, m)
        x[n:] += np.sign(x[n:]) * 0.2  # away from q' = 0, where Coulomb friction jumps
        A, B = python.linearize(x[:n], x[n:], u, missing)
        A_diff = np.array([(f(x + h * e, u) - f(x - h * e, u)) / (2 * h) for e in np.eye(2 * n)]).T
        assert np.allclose(A, A_diff, rtol=1e-6, atol=1e-6)
        if m:
            B_diff = np.array([(f(x, u + h * e) - f(x, u - h * e)) / (2 * h) for e in np.eye(m)]).T
            assert np.allclose(B, B_diff, rtol=1e-6, atol=1e-6)
        status, A_c, B_c = c_linearize(c, x[:n], x[n:], u, params)
        assert status == 0 and np.allclose(A_c, A, rtol=1e-10, atol=1e-10) and np.allclose(B_c, B, rtol=1e-10, atol=1e-10)


def test_linearize_refuses_where_D_is_not_positive_definite(tmp_path):
    equations = code_equations_of(SPECS / "two_link_planar.yaml")
    python, c = import_python(equations, tmp_path), CModel(equations, tmp_path)
    bad = {"m1": -5.0, "m2": -5.0, "I1": -1.0, "I2": -1.0}
    with pytest.raises(ValueError, match="not positive definite"):
        python.linearize([0.1, 0.2], [0, 0], [0, 0], bad)
    status, _, _ = c_linearize(c, [0.1, 0.2], [0, 0], [0, 0], c.params(bad))
    assert status == -1
