"""Named frames: points of interest fixed on bodies and links (the description's `frames:`, and
a frame of its own name at every leaf link of a chain or tree), with what task-space control
needs of each: its placement in the world, its Jacobian and J' q'.

Everything comes from the kinematics already built for the equations (model.kinematics.Frame):
the body frame's angular velocity and origin velocity Jacobians in its own axes, and their rates
at q'' = 0. For a frame at r (body axes) with R the body's world-from-body rotation,
    v = R (Jv - [r]x Jw) q',  w = R Jw q'   (world axes, Pinocchio's LOCAL_WORLD_ALIGNED),
and its classical acceleration at q'' = 0 (J' q') is R (a_r + w_b x v_b) for the linear part, a_r
the rate of the point velocity's body-axes components, and R alpha_b for the angular part.
"""

from __future__ import annotations

from dataclasses import dataclass

from lagrangegen.algebra import E
from lagrangegen.errors import SpecError
from lagrangegen.model.kinematics import Frame, angular_jacobian, child_frame, cross, rate, skew
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import BodySpec, FrameSpec, Spec
from lagrangegen.trig import expanded_size

# A frame's entries are put in the trigonometric normal form while their expansion is bounded by
# this many terms (trig.expanded_size: the Panda's largest has 1,004, the PUMA's 301).
EXPAND_FRAME_ENTRIES_UP_TO_TERMS = 2_000


@dataclass(frozen=True, repr=False)
class NamedFrame:
    """A frame's kinematics, engine expressions of q (and q' for the last); None in a model whose
    recursions build them (model.system.build_model)."""

    name: str
    position: object  # 3 x 1: its origin, world axes
    rotation: object  # 3 x 3: world-from-frame
    jacobian: object  # 6 x n: (linear velocity of the origin; angular velocity), world axes
    jacobian_dot_qd: object  # 6 x 1: J' q', the classical acceleration at q'' = 0, world axes
    body: str = ""  # the body or link it is fixed on
    point: object = None  # 3 x 1: its origin in the body's frame
    turn: object = None  # 3 x 3: its axes in the body's (body-from-frame)

    def __repr__(self) -> str:
        return f"<NamedFrame {self.name!r}>"


def named_frames(spec: Spec, table: SymbolTable, frames: dict[str, Frame], gravity,
                 kinematics: bool = True) -> tuple[NamedFrame, ...]:
    """The description's frames, then one at each leaf link (a chain's last link, a body on a
    joint that carries none) not already named so, placed at the link's own frame. Without
    `kinematics`, only where each frame is (its body, point and turn): the recursions build the
    rest on their tape (derivation.equations), and products of the links' rotations multiplied out
    here grow without bound (a general 20-joint chain: 48 s)."""
    given = [(f.name.text, f.body.text, f) for f in spec.frames]
    named = {name for name, _, _ in given}
    parents = {b.parent.text for b in spec.bodies if b.joint is not None}
    leaves = []
    if spec.chain is not None:
        last = f"link{len(spec.chain.links)}"
        if last not in parents:
            leaves.append(last)
    leaves += [b.name.text for b in spec.bodies if b.joint is not None and b.name.text not in parents]
    given += [(leaf, leaf, None) for leaf in leaves if leaf not in named]
    specs = {b.name.text: b for b in spec.bodies}
    return tuple(_named(name, body, _body_frame(body, specs, frames, table, gravity) if kinematics else None,
                        given_frame, table)
                 for name, body, given_frame in given)


def _body_frame(name: str, specs: dict[str, BodySpec], frames: dict[str, Frame], table: SymbolTable, gravity) -> Frame:
    """The frame of a chain link or body: a link's, a body on a joint's; for a body fixed on a
    link, the link's moved to the body's com and turned by its rotation; for a body in the world,
    at its com, turned by its rotation (or angle about z)."""
    from lagrangegen.model.bodies import elementary_rotation, rotation_matrix  # (bodies imports kinematics)

    if name in frames:
        return frames[name]
    body = specs[name]
    what = f"body {name!r}"
    com = [table.engine_position(e, f"{what}: com") for e in body.com] if body.com else [E.Integer(0)] * 3
    if body.rotation is not None:
        rotation = rotation_matrix(body.rotation, table, what)
    elif body.angle is not None:
        rotation = elementary_rotation("z", table.engine_position(body.angle, f"{what}: angle"))
    else:
        rotation = E.eye(3)
    if body.frame is not None:
        return child_frame(frames[body.frame.text], rotation, E.Matrix(com), table.q, table.qd, table.form)
    origin = E.Matrix(list(com) + [E.Integer(0)] * (3 - len(com)))  # a planar body lies in z = 0
    q, qd = E.Matrix(table.q), E.Matrix(table.qd)
    angular = angular_jacobian(rotation, table.q, table.form)
    linear = (rotation.T * origin.jacobian(q)).applyfunc(table.form)
    world_gravity = E.Matrix(list(gravity) + [0] * (3 - len(gravity))) if gravity is not None else E.zeros(3, 1)
    return Frame(angular, linear, rotation.T * world_gravity, (world_gravity.T * origin)[0, 0],
                 rate(angular * qd, table.q, table.qd), rate(linear * qd, table.q, table.qd), rotation, origin)


def _named(name: str, body: str, frame: Frame | None, given: FrameSpec | None, table: SymbolTable) -> NamedFrame:
    from lagrangegen.model.bodies import rotation_matrix

    what = f"frame {name!r}"
    point = (E.Matrix([table.engine_position(e, f"{what}: position") for e in given.position])
             if given is not None and given.position is not None else E.zeros(3, 1))
    turn = (rotation_matrix(given.rotation, table, what) if given is not None and given.rotation is not None
            else E.eye(3))
    for e in list(point) + list(turn):
        if any(s in e.free_symbols for s in table.q):
            raise SpecError(given.body.where, f"{what}: its position and rotation are fixed in the body: they "
                                              "cannot depend on the coordinates")
    if frame is None:
        return NamedFrame(name, None, None, None, None, body, point, turn)
    qd = E.Matrix(table.qd)
    sizes: dict = {}
    # each entry in the normal form where its expansion is bounded, else as built (the UR5's
    # near-right angles leave 13,478 terms in one: 3 s to expand, for code no shorter)
    form = lambda e: table.form(e) if expanded_size(e, sizes) <= EXPAND_FRAME_ENTRIES_UP_TO_TERMS else e
    body_linear = frame.linear - skew(point) * frame.angular  # the point's velocity Jacobian, body axes
    w, v = frame.angular * qd, body_linear * qd
    acceleration = frame.linear_rate + cross(frame.angular_rate, point) + cross(w, v)
    R = frame.rotation
    jacobian = E.zeros(6, len(table.q))
    linear, angular = R * body_linear, R * frame.angular
    for j in range(len(table.q)):
        for i in range(3):
            jacobian[i, j], jacobian[3 + i, j] = form(linear[i, j]), form(angular[i, j])
    return NamedFrame(name, (frame.origin + R * point).applyfunc(form), (R * turn).applyfunc(form), jacobian,
                      E.Matrix(list(R * acceleration) + list(R * frame.angular_rate)), body, point, turn)
