"""A URDF robot read as a description: its links become bodies on joints (spec.schema.JointSpec),
so that the model stage treats it like any description.

The XML is parsed by defusedxml: no DTD, no entity (internal or external), nothing fetched; the
same size limit as descriptions, and a bound on the elements. Every number keeps the file, line
and column of its element, so that a bad value is a located error like any other.

Coordinates are the non-fixed, non-mimic joints in the order Pinocchio's buildModelFromUrdf
gives them (depth first from the root), named as identifiers; one torque input `tau_<q>` per
coordinate; gravity (0, 0, -g) with g = 9.81; a mimic joint's angle is the definition
multiplier * q + offset of the joint it follows; a joint's <dynamics damping friction> is a
damper on it, viscous and Coulomb.

Numbers are read as urdfdom reads them: each a decimal number, or a located error (no names, no
arithmetic), and the attributes urdfdom requires are required. Angles are read as written (as
Pinocchio, KDL and MuJoCo read them); with `right_angles`, an rpy angle written as a right angle
rounded (1.5708) is read as the exact one, and the spec's notes say which and how far that is.
"""

from __future__ import annotations

import hashlib
import math
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import replace
from decimal import Decimal
from pathlib import Path

import defusedxml
import defusedxml.ElementTree as SafeElementTree

from lagrangegen.errors import Location, SpecError
from lagrangegen.spec.names import name_problem, system_name_problem
from lagrangegen.spec.schema import (DECIMAL, MAX_ENTRIES, BodySpec, DamperSpec, DefinitionSpec, ElementaryRotation, Expr,
                                     InputSpec, JointSpec, Name, ParameterSpec, RotationSpec, Spec, free_flyer_names,
                                     validate)
from lagrangegen.spec.source import MAX_NODES, read_bounded


class _LocatingBuilder(ElementTree.TreeBuilder):
    """A tree builder that notes where each element starts."""

    def __init__(self):
        super().__init__()
        self.parser = None
        self.where: dict = {}

    def start(self, tag, attributes):
        element = super().start(tag, attributes)
        expat = self.parser.parser
        self.where[element] = (expat.CurrentLineNumber, expat.CurrentColumnNumber + 1)
        if len(self.where) > MAX_NODES:
            raise SpecError(None, f"the URDF has more than {MAX_NODES} elements")
        return element


def _made_identifier(text: str, prefix: str) -> str:
    """Characters outside [A-Za-z0-9_] become '_'; a name not starting with a letter gets `prefix`."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    return name if name and name[0].isalpha() else prefix + name


class Identifiers:
    """Declared names made from URDF names (`_made_identifier`), unique: a reserved word, or a name
    that another kind took (a link named as a joint), gets a trailing '_'; two names of one kind
    that would become the same identifier ('a-b' and 'a_b') are a located error naming both, since
    the description's keys (damping: {a_b: ...}) could not tell them apart."""

    def __init__(self, taken: set[str]):
        self.taken = set(taken)
        self.made_from: dict[tuple[str, str], str] = {}  # (kind, identifier) -> the URDF's name

    def __call__(self, text: str, kind: str, where: Location) -> str:
        name = _made_identifier(text, "j")
        while name_problem(name) is not None or name in self.taken:
            other = self.made_from.get((kind, name))
            if other is not None and other != text:
                raise SpecError(where, f"the {kind}s {other!r} and {text!r} both become the name {name!r}: "
                                       "rename one of them in the URDF")
            name += "_"
        self.taken.add(name)
        self.made_from[kind, name] = text
        return name


# pi to 40 digits, for comparing written angles with right angles beyond double precision
_PI = Decimal("3.141592653589793238462643383279502884197")
# A written angle is read as a right angle from this many decimals on (1.5708 is, 1.571 is not).
RIGHT_ANGLE_DECIMALS = 4


def right_angle(text: str) -> str:
    """The angle as written, or "k*pi/2" where the text is a nonzero multiple of pi/2 correctly
    rounded to the decimals it is written with, and has at least RIGHT_ANGLE_DECIMALS of them:
    URDFs write right angles so (1.5708, 1.57079632679, 3.14159265359), and read literally their
    rotations are full of terms of 1e-6 .. 1e-12 that every product carries along (the xArm7's
    D + C + G: 37 % more operations)."""
    number = text.strip()
    if not re.fullmatch(r"[-+]?[0-9]+\.[0-9]+", number):
        return text
    decimals = len(number.split(".")[1])
    if decimals < RIGHT_ANGLE_DECIMALS:
        return text
    value = Decimal(number)
    quarter = int((value / (_PI / 2)).to_integral_value())
    if quarter == 0 or abs(value - quarter * _PI / 2) > Decimal(5) / Decimal(10) ** (decimals + 1):
        return text
    return f"{quarter}*pi/2"


def right_angles_note(shown: str, changed: list[tuple[str, str]], applied: bool) -> str | None:
    """What reading the near-right angles `changed` ((as written, as read)) as exact does: said
    where it was done, and where it could be."""
    if not changed:
        return None
    distance = max(abs(Decimal(written) - int(read.split("*")[0]) * _PI / 2) for written, read in changed)
    examples = ", ".join(sorted({written for written, _ in changed})[:3])
    count = f"{len(changed)} rpy angle{'s' * (len(changed) != 1)}"
    if applied:
        return (f"{shown}: --right-angles read {count} written as rounded right angles ({examples}) as exact "
                f"multiples of pi/2, at most {float(distance):.2g} rad from the file's numbers: the equations "
                "differ from those of the file as written (Pinocchio's, KDL's, MuJoCo's) by about that much")
    return (f"{shown} holds {count} within {float(distance):.2g} rad of a right angle ({examples}): read as "
            "written; --right-angles (or right_angles: true in a description) reads them as exact multiples of "
            "pi/2, which drops the small terms they leave in every product (fewer operations in the generated "
            "code) at the price of that difference from the file")


def load_urdf(path: Path, right_angles: bool = False, root_link=None, tips=(), data: bytes | None = None,
              floating: bool = False) -> Spec:
    """A URDF robot as a description (its bytes `data`, where the caller has read them); angles
    as written, or with `right_angles` rounded right angles as exact ones (`right_angle`). With
    `root_link` and `tips` (Names of links), the sub-tree from that link (held fixed where it is
    at zero joint angles) to those links (default: all below it). `floating`: the root link on a
    free-flyer (model.free_flyer) instead of fixed to the world, as a URDF's own floating joint
    from its root link puts its child."""
    shown = str(path)
    if data is None:
        data = read_bounded(path, shown)
    builder = _LocatingBuilder()
    parser = SafeElementTree.XMLParser(target=builder, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    builder.parser = parser
    try:
        parser.feed(data)
        root = parser.close()
    except ElementTree.ParseError as exc:
        line, column = exc.position
        raise SpecError(Location(shown, line, column + 1), f"XML syntax error: {exc}".split(": line")[0]) from None
    except (defusedxml.DTDForbidden, defusedxml.EntitiesForbidden, defusedxml.ExternalReferenceForbidden) as exc:
        expat = parser.parser
        raise SpecError(Location(shown, expat.CurrentLineNumber, expat.CurrentColumnNumber + 1),
                        f"{type(exc).__name__.replace('Forbidden', '')} not allowed in a URDF (nothing is read from "
                        "outside the file)") from None
    robot = _Robot(shown, builder.where, right_angles)
    spec = robot.spec(root, hashlib.sha256(data).hexdigest(), root_link, tips, floating)
    note = right_angles_note(shown, robot.right_angles_found, right_angles)
    return replace(spec, notes=spec.notes + (note,)) if note else spec


def _sub_tree(order: list[str], child_of: dict, root_link, tips) -> tuple[list[str], set[str]]:
    """(the links of the sub-tree from `root_link` to `tips`, in the same order, with the path
    down to `root_link` first; the links on that path, whose joints are held at zero). Linear in
    the links, without recursion (a URDF may be a chain of thousands)."""
    if root_link is None and not tips:
        return order, set()
    parent = {link: joint.find("parent").get("link") for link, joint in child_of.items()}

    def path_up(link: str) -> list[str]:  # the link and its ancestors, nearest first
        path = [link]
        while path[-1] in parent:
            path.append(parent[path[-1]])
        return path

    for name in ([root_link] if root_link is not None else []) + list(tips):
        if name.text not in parent and name.text != order[0]:
            raise SpecError(name.where, f"{name.text!r} is not a link of the robot")
    top = root_link.text if root_link is not None else order[0]
    below = {top}
    for link in order:  # parents come first in the depth-first order
        if link in parent and parent[link] in below:
            below.add(link)
    if tips:
        kept = {top}
        for tip in tips:
            if tip.text not in below:
                raise SpecError(tip.where, f"link {tip.text!r} is not below the root link {top!r}")
            for link in path_up(tip.text):
                if link == top or link in kept:
                    break
                kept.add(link)
        below = kept
    held = set(path_up(top)) if top != order[0] else set()  # the path from the robot's root
    return [link for link in order if link in below or link in held], held & set(child_of)


def _held(joint):
    """A copy of the joint, fixed at its zero position."""
    copy = ElementTree.Element("joint", dict(joint.attrib, type="fixed"))
    copy.extend(child for child in joint if child.tag != "mimic")
    return copy


class _Robot:
    def __init__(self, shown: str, where: dict, right_angles: bool = False):
        self.shown = shown
        self.where = where
        self.right_angles = right_angles
        self.right_angles_found: list[tuple[str, str]] = []  # (as written, the right angle it rounds)

    def at(self, element) -> Location:
        line, column = self.where.get(element, (1, 1))
        return Location(self.shown, line, column)

    def fail(self, element, message: str):
        raise SpecError(self.at(element), message)

    def number(self, element, attribute: str, default: str | None = None) -> Expr:
        """One number of an element's attribute (required where `default` is None)."""
        text = element.get(attribute, default)
        if text is None:
            self.fail(element, f"<{element.tag}> needs the attribute {attribute}=\"...\" (a number)")
        return self.numbers(element, attribute, 1, text)[0]

    def numbers(self, element, attribute: str, count: int, default: str) -> tuple[Expr, ...]:
        """`count` numbers of an attribute, as urdfdom reads them: decimals, or a located error."""
        text = element.get(attribute, default) if element is not None else default
        parts = text.split()
        if len(parts) != count:
            self.fail(element, f"{attribute} must have {count} number{'s' * (count != 1)}, not {text!r}")
        for part in parts:
            if not DECIMAL.fullmatch(part) or not math.isfinite(float(part)):  # a number, as urdfdom reads one
                self.fail(element, f"{attribute}=\"{text}\": {part!r} is not a number (a URDF holds decimal numbers "
                                   "only: no names, no arithmetic)")
        if attribute == "rpy":
            read = [right_angle(p) for p in parts]
            self.right_angles_found += [(p, r) for p, r in zip(parts, read) if p != r]
            if self.right_angles:
                parts = read
        return tuple(Expr(p, self.at(element) if element is not None else Location(self.shown, 1, 1)) for p in parts)

    def mimicked(self, joint, joints: dict, coordinate_of: dict[str, str]) -> str:
        """A mimic joint's angle as multiplier * q + offset of the coordinate it follows, through
        a chain of mimic joints if it follows one."""
        steps, seen = [], [joint.get("name")]
        while joint.find("mimic") is not None:
            mimic = joint.find("mimic")
            followed = mimic.get("joint")
            if followed not in coordinate_of:
                self.fail(mimic, f"joint {seen[-1]!r} mimics {followed!r}, which is " + (
                    "not a joint of the robot" if followed not in joints else "a fixed joint"
                    if joints[followed].get("type") == "fixed" else "outside the part of the robot described"))
            if followed in seen:
                self.fail(mimic, f"joint {seen[-1]!r} mimics {followed!r}: the mimic joints "
                                 f"{' -> '.join(seen + [followed])} follow each other in a cycle")
            steps.append((self.number(mimic, "multiplier", "1").text, self.number(mimic, "offset", "0").text))
            joint = joints[followed]
            seen.append(followed)
        value = coordinate_of[joint.get("name")]
        for multiplier, offset in reversed(steps):
            value = f"{multiplier}*({value}) + {offset}"
        return value

    def spec(self, root, digest: str, root_link=None, tips=(), floating: bool = False) -> Spec:
        if root.tag != "robot":
            self.fail(root, f"the root element must be <robot>, not <{root.tag}>")
        name = _made_identifier(root.get("name") or "robot", "robot_")
        problem = system_name_problem(name) or name_problem(name)
        if problem:
            self.fail(root, f"robot name: {problem}")
        identifier = Identifiers({"g", "world", name})  # "world" is the parent of the root link

        links = {}
        if len(root.findall("link")) > MAX_ENTRIES["bodies"]:
            self.fail(root.findall("link")[MAX_ENTRIES["bodies"]],
                      f"the robot has {len(root.findall('link'))} links; the limit is {MAX_ENTRIES['bodies']}")
        for link in root.findall("link"):
            if not link.get("name"):
                self.fail(link, "a <link> needs a name")
            if link.get("name") in links:
                self.fail(link, f"link {link.get('name')!r} appears twice")
            links[link.get("name")] = link
        joints, child_of = {}, {}
        for joint in root.findall("joint"):
            joint_name = joint.get("name")
            if not joint_name:
                self.fail(joint, "a <joint> needs a name")
            if joint_name in joints:
                self.fail(joint, f"joint {joint_name!r} appears twice")
            kind = joint.get("type")
            if kind == "planar":
                self.fail(joint, f"joint {joint_name!r}: planar joints are not supported yet")
            if kind not in ("revolute", "continuous", "prismatic", "fixed", "floating"):
                self.fail(joint, f"joint {joint_name!r}: unknown type {kind!r}")
            for end in ("parent", "child"):
                element = joint.find(end)
                if element is None or element.get("link") not in links:
                    self.fail(element if element is not None else joint,
                              f"joint {joint_name!r}: its {end} link {None if element is None else element.get('link')!r}"
                              " is not a <link> of the robot")
            child = joint.find("child").get("link")
            if child in child_of:
                self.fail(joint, f"link {child!r} is the child of two joints ({child_of[child].get('name')!r} too)")
            child_of[child] = joint
            joints[joint_name] = joint
        if not links:
            self.fail(root, "the robot has no <link>: nothing to derive")
        roots = [n for n in links if n not in child_of]
        if len(roots) != 1:
            self.fail(root, f"the robot must have one root link, not {len(roots)}" + (f" ({', '.join(roots)})" if roots else
                                                                                       " (the joints form a cycle)"))
        children: dict[str, list] = {n: [] for n in links}
        for joint in sorted(joints.values(), key=lambda j: j.get("name")):  # urdfdom keeps joints by name
            children[joint.find("parent").get("link")].append(joint)

        # depth first from the root, as Pinocchio's URDF parser visits the tree
        order, stack = [], [roots[0]]
        while stack:
            link_name = stack.pop()
            order.append(link_name)
            stack.extend(j.find("child").get("link") for j in reversed(children[link_name]))
        if len(order) != len(links):
            self.fail(root, "some links are not reachable from the root (a cycle?)")
        free = [j for j in joints.values() if j.get("type") == "floating"]
        if free:  # the floating joint from the root link (often "world") moves its child freely
            if len(free) > 1 or free[0].find("parent").get("link") != roots[0] or root_link is not None:
                self.fail(free[-1], f"joint {free[-1].get('name')!r}: a floating joint goes from the root link to "
                                    "the floating base, once (its other uses are not supported)")
            base = free[0].find("child").get("link")
            order = [link for link in order if link != roots[0]]  # (welded to the world: nothing moves it)
            del child_of[base]
            floating = True
        order, held = _sub_tree(order, child_of, root_link, tips)
        for link in held:
            joint = child_of[link]
            child_of[link] = _held(joint)
            self.where[child_of[link]] = self.where.get(joint, (1, 1))

        # the joints name their coordinates (and mimic angles) first: users index states by joint
        # names, so a link of the same name is the one to get a trailing '_'
        moving = [child_of[n] for n in order[1:] if child_of[n].get("type") != "fixed"]
        coordinate_of = {j.get("name"): identifier(j.get("name"), "joint", self.at(j)) for j in moving}
        coordinates = [Name(coordinate_of[j.get("name")], self.at(j)) for j in moving if j.find("mimic") is None]
        body_names = {n: identifier(n, "link", self.at(links[n])) for n in order}
        definitions, dampers = [], []
        if not coordinates:
            self.fail(root, "the robot has no moving joint (every joint is fixed): nothing to derive")
        for link_name in order[1:]:
            joint = child_of[link_name]
            mimic = joint.find("mimic")
            if joint.get("type") != "fixed" and mimic is not None:
                angle = coordinate_of[joint.get("name")]
                value = self.mimicked(joint, joints, coordinate_of)
                definitions.append(DefinitionSpec(Name(angle, self.at(mimic)), Expr(value, self.at(mimic))))
            dynamics = joint.find("dynamics")
            if dynamics is not None and joint.get("name") in coordinate_of:
                value = lambda key: (None if float(self.number(dynamics, key, "0").text) == 0
                                     else self.number(dynamics, key))
                if value("damping") or value("friction"):  # viscous, and Coulomb friction on the joint
                    dampers.append(DamperSpec(value("damping"), Expr(coordinate_of[joint.get("name")], self.at(dynamics)),
                                              value("friction")))
        bodies = [self.body(link_name, links[link_name], body_names, child_of.get(link_name), coordinate_of, floating)
                  for link_name in order]
        where = self.at(root)
        return validate(Spec(
            path=self.shown, digest=digest, name=Name(name, where), description=f"URDF robot {root.get('name', '')}",
            coordinates=tuple(coordinates), parameters=(ParameterSpec(Name("g", where), 9.81),),
            inputs=tuple(InputSpec(Name(identifier(f"tau_{c.text}", "input", c.where), c.where), Expr(c.text, c.where))
                         for c in coordinates),
            gravity=(Expr("0", where), Expr("0", where), Expr("-g", where)), gravity_where=where,
            definitions=tuple(definitions), bodies=tuple(bodies), gears=(), springs=(), dampers=tuple(dampers),
            potential=(), kinetic=(),
        ))

    def body(self, link_name: str, link, body_names: dict, joint, coordinate_of: dict, floating: bool = False) -> BodySpec:
        where = self.at(link)
        inertial = link.find("inertial")
        mass = com = rotation = inertia = None
        if inertial is not None:
            mass_element = inertial.find("mass")
            if mass_element is not None:
                mass = self.number(mass_element, "value")
                if float(mass.text) < 0:
                    self.fail(mass_element, f"link {link_name!r}: the mass is negative")
            origin = inertial.find("origin")
            com = self.numbers(origin, "xyz", 3, "0 0 0")
            roll, pitch, yaw = self.numbers(origin, "rpy", 3, "0 0 0")
            if any(e.text.strip() not in ("0", "0.0", "0.") for e in (roll, pitch, yaw)):
                rotation = RotationSpec(tuple(ElementaryRotation(a, e) for a, e in (("z", yaw), ("y", pitch), ("x", roll))),
                                        None, self.at(origin))
            tensor = inertial.find("inertia")
            if tensor is not None:
                inertia = tuple(self.number(tensor, k) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
        if joint is None:  # the root link: fixed to the world, or on a free-flyer
            fixed = JointSpec(where, "fixed", None, None, None, None)
            free = JointSpec(where, "free", None, None, None, None,
                             coordinates=tuple(Name(n, where) for n in free_flyer_names(body_names[link_name])))
            return BodySpec(Name(body_names[link_name], where), None, mass, com, None, rotation, inertia,
                            where if inertia else None, Name("world", where), free if floating else fixed)
        origin = joint.find("origin")
        kind = {"continuous": "revolute"}.get(joint.get("type"), joint.get("type"))
        axis = joint.find("axis")
        spec_joint = JointSpec(
            where=self.at(joint), type=kind,
            coordinate=(Name(coordinate_of[joint.get("name")], self.at(joint)) if kind != "fixed" else None),
            axis=self.numbers(axis, "xyz", 3, "1 0 0") if kind != "fixed" else None,
            xyz=self.numbers(origin, "xyz", 3, "0 0 0"), rpy=self.numbers(origin, "rpy", 3, "0 0 0"))
        parent = joint.find("parent").get("link")
        return BodySpec(Name(body_names[link_name], where), None, mass, com, None, rotation, inertia,
                        where if inertia else None, Name(body_names[parent], self.at(joint.find("parent"))), spec_joint)
