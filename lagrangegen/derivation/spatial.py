"""Recursions on a kinematic tree (a serial chain is one) for the recursive formulation, all in
link frames: D by the
composite-rigid-body algorithm and C q' (+ G) by Newton-Euler (Featherstone), and the
Christoffel C by the composite algorithm of Echeandia and Wensing.

Each link's inertia is carried to its parent once (composite inertias), and each force once per
ancestor, instead of summing m Jv^T Jv over every body. Spatial vectors are pairs of 3-vectors
(angular, linear) and inertias triples (mass, first moment m c, rotational inertia about the
origin), never 6 x 6 matrices: a rotated 6 x 6 inertia keeps its mass as m (cos^2 + sin^2),
which no CSE removes (the Panda's D: 958 operations as 6 x 6 matrices, 479 as triples).
`model.chain.Joint` holds a link's placement in its parent, motion subspace and inertial
parameters; the joints come parents first, each naming its parent's position (`tree_parents`). A
fixed joint (index None) carries its link and adds no entries; joints may share a coordinate
(a mimic joint, whose subspace is scaled by its multiplier).
"""

from __future__ import annotations

from lagrangegen.algebra import E
from lagrangegen.model.chain import Joint
from lagrangegen.model.inertia import dot, moved_rotational, placed
from lagrangegen.model.kinematics import cross, skew


def as_is(quantity, label=None):
    """`keep` of the recursions when no tape records their quantities: nested expressions. (With
    a tape, `label` names what a quantity is, for people: see `algebra.Tape.keep`.)"""
    return quantity


# What the recursions' quantities of a link are, as labels for people (text and LaTeX name
# them so; emit.named): kinds of (angular, linear) pairs and of (mass, first moment, rotational
# inertia) triples, each of link k in its own axes.
VELOCITY = ("w", "v")  # the link's angular and linear velocity
ACCELERATION = ("dw", "dv")  # their rates at q'' = 0 (with gravity: the base accelerating up)
CLASSICAL = ("w", "dw", "a")  # angular velocity and acceleration, the origin's acceleration
FORCE = ("n", "f")  # the torque and force that move the link alone
SUBTREE_FORCE = ("nc", "fc")  # the same for the link and all it carries
INERTIA = ("m", "h", "I")  # mass, first moment m c, rotational inertia about the origin
COMPOSITE = ("mc", "hc", "Ic")  # the same of the link and all it carries
MEANINGS = {
    "w": "angular velocity", "v": "linear velocity of the origin",
    "dw": "angular acceleration at zero joint accelerations", "dv": "linear acceleration at zero joint accelerations (gravity: the base accelerating up)",
    "a": "acceleration of the origin (gravity: the base accelerating up)",
    "U": "acceleration of a point per its position from the origin, [dw]x + [w]x [w]x",
    "n": "torque on the link alone", "f": "force on the link alone",
    "nc": "torque on the link and all it carries", "fc": "force on the link and all it carries",
    "m": "mass", "h": "first moment of mass m c", "I": "inertia about the origin",
    "mc": "mass of the link and all it carries", "hc": "first moment of the link and all it carries",
    "Ic": "inertia of the link and all it carries, about the origin",
}


def tree_parents(joints: tuple[Joint, ...]) -> list[int]:
    """Each joint's parent position (-1: the base); -2 in a Joint means the joint before it."""
    return [k - 1 if joint.parent == -2 else joint.parent for k, joint in enumerate(joints)]


def _ancestors(parents: list[int], k: int):
    """(ancestor, the joint below it on the path from k) for each ancestor of k, nearest first."""
    below = k
    while parents[below] >= 0:
        yield parents[below], below
        below = parents[below]


def _composites(items: list, joints, parents, carry, keep, label=None) -> list:
    """Each item summed with its descendants' (carried to the parent by `carry`), children first;
    `label` (kinds) names the sums of a link and its subtree."""
    items = list(items)
    for k in range(len(joints) - 1, -1, -1):
        if parents[k] >= 0:
            parent = parents[k]
            items[parent] = keep(_added(items[parent], carry(items[k], joints[k])), _labels(label, parent))
    return items


def _labels(kinds, k: int):
    """The labels of a quantity of link k (numbered from 1) for `keep`: ("w", "v") -> (("w", 1), ("v", 1))."""
    return None if kinds is None else tuple((kind, k + 1) for kind in kinds)


def composite_inertia_matrix(joints: tuple[Joint, ...], n: int, keep=as_is):
    """D (n x n) of the tree's links and motors."""
    parents = tree_parents(joints)
    composites = _composites([keep(joint.inertia, _labels(INERTIA, k)) for k, joint in enumerate(joints)],
                             joints, parents, _inertia_in_parent, keep, COMPOSITE)
    D = E.zeros(n, n)
    for k, joint in enumerate(joints):
        for index, twist in columns(joint):
            force = keep(_inertia_times(composites[k], *twist))  # moves link k and its subtree by a unit rate
            for other, other_twist in columns(joint):  # the joint's own block (one entry but for a free joint)
                D[other, index] += _pair(other_twist, force)
            D[index, index] += joint.armature
            for ancestor, below in _ancestors(parents, k):
                force = keep(_force_in_parent(force, joints[below]))
                for other, axis in columns(joints[ancestor]):
                    entry = _pair(axis, force)
                    D[index, other] += entry
                    D[other, index] += entry
    return D


def newton_euler_forces(joints: tuple[Joint, ...], qd, n: int, gravity=None, keep=as_is, qdd=None,
                        totals_only: bool = False):
    """C q' (n x 1): the joint forces of the chain moving at q' with q'' = 0; with `gravity` (in
    the base's axes), C q' + G, the base accelerating upwards instead of gravity pulling down;
    with `qdd`, the links' part of D q'' too (the recursive Newton-Euler inverse dynamics; the
    motors' armature is the caller's). (A motor's rotor, turning about a fixed axis at a rate set
    by one coordinate, adds nothing to C q'.)

    In the classical form of Khalil and Kleinfinger (as SYMORO generates it) rather than the
    spatial one: each link's angular velocity w and acceleration w', and its origin's
    acceleration a, in its own axes; then F = m a + w' x h + w x (w x h) and
    N = J w' + w x (J w) + h x a with the standard parameters (m, h = m c, J about the origin).
    The origins' velocities are never needed: the PUMA's inverse dynamics with general inertial
    parameters (modified DH) 849 operations in the spatial form, 680 in this one."""
    parents = tree_parents(joints)
    zero = E.zeros(3, 1)
    base = (zero, zero, -gravity if gravity is not None else zero, E.zeros(3, 3))
    motions, forces = [], []
    for k, joint in enumerate(joints):
        angular, turning, linear = _classical_motion(motions[parents[k]] if parents[k] >= 0 else base, joint,
                                                     qd, qdd)
        angular, turning, linear = keep((angular, turning, linear), _labels(CLASSICAL, k))
        # U = [w']x + [w]x [w]x: a point fixed at r accelerates at a + U r (its products shared by
        # the force and every child's origin: SYMORO's form)
        rates = keep(skew(turning) + skew(angular) * skew(angular), ("U", k + 1))
        motions.append((angular, turning, linear, rates))
        mass, moment, rotational = joint.inertia
        forces.append(keep((rotational * turning + cross(angular, rotational * angular) + cross(moment, linear),
                            linear * mass + rates * moment), _labels(FORCE, k)))
    totals = _composites(forces, joints, parents, _force_in_parent, keep, SUBTREE_FORCE)  # of each subtree, in its link's axes
    if totals_only:
        return totals
    out = E.zeros(n, 1)
    for joint, total in zip(joints, totals):
        for index, twist in columns(joint):
            out[index] += _pair(twist, total)
    return out


def _classical_motion(parent, joint: Joint, qd, qdd):
    """(w, w', a) of a link in its axes from its parent's (w, w', a, U): a the classical
    acceleration of its origin. The joint's relative twist (s, t) per unit rate moves the origin
    at R t q' in the parent's axes, which adds 2 w x t q' + (s q') x (t q') + t q'' to a."""
    angular, turning, linear, rates = parent
    transpose = joint.rotation.T
    linear = transpose * (linear + rates * joint.offset)
    angular, turning = transpose * angular, transpose * turning
    if joint.index is None:
        return angular, turning, linear
    spin, push = relative_twist(joint, qd)
    turning = turning + cross(angular, spin)
    linear = linear + cross(angular, push) * 2 + cross(spin, push)  # a free joint's: w x v, as it should
    if qdd is not None:
        turn, slide = relative_twist(joint, qdd)
        turning, linear = turning + turn, linear + slide
    return angular + spin, turning, linear


def joint_kinematics(joints: tuple[Joint, ...], qd, gravity=None, keep=as_is, qdd=None):
    """(velocities, accelerations) of the links, each an (angular, linear) pair in the link's
    axes: the accelerations with q'' = `qdd` (None: 0) and the base accelerating upwards at
    -`gravity` (None: not at all)."""
    parents = tree_parents(joints)
    base = (E.zeros(3, 1), E.zeros(3, 1))
    base_acceleration = (E.zeros(3, 1), -gravity) if gravity is not None else base
    velocities, accelerations = [], []
    for k, joint in enumerate(joints):
        parent = parents[k]
        velocity = keep(_twist_in_link(velocities[parent] if parent >= 0 else base, joint))
        acceleration = _twist_in_link(accelerations[parent] if parent >= 0 else base_acceleration, joint)
        if joint.index is not None:
            relative = relative_twist(joint, qd)
            acceleration = _added(acceleration, _motion_cross(velocity, relative))
            if qdd is not None:
                acceleration = _added(acceleration, relative_twist(joint, qdd))
            velocity = _added(velocity, relative)
        velocities.append(keep(velocity, _labels(VELOCITY, k)))
        accelerations.append(keep(acceleration, _labels(ACCELERATION, k)))
    return velocities, accelerations


def kinetic_energy(joints: tuple[Joint, ...], qd, keep=as_is):
    """T of the tree's links and motors: 1/2 sum of s . (I s) over the links' twists s in their
    own axes, and 1/2 J_m q'^2 of each motor: O(n), where q'^T D q' / 2 takes O(n^2)."""
    parents = tree_parents(joints)
    velocities, total = [], E.Integer(0)
    zero = (E.zeros(3, 1), E.zeros(3, 1))
    for k, joint in enumerate(joints):
        velocity = _twist_in_link(velocities[parents[k]] if parents[k] >= 0 else zero, joint)
        if joint.index is not None:
            velocity = _added(velocity, relative_twist(joint, qd))
        velocity = keep(velocity)
        velocities.append(velocity)
        total += _pair(velocity, _inertia_times(joint.inertia, *velocity)) / 2
        if joint.index is not None and joint.armature != 0:
            total += joint.armature * qd[joint.index] ** 2 / 2
    return total


def joint_motions(joints: tuple[Joint, ...], keep=as_is) -> list[list]:
    """Per link: [(coordinate, the twist of that coordinate's joint per unit rate, in this link's
    axes)] for the joints from the base to it (the columns of its body Jacobian)."""
    parents = tree_parents(joints)
    motions = []
    for k, joint in enumerate(joints):
        above = motions[parents[k]] if parents[k] >= 0 else []
        motion = [(index, keep(_twist_in_link(twist, joint))) for index, twist in above]
        motion.extend(columns(joint))
        motions.append(motion)
    return motions


def link_placements(joints: tuple[Joint, ...], base, keep=as_is) -> list[tuple]:
    """(world-from-link rotation, origin in the world) of each link; `base` the base's."""
    parents = tree_parents(joints)
    placements = []
    for k, joint in enumerate(joints):
        rotation, origin = placements[parents[k]] if parents[k] >= 0 else base
        placements.append((keep(rotation * joint.rotation), keep(origin + rotation * joint.offset)))
    return placements


def frame_kinematics(joints: tuple[Joint, ...], n: int, qd, base, frames, keep=as_is) -> list[tuple]:
    """(position, rotation, J, J' q') in world axes of each frame (link, point, turn): at `point`
    turned by `turn` in link `link`'s axes (see model.frames), from the links' placements, body
    Jacobians and their accelerations at q'' = 0, each computed once for all the frames."""
    placements = link_placements(joints, base, keep)
    velocities, accelerations = joint_kinematics(joints, qd, keep=keep)
    motions = joint_motions(joints, keep)
    out = []
    for link, point, turn in frames:
        rotation, origin = placements[link]
        jacobian = E.zeros(6, n)
        for index, (angular, linear) in motions[link]:
            moving = rotation * (linear + cross(angular, point))
            turning = rotation * angular
            for i in range(3):
                jacobian[i, index] += moving[i]
                jacobian[3 + i, index] += turning[i]
        (w, v), (dw, dv) = velocities[link], accelerations[link]
        classical = dv + cross(dw, point) + cross(w, v + cross(w, point))
        out.append((origin + rotation * point, rotation * turn, jacobian,
                    E.Matrix(list(rotation * classical) + list(rotation * dw))))
    return out


def centroidal_quantities(joints: tuple[Joint, ...], qd, n: int, keep=as_is):
    """(mass, centre of mass (3 x 1), A_G (6 x n), A_G' v (6 x 1)) of the tree, in world axes, as
    Pinocchio's centerOfMass and computeCentroidalMap(TimeVariation): A_G v the momentum, linear
    then angular about the centre of mass. From the composites of the composite-rigid-body
    algorithm: joint k's column is its subtree's momentum per unit rate, Ic_k s, carried to the
    world and the centre of mass; A_G' v the total force that moves the tree at q'' = 0 without
    gravity (the rate of its momentum: about the moving centre of mass too, as c' x M c' = 0)."""
    parents = tree_parents(joints)
    placements = link_placements(joints, (E.eye(3), E.zeros(3, 1)), keep)
    composites = _composites([keep(joint.inertia, _labels(INERTIA, k)) for k, joint in enumerate(joints)],
                             joints, parents, _inertia_in_parent, keep, COMPOSITE)
    roots = [k for k in range(len(joints)) if parents[k] < 0]
    mass, moment = E.Integer(0), E.zeros(3, 1)
    for k in roots:
        rotation, origin = placements[k]
        mass += composites[k][0]
        moment += rotation * composites[k][1] + origin * composites[k][0]
    com = keep(moment / mass)

    def about_com(k, force):  # (torque, force) in link k's axes about its origin -> (force, torque about c), world axes
        rotation, origin = placements[k]
        linear = rotation * force[1]
        return list(linear) + list(rotation * force[0] + cross(origin - com, linear))

    AG = E.zeros(6, n)
    for k, joint in enumerate(joints):
        for index, twist in columns(joint):
            for row, value in enumerate(about_com(k, keep(_inertia_times(composites[k], *twist)))):
                AG[row, index] = value
    totals = newton_euler_forces(joints, qd, n, None, keep, totals_only=True)
    rate = E.zeros(6, 1)
    for k in roots:
        rate += E.Matrix(about_com(k, totals[k]))
    return mass, com, AG, rate


def inertia_and_christoffel_matrices(joints: tuple[Joint, ...], qd, n: int, keep=as_is):
    """(D, C), n x n each: D of the chain's links and motors, and their Christoffel C, from the
    same composites (for code computing both at once; D alone is cheaper by
    `composite_inertia_matrix`). C by the composite algorithm of Echeandia and Wensing (2021,
    "Numerical methods to compute the Coriolis matrix and Christoffel symbols for rigid-body
    systems"): for joint j with the composites of links j.. and every ancestor i,
        C[i][j] = s_i . (Ic s_j' + Bc s_j),   C[j][i] = s_i' . (Ic s_j) + s_i . (Bc^T s_j),
    with s the joints' twists, s' = v x s their rates, Ic the composite inertia and
    Bc = 1/2 (Ic' + (hc xbar*)), Ic' = sum (v x*) I - I (v x) its rate and hc its momentum;
    D[i][j] = s_i . (Ic s_j) comes with them. Here in link frames, as the composite-rigid-body
    algorithm works: composites are carried to the parent (an inertia's rate is carried as an
    inertia of no mass), the three forces of joint j up to each ancestor, where s_i is the
    joint's own constant twist (in one frame's axes instead, every body's inertia would have to
    be rotated there: the Panda's C 12 % more operations). (Rotors add nothing to C.)"""
    parents = tree_parents(joints)
    velocities, inertias, inertia_rates, momenta = [], [], [], []  # the last two halved, as Bc takes them
    for k, joint in enumerate(joints):
        parent = parents[k]
        velocity = _twist_in_link(velocities[parent] if parent >= 0 else (E.zeros(3, 1), E.zeros(3, 1)), joint)
        if joint.index is not None:  # the link's, in its axes
            velocity = _added(velocity, relative_twist(joint, qd))
        velocity = keep(velocity, _labels(VELOCITY, k))
        velocities.append(velocity)
        angular, linear = velocity
        inertia = keep(joint.inertia, _labels(INERTIA, k))
        inertias.append(inertia)
        mass, moment, rotational = inertia
        # the rate of the first moment m c' = m v + w x h, and of the rotational inertia about
        # the origin [w] J + ([w] J)^T + 2 (v.h) 1 - v h^T - h v^T, each halved as Bc takes them
        moment_rate = keep((linear * mass + cross(angular, moment)) / 2)
        turning = skew(angular) * (rotational / 2)
        inertia_rates.append(keep((E.Integer(0), moment_rate, turning + turning.T + moved_rotational(linear, moment / 2))))
        # I v = (J w + h x v, m v + w x h): the linear part is the first moment's rate, already made
        momenta.append(keep(((rotational / 2) * angular + cross(moment, linear) / 2, moment_rate)))
    # composites of each subtree, in its link's axes
    inertias = _composites(inertias, joints, parents, _inertia_in_parent, keep, COMPOSITE)
    inertia_rates = _composites(inertia_rates, joints, parents, _inertia_in_parent, keep)
    momenta = _composites(momenta, joints, parents, _force_in_parent, keep)
    D, C = E.zeros(n, n), E.zeros(n, n)
    for j in range(len(joints) - 1, -1, -1):
        own = columns(joints[j])
        for index, twist in own:
            driven = keep(_inertia_times(inertia_rates[j], *twist))  # Ic' s_j / 2 (a rate has no mass)
            turned = keep(_force_cross(twist, momenta[j]))  # s_j x* hc / 2 = (hc xbar*) s_j / 2
            pushed = keep(_added(_inertia_times(inertias[j], *_motion_cross(velocities[j], twist)),
                                 _added(driven, turned)))
            carried = keep(_inertia_times(inertias[j], *twist))
            reflected = keep(_added(driven, _scaled(turned, -1)))  # Bc^T s_j
            for other, other_twist in own:  # C[i][j] = s_i . (Ic s_j' + Bc s_j) within the joint too
                D[other, index] += _pair(other_twist, carried)
                C[other, index] += _pair(other_twist, pushed)
            D[index, index] += joints[j].armature
            for i, below in _ancestors(parents, j):
                pushed, carried, reflected = (keep(_force_in_parent(f, joints[below])) for f in (pushed, carried, reflected))
                for ancestor, axis in columns(joints[i]):
                    entry = _pair(axis, carried)
                    D[ancestor, index] += entry
                    D[index, ancestor] += entry
                    C[ancestor, index] += _pair(axis, pushed)
                    C[index, ancestor] += _pair(_motion_cross(velocities[i], axis), carried) + _pair(axis, reflected)
    return D, C


def columns(joint: Joint) -> list[tuple]:
    """[(velocity index, the joint's twist per unit rate of it, in link axes, as (angular,
    linear))]: one for a joint of one coordinate, six for a free-flyer (model.free_flyer), none for
    a fixed joint."""
    if joint.index is None:
        return []
    subspace = joint.subspace
    return [(joint.index + c, (subspace[:3, c], subspace[3:, c])) for c in range(subspace.shape[1])]


def relative_twist(joint: Joint, rates) -> tuple:
    """The link's twist relative to its parent, (angular, linear) in link axes, at these rates."""
    twist = (E.zeros(3, 1), E.zeros(3, 1))
    for index, column in columns(joint):
        twist = _added(twist, _scaled(column, rates[index]))
    return twist


def _inertia_in_parent(inertia, joint: Joint):
    """A link-axes inertia in the parent's axes about the parent's origin."""
    return placed(inertia, joint.rotation, joint.offset)


def _twist_in_link(twist, joint: Joint):
    """A twist in the parent's axes, in the link's: (R^T w, R^T (v - p x w))."""
    transpose = joint.rotation.T
    return transpose * twist[0], transpose * (twist[1] - cross(joint.offset, twist[0]))


def _force_in_parent(force, joint: Joint):
    """A force in the link's axes, in the parent's: (R n + p x R f, R f)."""
    linear = joint.rotation * force[1]
    return joint.rotation * force[0] + cross(joint.offset, linear), linear


def _motion_cross(twist, other):
    """v x s for twists v = (w, v), s = (a, b): (w x a, w x b + v x a)."""
    return cross(twist[0], other[0]), cross(twist[0], other[1]) + cross(twist[1], other[0])


def _inertia_times(inertia, angular, linear):
    """I s for I = (m, h = m c, rotational about the origin): (rot w + h x v, m v - h x w)."""
    mass, moment, rotational = inertia
    return rotational * angular + cross(moment, linear), linear * mass - cross(moment, angular)


def _force_cross(twist, force):
    """s x* f for s = (w, v), f = (n, f): (w x n + v x f, w x f)."""
    return cross(twist[0], force[0]) + cross(twist[1], force[1]), cross(twist[0], force[1])


def _pair(twist, force) -> object:
    """The power s . f of a twist (w, v) and a force (n, f): w . n + v . f."""
    return dot(twist[0], force[0]) + dot(twist[1], force[1])


def _added(a, b):
    return tuple(x + y for x, y in zip(a, b))


def _scaled(a, factor):
    return a[0] * factor, a[1] * factor


