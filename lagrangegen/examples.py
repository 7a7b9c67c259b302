"""Example systems that the tests and the benchmarks share (as sympy.physics.mechanics' models):
descriptions made by code (planar nR arms, random DH chains, the PUMA with symbolic inertial
parameters), and the same chains as Pinocchio models, the numeric reference (`pip install pin`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import sympy as sp

from lagrangegen.spec import load_spec
from lagrangegen.spec.expressions import parse_expression


def planar_arm(n: int, absolute: bool = False) -> str:
    """A planar nR arm with symbolic parameters, as explicit bodies: in relative joint angles
    (the com of link i holds cos(q1 + ... + qi)), or `absolute` ones th_i, each link's own angle
    to the x axis (the com of link i holds l1 cos th1 + ... + lc_i cos th_i)."""
    coordinate = "th" if absolute else "q"
    lines = [f"name: planar{n}r", f"coordinates: [{', '.join(f'{coordinate}{i}' for i in range(1, n + 1))}]",
             "parameters:"]
    for i in range(1, n + 1):
        lines += [f"  m{i}: 1.0", f"  l{i}: 1.0", f"  lc{i}: 0.5", f"  I{i}: 0.1"]
    lines += ["  g: 9.81", "gravity: [0, -g]", "inputs:"]
    lines += [f"  tau{i}: {coordinate}{i}" for i in range(1, n + 1)]
    lines += ["bodies:"]
    x, y, angle = "0", "0", ""
    for i in range(1, n + 1):
        angle = f"th{i}" if absolute else f"q{i}" if i == 1 else f"{angle} + q{i}"
        lines += [f"  link{i}:", f"    mass: m{i}", f"    com: [{x} + lc{i}*cos({angle}), {y} + lc{i}*sin({angle})]",
                  f"    angle: {angle}", f"    inertia: I{i}"]
        x, y = f"{x} + l{i}*cos({angle})", f"{y} + l{i}*sin({angle})"
    return "\n".join(lines) + "\n"


def turned_body(rotations: int) -> str:
    """One rigid body turned by `rotations` elementary rotations about x, y, z in turn, by q1, q2,
    q3 in turn (a hostile input: the same three angles nested hundreds of times)."""
    turns = ", ".join(f"[{'xyz'[i % 3]}, q{i % 3 + 1}]" for i in range(rotations))
    return (f"name: turned{rotations}\ncoordinates: [q1, q2, q3]\nbodies:\n"
            f"  b: {{mass: 1, com: [0, 0, 0], rotation: [{turns}], inertia: [1, 2, 3]}}\n")


def symbolic_puma(numeric: Path) -> str:
    """The PUMA 560 of the description `numeric` with mass, centre of mass and the six inertia
    entries of every link symbolic (parameters whose defaults are the numeric values)."""
    import yaml
    spec = yaml.safe_load(Path(numeric).read_text())
    spec["name"] = "puma560_symbolic"
    for i, link in enumerate(spec["chain"]["links"], start=1):
        xx, yy, zz = link["inertia"]
        values = {f"m{i}": link["mass"], f"cx{i}": link["com"][0], f"cy{i}": link["com"][1], f"cz{i}": link["com"][2],
                  f"Ixx{i}": xx, f"Iyy{i}": yy, f"Izz{i}": zz, f"Ixy{i}": 0, f"Ixz{i}": 0, f"Iyz{i}": 0}
        spec["parameters"].update({k: float(v) for k, v in values.items()})
        link["mass"] = f"m{i}"
        link["com"] = [f"cx{i}", f"cy{i}", f"cz{i}"]
        link["inertia"] = [f"Ixx{i}", f"Iyy{i}", f"Izz{i}", f"Ixy{i}", f"Ixz{i}", f"Iyz{i}"]
    return yaml.safe_dump(spec, sort_keys=False)


def frictionless(description: Path) -> str:
    """The chain of the description `description` without its joints' friction (what Pinocchio's
    rnea computes: the like-for-like comparison), named `<name>_frictionless`."""
    import yaml
    spec = yaml.safe_load(Path(description).read_text())
    spec["name"] += "_frictionless"
    for link in spec["chain"]["links"]:
        for key in ("damping", "coulomb", "coulomb_smoothing"):
            link.pop(key, None)
    return yaml.safe_dump(spec, sort_keys=False)


def random_chain_description(seed: int, convention: str, links: int = 5, general: bool = False) -> str:
    """`links` links (five by default), revolute or prismatic at random, with random lengths, twists of 0 or +-90
    degrees (`general`: any twist, in radians), random masses, centres of mass and full inertia tensors (each one a
    rigid body can have), and half of them with a motor. The numbers have few digits: the
    derivation is exact, and long decimals only make it slower."""
    rng = np.random.default_rng(seed)
    short = lambda x, digits=2: float(round(float(x), digits))
    rows = []
    for i in range(links):
        joint = "prismatic" if rng.random() < 0.4 else "revolute"
        moving = "theta" if joint == "prismatic" else "d"
        alpha = ["0", "pi/2", "-pi/2"][rng.integers(3)] if not general else str(short(rng.uniform(-3.1, 3.1)))
        # I = trace(S) 1 - S of a positive definite second moment S of the mass (S's diagonal
        # dominates its products): a rigid body's inertia, each principal moment below the sum
        # of the other two, whatever is drawn
        spread = np.round(rng.uniform(0.02, 0.1, 3), 3)
        products = np.round(rng.uniform(-0.009, 0.009, 3), 3)
        sxx, syy, szz = spread
        six = [round(float(x), 3) + 0.0 for x in (syy + szz, sxx + szz, sxx + syy, *(-products))]  # (+ 0.0: no -0.0)
        com = [short(c) for c in rng.uniform(-0.2, 0.2, 3)]
        row = (f"    - {{joint: {joint}, coordinate: q{i + 1}, a: {short(rng.uniform(-0.5, 0.5))}, alpha: {alpha}, "
               f"{moving}: {short(rng.uniform(-0.4, 0.4))}, mass: {short(rng.uniform(0.5, 3))}, "
               f"com: [{', '.join(map(str, com))}], inertia: [{', '.join(str(float(x)) for x in six)}]")
        if rng.random() < 0.5:
            row += f", motor: {{inertia: {short(rng.uniform(1e-4, 1e-3), 5)}, ratio: {short(rng.uniform(10, 100), 1)}}}"
        rows.append(row + "}")
    return (f"name: random_chain\nparameters: {{g: 9.81}}\nchain:\n  convention: {convention}\n  links:\n"
            + "\n".join(rows) + "\n")


class _Constants:
    """Reads the numbers of a DH table: expressions of numbers, pi and parameters with defaults."""

    def __init__(self, defaults: dict[str, float] | None = None):
        self.defaults = defaults or {}

    def value(self, name, where):
        if name not in self.defaults:
            raise AssertionError(f"a robot for Pinocchio has numbers only, not {name}")
        return sp.Float(self.defaults[name])

    def time_derivative(self, name, where):
        raise AssertionError(f"a robot for Pinocchio has numbers only, not dot({name})")


def number(expr, default=0.0, defaults: dict[str, float] | None = None) -> float:
    return default if expr is None else float(parse_expression(expr, _Constants(defaults)))


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def se3(rotation=np.eye(3), translation=(0, 0, 0)):
    import pinocchio as pin
    return pin.SE3(np.asarray(rotation, dtype=float), np.asarray(translation, dtype=float))


def inertia_tensor(values, value=number) -> np.ndarray:
    v = [value(e) for e in values]
    if len(v) == 3:
        return np.diag(v)
    if len(v) == 6:
        xx, yy, zz, xy, xz, yz = v
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return np.array(v).reshape(3, 3)


def pinocchio_model(path):
    """Pinocchio's model of the chain in `path`, built from its DH table (an independent reference:
    Pinocchio's own rigid-body algorithms, given the robot as joints and inertias), with a frame
    `linkN` at each link's own frame."""
    import pinocchio as pin

    spec = load_spec(path)
    chain = spec.chain
    defaults = {p.name.text: p.default for p in spec.parameters if p.default is not None}
    value = lambda expr, default=0.0: number(expr, default, defaults)
    model = pin.Model()
    parent, placement = 0, se3()
    for i, link in enumerate(chain.links):
        a, alpha, offset = value(link.a), value(link.alpha), value(link.offset)
        revolute = link.joint == "revolute"
        fixed = value(link.d) if revolute else value(link.theta)  # d of a revolute, theta of a prismatic
        rz = offset if revolute else fixed
        tz = fixed if revolute else offset
        # The motion of joint i (about or along z) and X, the constant rest of its DH row.
        if chain.convention == "dh":
            X = se3(rot("z", rz)) * se3(translation=(0, 0, tz)) * se3(translation=(a, 0, 0)) * se3(rot("x", alpha))
            joint_placement = placement
        else:
            joint_placement = (se3(rot("x", alpha)) * se3(translation=(a, 0, 0)) * se3(rot("z", rz))
                               * se3(translation=(0, 0, tz)))
            X = se3()
        joint = pin.JointModelRZ() if revolute else pin.JointModelPZ()
        parent = model.addJoint(parent, joint, joint_placement, f"joint{i + 1}")
        mass = value(link.mass)
        tensor = inertia_tensor(link.inertia, value) if link.inertia else np.zeros((3, 3))
        if link.first_moment is not None:
            com = np.array([value(e) for e in link.first_moment]) / mass if mass else np.zeros(3)
        else:
            com = np.array([value(e) for e in link.com]) if link.com else np.zeros(3)
        if link.inertia_about == "origin":  # to the com, as Pinocchio takes it
            tensor = tensor - mass * (com @ com * np.eye(3) - np.outer(com, com))
        body = pin.Inertia(mass, X.rotation @ com + X.translation, X.rotation @ tensor @ X.rotation.T)
        model.appendBodyToJoint(parent, body, se3())
        # the link's own frame (standard DH: at the link's far end), as our frames `linkN` place it
        model.addFrame(pin.Frame(f"link{i + 1}", parent, 0, X, pin.FrameType.OP_FRAME))
        if link.motor is not None:
            model.armature[i] = value(link.motor.ratio, 1.0) ** 2 * value(link.motor.inertia)
        placement = X if chain.convention == "dh" else se3()
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


def robots_folder() -> Path | None:
    """Where the example-robot-data wheel puts its URDFs (cmeel.prefix in site-packages), if
    installed."""
    import sys
    for entry in sys.path:
        folder = Path(entry) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if folder.is_dir():
            return folder
    return None


def same_arm_four_ways(seed: int, joints: int = 6, prismatic: float = 0.25) -> dict[str, tuple[str, str]]:
    """One random arm (revolute joints, prismatic with probability `prismatic`; twists of 0 or
    +-90 degrees; full inertias) as {form: (file name, text)} in four forms: a standard-DH chain,
    a modified-DH chain, bodies on joints, and a URDF. Link i's frame in the last two is the one
    at its joint (standard DH's frame i-1 turned by the joint), so the com and inertia given in
    standard DH's link frame i are moved by its Tz(d) Tx(a) Rx(alpha) there (modified DH: by its
    Tz(d))."""
    rng = np.random.default_rng(seed)
    short = lambda low, high, digits=2: float(round(float(rng.uniform(low, high)), digits))
    twists = {"0": 0.0, "pi/2": np.pi / 2, "-pi/2": -np.pi / 2}
    links = []
    for _ in range(joints):
        links.append(dict(joint="prismatic" if rng.random() < prismatic else "revolute",
                          a=short(-0.5, 0.5), alpha=str(rng.choice(list(twists))), fixed=short(-0.4, 0.4),
                          mass=short(0.5, 3), com=np.array([short(-0.2, 0.2) for _ in range(3)]),
                          inertia=[short(0.05, 0.2) for _ in range(3)] + [short(-0.03, 0.03, 3) for _ in range(3)]))
    text = lambda values: ", ".join(repr(float(x)) for x in values)
    six = lambda m: [m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2]]

    def tensor(v):
        xx, yy, zz, xy, xz, yz = v
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    def turn(axis: str, angle: float):
        c, s = np.cos(angle), np.sin(angle)
        if abs(c) < 1e-12:  # a right angle, exactly
            c = 0.0
        return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
                "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]

    def chain(convention: str) -> str:
        rows = []
        for i, link in enumerate(links):
            moving = "theta" if link["joint"] == "prismatic" else "d"
            if convention == "dh":
                a, alpha, com, inertia = link["a"], link["alpha"], link["com"], link["inertia"]
            else:  # modified DH: this row takes the previous row's a and alpha; frame i at joint i
                before = links[i - 1] if i else dict(a=0.0, alpha="0")
                a, alpha = before["a"], before["alpha"]
                R = turn("x", twists[link["alpha"]])
                com = R @ link["com"] + np.array([link["a"], 0, 0])
                inertia = six(R @ tensor(link["inertia"]) @ R.T)
            rows.append(f"    - {{joint: {link['joint']}, coordinate: q{i + 1}, a: {a}, alpha: {alpha}, "
                        f"{moving}: {link['fixed']}, mass: {link['mass']}, com: [{text(com)}], "
                        f"inertia: [{text(inertia)}]}}")
        return (f"name: arm\nparameters: {{g: 9.81}}\nchain:\n  convention: {convention}\n  links:\n"
                + "\n".join(rows) + "\n")

    # Joint i's frame in the parent joint's: the parent's constants Tz(d) Tx(a) Rx(alpha) (d only
    # if the parent is revolute; a prismatic parent's constant Rz(theta) comes first), and the
    # link's com and inertia in its joint frame: its own constants applied.
    bodies, urdf = [], ['<robot name="arm">', '  <link name="base"/>']
    for i, link in enumerate(links):
        before = links[i - 1] if i else None
        xyz, roll, yaw = np.zeros(3), "0", 0.0
        if before is not None:
            roll = before["alpha"]
            if before["joint"] == "revolute":
                xyz = np.array([before["a"], 0.0, before["fixed"]])
            else:
                yaw = before["fixed"]
                xyz = turn("z", yaw) @ np.array([before["a"], 0.0, 0.0])
        R = turn("x", twists[link["alpha"]])
        if link["joint"] == "revolute":
            R_link, shift = R, np.array([link["a"], 0.0, link["fixed"]])
        else:
            R_link, shift = turn("z", link["fixed"]) @ R, turn("z", link["fixed"]) @ np.array([link["a"], 0.0, 0.0])
        com = R_link @ link["com"] + shift
        inertia = six(R_link @ tensor(link["inertia"]) @ R_link.T)
        parent = "world" if i == 0 else f"l{i}"
        bodies.append(f"  l{i + 1}:\n    parent: {parent}\n    joint: {{type: {link['joint']}, coordinate: q{i + 1}, "
                      f"axis: [0, 0, 1], origin: {{xyz: [{text(xyz)}], rpy: [{roll}, 0, {yaw!r}]}}}}\n"
                      f"    mass: {link['mass']}\n    com: [{text(com)}]\n    inertia: [{text(inertia)}]")
        kind = "prismatic" if link["joint"] == "prismatic" else "continuous"
        limit = '<limit effort="1" velocity="1" lower="-1" upper="1"/>' if kind == "prismatic" else ""
        urdf.append(f'  <link name="l{i + 1}"><inertial><origin xyz="{" ".join(repr(float(x)) for x in com)}"/>'
                    f'<mass value="{link["mass"]}"/><inertia ' + " ".join(
                        f'{k}="{v!r}"' for k, v in zip(("ixx", "iyy", "izz", "ixy", "ixz", "iyz"), map(float, inertia)))
                    + '/></inertial></link>')
        urdf.append(f'  <joint name="j{i + 1}" type="{kind}"><parent link="{"base" if i == 0 else f"l{i}"}"/>'
                    f'<child link="l{i + 1}"/><origin xyz="{" ".join(repr(float(x)) for x in xyz)}" '
                    f'rpy="{twists[roll]!r} 0 {yaw!r}"/><axis xyz="0 0 1"/>{limit}</joint>')
    coordinates = ", ".join(f"q{i + 1}" for i in range(joints))
    on_joints = (f"name: arm\ncoordinates: [{coordinates}]\nparameters: {{g: 9.81}}\ngravity: [0, 0, -g]\n"
                 "inputs: {" + ", ".join(f"tau_q{i + 1}: q{i + 1}" for i in range(joints)) + "}\n"
                 "bodies:\n" + "\n".join(bodies) + "\n")
    return {"dh": ("arm_dh.yaml", chain("dh")), "modified_dh": ("arm_modified.yaml", chain("modified_dh")),
            "bodies_on_joints": ("arm_joints.yaml", on_joints), "urdf": ("arm.urdf", "\n".join(urdf + ["</robot>"]) + "\n")}


def pinocchio_frame(model, data, q, v, name: str):
    """(position, rotation, Jacobian, J' q') of Pinocchio's frame `name` at (q, v): placement
    (updateFramePlacements), getFrameJacobian and getFrameClassicalAcceleration at zero
    acceleration, both LOCAL_WORLD_ALIGNED, as the generated frame functions give them."""
    import pinocchio as pin

    frame = model.getFrameId(name)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    placement = data.oMf[frame]
    acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector
    pin.computeJointJacobians(model, data, q)
    jacobian = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED).reshape(6, model.nv)  # (6,) where nv = 1
    return placement.translation.copy(), placement.rotation.copy(), jacobian.copy(), acceleration.copy()


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    c, s = np.cos(pitch), np.sin(pitch)
    return rot("z", yaw) @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]) @ rot("x", roll)


def pinocchio_mechanism(path):
    """Pinocchio's model of the bodies on revolute and prismatic joints in `path` (each body's
    frame its joint's: URDF's meaning), with its loops as 3-D point constraints between the
    joints (RigidConstraintModel, world axes). Returns (model, constraint models, order): q of
    ours = q_pinocchio[order] (Pinocchio orders the joints as they are added, parents first)."""
    import pinocchio as pin

    spec = load_spec(path)
    defaults = {p.name.text: p.default for p in spec.parameters if p.default is not None}
    value = lambda expr, default=0.0: number(expr, default, defaults)
    vector = lambda exprs, default=(0.0, 0.0, 0.0): np.array([value(e) for e in exprs]) if exprs else np.array(default)
    model, joint_of = pin.Model(), {"world": 0}
    pending = list(spec.bodies)
    coordinates = []
    while pending:  # parents first
        body = next(b for b in pending if b.parent.text in joint_of)
        pending.remove(body)
        joint = body.joint
        if joint.type not in ("revolute", "continuous", "prismatic") or body.rotation is not None:
            raise AssertionError(f"pinocchio_mechanism: {body.name.text}: revolute and prismatic joints only")
        axis = vector(joint.axis, (1.0, 0.0, 0.0))
        axis = axis / np.linalg.norm(axis)
        placement = se3(_rpy(*vector(joint.rpy)), vector(joint.xyz))
        kind = (pin.JointModelRevoluteUnaligned(axis) if joint.type != "prismatic"
                else pin.JointModelPrismaticUnaligned(axis))
        index = model.addJoint(joint_of[body.parent.text], kind, placement, body.name.text)
        joint_of[body.name.text] = index
        coordinates.append(joint.coordinate.text)
        mass = value(body.mass)
        com = vector(body.com)
        tensor = inertia_tensor(body.inertia, value) if body.inertia else np.zeros((3, 3))
        if body.inertia_about == "origin":
            tensor = tensor - mass * (com @ com * np.eye(3) - np.outer(com, com))
        model.appendBodyToJoint(index, pin.Inertia(mass, com, tensor), se3())
    model.gravity.linear = np.array([value(e) for e in spec.gravity] + [0.0] * (3 - len(spec.gravity)))
    constraints = []
    for constraint in spec.constraints:
        if constraint.kind != "loop":
            raise AssertionError("pinocchio_mechanism: loops only")
        a, b = constraint.loop
        constraints.append(pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, joint_of[a.body.text], se3(translation=vector(a.point)),
            joint_of[b.body.text], se3(translation=vector(b.point)), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
    order = [coordinates.index(c.text) for c in spec.coordinates]
    return model, constraints, order
