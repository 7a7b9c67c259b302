"""Serial chains by DH parameters: against Pinocchio (an independent rigid-body library, given
the same robot built here from the DH table), against the lecture's 2R arm, and standard DH
against modified DH for the same arm."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import SPECS, SWEEP, code_equations_of, equations_of, sweep
from generated import close, import_python
from lagrangegen.derivation import derive
from lagrangegen.examples import pinocchio_model, random_chain_description
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
from test_lecture_examples import assert_equal, symbols, velocity

pin = pytest.importorskip("pinocchio")


def compare_with_pinocchio(path, tmp_path, states=20, equations=None):
    ours = import_python(equations or code_equations_of(path), tmp_path)
    model = pinocchio_model(path)
    data = model.createData()
    rng = np.random.default_rng(11)
    n = model.nq
    for _ in range(states):
        q, v = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        D = pin.crba(model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, v)
        G = pin.computeGeneralizedGravity(model, data, q)
        assert close(ours.D(q), D), np.abs(ours.D(q) - D).max()
        assert close(ours.C(q, v), C), np.abs(ours.C(q, v) - C).max()
        assert close(ours.G(q), G)
        assert close(ours.C(q, v) @ v + ours.G(q), pin.rnea(model, data, q, v, np.zeros(n)))
        together = ours.DCG(q, v)  # D by its own recursion there (beside C)
        assert all(close(x, y) for x, y in zip(together, (D, C, G)))
        a = rng.uniform(-1, 1, n)  # the dynamics' own recursion (C q' + G at once) against D, C, G, F
        tau = ours.D(q) @ a + ours.C(q, v) @ v + ours.G(q) + ours.F(q, v)
        assert close(ours.inverse_dynamics(q, v, a), tau)
        assert close(ours.inverse_dynamics(q, v, a), pin.rnea(model, data, q, v, a) + ours.F(q, v))  # (Newton-Euler's)
        assert close(ours.forward_dynamics(q, v, tau[:len(ours.INPUTS)] if len(ours.INPUTS) == n else tau), a, 1e-8)


@pytest.mark.parametrize("name", ["puma560", "scara", "rx90"])
def test_robot_agrees_with_pinocchio(name, tmp_path):
    compare_with_pinocchio(SPECS / f"{name}.yaml", tmp_path)


@pytest.mark.parametrize("name", ["puma560", "scara", "rx90"])
def test_recursive_formulation_of_a_robot_agrees_with_pinocchio(name, tmp_path):
    """The code of the PUMA comes from the expanded formulation: here the recursive one."""
    path = SPECS / f"{name}.yaml"
    compare_with_pinocchio(path, tmp_path, equations=derive(build_model(load_spec(path), expanded=False)))


@pytest.mark.slow
def test_panda_agrees_with_pinocchio(tmp_path):
    compare_with_pinocchio(SPECS / "panda.yaml", tmp_path)


@pytest.mark.parametrize("convention", ["dh", "modified_dh"])
def test_random_five_link_chain_agrees_with_pinocchio(convention, write_spec, tmp_path):
    path = write_spec(random_chain_description(5, convention), f"random_{convention}.yaml")
    compare_with_pinocchio(path, tmp_path)
    compare_with_pinocchio(path, tmp_path, equations=derive(build_model(load_spec(path), expanded=False)))


PLANAR_2R = {
    "dh": ("    - {joint: revolute, coordinate: q1, a: l1, mass: m1, com: [lc1 - l1, 0, 0], inertia: [0, 0, I1]}\n"
           "    - {joint: revolute, coordinate: q2, a: l2, mass: m2, com: [lc2 - l2, 0, 0], inertia: [0, 0, I2]}\n"),
    "modified_dh": ("    - {joint: revolute, coordinate: q1, mass: m1, com: [lc1, 0, 0], inertia: [0, 0, I1]}\n"
                    "    - {joint: revolute, coordinate: q2, a: l1, mass: m2, com: [lc2, 0, 0], inertia: [0, 0, I2]}\n"),
}


@pytest.mark.parametrize("convention", ["dh", "modified_dh"])
def test_planar_2r_chain_gives_the_lecture_equations(convention, write_spec):
    """The lecture's 2R arm as a chain, gravity along -y: the textbook D, C and G."""
    path = write_spec("name: arm\n"
                      "parameters: {m1: null, m2: null, l1: null, l2: null, lc1: null, lc2: null, I1: null,"
                      " I2: null, g: null}\n"
                      "gravity: [0, -g, 0]\n"
                      f"chain:\n  convention: {convention}\n  links:\n" + PLANAR_2R[convention])
    lecture = equations_of(SPECS / "two_link_planar.yaml")
    eq = equations_of(path)
    for name in "DCG":
        assert_equal(getattr(eq, name), getattr(lecture, name), name)


ARM3_MODIFIED = """
name: arm3_modified
parameters: {d1: null, a2: null, a3: null, m1: null, m2: null, m3: null, c2: null, c3: null,
             Ix1: null, Iy1: null, Iz1: null, Ix2: null, Iy2: null, Iz2: null, Ix3: null, Iy3: null,
             Iz3: null, g: 9.81}
chain:
  convention: modified_dh
  links:
    - {joint: revolute, coordinate: q1, d: d1, mass: m1, com: [0, 0, 0], inertia: [Ix1, Iz1, Iy1]}
    - {joint: revolute, coordinate: q2, alpha: pi/2, mass: m2, com: [a2 - c2, 0, 0], inertia: [Ix2, Iy2, Iz2]}
    - {joint: revolute, coordinate: q3, a: a2, mass: m3, com: [a3 - c3, 0, 0], inertia: [Ix3, Iy3, Iz3]}
"""


def test_standard_and_modified_dh_give_the_same_equations(write_spec):
    """The symbolic 3R arm of specs/, and the same arm in Craig's convention (link frames at the
    joints: link 1's axes turned by Rx(pi/2), centres of mass measured from the other end)."""
    standard = equations_of(SPECS / "arm3_symbolic.yaml")
    modified = equations_of(write_spec(ARM3_MODIFIED))
    for name in "DCGB":
        a, b = getattr(standard, name), getattr(modified, name)
        assert a.shape == b.shape
        assert all(sp.expand(x - y) == 0 for x, y in zip(a, b)), name


def test_motor_inertia_is_reflected_through_the_ratio(write_spec):
    eq = equations_of(write_spec("""
        name: geared
        parameters: {J: 0.001, n: 50, m: 1, g: 9.81, b: 0.1, fc: 0.5}
        chain:
          convention: dh
          links:
            - {joint: revolute, coordinate: q, mass: m, com: [0, 0, 0], inertia: [0, 0, 0],
               motor: {inertia: J, ratio: n}, damping: b, coulomb: fc}
    """))
    J, n, b, fc = symbols("J n b fc")
    assert_equal(eq.D, [[n**2 * J]], "D")
    assert_equal(eq.F, [b * velocity("q") + fc * sp.sign(velocity("q"))], "F")
    assert eq.B == sp.Matrix([[1]]) and [u.symbol.name for u in eq.model.inputs] == ["tau_q"]


def test_a_payload_on_the_last_link_and_a_chain_on_a_cart(write_spec):
    """A point payload given on link 1's frame equals the same mass added to the link at that
    point; a chain whose base rides on a cart adds the cart's motion."""
    base = ("name: {name}\ncoordinates: [x, q]\nparameters: {{m: 2, M: 5, l: 0.7, g: 9.81}}\n"
            "chain:\n  convention: dh\n  base: {{position: [x, 0, 0], rotation: [[x, pi/2]]}}\n  links:\n"
            "    - {{joint: revolute, coordinate: q, a: l, mass: {mass}, com: [0, 0, 0], inertia: [0, 0, 0]}}\n"
            "bodies:\n  cart: {{mass: M, com: [x, 0, 0]}}\n")
    with_payload = equations_of(write_spec(base.format(name="a", mass=0) + "  tip: {frame: link1, mass: m, com: [0, 0, 0]}\n", "a.yaml"))
    in_link = equations_of(write_spec(base.format(name="b", mass="m"), "b.yaml"))
    for name in "DCG":
        assert_equal(getattr(with_payload, name), getattr(in_link, name), name)
    # the cart-pendulum by hand: x along world x, the link swings in the x-z plane
    m, M, l, g, q = symbols("m M l g q")
    assert_equal(in_link.D, [[M + m, -m * l * sp.sin(q)], [-m * l * sp.sin(q), m * l**2]], "D")
    assert_equal(in_link.G, [0, m * g * l * sp.cos(q)], "G")


@pytest.mark.slow
@SWEEP
def test_panda_c_compiles_and_agrees_with_python(tmp_path):
    from generated import CModel
    from conftest import require_tool
    require_tool("gcc")
    eq = code_equations_of(SPECS / "panda.yaml")
    c = CModel(eq, tmp_path, extra_flags=("-O2",))  # (warning-free also where gcc's flow analysis looks)
    py = import_python(eq, tmp_path)
    p = c.params()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 7))
        u = rng.uniform(-1, 1, 7)
        assert close(c.call("D", [q], 49, p)[1].reshape(7, 7), py.D(q))
        assert close(c.call("C", [q, qd], 49, p)[1].reshape(7, 7), py.C(q, qd))
        assert close(c.call("G", [q], 7, p)[1], py.G(q))
        assert all(close(x, y) for x, y in zip(c.DCG(q, qd, p), py.DCG(q, qd)))
        status, qdd_c = c.call("forward_dynamics", [q, qd, u], 7, p)
        assert status == 0 and close(qdd_c, py.forward_dynamics(q, qd, u), 1e-9)
        assert close(c.call("inverse_dynamics", [q, qd, qdd], 7, p)[1], py.inverse_dynamics(q, qd, qdd))


def standard_form(description: str) -> str:
    """The chain of `description` with each link's inertial parameters in the standard form:
    first moment m c and inertia about the link frame's origin instead of com and inertia about it."""
    import yaml
    spec = yaml.safe_load(description)
    for link in spec["chain"]["links"]:
        mass, com = float(link["mass"]), np.array(link.pop("com"), dtype=float)
        xx, yy, zz, xy, xz, yz = link["inertia"]
        tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) + mass * (com @ com * np.eye(3) - np.outer(com, com))
        link["first_moment"] = [float(x) for x in mass * com]
        link["inertia"] = [float(tensor[i, j]) for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]
    return yaml.safe_dump(spec, sort_keys=False)


@pytest.mark.parametrize("convention", sweep(["dh", "modified_dh"], left_out={"modified_dh"}))
def test_standard_inertial_parameters_give_the_same_dynamics(convention, write_spec, tmp_path):
    """A chain given by first moments and inertias about the link origins: the same D, C, G,
    inverse dynamics as given by coms and inertias about them, and Pinocchio's."""
    description = random_chain_description(7, convention)
    (tmp_path / "com").mkdir()
    (tmp_path / "standard").mkdir()
    given = import_python(code_equations_of(write_spec(description, f"com_{convention}.yaml")), tmp_path / "com")
    path = write_spec(standard_form(description), f"standard_{convention}.yaml")
    assert "first_moment" in path.read_text()
    standard = import_python(code_equations_of(path), tmp_path / "standard")
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v, a = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5), rng.uniform(-1, 1, 5)
        assert close(standard.D(q), given.D(q)) and close(standard.C(q, v), given.C(q, v))
        assert close(standard.G(q), given.G(q))
        assert close(standard.inverse_dynamics(q, v, a), given.inverse_dynamics(q, v, a))
        assert close(standard.parameter_vector(), given.parameter_vector())
    compare_with_pinocchio(path, tmp_path, states=5)


def test_a_six_joint_arm_in_general_standard_parameters_takes_at_most_700_operations():
    """The Staubli RX-90 with all 60 inertial parameters, 6 rotor inertias and 12 friction
    coefficients symbolic: SYMORO's inverse dynamics takes 707 operations (378 multiplications,
    329 additions); ours counted as the generated code performs them, after CSE."""
    from lagrangegen.emit.code import CodeNames, routines
    equations = code_equations_of(SPECS / "rx90.yaml")
    counts = {r.name: r.operation_counts() for r in routines(equations, CodeNames(equations))}
    operations, calls = counts["inverse_dynamics"]
    assert operations <= 700 and calls == 16  # sin and cos of q2..q6, sign of each rate


def test_symbolic_inertial_parameters_agree_with_pinocchio(tmp_path):
    """The PUMA (standard DH) with every link's mass, com and inertia symbolic: the recursions then
    keep each revolute joint's d at the joint (model.chain._at_the_joint), checked here at the
    parameters' defaults."""
    from lagrangegen.examples import symbolic_puma
    path = tmp_path / "puma560_symbolic.yaml"
    path.write_text(symbolic_puma(SPECS / "puma560.yaml"))
    compare_with_pinocchio(path, tmp_path, states=5)
