"""Serial chains by Denavit-Hartenberg parameters: frames, link bodies, motors and friction.

Standard DH (distal): frame i from frame i-1 by Rz(theta) Tz(d) Tx(a) Rx(alpha).
Modified DH (Craig, proximal): frame i from frame i-1 by Rx(alpha) Tx(a) Rz(theta) Tz(d).
A revolute joint moves theta = q + offset, a prismatic one d = q + offset. Each link's
velocities are propagated in its own frame (model.kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import E, to_engine
from lagrangegen.model.bodies import Body, elementary_rotation, inertia_matrix, rotation_matrix
from lagrangegen.model.kinematics import (Frame, angular_jacobian, child_frame, point_height, point_jacobian,
                                          point_rate, world_frame)
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import ChainSpec, Expr, LinkSpec
from lagrangegen.trig import canonical


@dataclass(frozen=True)
class Joint:
    """One link of a serial chain, as the recursions of lagrangegen.derive.spatial take it."""

    index: int | None  # of its coordinate; None for a fixed joint (it carries, and adds no entries)
    rotation: object  # 3 x 3: link-to-parent
    offset: object  # 3 x 1: the link's origin in parent axes
    subspace: object  # 6 x 1: the link's twist (angular, linear) relative to its parent per unit q', link axes
    mass: object
    com: object  # 3 x 1, link axes
    inertia: object  # 3 x 3 about the centre of mass, link axes
    armature: object  # the motor's ratio^2 * inertia (0 without a motor)
    parent: int = -2  # the position of its parent among the joints, -1 for the base; -2: the one before
    name: str = ""  # of its link (chain link k: "linkk"; a body on a joint: the body's)
    # (rotation, origin) of the link's own frame, the one the description gives its com and
    # inertia in, in the frame the recursions place the link in (at its joint); None: the same
    body_frame: tuple | None = None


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
        com = E.Matrix([table.engine_position(e, f"{what}: com") for e in link.com]) if link.com else E.zeros(3, 1)
        body = _link_body(f"link{number}", link, com, frame, table, what)
        links.append(body)
        armature = E.Integer(0)
        if link.motor is not None:
            ratio = table.engine_position(link.motor.ratio, f"{what}: motor ratio")
            rotor = E.zeros(1, n)
            rotor[0, index] = ratio
            inertia = E.Matrix([[table.engine_position(link.motor.inertia, f"{what}: motor inertia")]])
            motors.append(Body(f"motor{number}", E.Integer(0), None, rotor, inertia, E.Integer(0)))
            armature = ratio**2 * inertia[0, 0]
        joint_rotation, joint_offset, joint_com, joint_inertia, previous, body_frame = _at_the_joint(
            spec.convention, link, to_engine(coordinate), previous, com, body.inertia, table, what)
        joints.append(spatial_joint(index, to_engine(coordinate), joint_rotation, joint_offset, body.mass, joint_com,
                                    joint_inertia, armature, name=f"link{number}", body_frame=body_frame))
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


def spatial_joint(index: int | None, coordinate, rotation, offset, mass, com, inertia, armature=E.Integer(0),
                  parent: int = -2, name: str = "", body_frame: tuple | None = None) -> Joint:
    """A link in spatial form; `coordinate` is the symbol it moves with (None for a fixed joint),
    its motion subspace the derivative of its placement by it (constant for a DH row or a joint
    about a fixed axis); `inertia` about the com in link axes (None: none)."""
    subspace = E.zeros(6, 1)
    if coordinate is not None:
        angular = angular_jacobian(rotation, [coordinate], canonical)
        linear = (rotation.T * offset.diff(coordinate)).applyfunc(canonical)
        subspace = E.Matrix([angular[0, 0], angular[1, 0], angular[2, 0], linear[0], linear[1], linear[2]])
    return Joint(index, rotation, offset, subspace, mass, com, inertia if inertia is not None else E.zeros(3, 3),
                 armature, parent, name, body_frame)


def _at_the_joint(convention: str, link: LinkSpec, coordinate, previous, com, inertia, table: SymbolTable,
                  what: str):
    """A DH link as the recursions take it: in the frame at its joint's axis, turned by the joint,
    with the link's fixed offset along a revolute axis (d) moved to the link's side. Returns
    (rotation and origin in the previous such frame, com and inertia there, what the next row
    needs: (a, alpha, d) to place it, and (rotation, origin) of the link's own frame there).

    Standard DH puts link i's frame at the far end, Tz(d) Tx(a) Rx(alpha) after the joint's own
    rotation; carried through those constants, each link's quantities cost the recursions about
    a quarter more operations than the same arm in modified DH (a random 6-joint arm: forward
    dynamics 982 against 760), so they move to the next joint's placement. In either convention a
    revolute joint's fixed d then sits with the link it moves with, as a URDF places it (5 % fewer
    operations than with the joint); a prismatic joint's d is its coordinate and stays."""
    a, alpha, theta, d = _dh_parameters(link, coordinate, table, what)
    previous_a, previous_alpha, previous_d = previous
    placed_a, placed_alpha = (previous_a, previous_alpha) if convention == "dh" else (a, alpha)
    slide = d if link.joint == "prismatic" else E.Integer(0)
    rotation = elementary_rotation("x", placed_alpha) * elementary_rotation("z", theta)
    origin = E.Matrix([placed_a, -E.sin(placed_alpha) * slide, previous_d + E.cos(placed_alpha) * slide])
    along = d if link.joint == "revolute" else E.Integer(0)
    if convention == "dh":  # the link's frame is Tz(d) Tx(a) Rx(alpha) from the joint's
        turn = elementary_rotation("x", alpha)
        return (rotation, origin, turn * com + E.Matrix([a, 0, along]),
                turn * inertia * turn.T if inertia is not None else None, (a, alpha, along),
                (turn, E.Matrix([a, 0, along])))
    return (rotation, origin, com + E.Matrix([0, 0, along]), inertia, (E.Integer(0), E.Integer(0), along),
            (E.eye(3), E.Matrix([0, 0, along])))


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


def _link_body(name: str, link: LinkSpec, com, frame: Frame, table: SymbolTable, what: str) -> Body:
    mass = table.engine_position(link.mass, f"{what}: mass") if link.mass is not None else E.Integer(0)
    inertia = None
    if link.inertia is not None:
        inertia = inertia_matrix([table.engine_position(e, f"{what}: inertia") for e in link.inertia],
                                 link.inertia_where, f"{what}: inertia")
    height = point_height(frame, com, table.form)
    return Body(name, mass, point_jacobian(frame, com, table.form), frame.angular if inertia is not None else None,
                inertia, -mass * height, frame.angular, point_rate(frame, com), frame.angular_rate, frame.origin, height)
