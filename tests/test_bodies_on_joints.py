"""Bodies on joints (issue 12, deliverable 1): a body names its parent and its joint with URDF's
meaning, and gives its com, rotation and inertia in its own frame; no rotation is multiplied out
by hand. Checked against a hand derivation (the Furuta pendulum) and against the same arm given
as a modified-DH chain (the Panda), and for its located errors."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
import yaml

from conftest import SPECS, SWEEP, code_equations_of, equations_of
from generated import import_python
from lagrangegen.derivation import derive, derive_for_code
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
from lagrangegen.trig import canonical

FURUTA = """
name: furuta
coordinates: [q1, q2]
parameters: {m1: 0.3, lc1: 0.1, I1x: 0.0001, I1y: 0.002, I1z: 0.002, L1: 0.2, m2: 0.1, lc2: 0.15,
             Jxx: 0.001, Jyy: 0.001, Jzz: 0.0002, g: 9.81}
gravity: [0, 0, -g]
inputs: {tau: q1}
bodies:
  arm:                      # turns about the vertical
    joint: {type: revolute, coordinate: q1, axis: [0, 0, 1]}
    mass: m1
    com: [lc1, 0, 0]
    inertia: [I1x, I1y, I1z]
  pendulum:                 # hinged at the arm's tip, about the arm's axis; hangs down at q2 = 0
    parent: arm
    joint: {type: continuous, coordinate: q2, axis: [1, 0, 0], origin: {xyz: [L1, 0, 0]}}
    mass: m2
    com: [0, 0, -lc2]
    inertia: [Jxx, Jyy, Jzz]
"""


def _christoffel(D, q, qd):
    n = len(q)
    return sp.Matrix(n, n, lambda k, j: sum(
        (sp.diff(D[k, j], q[i]) + sp.diff(D[k, i], q[j]) - sp.diff(D[i, j], q[k])) / 2 * qd[i] for i in range(n)))


def test_furuta_pendulum_against_the_hand_derivation(write_spec):
    equations = derive(build_model(load_spec(write_spec(FURUTA))))
    model = equations.model
    q1, q2 = model.coordinates
    s = {p.symbol.name: p.symbol for p in model.parameters}
    c2, s2 = sp.cos(q2), sp.sin(q2)
    # By hand: the pendulum's com at Rz(q1) (L1, lc2 sin q2, -lc2 cos q2); its angular velocity in
    # its own axes (q2', q1' sin q2, q1' cos q2); the arm's (0, 0, q1').
    D = sp.Matrix([
        [s["I1z"] + s["m1"] * s["lc1"]**2 + s["m2"] * (s["L1"]**2 + s["lc2"]**2 * s2**2) + s["Jyy"] * s2**2
         + s["Jzz"] * c2**2, s["m2"] * s["L1"] * s["lc2"] * c2],
        [s["m2"] * s["L1"] * s["lc2"] * c2, s["m2"] * s["lc2"]**2 + s["Jxx"]]])
    G = sp.Matrix([0, s["m2"] * s["g"] * s["lc2"] * s2])
    C = _christoffel(D, model.coordinates, model.velocities)
    for derived, hand in ((equations.D, D), (equations.G, G), (equations.C, C), (equations.B, sp.Matrix([1, 0]))):
        assert all(canonical(sp.expand(a - b)) == 0 for a, b in zip(derived, hand)), (derived, hand)


def test_furuta_pendulum_code_equals_the_equations(write_spec, tmp_path):
    path = write_spec(FURUTA)
    expanded = derive(build_model(load_spec(path)))
    recursive = derive(build_model(load_spec(path), expanded=False))
    module = import_python(derive_for_code(load_spec(path)), tmp_path)
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        values = {p.symbol: p.default for p in expanded.model.parameters}
        at = {**values, **dict(zip(expanded.model.coordinates, q)), **dict(zip(expanded.model.velocities, qd))}
        for equations in (expanded, recursive):
            for name in ("D", "C", "G"):
                reference = np.array(getattr(equations, name).xreplace(at), dtype=float).reshape(-1)
                got = getattr(module, name)(q, qd) if name == "C" else getattr(module, name)(q)
                assert np.allclose(np.ravel(got), reference, atol=1e-12), (name, got, reference)


def _panda_on_joints() -> str:
    """The Panda's modified-DH table as bodies on joints: Rx(alpha) Tx(a) Rz(theta) Tz(d) is the
    joint frame at (a, -d sin alpha, d cos alpha) turned by roll alpha, then the turn about z."""
    chain = yaml.safe_load((SPECS / "panda.yaml").read_text())["chain"]
    lines = ["name: panda_on_joints", f"coordinates: [{', '.join(l['coordinate'] for l in chain['links'])}]",
             "parameters: {g: 9.81}", "gravity: [0, 0, -g]", "bodies:"]
    parent = "world"
    for number, link in enumerate(chain["links"], start=1):
        a, alpha, d = link.get("a", 0), str(link.get("alpha", 0)), link.get("d", 0)
        lines += [f"  link{number}:", f"    parent: {parent}",
                  f"    joint: {{type: revolute, coordinate: {link['coordinate']}, axis: [0, 0, 1], "
                  f"origin: {{xyz: [{a}, '-{d}*sin({alpha})', '{d}*cos({alpha})'], rpy: ['{alpha}', 0, 0]}}}}",
                  f"    mass: {link['mass']}", f"    com: {link['com']}", f"    inertia: {link['inertia']}"]
        parent = f"link{number}"
    inputs = ", ".join(f"tau_{l['coordinate']}: {l['coordinate']}" for l in chain["links"])
    return "\n".join(lines[:4] + [f"inputs: {{{inputs}}}"] + lines[4:]) + "\n"


@pytest.mark.slow
@SWEEP
def test_the_panda_as_bodies_on_joints_equals_its_chain(write_spec, tmp_path):
    as_chain = import_python(code_equations_of(SPECS / "panda.yaml"), tmp_path)
    on_joints = import_python(derive_for_code(load_spec(write_spec(_panda_on_joints(), "panda_on_joints.yaml"))),
                              tmp_path)
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-2, 2, (20, 7)), rng.uniform(-2, 2, (20, 7))
    for name in ("D", "G"):
        assert np.allclose(getattr(on_joints, name)(q), getattr(as_chain, name)(q), atol=1e-10)
    assert np.allclose(on_joints.C(q, qd), as_chain.C(q, qd), atol=1e-10)


def test_inertia_about_the_origin_is_moved_to_the_com(write_spec):
    about_com = FURUTA.replace("inertia: [Jxx, Jyy, Jzz]", "inertia: [Jxx, Jyy, Jzz]")
    about_origin = FURUTA.replace(
        "inertia: [Jxx, Jyy, Jzz]\n",
        "inertia: [Jxx + m2*lc2**2, Jyy + m2*lc2**2, Jzz]\n    inertia_about: origin\n")
    one = derive(build_model(load_spec(write_spec(about_com, "a.yaml"))))
    other = derive(build_model(load_spec(write_spec(about_origin, "b.yaml"))))
    assert all(canonical(sp.expand(a - b)) == 0 for a, b in zip(one.D, other.D))


def test_a_motor_on_a_joint_adds_its_reflected_rotor_inertia(write_spec, tmp_path):
    """A rotor of inertia Jm on the arm's joint through a gear of ratio n: D gains n^2 Jm at
    (q1, q1), in both formulations, and the regressor gets the rotor's own column."""
    geared = FURUTA.replace("{type: revolute, coordinate: q1, axis: [0, 0, 1]}",
                            "{type: revolute, coordinate: q1, axis: [0, 0, 1], motor: {inertia: Jm, ratio: n}}")
    geared = geared.replace("g: 9.81}", "g: 9.81, Jm: 0.00002, n: 30}")
    plain = derive(build_model(load_spec(write_spec(FURUTA, "plain.yaml"))))
    path = write_spec(geared, "geared.yaml")
    Jm, n = sp.symbols("Jm n")
    for equations in (derive(build_model(load_spec(path))), derive(build_model(load_spec(path), expanded=False))):
        rotor = sp.Matrix([[n**2 * Jm, 0], [0, 0]])
        assert all(canonical(sp.expand(e)) == 0 for e in equations.D - plain.D - rotor)
    module = import_python(derive_for_code(load_spec(path)), tmp_path)
    assert "motor_q1.J" in module.PARAMETER_VECTOR_NAMES and "other" not in module.PARAMETER_VECTOR_NAMES
    q, qd, qdd = np.array([0.3, -0.4]), np.array([1.0, 2.0]), np.array([-0.5, 0.7])
    assert np.allclose(module.regressor(q, qd, qdd) @ module.parameter_vector(), module.inverse_dynamics(q, qd, qdd))


def test_standard_inertial_parameters_of_a_body_on_a_joint(write_spec, tmp_path):
    """The pendulum given by its first moment m c and its inertia about its frame's origin: the
    same D, C, G in both formulations, and the same generated inverse dynamics and parameter vector."""
    standard = FURUTA.replace("    com: [0, 0, -lc2]\n    inertia: [Jxx, Jyy, Jzz]\n",
                              "    first_moment: [0, 0, -m2*lc2]\n    inertia: [Jxx + m2*lc2**2, Jyy + m2*lc2**2, Jzz]\n")
    assert standard != FURUTA
    given, path = write_spec(FURUTA, "given.yaml"), write_spec(standard, "standard.yaml")
    for expanded in (True, False):
        one, other = (derive(build_model(load_spec(p), expanded=expanded)) for p in (given, path))
        for name in ("D", "C", "G"):
            assert all(canonical(sp.expand(a - b)) == 0 for a, b in zip(getattr(one, name), getattr(other, name)))
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    a = import_python(derive_for_code(load_spec(given)), tmp_path / "a")
    b = import_python(derive_for_code(load_spec(path)), tmp_path / "b")
    q, qd, qdd = np.array([0.3, -0.4]), np.array([1.0, 2.0]), np.array([-0.5, 0.7])
    assert np.allclose(a.inverse_dynamics(q, qd, qdd), b.inverse_dynamics(q, qd, qdd), atol=1e-13)
    assert np.allclose(a.parameter_vector(), b.parameter_vector(), atol=1e-13)


@pytest.mark.parametrize("change, message", [
    (("parent: arm", "parent: nothing"), "parent 'nothing' is not 'world'"),
    (("coordinate: q2, axis: [1, 0, 0]", "coordinate: q3, axis: [1, 0, 0]"), "'q3' is not among the coordinates"),
    (("axis: [1, 0, 0]", "axis: [0, 0, 0]"), "the axis is zero"),
    (("type: continuous", "type: spherical"), "type must be revolute"),
    (("coordinate: q2, axis: [1, 0, 0], ", ""), "needs the key 'coordinate'"),
    (("    parent: arm\n", "    parent: pendulum\n"), "cycle"),
    (("com: [0, 0, -lc2]", "com: [0, 0, -lc2*cos(q1)]"), "com must not depend on the coordinates"),
    (("com: [0, 0, -lc2]", "first_moment: [0, 0, -lc2]\n    com: [0, 0, 0]"), "give 'com' or 'first_moment'"),
    (("com: [0, 0, -lc2]", "first_moment: [0, 0, -m2*lc2]\n    inertia_about: com"), "inertia_about: origin"),
    (("com: [0, 0, -lc2]", "first_moment: [0, 0, q1]"), "first_moment must not depend on the coordinates"),
    (("type: continuous, coordinate: q2, axis: [1, 0, 0]", "type: fixed, motor: {inertia: 1}"),
     "a fixed joint has no motor"),
    (("axis: [0, 0, 1]}\n    mass: m1\n    com: [lc1, 0, 0]\n    inertia: [I1x, I1y, I1z]\n  pendulum:",
      "axis: [0, 0, 1], motor: {inertia: 1}}\n    mass: m1\n    com: [lc1, 0, 0]\n    inertia: [I1x, I1y, I1z]\n"
      "  motor_q1:"), "'motor_q1' has the name of a body"),
    (("coordinate: q1, axis: [0, 0, 1]}", "coordinate: q1, axis: [0, 0, 1], motor: {ratio: 2}}"),
     "needs the key 'inertia'"),
])
def test_malformed_joints_are_located(change, message, write_spec, run_cli):
    path = write_spec(FURUTA.replace(*change))
    status, _, err = run_cli("derive", path)
    assert status == 2 and message in err and str(path) + ":" in err, err


_GIMBALS_HEAD = """
coordinates: [psi, theta, phi]
parameters: {Ar: 0.05, Cr: 0.09, Ao: 0.4, Bo: 0.1, Co: 0.5, Ai: 0.2, Bi: 0.3, Ci: 0.15}
inputs: {spin: phi}
"""

GIMBALS = "name: gyroscope" + _GIMBALS_HEAD + """bodies:
  outer:                    # the outer gimbal turns about the vertical
    joint: {type: revolute, coordinate: psi, axis: [0, 0, 1]}
    inertia: [Ao, Bo, Co]
  inner:                    # the inner gimbal about the outer one's x axis
    parent: outer
    joint: {type: revolute, coordinate: theta, axis: [1, 0, 0]}
    inertia: [Ai, Bi, Ci]
  rotor:                    # the rotor spins about the inner one's y axis
    parent: inner
    joint: {type: revolute, coordinate: phi, axis: [0, 1, 0]}
    inertia: [Ar, Cr, Ar]
"""

# The same gyroscope the old way: each body's rotation written out in world axes by hand.
GIMBALS_BY_HAND = "name: gyroscope_by_hand" + _GIMBALS_HEAD + """bodies:
  outer: {rotation: [[z, psi]], inertia: [Ao, Bo, Co]}
  inner: {rotation: [[z, psi], [x, theta]], inertia: [Ai, Bi, Ci]}
  rotor: {rotation: [[z, psi], [x, theta], [y, phi]], inertia: [Ar, Cr, Ar]}
"""


def test_gyroscope_in_gimbals_equals_its_rotations_by_hand(write_spec):
    on_joints = derive(build_model(load_spec(write_spec(GIMBALS, "a.yaml"))))
    by_hand = derive(build_model(load_spec(write_spec(GIMBALS_BY_HAND, "b.yaml"))))
    for name in ("D", "C", "G", "B"):
        pairs = zip(getattr(on_joints, name), getattr(by_hand, name))
        assert all(canonical(sp.expand(a - b)) == 0 for a, b in pairs), name
    # and the textbook's rotor term: d33 = Cr (spin about its own axis, inertia Cr)
    Cr = next(p.symbol for p in on_joints.model.parameters if p.symbol.name == "Cr")
    assert sp.simplify(on_joints.D[2, 2] - Cr) == 0


TREE_HEAD = """
name: tree
coordinates: [q1, q2, q3]
parameters: {m1: 2.0, m2: 0.7, m3: 0.4, L: 0.3, l2: 0.25, l3: 0.35, I1: 0.05, I2: 0.01, I3: 0.02, g: 9.81}
"""

PLANAR_TREE_ON_JOINTS = TREE_HEAD + """gravity: [0, -g, 0]
bodies:
  torso:                       # turns about z at the origin, its com at its middle
    joint: {type: revolute, coordinate: q1, axis: [0, 0, 1]}
    mass: m1
    inertia: [0, 0, I1]
  left:                        # two arms hinged at the torso's two ends: the tree branches
    parent: torso
    joint: {type: revolute, coordinate: q2, axis: [0, 0, 1], origin: {xyz: [L, 0, 0]}}
    mass: m2
    com: [l2, 0, 0]
    inertia: [0, 0, I2]
  right:
    parent: torso
    joint: {type: revolute, coordinate: q3, axis: [0, 0, 1], origin: {xyz: [-L, 0, 0], rpy: [0, 0, pi]}}
    mass: m3
    com: [l3, 0, 0]
    inertia: [0, 0, I3]
"""

PLANAR_TREE_BY_HAND = TREE_HEAD + """gravity: [0, -g]
bodies:
  torso: {mass: m1, com: [0, 0], angle: q1, inertia: I1}
  left: {mass: m2, com: [L*cos(q1) + l2*cos(q1 + q2), L*sin(q1) + l2*sin(q1 + q2)], angle: q1 + q2, inertia: I2}
  right: {mass: m3, com: [-L*cos(q1) - l3*cos(q1 + q3), -L*sin(q1) - l3*sin(q1 + q3)], angle: q1 + q3 + pi,
          inertia: I3}
"""


def test_a_branching_planar_tree_equals_its_positions_written_out(write_spec):
    """A torso with an arm hinged at each end, as bodies on joints (in 3-D, about z) and as planar
    bodies whose positions and angles are written by hand: the same D, C, G, symbolically."""
    tree = equations_of(write_spec(PLANAR_TREE_ON_JOINTS, "tree.yaml"))
    hand = equations_of(write_spec(PLANAR_TREE_BY_HAND, "by_hand.yaml"))
    recursive = derive(build_model(load_spec(write_spec(PLANAR_TREE_ON_JOINTS, "tree_r.yaml")), expanded=False))
    assert recursive.model.joints is not None and [j.parent for j in recursive.model.joints] == [-1, 0, 0]
    for name in "DCG":  # the tree's recursions too
        assert _same(getattr(tree, name), getattr(hand, name)), name
        assert _same(getattr(recursive, name), getattr(hand, name)), name


def _same(a, b) -> bool:
    return all(canonical(e) == 0 for e in (a - b))


PLANAR_TREE_IN_2D = TREE_HEAD + """gravity: [0, -g]
bodies:
  torso: {joint: {type: revolute, coordinate: q1}, mass: m1, inertia: I1}
  left: {parent: torso, joint: {type: revolute, coordinate: q2, origin: {xy: [L, 0]}}, mass: m2, com: [l2, 0],
         inertia: I2}
  right: {parent: torso, joint: {type: revolute, coordinate: q3, origin: {xy: [-L, 0], angle: pi}}, mass: m3,
          com: [l3, 0], inertia: I3}
"""

CART_POLE_ON_JOINTS = """
name: cart_pole
coordinates: [x, theta]
parameters: {M: 1.0, m: 0.1, l: 0.5, I: 0.0083, b: 0.1, g: 9.81}
inputs: {force: x}
gravity: [0, -g]
bodies:
  cart: {joint: {type: prismatic, coordinate: x, axis: [1, 0]}, mass: M}
  pole:                         # upright at theta = 0, theta clockwise
    parent: cart
    joint: {type: revolute, coordinate: theta, origin: {angle: pi/2}}
    mass: m
    com: [l, 0]
    inertia: I
dampers:
  - {coefficient: b, on: x}
"""


def test_planar_bodies_on_joints_in_2d(write_spec):
    """The same branching tree written in 2-D (com [x, y], a scalar inertia, origin xy and
    angle), and a cart-pole as a cart on a prismatic joint with the pole hinged on it: the same
    D, C, G, F, B as written out by hand (the cart-pole of specs/, whose pole turns the other way)."""
    tree = equations_of(write_spec(PLANAR_TREE_IN_2D, "tree2d.yaml"))
    hand = equations_of(write_spec(PLANAR_TREE_BY_HAND, "by_hand2.yaml"))
    for name in "DCG":
        assert _same(getattr(tree, name), getattr(hand, name)), name
    cart = equations_of(write_spec(CART_POLE_ON_JOINTS, "cart.yaml"))
    reference = equations_of(SPECS / "cart_pole.yaml")
    # the joint's angle is counter-clockwise, the reference's theta clockwise: q = -theta, so
    # D, C turn to flip D flip and G, F, B to flip G (flip = diag(1, -1)), q and q' negated
    theta, theta_dot = reference.model.coordinates[1], reference.model.velocities[1]
    negated = {theta: -theta, theta_dot: -theta_dot}
    flip = sp.diag(1, -1)
    for name in "DCGFB":
        ours = flip * getattr(cart, name).xreplace(negated)
        ours = ours * flip if name in "DC" else ours
        assert _same(ours, getattr(reference, name)), (name, ours)


def test_a_planar_body_on_a_joint_refuses_spatial_keys(write_spec, run_cli):
    text = PLANAR_TREE_IN_2D.replace("origin: {xy: [L, 0]}", "axis: [0, 0, 1], origin: {xy: [L, 0]}")
    status, _, err = run_cli("check", write_spec(text, "bad2d.yaml"))
    assert status == 2 and "turns about z: give no axis" in err, err
