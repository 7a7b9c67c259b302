"""The reduced equations of a constrained system, in its independent coordinates (Maggi's form).

With the coordinates split into independent ones q_i (their rates nu = q_i') and dependent ones
q_d, the constraints A q' + b = 0 give the dependent rates, A_d q_d' = -(A_i nu + b):

    q' = S(q) nu + s(q, t),   S = [I; -A_d^-1 A_i] (rows in coordinate order),   s = [0; -A_d^-1 b]

and, from A q'' + bias = 0, q'' = S nu' + w with w = [0; -A_d^-1 bias] at q' = S nu + s.
The multipliers drop out of S^T times the equations (S^T A^T = 0):

    D_r nu' + k_r + G_r + F_r = B_r u,   D_r = S^T D S,   k_r = S^T (D w + C q'),
    G_r = S^T G,   F_r = S^T F,   B_r = S^T B,

with q_d given by phi(q, t) = 0 (holonomic rows) or integrated from q' (velocity rows). For
systems small enough to read, symbolically: A_d^-1 as its adjugate over its determinant, each entry
brought to lowest terms on its own (trigsimp and factor of a scalar; never a whole matrix).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lagrangegen.derivation.equations import Equations
from lagrangegen.model.constraints import constraint_matrices
from lagrangegen.operations import count_ops
from lagrangegen.trig import recombine_angle_sums, shorter_pythagoras

TRIGSIMP_UP_TO_OPERATIONS = 40  # trigsimp's time grows fast with the size (a second at 100 operations)
CHOICE_STATES = 8  # assembled states at which a choice of independent coordinates must work
RANK = 1e-8  # a singular value of A_d below this times A's largest entry (at least 1) counts as zero


@dataclass(frozen=True)
class ReducedEquations:
    independent: tuple[sp.Symbol, ...]
    dependent: tuple[sp.Symbol, ...]
    chosen: bool  # the tool chose the independent coordinates (the description has no `independent:`)
    S: sp.Matrix  # n x k: q' = S nu + s
    s: sp.Matrix  # n x 1 (zero unless velocity rows have terms without rates, or constraints move with t)
    # the dependent coordinates' accelerations at nu' = 0, in q and q' (all of whose rates are
    # then S nu + s): w = [0; -A_d^-1 bias], written as symbols (`accelerations`) in k
    w: sp.Matrix  # n x 1
    accelerations: tuple[sp.Symbol, ...]  # w's symbols, one per dependent coordinate
    D: sp.Matrix  # k x k
    k: sp.Matrix  # k x 1, the velocity and time terms, in q, q' and the symbols of w
    G: sp.Matrix
    F: sp.Matrix
    B: sp.Matrix  # k x m


def tidy(e: sp.Expr) -> sp.Expr:
    """A scalar in lowest terms where that is quick: cancelled, its numerator's and denominator's
    products of sines and cosines recombined into those of sums of angles (sin(a1 + b1 - a2 - b2)),
    the result trigsimp'd if it is small (the determinant of A_d, the entries of S), else its
    common factors drawn out (factor's polynomial factoring takes seconds an entry on the five-bar)."""
    top, bottom = sp.fraction(sp.cancel(e))
    e = sp.cancel(shorter_pythagoras(recombine_angle_sums(top)) / shorter_pythagoras(recombine_angle_sums(bottom)))
    if count_ops(e) <= TRIGSIMP_UP_TO_OPERATIONS:
        return sp.factor(sp.trigsimp(e))
    return sp.factor_terms(e)


def independent_coordinates(equations: Equations) -> tuple[tuple[int, ...], bool] | None:
    """(the indices of the independent coordinates, chosen by the tool), or None where the
    description's `independent:` does not leave A_d invertible, or A has no full row rank
    (redundant constraints) at assembled states. The tool's choice: the earliest coordinates
    whose complement A_d is invertible at every state sampled (the crank before the coupler)."""
    model = equations.model
    n, c = len(model.coordinates), len(model.constraints)
    samples = _sampled_jacobians(equations)
    if samples is None:
        return None
    if model.independent:
        kept = tuple(sorted(model.independent))
        return (kept, False) if len(kept) == n - c and _invertible(samples, kept, n) else None
    dependent: list[int] = []
    for k in reversed(range(n)):  # the latest coordinates become the dependent ones, where they can
        if len(dependent) < c and _full_column_rank(samples, dependent + [k]):
            dependent.append(k)
    if len(dependent) < c:
        return None
    return tuple(k for k in range(n) if k not in dependent), True


def _sampled_jacobians(equations: Equations) -> np.ndarray | None:
    from lagrangegen.check_constraints import assembled_states  # (numeric: assembly by Newton)

    model = equations.model
    n = len(model.coordinates)
    values = {p.symbol: p.default for p in model.parameters if p.default is not None}
    if len(values) < len(model.parameters):
        values.update({p.symbol: 1.0 for p in model.parameters if p.default is None})
    rng = np.random.default_rng(7)
    guesses = rng.uniform(-np.pi, np.pi, (4 * CHOICE_STATES, n))
    states = assembled_states(equations, values, guesses, np.zeros_like(guesses))
    return states.A[:CHOICE_STATES] if len(states.q) else None


def _full_column_rank(samples: np.ndarray, columns: list[int]) -> bool:
    return all(np.linalg.matrix_rank(A[:, columns], tol=RANK * max(np.abs(A).max(), 1.0)) == len(columns)
               for A in samples)


def _invertible(samples: np.ndarray, kept: tuple[int, ...], n: int) -> bool:
    return _full_column_rank(samples, [k for k in range(n) if k not in kept])


def reduced_equations(equations: Equations) -> ReducedEquations | None:
    """The reduced equations (the module's doc), or None where no set of independent coordinates
    works (see independent_coordinates)."""
    found = independent_coordinates(equations)
    if found is None:
        return None
    kept, chosen = found
    model = equations.model
    n = len(model.coordinates)
    qd = sp.Matrix(model.velocities)
    dependent = [k for k in range(n) if k not in kept]
    matrices = constraint_matrices(model)
    A = matrices["A"].applyfunc(recombine_angle_sums)  # (a loop's rows: products of each joint's sines)
    rest = matrices["rate"] - matrices["A"] * qd  # b
    A_d, A_i = A[:, dependent], A[:, list(kept)]
    determinant = tidy(A_d.det())
    adjugate = A_d.adjugate()
    solve = lambda M: (adjugate * M).applyfunc(lambda e: tidy(e / determinant))  # A_d^-1 M

    S, s, w = sp.zeros(n, len(kept)), sp.zeros(n, 1), sp.zeros(n, 1)
    for column, k in enumerate(kept):
        S[k, column] = 1
    for row, k in zip(solve(-A_i).tolist(), dependent):
        S[k, :] = sp.Matrix([row])
    for value, k in zip(solve(-rest), dependent):
        s[k] = value
    for value, k in zip(solve(-matrices["bias"]), dependent):
        w[k] = value
    # k in the symbols of w and the rates q' (so it reads as a lecture writes it: a
    # substitution would multiply its size by twenty, the four-bar's to 1,000 operations)
    taken = {x.name for M in (equations.D, equations.C, equations.G, equations.F, equations.B, A, matrices["bias"])
             for x in M.free_symbols}
    letter = "w"
    while any(f"{letter}{k + 1}" in taken for k in dependent):
        letter += "w"
    accelerations = tuple(sp.Symbol(f"{letter}{k + 1}", real=True) for k in dependent)  # w2: q2's
    named = sp.zeros(n, 1)
    for symbol, k in zip(accelerations, dependent):
        named[k] = symbol
    project = lambda M: (S.T * M).applyfunc(tidy)
    return ReducedEquations(
        independent=tuple(model.coordinates[k] for k in kept), dependent=tuple(model.coordinates[k] for k in dependent),
        chosen=chosen, S=S, s=s, w=w, accelerations=accelerations, D=(S.T * equations.D * S).applyfunc(tidy),
        k=project(equations.D * named + equations.C * qd), G=project(equations.G), F=project(equations.F),
        B=project(equations.B))
