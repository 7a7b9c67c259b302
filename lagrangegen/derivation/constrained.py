"""The constrained equations solved symbolically, for systems small enough to read:

    [ D  -A^T ] [ q''    ]   [ B u - C q' - G - F ]
    [ A   0   ] [ lambda ] = [ -bias              ]

solved by eliminating q'' with D (lambda from the Schur complement A D^-1 A^T), entry by entry
brought to lowest terms with `cancel`, never `simplify`. Generated code solves the same system
numerically with D's factor.
"""

from __future__ import annotations

import sympy as sp

from lagrangegen.derivation.equations import Equations
from lagrangegen.model.constraints import constraint_matrices


def constrained_accelerations(equations: Equations) -> tuple[sp.Matrix, sp.Matrix]:
    """(q'', lambda) in the coordinates, rates, inputs, parameters (and t)."""
    model = equations.model
    qd = sp.Matrix(model.velocities)
    u = sp.Matrix([i.symbol for i in model.inputs])
    forces = equations.B * u if model.inputs else sp.zeros(len(qd), 1)
    rhs = forces - equations.C * qd - equations.G - equations.F
    matrices = constraint_matrices(model)
    A, bias = matrices["A"], matrices["bias"]
    free = equations.D.LUsolve(rhs)  # D^-1 rhs
    spread = equations.D.LUsolve(A.T)  # D^-1 A^T
    multipliers = (A * spread).LUsolve(-bias - A * free).applyfunc(sp.cancel)
    return (free + spread * multipliers).applyfunc(sp.cancel), multipliers
