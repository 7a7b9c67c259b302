"""Example systems that the tests and the benchmarks share (as sympy.physics.mechanics' models):
descriptions made by code (planar nR arms, random DH chains, the PUMA with symbolic inertial
parameters), and the same chains as Pinocchio models, the numeric reference (`pip install pin`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lagrangegen.spec import load_spec
from lagrangegen.spec.expressions import parse_expression


def planar_arm(n: int) -> str:
    """A planar nR arm with symbolic parameters, as explicit bodies (relative joint angles)."""
    lines = [f"name: planar{n}r", f"coordinates: [{', '.join(f'q{i}' for i in range(1, n + 1))}]", "parameters:"]
    for i in range(1, n + 1):
        lines += [f"  m{i}: 1.0", f"  l{i}: 1.0", f"  lc{i}: 0.5", f"  I{i}: 0.1"]
    lines += ["  g: 9.81", "gravity: [0, -g]", "inputs:"]
    lines += [f"  tau{i}: q{i}" for i in range(1, n + 1)]
    lines += ["bodies:"]
    x, y, angle = "0", "0", ""
    for i in range(1, n + 1):
        angle = f"q{i}" if i == 1 else f"{angle} + q{i}"
        lines += [f"  link{i}:", f"    mass: m{i}", f"    com: [{x} + lc{i}*cos({angle}), {y} + lc{i}*sin({angle})]",
                  f"    angle: {angle}", f"    inertia: I{i}"]
        x, y = f"{x} + l{i}*cos({angle})", f"{y} + l{i}*sin({angle})"
    return "\n".join(lines) + "\n"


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


def random_chain_description(seed: int, convention: str, links: int = 5) -> str:
    """`links` links (five by default), revolute or prismatic at random, with random lengths, twists of 0 or +-90
    degrees, random masses, centres of mass and full (positive definite) inertia tensors. The
    numbers have few digits: the derivation is exact, and long decimals only make it slower."""
    rng = np.random.default_rng(seed)
    short = lambda x, digits=2: float(round(float(x), digits))
    rows = []
    for i in range(links):
        joint = "prismatic" if rng.random() < 0.4 else "revolute"
        moving = "theta" if joint == "prismatic" else "d"
        alpha = ["0", "pi/2", "-pi/2"][rng.integers(3)]
        off = np.round(rng.uniform(-0.05, 0.05, 3), 3)
        diagonal = np.round(rng.uniform(0.05, 0.2, 3), 2)
        six = [*diagonal, *off]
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
    """Reads the numbers of a DH table (expressions of numbers and pi only)."""

    def value(self, name, where):
        raise AssertionError(f"a robot for Pinocchio has numbers only, not {name}")

    time_derivative = value


def number(expr, default=0.0) -> float:
    return default if expr is None else float(parse_expression(expr, _Constants()))


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def se3(rotation=np.eye(3), translation=(0, 0, 0)):
    import pinocchio as pin
    return pin.SE3(np.asarray(rotation, dtype=float), np.asarray(translation, dtype=float))


def inertia_tensor(values) -> np.ndarray:
    v = [number(e) for e in values]
    if len(v) == 3:
        return np.diag(v)
    if len(v) == 6:
        xx, yy, zz, xy, xz, yz = v
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return np.array(v).reshape(3, 3)


def pinocchio_model(path):
    """Pinocchio's model of the chain in `path`, built from its DH table (an independent reference:
    Pinocchio's own rigid-body algorithms, given the robot as joints and inertias)."""
    import pinocchio as pin

    chain = load_spec(path).chain
    model = pin.Model()
    parent, placement = 0, se3()
    for i, link in enumerate(chain.links):
        a, alpha, offset = number(link.a), number(link.alpha), number(link.offset)
        revolute = link.joint == "revolute"
        fixed = number(link.d) if revolute else number(link.theta)  # d of a revolute, theta of a prismatic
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
        com = np.array([number(e) for e in link.com]) if link.com else np.zeros(3)
        tensor = inertia_tensor(link.inertia) if link.inertia else np.zeros((3, 3))
        body = pin.Inertia(number(link.mass), X.rotation @ com + X.translation, X.rotation @ tensor @ X.rotation.T)
        model.appendBodyToJoint(parent, body, se3())
        if link.motor is not None:
            model.armature[i] = number(link.motor.ratio, 1.0) ** 2 * number(link.motor.inertia)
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
