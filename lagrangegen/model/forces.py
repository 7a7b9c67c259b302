"""Inputs that are forces or torques on a body: their generalized forces, B's columns.

By virtual work, a torque tau acting on a body contributes Jw^T tau and a force f at a point
Jp^T f, with Jw the body's angular-velocity Jacobian and Jp the point's velocity Jacobian, both in
the axes the torque or force is given in. Unlike an input `on` an expression (whose column is a
gradient), such a column need not be a gradient: a torque about a body-fixed axis of a top in
Euler angles is one.
"""

from __future__ import annotations

from lagrangegen.algebra import E
from lagrangegen.errors import SpecError
from lagrangegen.model.bodies import Body, elementary_rotation, rotation_matrix
from lagrangegen.model.free_flyer import NQ_BASE, NV_BASE
from lagrangegen.model.kinematics import Frame, cross, point_jacobian
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import InputSpec, Spec


def input_column(given: InputSpec, spec: Spec, bodies: dict[str, Body], frames: dict[str, Frame],
                 table: SymbolTable):
    """The input's generalized force per unit input, an n x 1 engine matrix."""
    name = given.body.text
    what = f"input {given.name.text!r}"
    kind = "torque" if given.torque is not None else "force"
    direction = _vector(given.torque if kind == "torque" else given.force, table, f"{what}: {kind}")
    at = _vector(given.at, table, f"{what}: at") if given.at is not None else None
    body_spec = next((b for b in spec.bodies if b.name.text == name), None)
    link = _link_com(spec, name, table, what)
    if body_spec is None and link is None:
        raise SpecError(given.body.where, f"{what}: there is no body or chain link {name!r}")
    where = (given.torque or given.force)[0].where
    if body_spec is not None and body_spec.joint is not None and body_spec.joint.planar:
        direction, at = _in_space(direction, kind, where, what), _in_space(at, "force", where, what)
    if link is not None or body_spec.joint is not None or body_spec.frame is not None:
        # in a frame of the kinematics: a chain link's, a body's on a joint, or the link frame a body sits in
        frame = frames[body_spec.frame.text if body_spec is not None and body_spec.frame is not None else name]
        turn = (rotation_matrix(body_spec.rotation, table, what)
                if body_spec is not None and body_spec.frame is not None and body_spec.rotation is not None
                else E.eye(3))  # body axes to frame axes
        _require_length(direction, 3, where, what, kind)
        in_frame = turn * direction if given.axes == "body" else frame.rotation.T * direction
        if kind == "torque":
            return frame.angular.T * in_frame
        com = link if link is not None else _com(body_spec, table, what)
        point = com if at is None else _placed(at, 3, where, what)
        return point_jacobian(frame, point, table.form).T * in_frame
    return _world_body_column(given, body_spec, bodies[name], direction, at, kind, where, what, table)


def tree_input_columns(spec: Spec, joints, table: SymbolTable):
    """A function from an input (a force or torque on a body) to its column of B (NV x 1), from
    the recursions' own kinematics (derivation.spatial): the wrench (r x f, f), or (tau, 0), on its
    body's link in the link's axes, paired with the motion of every joint below it (for a
    free-flyer's v, whose rates are not the coordinates' q'). The links' placements and motions
    are made at the first input, once for all."""
    from lagrangegen.derivation.spatial import joint_motions, link_placements  # (derive imports the model)

    made = []

    def column(given: InputSpec):
        if not made:
            rotations = [rotation for rotation, _ in link_placements(joints, (E.eye(3), E.zeros(3, 1)))]
            made.append((rotations, joint_motions(joints)))  # (world-from-link rotations, motions)
        return _tree_input_column(given, spec, joints, table, *made[0])

    return column


def _tree_input_column(given: InputSpec, spec: Spec, joints, table: SymbolTable, rotations, motions):
    from lagrangegen.derivation.spatial import _pair

    name = given.body.text
    what = f"input {given.name.text!r}"
    kind = "torque" if given.torque is not None else "force"
    where = (given.torque or given.force)[0].where
    direction = _vector(given.torque if kind == "torque" else given.force, table, f"{what}: {kind}")
    _require_length(direction, 3, where, what, kind)
    body_spec = next((b for b in spec.bodies if b.name.text == name), None)
    if body_spec is None:
        raise SpecError(given.body.where, f"{what}: there is no body {name!r}")
    link = next(k for k, joint in enumerate(joints) if joint.name == name)
    rotation, origin = joints[link].body_frame or (E.eye(3), E.zeros(3, 1))  # the body's frame in the link's
    in_link = rotation * direction if given.axes == "body" else rotations[link].T * direction
    if kind == "torque":
        wrench = (in_link, E.zeros(3, 1))
    else:
        at = _vector(given.at, table, f"{what}: at") if given.at is not None else _com(body_spec, table, what)
        point = origin + rotation * _placed(at, 3, where, what)
        wrench = (cross(point, in_link), in_link)
    column = E.zeros(len(table.q) - NQ_BASE + NV_BASE, 1)  # NV: the free-flyer's 6 rates for its 7 coordinates
    for index, twist in motions[link]:
        column[index] += _pair(twist, wrench)
    return column


def _world_body_column(given, body_spec, body: Body, direction, at, kind, where, what, table: SymbolTable):
    """A body in world coordinates: its com and rotation (or angle) are the world's."""
    planar = body_spec.com is not None and len(body_spec.com) == 2 or body_spec.angle is not None
    q = E.Matrix(table.q)
    if planar:
        angle = table.engine_position(body_spec.angle, f"{what}: angle") if body_spec.angle is not None else None
        rotation = (elementary_rotation("z", angle)[:2, :2] if angle is not None else E.eye(2))
    else:
        rotation = rotation_matrix(body_spec.rotation, table, what) if body_spec.rotation is not None else E.eye(3)
    size = 2 if planar else 3
    if kind == "torque":
        _require_length(direction, 1 if planar else 3, where, what, kind)
        if body.angular_jacobian is None:
            raise SpecError(where, f"{what}: body {body_spec.name.text!r} has no angle or rotation: a torque on it "
                                   "does no work")
        if planar:
            return body.angular_jacobian.T * direction
        return body.angular_jacobian.T * (direction if given.axes == "body" else rotation.T * direction)
    _require_length(direction, size, where, what, kind)
    com = _com(body_spec, table, what)
    point = com if at is None else com + rotation * _placed(at, size, where, what)
    world = rotation * direction if given.axes == "body" else direction
    return point.jacobian(q).T * world


def _in_space(vector, kind: str, where, what: str):
    """A planar body on a joint's 2-D force or point (x, y) as (x, y, 0), its torque t as (0, 0, t)
    (it is embedded in 3-D, turning about z)."""
    if vector is None:
        return None
    size = 1 if kind == "torque" else 2
    _require_length(vector, size, where, what, kind)
    return E.Matrix([0, 0, vector[0]]) if kind == "torque" else E.Matrix([vector[0], vector[1], 0])


def _link_com(spec: Spec, name: str, table: SymbolTable, what: str):
    """The com of chain link `name` (link1, link2, ...) in its frame, or None if it is no link."""
    if spec.chain is None or not name.startswith("link") or not name[4:].isdigit():
        return None
    number = int(name[4:])
    if not 1 <= number <= len(spec.chain.links):
        return None
    link = spec.chain.links[number - 1]
    return _vector(link.com, table, f"{what}: chain link com") if link.com else E.zeros(3, 1)


def _com(body_spec, table: SymbolTable, what: str):
    if body_spec.com is None:
        return E.zeros(2 if body_spec.angle is not None else 3, 1)
    return _vector(body_spec.com, table, f"{what}: com")


def _vector(exprs, table: SymbolTable, what: str):
    return E.Matrix([table.engine_position(e, what) for e in exprs])


def _placed(at, size: int, where, what: str):
    if at.shape[0] != size:
        raise SpecError(where, f"{what}: 'at' has {at.shape[0]} components, the body's space {size}")
    return at


def _require_length(direction, size: int, where, what: str, kind: str) -> None:
    if direction.shape[0] != size:
        raise SpecError(where, f"{what}: a {kind} on this body has {size} component{'s' * (size != 1)}, "
                               f"not {direction.shape[0]}")
