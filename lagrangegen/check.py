"""`lagrangegen check`: the structural properties of derived equations, each verified.

Symbolic where the normal form decides exactly (symmetry, skew-symmetry, G = dV/dq); numeric at
sampled states where a property is about values (positive definiteness, agreement with the
Euler-Lagrange equations computed the long way from L = T - V).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.trig import canonical

SAMPLES = 20


@dataclass(frozen=True)
class Finding:
    name: str
    ok: bool
    detail: str = ""


@dataclass(frozen=True)
class Report:
    degrees_of_freedom: int
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    actuated_rank: int  # rank of B at sampled states; < degrees_of_freedom means underactuated
    sampled_parameters: tuple[str, ...]  # parameters without default, given random values
    findings: tuple[Finding, ...]

    @property
    def ok(self) -> bool:
        return all(f.ok for f in self.findings)


def sample_parameters(equations: Equations, rng: np.random.Generator) -> tuple[dict, list[str]]:
    """Default values, and random positive ones for parameters that have no default."""
    values, sampled = {}, []
    for p in equations.model.parameters:
        if p.default is None:
            values[p.symbol] = float(rng.uniform(0.5, 2.0))
            sampled.append(p.symbol.name)
        else:
            values[p.symbol] = p.default
    return values, sampled


def check(equations: Equations) -> Report:
    model = equations.model
    n = len(model.coordinates)
    rng = np.random.default_rng(0)
    values, sampled = sample_parameters(equations, rng)
    states = rng.uniform(-np.pi, np.pi, size=(SAMPLES, 3, n))  # q, q', q'' per sample
    numeric = _Numeric(equations, values)
    findings = (
        _symmetric(equations.D),
        _positive_definite(numeric, states),
        _skew(equations),
        _gravity_gradient(equations),
        _euler_lagrange(equations, numeric, states),
    )
    rank = max((np.linalg.matrix_rank(numeric.B(s[0])) for s in states), default=0) if model.inputs else 0
    return Report(n, tuple(q.name for q in model.coordinates), tuple(u.symbol.name for u in model.inputs),
                  int(rank), tuple(sampled), findings)


class _Numeric:
    """The equations as numpy functions at fixed parameter values."""

    def __init__(self, equations: Equations, values: dict):
        model = equations.model
        q, qd = model.coordinates, model.velocities
        fixed = lambda m: sp.Matrix(m).xreplace(values)
        self.D = sp.lambdify([q], fixed(equations.D), "numpy")
        self.B = sp.lambdify([q], fixed(equations.B), "numpy")
        self.lhs = sp.lambdify([q, qd, _accelerations(q)], fixed(
            equations.D * sp.Matrix(_accelerations(q)) + equations.C * sp.Matrix(qd) + equations.G + equations.F),
            "numpy")
        self.euler_lagrange = sp.lambdify([q, qd, _accelerations(q)], fixed(_euler_lagrange_lhs(model)), "numpy")


def _accelerations(q) -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(s.name + "''", real=True) for s in q)


def _euler_lagrange_lhs(model) -> sp.Matrix:
    """d/dt(dL/dq') - dL/dq + dR/dq', straight from L = T - V."""
    q, qd, qdd = model.coordinates, model.velocities, _accelerations(model.coordinates)
    lagrangian = model.kinetic_energy() - model.potential
    rows = []
    for k in range(len(q)):
        momentum = sp.diff(lagrangian, qd[k])
        rate = sum(sp.diff(momentum, q[i]) * qd[i] + sp.diff(momentum, qd[i]) * qdd[i] for i in range(len(q)))
        rows.append(rate - sp.diff(lagrangian, q[k]) + sp.diff(model.dissipation, qd[k]))
    return sp.Matrix(rows)


def _symmetric(D: sp.Matrix) -> Finding:
    n = D.shape[0]
    bad = [(i + 1, j + 1) for i in range(n) for j in range(i) if sp.expand(D[i, j] - D[j, i]) != 0]
    return Finding("D symmetric", not bad, f"asymmetric entries {bad}" if bad else "")


def _positive_definite(numeric: _Numeric, states) -> Finding:
    for state in states:
        eigenvalues = np.linalg.eigvalsh(np.asarray(numeric.D(state[0]), dtype=float))
        if eigenvalues.min() <= 1e-12 * max(1.0, abs(eigenvalues).max()):
            return Finding(f"D positive definite at {len(states)} sampled states", False,
                           f"at q = {np.round(state[0], 4).tolist()} the smallest eigenvalue is {eigenvalues.min():.6g}")
    return Finding(f"D positive definite at {len(states)} sampled states", True)


def _skew(equations: Equations) -> Finding:
    model = equations.model
    D, C = equations.D, equations.C
    n = D.shape[0]
    D_dot = sum((D.diff(q) * v for q, v in zip(model.coordinates, model.velocities)), sp.zeros(n, n))
    N = D_dot - 2 * C
    bad = [(i + 1, j + 1) for i in range(n) for j in range(i, n) if canonical(N[i, j] + N[j, i]) != 0]
    return Finding("dD/dt - 2C skew-symmetric", not bad, f"N + N^T is not zero at {bad}" if bad else "")


def _gravity_gradient(equations: Equations) -> Finding:
    model = equations.model
    bad = [k + 1 for k, q in enumerate(model.coordinates)
           if canonical(equations.G[k] - sp.diff(model.potential, q)) != 0]
    return Finding("G = dV/dq", not bad, f"differs in rows {bad}" if bad else "")


def _euler_lagrange(equations: Equations, numeric: _Numeric, states) -> Finding:
    name = f"D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq' at {len(states)} sampled states"
    for q, qd, qdd in states:
        ours = np.asarray(numeric.lhs(q, qd, qdd), dtype=float).ravel()
        reference = np.asarray(numeric.euler_lagrange(q, qd, qdd), dtype=float).ravel()
        error = np.abs(ours - reference).max()
        if error > 1e-9 * max(1.0, np.abs(reference).max()):
            return Finding(name, False, f"differs by {error:.3g} at q = {np.round(q, 4).tolist()}")
    return Finding(name, True)
