"""`check` of a constrained system: its states found by assembly (Newton from random guesses onto
phi(q, 0) = 0, velocities onto A q' + b = 0), then at each: the rank of A (the degrees of freedom
are n minus it), rows that depend on others (redundant constraints, named), configurations where
the rank drops, and D positive definite on the null space of A (the motions the constraints
allow: a constrained system may have a singular D), all numeric at the default parameters, t = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lagrangegen.model.constraints import TIME, constraint_outputs
from lagrangegen.numeric import Program

ITERATIONS = 100
MAX_STEP = 0.5  # of a Newton step in any coordinate
RESIDUAL = 1e-11  # of an assembled configuration's holonomic equations
RANK = 1e-9  # a singular value below this times the largest counts as zero


@dataclass(frozen=True)
class ConstrainedStates:
    q: np.ndarray  # P x n, on the constraints
    qd: np.ndarray  # P x n, keeping them
    A: np.ndarray  # P x c x n
    residual: float  # the smallest residual of a guess that did not converge (inf: all did)


def assembled_states(equations, values: dict, guesses: np.ndarray, rates: np.ndarray,
                     kept: tuple[int, ...] = ()) -> ConstrainedStates:
    """The guesses (P x n) moved onto phi(q, 0) = 0 by Gauss-Newton on the coordinates not `kept`
    (those that converge; each step at most MAX_STEP in any coordinate, so that a far guess does
    not wander off), their rates onto A q' + b = 0 (the nearest, in the Euclidean metric)."""
    model = equations.model
    outputs = constraint_outputs(model)
    n, rows = len(model.coordinates), model.constraints
    holonomic = [k for k, row in enumerate(rows) if row.holonomic]
    phi, A, rate = outputs["constraint"]["phi"], outputs["constraint_jacobian"]["A"], outputs["constraint_rate"]["rate"]
    program = Program([*model.coordinates, *model.velocities], [*phi, *A, *rate], (),
                      {**values, TIME: 0})
    c = len(rows)

    def evaluate(q, qd):
        out = program(np.concatenate([q, qd], axis=1).T).T
        return out[:, :c], out[:, c:c + c * n].reshape(-1, c, n), out[:, c + c * n:]

    q, qd = guesses.copy(), rates.copy()
    moving = [k for k in range(n) if k not in kept]
    for _ in range(ITERATIONS):
        residual, jacobian, _ = evaluate(q, qd)
        if not holonomic:
            break
        J, r = jacobian[:, holonomic][..., moving], residual[:, holonomic]  # (the loop's, not the model's rows)
        finite = np.all(np.isfinite(J), axis=(1, 2)) & np.all(np.isfinite(r), axis=1)  # (outside a domain: NaN)
        step = np.zeros((len(q), len(moving)))
        if finite.any():
            step[finite] = (np.linalg.pinv(J[finite]) @ r[finite][..., None])[..., 0]
        step = np.where(np.isfinite(step), step, 0.0)
        longest = np.abs(step).max(axis=1, keepdims=True)
        q[:, moving] -= step * np.minimum(1.0, MAX_STEP / np.maximum(longest, 1e-300))
    residual, jacobian, velocity = evaluate(q, qd)
    error = np.abs(residual[:, holonomic]).max(axis=1) if holonomic else np.zeros(len(q))
    ok = np.isfinite(error) & (error < RESIDUAL) & np.all(np.isfinite(jacobian), axis=(1, 2))
    q, qd, jacobian, velocity = q[ok], qd[ok], jacobian[ok], velocity[ok]
    qd = qd - (np.linalg.pinv(jacobian) @ velocity[..., None])[..., 0]
    failed = error[~ok]
    return ConstrainedStates(q, qd, evaluate(q, qd)[1] if len(q) else jacobian,
                             float(np.nanmin(failed)) if len(failed) and np.any(np.isfinite(failed)) else np.inf)


def rank_findings(states: ConstrainedStates, multipliers: list[str]) -> tuple[int, list[tuple[str, bool, str]]]:
    """(the degrees of freedom, findings as (name, ok, detail)) of A at the assembled states."""
    n = states.A.shape[2]
    ranks = []
    for A in states.A:
        singular = np.linalg.svd(A, compute_uv=False)
        ranks.append(int(np.sum(singular > RANK * max(singular.max(initial=0.0), 1.0))))
    found = []
    top = max(ranks)
    name = f"constraints independent (rank A = {len(multipliers)}) at {len(ranks)} assembled states"
    if top < len(multipliers):
        A = states.A[int(np.argmax(ranks))]
        kept, dependent = [], []
        for k in range(len(multipliers)):  # a row that adds no rank depends on the rows before it
            if np.linalg.matrix_rank(A[kept + [k]], tol=RANK * max(np.abs(A).max(), 1.0)) > len(kept):
                kept.append(k)
            else:
                dependent.append(k)
        detail = "; ".join(f"the row of {multipliers[k]} depends on those of "
                           f"{', '.join(multipliers[j] for j in kept)}" for k in dependent)
        found.append((name, False, f"redundant constraints: {detail} (rank A = {top})"))
    elif min(ranks) < top:
        where = np.round(states.q[int(np.argmin(ranks))], 4).tolist()
        found.append((name, False, f"the rank of A drops to {min(ranks)} at q = {where} (a singular configuration)"))
    else:
        found.append((name, True, ""))
    return n - top, found


def null_space_inertia(states: ConstrainedStates, D: np.ndarray) -> tuple[str, bool, str]:
    """D positive definite on the motions A allows (its null space), at each assembled state."""
    name = f"D positive definite on the null space of A at {len(states.q)} assembled states"
    for q, A, inertia in zip(states.q, states.A, D):
        _, singular, vt = np.linalg.svd(A)
        rank = int(np.sum(singular > RANK * max(singular.max(initial=0.0), 1.0)))
        allowed = vt[rank:].T  # n x (n - rank)
        if allowed.shape[1] == 0:
            continue
        smallest = np.linalg.eigvalsh(allowed.T @ inertia @ allowed).min()
        if not smallest > 1e-12 * max(1.0, np.abs(inertia).max()):
            return name, False, f"at q = {np.round(q, 4).tolist()} the smallest eigenvalue is {smallest:.6g}"
    return name, True, ""


def energy_balance(equations, values: dict, states: ConstrainedStates, numeric,
                   tolerance: float) -> tuple[str, bool, str]:
    """Along the constrained motion, at each assembled state with random inputs: dE/dt (from D's
    rate and V's gradient by central differences: independent of C and G) equals the power of the
    inputs and dissipative forces, q'^T (B u - F), plus the multipliers' power lambda^T A q', which
    is zero unless a constraint moves (b != 0 in A q' + b = 0: with t, or at a prescribed rate); q''
    and lambda solved from the KKT system."""
    model = equations.model
    c = len(model.constraints)
    bias = constraint_outputs(model)["constraint_bias"]["bias"]
    bias_of = Program([*model.coordinates, *model.velocities], list(bias), (), {**values, TIME: 0})
    q, qd = states.q, states.qd
    here = numeric.at(q, qd)
    bias = bias_of(np.concatenate([q, qd], axis=1).T).T
    u = np.random.default_rng(3).uniform(-1, 1, (len(q), numeric.m))
    inputs = np.einsum("pij,pj->pi", here.B, u)
    rhs = inputs - np.einsum("pij,pj->pi", here.C, qd) - here.G - here.F
    n = q.shape[1]
    kkt = np.zeros((len(q), n + c, n + c))
    kkt[:, :n, :n], kkt[:, :n, n:], kkt[:, n:, :n] = here.D, -np.swapaxes(states.A, 1, 2), states.A
    solved = np.linalg.solve(kkt, np.concatenate([rhs, -bias], axis=1)[..., None])[..., 0]
    qdd, lam = solved[:, :n], solved[:, n:]
    grad_V, _, _ = numeric.gradients(q, qd)
    D_dot = numeric.inertia_rates(q, qd)
    rate = (np.einsum("pi,pij,pj->p", qd, here.D, qdd) + np.einsum("pi,pij,pj->p", qd, D_dot, qd) / 2
            + np.einsum("pi,pi->p", grad_V, qd))
    work = np.einsum("pk,pkj,pj->p", lam, states.A, qd)
    power = np.einsum("pi,pi->p", qd, inputs - here.F) + work
    moving = any(row.rest != 0 for row in model.constraints)  # A q' + b = 0 with b != 0: the constraint does work
    work_said = " + the moving constraints' work" if moving else " (the multipliers do no work)"
    name = f"energy balance dE/dt = q'^T (B u - F){work_said} at {len(q)} assembled states"
    for p in range(len(q)):
        scale = max(1.0, abs(rate[p]), abs(power[p]))
        if not abs(rate[p] - power[p]) <= tolerance * scale:
            return name, False, (f"dE/dt = {rate[p]:.6g} but the power is {power[p]:.6g} at "
                                 f"q = {np.round(q[p], 4).tolist()}")
        if not moving and not abs(work[p]) <= tolerance * scale:
            return name, False, f"the multipliers do work ({work[p]:.3g}) at q = {np.round(q[p], 4).tolist()}"
    return name, True, ""
