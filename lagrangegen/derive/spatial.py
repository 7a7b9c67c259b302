"""Recursions on a serial chain for the recursive formulation: D by the composite-rigid-body
algorithm and C q' (+ G) by Newton-Euler, in link frames (Featherstone), and the Christoffel C
by the composite algorithm of Echeandia and Wensing, in world axes.

Each link's inertia is carried to its parent once (composite inertias), and each force once per
ancestor, instead of summing m Jv^T Jv over every body: with the CSE, about 40 % fewer operations
in the Panda's D and C q'. Spatial vectors are (angular, linear); `model.chain.Joint` holds a
link's placement in its parent, motion subspace and inertial parameters.
"""

from __future__ import annotations

from lagrangegen.algebra import E
from lagrangegen.model.chain import Joint
from lagrangegen.model.kinematics import cross, skew


def composite_inertia_matrix(joints: tuple[Joint, ...], n: int):
    """D (n x n) of the chain's links and motors."""
    transforms = [link_transform(joint) for joint in joints]
    composite = [spatial_inertia(joint.mass, joint.com, joint.inertia) for joint in joints]
    for k in range(len(joints) - 1, 0, -1):
        composite[k - 1] = composite[k - 1] + transforms[k].T * composite[k] * transforms[k]
    D = E.zeros(n, n)
    for k, joint in enumerate(joints):
        force = composite[k] * joint.subspace  # the force that moves links k.. by a unit q'_k
        D[joint.index, joint.index] += (joint.subspace.T * force)[0, 0] + joint.armature
        for ancestor in range(k - 1, -1, -1):
            force = transforms[ancestor + 1].T * force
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
    transforms = [link_transform(joint) for joint in joints]
    forces = []
    for joint, transform in zip(joints, transforms):
        inertia = spatial_inertia(joint.mass, joint.com, joint.inertia)
        relative = joint.subspace * qd[joint.index]
        velocity = transform * velocity + relative
        acceleration = transform * acceleration + _motion_cross_matrix(velocity) * relative
        forces.append(inertia * acceleration + _force_cross_matrix(velocity) * (inertia * velocity))
    out = E.zeros(n, 1)
    total = E.zeros(6, 1)
    for k in range(len(joints) - 1, -1, -1):
        total = forces[k] + total
        out[joints[k].index] = (joints[k].subspace.T * total)[0, 0]
        total = transforms[k].T * total
    return out


def christoffel_matrix(joints: tuple[Joint, ...], qd, n: int):
    """The Christoffel C (n x n) of the chain's links, by the composite algorithm of Echeandia and
    Wensing (2021, "Numerical methods to compute the Coriolis matrix and Christoffel symbols for
    rigid-body systems"), in world axes about the world origin, where twists of joints add up
    and composite inertias are plain sums. Each body contributes its inertia I and the
    Christoffel-consistent B(v) = 1/2 ((v x*) I + (I v) xbar* - I (v x)); then, for joint j with
    the composites of links j.. and every ancestor i,
        C[i][j] = s_i . (Ic s_j' + Bc s_j),   C[j][i] = s_i' . (Ic s_j) + s_i . (Bc^T s_j),
    with s the joints' twists and s' = v x s their rates. (Rotors add nothing to C.)"""
    rotation, origin, velocity = E.eye(3), E.zeros(3, 1), E.zeros(6, 1)
    twists, inertias, factors = [], [], []
    for joint in joints:
        origin = origin + rotation * joint.offset
        rotation = rotation * joint.rotation
        angular = rotation * joint.subspace[:3, 0]
        linear = rotation * joint.subspace[3:, 0] + cross(origin, angular)  # about the world origin
        twist = E.Matrix([*angular, *linear])
        velocity = velocity + twist * qd[joint.index]
        inertia = spatial_inertia(joint.mass, origin + rotation * joint.com, rotation * joint.inertia * rotation.T)
        momentum = inertia * velocity
        twists.append((twist, _motion_cross_matrix(velocity) * twist))
        inertias.append(inertia)
        factors.append((_force_cross_matrix(velocity) * inertia + _momentum_matrix(momentum)
                        - inertia * _motion_cross_matrix(velocity)) / 2)
    for k in range(len(joints) - 1, 0, -1):  # composites of links k..
        inertias[k - 1] = inertias[k - 1] + inertias[k]
        factors[k - 1] = factors[k - 1] + factors[k]
    C = E.zeros(n, n)
    for j in range(len(joints) - 1, -1, -1):
        twist, rate = twists[j]
        pushed = inertias[j] * rate + factors[j] * twist
        carried = inertias[j] * twist
        reflected = factors[j].T * twist
        index = joints[j].index
        C[index, index] += (twist.T * pushed)[0, 0]
        for i in range(j - 1, -1, -1):
            ancestor, ancestor_rate = twists[i]
            C[joints[i].index, index] += (ancestor.T * pushed)[0, 0]
            C[index, joints[i].index] += (ancestor_rate.T * carried + ancestor.T * reflected)[0, 0]
    return C


def link_transform(joint: Joint):
    """6 x 6: a twist in the parent's frame, seen in the link's: (w, v) -> (R^T w, R^T (v - p x w))."""
    transpose = joint.rotation.T
    return _blocks(transpose, E.zeros(3, 3), -transpose * skew(joint.offset), transpose)


def spatial_inertia(mass, point, rotational):
    """6 x 6 about the axes' origin, of a body with its centre of mass at `point` and the
    rotational inertia `rotational` about it: [[I + m [c] [c]^T, m [c]], [m [c]^T, m 1]]."""
    moment = skew(point) * mass
    return _blocks(rotational + moment * skew(point).T, moment, moment.T, E.eye(3) * mass)


def _blocks(a, b, c, d):
    out = E.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            out[i, j], out[i, j + 3], out[i + 3, j], out[i + 3, j + 3] = a[i, j], b[i, j], c[i, j], d[i, j]
    return out


def _motion_cross_matrix(twist):
    """(v x): [[w x, 0], [v x, w x]]."""
    angular, linear = skew(twist[:3, 0]), skew(twist[3:, 0])
    return _blocks(angular, E.zeros(3, 3), linear, angular)


def _force_cross_matrix(twist):
    """(v x*) = -(v x)^T: [[w x, v x], [0, w x]]."""
    angular, linear = skew(twist[:3, 0]), skew(twist[3:, 0])
    return _blocks(angular, linear, E.zeros(3, 3), angular)


def _momentum_matrix(force):
    """(f xbar*), defined by (f xbar*) v = v x* f: [[-[n]x, -[f]x], [-[f]x, 0]]."""
    moment, linear = skew(force[:3, 0]), skew(force[3:, 0])
    return _blocks(-moment, -linear, -linear, E.zeros(3, 3))
