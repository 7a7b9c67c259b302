"""D, C, G, F, B of D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u, entry by entry.

D is assembled from the bodies' Jacobians (m Jv^T Jv + Jw^T I Jw) instead of differentiating
an expanded T twice; C comes from the Christoffel symbols of the first kind, which makes
dD/dt - 2C skew-symmetric. Every entry is brought to the trigonometric normal form of
`lagrangegen.trig.canonical`: exact, compact for code, and cheap (never `simplify`). The algebra
runs in the engine of `lagrangegen.algebra` (SymEngine when installed); the results are sympy.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import E, terms, to_engine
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


def derive(model: Model, step=lambda description: None) -> Equations:
    q = [to_engine(s) for s in model.coordinates]
    qd = [to_engine(s) for s in model.velocities]
    n, m = len(q), len(model.inputs)
    back = model.symbols
    step("deriving the inertia matrix D")
    D = inertia_matrix(model, q, qd)
    step("deriving the Coriolis matrix C")
    C = coriolis_matrix(D, q, qd)
    step("deriving G, F and B")
    potential, dissipation = to_engine(model.potential), to_engine(model.dissipation)
    G = [canonical(potential.diff(x)) for x in q]
    F = [back.to_sympy(canonical(dissipation.diff(v))) + f for v, f in zip(qd, model.friction)]
    ons = [to_engine(i.on) for i in model.inputs]
    B = [[canonical(ons[j].diff(q[k])) for j in range(m)] for k in range(n)]
    return Equations(
        model=model,
        D=back.matrix_to_sympy(D, n, n),
        C=back.matrix_to_sympy(C, n, n),
        G=sp.ImmutableMatrix([back.to_sympy(g) for g in G]),
        F=sp.ImmutableMatrix(F),
        B=sp.ImmutableMatrix(n, m, lambda k, j: back.to_sympy(B[int(k)][int(j)])),
    )


def inertia_matrix(model: Model, q, qd):
    """D as an engine matrix, from the bodies' Jacobians and the extra kinetic terms."""
    n = len(q)
    terms = [[[] for _ in range(n)] for _ in range(n)]
    for body in model.bodies:
        if body.linear_jacobian is not None and body.mass != 0:
            jv = body.linear_jacobian
            _add_upper(terms, (jv.T * jv) * body.mass)
        if body.inertia is not None:
            jw = body.angular_jacobian
            _add_upper(terms, jw.T * body.inertia * jw)
    if model.extra_kinetic != 0:
        kinetic = to_engine(model.extra_kinetic)
        _add_upper(terms, E.Matrix(n, n, [kinetic.diff(a).diff(b) for a in qd for b in qd]))
    D = E.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            D[i, j] = D[j, i] = canonical(E.Add(*terms[i][j]))
    return D


def _add_upper(terms, matrix) -> None:
    n = len(terms)
    for i in range(n):
        for j in range(i, n):
            if matrix[i, j] != 0:
                terms[i][j].append(matrix[i, j])


# Beyond this many terms in D, the entries of C are left as sums of derivatives of D (which the
# code generator's CSE shares) instead of being expanded: expanding C grows like n^3 terms of D.
EXPAND_C_UP_TO_TERMS_OF_D = 2000


def coriolis_is_expanded(D) -> bool:
    """Whether the entries of C are brought to the normal form (else left as sums of dD/dq)."""
    n = D.shape[0]
    return sum(len(terms(D[i, j])) for i in range(n) for j in range(i, n)) <= EXPAND_C_UP_TO_TERMS_OF_D


def coriolis_matrix(D, q, qd):
    """C[k][j] = sum_i 1/2 (dD[k][j]/dq_i + dD[k][i]/dq_j - dD[i][j]/dq_k) q'_i, an engine matrix."""
    n = len(q)
    expand = coriolis_is_expanded(D)
    dD = [D.diff(x) for x in q]  # dD[i][k, j] = dD[k][j]/dq_i; symmetric in k, j
    C = E.zeros(n, n)
    for k in range(n):
        for j in range(n):
            total = E.Add(*[(dD[i][k, j] + dD[j][k, i] - dD[k][i, j]) * qd[i] for i in range(n)])
            if total != 0:
                C[k, j] = canonical(total / 2) if expand else total / 2
    return C
