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
    # The rates of change of the components of angular * q' and linear * q' where q'' = 0 (3 x 1,
    # in q and q'): what the Newton-Euler form of C q' needs. Left as built (never expanded):
    # only the recursive formulation uses them.
    angular_rate: object
    linear_rate: object
    rotation: object = None  # 3 x 3 world-from-frame, as built (for forces given in world axes)
    origin: object = None  # 3 x 1: the frame's origin in world axes, as built (for pictures of the motion)


def tidy(matrix, form: Form):
    return matrix.applyfunc(form)


def skew(r):
    """The matrix of r x (.)."""
    return E.Matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def world_frame(size: int, gravity) -> Frame:
    return Frame(E.zeros(3, size), E.zeros(3, size), gravity, E.Integer(0), E.zeros(3, 1), E.zeros(3, 1), E.eye(3),
                 E.zeros(3, 1))


def rate(vector, coordinates, velocities):
    """d/dt of an expression (matrix) of q and q' where q'' = 0: its derivative along q'."""
    return sum((vector.diff(x) * v for x, v in zip(coordinates, velocities)), E.zeros(*vector.shape))


def cross(a, b):
    return E.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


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


def child_frame(parent: Frame, rotation, offset, coordinates, velocities, form: Form) -> Frame:
    """The frame at `offset` (in parent axes) turned by `rotation` (child-to-parent), both of
    which may depend on the coordinates."""
    transpose = rotation.T
    qd = E.Matrix(velocities)
    relative = angular_jacobian(rotation, coordinates, form)  # angular velocity of child in parent, child axes
    offset_rate = offset.jacobian(E.Matrix(coordinates))
    velocity_in_parent = parent.linear - skew(offset) * parent.angular + offset_rate
    # rates where q'' = 0: with w_r = relative * q', d(R^T x)/dt = R^T dx/dt - w_r x (R^T x)
    w_parent, w_relative, offset_velocity = parent.angular * qd, relative * qd, offset_rate * qd
    turned_w, velocity = transpose * w_parent, transpose * (velocity_in_parent * qd)
    angular_rate = (transpose * parent.angular_rate - cross(w_relative, turned_w)
                    + rate(w_relative, coordinates, velocities))
    linear_rate = (transpose * (parent.linear_rate + cross(parent.angular_rate, offset) + cross(w_parent, offset_velocity)
                                + rate(offset_velocity, coordinates, velocities))
                   - cross(w_relative, velocity))
    return Frame(
        angular=tidy(transpose * parent.angular + relative, form),
        linear=tidy(transpose * velocity_in_parent, form),
        gravity=tidy(transpose * parent.gravity, form),
        height=form(parent.height + (parent.gravity.T * offset)[0, 0]),
        angular_rate=angular_rate,
        linear_rate=linear_rate,
        rotation=parent.rotation * rotation,
        origin=parent.origin + parent.rotation * offset,
    )


def point_rate(frame: Frame, point):
    """The rate of the components of a fixed point's velocity (see Frame), in the frame's axes."""
    return frame.linear_rate + cross(frame.angular_rate, point)


def point_jacobian(frame: Frame, point, form: Form):
    """Velocity Jacobian of a point fixed in the frame (given in its axes), in the frame's axes."""
    return tidy(frame.linear - skew(point) * frame.angular, form)


def point_height(frame: Frame, point, form: Form):
    return form(frame.height + (frame.gravity.T * point)[0, 0])
