"""Rigid bodies described explicitly: in world coordinates, or on a chain link's frame.

A body's velocities are kept as Jacobians, v_com = J_v q' and omega = J_w q' in body axes
(where the inertia tensor is constant); for a list of elementary rotations J_w is built one
rotation at a time, which keeps the expressions small.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field, replace

import sympy as sp

from lagrangegen.algebra import E, to_engine
from lagrangegen.errors import SpecError
from lagrangegen.model import free_flyer
from lagrangegen.model.inertia import about_origin, com_form, moved
from lagrangegen.model.kinematics import (Frame, angular_jacobian, child_frame, cross, point_height, point_jacobian,
                                          point_rate, rate, tidy, world_frame)
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import BodySpec, Expr, JointSpec, RotationSpec

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Body:
    """A body's mass and velocities, all in the algebra engine (lagrangegen.algebra.E)."""

    name: str
    mass: object
    linear_jacobian: object | None  # com velocity = J q', in any orthonormal axes
    angular_jacobian: object | None  # 1 x n (planar) or 3 x n (body axes)
    inertia: object | None  # 1 x 1 or 3 x 3, about the centre of mass, body axes
    potential: object  # its gravitational potential energy
    # The angular velocity Jacobian (3 x n) of the axes linear_jacobian is expressed in, where
    # they turn (a chain link's frame); None for fixed world axes.
    linear_axes: object | None = None
    # The rates of the components of Jv q' and Jw q' where q'' = 0 (see model.kinematics.Frame),
    # where the kinematics computed them; else None (derive differentiates).
    linear_rate: object | None = None
    angular_rate: object | None = None
    # Where it is, in world axes, as built: its frame's origin (a link's, a body's on a joint or
    # frame), else its centre of mass (2 or 3 components); None for a motor's rotor. For pictures.
    position: object | None = None
    # gravity . (its com in the world): its potential energy is -mass * height (None: no weight)
    height: object | None = None
    # A planar body's angle (from the x axis, in the plane), drawn as a bar through its position.
    angle: object | None = None
    # The accelerations once differentiated, by kind: the equations and the regressor then hold
    # the same objects, not equal copies (which a walk of both compares whole: exponential in a
    # body turned by hundreds of rotations)
    _rates: dict = field(default_factory=dict, init=False, compare=False, repr=False)


def linear_acceleration(body: Body, q, qd):
    """d/dt of the com velocity J_v q' where q'' = 0, in the axes J_v is in (turning with
    linear_axes, whose turning it includes): as the kinematics computed it, else differentiated."""
    key = ("linear", tuple(q), tuple(qd))
    if key not in body._rates:
        qd_column = E.Matrix(qd)
        velocity = body.linear_jacobian * qd_column
        acceleration = body.linear_rate if body.linear_rate is not None else rate(velocity, q, qd)
        if body.linear_axes is not None:
            acceleration = acceleration + cross(body.linear_axes * qd_column, velocity)
        body._rates[key] = acceleration
    return body._rates[key]


def angular_acceleration(body: Body, q, qd):
    """The rate of the angular velocity J_w q' where q'' = 0 (in body axes): as the kinematics
    computed it, else differentiated."""
    if body.angular_rate is not None:
        return body.angular_rate
    key = ("angular", tuple(q), tuple(qd))
    if key not in body._rates:
        body._rates[key] = rate(body.angular_jacobian * E.Matrix(qd), q, qd)
    return body._rates[key]


def elementary_rotation(axis: str, angle):
    c, s = E.cos(angle), E.sin(angle)
    return {
        "x": E.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": E.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": E.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


@dataclass(frozen=True)
class Placement:
    """Where a body on a joint sits: its frame's rotation (frame-to-parent) and origin in its
    parent's frame, the coordinate symbol it moves with (None: fixed) and its parent's name."""

    rotation: object
    offset: object
    coordinate: object | None
    parent: str


def build_bodies(specs, table: SymbolTable, gravity, frames: dict[str, Frame]):
    """(the bodies in the order given, the placements of the bodies on joints, parents first, and
    the frames: the given ones and those of the bodies on joints, by body name). A body on a
    joint is built after its parent's frame."""
    frames = dict(frames)
    on_joints = {b.name.text: b for b in specs if b.joint is not None}
    placements: dict[str, Placement] = {}

    def frame_of(name: str) -> Frame:
        path = [name]  # the bodies from this one up to the first whose frame is made (no recursion:
        while path[-1] not in frames and on_joints[path[-1]].parent.text != "world":  # trees are deep)
            path.append(on_joints[path[-1]].parent.text)
        for link in reversed(path):
            if link in frames:
                continue
            body = on_joints[link]
            parent = (world_frame(len(table.q), in_space(gravity) if gravity is not None else E.zeros(3, 1))
                      if body.parent.text == "world" else frames[body.parent.text])
            rotation, offset, coordinate = joint_placement(body.joint, table, f"body {link!r}: joint")
            placements[link] = Placement(rotation, offset, coordinate, body.parent.text)
            frames[link] = child_frame(parent, rotation, offset, table.q, table.qd, table.form)
        return frames[name]

    for name in on_joints:
        frame_of(name)
    bodies = [build_body(b, table, gravity, frames) for b in specs]
    names = {b.name.text for b in specs}
    for spec in specs:
        if spec.joint is not None and spec.joint.motor is not None:
            bodies.append(rotor(spec, table))
            if bodies[-1].name in names:
                raise SpecError(spec.joint.motor.inertia.where, f"body {spec.name.text!r}: its motor's rotor "
                                                                f"{bodies[-1].name!r} has the name of a body")
    return tuple(bodies), placements, frames


def rotor(spec: BodySpec, table: SymbolTable) -> Body:
    """The rotor of the motor on a body's joint, `motor_<coordinate>`: turning about a fixed axis
    at ratio times the joint's rate (as a chain link's motor), its kinetic energy J/2 (ratio q')^2."""
    what = f"body {spec.name.text!r}: joint: motor"
    motor, coordinate = spec.joint.motor, spec.joint.coordinate
    rate = table.total_derivative(table.parse_position(Expr(coordinate.text, coordinate.where), what))
    ratio = table.parse_position(motor.ratio, f"{what} ratio")
    jacobian = E.Matrix([[to_engine(sp.diff(rate, v) * ratio) for v in table.velocities]])
    inertia = E.Matrix([[table.engine_position(motor.inertia, f"{what} inertia")]])
    return Body(f"motor_{coordinate.text}", E.Integer(0), None, jacobian, inertia, E.Integer(0))


def in_space(gravity):
    """Gravity as a 3-vector: a planar one (gx, gy) lies in the plane z = 0 that planar bodies on
    joints are embedded in."""
    return E.Matrix([*gravity, 0]) if len(gravity) == 2 else gravity


def joint_placement(joint: JointSpec, table: SymbolTable, what: str):
    """(rotation frame-to-parent, origin in the parent's frame, coordinate symbol or None) of a
    body on a joint: at xyz in the parent's frame, turned by rpy, then moved by the joint's
    coordinate about or along its axis (URDF's joint)."""
    position = lambda exprs, part: (E.Matrix([table.engine_position(e, f"{what}: {part}") for e in exprs])
                                    if exprs is not None else E.zeros(3, 1))
    if joint.type == "free":  # its placement is its coordinates (model.free_flyer): first in q
        return (*free_flyer.placement(table.q[:free_flyer.NQ_BASE]), None)
    xyz, rpy = position(joint.xyz, "origin xyz"), position(joint.rpy, "origin rpy")
    rotation = elementary_rotation("z", rpy[2]) * elementary_rotation("y", rpy[1]) * elementary_rotation("x", rpy[0])
    if joint.type == "fixed":
        return rotation, xyz, None
    axis = _unit_axis(joint, table, what)
    # a coordinate, or a definition (a mimic joint's angle): a position, which no velocity may enter
    q = table.engine_position(Expr(joint.coordinate.text, joint.coordinate.where), f"{what}: its coordinate")
    if joint.type == "revolute":
        return rotation * axis_rotation(axis, q), xyz, q
    return rotation, xyz + rotation * axis * q, q


def tree_joints(specs, bodies, placements: dict[str, Placement], table: SymbolTable):
    """The bodies on joints in spatial form (model.chain.Joint), parents first, for the tree
    recursions of derivation.spatial; None where a joint moves with more than one coordinate."""
    from lagrangegen.model.chain import spatial_joint  # (chain imports this module)

    by_name = {b.name: b for b in bodies}
    spec_of = {s.name.text: s for s in specs}
    order = [name for name in placements]  # frame_of placed parents before children
    position = {name: k for k, name in enumerate(order)}
    joints = []
    # with a free-flyer (first in q and v), v has 6 base rates where q has 7 base coordinates
    shift = free_flyer.NQ_BASE - free_flyer.NV_BASE if any(s.joint.type == "free" for s in specs) else 0
    for name in order:
        placement, body, spec = placements[name], by_name[name], spec_of[name]
        index = coordinate = None
        if placement.coordinate is not None:
            moving = [q for q in table.q if q in placement.coordinate.free_symbols]
            if len(moving) != 1:
                return None
            coordinate, index = moving[0], table.q.index(moving[0]) - shift
        com = (E.Matrix([table.engine_constant(e, f"body {name!r}: com") for e in spec.com]) if spec.com
               else E.zeros(3, 1))
        turn = rotation_matrix(spec.rotation, table, f"body {name!r}") if spec.rotation is not None else E.eye(3)
        given = None
        if spec.first_moment is not None:  # the standard form, as given (the inertia in the frame's axes)
            moment = first_moment(spec.first_moment, body.mass, table, f"body {name!r}")
            rotational = turn * _inertia_matrix(spec, table) * turn.T if spec.inertia is not None else E.zeros(3, 3)
            inertia = (body.mass, moment, rotational)
        elif spec.inertia is not None and spec.inertia_about == "origin":  # as given (in the frame's axes)
            inertia = (body.mass, com * body.mass, turn * _inertia_matrix(spec, table) * turn.T)
        else:
            given = (com, turn * body.inertia * turn.T if body.inertia is not None else E.zeros(3, 3))
            inertia = about_origin(body.mass, *given)
        armature = E.Integer(0)
        if spec.joint.motor is not None and index is not None:  # J (d rotor angle / dq)^2
            rotor_body = by_name[f"motor_{spec.joint.coordinate.text}"]
            armature = rotor_body.inertia[0, 0] * rotor_body.angular_jacobian[0, index]**2
        joint = spatial_joint(index, coordinate, placement.rotation, placement.offset, inertia, armature,
                              parent=position.get(placement.parent, -1), name=name, com_form=given)
        if spec.joint.type == "free":  # six rates, the first of v
            joint = replace(joint, index=0, subspace=free_flyer.subspace())
        joints.append(joint)
    return _offsets_along_axes_moved(joints)


def _offsets_along_axes_moved(joints: list) -> tuple:
    """The joints with each revolute joint's offset along its own axis moved to its link's side:
    a shift s along the axis commutes with the turn about it, so the link's frame may sit s
    nearer its parent (its com and its children's origins s further out). Done where the axis is a
    coordinate axis of the parent's frame (URDFs put shoulder offsets so: the UR5's 0.13585 along
    its lift axis), which leaves that offset component zero and the recursions fewer products
    (DH chains get the same in model.chain)."""
    joints = list(joints)
    for k, joint in enumerate(joints):
        angular, linear = joint.subspace[:3, 0], joint.subspace[3:, 0]
        if joint.index is None or joint.subspace.shape[1] != 1 or any(e != 0 for e in linear):
            continue
        direction = joint.rotation * angular  # the axis in the parent's frame: constant for a turn about it
        unit = [i for i, e in enumerate(direction) if e != 0]
        if len(unit) != 1 or abs(direction[unit[0]]) != 1 or joint.offset[unit[0]] == 0:
            continue
        along = joint.offset[unit[0]] * direction[unit[0]]  # s: the offset's length along the axis
        offset = E.Matrix(joint.offset)
        offset[unit[0]] = 0
        shift = angular * along  # the link's frame moves back by it: what it holds comes nearer by it
        own = joint.body_frame if joint.body_frame is not None else (E.eye(3), E.zeros(3, 1))
        inertia, given = moved(joint.inertia, joint.com_form, E.eye(3), shift)
        joints[k] = replace(joint, offset=offset, inertia=inertia, com_form=given, body_frame=(own[0], own[1] + shift))
        for c, child in enumerate(joints):
            if child.parent == k:
                joints[c] = replace(child, offset=child.offset + shift)
    return tuple(joints)


def _unit_axis(joint: JointSpec, table: SymbolTable, what: str):
    if joint.axis is None:
        return E.Matrix([1, 0, 0])  # URDF's default
    axis = sp.Matrix([table.parse_position(e, f"{what}: axis") for e in joint.axis])
    if axis.free_symbols & set(table.coordinates):
        raise SpecError(joint.axis[0].where, f"{what}: the axis must be constant (it is given in the joint frame)")
    length = sp.sqrt(sum(e**2 for e in axis))
    if length == 0:
        raise SpecError(joint.axis[0].where, f"{what}: the axis is zero")
    table.require_nonzero(length, joint.axis[0], f"{what}: the axis' length")
    return E.Matrix([to_engine(e / length) for e in axis])


def axis_rotation(axis, angle):
    """Rodrigues: the rotation by `angle` about the unit `axis`; for a coordinate axis the
    elementary rotation itself, whose entries are plain sin and cos (nothing to cancel)."""
    for name, unit in (("x", (1, 0, 0)), ("y", (0, 1, 0)), ("z", (0, 0, 1))):
        if tuple(axis) == unit:
            return elementary_rotation(name, angle)
        if tuple(axis) == tuple(-u for u in unit):
            return elementary_rotation(name, -angle)
    c, s = E.cos(angle), E.sin(angle)
    x, y, z = axis
    cross_matrix = E.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return E.eye(3) * c + cross_matrix * s + (axis * axis.T) * (1 - c)


def build_body(spec: BodySpec, table: SymbolTable, gravity, frames: dict[str, Frame]) -> Body:
    what = f"body {spec.name.text!r}"
    q = E.Matrix(table.q)
    value = _reader_of(spec, table)
    mass = value(spec.mass, f"{what}: mass") if spec.mass else E.Integer(0)
    inertia = _inertia_matrix(spec, table) if spec.inertia is not None else None
    com = E.Matrix([value(e, f"{what}: com") for e in spec.com]) if spec.com else None
    if spec.frame is not None:
        return _body_on_frame(spec, table, frames[spec.frame.text], mass, com, inertia)
    if spec.joint is not None:
        if spec.first_moment is not None:  # the standard form: the com is m c / m
            com = com_form((mass, first_moment(spec.first_moment, mass, table, what), E.zeros(3, 3)))[0]
        if inertia is not None and spec.inertia_about == "origin":
            inertia = _about_com(inertia, mass, com, spec, table, what)
        return _body_on_frame(spec, table, frames[spec.name.text], mass, com, inertia)
    linear = com.jacobian(q) if com is not None else None
    height = (gravity.T * com)[0, 0] if com is not None and gravity is not None else None
    potential = -mass * height if height is not None else E.Integer(0)
    jacobian = angle = None
    if spec.angle is not None:
        angle = table.engine_position(spec.angle, f"{what}: angle")
        jacobian = E.Matrix([angle]).jacobian(q)
    elif spec.rotation is not None and spec.rotation.sequence is not None:
        jacobian = _sequence_jacobian(spec.rotation.sequence, spec.name.text, table)
    elif spec.rotation is not None:
        jacobian = angular_jacobian(rotation_matrix(spec.rotation, table, what), table.q, table.form)
    # (a planar body given by its angle and inertia alone turns about the origin: drawn there)
    position = com if com is not None else (E.zeros(2, 1) if angle is not None else None)
    return Body(spec.name.text, mass, linear, jacobian, inertia, potential, position=position, height=height,
                angle=angle)


def _body_on_frame(spec: BodySpec, table: SymbolTable, frame: Frame, mass, com, inertia) -> Body:
    """A body fixed to (or moving in) a chain link's frame: com and rotation in that frame."""
    what = f"body {spec.name.text!r}"
    point = com if com is not None else E.zeros(3, 1)
    angular = angular_rate = None
    if inertia is not None:
        rotation = rotation_matrix(spec.rotation, table, what) if spec.rotation is not None else E.eye(3)
        body_frame = child_frame(frame, rotation, point, table.q, table.qd, table.form)
        angular, angular_rate = body_frame.angular, body_frame.angular_rate
    height = point_height(frame, point, table.form)
    return Body(spec.name.text, mass, point_jacobian(frame, point, table.form), angular, inertia, -mass * height,
                frame.angular, point_rate(frame, point), angular_rate, frame.origin, height)


def _about_com(inertia, mass, com, spec: BodySpec, table: SymbolTable, what: str):
    """An inertia given about the frame's origin (in the body's axes) moved to the centre of
    mass: I_com = I_origin - m (|c|^2 1 - c c^T), c the com in the body's axes."""
    if com is None:
        return inertia
    rotation = rotation_matrix(spec.rotation, table, what) if spec.rotation is not None else E.eye(3)
    c = rotation.T * com
    return inertia - mass * ((c.T * c)[0, 0] * E.eye(3) - c * c.T)


def rotation_matrix(spec: RotationSpec, table: SymbolTable, what: str):
    """The world-from-body (or parent-from-child) matrix of a rotation given either way."""
    if spec.sequence is not None:
        rotation = E.eye(3)
        for step in spec.sequence:
            rotation = rotation * elementary_rotation(step.axis, table.engine_position(step.angle, f"{what}: rotation"))
        return rotation
    rotation = sp.Matrix([[table.parse_position(e, f"{what}: rotation") for e in row] for row in spec.matrix])
    _require_orthonormal(rotation, spec.matrix[0][0].where, what)
    return E.Matrix([[to_engine(e) for e in row] for row in rotation.tolist()])


def _sequence_jacobian(sequence, name: str, table: SymbolTable):
    """omega_body = sum_i (R_{i+1} ... R_k)^T e_i dtheta_i/dt, accumulated from the last rotation."""
    q = E.Matrix(table.q)
    jacobian = E.zeros(3, len(table.q))
    outer = E.eye(3)  # R_{i+1} ... R_k
    for step in reversed(sequence):
        angle = table.engine_position(step.angle, f"body {name!r}: rotation angle")
        axis = outer.T * E.Matrix([1 if _AXES[step.axis] == k else 0 for k in range(3)])
        jacobian += axis * E.Matrix([angle]).jacobian(q)
        outer = elementary_rotation(step.axis, angle) * outer
    return tidy(jacobian, table.form)


def _require_orthonormal(rotation: sp.Matrix, where, what: str) -> None:
    """R^T R = I at random states: a wrong matrix is the user's error, found before deriving."""
    symbols = sorted(rotation.free_symbols, key=lambda s: s.name)
    rng = random.Random(0)
    for _ in range(3):
        point = {s: rng.uniform(-3.0, 3.0) for s in symbols}
        product = (rotation.T * rotation).evalf(subs=point)
        error = max(abs(product[i, j] - (1 if i == j else 0)) for i in range(3) for j in range(3))
        if error > 1e-9:
            raise SpecError(where, f"{what}: the rotation matrix is not orthonormal "
                                   f"(R^T R differs from the identity by {error:.3g})")


def inertia_matrix(values: list, where, what: str):
    """1 entry (planar), [Ixx, Iyy, Izz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a symmetric 3x3."""
    if len(values) == 1:
        return E.Matrix([values])
    if len(values) == 3:
        xx, yy, zz = values
        return E.Matrix([[xx, 0, 0], [0, yy, 0], [0, 0, zz]])
    if len(values) == 6:
        xx, yy, zz, xy, xz, yz = values
        return E.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    matrix = E.Matrix([values[0:3], values[3:6], values[6:9]])
    if any(E.expand(matrix[i, j] - matrix[j, i]) != 0 for i in range(3) for j in range(i)):
        raise SpecError(where, f"{what}: the inertia matrix must be symmetric")
    return matrix


def first_moment(values, mass, table: SymbolTable, what: str, holder: str = "it"):
    """The first moment m c of the standard form, fixed in its own frame, as a column; a nonzero
    one needs a mass (the description holds none for `holder`)."""
    moment = E.Matrix([table.engine_constant(e, f"{what}: first_moment") for e in values])
    if mass == 0 and any(e != 0 for e in moment):
        raise SpecError(values[0].where, f"{what}: a first moment m c needs a mass ({holder} has none)")
    return moment


def _inertia_matrix(spec: BodySpec, table: SymbolTable):
    what = f"body {spec.name.text!r}: inertia"
    return inertia_matrix([_reader_of(spec, table)(e, what) for e in spec.inertia], spec.inertia_where, what)


def _reader_of(spec: BodySpec, table: SymbolTable):
    """How a body's mass, com and inertia are read: those of a body on a joint are fixed in its
    own frame (SymbolTable.engine_constant); a body in the world or on a link's frame may move."""
    return table.engine_constant if spec.joint is not None else table.engine_position
