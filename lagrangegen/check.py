"""`lagrangegen check`: the structural properties of derived equations, each verified.

Symbolic where the normal form decides exactly (symmetry, skew-symmetry, G = dV/dq); numeric at
sampled states where a property is about values (positive definiteness, agreement with the
Euler-Lagrange equations computed the long way from L = T - V).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lagrangegen.algebra import E, to_engine
from lagrangegen.derive import Equations
from lagrangegen.derive.equations import coriolis_is_expanded
from lagrangegen.model.namespace import acceleration_symbol
from lagrangegen.trig import canonical

SAMPLES = 20
STEP = 1e-5  # of the central differences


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
    with np.errstate(all="ignore"):  # a value that is not real is a finding, not a warning
        findings = (
            _real_values(equations, values, states),
            _symmetric(equations.D),
            _positive_definite(numeric, states),
            _skew(equations, numeric, states),
            _gravity_gradient(equations),
            _euler_lagrange(equations, numeric, states),
        )
        rank = _input_rank(numeric, states) if model.inputs else 0
    return Report(n, tuple(q.name for q in model.coordinates), tuple(u.symbol.name for u in model.inputs),
                  int(rank), tuple(sampled), findings)


def _input_rank(numeric, states) -> int:
    ranks = [np.linalg.matrix_rank(B) for B in (np.asarray(numeric.B(s[0]), dtype=float) for s in states)
             if np.all(np.isfinite(B))]
    return max(ranks, default=0)


def _as_doubles(expr):
    """Integers beyond 2**53 and fractions of them as floats (numpy's functions refuse Python's
    big integers, and Python prints none of more than 4,300 digits), and the infinities sympy
    leaves where a value is undefined at the parameters as NaN (which the findings report;
    lambdify cannot print sympy's complex infinity)."""
    big = {n: sp.Float(n, 17) for n in expr.atoms(sp.Rational) if max(abs(n.p), n.q) > 2**53}
    big.update({s: sp.nan for s in (sp.zoo, sp.oo, -sp.oo) if expr.has(s)})
    return expr.xreplace(big) if big else expr


class _Numeric:
    """The equations, and the energies they come from, as numpy functions at fixed parameters."""

    def __init__(self, equations: Equations, values: dict):
        model = equations.model
        self.values = values
        q, qd = model.coordinates, model.velocities
        qdd = tuple(acceleration_symbol(s) for s in q)
        fixed = lambda m: _as_doubles(sp.Matrix(m).xreplace(values))
        self.D = sp.lambdify([q], fixed(equations.D), "numpy", cse=True)
        self.B = sp.lambdify([q], fixed(equations.B), "numpy", cse=True)
        self.lhs = sp.lambdify([q, qd, qdd], fixed(
            equations.D * sp.Matrix(qdd) + equations.C * sp.Matrix(qd) + equations.G + equations.F),
            "numpy", cse=True)
        self.V = sp.lambdify([q], fixed(sp.Matrix([model.total_potential])), "numpy", cse=True)
        self.R = sp.lambdify([q, qd], fixed(sp.Matrix([model.dissipation])), "numpy", cse=True)
        self.friction = sp.lambdify([q, qd], fixed(sp.Matrix(model.friction)), "numpy", cse=True)

    def inertia(self, q) -> np.ndarray:
        return np.asarray(self.D(q), dtype=float)

    def inertia_derivatives(self, q) -> list[np.ndarray]:
        """[dD/dq_i] by central differences."""
        steps = STEP * np.eye(len(q))
        return [(self.inertia(q + e) - self.inertia(q - e)) / (2 * STEP) for e in steps]

    def euler_lagrange(self, q, qd, qdd):
        """d/dt(dT/dq') - dT/dq + dV/dq + dR/dq' + friction, with T = q'^T D q' / 2, by central
        differences of D, V and R only: independent of the derived C and G."""
        dD = self.inertia_derivatives(q)
        steps = STEP * np.eye(len(q))
        grad_V = np.array([float(self.V(q + e)[0][0]) - float(self.V(q - e)[0][0]) for e in steps]) / (2 * STEP)
        grad_R = np.array([float(self.R(q, qd + e)[0][0]) - float(self.R(q, qd - e)[0][0]) for e in steps]) / (2 * STEP)
        D_dot = sum(d * v for d, v in zip(dD, qd))
        dT_dq = np.array([qd @ d @ qd / 2 for d in dD])
        friction = np.asarray(self.friction(q, qd), dtype=float).ravel()
        return self.inertia(q) @ qdd + D_dot @ qd - dT_dq + grad_V + grad_R + friction


def _real_values(equations: Equations, values: dict, states) -> Finding:
    """The masses, inertias and positions that move with the state are real and finite at the
    sampled states (the others were checked when the description was read)."""
    model = equations.model
    name = f"masses, inertias and positions real and finite at {len(states)} sampled states"
    for located in model.moving_values:
        function = sp.lambdify([model.coordinates, model.velocities], _as_doubles(located.value.xreplace(values)),
                               "numpy")
        for q, qd, _ in states:
            try:
                value = complex(function(q, qd))
            except (ValueError, TypeError, ZeroDivisionError, OverflowError):
                value = complex("nan")
            if not (np.isfinite(value.real) and value.imag == 0):
                return Finding(name, False, f"{located.what} ({located.where}) is {value.real if value.imag == 0 else value}"
                                            f" at q = {np.round(q, 4).tolist()}")
    return Finding(name, True)


def _symmetric(D: sp.Matrix) -> Finding:
    n = D.shape[0]
    bad = [(i + 1, j + 1) for i in range(n) for j in range(i) if sp.expand(D[i, j] - D[j, i]) != 0]
    return Finding("D symmetric", not bad, f"asymmetric entries {bad}" if bad else "")


def _positive_definite(numeric: _Numeric, states) -> Finding:
    for state in states:
        D = numeric.inertia(state[0])
        if not np.all(np.isfinite(D)):
            return Finding(f"D positive definite at {len(states)} sampled states", False,
                           f"at q = {np.round(state[0], 4).tolist()} D is not finite")
        eigenvalues = np.linalg.eigvalsh(D)
        if eigenvalues.min() <= 1e-12 * max(1.0, abs(eigenvalues).max()):
            return Finding(f"D positive definite at {len(states)} sampled states", False,
                           f"at q = {np.round(state[0], 4).tolist()} the smallest eigenvalue is {eigenvalues.min():.6g}")
    return Finding(f"D positive definite at {len(states)} sampled states", True)


def _skew(equations: Equations, numeric: _Numeric, states) -> Finding:
    """Symbolically, in the normal form; numerically where D is too large to expand C."""
    model = equations.model
    n = equations.D.shape[0]
    name = "dD/dt - 2C skew-symmetric"
    q, qd = [to_engine(s) for s in model.coordinates], [to_engine(s) for s in model.velocities]
    D, C = equations.engine.D, equations.engine.C
    if model.expanded and coriolis_is_expanded(D):
        D_dot = E.zeros(n, n)
        for x, v in zip(q, qd):
            D_dot += D.diff(x) * v
        N = D_dot - 2 * C
        bad = [(i + 1, j + 1) for i in range(n) for j in range(i, n) if canonical(N[i, j] + N[j, i]) != 0]
        return Finding(name, not bad, f"N + N^T is not zero at {bad}" if bad else "")
    C_numeric = sp.lambdify([model.coordinates, model.velocities], _as_doubles(equations.C.xreplace(numeric.values)),
                            "numpy", cse=True)
    for q_value, qd_value, _ in states:
        D_dot = sum(d * v for d, v in zip(numeric.inertia_derivatives(q_value), qd_value))
        N = D_dot - 2 * np.asarray(C_numeric(q_value, qd_value), dtype=float)
        if not np.abs(N + N.T).max() <= 1e-6 * max(1.0, np.abs(D_dot).max()):  # a NaN fails too
            return Finding(name + f" at {len(states)} sampled states", False,
                           f"|N + N^T| = {np.abs(N + N.T).max():.3g} at q = {np.round(q_value, 4).tolist()}")
    return Finding(name + f" at {len(states)} sampled states", True)


def _gravity_gradient(equations: Equations) -> Finding:
    model = equations.model
    potential = to_engine(model.total_potential)
    bad = [k + 1 for k, q in enumerate(model.coordinates)
           if canonical(equations.engine.G[k] - potential.diff(to_engine(q))) != 0]
    return Finding("G = dV/dq", not bad, f"differs in rows {bad}" if bad else "")


def _euler_lagrange(equations: Equations, numeric: _Numeric, states) -> Finding:
    name = f"D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq' at {len(states)} sampled states"
    for q, qd, qdd in states:
        ours = np.asarray(numeric.lhs(q, qd, qdd), dtype=float).ravel()
        reference = numeric.euler_lagrange(q, qd, qdd)
        error = np.abs(ours - reference).max()
        if not error <= 1e-6 * max(1.0, np.abs(reference).max()):  # a NaN fails too
            return Finding(name, False, f"differs by {error:.3g} at q = {np.round(q, 4).tolist()}")
    return Finding(name, True)
