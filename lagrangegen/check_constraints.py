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

ITERATIONS = 60
RESIDUAL = 1e-11  # of an assembled configuration's holonomic equations
RANK = 1e-9  # a singular value below this times the largest counts as zero


@dataclass(frozen=True)
class ConstrainedStates:
    q: np.ndarray  # P x n, on the constraints
    qd: np.ndarray  # P x n, keeping them
    A: np.ndarray  # P x c x n
    residual: float  # the smallest residual of a guess that did not converge (inf: all did)


def assembled_states(equations, values: dict, guesses: np.ndarray, rates: np.ndarray) -> ConstrainedStates:
    """The guesses (P x n) moved onto phi(q, 0) = 0 by Gauss-Newton (those that converge), their
    rates onto A q' + b = 0 (the nearest, in the Euclidean metric)."""
    model = equations.model
    outputs = constraint_outputs(model)
    n, rows = len(model.coordinates), model.constraints
    holonomic = [k for k, r in enumerate(rows) if r.holonomic]
    phi, A, rate = outputs["constraint"]["phi"], outputs["constraint_jacobian"]["A"], outputs["constraint_rate"]["rate"]
    program = Program([*model.coordinates, *model.velocities], [*phi, *A, *rate], (),
                      {**values, TIME: 0})
    c = len(rows)

    def evaluate(q, qd):
        out = program(np.concatenate([q, qd], axis=1).T).T
        return out[:, :c], out[:, c:c + c * n].reshape(-1, c, n), out[:, c + c * n:]

    q, qd = guesses.copy(), rates.copy()
    for _ in range(ITERATIONS):
        residual, jacobian, _ = evaluate(q, qd)
        if not holonomic:
            break
        step = np.linalg.pinv(jacobian[:, holonomic, :]) @ residual[:, holonomic, None]
        q = q - np.where(np.isfinite(step[..., 0]), step[..., 0], 0.0)
    residual, jacobian, velocity = evaluate(q, qd)
    error = np.abs(residual[:, holonomic]).max(axis=1) if holonomic else np.zeros(len(q))
    ok = np.isfinite(error) & (error < RESIDUAL)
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

