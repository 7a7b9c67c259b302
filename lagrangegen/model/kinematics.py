"""Velocities of frames in their own axes, propagated from parent to child.

Body-frame velocities keep the expressions of a chain small: a child's angular and linear
velocity Jacobians are its parent's, rotated by the one relative rotation between them, so the
trigonometry of a joint enters once, and relative angles appear rather than absolute sums.
"""

from __future__ import annotations

from dataclasses import dataclass

from lagrangegen.algebra import E
from lagrangegen.trig import canonical

# All matrices here are the algebra engine's (lagrangegen.algebra.E).


@dataclass(frozen=True)
class Frame:
    angular: object  # 3 x n: angular velocity in the frame's axes = angular * q'
    linear: object  # 3 x n: velocity of the origin, in the frame's axes
    gravity: object  # 3 x 1: the gravitational acceleration in the frame's axes
    height: object  # gravity . (origin in world): the potential energy per unit mass is -height


def tidy(matrix):
    return matrix.applyfunc(canonical)


def skew(r):
    """The matrix of r x (.)."""
    return E.Matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def world_frame(size: int, gravity) -> Frame:
    return Frame(E.zeros(3, size), E.zeros(3, size), gravity, E.Integer(0))


def angular_jacobian(rotation, coordinates):
    """Column j is vee(R^T dR/dq_j): the angular velocity in the rotated axes per unit q_j'."""
    transpose = rotation.T
    columns = E.zeros(3, len(coordinates))
    for j, q in enumerate(coordinates):
        derivative = rotation.diff(q)
        if any(e != 0 for e in derivative):
            w = (transpose * derivative).applyfunc(canonical)
            columns[0, j], columns[1, j], columns[2, j] = w[2, 1], w[0, 2], w[1, 0]
    return columns


def child_frame(parent: Frame, rotation, offset, coordinates) -> Frame:
    """The frame at `offset` (in parent axes) turned by `rotation` (child-to-parent), both of
    which may depend on the coordinates."""
    transpose = rotation.T
    velocity_in_parent = parent.linear - skew(offset) * parent.angular + offset.jacobian(E.Matrix(coordinates))
    return Frame(
        angular=tidy(transpose * parent.angular + angular_jacobian(rotation, coordinates)),
        linear=tidy(transpose * velocity_in_parent),
        gravity=tidy(transpose * parent.gravity),
        height=canonical(parent.height + (parent.gravity.T * offset)[0, 0]),
    )


def point_jacobian(frame: Frame, point):
    """Velocity Jacobian of a point fixed in the frame (given in its axes), in the frame's axes."""
    return tidy(frame.linear - skew(point) * frame.angular)


def point_height(frame: Frame, point):
    return canonical(frame.height + (frame.gravity.T * point)[0, 0])
