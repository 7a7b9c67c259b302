"""Recursions on a serial chain for the recursive formulation: D by the composite-rigid-body
algorithm and C q' (+ G) by Newton-Euler, in link frames (Featherstone), and the Christoffel C
by the composite algorithm of Echeandia and Wensing, in the axes of one link.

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


def inertia_and_christoffel_matrices(joints: tuple[Joint, ...], qd, n: int):
    """(D, C), n x n each: D of the chain's links and motors, and their Christoffel C, from the
    same composites (for code computing both at once; D alone is cheaper by the link-frame
    recursion of `composite_inertia_matrix`). C by the composite algorithm of Echeandia and
    Wensing (2021, "Numerical methods to compute the Coriolis matrix and Christoffel symbols for
    rigid-body systems"): for joint j with the composites of links j.. and every ancestor i,
        C[i][j] = s_i . (Ic s_j' + Bc s_j),   C[j][i] = s_i' . (Ic s_j) + s_i . (Bc^T s_j),
    with s the joints' twists, s' = v x s their rates, Ic the composite inertia and
    Bc = 1/2 (Ic' + (hc xbar*)), Ic' = sum (v x*) I - I (v x) its rate and hc its momentum. All of
    it lies in one frame's axes, where composites are plain sums: those of the second link (any
    frame serves, the formulas being invariant; this one leaves out the first joint's rotation).
    Inertias are kept as (mass, first moment m c, rotational about the origin), and their rates
    (the first moment's, the rotational's) alike: 10 and 9 numbers, not 6 x 6 matrices.
    D[i][j] = s_i . (Ic s_j) comes with them. (Rotors add nothing to C.)"""
    twists, rates, inertias, inertia_rates, momenta = [], [], [], [], []
    angular, linear = E.zeros(3, 1), E.zeros(3, 1)  # the velocity of the link
    for joint, (rotation, origin) in zip(joints, _poses(joints, reference=min(1, len(joints) - 1))):
        axis = rotation * joint.subspace[:3, 0]
        twist = (axis, rotation * joint.subspace[3:, 0] + cross(origin, axis))
        angular, linear = angular + twist[0] * qd[joint.index], linear + twist[1] * qd[joint.index]
        twists.append(twist)
        rates.append((cross(angular, twist[0]), cross(linear, twist[0]) + cross(angular, twist[1])))
        com = origin + rotation * joint.com
        com_rate = linear + cross(angular, com)
        about_com = rotation * joint.inertia * rotation.T
        rotational = about_com + (E.eye(3) * _dot(com, com) - com * com.T) * joint.mass
        turning = skew(angular) * about_com
        rotational_rate = turning + turning.T + (E.eye(3) * (2 * _dot(com, com_rate)) - com * com_rate.T
                                                 - com_rate * com.T) * joint.mass
        inertias.append((joint.mass, com * joint.mass, rotational))
        inertia_rates.append((com_rate * joint.mass, rotational_rate))
        momenta.append((rotational * angular + cross(com, linear) * joint.mass, com_rate * joint.mass))
    for k in range(len(joints) - 1, 0, -1):  # composites of links k..
        for quantities in (inertias, inertia_rates, momenta):
            quantities[k - 1] = tuple(a + b for a, b in zip(quantities[k - 1], quantities[k]))
    D, C = E.zeros(n, n), E.zeros(n, n)
    for j in range(len(joints) - 1, -1, -1):
        twist = twists[j]
        driven = _inertia_rate_times(inertia_rates[j], *twist)  # Ic' s_j
        turned = _force_cross(twist, momenta[j])  # s_j x* hc = (hc xbar*) s_j
        pushed = _sum(_inertia_times(inertias[j], *rates[j]), _scaled(_sum(driven, turned), E.Rational(1, 2)))
        carried = _inertia_times(inertias[j], *twist)
        reflected = _scaled(_sum(driven, _scaled(turned, -1)), E.Rational(1, 2))  # Bc^T s_j
        index = joints[j].index
        D[index, index] += _pair(twist, carried) + joints[j].armature
        C[index, index] += _pair(twist, pushed)
        for i in range(j - 1, -1, -1):
            ancestor = joints[i].index
            entry = _pair(twists[i], carried)
            D[ancestor, index] += entry
            D[index, ancestor] += entry
            C[ancestor, index] += _pair(twists[i], pushed)
            C[index, ancestor] += _pair(rates[i], carried) + _pair(twists[i], reflected)
    return D, C


def _poses(joints: tuple[Joint, ...], reference: int):
    """(rotation, origin) of every link in the axes of link `reference`."""
    poses = [None] * len(joints)
    poses[reference] = (E.eye(3), E.zeros(3, 1))
    for k in range(reference + 1, len(joints)):
        rotation, origin = poses[k - 1]
        poses[k] = (rotation * joints[k].rotation, origin + rotation * joints[k].offset)
    for k in range(reference, 0, -1):
        rotation, origin = poses[k]
        parent = rotation * joints[k].rotation.T
        poses[k - 1] = (parent, origin - parent * joints[k].offset)
    return poses


def _inertia_times(inertia, angular, linear):
    """I s for I = (m, h = m c, rotational about the origin): (rot w + h x v, m v - h x w)."""
    mass, moment, rotational = inertia
    return rotational * angular + cross(moment, linear), linear * mass - cross(moment, angular)


def _inertia_rate_times(rate, angular, linear):
    """I' s, I' = (v x*) I - I (v x) = [[rot', [h']x], [[h']x^T, 0]] for rate = (h', rot')."""
    moment_rate, rotational_rate = rate
    return rotational_rate * angular + cross(moment_rate, linear), cross(angular, moment_rate)


def _force_cross(twist, force):
    """s x* f for s = (w, v), f = (n, f): (w x n + v x f, w x f)."""
    return cross(twist[0], force[0]) + cross(twist[1], force[1]), cross(twist[0], force[1])


def _pair(twist, force) -> object:
    """The power s . f of a twist (w, v) and a force (n, f): w . n + v . f."""
    return _dot(twist[0], force[0]) + _dot(twist[1], force[1])


def _sum(a, b):
    return a[0] + b[0], a[1] + b[1]


def _scaled(a, factor):
    return a[0] * factor, a[1] * factor


def _dot(a, b):
    return E.Add(*[x * y for x, y in zip(a, b)])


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
