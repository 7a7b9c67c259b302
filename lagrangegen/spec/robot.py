"""A description that starts from a URDF (`urdf: PATH`) and adds to or overrides it:

    name: arm                       # default: the robot's name, made an identifier
    urdf: ur5_robot.urdf            # relative to this description
    parameters: {g: 9.81, J_m: 1e-4}
    gravity: [0, 0, -g]             # default: (0, 0, -g), g = 9.81
    base: floating                  # the root link on a free-flyer (default: fixed to the world)
    root: base_link                 # a sub-tree: from this link (fixed where it is at zero angles)
    tip: [wrist_3_link]             # ... to these links (default: everything below the root)
    motors: {shoulder_pan_joint: {inertia: J_m, ratio: 100}}   # rotor inertia reflected: ratio^2 J
    damping: {shoulder_pan_joint: 0.5}                         # viscous, per joint (default: <dynamics>)
    coulomb: {shoulder_pan_joint: 0.1}                         # dry friction, per joint
    coulomb_smoothing: {shoulder_pan_joint: 0.01}              # fc tanh(q'/0.01) instead of fc sign(q')
    symbolic: [wrist_3_link]        # these links' inertial parameters become parameters
    right_angles: true              # rpy angles written as rounded right angles read as exact ones

Joints are named by their coordinates (the joint's name made an identifier), links by their
bodies' names (the link's name made an identifier). A symbolic link's parameters are
m_LINK, cx_LINK, cy_LINK, cz_LINK (the centre of mass in the inertial frame) and Ixx_LINK, Iyy_LINK,
Izz_LINK, Ixy_LINK, Ixz_LINK, Iyz_LINK, their defaults the URDF's numbers.
"""

from __future__ import annotations

import os
import stat
from dataclasses import replace
from pathlib import Path

import yaml

from lagrangegen.errors import SpecError
from lagrangegen.spec.schema import DamperSpec, Expr, Name, ParameterSpec, Spec, location, validate
from lagrangegen.spec.source import read_file

INERTIAL_NAMES = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")


def robot_description(reader, top: dict, digest: str, right_angles: bool) -> Spec:
    """The description `top` (YAML nodes by key, read by schema._Reader) of a robot from a URDF;
    `right_angles` (--right-angles) or the key `right_angles: true` reads rounded right angles as
    exact ones."""
    from lagrangegen.spec.urdf import load_urdf

    file = Path(reader.path).parent / reader.text(top["urdf"], "urdf")
    try:
        mode = os.stat(file).st_mode
    except OSError as error:
        reader.fail(top["urdf"], f"urdf: there is no file {str(file)!r}" if isinstance(error, FileNotFoundError)
                    else f"urdf: cannot read {str(file)!r}: {error.strerror}")
    if not stat.S_ISREG(mode):
        what = "a FIFO" if stat.S_ISFIFO(mode) else "a folder" if stat.S_ISDIR(mode) else "a device or socket"
        reader.fail(top["urdf"], f"urdf: {str(file)!r} is {what}, not a regular file")
    if "right_angles" in top:
        right_angles = right_angles or reader.boolean(top["right_angles"], "right_angles")
    root = reader.name_reference(top["root"], "root") if "root" in top else None
    tips = ()
    if "tip" in top:
        node = top["tip"]
        items = reader.sequence(node, "tip") if isinstance(node, yaml.SequenceNode) else [node]
        tips = tuple(reader.name_reference(item, "tip") for item in items)
    floating = False
    if "base" in top:
        base = reader.text(top["base"], "base")
        if base not in ("floating", "fixed"):
            reader.fail(top["base"], f"base must be floating (a free-flyer, contract section 7) or fixed, not {base!r}")
        if base == "floating" and root is not None:
            reader.fail(top["base"], "base: floating moves the robot's own root link: give no root")
        floating = base == "floating"
    data, read = read_file(file, str(file))
    robot = load_urdf(file, right_angles, root, tips, data, floating)
    coordinates = {c.text for c in robot.coordinates}

    def per_joint(key: str) -> dict:
        entries = reader.entries(top[key], key) if key in top else {}
        for text, (key_node, _) in entries.items():
            if text not in coordinates:
                reader.fail(key_node, f"{key}: {text!r} is not a moving joint of the robot (its coordinates: "
                                      f"{', '.join(sorted(coordinates))})")
        return entries

    parameters = {p.name.text: p for p in robot.parameters}
    for p in reader.parameters(top["parameters"]) if "parameters" in top else ():
        parameters[p.name.text] = p
    bodies = list(robot.bodies)
    if "symbolic" in top:
        by_name = {b.name.text: k for k, b in enumerate(bodies)}
        listed: dict[str, Name] = {}
        for item in reader.sequence(top["symbolic"], "symbolic"):
            name = reader.name_reference(item, "symbolic")
            if name.text not in by_name:
                raise SpecError(name.where, f"symbolic: {name.text!r} is not a link of the robot")
            if name.text in listed:
                raise SpecError(name.where, f"symbolic: {name.text!r} is listed twice (first at line "
                                            f"{listed[name.text].where.line})")
            listed[name.text] = name
            body, new = _symbolic(bodies[by_name[name.text]], name.where)
            bodies[by_name[name.text]] = body
            for parameter in new:
                parameters.setdefault(parameter.name.text, parameter)

    on_joint = {b.joint.coordinate.text: k for k, b in enumerate(bodies) if b.joint.coordinate is not None}
    for text, (_, value) in per_joint("motors").items():  # a rotor on the joint, turning at ratio q'
        k = on_joint[text]
        bodies[k] = replace(bodies[k], joint=replace(bodies[k].joint, motor=reader.motor(value, f"motors: {text!r}")))

    dampers = {d.on.text: d for d in robot.dampers}
    for key, field in (("damping", "coefficient"), ("coulomb", "coulomb"), ("coulomb_smoothing", "coulomb_smoothing")):
        for text, (key_node, value) in per_joint(key).items():
            expr = reader.expr(value, f"{key} of {text!r}")
            damper = dampers.get(text, DamperSpec(None, Expr(text, expr.where)))
            if field == "coulomb_smoothing" and damper.coulomb is None:
                reader.fail(key_node, f"coulomb_smoothing: joint {text!r} has no Coulomb friction (coulomb: or the "
                                      "URDF's <dynamics friction>) to smooth")
            dampers[text] = replace(damper, **{field: expr})
    gravity = robot.gravity, robot.gravity_where
    if "gravity" in top:
        gravity = reader.exprs(top["gravity"], "gravity", (3,)), location(reader.path, top["gravity"])
    spec = replace(robot, path=reader.path, digest=digest,
                   name=reader.system_name(top["name"]) if "name" in top else robot.name,
                   description=(reader.text(top["description"], "description") if "description" in top
                                else robot.description),
                   parameters=tuple(parameters.values()), bodies=tuple(bodies),
                   dampers=tuple(dampers.values()), gravity=gravity[0], gravity_where=gravity[1],
                   files=(read,), frames=reader.frames(top["frames"]) if "frames" in top else (),
                   # after the joint torques: forces and torques on links (contact forces at the feet)
                   inputs=robot.inputs + (reader.inputs(top["inputs"]) if "inputs" in top else ()))
    spec = validate(reader.with_functions(top, reader.with_constraints(top, spec)))
    return replace(spec, units=reader.units(top["units"], spec)) if "units" in top else spec


def _symbolic(body, where):
    """The body with its mass, com and inertia as parameters (defaults: its numbers)."""
    link = body.name.text
    new = []

    def numbers(exprs) -> list[float]:
        try:
            return [float(e.text) for e in exprs]
        except ValueError:
            raise SpecError(exprs[0].where, f"symbolic: link {link!r} has an inertial value that is no number") from None

    def named(prefix: str, value: float) -> Expr:
        new.append(ParameterSpec(Name(f"{prefix}_{link}", where), value))
        return Expr(f"{prefix}_{link}", where)

    mass = named("m", numbers([body.mass])[0]) if body.mass is not None else None
    com = tuple(named(p, v) for p, v in zip(("cx", "cy", "cz"), numbers(body.com))) if body.com else None
    inertia = (tuple(named(p, v) for p, v in zip(INERTIAL_NAMES, numbers(body.inertia))) if body.inertia else None)
    return replace(body, mass=mass, com=com, inertia=inertia), new
