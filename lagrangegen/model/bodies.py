"""Rigid bodies: position of the centre of mass, angular velocity and inertia.

A body's angular velocity is kept as a Jacobian in *body* axes (omega_body = J_w q'), where the
inertia tensor is constant; for a list of elementary rotations it is built one rotation at a
time, which keeps the expressions small.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import sympy as sp

from lagrangegen.errors import SpecError
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import BodySpec
from lagrangegen.trig import canonical

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Body:
    name: str
    mass: sp.Expr
    com: sp.ImmutableMatrix | None  # centre of mass in the world frame (column, 2 or 3 entries)
    angular_jacobian: sp.ImmutableMatrix | None  # 1 x n (planar) or 3 x n (body axes)
    inertia: sp.ImmutableMatrix | None  # 1 x 1 or 3 x 3, about the centre of mass, body axes


def elementary_rotation(axis: str, angle: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(angle), sp.sin(angle)
    return {
        "x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def build_body(spec: BodySpec, table: SymbolTable) -> Body:
    what = f"body {spec.name.text!r}"
    q = sp.Matrix(table.coordinates)
    mass = table.parse_position(spec.mass, f"{what}: mass") if spec.mass else sp.Integer(0)
    com = None
    if spec.com:
        com = sp.ImmutableMatrix([table.parse_position(e, f"{what}: com") for e in spec.com])
    jacobian = inertia = None
    if spec.angle is not None:
        angle = table.parse_position(spec.angle, f"{what}: angle")
        jacobian = sp.ImmutableMatrix([angle]).jacobian(q)
    elif spec.rotation_sequence is not None:
        jacobian = _sequence_jacobian(spec, table, q)
    elif spec.rotation_matrix is not None:
        jacobian = _matrix_jacobian(spec, table, q)
    if spec.inertia is not None:
        inertia = _inertia_matrix(spec, table)
    return Body(spec.name.text, mass, com, jacobian, inertia)


def _sequence_jacobian(spec: BodySpec, table: SymbolTable, q: sp.Matrix) -> sp.ImmutableMatrix:
    """omega_body = sum_i (R_{i+1} ... R_k)^T e_i dtheta_i/dt, accumulated from the last rotation."""
    jacobian = sp.zeros(3, len(q))
    outer = sp.eye(3)  # R_{i+1} ... R_k
    for step in reversed(spec.rotation_sequence):
        angle = table.parse_position(step.angle, f"body {spec.name.text!r}: rotation angle")
        axis = outer.T[:, _AXES[step.axis]]
        jacobian += axis * sp.Matrix([angle]).jacobian(q)
        outer = elementary_rotation(step.axis, angle) * outer
    return sp.ImmutableMatrix(jacobian.applyfunc(canonical))


def _matrix_jacobian(spec: BodySpec, table: SymbolTable, q: sp.Matrix) -> sp.ImmutableMatrix:
    """Column j is vee(R^T dR/dq_j): the body-axes angular velocity per unit q_j'."""
    what = f"body {spec.name.text!r}: rotation"
    rotation = sp.Matrix([[table.parse_position(e, what) for e in row] for row in spec.rotation_matrix])
    _require_orthonormal(rotation, spec, table)
    columns = []
    for coordinate in q:
        skew = (rotation.T * rotation.diff(coordinate)).applyfunc(canonical)
        columns.append([skew[2, 1], skew[0, 2], skew[1, 0]])
    return sp.ImmutableMatrix(columns).T


def _require_orthonormal(rotation: sp.Matrix, spec: BodySpec, table: SymbolTable) -> None:
    """R^T R = I at random states: a wrong matrix is the user's error, found before deriving."""
    symbols = sorted(rotation.free_symbols, key=lambda s: s.name)
    rng = random.Random(0)
    for _ in range(3):
        point = {s: rng.uniform(-3.0, 3.0) for s in symbols}
        product = (rotation.T * rotation).evalf(subs=point)
        error = max(abs(product[i, j] - (1 if i == j else 0)) for i in range(3) for j in range(3))
        if error > 1e-9:
            where = spec.rotation_matrix[0][0].where
            raise SpecError(where, f"body {spec.name.text!r}: the rotation matrix is not orthonormal "
                                   f"(R^T R differs from the identity by {error:.3g})")


def _inertia_matrix(spec: BodySpec, table: SymbolTable) -> sp.ImmutableMatrix:
    what = f"body {spec.name.text!r}: inertia"
    values = [table.parse_position(e, what) for e in spec.inertia]
    if len(values) == 1:
        return sp.ImmutableMatrix([values])
    if len(values) == 3:
        return sp.ImmutableMatrix(sp.diag(*values))
    if len(values) == 6:
        xx, yy, zz, xy, xz, yz = values
        return sp.ImmutableMatrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    matrix = sp.ImmutableMatrix(3, 3, values)
    if any(sp.expand(matrix[i, j] - matrix[j, i]) != 0 for i in range(3) for j in range(i)):
        raise SpecError(spec.inertia_where, f"{what}: the inertia matrix must be symmetric")
    return matrix
