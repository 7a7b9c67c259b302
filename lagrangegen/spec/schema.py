"""The description as typed objects, validated against the YAML nodes it came from.

Each check raises SpecError at the node it is about. Expressions are kept as located text here;
the model stage parses them once all names are known.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from typing import NoReturn

import yaml

from lagrangegen.errors import Location, SpecError, did_you_mean
from lagrangegen.spec.keys import KEYS
from lagrangegen.spec.names import name_problem, system_name_problem
from lagrangegen.spec.source import FileRead, compose_file, location, scalar_text_location


@dataclass(frozen=True)
class Name:
    text: str
    where: Location


@dataclass(frozen=True)
class Expr:
    """An expression as written; `where` is the position of its first character."""

    text: str
    where: Location


@dataclass(frozen=True)
class ParameterSpec:
    name: Name
    default: float | None


@dataclass(frozen=True)
class InputSpec:
    name: Name
    on: Expr | None  # virtual work u * d(on); else a force or torque on a body:
    torque: tuple[Expr, ...] | None = None  # per unit u (3 components; 1 in a plane)
    force: tuple[Expr, ...] | None = None  # per unit u (3 components; 2 in a plane), at `at`
    body: Name | None = None  # the body it acts on (a body, or a chain link: link1, link2, ...)
    at: tuple[Expr, ...] | None = None  # the force's point, in the body's axes (default: its com)
    axes: str = "world"  # whose axes torque, force are given in: "world" or "body"


@dataclass(frozen=True)
class DefinitionSpec:
    name: Name
    value: Expr


@dataclass(frozen=True)
class ElementaryRotation:
    axis: str  # "x", "y" or "z": about the body's current axis
    angle: Expr


@dataclass(frozen=True)
class RotationSpec:
    """An orientation: elementary rotations about current axes, or a 3x3 matrix (row-major)."""

    sequence: tuple[ElementaryRotation, ...] | None
    matrix: tuple[tuple[Expr, ...], ...] | None
    where: Location


@dataclass(frozen=True)
class JointSpec:
    """A body's joint to its parent, as URDF means it: the joint frame at `xyz` in the parent's
    frame, turned by `rpy` (fixed-axis roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)); the body
    turns about (revolute) or slides along (prismatic) `axis`, given in the joint frame."""

    where: Location
    type: str  # "revolute" ("continuous" is the same), "prismatic" or "fixed"
    coordinate: Name | None  # None for a fixed joint
    axis: tuple[Expr, ...] | None  # 3 entries; default (1, 0, 0) as in URDF
    xyz: tuple[Expr, ...] | None
    rpy: tuple[Expr, ...] | None
    # A planar joint, written in 2-D (origin xy and angle, a prismatic axis [x, y]) and embedded
    # here in 3-D: turning about z, its plane z = 0.
    planar: bool = False
    motor: MotorSpec | None = None  # a rotor turning at ratio times the coordinate's rate
    # A floating joint's (type "floating", orientation "zyx"; expanded by the reader into six
    # one-coordinate joints): x, y, z, roll, pitch, yaw. A free-flyer's (type "free": `floating`
    # with a unit quaternion, model.free_flyer): x, y, z, qx, qy, qz, qw, named after its body.
    coordinates: tuple[Name, ...] = ()


@dataclass(frozen=True)
class BodySpec:
    name: Name
    frame: Name | None  # a chain link whose frame com and rotation are given in, or None: world
    mass: Expr | None
    com: tuple[Expr, ...] | None
    angle: Expr | None  # planar orientation
    rotation: RotationSpec | None  # spatial orientation, world-from-body (or link-from-body)
    inertia: tuple[Expr, ...] | None  # 1 (planar), 3, 6 or 9 (3x3 row-major) entries
    inertia_where: Location | None
    # A body on a joint: its parent (a body on a joint, a chain link or "world") and the joint;
    # its com, rotation and inertia are then in its own frame, the inertia about the com or,
    # with inertia_about: origin, about the frame's origin.
    parent: Name | None = None
    joint: JointSpec | None = None
    inertia_about: str = "com"
    first_moment: tuple[Expr, ...] | None = None  # m c instead of com (a spatial body on a joint)


@dataclass(frozen=True)
class MotorSpec:
    inertia: Expr
    ratio: Expr


@dataclass(frozen=True)
class LinkSpec:
    where: Location
    joint: str  # "revolute" or "prismatic"
    coordinate: Name
    a: Expr | None
    alpha: Expr | None
    d: Expr | None  # fixed for revolute joints
    theta: Expr | None  # fixed for prismatic joints
    offset: Expr | None
    mass: Expr | None
    com: tuple[Expr, ...] | None  # in the link's own frame
    inertia: tuple[Expr, ...] | None  # 3, 6 or 9 entries, about the com (or origin), link axes
    inertia_where: Location | None
    motor: MotorSpec | None
    damping: Expr | None  # viscous, b q'
    coulomb: Expr | None  # fc sign(q'), or fc tanh(q'/eps) with coulomb_smoothing eps
    coulomb_smoothing: Expr | None
    # The standard form instead of com: the first moment m c, with the inertia about the link
    # frame's origin (inertia_about: origin, the default with first_moment).
    first_moment: tuple[Expr, ...] | None = None
    inertia_about: str = "com"


@dataclass(frozen=True)
class ChainSpec:
    where: Location
    convention: str  # "dh" or "modified_dh"
    links: tuple[LinkSpec, ...]
    base_position: tuple[Expr, ...] | None  # frame 0 in the world; default the origin
    base_rotation: RotationSpec | None


@dataclass(frozen=True)
class GearSpec:
    driver: Name
    driven: Name
    ratio: Expr


@dataclass(frozen=True)
class SpringSpec:
    stiffness: Expr
    on: Expr
    rest: Expr | None


@dataclass(frozen=True)
class DamperSpec:
    coefficient: Expr | None  # viscous: Rayleigh b/2 (d on/dt)^2
    on: Expr
    coulomb: Expr | None = None  # dry friction fc sign(d on/dt), or fc tanh(rate/eps) with smoothing eps
    coulomb_smoothing: Expr | None = None


@dataclass(frozen=True)
class LoopPoint:
    body: Name
    point: tuple[Expr, ...]  # in the body's own frame; world coordinates for a body in the world


@dataclass(frozen=True)
class ConstraintSpec:
    """One entry of `constraints:` (contract section 7): holonomic phi(q, t) = 0, velocity rows
    linear in q', or a loop (two body points coincide, in the world axes `axes`)."""

    name: Name
    kind: str  # "holonomic", "velocity" or "loop"
    equations: tuple[Expr, ...] = ()  # holonomic and velocity
    loop: tuple[LoopPoint, LoopPoint] | None = None
    axes: tuple[str, ...] = ()  # a loop's kept world axes, of "x", "y", "z"
    where: Location | None = None

    def loop_axes(self, planar: bool) -> tuple[str, ...]:
        """The world axes a loop's two points must agree in: those given, else all of the plane's or space's."""
        return self.axes or (("x", "y") if planar else ("x", "y", "z"))

    def multipliers(self, planar: bool) -> tuple[str, ...]:
        """lambda_<name>, or lambda_<name>_1, ... for several equations, _x, _y, _z for a loop."""
        base = f"lambda_{self.name.text}"
        if self.kind == "loop":
            return tuple(f"{base}_{axis}" for axis in self.loop_axes(planar))
        if len(self.equations) == 1:
            return (base,)
        return tuple(f"{base}_{k + 1}" for k in range(len(self.equations)))


@dataclass(frozen=True)
class FrameSpec:
    """A named frame fixed on a body or chain link: its origin at `position` and its axes turned
    by `rotation` (body-from-frame), both in the body's own frame."""

    name: Name
    body: Name
    position: tuple[Expr, ...] | None  # 3 entries; default the body frame's origin
    rotation: RotationSpec | None  # default the body frame's axes


@dataclass(frozen=True)
class Spec:
    path: str
    digest: str  # sha256 of the file: names the description in generated headers
    name: Name
    description: str
    coordinates: tuple[Name, ...]
    parameters: tuple[ParameterSpec, ...]
    inputs: tuple[InputSpec, ...]
    gravity: tuple[Expr, ...] | None
    gravity_where: Location | None
    definitions: tuple[DefinitionSpec, ...]
    bodies: tuple[BodySpec, ...]
    gears: tuple[GearSpec, ...]
    springs: tuple[SpringSpec, ...]
    dampers: tuple[DamperSpec, ...]
    potential: tuple[Expr, ...]
    kinetic: tuple[Expr, ...]
    chain: ChainSpec | None = None
    default_inputs: bool = False  # a chain without `inputs`: tau_<coordinate> on every joint
    files: tuple[FileRead, ...] = ()  # the other files the description was read from (a URDF it names)
    notes: tuple[str, ...] = ()  # what the reading did that a user should know (said on standard error)
    constraints: tuple[ConstraintSpec, ...] = ()
    independent: tuple[Name, ...] = ()  # the coordinates the reduced equations keep (`independent:`)
    latex: tuple[tuple[str, str], ...] = ()  # (declared name, its LaTeX), from the `latex:` key
    frames: tuple[FrameSpec, ...] = ()  # the `frames:` key (leaf links get frames of their own besides)
    # the `functions:` key: the generated functions to write (emit/functions.py::selected); None: all
    functions: tuple[Name, ...] | None = None
    units: tuple[tuple[str, str], ...] = ()  # (declared name or t, its unit), from the `units:` key: for plots

    @property
    def is_planar(self) -> bool:
        """Gravity and every centre of mass in 2 components, no chain, no body on a joint or turned in space."""
        if self.chain is not None or any(b.joint is not None or b.rotation is not None for b in self.bodies):
            return False
        sizes = {len(b.com) for b in self.bodies if b.com} | ({len(self.gravity)} if self.gravity else set())
        return sizes <= {2}

    @property
    def is_tree(self) -> bool:
        """Bodies on joints alone, no chain: a kinematic tree, which has the recursions."""
        return bool(self.bodies) and self.chain is None and all(b.joint is not None for b in self.bodies)

    def declared_names(self) -> list[tuple[str, Name]]:
        """Every declared name with its kind, in declaration order."""
        names = [("coordinate", n) for n in self.coordinates]
        names += [("parameter", p.name) for p in self.parameters]
        names += [("input", i.name) for i in self.inputs]
        names += [("definition", d.name) for d in self.definitions]
        names += [("geared angle", g.driven) for g in self.gears]
        if self.chain:  # before the bodies, so that a clash is reported at the user's body
            names += [("chain link body", Name(f"link{i + 1}", link.where)) for i, link in enumerate(self.chain.links)]
            names += [("motor body", Name(f"motor{i + 1}", link.where))
                      for i, link in enumerate(self.chain.links) if link.motor]
        names += [("body", b.name) for b in self.bodies]
        return names


DECIMAL = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")

MAX_COORDINATES = 64  # a derivation grows fast with them; far beyond any arm, short of hostile
# The most entries of each list: far beyond real systems, bounded so that the work of each
# entry (a column of B, a body's terms of D) stays bounded too. Checked before anything is read.
MAX_ENTRIES = {"inputs": 4 * MAX_COORDINATES, "bodies": 1024, "gears": 1024,
               "springs": 1024, "dampers": 1024, "potential": 1024, "kinetic": 1024, "definitions": 4096,
               "parameters": 4096}

UNIT = re.compile(r"[A-Za-z0-9 ./^*()%°µ-]{1,24}")  # a unit as `units:` gives it: plain text for plot labels


def load_spec(path: str | Path, right_angles: bool = False, data: bytes | None = None,
              floating_base: bool = False) -> Spec:
    """Read and validate a description file: YAML, or a URDF robot (ROBOT.urdf; `right_angles`:
    its rpy angles written as rounded right angles read as exact ones, see spec.urdf.right_angle;
    `floating_base`: its root link on a free-flyer, `--floating-base`).
    `data`: the file's bytes, where the caller has read them (they are what is parsed)."""
    path = Path(path)
    if path.suffix.lower() == ".urdf":
        from lagrangegen.spec.urdf import load_urdf
        return load_urdf(path, right_angles, data=data, floating=floating_base)
    if floating_base:
        raise SpecError(Location(str(path), 1, 1), "--floating-base goes with a URDF robot (ROBOT.urdf); a description "
                                                   "says it itself: 'base: floating' beside 'urdf:', or a body's "
                                                   "joint: {type: floating}")
    root, digest = compose_file(path, data)
    return _Reader(str(path), right_angles).spec(root, digest)


def validate(spec: Spec) -> Spec:
    """The checks across a whole description (names unique, frames and trees sound), for a spec
    made from another format."""
    spec = with_free_flyer(spec)
    reader = _Reader(spec.path)
    reader.check_unique(spec)
    reader.check_frames(spec)
    return spec


# A free-flyer's coordinates (model.free_flyer), after its body's name: BODY_x, ..., BODY_qw
FREE_FLYER_COORDINATES = ("x", "y", "z", "qx", "qy", "qz", "qw")


def free_flyer_names(body: str) -> tuple[str, ...]:
    return tuple(f"{body}_{suffix}" for suffix in FREE_FLYER_COORDINATES)


def _free_flyer_bodies(spec: Spec) -> list[BodySpec]:
    """The bodies on a free-flyer joint (a floating joint with a quaternion): one at most once read."""
    return [b for b in spec.bodies if b.joint is not None and b.joint.type == "free"]


def free_flyer_body(spec: Spec) -> BodySpec | None:
    """The body on the free-flyer joint, or None."""
    return next(iter(_free_flyer_bodies(spec)), None)


def with_free_flyer(spec: Spec) -> Spec:
    """The description with its free-flyer's 7 coordinates first among the coordinates
    (model.free_flyer): one free-flyer at most, on a body whose parent is the world."""
    free = _free_flyer_bodies(spec)
    if not free:
        return spec
    if len(free) > 1:
        raise SpecError(free[1].joint.where, f"body {free[1].name.text!r}: a second free-flyer (body "
                                             f"{free[0].name.text!r} has one): one floating base per system")
    body = free[0]
    if body.parent is not None and body.parent.text != "world":
        raise SpecError(body.joint.where, f"body {body.name.text!r}: a floating joint moves a body in the world: its "
                                          f"parent must be the world, not {body.parent.text!r}")
    if spec.chain is not None or not spec.is_tree:
        raise SpecError(body.joint.where, f"body {body.name.text!r}: a free-flyer (floating joint with a quaternion) "
                                          "goes with bodies on joints only, no chain and no body in world "
                                          "coordinates (orientation: zyx takes any)")
    names = body.joint.coordinates
    if spec.coordinates[:len(names)] == names:
        return spec  # (done already)
    return replace(spec, coordinates=names + spec.coordinates)


def _has_free_flyer(bodies: yaml.Node | None) -> bool:
    """Whether the YAML of `bodies:` puts a body on a floating joint with no orientation (before it is read)."""
    if not isinstance(bodies, yaml.MappingNode):
        return False
    for _, body in bodies.value:
        for key, value in body.value if isinstance(body, yaml.MappingNode) else ():
            if getattr(key, "value", None) == "joint" and isinstance(value, yaml.MappingNode):
                keys = {getattr(k, "value", None): v for k, v in value.value}
                if getattr(keys.get("type"), "value", None) == "floating" and "orientation" not in keys:
                    return True
    return False


FLOATING_STEPS = (("x", "prismatic", 0, 0), ("y", "prismatic", 1, 1), ("z", "prismatic", 2, 2),
                  ("yaw", "revolute", 5, 2), ("pitch", "revolute", 4, 1))  # (suffix, kind, coordinate, axis)


def floating_chain(body: BodySpec) -> list[BodySpec]:
    """A body on a floating zyx joint as the chain of six one-coordinate joints it is: slides along
    the parent's x, y, z, then turns about z (yaw), the new y (pitch) and the newest x (roll), so
    R = Rz(yaw) Ry(pitch) Rx(roll); the five frames between are massless bodies <body>_x, ... The
    recursions, the code and the checks then treat it as any tree of joints."""
    joint = body.joint
    if body.parent is not None and body.parent.text != "world":
        raise SpecError(joint.where, f"body {body.name.text!r}: a floating joint moves a body in the world: its "
                                     f"parent must be the world, not {body.parent.text!r}")
    where = joint.where
    unit = lambda k: tuple(Expr("1" if i == k else "0", where) for i in range(3))
    chain, parent = [], body.parent
    for step, (suffix, kind, coordinate, axis) in enumerate(FLOATING_STEPS):
        name = Name(f"{body.name.text}_{suffix}", body.name.where)
        chain.append(BodySpec(name=name, frame=None, mass=Expr("0", where), com=None, angle=None, rotation=None,
                              inertia=None, inertia_where=None, parent=parent,
                              joint=JointSpec(where, kind, joint.coordinates[coordinate], unit(axis),
                                              joint.xyz if step == 0 else None, joint.rpy if step == 0 else None)))
        parent = name
    roll = JointSpec(where, "revolute", joint.coordinates[3], unit(0), None, None)
    return chain + [replace(body, parent=parent, joint=roll)]


class _Reader:
    """Turns YAML nodes into spec objects; every complaint names the node's place."""

    def __init__(self, path: str, right_angles: bool = False):
        self.path = path
        self.right_angles = right_angles  # of a URDF that the description names (spec.robot)

    def fail(self, node: yaml.Node, message: str) -> NoReturn:
        raise SpecError(location(self.path, node), message)

    # -- shapes -------------------------------------------------------------------------------

    def keyed(self, node: yaml.Node, what: str, kind: str) -> dict[str, yaml.Node]:
        """The mapping's values by key, its keys those of spec.keys.KEYS[kind]."""
        keys = KEYS[kind]
        return self.mapping(node, what, keys.allowed, keys.required)

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...],
                required: tuple[str, ...] = ()) -> dict[str, yaml.Node]:
        """The mapping's values by key; unknown keys and missing required keys are errors."""
        entries = self.entries(node, what)
        for key, (key_node, _) in entries.items():
            if key not in allowed:
                self.fail(key_node, f"unknown key {key!r} in {what}{did_you_mean(key, allowed)}; allowed keys: "
                                    f"{', '.join(allowed)}")
        for key in required:
            if key not in entries:
                self.fail(node, f"{what} needs the key {key!r}")
        return {key: value for key, (_, value) in entries.items()}

    def entries(self, node: yaml.Node, what: str) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """A mapping with string keys, in order, as key -> (key node, value node)."""
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, f"{what} must be a mapping (key: value lines)")
        out = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == "tag:yaml.org,2002:null":
                self.fail(key_node, f"keys of {what} must be plain names")
            out[key_node.value] = (key_node, value_node)
        return out

    def sequence(self, node: yaml.Node, what: str, lengths: tuple[int, ...] = ()) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, f"{what} must be a list")
        if lengths and len(node.value) not in lengths:
            wanted = " or ".join(str(n) for n in lengths)
            self.fail(node, f"{what} must have {wanted} entries, not {len(node.value)}")
        return list(node.value)

    def scalar(self, node: yaml.Node, what: str) -> yaml.ScalarNode:
        if not isinstance(node, yaml.ScalarNode):
            kind = "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"
            self.fail(node, f"{what} must be a single value, not {kind}")
        return node

    def text(self, node: yaml.Node, what: str) -> str:
        return self.scalar(node, what).value

    def boolean(self, node: yaml.Node, what: str) -> bool:
        scalar = self.scalar(node, what)
        if scalar.tag != "tag:yaml.org,2002:bool" or scalar.value.lower() not in ("true", "false"):
            self.fail(node, f"{what} must be true or false, not {scalar.value!r}")
        return scalar.value.lower() == "true"

    def name(self, node: yaml.Node, what: str) -> Name:
        text = self.text(node, what)
        problem = name_problem(text)
        if problem:
            self.fail(node, f"{what}: {problem}")
        return Name(text, location(self.path, node))

    def expr(self, node: yaml.Node, what: str) -> Expr:
        scalar = self.scalar(node, what)
        if scalar.tag in ("tag:yaml.org,2002:null", "tag:yaml.org,2002:bool") or not scalar.value.strip():
            shown = scalar.value or "nothing"
            self.fail(node, f"{what} must be an expression, not {shown!r}")
        return Expr(scalar.value, scalar_text_location(self.path, scalar))

    def exprs(self, node: yaml.Node, what: str, lengths: tuple[int, ...] = ()) -> tuple[Expr, ...]:
        items = self.sequence(node, what, lengths)
        return tuple(self.expr(item, f"{what}[{i + 1}]") for i, item in enumerate(items))

    def number_or_null(self, node: yaml.Node, what: str) -> float | None:
        scalar = self.scalar(node, what)
        if scalar.tag == "tag:yaml.org,2002:null":
            return None
        # YAML 1.1 reads 1e-3 (no dot) as a string: a plain scalar written as a number is one
        written = scalar.value.replace("_", "")
        if scalar.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float") or (
                scalar.style is None and DECIMAL.fullmatch(written)):
            try:
                value = float(written)
                exact = Fraction(written)
            except (ValueError, OverflowError):  # hexadecimal, octal and sexagesimal forms of YAML 1.1
                value, exact = math.nan, None
            if math.isfinite(value) and (value != 0 or exact == 0):
                return value
            if exact is not None and exact != 0 and value == 0:
                self.fail(node, f"{what}: {scalar.value} is smaller than the smallest double (about 4.9e-324)")
        self.fail(node, f"{what} must be a finite number or null (no default), not {scalar.value!r}")

    # -- the description ---------------------------------------------------------------------

    def spec(self, root: yaml.Node, digest: str) -> Spec:
        if isinstance(root, yaml.MappingNode) and any(getattr(k, "value", None) == "urdf" for k, _ in root.value):
            from lagrangegen.spec.robot import robot_description
            return robot_description(self, self.keyed(root, "the description", "robot"),
                                     digest, self.right_angles)
        top = self.keyed(root, "the description", "description")
        for key, limit in MAX_ENTRIES.items():
            node = top.get(key)
            if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)) and len(node.value) > limit:
                extra = node.value[limit]
                self.fail(extra[0] if isinstance(extra, tuple) else extra,
                          f"{key} has {len(node.value)} entries; the limit is {limit}")
        chain = self.chain(top["chain"]) if "chain" in top else None
        if "coordinates" in top:
            coordinates = self.coordinates(top["coordinates"], _has_free_flyer(top.get("bodies")))
            if chain:
                listed = {c.text for c in coordinates}
                for link in chain.links:
                    if link.coordinate.text not in listed:
                        raise SpecError(link.coordinate.where, f"the chain's coordinate {link.coordinate.text!r} "
                                                               "is not among the coordinates")
        elif chain:
            coordinates = tuple(link.coordinate for link in chain.links)
        elif not _has_free_flyer(top.get("bodies")):  # (a free-flyer's coordinates are its own)
            self.fail(root, "the description needs the key 'coordinates' (or a 'chain')")
        else:
            coordinates = ()
        if len(coordinates) > MAX_COORDINATES:
            raise SpecError(coordinates[MAX_COORDINATES].where,
                            f"{len(coordinates)} coordinates; the limit is {MAX_COORDINATES}")
        if chain:
            seen = set()
            for link in chain.links:
                if link.coordinate.text in seen:
                    raise SpecError(link.coordinate.where, f"coordinate {link.coordinate.text!r} drives two links")
                seen.add(link.coordinate.text)
        parameters = self.parameters(top["parameters"]) if "parameters" in top else ()
        gravity = top.get("gravity")
        gravity_exprs = self.exprs(gravity, "gravity", (2, 3)) if gravity is not None else None
        if chain and gravity is None:
            if not any(p.name.text == "g" for p in parameters):
                self.fail(top["chain"], "a chain needs 'gravity' (it defaults to [0, 0, -g] only when a parameter "
                                        "'g' exists)")
            gravity_exprs = tuple(Expr(t, chain.where) for t in ("0", "0", "-g"))
        inputs = self.inputs(top["inputs"]) if "inputs" in top else ()
        if chain and "inputs" not in top:
            inputs = tuple(InputSpec(Name(f"tau_{link.coordinate.text}", link.where),
                                     Expr(link.coordinate.text, link.where)) for link in chain.links)
        spec = Spec(
            path=self.path,
            digest=digest,
            name=self.system_name(top["name"]),
            description=self.text(top["description"], "description") if "description" in top else "",
            coordinates=coordinates,
            parameters=parameters,
            inputs=inputs,
            gravity=gravity_exprs,
            gravity_where=location(self.path, gravity) if gravity is not None else (chain.where if chain else None),
            definitions=self.definitions(top["definitions"]) if "definitions" in top else (),
            bodies=self.bodies(top["bodies"]) if "bodies" in top else (),
            gears=self.listed(top, "gears", self.gear),
            springs=self.listed(top, "springs", self.spring),
            dampers=self.listed(top, "dampers", self.damper),
            potential=self.terms(top, "potential"),
            kinetic=self.terms(top, "kinetic"),
            chain=chain,
            default_inputs=bool(chain) and "inputs" not in top,
        )
        spec = replace(spec, frames=self.frames(top["frames"])) if "frames" in top else spec
        spec = with_free_flyer(spec)
        spec = self.with_constraints(top, spec)
        spec = self.with_functions(top, spec)
        self.check_unique(spec)
        self.check_frames(spec)
        spec = replace(spec, units=self.units(top["units"], spec)) if "units" in top else spec
        return replace(spec, latex=self.latex(top["latex"], spec)) if "latex" in top else spec

    def units(self, node: yaml.Node, spec: Spec) -> tuple[tuple[str, str], ...]:
        """The units plots label their axes with: `x: m`, `theta: rad`, `t: s` (coordinates,
        inputs, parameters, and time), each a short plain text."""
        named = {name.text for kind, name in spec.declared_names() if kind in ("coordinate", "parameter", "input")}
        out = []
        for text, (key, value) in self.entries(node, "units").items():
            if text not in named | {"t"}:
                self.fail(key, f"units: {text!r} is not a coordinate, input, parameter or t{did_you_mean(text, named)}")
            unit = self.text(value, f"units: {text}")
            if not UNIT.fullmatch(unit):
                self.fail(value, f"units: {text}: {unit!r} is not a unit as plots show it (up to 24 letters, digits, "
                                 "spaces and . / ^ * - ( ) %)")
            out.append((text, unit))
        return tuple(out)

    def with_constraints(self, top: dict, spec: Spec) -> Spec:
        """The description's `constraints:` and `independent:` (contract section 7), checked
        against its names and bodies: a robot's (spec.robot) as well as one written out."""
        if "constraints" in top:
            spec = replace(spec, constraints=self.listed(top, "constraints", self.constraint))
        if "independent" in top:
            if not spec.constraints:
                self.fail(top["independent"], "independent: goes with constraints (the coordinates they leave free)")
            spec = replace(spec, independent=tuple(self.name_reference(item, "independent")
                                                   for item in self.sequence(top["independent"], "independent")))
        self.check_constraints(spec)
        return spec

    def with_functions(self, top: dict, spec: Spec) -> Spec:
        """The description's `functions:` (contract section 7): names of generated functions, which
        are checked against the system's own once its frames are known (emit.functions.selected)."""
        if "functions" not in top:
            return spec
        items = self.sequence(top["functions"], "functions")
        if not items:
            self.fail(top["functions"], "functions: list at least one generated function (leave the key out for all)")
        return replace(spec, functions=tuple(self.name_reference(item, "functions") for item in items))

    def frames(self, node: yaml.Node) -> tuple[FrameSpec, ...]:
        """`frames: {tool: {body: link7, position: [0, 0, 0.1], rotation: ...}}`."""
        out = []
        for text, (key, value) in self.entries(node, "frames").items():
            what = f"frame {text!r}"
            name = self.name(key, "frame")
            if text.startswith("dot_qd_"):  # jacobian_dot_qd_F would be jacobian_F of another frame
                self.fail(key, f"{what}: a frame's name cannot start with 'dot_qd_'")
            keys = self.keyed(value, what, "frame")
            out.append(FrameSpec(name, self.name_reference(keys["body"], f"{what}: body"),
                                 self.exprs(keys["position"], f"{what}: position", (3,)) if "position" in keys else None,
                                 self.rotation_spec(keys["rotation"], f"{what}: rotation") if "rotation" in keys
                                 else None))
        return tuple(out)

    def latex(self, node: yaml.Node, spec: Spec) -> tuple[tuple[str, str], ...]:
        """How declared names are typeset: `name: "l_{c1}"`, each checked (spec.typeset)."""
        from lagrangegen.spec.typeset import checked_latex

        shown = {name.text for kind, name in spec.declared_names() if kind in ("coordinate", "parameter", "input")}
        out = []
        for text, (key, value) in self.entries(node, "latex").items():
            if text not in shown:
                self.fail(key, f"latex: {text!r} is not a coordinate, parameter or input of the description")
            out.append((text, checked_latex(self.text(value, f"latex: {text}"), location(self.path, value), text)))
        return tuple(out)

    def coordinates(self, node: yaml.Node, may_be_empty: bool = False) -> tuple[Name, ...]:
        items = self.sequence(node, "coordinates")
        if not items and not may_be_empty:
            self.fail(node, "coordinates must name at least one coordinate")
        return tuple(self.name(item, "coordinate") for item in items)

    def parameters(self, node: yaml.Node) -> tuple[ParameterSpec, ...]:
        return tuple(
            ParameterSpec(self.name(key, "parameter"), self.number_or_null(value, f"parameter {text!r}"))
            for text, (key, value) in self.entries(node, "parameters").items()
        )

    def inputs(self, node: yaml.Node) -> tuple[InputSpec, ...]:
        out = []
        for text, (key, value) in self.entries(node, "inputs").items():
            what = f"input {text!r}"
            name = self.name(key, "input")
            if not isinstance(value, yaml.MappingNode):
                out.append(InputSpec(name, self.expr(value, f"{what}: on")))
                continue
            keys = self.keyed(value, what, "input")
            kinds = [k for k in ("on", "torque", "force") if k in keys]
            if len(kinds) != 1:
                self.fail(value, f"{what}: give one of 'on' (virtual work), 'torque' or 'force' (on a body)")
            if kinds == ["on"]:
                for extra in ("body", "at", "axes"):
                    if extra in keys:
                        self.fail(keys[extra], f"{what}: '{extra}' belongs to a torque or force on a body, not 'on'")
                out.append(InputSpec(name, self.expr(keys["on"], f"{what}: on")))
                continue
            kind = kinds[0]
            if "body" not in keys:
                self.fail(value, f"{what}: a {kind} needs the 'body' it acts on")
            if "at" in keys and kind == "torque":
                self.fail(keys["at"], f"{what}: a torque acts on the whole body: 'at' is for a force")
            axes = self.text(keys["axes"], f"{what}: axes") if "axes" in keys else "world"
            if axes not in ("world", "body"):
                self.fail(keys["axes"], f"{what}: axes must be 'world' or 'body'")
            direction = self.exprs(keys[kind], f"{what}: {kind}", (1, 3) if kind == "torque" else (2, 3))
            out.append(InputSpec(name, None, torque=direction if kind == "torque" else None,
                                 force=direction if kind == "force" else None,
                                 body=self.name_reference(keys["body"], f"{what}: body"),
                                 at=self.exprs(keys["at"], f"{what}: at", (2, 3)) if "at" in keys else None,
                                 axes=axes))
        return tuple(out)

    def definitions(self, node: yaml.Node) -> tuple[DefinitionSpec, ...]:
        return tuple(
            DefinitionSpec(self.name(key, "definition"), self.expr(value, f"definition {text!r}"))
            for text, (key, value) in self.entries(node, "definitions").items()
        )

    def bodies(self, node: yaml.Node) -> tuple[BodySpec, ...]:
        out = []
        for _, (key, value) in self.entries(node, "bodies").items():
            if key.value in KEYS["body"].allowed and not isinstance(value, yaml.MappingNode):
                self.fail(key, f"{key.value!r} is a key of a body, not a body: indent it as deep as the keys "
                               "of the body above it")
            body = self.body(self.name(key, "body"), value)
            if body.joint is not None and body.joint.type == "free":  # its coordinates are named after it
                names = tuple(Name(n, body.joint.where) for n in free_flyer_names(body.name.text))
                body = replace(body, joint=replace(body.joint, coordinates=names))
            out.extend(floating_chain(body) if body.joint is not None and body.joint.type == "floating" else [body])
        return tuple(out)

    def body(self, name: Name, node: yaml.Node) -> BodySpec:
        what = f"body {name.text!r}"
        keys = self.keyed(node, what, "body")
        if "frame" in keys and "angle" in keys:
            self.fail(keys["angle"], f"{what}: a body on a chain link's frame is spatial: give 'rotation', not 'angle'")
        if "angle" in keys and "rotation" in keys:
            self.fail(keys["rotation"], f"{what}: give 'angle' (planar) or 'rotation' (spatial), not both")
        on_joint = "joint" in keys or "parent" in keys
        if on_joint and "frame" in keys:
            self.fail(keys["frame"], f"{what}: give 'frame' (fixed on a chain link) or 'parent' and 'joint', not both")
        if on_joint and "angle" in keys:
            self.fail(keys["angle"], f"{what}: a body on a joint turns with its joint: give 'rotation' (in its own "
                                     "frame) or nothing, not 'angle'")
        if "inertia_about" in keys and not on_joint:
            self.fail(keys["inertia_about"], f"{what}: inertia_about goes with a body on a joint")
        if "first_moment" in keys and not on_joint:
            self.fail(keys["first_moment"], f"{what}: first_moment goes with a body on a joint (or a chain link)")
        about = self.inertia_about(keys, what)
        inertia = None
        joint = self.joint(keys["joint"], what) if "joint" in keys else None
        com_size = len(self.sequence(keys["com"], f"{what}: com")) if "com" in keys else None
        planar = on_joint and (com_size == 2 or (joint is not None and joint.planar)
                               or ("inertia" in keys and isinstance(keys["inertia"], yaml.ScalarNode)))
        if "inertia" in keys:
            inertia = self.inertia(keys["inertia"], f"{what}: inertia",
                                   spatial="rotation" in keys or (on_joint and not planar))
            if "angle" not in keys and "rotation" not in keys and not on_joint:
                self.fail(keys["inertia"], f"{what}: an inertia needs an 'angle' (planar) or a 'rotation' (spatial)")
        if planar and "first_moment" in keys:
            self.fail(keys["first_moment"], f"{what}: first_moment goes with a spatial body on a joint")
        if on_joint and com_size is not None and com_size != (2 if planar else 3):
            self.fail(keys["com"], f"{what}: the com of a body on a {'planar' if planar else 'spatial'} joint has "
                                   f"{2 if planar else 3} components, in its own frame")
        body = BodySpec(
            name=name,
            frame=self.name_reference(keys["frame"], f"{what}: frame") if "frame" in keys else None,
            mass=self.expr(keys["mass"], f"{what}: mass") if "mass" in keys else None,
            com=self.exprs(keys["com"], f"{what}: com", (2, 3)) if "com" in keys else None,
            angle=self.expr(keys["angle"], f"{what}: angle") if "angle" in keys else None,
            rotation=self.rotation_spec(keys["rotation"], f"{what}: rotation") if "rotation" in keys else None,
            inertia=inertia,
            inertia_where=location(self.path, keys["inertia"]) if "inertia" in keys else None,
            parent=(self.name_reference(keys["parent"], f"{what}: parent") if "parent" in keys
                    else Name("world", location(self.path, node)) if on_joint else None),
            joint=joint if joint is not None else (
                JointSpec(location(self.path, node), "fixed", None, None, None, None) if on_joint else None),
            inertia_about=about,
            first_moment=self.exprs(keys["first_moment"], f"{what}: first_moment", (3,)) if "first_moment" in keys
            else None,
        )
        return self.planar_on_joint(body, node, keys, what) if planar else body

    def joint(self, node: yaml.Node, what: str) -> JointSpec:
        what = f"{what}: joint"
        keys = self.keyed(node, what, "joint")
        kind = self.text(keys["type"], f"{what} type")
        if kind not in ("revolute", "continuous", "prismatic", "fixed", "floating"):
            self.fail(keys["type"], f"{what}: type must be revolute, continuous, prismatic, fixed or floating, not "
                                    f"{kind!r}")
        kind = "revolute" if kind == "continuous" else kind
        if kind == "floating":
            return self.floating_joint(node, keys, what)
        for key in ("orientation", "coordinates"):
            if key in keys:
                self.fail(keys[key], f"{what}: '{key}' belongs to a floating joint")
        if kind == "fixed":
            for key in ("coordinate", "axis", "motor"):
                if key in keys:
                    self.fail(keys[key], f"{what}: a fixed joint has no {key}")
        elif "coordinate" not in keys:
            self.fail(node, f"{what}: a {kind} joint needs the key 'coordinate'")
        xyz = rpy = None
        planar = False
        if "origin" in keys:
            origin = self.keyed(keys["origin"], f"{what}: origin", "joint origin")
            planar = "xy" in origin or "angle" in origin
            if planar and ("xyz" in origin or "rpy" in origin):
                self.fail(keys["origin"], f"{what}: origin: give xy and angle (planar) or xyz and rpy (spatial)")
            if planar:
                where = location(self.path, keys["origin"])
                xy = self.exprs(origin["xy"], f"{what}: origin xy", (2,)) if "xy" in origin else (Expr("0", where),) * 2
                xyz = (*xy, Expr("0", where))
                angle = self.expr(origin["angle"], f"{what}: origin angle") if "angle" in origin else Expr("0", where)
                rpy = (Expr("0", where), Expr("0", where), angle)
            else:
                xyz = self.exprs(origin["xyz"], f"{what}: origin xyz", (3,)) if "xyz" in origin else None
                rpy = self.exprs(origin["rpy"], f"{what}: origin rpy", (3,)) if "rpy" in origin else None
        axis = self.exprs(keys["axis"], f"{what} axis", (2, 3)) if "axis" in keys else None
        if axis is not None and (len(axis) == 2 or planar):
            if kind != "prismatic":
                self.fail(keys["axis"], f"{what}: a planar revolute joint turns about z: give no axis")
            if len(axis) != 2:
                self.fail(keys["axis"], f"{what}: a planar joint's axis has 2 components")
            axis, planar = (*axis, Expr("0", location(self.path, keys["axis"]))), True
        return JointSpec(
            where=location(self.path, node), type=kind,
            coordinate=self.name_reference(keys["coordinate"], f"{what} coordinate") if "coordinate" in keys else None,
            axis=axis, xyz=xyz, rpy=rpy, planar=planar,
            motor=self.motor(keys["motor"], what) if "motor" in keys else None)

    def floating_joint(self, node: yaml.Node, keys: dict, what: str) -> JointSpec:
        """`joint: {type: floating, orientation: zyx, coordinates: [x, y, z, roll, pitch, yaw]}`: six
        degrees of freedom, the body frame's origin in the parent's axes and its roll-pitch-yaw
        angles (R = Rz(yaw) Ry(pitch) Rx(roll), URDF's rpy), the classical Lagrangian's coordinates."""
        for key in ("coordinate", "axis", "motor"):
            if key in keys:
                self.fail(keys[key], f"{what}: a floating joint has no {key}" + (
                    ": it has six (coordinates: [x, y, z, roll, pitch, yaw])" if key == "coordinate" else ""))
        if "orientation" not in keys:  # the free-flyer: position and unit quaternion (model.free_flyer)
            for key in ("coordinates", "origin"):
                if key in keys:
                    self.fail(keys[key], f"{what}: a floating joint with a quaternion has no {key}: its 7 "
                                         "coordinates are named after its body (BODY_x, ..., BODY_qw), its origin is "
                                         "the world's (give coordinates and orientation: zyx for roll-pitch-yaw "
                                         "angles)")
            return JointSpec(where=location(self.path, node), type="free", coordinate=None, axis=None, xyz=None,
                             rpy=None)
        orientation = self.text(keys["orientation"], f"{what} orientation")
        if orientation != "zyx":
            self.fail(keys["orientation"], f"{what}: orientation must be zyx (roll, pitch, yaw), not {orientation!r}")
        if "coordinates" not in keys:
            self.fail(node, f"{what}: a floating joint needs 'coordinates: [x, y, z, roll, pitch, yaw]'")
        items = self.sequence(keys["coordinates"], f"{what} coordinates")
        if len(items) != 6:
            self.fail(keys["coordinates"], f"{what}: coordinates are six: x, y, z, roll, pitch, yaw (of the body "
                                           f"frame), not {len(items)}")
        xyz = rpy = None
        if "origin" in keys:  # the reference placement the six coordinates move the body from
            origin = self.keyed(keys["origin"], f"{what}: origin", "floating origin")
            xyz = self.exprs(origin["xyz"], f"{what}: origin xyz", (3,)) if "xyz" in origin else None
            rpy = self.exprs(origin["rpy"], f"{what}: origin rpy", (3,)) if "rpy" in origin else None
        return JointSpec(where=location(self.path, node), type="floating", coordinate=None, axis=None, xyz=xyz,
                         rpy=rpy, coordinates=tuple(self.name_reference(item, f"{what} coordinates") for item in items))

    def planar_on_joint(self, body: BodySpec, node: yaml.Node, keys: dict, what: str) -> BodySpec:
        """A body on a joint given in 2-D (its com [x, y], inertia a scalar, or a planar joint),
        embedded in 3-D: com (x, y, 0), inertia (0, 0, I), a revolute joint about z."""
        joint = body.joint
        if body.rotation is not None:
            self.fail(keys["rotation"], f"{what}: a planar body on a joint turns with its joint: give no rotation")
        if joint.type == "revolute" and joint.axis is not None:
            self.fail(keys["joint"], f"{what}: a planar revolute joint turns about z: give no axis")
        if not joint.planar and (joint.xyz is not None or joint.rpy is not None or joint.axis is not None):
            self.fail(keys["joint"], f"{what}: a planar body's joint has origin {{xy, angle}} and a 2-D axis, "
                                     "not xyz, rpy or a 3-D axis")
        where = location(self.path, node)
        zero = Expr("0", where)
        com = (*body.com, zero) if body.com is not None else None
        inertia = (zero, zero, body.inertia[0]) if body.inertia is not None else None
        axis = joint.axis if joint.type != "revolute" else (zero, zero, Expr("1", where))
        if joint.type == "prismatic" and axis is None:
            axis = (Expr("1", where), zero, zero)
        return replace(body, com=com, inertia=inertia, joint=replace(joint, axis=axis, planar=True))

    def system_name(self, node: yaml.Node) -> Name:
        name = self.name(node, "name")
        problem = system_name_problem(name.text)
        if problem:
            self.fail(node, f"name: {problem}")
        return name

    def name_reference(self, node: yaml.Node, what: str) -> Name:
        return Name(self.text(node, what), location(self.path, node))

    def rotation_spec(self, node: yaml.Node, what: str) -> RotationSpec:
        sequence, matrix = self.rotation(node, what)
        return RotationSpec(sequence, matrix, location(self.path, node))

    def rotation(self, node: yaml.Node, what: str):
        rows = self.sequence(node, what)
        is_matrix = len(rows) == 3 and all(isinstance(r, yaml.SequenceNode) and len(r.value) == 3 for r in rows)
        if is_matrix:
            return None, tuple(self.exprs(row, f"{what} row {i + 1}", (3,)) for i, row in enumerate(rows))
        steps = []
        for i, row in enumerate(rows):
            axis_node, angle_node = self.sequence(
                row, f"{what}[{i + 1}] (an elementary rotation [axis, angle], or a row of a 3x3 matrix)", (2,))
            axis = self.text(axis_node, f"{what}[{i + 1}] axis")
            if axis not in ("x", "y", "z"):
                self.fail(axis_node, f"{what}[{i + 1}]: axis must be x, y or z, not {axis!r}")
            steps.append(ElementaryRotation(axis, self.expr(angle_node, f"{what}[{i + 1}] angle")))
        if not steps:
            self.fail(node, f"{what} must not be empty")
        return tuple(steps), None

    def inertia(self, node: yaml.Node, what: str, spatial: bool) -> tuple[Expr, ...]:
        if not spatial:
            if not isinstance(node, yaml.ScalarNode):
                self.fail(node, f"{what}: a planar body (with 'angle') has a scalar inertia about its centre of mass")
            return (self.expr(node, what),)
        if isinstance(node, yaml.ScalarNode):
            self.fail(node, f"{what}: a spatial body needs [Ixx, Iyy, Izz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 matrix")
        rows = self.sequence(node, what, (3, 6))
        if len(rows) == 3 and all(isinstance(r, yaml.SequenceNode) for r in rows):
            return tuple(e for i, row in enumerate(rows) for e in self.exprs(row, f"{what} row {i + 1}", (3,)))
        return self.exprs(node, what, (3, 6))

    def chain(self, node: yaml.Node) -> ChainSpec:
        keys = self.keyed(node, "chain", "chain")
        convention = self.text(keys["convention"], "chain: convention")
        if convention not in ("dh", "modified_dh"):
            self.fail(keys["convention"], f"chain: convention must be dh or modified_dh, not {convention!r}")
        position = rotation = None
        if "base" in keys:
            base = self.keyed(keys["base"], "chain: base", "chain base")
            if "position" in base:
                position = self.exprs(base["position"], "chain: base: position", (3,))
            if "rotation" in base:
                rotation = self.rotation_spec(base["rotation"], "chain: base: rotation")
        links = self.sequence(keys["links"], "chain: links")
        if not links:
            self.fail(keys["links"], "chain: links must not be empty")
        return ChainSpec(location(self.path, node), convention,
                         tuple(self.link(item, f"chain link {i + 1}") for i, item in enumerate(links)),
                         position, rotation)

    def link(self, node: yaml.Node, what: str) -> LinkSpec:
        keys = self.keyed(node, what, "chain link")
        joint = self.text(keys["joint"], f"{what}: joint")
        if joint not in ("revolute", "prismatic"):
            self.fail(keys["joint"], f"{what}: joint must be revolute or prismatic, not {joint!r}")
        moving = "theta" if joint == "revolute" else "d"
        if moving in keys:
            self.fail(keys[moving], f"{what}: a {joint} joint moves {moving} by its coordinate; "
                                    f"give a constant part as 'offset'")
        if "coulomb_smoothing" in keys and "coulomb" not in keys:
            self.fail(keys["coulomb_smoothing"], f"{what}: coulomb_smoothing goes with coulomb")
        motor = self.motor(keys["motor"], what) if "motor" in keys else None
        about = self.inertia_about(keys, what)
        optional = lambda key: self.expr(keys[key], f"{what}: {key}") if key in keys else None
        return LinkSpec(
            where=location(self.path, node),
            joint=joint,
            coordinate=self.name(keys["coordinate"], f"{what}: coordinate"),
            a=optional("a"), alpha=optional("alpha"), d=optional("d"), theta=optional("theta"),
            offset=optional("offset"), mass=optional("mass"),
            com=self.exprs(keys["com"], f"{what}: com", (3,)) if "com" in keys else None,
            inertia=self.inertia(keys["inertia"], f"{what}: inertia", spatial=True) if "inertia" in keys else None,
            inertia_where=location(self.path, keys["inertia"]) if "inertia" in keys else None,
            motor=motor, damping=optional("damping"), coulomb=optional("coulomb"),
            coulomb_smoothing=optional("coulomb_smoothing"),
            first_moment=self.exprs(keys["first_moment"], f"{what}: first_moment", (3,)) if "first_moment" in keys
            else None,
            inertia_about=about,
        )

    def inertia_about(self, keys: dict, what: str) -> str:
        """Where a link's or a body's inertia is taken about: com, or origin (the default with
        first_moment, the standard form); with the checks that go with first_moment."""
        if "com" in keys and "first_moment" in keys:
            self.fail(keys["first_moment"], f"{what}: give 'com' or 'first_moment' (m c), not both")
        about = self.text(keys["inertia_about"], f"{what}: inertia_about") if "inertia_about" in keys else (
            "origin" if "first_moment" in keys else "com")
        if about not in ("com", "origin"):
            self.fail(keys["inertia_about"], f"{what}: inertia_about must be com or origin, not {about!r}")
        if about == "com" and "first_moment" in keys:
            self.fail(keys["inertia_about"], f"{what}: with 'first_moment' (the standard form) the inertia is about "
                                             "the frame's origin: inertia_about: origin, or give 'com'")
        if "first_moment" in keys and "mass" not in keys:
            self.fail(keys["first_moment"], f"{what}: a first moment m c needs a mass")
        return about

    def motor(self, node: yaml.Node, what: str) -> MotorSpec:
        parts = self.keyed(node, f"{what}: motor", "motor")
        return MotorSpec(self.expr(parts["inertia"], f"{what}: motor inertia"),
                         self.expr(parts["ratio"], f"{what}: motor ratio") if "ratio" in parts
                         else Expr("1", location(self.path, parts["inertia"])))

    def check_frames(self, spec: Spec) -> None:
        links = {f"link{i + 1}" for i in range(len(spec.chain.links))} if spec.chain else set()
        for body in spec.bodies:
            if body.frame is not None and body.frame.text not in links:
                known = f"one of {', '.join(sorted(links))}" if links else "only a chain's link1, link2, ..."
                raise SpecError(body.frame.where, f"body {body.name.text!r}: frame {body.frame.text!r} is not a "
                                                  f"chain link ({known})")
            if body.frame is not None and body.com is not None and len(body.com) != 3:
                raise SpecError(body.frame.where, f"body {body.name.text!r}: a com in a link frame has 3 components")
        self.check_tree(spec, links)
        carriers = links | {b.name.text for b in spec.bodies}
        seen = set()
        for frame in spec.frames:
            if frame.name.text in seen:
                raise SpecError(frame.name.where, f"frame {frame.name.text!r} is declared twice")
            seen.add(frame.name.text)
            if frame.body.text not in carriers:
                known = ", ".join(sorted(carriers)) or "none"
                raise SpecError(frame.body.where, f"frame {frame.name.text!r}: {frame.body.text!r} is not a body or "
                                                  f"chain link (those of the description: {known})")

    def check_tree(self, spec: Spec, links: set[str]) -> None:
        """Bodies on joints: each parent exists and can carry a body, the coordinates are declared,
        and no body is its own ancestor."""
        on_joints = {b.name.text: b for b in spec.bodies if b.joint is not None}
        coordinates = {c.text for c in spec.coordinates} | {d.name.text for d in spec.definitions}
        if "world" in on_joints:
            raise SpecError(on_joints["world"].name.where, "a body on a joint cannot be named 'world': that is its "
                                                           "parent's name for the world")
        # bodies whose walk to the root (the world or a chain link) met no cycle: each walked once
        # (a chain 1,000 deep took 5 s)
        acyclic: set[str] = set()
        for body in on_joints.values():
            parent = body.parent.text
            if parent != "world" and parent not in links and parent not in on_joints:
                raise SpecError(body.parent.where, f"body {body.name.text!r}: parent {parent!r} is not 'world', a chain "
                                                   "link or a body on a joint")
            coordinate = body.joint.coordinate
            if coordinate is not None and coordinate.text not in coordinates:
                raise SpecError(coordinate.where, f"body {body.name.text!r}: the joint's coordinate {coordinate.text!r} "
                                                  "is not among the coordinates (or definitions)")
            seen, on_path = [body.name.text], {body.name.text}
            while parent in on_joints and parent not in acyclic:
                if parent in on_path:
                    raise SpecError(body.parent.where, f"bodies on joints form a cycle: {' -> '.join(seen + [parent])}")
                seen.append(parent)
                on_path.add(parent)
                parent = on_joints[parent].parent.text
            acyclic.update(seen)

    def listed(self, top: dict[str, yaml.Node], key: str, read) -> tuple:
        if key not in top:
            return ()
        return tuple(read(item, f"{key}[{i + 1}]") for i, item in enumerate(self.sequence(top[key], key)))

    def gear(self, node: yaml.Node, what: str) -> GearSpec:
        keys = self.keyed(node, what, "gear")
        driver = self.text(keys["driver"], f"{what}: driver")
        return GearSpec(Name(driver, location(self.path, keys["driver"])),
                        self.name(keys["driven"], f"{what}: driven"),
                        self.expr(keys["ratio"], f"{what}: ratio"))

    def spring(self, node: yaml.Node, what: str) -> SpringSpec:
        keys = self.keyed(node, what, "spring")
        return SpringSpec(self.expr(keys["stiffness"], f"{what}: stiffness"),
                          self.expr(keys["on"], f"{what}: on"),
                          self.expr(keys["rest"], f"{what}: rest") if "rest" in keys else None)

    def damper(self, node: yaml.Node, what: str) -> DamperSpec:
        keys = self.keyed(node, what, "damper")
        if "coefficient" not in keys and "coulomb" not in keys:
            self.fail(node, f"{what} needs a 'coefficient' (viscous) or 'coulomb' (dry friction), or both")
        if "coulomb_smoothing" in keys and "coulomb" not in keys:
            self.fail(keys["coulomb_smoothing"], f"{what}: coulomb_smoothing goes with coulomb")
        optional = lambda key: self.expr(keys[key], f"{what}: {key}") if key in keys else None
        return DamperSpec(optional("coefficient"), self.expr(keys["on"], f"{what}: on"), optional("coulomb"),
                          optional("coulomb_smoothing"))

    def constraint(self, node: yaml.Node, what: str) -> ConstraintSpec:
        """`{name: closure, holonomic: [...]}`, `{name: roll, velocity: [...]}` or
        `{name: pin, loop: {a: {body, point}, b: {body, point}}, axes: [x, y]}`."""
        keys = self.keyed(node, what, "constraint")
        kinds = [k for k in ("holonomic", "velocity", "loop") if k in keys]
        if len(kinds) != 1:
            self.fail(node, f"{what} needs one of holonomic:, velocity: or loop: " + ("(not several)" if kinds else ""))
        kind = kinds[0]
        name = self.name(keys["name"], f"{what}: name")
        where = location(self.path, node)
        if "axes" in keys and kind != "loop":
            self.fail(keys["axes"], f"{what}: axes: goes with a loop")
        if kind != "loop":
            equations = self.terms(keys, kind)
            if not equations:
                self.fail(keys[kind], f"{what}: {kind}: needs at least one equation")
            return ConstraintSpec(name, kind, equations, where=where)
        ends = self.keyed(keys["loop"], f"{what}: loop", "loop")
        points = []
        for end in ("a", "b"):
            at = self.keyed(ends[end], f"{what}: loop: {end}", "loop end")
            points.append(LoopPoint(self.name_reference(at["body"], f"{what}: loop: {end}: body"),
                                    self.exprs(at["point"], f"{what}: loop: {end}: point", (2, 3))))
        axes = ()
        if "axes" in keys:
            axes = tuple(self.text(item, f"{what}: axes") for item in self.sequence(keys["axes"], f"{what}: axes"))
            for item, axis in zip(keys["axes"].value, axes):
                if axis not in ("x", "y", "z"):
                    self.fail(item, f"{what}: axes are world axes x, y, z, not {axis!r}")
            if len(set(axes)) != len(axes) or not axes:
                self.fail(keys["axes"], f"{what}: axes: each of x, y, z at most once, at least one")
        return ConstraintSpec(name, kind, loop=(points[0], points[1]), axes=axes, where=where)

    def check_constraints(self, spec: Spec) -> None:
        """Names, bodies and the independent coordinates of the constraints exist and do not clash."""
        if not spec.constraints:
            return
        declared = {name.text: kind for kind, name in spec.declared_names()}
        bodies = {name.text for kind, name in spec.declared_names() if "body" in kind} | {"world"}
        seen: dict[str, Name] = {}
        planar = spec.is_planar
        for constraint in spec.constraints:
            if constraint.name.text in seen:
                raise SpecError(constraint.name.where, f"constraint {constraint.name.text!r} is named twice (first at "
                                                       f"line {seen[constraint.name.text].where.line})")
            seen[constraint.name.text] = constraint.name
            for multiplier in constraint.multipliers(planar):
                if multiplier in declared:
                    raise SpecError(constraint.name.where, f"constraint {constraint.name.text!r}: its multiplier "
                                                           f"{multiplier!r} is declared as a {declared[multiplier]}")
            if constraint.loop is not None:
                a, b = constraint.loop
                for end in (a, b):
                    if end.body.text not in bodies:
                        raise SpecError(end.body.where, f"constraint {constraint.name.text!r}: {end.body.text!r} is "
                                                        "not a body or chain link of the description")
                if a.body.text == b.body.text:
                    raise SpecError(b.body.where, f"constraint {constraint.name.text!r}: a loop joins two bodies; "
                                                  f"both ends are on {a.body.text!r}")
                if planar and "z" in constraint.axes:
                    raise SpecError(constraint.where, f"constraint {constraint.name.text!r}: a planar system has no "
                                                      "z axis to keep")
        coordinates = {c.text for c in spec.coordinates}
        named: set[str] = set()
        for name in spec.independent:
            if name.text not in coordinates:
                raise SpecError(name.where, f"independent: {name.text!r} is not a coordinate")
            if name.text in named:
                raise SpecError(name.where, f"independent: {name.text!r} is named twice")
            named.add(name.text)

    def terms(self, top: dict[str, yaml.Node], key: str) -> tuple[Expr, ...]:
        if key not in top:
            return ()
        if isinstance(top[key], yaml.ScalarNode):  # a single term may stand alone
            return (self.expr(top[key], key),)
        return self.exprs(top[key], key)

    def check_unique(self, spec: Spec) -> None:
        seen: dict[str, tuple[str, Name]] = {}
        for kind, name in spec.declared_names():
            if name.text in seen:
                first_kind, first = seen[name.text]
                raise SpecError(name.where, f"{name.text!r} is declared twice: as a {first_kind} at "
                                            f"line {first.where.line} and as a {kind} here")
            seen[name.text] = (kind, name)
