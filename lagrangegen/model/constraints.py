"""Constraints (the description's `constraints:`): rows of A(q, t) q' + b(q, t) = 0, each with its
multiplier, from holonomic equations phi(q, t) = 0 (a = dphi/dq, b = dphi/dt), velocity rows
linear in q', and loops (two body points coincide: their world positions' difference, in the
axes kept).

The equations become D q'' + C q' + G + F = B u + A^T lambda with A q'' + bias = 0, where
bias = d/dt(A q' + b) at q'' = 0: the sum over j of d(a q' + b)/dq_j q'_j, plus its partial
derivative in time. Everything here is sympy: a constraint has a few terms, not a robot's.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.errors import Location, SpecError
from lagrangegen.spec.schema import Expr, Spec

TIME = sp.Symbol("t", real=True)  # the time a constraint may move with (a prescribed motion)


@dataclass(frozen=True)
class ConstraintRow:
    """One scalar constraint a(q, t) q' + b(q, t) = 0 and its multiplier."""

    constraint: str  # the name of the constraint it belongs to
    multiplier: sp.Symbol  # lambda_<name>[_k]
    residual: sp.Expr | None  # phi(q, t) of a holonomic row or a loop's; None for a velocity row
    row: tuple[sp.Expr, ...]  # a(q, t): the row of A
    rest: sp.Expr  # b(q, t): dphi/dt, or the velocity row's part without q'
    where: Location

    @property
    def holonomic(self) -> bool:
        return self.residual is not None


class _WithTime:
    """The model's namespace with `t` as time (constraints may move with it)."""

    def __init__(self, table):
        self.table = table

    def value(self, name: str, where: Location) -> sp.Expr:
        return TIME if name == "t" else self.table.value(name, where)

    def time_derivative(self, name: str, where: Location) -> sp.Expr:
        return self.table.time_derivative(name, where)


def build_constraints(spec: Spec, table, point_of) -> tuple[ConstraintRow, ...]:
    """The rows of every constraint; `point_of(body name, point exprs, what)` gives a body point's
    world position (3 sympy expressions of q)."""
    from lagrangegen.spec.expressions import parse_expression

    names = _WithTime(table)
    q, qd = table.coordinates, table.velocities
    planar = spec.is_planar
    rows = []
    for constraint in spec.constraints:
        what = f"constraint {constraint.name.text!r}"
        multipliers = [sp.Symbol(m, real=True) for m in constraint.multipliers(planar)]
        if constraint.kind == "holonomic":
            residuals = [(_position(parse_expression(e, names), qd, e, what), e.where) for e in constraint.equations]
            for (phi, _), e in zip(residuals, constraint.equations):  # (A is its derivative, the bias A's)
                table.require_differentiable(phi, e, what)
        elif constraint.kind == "loop":
            a, b = constraint.loop
            ends = [point_of(end.body.text, end.point, f"{what}: loop") for end in (a, b)]
            residuals = [(ends[0]["xyz".index(axis)] - ends[1]["xyz".index(axis)], constraint.where)
                         for axis in constraint.loop_axes(planar)]
        else:
            residuals = None
        if residuals is not None:
            for (phi, where), multiplier in zip(residuals, multipliers):
                row = tuple(sp.diff(phi, c) for c in q)
                rows.append(ConstraintRow(constraint.name.text, multiplier, phi, row, sp.diff(phi, TIME), where))
            continue
        for e, multiplier in zip(constraint.equations, multipliers):
            value = sp.expand(parse_expression(e, names))
            table.require_differentiable(value, e, what)
            row = tuple(sp.diff(value, v) for v in qd)
            if any(entry.free_symbols & set(qd) for entry in row):
                raise SpecError(e.where, f"{what}: a velocity constraint must be linear in the rates (a(q, t) q' + "
                                         f"b(q, t) = 0); {e.text!r} is not")
            rest = sp.expand(value - sum(a * v for a, v in zip(row, qd)))
            rows.append(ConstraintRow(constraint.name.text, multiplier, None, row, rest, e.where))
    for row in rows:
        if all(a == 0 for a in row.row):
            raise SpecError(row.where, f"constraint {row.constraint!r}: {row.multiplier.name}'s equation does not "
                                       "involve the coordinates' rates (it constrains nothing, or only time)")
    if len(rows) >= len(q):
        raise SpecError(spec.constraints[0].where, f"the constraints have {len(rows)} equations for {len(q)} "
                                                   "coordinates: they leave no degree of freedom")
    return tuple(rows)


def _position(value: sp.Expr, velocities, expr: Expr, what: str) -> sp.Expr:
    if value.free_symbols & set(velocities):
        raise SpecError(expr.where, f"{what}: a holonomic equation phi(q, t) = 0 cannot depend on rates (dot(...)); "
                                    "write it under velocity:")
    return value


def constraint_matrices(model) -> dict[str, sp.Matrix]:
    """phi (the holonomic rows' residuals, 0 in a velocity row), A, rate = A q' + b and the bias
    A' q' + the time terms (A q'' + bias = 0 along every motion that keeps the constraints), in
    sympy; none for a system without constraints."""
    rows = model.constraints
    if not rows:
        return {}
    q, qd = model.coordinates, model.velocities
    rates = [sum((a * v for a, v in zip(r.row, qd)), sp.Integer(0)) + r.rest for r in rows]
    bias = [sum((sp.diff(rate, c) * v for c, v in zip(q, qd)), sp.Integer(0)) + sp.diff(rate, TIME) for rate in rates]
    return {"phi": sp.Matrix([r.residual if r.holonomic else 0 for r in rows]),
            "A": sp.Matrix([list(r.row) for r in rows]), "rate": sp.Matrix(rates), "bias": sp.Matrix(bias)}


def constraint_outputs(model) -> dict:
    """The constraint functions' outputs (emit/functions.py CONSTRAINT_FUNCTIONS) as engine
    matrices; none for a system without constraints."""
    from lagrangegen.algebra import matrix_to_engine

    matrices = {key: matrix_to_engine(M) for key, M in constraint_matrices(model).items()}
    if not matrices:
        return {}
    return {"constraint": {"phi": matrices["phi"]}, "constraint_jacobian": {"A": matrices["A"]},
            "constraint_rate": {"rate": matrices["rate"]}, "constraint_bias": {"bias": matrices["bias"]},
            "constrained_terms": {"A": matrices["A"], "bias": matrices["bias"]}}  # (with D and rhs: emit/code.py)
