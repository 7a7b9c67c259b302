"""URDF robots (issue 12, deliverables 2 and 3, first part): read with defusedxml into bodies on
joints, and compared with Pinocchio's own parser (`pin.buildModelFromUrdf`, mimic joints
included) on the robots of example-robot-data: D, C, G and inverse dynamics at random states;
and hostile or malformed files refused, located, with nothing read from outside the file."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import LONG, sweep
from generated import CModel, import_python
from lagrangegen.check import check
from lagrangegen.derivation import derive_for_code, derive_for_people
from lagrangegen.errors import SpecError
from lagrangegen.examples import pinocchio_frame, robots_folder
from lagrangegen.spec.urdf import right_angle
from lagrangegen.spec import load_spec

pin = pytest.importorskip("pinocchio")


def _robots_folder() -> str:
    folder = robots_folder()
    if folder is not None:
        return str(folder)
    if os.environ.get("CI"):
        pytest.fail("example-robot-data is missing in CI: the test extra must install it")
    pytest.skip("example-robot-data is not installed")


ROBOTS = ["ur_description/urdf/ur5_robot.urdf", "ur_description/urdf/ur3_robot.urdf",
          "double_pendulum_description/urdf/double_pendulum.urdf", "xarm_description/urdf/xarm7.urdf",
          "z1_description/urdf/z1.urdf", "panda_description/urdf/panda.urdf",  # a mimic joint
          "so_arm_description/urdf/so100.urdf",  # a joint and a link both named "gripper"
          "allegro_hand_description/urdf/allegro_right_hand.urdf", "baxter_description/urdf/baxter.urdf"]  # trees


@pytest.mark.parametrize("robot", sweep(ROBOTS, left_out={"ur3_robot", "xarm7", "z1", "baxter"}),
                         ids=lambda r: os.path.basename(r))
def test_urdf_robot_against_pinocchio(robot, tmp_path):
    path = os.path.join(_robots_folder(), robot)
    compare_with_pinocchio(path, pin.buildModelFromUrdf(path, mimic=True),
                           derive_for_code(load_spec(path)), tmp_path)


def _every_robot() -> list[str]:
    folder = robots_folder()
    return [] if folder is None else sorted(str(p.relative_to(folder)) for p in folder.rglob("*.urdf"))


@pytest.mark.skipif(not os.environ.get("LAGRANGEGEN_EVERY_ROBOT"),
                    reason="every URDF of example-robot-data (69, up to 101 joints: five minutes): "
                           "LAGRANGEGEN_EVERY_ROBOT=1 runs them")
@pytest.mark.parametrize("robot", _every_robot())
def test_every_robot_of_example_robot_data(robot, tmp_path):
    """What Pinocchio reads, we read and agree with; what we refuse, Pinocchio cannot build or
    finds no moving joint in (Romeo's and the Talos's mimic joints follow joints Pinocchio's
    parser has not reached yet: it refuses them, we derive them, and check finds them sound)."""
    path = os.path.join(_robots_folder(), robot)
    try:
        reference = pin.buildModelFromUrdf(path, mimic=True)
    except ValueError:
        reference = None
    try:
        spec = load_spec(path)
    except SpecError as error:
        assert reference is None or reference.nv == 0, error
        return
    if reference is None:  # D singular is allowed: Romeo's hands turn massless fingers (check says so)
        failed = [f for f in check(derive_for_people(spec)).findings if not f.ok]
        assert all(f.name.startswith("D positive definite") and "D is singular" in f.detail for f in failed), failed
        return
    compare_with_pinocchio(path, reference, derive_for_code(spec), tmp_path)


def test_urdf_angles_are_read_as_written_and_right_angles_are_an_option(tmp_path):
    """By default the xArm7's 1.5708 is 1.5708, as Pinocchio reads it; --right-angles reads it as
    pi/2, and the equations then differ from the file's by about 1e-6 (1.5708 - pi/2), said in a
    note; without the option a note says what the option would do."""
    path = os.path.join(_robots_folder(), "xarm_description/urdf/xarm7.urdf")
    literal = pin.buildModelFromUrdf(path)
    spec = load_spec(path)
    compare_with_pinocchio(path, literal, derive_for_code(spec), tmp_path)
    assert len(spec.notes) == 1 and "read as written; --right-angles" in spec.notes[0] and "1.5708" in spec.notes[0]
    right = load_spec(path, right_angles=True)
    assert "--right-angles read" in right.notes[0] and "at most 3.7e-06 rad" in right.notes[0], right.notes
    with pytest.raises(AssertionError):
        compare_with_pinocchio(path, literal, derive_for_code(right), tmp_path / "right")


@pytest.mark.parametrize("written, read", [
    ("1.5708", "1*pi/2"), ("-1.5708", "-1*pi/2"), ("1.57079632679", "1*pi/2"), ("3.14159265359", "2*pi/2"),
    ("1.57079633", "1*pi/2"), ("4.71239", "3*pi/2"), ("1.5707963267948966", "1*pi/2"),
    ("3.1415", "3.1415"),  # not pi rounded (3.1416 is)
    ("1.571", "1.571"), ("1.6", "1.6"),  # fewer than 4 decimals: meant as written
    ("0.7854", "0.7854"), ("0", "0"), ("1e0", "1e0"), ("2.0", "2.0")])
def test_right_angles_as_written(written, read):
    assert right_angle(written) == read


def agrees(ours, theirs, tolerance=1e-12) -> bool:
    """Equal to `tolerance` relative to the larger entry (1e-12 of a 7-joint arm's D is far below
    the 2.9e-5 that reading 1.5708 as pi/2 made: issue 23)."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    return ours.shape == theirs.shape and np.abs(ours - theirs).max() <= tolerance * max(1.0, np.abs(theirs).max())


def compare_with_pinocchio(path, reference, equations, folder):
    """The equations of the URDF at `path` against Pinocchio's model of the same file, to 1e-12."""
    os.makedirs(folder, exist_ok=True)
    data = reference.createData()
    module = import_python(equations, folder)
    assert list(module.COORDINATES) == [re.sub(r"[^A-Za-z0-9_]", "_", reference.names[j])
                                        for j in range(1, reference.njoints) if reference.joints[j].nv == 1
                                        ][:len(module.COORDINATES)]
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, qd, qdd = (rng.uniform(-1.5, 1.5, reference.nv) for _ in range(3))
        q_pin = pin.integrate(reference, pin.neutral(reference), q)  # (cos, sin) for continuous joints
        D = pin.crba(reference, data, q_pin)
        D = np.triu(D) + np.triu(D, 1).T
        assert agrees(module.D(q), D)
        if "<mimic" not in open(path).read():
            assert agrees(module.C(q, qd), pin.computeCoriolisMatrix(reference, data, q_pin, qd))
        else:  # Pinocchio's Coriolis matrix is not the Christoffel one with mimic joints (not even C q'
            # agrees with its rnea there): dD/dt - 2C skew instead, and C q' through rnea below
            h = 1e-6
            D_dot = sum((module.D(q + h * e) - module.D(q - h * e)) / (2 * h) * v for e, v in zip(np.eye(len(q)), qd))
            N = D_dot - 2 * module.C(q, qd)
            assert np.abs(N + N.T).max() < 1e-7
        assert agrees(module.G(q), pin.computeGeneralizedGravity(reference, data, q_pin))
        tau = module.inverse_dynamics(q, qd, qdd) - module.F(q, qd)  # Pinocchio's rnea has no friction
        assert agrees(tau, pin.rnea(reference, data, q_pin, qd, qdd))
        leaf_frames_agree(module, reference, data, q, q_pin, qd)


def leaf_frames_agree(module, reference, data, q, q_pin, qd) -> None:
    """The frames the generated module has by default (one per leaf link, named as the link)
    against Pinocchio's frames of those links."""
    links = {re.sub(r"[^A-Za-z0-9_]", "_", f.name): f.name for f in reference.frames if f.type == pin.FrameType.BODY}
    assert module.FRAMES and set(module.FRAMES) <= set(links)
    for frame in module.FRAMES:
        expected = pinocchio_frame(reference, data, q_pin, qd, links[frame])
        ours = (*getattr(module, f"frame_{frame}")(q), getattr(module, f"jacobian_{frame}")(q),
                getattr(module, f"jacobian_dot_qd_{frame}")(q, qd))
        for got, want in zip(ours, expected):
            assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (frame, np.abs(got - want).max())


_ARM = """<?xml version="1.0"?>
<robot name="two-link arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0.002" izz="0.03"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0.1 0 0"/><mass value="0.7"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial></link>
  <link name="tool"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><dynamics damping="0.3" friction="0.05"/>
    <limit effort="1" velocity="1" lower="-3" upper="3"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.4" rpy="0 1.5707963267948966 0"/><axis xyz="1 0 0"/>
    <limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
  <joint name="wrist" type="fixed"><parent link="lower"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>
</robot>
"""


def test_a_small_urdf_of_every_joint_type(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(_ARM)
    spec = load_spec(path)
    assert spec.name.text == "two_link_arm" and [c.text for c in spec.coordinates] == ["shoulder", "slide"]
    reference = pin.buildModelFromUrdf(str(path))
    data = reference.createData()
    module = import_python(derive_for_code(spec), tmp_path)
    q, qd = np.array([0.3, 0.05]), np.array([0.7, -0.2])
    assert np.allclose(module.D(q), pin.crba(reference, data, q), atol=1e-12)
    assert np.allclose(module.G(q), pin.computeGeneralizedGravity(reference, data, q), atol=1e-12)
    assert np.allclose(module.F(q, qd), [0.3 * 0.7 + 0.05, 0.0])  # the joint's <dynamics damping friction>


# joint c mimics b, which mimics a; f is fixed
_MIMICS = """<robot name="r">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <joint name="a" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit effort="1" velocity="1" lower="-9" upper="9"/></joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <limit effort="1" velocity="1" lower="-9" upper="9"/>
    <mimic joint="a" multiplier="2" offset="0.1"/></joint>
  <joint name="c" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="1 0 0"/>
    <limit effort="1" velocity="1" lower="-9" upper="9"/>
    <mimic joint="b" multiplier="-3" offset="0.5"/></joint>
  <joint name="f" type="fixed"><parent link="l3"/><child link="l4"/></joint>
</robot>
"""


def test_a_mimic_joint_may_follow_a_mimic_joint(tmp_path):
    """c = -3 b + 0.5 with b = 2 a + 0.1: c turns by -6 a + 0.2, as if it followed a directly
    (Pinocchio's parser takes only the direct form, so it is the reference)."""
    heavy = _MIMICS
    for i in (1, 2, 3):
        heavy = heavy.replace(f'<link name="l{i}"/>', f'<link name="l{i}"><inertial><origin xyz="0.1 0.2 0.3"/>'
                              f'<mass value="{i}"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>'
                              '</inertial></link>')
    chained, direct = tmp_path / "chained.urdf", tmp_path / "direct.urdf"
    chained.write_text(heavy)
    direct.write_text(heavy.replace('<mimic joint="b" multiplier="-3" offset="0.5"/>',
                                    '<mimic joint="a" multiplier="-6" offset="0.2"/>'))
    module = import_python(derive_for_code(load_spec(chained)), tmp_path)
    reference = pin.buildModelFromUrdf(str(direct), mimic=True)
    data = reference.createData()
    q, qd, qdd = np.array([0.7]), np.array([-1.3]), np.array([0.4])
    q_pin = pin.integrate(reference, pin.neutral(reference), q)
    assert list(module.COORDINATES) == ["a"]
    assert np.allclose(module.inverse_dynamics(q, qd, qdd), pin.rnea(reference, data, q_pin, qd, qdd), atol=1e-12)


def test_coordinates_keep_their_joints_names_when_a_link_has_the_same_name(tmp_path):
    """The SO-100 arm's joint and link are both "gripper": the coordinate (what users index
    states and inputs by) stays "gripper", the link's body and default frame become "gripper_"."""
    path = tmp_path / "arm.urdf"
    path.write_text(_ARM.replace('"tool"', '"shoulder"').replace('"lower"', '"slide"'))
    spec = load_spec(path)
    assert [c.text for c in spec.coordinates] == ["shoulder", "slide"]
    assert [i.name.text for i in spec.inputs] == ["tau_shoulder", "tau_slide"]
    assert {b.name.text for b in spec.bodies} == {"base", "upper", "slide_", "shoulder_"}
    module = import_python(derive_for_code(spec), tmp_path)
    assert list(module.FRAMES) == ["shoulder_"]


@pytest.mark.parametrize("text, line, message", [
    ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">]>\n<robot name="r">&a;</robot>\n', 2, "not allowed"),
    ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a SYSTEM "file:///etc/passwd">]>\n<robot name="r">&a;</robot>\n', 2,
     "not allowed"),
    ('<robot name="r">\n  <link name="a"/>\n  <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>\n'
     '</robot>\n', 3, "child link 'b' is not a <link>"),
    ('<robot name="r">\n  <link name="a"/><link name="b"/>\n  <joint name="j" type="revolute"><parent link="a"/>'
     '<child link="b"/></joint>\n  <joint name="k" type="revolute"><parent link="b"/><child link="a"/></joint>\n</robot>\n',
     1, "one root link, not 0"),
    ('<robot name="r">\n  <link name="a"/><link name="b"/><link name="c"/>\n  <joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/></joint>\n</robot>\n', 1, "one root link, not 2"),
    ('<robot name="r">\n  <link name="a"/><link name="b"/>\n  <joint name="j" type="revolute"><parent link="a"/>'
     '<child link="b"/><axis xyz="0 0 0"/></joint>\n</robot>\n', 3, "the axis is zero"),
    ('<robot name="r">\n  <link name="a"/>\n  <link name="b"><inertial><mass value="-1"/></inertial></link>\n'
     '  <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>\n</robot>\n', 3, "mass is negative"),
    ('<robot name="r">\n  <link name="a"/><link name="b"/><link name="c"/>\n  <joint name="j" type="revolute"><parent link="a"/>'
     '<child link="b"/></joint>\n  <joint name="f" type="floating"><parent link="b"/><child link="c"/></joint>\n</robot>\n',
     4, "a floating joint goes from the root link"),
    ('<robot name="r">\n  <link name="a"/>\n  <link name="b"/>\n  <joint name="j" type="planar"><parent link="a"/>'
     '<child link="b"/></joint>\n</robot>\n', 4, "planar joints are not supported"),
    ('<robot name="r">\n  <link name="a">\n</robot>\n', 3, "XML syntax error"),
    ('<?xml version="1.0"?>\n<robot name="r">\n  <!-- ur3.urdf of example-robot-data, all of it -->\n</robot>\n', 2,
     "the robot has no <link>"),
    *[(_MIMICS.replace(before, after), line, message) for before, after, line, message in [
        ('"b" mult', '"index_q1" mult', 10, "'c' mimics 'index_q1', which is not a joint of the robot"),  # (as in
        # alex_psyonic_hands.urdf)
        ('"b" mult', '"f" mult', 10, "'c' mimics 'f', which is a fixed joint"),
        ('"a" mult', '"c" mult', 10, "the mimic joints b -> c -> b follow each other in a cycle")]],
])
def test_hostile_and_malformed_urdf_is_located(text, line, message, tmp_path, run_cli):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    out = tmp_path / "out"
    status, _, err = run_cli("derive", path, "--format", "c", "--output", f"{out}/")
    assert status == 2 and message in err and re.match(re.escape(str(path)) + f":{line}:\\d+: ", err), err
    assert not out.exists()


def test_a_huge_urdf_is_refused(tmp_path, run_cli):
    path = tmp_path / "huge.urdf"
    path.write_text("<robot name='r'>" + "<link name='l'/>" * 80_000 + "</robot>")
    status, _, err = run_cli("check", path)
    assert status == 2 and "limit" in err, err


@st.composite
def random_tree(draw) -> str:
    """A URDF tree of 2 to 6 links: random parents (branches), joint types, axes, origins and
    inertial parameters (a positive definite inertia, rotated by its own rpy)."""
    count = draw(st.integers(2, 6))
    number = lambda low, high: draw(st.floats(low, high, allow_nan=False, allow_infinity=False))
    triple = lambda low, high: " ".join(f"{number(low, high):.4f}" for _ in range(3))
    lines = ['<robot name="random_tree">', '  <link name="base"/>']
    for k in range(1, count + 1):
        ixx, iyy, izz = (number(0.01, 0.2) for _ in range(3))
        lines.append(f'  <link name="l{k}"><inertial><origin xyz="{triple(-0.2, 0.2)}" rpy="{triple(-3, 3)}"/>'
                     f'<mass value="{number(0.1, 3):.4f}"/><inertia ixx="{ixx:.4f}" ixy="{number(-.004, .004):.4f}" '
                     f'ixz="0.001" iyy="{iyy:.4f}" iyz="{number(-.004, .004):.4f}" izz="{izz:.4f}"/></inertial></link>')
    for k in range(1, count + 1):
        parent = "base" if k == 1 else draw(st.sampled_from(["base"] + [f"l{j}" for j in range(1, k)]))
        kind = draw(st.sampled_from(["revolute", "continuous", "prismatic", "fixed"]))
        axis = draw(st.sampled_from(["1 0 0", "0 1 0", "0 0 1", "0 0 -1", "1 1 0", "0.3 -0.5 0.8"]))
        limit = '<limit effort="1" velocity="1" lower="-3" upper="3"/>' if kind in ("revolute", "prismatic") else ""
        lines.append(f'  <joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/>'
                     f'<origin xyz="{triple(-0.5, 0.5)}" rpy="{triple(-3, 3)}"/><axis xyz="{axis}"/>{limit}</joint>')
    return "\n".join(lines + ["</robot>"]) + "\n"


@settings(max_examples=500 if LONG else 3, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(text=random_tree())
def test_random_urdf_trees_against_pinocchio(text, tmp_path_factory):
    folder = tmp_path_factory.mktemp("tree")
    path = folder / "random_tree.urdf"
    path.write_text(text)
    (folder / "pinocchio").mkdir()
    reference = pin.buildModelFromUrdf(str(path))
    if reference.nv == 0:
        return  # every joint fixed: nothing moves
    data = reference.createData()
    equations = derive_for_code(load_spec(path))
    module = import_python(equations, folder)
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, reference.nv) for _ in range(3))
    q_pin = pin.integrate(reference, pin.neutral(reference), q)
    D = pin.crba(reference, data, q_pin)
    assert np.allclose(module.D(q), np.triu(D) + np.triu(D, 1).T, atol=1e-10)
    assert np.allclose(module.C(q, qd), pin.computeCoriolisMatrix(reference, data, q_pin, qd), atol=1e-10)
    assert np.allclose(module.G(q), pin.computeGeneralizedGravity(reference, data, q_pin), atol=1e-10)
    assert np.allclose(module.inverse_dynamics(q, qd, qdd), pin.rnea(reference, data, q_pin, qd, qdd), atol=1e-9)
    leaf_frames_agree(module, reference, data, q, q_pin, qd)
    # each generated function is the cheaper formulation's (the CSE skipped skips no winner)
    from test_formulations import cheapest_per_function
    for function, (made, each) in cheapest_per_function(equations).items():
        assert made == min(each), (function, made, each)
    # the C forward dynamics factors D along the tree's branches (coordinate_parents): against aba
    c = CModel(equations, folder)
    tau = rng.uniform(-1, 1, reference.nv)
    status, qdd_c = c.call("forward_dynamics", [q, qd, tau + module.F(q, qd)], reference.nv, c.params())
    assert status == 0
    assert np.allclose(qdd_c, pin.aba(reference, data, q_pin, qd, tau), rtol=1e-8, atol=1e-8)


def test_a_hand_factors_its_inertia_matrix_finger_by_finger(tmp_path):
    """The Allegro hand's four fingers hang from the palm: coordinate_parents follows them, so
    the generated C visits no pair of joints on different fingers; its forward dynamics against
    Pinocchio's aba."""
    from lagrangegen.emit.code import coordinate_parents
    path = os.path.join(_robots_folder(), "allegro_hand_description/urdf/allegro_right_hand.urdf")
    equations = derive_for_code(load_spec(path))
    parents = coordinate_parents(equations)
    assert parents.count(-1) == 4 and parents != list(range(-1, len(parents) - 1))
    reference = pin.buildModelFromUrdf(path)
    data = reference.createData()
    c = CModel(equations, tmp_path)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, tau = (rng.uniform(-1, 1, reference.nv) for _ in range(3))
        q_pin = pin.integrate(reference, pin.neutral(reference), q)
        friction = import_python(equations, tmp_path).F(q, qd)
        status, qdd = c.call("forward_dynamics", [q, qd, tau + friction], reference.nv, c.params())
        assert status == 0 and np.allclose(qdd, pin.aba(reference, data, q_pin, qd, tau), rtol=1e-8, atol=1e-8)


UR5_TUNED = """
name: ur5_tuned
urdf: {urdf}
parameters: {{g: 9.81, J_m: 0.0001}}
root: base_link
tip: wrist_2_link
motors: {{shoulder_pan_joint: {{inertia: J_m, ratio: 100}}}}
damping: {{shoulder_pan_joint: 0.5}}
coulomb: {{elbow_joint: 0.1}}
symbolic: [forearm_link]
"""


def test_a_description_from_a_urdf_with_a_sub_tree_motors_friction_and_symbolic_links(tmp_path):
    """`urdf:` in a description: the UR5 from its base to wrist_2 (wrist_3 and the tool dropped),
    a motor's rotor on the first joint, damping and Coulomb friction, the forearm's inertial
    parameters symbolic. Against Pinocchio's model of the URDF cut by hand to the same links,
    with the rotor as armature and the forearm's mass changed."""
    import xml.etree.ElementTree as ET
    source = os.path.join(_robots_folder(), "ur_description/urdf/ur5_robot.urdf")
    description = tmp_path / "ur5_tuned.yaml"
    description.write_text(UR5_TUNED.format(urdf=source))
    equations = derive_for_code(load_spec(description))
    module = import_python(equations, tmp_path)
    assert list(module.COORDINATES) == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                                        "wrist_2_joint"]
    assert module.PARAMETERS["m_forearm_link"] == 2.275  # the URDF's mass, now a parameter
    tree = ET.parse(source)
    robot = tree.getroot()
    dropped = {"wrist_3_link", "ee_link", "tool0"}
    for element in list(robot):
        if (element.tag == "link" and element.get("name") in dropped) or (
                element.tag == "joint" and element.find("child").get("link") in dropped):
            robot.remove(element)
    cut = tmp_path / "ur5_cut.urdf"
    tree.write(cut)
    reference = pin.buildModelFromUrdf(str(cut))
    assert reference.nv == 5
    reference.armature[0] = 100**2 * 0.0001
    forearm = reference.getJointId("elbow_joint")
    heavier = dict(module.PARAMETERS, m_forearm_link=3.0)
    inertia = reference.inertias[forearm]
    reference.inertias[forearm] = pin.Inertia(3.0, inertia.lever, inertia.inertia)
    data = reference.createData()
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, qd = rng.uniform(-1.5, 1.5, (2, 5))
        D = pin.crba(reference, data, q)
        assert np.allclose(module.D(q, heavier), np.triu(D) + np.triu(D, 1).T, atol=1e-10)
        assert np.allclose(module.C(q, qd, heavier), pin.computeCoriolisMatrix(reference, data, q, qd), atol=1e-10)
        assert np.allclose(module.G(q, heavier), pin.computeGeneralizedGravity(reference, data, q), atol=1e-10)
        friction = np.array([0.5 * qd[0], 0, 0.1 * np.sign(qd[2]), 0, 0])
        assert np.allclose(module.F(q, qd), friction, atol=1e-12)
        qdd = rng.uniform(-1, 1, 5)  # the rotor's inertia a parameter of its own in the regressor
        tau = module.inverse_dynamics(q, qd, qdd, heavier)
        assert np.allclose(tau, pin.rnea(reference, data, q, qd, qdd) + friction, atol=1e-10)
        assert np.allclose(module.regressor(q, qd, qdd) @ module.parameter_vector(heavier), tau, atol=1e-10)
    assert "motor_shoulder_pan_joint.J" in module.PARAMETER_VECTOR_NAMES and "other" not in module.PARAMETER_VECTOR_NAMES


@pytest.mark.parametrize("line, message", [
    ("tip: nowhere_link", "'nowhere_link' is not a link of the robot"),
    ("motors: {no_joint: {inertia: 1}}", "'no_joint' is not a moving joint"),
    ("symbolic: [nothing]", "'nothing' is not a link"),
    ("bodies: {}", "unknown key"),
])
def test_bad_urdf_descriptions_are_located(line, message, tmp_path):
    from lagrangegen.errors import SpecError
    source = os.path.join(_robots_folder(), "ur_description/urdf/ur5_robot.urdf")
    description = tmp_path / "bad.yaml"
    description.write_text(f"urdf: {source}\n{line}\n")
    with pytest.raises(SpecError) as error:
        load_spec(description)
    assert message in str(error.value) and error.value.where.line >= 1, str(error.value)


def _deep_chain(links: int, moving: int) -> str:
    """A URDF chain of `links` links, the first `moving` joints revolute, the rest fixed."""
    inertial = '<inertial><mass value="0.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
    parts = [f'<link name="l{i}">{inertial}</link>' for i in range(links)]
    parts += [f'<joint name="j{i}" type="{"continuous" if i <= moving else "fixed"}"><parent link="l{i - 1}"/>'
              f'<child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/></joint>' for i in range(1, links)]
    return '<robot name="deep">\n' + "\n".join(parts) + "\n</robot>\n"


def _carried_chain(links: int) -> str:
    """Three moving links, then `links` massive links on fixed joints, each turned and offset."""
    inertial = ('<inertial><origin xyz="0.02 -0.01 0.03" rpy="0.1 0.2 0.3"/><mass value="0.4"/>'
                '<inertia ixx="0.02" iyy="0.03" izz="0.025" ixy="0.001" ixz="-0.002" iyz="0.003"/></inertial>')
    parts = [f'<link name="l{i}">{inertial}</link>' for i in range(links + 4)]
    axes = ["0 0 1", "0 1 0", "1 0 0"]
    parts += [f'<joint name="j{i}" type="{"revolute" if i <= 3 else "fixed"}"><parent link="l{i - 1}"/><child link="l{i}"/>'
              f'<origin xyz="0.1 0.02 {0.05 * i}" rpy="0.3 {0.1 * i} -0.2"/><axis xyz="{axes[i % 3]}"/>'
              '<limit effort="1" velocity="1" lower="-3" upper="3"/></joint>' for i in range(1, links + 4)]
    return '<robot name="carried">\n' + "\n".join(parts) + "\n</robot>\n"


def test_links_on_fixed_joints_are_merged_into_the_link_that_carries_them(tmp_path):
    """Three moving links carrying 2 or 12 massive links on fixed joints: the same operations in
    every recursive function to 2 % (the recursions see the carriers only, as Pinocchio's model
    does; before, each carried link added its own motion and force: 12 links cost C 3.2 times,
    Baxter's code had 19 % more operations), and the same D, C, G, inverse dynamics and frames as
    Pinocchio's. (The frames differ, and the energy, whose weights are summed body by body.)"""
    from lagrangegen.emit.code import CodeNames, routines
    counts = {}
    for links in (2, 12):
        path = tmp_path / f"carried{links}.urdf"
        path.write_text(_carried_chain(links))
        equations = derive_for_code(load_spec(path))
        counts[links] = {r.name: sum(r.operation_counts()) for r in routines(equations, CodeNames(equations))
                         if "frame" not in r.name and "jacobian_" not in r.name and r.name != "energy"}
        (tmp_path / str(links)).mkdir()
        compare_with_pinocchio(str(path), pin.buildModelFromUrdf(str(path)), equations, tmp_path / str(links))
    assert counts[2].keys() == counts[12].keys() and "inverse_dynamics_derivatives" in counts[2]
    for name, few in counts[2].items():
        assert abs(counts[12][name] - few) <= 0.02 * few, (name, few, counts[12][name])


def test_a_joint_that_moves_no_mass_derives(tmp_path, run_cli):
    """A last link without mass (Romeo's fingers): D is singular, the articulated-body algorithm's
    pivot there is the number 0 once the constants fold; forward dynamics comes from the
    factorization (which says so at run time), and every other function is written."""
    text = _carried_chain(1).replace('<link name="l4">', '<link name="l4_massive">').replace(
        'child link="l4"', 'child link="l4_massive"')
    text = text.replace('<link name="l3">', '<link name="l3" hidden="">', 1)
    massless = re.sub(r'<link name="l3" hidden="">.*?</link>', '<link name="l3"/>', text)
    massless = massless.replace('<joint name="j4" type="fixed"><parent link="l3"/>', '<joint name="j4" type="fixed"><parent link="l0"/>')
    path = tmp_path / "massless.urdf"
    path.write_text(massless)
    for form in ("c", "python"):
        status, _, err = run_cli("derive", path, "--format", form, "--output", f"{tmp_path}/{form}/")
        assert status == 0, err
    assert "forward_dynamics" in (tmp_path / "c" / "carried.c").read_text()


def test_deep_and_motionless_urdfs(tmp_path, run_cli):
    """A chain 1,000 links deep (past Python's recursion limit) derives; more links than a
    description may have bodies, and a robot with no moving joint, are located errors."""
    deep = tmp_path / "deep.urdf"
    deep.write_text(_deep_chain(1000, 2))
    status, _, err = run_cli("derive", deep, "--format", "python", "--output", f"{tmp_path}/deep.py")
    assert status == 0, err
    deep.write_text(_deep_chain(1100, 2))
    status, _, err = run_cli("check", deep)
    assert status == 2 and "1100 links; the limit is 1024" in err, err
    deep.write_text(_deep_chain(5, 0))
    status, _, err = run_cli("check", deep)
    assert status == 2 and "no moving joint" in err and re.match(re.escape(str(deep)) + r":\d+:\d+: ", err), err
