"""The free-flyer joint: a body moving freely in the world, as Pinocchio's JointModelFreeFlyer.

Configuration: the body frame's origin (x, y, z) in the world and the unit quaternion
(qx, qy, qz, qw) of its rotation: 7 coordinates, first in q. Velocity: the body's linear
velocity, then its angular velocity, both in the body's own axes: 6 rates, first in v. So
NQ = n + 7 and NV = n + 6, and D, C, F, B take v (D is NV x NV).

In the recursions (derivation.spatial) the free-flyer is one joint with six columns: its link's
twist relative to the world is (w, v) = S v_base with S the identity in link axes, and its
placement (R(quaternion), position). R is that of the quaternion divided by its norm, so every
function accepts an unnormalised quaternion and means the rotation it points to (Pinocchio's
own functions take the quaternion as given and expect it normalised; `normalize` does that).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import E
from lagrangegen.spec.schema import FREE_FLYER_COORDINATES  # x, y, z, qx, qy, qz, qw: w last, as Pinocchio

VELOCITY = ("vx", "vy", "vz", "wx", "wy", "wz")  # linear, then angular, body axes
NQ_BASE, NV_BASE = len(FREE_FLYER_COORDINATES), len(VELOCITY)
QUATERNION = slice(3, NQ_BASE)  # where qx, qy, qz, qw are in q


def velocity_symbols(body: str) -> tuple[sp.Symbol, ...]:
    """Its 6 rates: body_vx, body_vy, body_vz (linear), body_wx, body_wy, body_wz (angular)."""
    return tuple(sp.Symbol(f"{body}_{suffix}", real=True) for suffix in VELOCITY)


@dataclass(frozen=True)
class FreeFlyer:
    """The free-flyer of a system: its body, at the start of q (7 entries) and of v (6)."""

    body: str
    coordinates: tuple[sp.Symbol, ...]  # x, y, z, qx, qy, qz, qw
    velocities: tuple[sp.Symbol, ...]  # vx, vy, vz, wx, wy, wz


def quaternion_rotation(qx, qy, qz, qw):
    """The rotation matrix of the quaternion divided by its norm (engine entries)."""
    return E.Matrix(_rotation_rows(qx, qy, qz, qw))


def _rotation_rows(qx, qy, qz, qw) -> list[list]:
    """The rotation matrix's rows of the quaternion divided by its norm, for engine symbols or
    numpy arrays alike: with s = 2 / |q|^2, R = 1 - s (...) as the unit formula, exact for any
    nonzero quaternion."""
    s = 2 / (qx**2 + qy**2 + qz**2 + qw**2)
    return [
        [1 - s * (qy**2 + qz**2), s * (qx * qy - qz * qw), s * (qx * qz + qy * qw)],
        [s * (qx * qy + qz * qw), 1 - s * (qx**2 + qz**2), s * (qy * qz - qx * qw)],
        [s * (qx * qz - qy * qw), s * (qy * qz + qx * qw), 1 - s * (qx**2 + qy**2)],
    ]


def placement(q) -> tuple:
    """(world-from-body rotation, body origin in the world) of the free-flyer at q (its 7 engine
    symbols)."""
    x, y, z, qx, qy, qz, qw = q
    return quaternion_rotation(qx, qy, qz, qw), E.Matrix([x, y, z])


def subspace():
    """S (6 x 6, rows angular then linear as derivation.spatial takes twists; columns in v's order,
    linear then angular): the body's twist is S times its six rates."""
    S = E.zeros(6, 6)
    for c in range(3):
        S[3 + c, c] = 1  # linear rates
        S[c, 3 + c] = 1  # angular rates
    return S


def rate_map(q):
    """The matrices W (P, 7, 6) with q' = W v for the free-flyer's coordinates at the
    configurations q (P x NQ, numpy): the position's rate R v_linear, the quaternion's
    q (x) (w, 0) / 2 (check's derivatives along the velocities, numerically)."""
    import numpy as np

    x, y, z, w = q[:, QUATERNION].T
    W = np.zeros((len(q), NQ_BASE, NV_BASE))
    W[:, :3, :3] = np.stack([np.stack(row, -1) for row in _rotation_rows(x, y, z, w)], -2)
    W[:, 3:6, 3:] = np.stack([np.stack([w, -z, y], -1), np.stack([z, w, -x], -1), np.stack([-y, x, w], -1)], -2) / 2
    W[:, 6, 3:] = -np.stack([x, y, z], -1) / 2
    return W
