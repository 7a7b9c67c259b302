"""Forward dynamics by the articulated-body algorithm (Featherstone, Rigid Body Dynamics
Algorithms, 2008, ch. 7), symbolic on the recursions' tape: O(n) operations where D and its
factorization take O(n^3) on a chain. Whether generated code takes it or D's factorization is
decided by counting both (emit.code.routines), not by a size.

In link frames like the other recursions (derivation.spatial): velocities and accelerations are
(angular, linear) pairs. An articulated inertia is no rigid one (it has no mass and first moment
of its own), so it is kept as the three 3 x 3 blocks (A, B, C) of the symmetric 6 x 6 matrix
that maps a twist (w, v) to the force (A w + B v, B^T w + C v); a rigid body's is (J, [h]x, m 1).

It applies to a tree whose joints each have one coordinate of their own (not a free-flyer's six,
not shared by mimic joints) and whose kinetic energy is the links' and motors' alone (a
description's own kinetic terms add to D what no link carries).
"""

from __future__ import annotations

from lagrangegen.algebra import E
from lagrangegen.derivation.spatial import (_added, _force_cross, _force_in_parent, _inertia_times, _motion_cross,
                                        _pair, _scaled, _twist_in_link, as_is, columns, relative_twist,
                                        tree_parents)
from lagrangegen.model.chain import Joint
from lagrangegen.model.kinematics import skew


def applies(joints: tuple[Joint, ...] | None, n: int) -> bool:
    """Whether the algorithm gives these joints' accelerations: every coordinate moves exactly one
    joint, by one column."""
    if joints is None:
        return False
    moved = [index for joint in joints for index, _ in columns(joint)]
    return sorted(moved) == list(range(n)) and all(len(columns(joint)) <= 1 for joint in joints)


def articulated_accelerations(joints: tuple[Joint, ...], qd, n: int, forces, gravity=None, keep=as_is):
    """(q'', pivots), n x 1 each: the accelerations of the tree under the generalized forces
    `forces` (n x 1: B u - F and whatever the links do not give), the base accelerating upwards
    at -`gravity` (None: no weights), and each joint's articulated inertia along its axis plus
    its motor's armature d_k: D is positive definite exactly where all of them are positive
    (they are the pivots of D's factorization from the leaves up)."""
    parents = tree_parents(joints)
    zero = E.zeros(3, 1)
    # outward: velocities, velocity-product accelerations c, bias forces v x* I v
    velocities, products, inertias, biases = [], [], [], []
    for k, joint in enumerate(joints):
        parent = parents[k]
        velocity = _twist_in_link(velocities[parent] if parent >= 0 else (zero, zero), joint)
        product = (zero, zero)
        if joint.index is not None:
            relative = relative_twist(joint, qd)
            product = keep(_motion_cross(velocity, relative))
            velocity = _added(velocity, relative)
        velocity = keep(velocity)
        velocities.append(velocity)
        products.append(product)
        mass, moment, rotational = joint.inertia
        inertias.append((rotational, skew(moment), E.eye(3) * mass))
        biases.append(keep(_force_cross(velocity, _inertia_times(joint.inertia, *velocity))))
    # inward: each joint's articulated inertia and bias force, handed to its parent
    along, pivots, inverses, drives = [None] * len(joints), E.zeros(n, 1), [None] * len(joints), [None] * len(joints)
    for k in range(len(joints) - 1, -1, -1):
        joint, inertia, bias = joints[k], tuple(keep(block) for block in inertias[k]), biases[k]
        handed_inertia, handed_bias = inertia, bias
        for index, twist in columns(joint):
            U = keep(_articulated_times(inertia, twist))
            pivot = keep(_pair(twist, U) + joint.armature)
            inverse = keep(1 / pivot)
            drive = keep(forces[index] - _pair(twist, bias))
            pivots[index] = pivot
            along[k], inverses[k], drives[k] = U, inverse, drive
            scaled = keep(_scaled(U, inverse))  # U / d
            handed_inertia = _less_outer(inertia, U, scaled)
            handed_bias = _added(_added(bias, _articulated_times(handed_inertia, products[k])),
                                 _scaled(U, drive * inverse))
        parent = parents[k]
        if parent >= 0:
            inertias[parent] = _added(inertias[parent], _articulated_in_parent(handed_inertia, joint))
            biases[parent] = keep(_added(biases[parent], _force_in_parent(handed_bias, joint)))
    # outward: the accelerations
    qdd = E.zeros(n, 1)
    accelerations = []
    base = (zero, -gravity if gravity is not None else zero)
    for k, joint in enumerate(joints):
        parent = parents[k]
        acceleration = _added(_twist_in_link(accelerations[parent] if parent >= 0 else base, joint), products[k])
        for index, twist in columns(joint):
            qdd[index] = keep(inverses[k] * (drives[k] - _pair(along[k], acceleration)))
            acceleration = _added(acceleration, _scaled(twist, qdd[index]))
        accelerations.append(keep(acceleration))
    return qdd, pivots


def _articulated_times(inertia, twist):
    """The force (A w + B v, B^T w + C v) of an articulated inertia (A, B, C) at the twist (w, v)."""
    A, B, C = inertia
    w, v = twist
    return A * w + B * v, B.T * w + C * v


def _less_outer(inertia, U, scaled):
    """The blocks of I - U U^T / d, U = (Un, Uf) and `scaled` = U / d."""
    A, B, C = inertia
    (un, uf), (sn, sf) = U, scaled
    return _symmetric(A - un * sn.T), B - un * sf.T, _symmetric(C - uf * sf.T)


def _symmetric(block):
    """A block that is symmetric in value made so in form, its upper triangle mirrored: each
    entry below the diagonal is then the same expression as its mirror, computed once (the
    articulated inertias' A and C blocks; otherwise half of their entries are computed twice,
    a different product in each)."""
    out = E.zeros(3, 3)
    for i in range(3):
        for j in range(i, 3):
            out[i, j] = out[j, i] = block[i, j]
    return out


def _articulated_in_parent(inertia, joint: Joint):
    """An articulated inertia in link axes, in the parent's about its origin: X^T I X for the
    motion transform X of _twist_in_link, blockwise with the rotated blocks A1, B1, C1 and P =
    [p]x: (A1 - B1 P + P B1^T - P C1 P, B1 + P C1, C1)."""
    A, B, C = inertia
    R, P = joint.rotation, skew(joint.offset)
    A1, B1, C1 = _symmetric(R * A * R.T), R * B * R.T, _symmetric(R * C * R.T)
    PC = P * C1
    return _symmetric(A1 - B1 * P + P * B1.T - PC * P), B1 + PC, _symmetric(C1)
