"""D, C, G, F, B of D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u, entry by entry.

D is assembled from the bodies' Jacobians (m J_v^T J_v + J_w^T I J_w) instead of differentiating
an expanded T twice; C comes from the Christoffel symbols of the first kind, which makes
dD/dt - 2C skew-symmetric. Every entry is brought to the trigonometric normal form of
`lagrangegen.trig.canonical`: exact, compact for code, and cheap (never `simplify`).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.model.system import Model
from lagrangegen.trig import canonical


@dataclass(frozen=True)
class Equations:
    model: Model
    D: sp.ImmutableMatrix  # n x n
    C: sp.ImmutableMatrix  # n x n
    G: sp.ImmutableMatrix  # n x 1
    F: sp.ImmutableMatrix  # n x 1
    B: sp.ImmutableMatrix  # n x m


def derive(model: Model) -> Equations:
    D = inertia_matrix(model)
    return Equations(
        model=model,
        D=D,
        C=coriolis_matrix(D, model.coordinates, model.velocities),
        G=_gradient(model.potential, model.coordinates),
        F=_gradient(model.dissipation, model.velocities),
        B=sp.ImmutableMatrix(len(model.coordinates), len(model.inputs),
                             lambda k, j: canonical(sp.diff(model.inputs[j].on, model.coordinates[k]))),
    )


def inertia_matrix(model: Model) -> sp.ImmutableMatrix:
    q, qd = model.coordinates, model.velocities
    n = len(q)
    terms = [[[] for _ in range(n)] for _ in range(n)]
    for body in model.bodies:
        if body.com is not None and body.mass != 0:
            jv = body.com.jacobian(q)
            _add_upper(terms, body.mass * (jv.T * jv))
        if body.inertia is not None:
            jw = body.angular_jacobian
            _add_upper(terms, jw.T * body.inertia * jw)
    if model.extra_kinetic != 0:
        _add_upper(terms, sp.hessian(model.extra_kinetic, qd))
    entries = {(i, j): canonical(sp.Add(*terms[i][j])) for i in range(n) for j in range(i, n)}
    return sp.ImmutableMatrix(n, n, lambda i, j: entries[(min(i, j), max(i, j))])


def _add_upper(terms, matrix: sp.Matrix) -> None:
    n = len(terms)
    for i in range(n):
        for j in range(i, n):
            if matrix[i, j] != 0:
                terms[i][j].append(matrix[i, j])


def coriolis_matrix(D: sp.Matrix, q, qd) -> sp.ImmutableMatrix:
    """C[k][j] = sum_i 1/2 (dD[k][j]/dq_i + dD[k][i]/dq_j - dD[i][j]/dq_k) q'_i."""
    n = len(q)
    dD = [D.diff(qi) for qi in q]  # dD[i][k, j] = dD[k][j]/dq_i; symmetric in k, j
    entries = []
    for k in range(n):
        for j in range(n):
            total = sp.Add(*(
                (dD[i][k, j] + dD[j][k, i] - dD[k][i, j]) * qd[i]
                for i in range(n)
            ))
            entries.append(canonical(total / 2) if total != 0 else sp.Integer(0))
    return sp.ImmutableMatrix(n, n, entries)


def _gradient(scalar: sp.Expr, variables) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix([canonical(sp.diff(scalar, v)) for v in variables])
