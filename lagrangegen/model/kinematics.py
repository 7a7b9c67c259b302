"""Velocities of frames in their own axes, propagated from parent to child.

Body-frame velocities keep the expressions of a chain small: a child's angular and linear
velocity Jacobians are its parent's, rotated by the one relative rotation between them, so the
trigonometry of a joint enters once, and relative angles appear rather than absolute sums.
"""

from __future__ import annotations

from dataclasses import dataclass

from typing import Callable

from lagrangegen.algebra import E

# All matrices here are the algebra engine's (lagrangegen.algebra.E). `form` is applied to every
# entry computed: the trigonometric normal form (lagrangegen.trig.canonical) for equations that
# people read, or `as_built` for generated code, where nested products feed the CSE directly.
Form = Callable[[object], object]


def as_built(expr):
    return expr


@dataclass(frozen=True)
class Frame:
    angular: object  # 3 x n: angular velocity in the frame's axes = angular * q'
    linear: object  # 3 x n: velocity of the origin, in the frame's axes
    gravity: object  # 3 x 1: the gravitational acceleration in the frame's axes
    height: object  # gravity . (origin in world): the potential energy per unit mass is -height


def tidy(matrix, form: Form):
    return matrix.applyfunc(form)


def skew(r):
    """The matrix of r x (.)."""
    return E.Matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def world_frame(size: int, gravity) -> Frame:
    return Frame(E.zeros(3, size), E.zeros(3, size), gravity, E.Integer(0))


def angular_jacobian(rotation, coordinates, form: Form):
    """Column j is vee(R^T dR/dq_j): the angular velocity in the rotated axes per unit q_j'."""
    transpose = rotation.T
    columns = E.zeros(3, len(coordinates))
    for j, q in enumerate(coordinates):
        derivative = rotation.diff(q)
        if any(e != 0 for e in derivative):
            w = (transpose * derivative).applyfunc(form)
            columns[0, j], columns[1, j], columns[2, j] = w[2, 1], w[0, 2], w[1, 0]
    return columns


def child_frame(parent: Frame, rotation, offset, coordinates, form: Form) -> Frame:
    """The frame at `offset` (in parent axes) turned by `rotation` (child-to-parent), both of
    which may depend on the coordinates."""
    transpose = rotation.T
    velocity_in_parent = parent.linear - skew(offset) * parent.angular + offset.jacobian(E.Matrix(coordinates))
    return Frame(
        angular=tidy(transpose * parent.angular + angular_jacobian(rotation, coordinates, form), form),
        linear=tidy(transpose * velocity_in_parent, form),
        gravity=tidy(transpose * parent.gravity, form),
        height=form(parent.height + (parent.gravity.T * offset)[0, 0]),
    )


def point_jacobian(frame: Frame, point, form: Form):
    """Velocity Jacobian of a point fixed in the frame (given in its axes), in the frame's axes."""
    return tidy(frame.linear - skew(point) * frame.angular, form)


def point_height(frame: Frame, point, form: Form):
    return form(frame.height + (frame.gravity.T * point)[0, 0])
