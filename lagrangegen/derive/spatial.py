"""Featherstone's recursions on a serial chain, in link frames, for the recursive formulation:
D by the composite-rigid-body algorithm and C q' by Newton-Euler (at q'' = 0, without gravity).

Each link's inertia is carried to its parent once (composite inertias), and each force once per
ancestor, instead of summing m Jv^T Jv over every body: with the CSE, about 40 % fewer operations
in the Panda's D and C q'. Spatial vectors are (angular, linear); `model.chain.Joint` holds a
link's transform, motion subspace and spatial inertia.
"""

from __future__ import annotations

from lagrangegen.algebra import E
from lagrangegen.model.chain import Joint
from lagrangegen.model.kinematics import cross


def composite_inertia_matrix(joints: tuple[Joint, ...], n: int):
    """D (n x n) of the chain's links and motors."""
    composite = [joint.inertia for joint in joints]
    for k in range(len(joints) - 1, 0, -1):
        transform = joints[k].transform
        composite[k - 1] = composite[k - 1] + transform.T * composite[k] * transform
    D = E.zeros(n, n)
    for k, joint in enumerate(joints):
        force = composite[k] * joint.subspace  # the force that moves links k.. by a unit q'_k
        D[joint.index, joint.index] += (joint.subspace.T * force)[0, 0] + joint.armature
        for ancestor in range(k - 1, -1, -1):
            force = joints[ancestor + 1].transform.T * force
            entry = (joints[ancestor].subspace.T * force)[0, 0]
            D[joint.index, joints[ancestor].index] += entry
            D[joints[ancestor].index, joint.index] += entry
    return D


def newton_euler_forces(joints: tuple[Joint, ...], qd, n: int, gravity=None):
    """C q' (n x 1): the joint forces of the chain moving at q' with q'' = 0; with `gravity` (in
    the base's axes), C q' + G, the base accelerating upwards instead of gravity pulling down.
    (A motor's rotor, turning about a fixed axis at a rate set by one coordinate, adds none.)"""
    velocity, acceleration = E.zeros(6, 1), E.zeros(6, 1)
    if gravity is not None:
        acceleration[3, 0], acceleration[4, 0], acceleration[5, 0] = -gravity[0], -gravity[1], -gravity[2]
    forces = []
    for joint in joints:
        relative = joint.subspace * qd[joint.index]
        velocity = joint.transform * velocity + relative
        acceleration = joint.transform * acceleration + _motion_cross(velocity, relative)
        momentum = joint.inertia * velocity
        forces.append(joint.inertia * acceleration + _force_cross(velocity, momentum))
    out = E.zeros(n, 1)
    total = E.zeros(6, 1)
    for k in range(len(joints) - 1, -1, -1):
        total = forces[k] + total
        out[joints[k].index] = (joints[k].subspace.T * total)[0, 0]
        total = joints[k].transform.T * total
    return out


def _motion_cross(V, W):
    """V x W for twists: (w x a, w x b + v x a)."""
    top, bottom = cross(V[:3, 0], W[:3, 0]), cross(V[:3, 0], W[3:, 0]) + cross(V[3:, 0], W[:3, 0])
    return E.Matrix([*top, *bottom])


def _force_cross(V, f):
    """V x* f for a twist and a force (moment, force): (w x n + v x f, w x f)."""
    top, bottom = cross(V[:3, 0], f[:3, 0]) + cross(V[3:, 0], f[3:, 0]), cross(V[:3, 0], f[3:, 0])
    return E.Matrix([*top, *bottom])
