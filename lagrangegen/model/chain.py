"""Serial chains by Denavit-Hartenberg parameters: frames, link bodies, motors and friction.

Standard DH (distal): frame i from frame i-1 by Rz(theta) Tz(d) Tx(a) Rx(alpha).
Modified DH (Craig, proximal): frame i from frame i-1 by Rx(alpha) Tx(a) Rz(theta) Tz(d).
A revolute joint moves theta = q + offset, a prismatic one d = q + offset. Each link's
velocities are propagated in its own frame (model.kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from lagrangegen.algebra import E, rebuilt, to_engine
from lagrangegen.model.bodies import Body, elementary_rotation, first_moment, inertia_matrix, rotation_matrix
from lagrangegen.model.inertia import about_origin, com_form, moved, placed
from lagrangegen.model.kinematics import (Frame, angular_jacobian, child_frame, point_height, point_jacobian,
                                          point_rate, world_frame)
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import ChainSpec, Expr, LinkSpec
from lagrangegen.trig import canonical


@dataclass(frozen=True)
class Joint:
    """One link of a serial chain, as the recursions of lagrangegen.derivation.spatial take it."""

    index: int | None  # of its coordinate; None for a fixed joint (it carries, and adds no entries)
    rotation: object  # 3 x 3: link-to-parent
    offset: object  # 3 x 1: the link's origin in parent axes
    # 6 x 1: the link's twist (angular, linear) relative to its parent per unit q', link axes; a
    # free-flyer's 6 x 6, one column per rate from `index` on (derivation.spatial.columns)
    subspace: object
    inertia: tuple  # (mass, first moment m c, rotational inertia about the origin), link axes (model.inertia)
    armature: object  # the motor's ratio^2 * inertia (0 without a motor)
    parent: int = -2  # the position of its parent among the joints, -1 for the base; -2: the one before
    name: str = ""  # of its link (chain link k: "linkk"; a body on a joint: the body's)
    # (rotation, origin) of the link's own frame, the one the description gives its com and
    # inertia in, in the frame the recursions place the link in (at its joint); None: the same
    body_frame: tuple | None = None
    com_form: tuple | None = None  # (com, inertia about it) in link axes where given so (model.inertia.moved)


def fixed_links_carried(joints) -> tuple[Joint, ...]:
    """The joints with each fixed joint's link, and all it carries, merged into the link that
    carries it (its inertia placed in that link's axes and added), as Pinocchio merges them: the
    recursions then compute no motion and no force of a link that only rides on another (a URDF's
    sensor mounts, flanges, covers: Baxter has 37). The regressor's parameters are the merged
    ones, as Pinocchio's. A link fixed to the base keeps its own: it never moves."""
    from lagrangegen.derivation.spatial import tree_parents  # (derivation imports the model)

    joints = list(joints)
    parents = tree_parents(joints)
    for k in range(len(joints) - 1, -1, -1):  # (children come after their parents)
        joint, parent = joints[k], parents[k]
        mass, moment, rotational = joint.inertia
        if joint.index is not None or parent < 0 or (mass == 0 and moment.is_zero_matrix and rotational.is_zero_matrix):
            continue
        carrier = joints[parent]
        merged = tuple(a + b for a, b in zip(carrier.inertia, placed(joint.inertia, joint.rotation, joint.offset)))
        joints[parent] = replace(carrier, inertia=_constants_folded(merged), com_form=None)
        joints[k] = replace(joint, inertia=(E.Integer(0), E.zeros(3, 1), E.zeros(3, 3)), com_form=None)
    return tuple(joints)


def _constants_folded(inertia: tuple) -> tuple:
    """A triple with its constants as doubles (algebra.rebuilt, as generated code takes them):
    placed through a fixed joint's exact rotation, each entry is a sum of products of sin and
    cos of its rpy angles, and through a dozen of them an expression every later walk of the
    recursions would go through again (a chain carrying 12 links: minutes)."""
    mass, moment, rotational = inertia
    entries = rebuilt([mass, *moment, *rotational], numbers=())
    return entries[0], E.Matrix(3, 1, entries[1:4]), E.Matrix(3, 3, entries[4:])


@dataclass(frozen=True)
class FrictionTerm:
    """A part of F linear in one coefficient: F = value * column (sympy), for the regressor."""

    name: str  # "link2.fv" (viscous), "link2.fc" (Coulomb), ...
    value: object
    column: tuple  # n entries


@dataclass(frozen=True)
class Chain:
    """The chain's bodies and forces, in the algebra engine (lagrangegen.algebra.E)."""

    bodies: tuple[Body, ...]  # links, then motor rotors
    frames: dict[str, Frame]  # "link1", ... for bodies given on a link's frame
    dissipation: object  # viscous joint damping, Rayleigh's function
    friction: tuple  # Coulomb friction forces, one per coordinate (sympy: sign and tanh)
    friction_terms: tuple[FrictionTerm, ...]  # the damping and friction, coefficient by coefficient
    # The links in spatial form, where each link moves by its own coordinate on a fixed base
    # (a fixed base changes neither D nor C); else None.
    joints: tuple[Joint, ...] | None
    base_gravity: object | None  # 3 x 1: the gravitational acceleration in the base's axes
    base_placement: tuple = (E.eye(3), E.zeros(3, 1))  # (world-from-base rotation, base origin in the world)


def build_chain(spec: ChainSpec, table: SymbolTable, gravity) -> Chain:
    q = table.q
    n = len(q)
    frame = world_frame(n, gravity)
    if spec.base_position is not None or spec.base_rotation is not None:
        position = E.Matrix([table.engine_position(e, "chain base position") for e in spec.base_position or ()]
                            or [0, 0, 0])
        rotation = (rotation_matrix(spec.base_rotation, table, "chain base") if spec.base_rotation is not None
                    else E.eye(3))
        frame = child_frame(frame, rotation, position, q, table.qd, table.form)
    base_gravity = frame.gravity
    base_placement = (frame.rotation, frame.origin)
    links, motors, frames, joints = [], [], {}, []
    serial = all(e == 0 for e in list(frame.angular) + list(frame.linear))  # the base stays
    dissipation = E.Integer(0)
    friction = [sp.Integer(0)] * n
    terms = []
    unit = lambda index, value: tuple(value if k == index else sp.Integer(0) for k in range(n))
    previous = (E.Integer(0),) * 3  # (a, alpha, fixed d) of the row before, for the joints' frames
    for number, link in enumerate(spec.links, start=1):
        what = f"chain link {number}"
        coordinate = table.value(link.coordinate.text, link.coordinate.where)
        index = table.coordinates.index(coordinate)
        velocity = table.velocities[index]
        rotation, offset = _dh_transform(spec.convention, link, to_engine(coordinate), table, what)
        frame = child_frame(frame, rotation, offset, q, table.qd, table.form)
        frames[f"link{number}"] = frame
        inertia, given = link_inertia(link, table, what)
        com, about_com = given if given is not None else com_form(inertia)
        rotates = link.inertia is not None or link.first_moment is not None  # else a point mass
        body = _link_body(f"link{number}", inertia[0], com, about_com if rotates else None, frame, table)
        links.append(body)
        armature = E.Integer(0)
        if link.motor is not None:
            ratio = table.engine_position(link.motor.ratio, f"{what}: motor ratio")
            rotor = E.zeros(1, n)
            rotor[0, index] = ratio
            rotor_inertia = E.Matrix([[table.engine_position(link.motor.inertia, f"{what}: motor inertia")]])
            motors.append(Body(f"motor{number}", E.Integer(0), None, rotor, rotor_inertia, E.Integer(0)))
            armature = ratio**2 * rotor_inertia[0, 0]
        joint_rotation, joint_offset, previous, body_frame = _at_the_joint(
            spec.convention, link, to_engine(coordinate), previous, _numbers(inertia), table, what)
        joint_inertia, joint_given = moved(inertia, given, *body_frame)
        joints.append(spatial_joint(index, to_engine(coordinate), joint_rotation, joint_offset, joint_inertia, armature,
                                    name=f"link{number}", body_frame=body_frame, com_form=joint_given))
        if link.damping is not None:
            dissipation += table.engine_position(link.damping, f"{what}: damping") * table.qd[index]**2 / 2
            terms.append(FrictionTerm(f"link{number}.fv", table.parse_position(link.damping, f"{what}: damping"),
                                      unit(index, velocity)))
        if link.coulomb is not None:
            level, shape = coulomb_parts(table, link.coulomb, link.coulomb_smoothing, velocity, what)
            friction[index] += level * shape
            terms.append(FrictionTerm(f"link{number}.fc", level, unit(index, shape)))
    serial = serial and len({j.index for j in joints}) == len(joints)
    return Chain(tuple(links + motors), frames, dissipation, tuple(friction), tuple(terms),
                 tuple(joints) if serial else None, base_gravity, base_placement)


def coulomb_parts(table: SymbolTable, level: Expr, smoothing: Expr | None, rate, what: str):
    """Dry friction on a rate as (level, shape): the force level sign(rate), or level
    tanh(rate / smoothing), smooth for simulation (a smoothing of 0 would divide by 0)."""
    force = table.parse_position(level, f"{what}: coulomb")
    if smoothing is None:
        return force, sp.sign(rate)
    width = table.parse_position(smoothing, f"{what}: coulomb_smoothing")
    table.require_nonzero(width, smoothing, f"{what}: coulomb_smoothing")
    return force, sp.tanh(rate / width)


def spatial_joint(index: int | None, coordinate, rotation, offset, inertia, armature=E.Integer(0),
                  parent: int = -2, name: str = "", body_frame: tuple | None = None,
                  com_form: tuple | None = None) -> Joint:
    """A link in spatial form; `coordinate` is the symbol it moves with (None for a fixed joint),
    its motion subspace the derivative of its placement by it (constant for a DH row or a joint
    about a fixed axis); `inertia` the standard triple in link axes, `com_form` (com, inertia
    about it) where it was given so (model.inertia)."""
    subspace = E.zeros(6, 1)
    if coordinate is not None:
        angular = angular_jacobian(rotation, [coordinate], canonical)
        linear = (rotation.T * offset.diff(coordinate)).applyfunc(canonical)
        subspace = E.Matrix([angular[0, 0], angular[1, 0], angular[2, 0], linear[0], linear[1], linear[2]])
    return Joint(index, rotation, offset, subspace, inertia, armature, parent, name, body_frame, com_form)


def _at_the_joint(convention: str, link: LinkSpec, coordinate, previous, numbers: bool, table: SymbolTable,
                  what: str):
    """A DH link as the recursions take it: in the frame at its joint's axis, turned by the joint,
    with the link's fixed offset along a revolute axis (d) moved to the link's side. Returns
    (rotation and origin in the previous such frame, what the next row needs: (a, alpha, d) to
    place it, and (rotation, origin) of the link's own frame there).

    Standard DH puts link i's frame at the far end, Tz(d) Tx(a) Rx(alpha) after the joint's own
    rotation; carried through those constants, each link's quantities cost the recursions about
    a quarter more operations than the same arm in modified DH (a random 6-joint arm: forward
    dynamics 982 against 760), so they move to the next joint's placement. In either convention a
    revolute joint's fixed d then sits with the link it moves with, as a URDF places it (5 % fewer
    operations than with the joint: the Panda's inverse dynamics 764 against 801), where
    `numbers`, the link's inertial parameters are numbers, whose move folds into constants; symbolic
    ones it would cost products (the PUMA's inverse dynamics in general standard parameters 718
    against 694). A prismatic joint's d is its coordinate and stays."""
    a, alpha, theta, d = _dh_parameters(link, coordinate, table, what)
    previous_a, previous_alpha, previous_d = previous
    placed_a, placed_alpha = (previous_a, previous_alpha) if convention == "dh" else (a, alpha)
    moves = link.joint == "revolute" and numbers  # the fixed d to the link's side
    slide = E.Integer(0) if moves else d
    rotation = elementary_rotation("x", placed_alpha) * elementary_rotation("z", theta)
    origin = E.Matrix([placed_a, -E.sin(placed_alpha) * slide, previous_d + E.cos(placed_alpha) * slide])
    along = d if moves else E.Integer(0)
    if convention == "dh":  # the link's frame is Tz(d) Tx(a) Rx(alpha) from the joint's
        return rotation, origin, (a, alpha, along), (elementary_rotation("x", alpha), E.Matrix([a, 0, along]))
    return rotation, origin, (E.Integer(0), E.Integer(0), along), (E.eye(3), E.Matrix([0, 0, along]))


def _numbers(inertia: tuple) -> bool:
    mass, moment, rotational = inertia
    return all(e.is_Number for e in [mass, *moment, *rotational])


def _dh_parameters(link: LinkSpec, coordinate, table: SymbolTable, what: str):
    """(a, alpha, theta, d) of a DH row, the joint's coordinate in theta or d."""
    value = lambda e: table.engine_position(e, f"{what}: DH parameter") if e is not None else E.Integer(0)
    a, alpha, offset = value(link.a), value(link.alpha), value(link.offset)
    if link.joint == "revolute":
        return a, alpha, coordinate + offset, value(link.d)
    return a, alpha, value(link.theta), coordinate + offset


def _dh_transform(convention: str, link: LinkSpec, coordinate, table: SymbolTable, what: str):
    """(rotation child-to-parent, origin of the child in parent axes) of one DH row."""
    a, alpha, theta, d = _dh_parameters(link, coordinate, table, what)
    if convention == "dh":
        rotation = elementary_rotation("z", theta) * elementary_rotation("x", alpha)
        origin = E.Matrix([a * E.cos(theta), a * E.sin(theta), d])
    else:
        rotation = elementary_rotation("x", alpha) * elementary_rotation("z", theta)
        origin = E.Matrix([a, -E.sin(alpha) * d, E.cos(alpha) * d])
    return rotation, origin


def link_inertia(link: LinkSpec, table: SymbolTable, what: str) -> tuple:
    """(the link's standard triple in its own frame, its com form (com, inertia about it) where
    given so, else None) (model.inertia): from mass, com and inertia about the com, or from the
    standard form as given, the first moment (or com) and the inertia about the origin."""
    mass = table.engine_constant(link.mass, f"{what}: mass") if link.mass is not None else E.Integer(0)
    rotational = E.zeros(3, 3)
    if link.inertia is not None:
        rotational = inertia_matrix([table.engine_constant(e, f"{what}: inertia") for e in link.inertia],
                                    link.inertia_where, f"{what}: inertia")
    if link.first_moment is not None:
        return (mass, first_moment(link.first_moment, mass, table, what, "the link"), rotational), None
    com = E.Matrix([table.engine_constant(e, f"{what}: com") for e in link.com]) if link.com else E.zeros(3, 1)
    if link.inertia_about == "origin":
        return (mass, com * mass, rotational), None
    return about_origin(mass, com, rotational), (com, rotational)


def _link_body(name: str, mass, com, about_com, frame: Frame, table: SymbolTable) -> Body:
    """The link as a body of the expanded formulation (`about_com` None: a point mass)."""
    height = point_height(frame, com, table.form)
    return Body(name, mass, point_jacobian(frame, com, table.form), frame.angular if about_com is not None else None,
                about_com, -mass * height, frame.angular, point_rate(frame, com), frame.angular_rate, frame.origin,
                height)
