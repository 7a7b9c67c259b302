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
from lagrangegen.derivation import Equations
from lagrangegen.derivation.equations import coriolis_is_expanded
from lagrangegen.model.free_flyer import NV_BASE, QUATERNION, rate_map
from lagrangegen.numeric import Program
from lagrangegen.progress import no_progress
from lagrangegen.trig import canonical

SAMPLES = 20
STEP = 1e-5  # of the central differences
TOLERANCE = 1e-6  # of a numeric comparison, relative to the larger of 1 and the values compared


@dataclass(frozen=True)
class Samples:
    """The states the numeric findings are checked at: q (P x NQ), v and v' (P x NV each; v is q'
    but for a free-flyer's, whose quaternion is drawn unit)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def __len__(self) -> int:
        return len(self.q)


def sampled_states(model, rng: np.random.Generator, count: int = SAMPLES) -> Samples:
    """Uniform in [-pi, pi] each (the free-flyer's quaternion then made unit)."""
    nq, nv = len(model.coordinates), len(model.velocities)
    if model.free_flyer is None:
        q, qd, qdd = np.moveaxis(rng.uniform(-np.pi, np.pi, size=(count, 3, nv)), 1, 0)  # (as check always drew them)
        return Samples(q, qd, qdd)
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, size=(count, size)) for size in (nq, nv, nv))
    q[:, QUATERNION] /= np.linalg.norm(q[:, QUATERNION], axis=1, keepdims=True)
    return Samples(q, qd, qdd)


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
    multipliers: tuple[str, ...] = ()  # a constrained system's (its degrees of freedom: n - rank A)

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


def check(equations: Equations, step=no_progress) -> Report:
    model = equations.model
    rng = np.random.default_rng(0)
    values, sampled = sample_parameters(equations, rng)
    step("compiling the equations for numbers")
    states = sampled_states(model, rng)
    numeric = _Numeric(equations, values)
    freedom, constrained = numeric.n, []
    if model.constraints:  # D need be positive definite only where the constraints let the system move
        freedom, constrained = _constrained(equations, numeric, values, states)
        inertia = [lambda finding=finding: Finding(*finding) for finding in constrained]
    else:
        inertia = [lambda: _positive_definite(numeric, states, list(model.rate_names()))]
    properties = (
        lambda: _real_values(equations, values, states),
        lambda: _physical_inertias(equations, values, sampled, states),
        lambda: _symmetric(equations, numeric, states),
        *inertia,
        lambda: _skew(equations, numeric, states),
        lambda: _gravity_gradient(equations, numeric, states),
        lambda: _euler_lagrange(numeric, states),
    )
    findings = []
    with np.errstate(all="ignore"):  # a value that is not real is a finding, not a warning
        for k, finding in enumerate(properties):
            step("checking properties", k, len(properties))
            findings.append(finding())
        rank = _input_rank(numeric, states) if model.inputs else 0
    shown = tuple(q.name for q in model.coordinates) if model.free_flyer is None else model.rate_names()
    return Report(freedom, shown, tuple(u.symbol.name for u in model.inputs),
                  int(min(rank, freedom)), tuple(sampled), tuple(findings),
                  tuple(r.multiplier.name for r in model.constraints))


def _constrained(equations: Equations, numeric, values: dict, states) -> tuple[int, list[tuple[str, bool, str]]]:
    """(the degrees of freedom, the constraint findings) at states assembled from the samples."""
    from lagrangegen.check_constraints import assembled_states, energy_balance, null_space_inertia, rank_findings

    model = equations.model
    multipliers = [r.multiplier.name for r in model.constraints]
    with np.errstate(all="ignore"):
        found = assembled_states(equations, values, states.q, states.qd)
    if not len(found.q):
        return len(model.coordinates) - len(multipliers), [(
            "constraints satisfiable", False, f"no configuration satisfies the constraints near {len(states)} random "
                                              f"guesses (the smallest residual left: {found.residual:.3g})")]
    freedom, findings = rank_findings(found, multipliers)
    findings.append(null_space_inertia(found, numeric.at(found.q).D))
    if freedom == len(model.coordinates) - len(multipliers):  # (the KKT system needs A of full rank)
        findings.append(energy_balance(equations, values, found, numeric, TOLERANCE))
    return freedom, findings


def _symbolic(equations: Equations) -> bool:
    """Whether a property is decided on the entries themselves (the expanded formulation's
    normal form decides exactly); else numerically at the sampled states (the recursive one,
    whose entries written out can be millions of terms)."""
    return equations.formulation == "expanded"


def _input_rank(numeric, states) -> int:
    ranks = [np.linalg.matrix_rank(B) for B in numeric.at(states.q).B if np.all(np.isfinite(B))]
    return max(ranks, default=0)


def _as_doubles(expr):
    """Integers beyond 2**53 and fractions of them as floats (numpy's functions refuse Python's
    big integers, and Python prints none of more than 4,300 digits), and the infinities sympy
    leaves where a value is undefined at the parameters as NaN (which the findings report;
    lambdify cannot print sympy's complex infinity)."""
    big = {n: sp.Float(n, 17) for n in expr.atoms(sp.Rational) if max(abs(n.p), n.q) > 2**53}
    big.update({s: sp.nan for s in (sp.zoo, sp.oo, -sp.oo) if expr.has(s)})
    return expr.xreplace(big) if big else expr


@dataclass(frozen=True)
class _Values:
    """The equations and energies at P states: D, C (P, n, n), G, F, friction (P, n), B (P, n, m), V, R (P,)."""

    D: np.ndarray
    C: np.ndarray
    G: np.ndarray
    F: np.ndarray
    B: np.ndarray
    V: np.ndarray
    R: np.ndarray
    friction: np.ndarray


BATCH = 1024  # states evaluated at once by _Numeric.at


class _Numeric:
    """The equations, and the energies they come from, as one numeric program (numeric.Program)
    at fixed parameters, evaluated at many states at once."""

    def __init__(self, equations: Equations, values: dict):
        model, engine = equations.model, equations.engine
        self.n, self.m = len(model.velocities), len(model.inputs)  # (NV: a free-flyer's q has one more)
        self.free_flyer = model.free_flyer is not None
        potential = to_engine(model.potential) + model.weights
        outputs = ([*engine.D, *engine.C, *engine.G, *engine.F, *engine.B, potential, to_engine(model.dissipation)]
                   + [to_engine(f) for f in model.friction])
        self.program = Program([*model.coordinates, *model.velocities], outputs, engine.intermediates, values)

    def at(self, q, qd=None) -> _Values:
        """The values at the states q[p], qd[p] (P x NQ, P x NV; v = 0 if not given)."""
        q = np.atleast_2d(q)
        qd = np.zeros((len(q), self.n)) if qd is None else np.atleast_2d(qd)
        points = np.concatenate([q, qd], axis=1)
        # in batches: every intermediate is an array over the states, all alive until the end
        out = np.concatenate([self.program(points[k:k + BATCH].T).T for k in range(0, len(points), BATCH)])
        n, m, P = self.n, self.m, len(q)
        sizes = [n * n, n * n, n, n, n * m, 1, 1, n]
        parts = np.split(out, np.cumsum(sizes)[:-1], axis=1)
        shapes = [(P, n, n), (P, n, n), (P, n), (P, n), (P, n, m), (P,), (P,), (P, n)]
        return _Values(*(part.reshape(shape) for part, shape in zip(parts, shapes)))

    def rate(self, q, qd) -> np.ndarray:
        """q' at the velocities qd (P x NQ): qd itself but for a free-flyer's (free_flyer.rate_map)."""
        if not self.free_flyer:
            return qd
        return np.concatenate([np.einsum("pij,pj->pi", rate_map(q), qd[:, :NV_BASE]), qd[:, NV_BASE:]], axis=1)

    def inertia_rates(self, q, qd) -> np.ndarray:
        """dD/dt = sum dD/dq_i q'_i: D's derivative along q', by a central difference (P x n x n)."""
        step = STEP / np.maximum(1.0, np.abs(qd).max(axis=1, keepdims=True))
        rate = self.rate(q, qd)
        ahead, behind = self.at(q + step * rate).D, self.at(q - step * rate).D
        return (ahead - behind) / (2 * step[:, :, None])

    def gradients(self, q, qd):
        """(dV/dq, dR/dq' (P x n each), [dD/dq_i] (n of P x n x n)) by central differences; for a
        free-flyer, along each velocity's direction of motion (q' = W e_i: X_i V, X_i D)."""
        positions, rates = [], []  # per direction: ahead and behind in q, then in q' (one evaluation of all)
        for e in STEP * np.eye(self.n):
            along = self.rate(q, np.broadcast_to(e, (len(q), self.n)))
            positions += [q + along, q - along, q, q]
            rates += [qd, qd, qd + e, qd - e]
        values = self.at(np.concatenate(positions), np.concatenate(rates))
        P = len(q)
        part = lambda array, i, k: array[(4 * i + k) * P:(4 * i + k + 1) * P]
        grad_V = [(part(values.V, i, 0) - part(values.V, i, 1)) / (2 * STEP) for i in range(self.n)]
        dD = [(part(values.D, i, 0) - part(values.D, i, 1)) / (2 * STEP) for i in range(self.n)]
        grad_R = [(part(values.R, i, 2) - part(values.R, i, 3)) / (2 * STEP) for i in range(self.n)]
        return np.stack(grad_V, axis=1), np.stack(grad_R, axis=1), dD

    def euler_lagrange(self, q, qd, qdd):
        """d/dt(dT/dq') - dT/dq + dV/dq + dR/dq' + friction (P x n), with T = q'^T D q' / 2, by
        central differences of D, V and R only: independent of the derived C and G. A free-flyer's
        velocities are no coordinate's rates: these are then Hamel's equations (Kirchhoff's for
        its six), the derivatives along each velocity's motion and, on the base's rows, with
        (p, h) = D v's first six, the terms w x p and w x h + v x p of its body-axes velocities."""
        grad_V, grad_R, dD = self.gradients(q, qd)
        here = self.at(q, qd)
        D_dot = sum(d * v[:, None, None] for d, v in zip(dD, qd.T))
        dT_dq = np.stack([np.einsum("pi,pij,pj->p", qd, d, qd) / 2 for d in dD], axis=1)
        out = (np.einsum("pij,pj->pi", here.D, qdd) + np.einsum("pij,pj->pi", D_dot, qd) - dT_dq + grad_V + grad_R
               + here.friction)
        if self.free_flyer:
            momentum = np.einsum("pij,pj->pi", here.D, qd)
            p, h, linear, angular = momentum[:, :3], momentum[:, 3:6], qd[:, :3], qd[:, 3:6]
            out[:, :3] += np.cross(angular, p)
            out[:, 3:6] += np.cross(angular, h) + np.cross(linear, p)
        return out


def _real_values(equations: Equations, values: dict, states) -> Finding:
    """The masses, inertias and positions that move with the state are real and finite at the
    sampled states (the others were checked when the description was read)."""
    model = equations.model
    name = f"masses, inertias and positions real and finite at {len(states)} sampled states"
    for located in model.moving_values:
        function = sp.lambdify([model.coordinates, model.velocities], _as_doubles(located.value.xreplace(values)),
                               "numpy")
        for q, qd in zip(states.q, states.qd):
            try:
                value = complex(function(q, qd))
            except (ValueError, TypeError, ZeroDivisionError, OverflowError):
                value = complex("nan")
            if not (np.isfinite(value.real) and value.imag == 0):
                return Finding(name, False, f"{located.what} ({located.where}) is {value.real if value.imag == 0 else value}"
                                            f" at q = {np.round(q, 4).tolist()}")
    return Finding(name, True)


def _rotational_inertias(model) -> dict[str, tuple]:
    """Each body's and link's (mass, rotational inertia about its centre of mass: 1 x 1 or 3 x 3),
    by name, in the algebra engine."""
    found = {}
    for body in model.bodies:
        if body.inertia is not None:
            found[body.name] = (body.mass, body.inertia)
    for joint in model.joints or ():
        mass, moment, about_origin = joint.inertia
        if joint.name in found:
            continue
        # about the centre of mass: J_c = J_o - (|h|^2 1 - h h^T) / m with h = m c (parallel axes)
        shift = ((moment.T * moment)[0, 0] * E.eye(3) - moment * moment.T) / mass if mass != 0 else E.zeros(3, 3)
        found[joint.name] = (mass, about_origin - shift)
    return found


def _physical_inertias(equations: Equations, values: dict, sampled: list[str], states) -> Finding:
    """Every rotational inertia is one a rigid body can have: its principal moments about the
    centre of mass are not negative and each is at most the sum of the other two (the triangle
    inequality); a planar one is not negative. D can be positive definite with a body that breaks
    these (an axis no joint turns about hides its moment): so they are checked on their own, where
    the description gives their values (not at parameters `sampled` for want of a default)."""
    model = equations.model
    name = "inertias physical (principal moments >= 0, each at most the sum of the other two)"
    unknown = {to_engine(p.symbol) for p in model.parameters if p.symbol.name in sampled}
    inertias = {body: (mass, inertia) for body, (mass, inertia) in _rotational_inertias(model).items()
                if not any(set(to_engine(e).free_symbols) & unknown for e in inertia)}
    if not inertias:
        return Finding(name, True)
    entries = [entry for _, inertia in inertias.values() for entry in inertia]
    program = Program([*model.coordinates], entries, equations.engine.intermediates, values)
    at = program(states.q[:3].T).T  # three sampled configurations
    coordinates = {to_engine(q) for q in model.coordinates}
    moving = any(set(to_engine(e).free_symbols) & coordinates for e in entries)
    for q, row in zip(states.q[:3], at):
        start = 0
        for body, (_, inertia) in inertias.items():
            size = inertia.shape[0]
            tensor = row[start:start + size * size].reshape(size, size)
            start += size * size
            if not np.all(np.isfinite(tensor)):
                continue  # (the real-and-finite finding says so)
            moments = np.linalg.eigvalsh((tensor + tensor.T) / 2)
            slack = 1e-9 * max(np.abs(moments).max(), 1e-300)
            shown = ", ".join(f"{m:.6g}" for m in moments)
            where = f" at q = {np.round(q, 4).tolist()}" if moving else ""
            if moments.min() < -slack:
                return Finding(name, False, f"{body!r}: a principal moment is negative ({shown}){where}")
            if size == 3 and moments[2] > moments[0] + moments[1] + slack:
                return Finding(name, False, f"{body!r}: the principal moment {moments[2]:.6g} is larger than the sum "
                                            f"of the other two ({moments[0]:.6g} + {moments[1]:.6g}): no rigid body "
                                            f"has such an inertia{where}")
    return Finding(name, True)


def _symmetric(equations: Equations, numeric: _Numeric, states) -> Finding:
    if _symbolic(equations):
        D = equations.D
        n = D.shape[0]
        bad = [(i + 1, j + 1) for i in range(n) for j in range(i) if sp.expand(D[i, j] - D[j, i]) != 0]
        return Finding("D symmetric", not bad, f"asymmetric entries {bad}" if bad else "")
    name = f"D symmetric at {len(states)} sampled states"
    D = numeric.at(states.q).D
    asymmetry = np.abs(D - D.transpose(0, 2, 1)).max(axis=0)
    bad = [(i + 1, j + 1) for i in range(numeric.n) for j in range(i)
           if not asymmetry[i, j] <= TOLERANCE * max(1.0, np.abs(D).max())]
    return Finding(name, not bad, f"asymmetric entries {bad}" if bad else "")


def _positive_definite(numeric: _Numeric, states, rates: list[str]) -> Finding:
    """(`rates`: the velocities' names, Model.rate_names)"""
    name = f"D positive definite at {len(states)} sampled states"
    for q, D in zip(states.q, numeric.at(states.q).D):
        if not np.all(np.isfinite(D)):
            return Finding(name, False, f"at q = {np.round(q, 4).tolist()} D is not finite")
        eigenvalues, vectors = np.linalg.eigh(D)
        largest = max(1.0, abs(eigenvalues).max())
        if eigenvalues[0] <= 1e-12 * largest:
            where = f"at q = {np.round(q, 4).tolist()} the smallest eigenvalue is {eigenvalues[0]:.6g}"
            if eigenvalues[0] >= -1e-12 * largest:  # semi-definite: say which motion carries no inertia
                moving = [(c, v) for c, v in zip(rates, vectors[:, 0]) if abs(v) > 0.1]
                first = np.sign(moving[0][1])  # (an eigenvector's sign is arbitrary: the first term positive)
                motion = f"{abs(moving[0][1]):.3g} {moving[0][0]}" + "".join(
                    f" {'-' if v * first < 0 else '+'} {abs(v):.3g} {c}" for c, v in moving[1:])
                where += (f": D is singular, {moving[0][0].removesuffix(chr(39))} moves no mass or inertia"
                          if len(moving) == 1 else
                          f": D is singular, the motion {motion} moves no mass or inertia")
            return Finding(name, False, where)
    return Finding(name, True)


def _skew(equations: Equations, numeric: _Numeric, states) -> Finding:
    """Symbolically, in the normal form; numerically where C is not expanded."""
    model = equations.model
    n = numeric.n
    name = "dD/dt - 2C skew-symmetric"
    D, C = equations.engine.D, equations.engine.C
    if _symbolic(equations) and coriolis_is_expanded(D):
        q, qd = [to_engine(s) for s in model.coordinates], [to_engine(s) for s in model.velocities]
        D_dot = E.zeros(n, n)
        for x, v in zip(q, qd):
            D_dot += D.diff(x) * v
        N = D_dot - 2 * C
        bad = [(i + 1, j + 1) for i in range(n) for j in range(i, n) if canonical(N[i, j] + N[j, i]) != 0]
        return Finding(name, not bad, f"N + N^T is not zero at {bad}" if bad else "")
    q, qd = states.q, states.qd
    D_dot = numeric.inertia_rates(q, qd)
    N = D_dot - 2 * numeric.at(q, qd).C
    for p in range(len(q)):
        error = np.abs(N[p] + N[p].T).max()
        if not error <= TOLERANCE * max(1.0, np.abs(D_dot[p]).max()):  # a NaN fails too
            return Finding(name + f" at {len(states)} sampled states", False,
                           f"|N + N^T| = {error:.3g} at q = {np.round(q[p], 4).tolist()}")
    return Finding(name + f" at {len(states)} sampled states", True)


def _gravity_gradient(equations: Equations, numeric: _Numeric, states) -> Finding:
    model = equations.model
    if _symbolic(equations):
        potential = to_engine(model.total_potential)
        bad = [k + 1 for k, q in enumerate(model.coordinates)
               if canonical(equations.engine.G[k] - potential.diff(to_engine(q))) != 0]
        return Finding("G = dV/dq", not bad, f"differs in rows {bad}" if bad else "")
    q = states.q
    G = numeric.at(q).G
    grad_V = numeric.gradients(q, np.zeros((len(q), numeric.n)))[0]
    scale = np.maximum(1.0, np.abs(grad_V).max(axis=1, keepdims=True))
    error = np.abs(G - grad_V) / scale
    bad = [k + 1 for k in range(numeric.n) if not np.all(error[:, k] <= TOLERANCE)]
    gradient = "G = dV/dq" if not numeric.free_flyer else "G = V's derivative along each velocity's motion"
    return Finding(f"{gradient} at {len(states)} sampled states", not bad, f"differs in rows {bad}" if bad else "")


def _euler_lagrange(numeric: _Numeric, states) -> Finding:
    name = (f"D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq' at {len(states)} sampled states"
            if not numeric.free_flyer else
            f"D v' + C v + G + F equals Hamel's equations of L = T - V and R (in v) at {len(states)} sampled states")
    q, qd, qdd = states.q, states.qd, states.qdd
    here = numeric.at(q, qd)
    ours = (np.einsum("pij,pj->pi", here.D, qdd) + np.einsum("pij,pj->pi", here.C, qd) + here.G + here.F)
    reference = numeric.euler_lagrange(q, qd, qdd)
    for p in range(len(q)):
        error = np.abs(ours[p] - reference[p]).max()
        if not error <= TOLERANCE * max(1.0, np.abs(reference[p]).max()):  # a NaN fails too
            return Finding(name, False, f"differs by {error:.3g} at q = {np.round(q[p], 4).tolist()}")
    return Finding(name, True)
