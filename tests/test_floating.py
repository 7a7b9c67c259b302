"""A floating base in roll-pitch-yaw coordinates (issue 25, its textbook form: `joint: {type:
floating, orientation: zyx}`): a free rigid body against Euler's equations, a quadrotor with four
thrusts at its rotors against the hand-derived Newton-Euler equations, the generated C against
the Python; a floating joint that is not on the world, or the quaternion form (not built yet),
is a located error."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SPECS
from generated import CModel, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.spec import load_spec

SATELLITE = """
    name: satellite
    coordinates: [x, y, z, phi, theta, psi]
    parameters: {m: 100.0, Ixx: 15.0, Iyy: 20.0, Izz: 30.0, Ixy: 1.0, Ixz: 0.5, Iyz: -0.7}
    bodies:
      bus: {parent: world, joint: {type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]},
            mass: m, inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]}
"""

QUADROTOR = """
    name: quadrotor
    coordinates: [x, y, z, phi, theta, psi]
    parameters: {m: 1.2, l: 0.25, k: 0.02, Jx: 0.011, Jy: 0.013, Jz: 0.021, g: 9.81}
    gravity: [0, 0, -g]
    bodies:
      frame: {parent: world, joint: {type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]},
              mass: m, inertia: [Jx, Jy, Jz]}
    inputs:   # rotor k's thrust along the body's z at its arm's end, and its drag torque (spin +-)
      u1: {force: [0, 0, 1], body: frame, at: [l, 0, 0], axes: body}
      u2: {force: [0, 0, 1], body: frame, at: [0, l, 0], axes: body}
      u3: {force: [0, 0, 1], body: frame, at: [-l, 0, 0], axes: body}
      u4: {force: [0, 0, 1], body: frame, at: [0, -l, 0], axes: body}
"""


def _rotation(phi, theta, psi):
    c, s = np.cos, np.sin
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    return Rz @ Ry @ Rx


def _body_rates(angles, rates, accelerations):
    """The body-axes angular velocity of R = Rz(psi) Ry(theta) Rx(phi) and its derivative, by hand:
    w = (phi' - psi' sin(theta), theta' cos(phi) + psi' cos(theta) sin(phi),
    -theta' sin(phi) + psi' cos(theta) cos(phi))."""
    (phi, theta, _), (p, t, s), (pp, tt, ss) = angles, rates, accelerations
    c, n = np.cos, np.sin
    w = np.array([p - s * n(theta), t * c(phi) + s * c(theta) * n(phi), -t * n(phi) + s * c(theta) * c(phi)])
    dw = np.array([pp - ss * n(theta) - s * t * c(theta),
                   tt * c(phi) - t * p * n(phi) + ss * c(theta) * n(phi) - s * t * n(theta) * n(phi)
                   + s * p * c(theta) * c(phi),
                   -tt * n(phi) - t * p * c(phi) + ss * c(theta) * c(phi) - s * t * n(theta) * c(phi)
                   - s * p * c(theta) * n(phi)])
    return w, dw


def _derived(write_spec, text, tmp_path):
    equations = derive_for_code(load_spec(write_spec(text)))
    return equations, import_python(equations, tmp_path)


def test_a_free_body_obeys_eulers_equations(write_spec, tmp_path):
    """Torque-free: I w' + w x I w = 0 in body axes, and its centre moves at constant velocity."""
    _, module = _derived(write_spec, SATELLITE, tmp_path)
    inertia = np.array([[15.0, 1.0, 0.5], [1.0, 20.0, -0.7], [0.5, -0.7, 30.0]])
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, qd = rng.uniform(-1.2, 1.2, 6), rng.uniform(-2, 2, 6)
        qdd = module.forward_dynamics(q, qd)
        w, dw = _body_rates(q[3:], qd[3:], qdd[3:])
        assert np.allclose(inertia @ dw + np.cross(w, inertia @ w), 0, atol=1e-10)
        assert np.allclose(qdd[:3], 0, atol=1e-12)
        T, V = module.energy(q, qd)
        assert np.isclose(T, 50.0 * qd[:3] @ qd[:3] + w @ inertia @ w / 2, rtol=1e-12)


def test_a_quadrotor_against_its_newton_euler_equations(write_spec, tmp_path):
    """m p'' = R (0, 0, u1 + u2 + u3 + u4) - m g e_z and J w' + w x J w = (l (u2 - u4), l (u3 - u1), 0)
    (the thrusts' moments about the centre, body axes); the generated C equals the Python."""
    equations, module = _derived(write_spec, QUADROTOR, tmp_path)
    c = CModel(equations, tmp_path)
    m, l, g = 1.2, 0.25, 9.81
    J = np.diag([0.011, 0.013, 0.021])
    rng = np.random.default_rng(6)
    for _ in range(5):
        q, qd, u = rng.uniform(-1.2, 1.2, 6), rng.uniform(-2, 2, 6), rng.uniform(0, 5, 4)
        qdd = module.forward_dynamics(q, qd, u)
        R = _rotation(*q[3:])
        assert np.allclose(m * qdd[:3], R @ [0, 0, u.sum()] - [0, 0, m * g], atol=1e-10)
        w, dw = _body_rates(q[3:], qd[3:], qdd[3:])
        assert np.allclose(J @ dw + np.cross(w, J @ w), [l * (u[1] - u[3]), l * (u[2] - u[0]), 0], atol=1e-10)
        status, qdd_c = c.call("forward_dynamics", [q, qd, u], 6, c.params())
        assert status == 0 and np.allclose(qdd_c, qdd, rtol=1e-12, atol=1e-12)


def test_the_textbook_form_reads_as_one_and_checks(write_spec, run_cli):
    path = write_spec(SATELLITE)
    status, out, err = run_cli("derive", path)
    assert status == 0, err
    assert "D11 = m" in out and "D44 = Ixx" in out and "D45 = Ixy*cos(phi) - Ixz*sin(phi)" in out
    status, out, err = run_cli("check", path)
    assert status == 0 and out.startswith("satellite: 6 degrees of freedom") and "FAIL" not in out, out + err


@pytest.mark.parametrize("joint, message", [
    # (without orientation it is the free-flyer, whose coordinates are its own: tests/test_free_flyer.py)
    ("{type: floating, coordinates: [x, y, z, phi, theta, psi]}", "a floating joint with a quaternion has no coordinates"),
    ("{type: floating, orientation: xyz, coordinates: [x, y, z, phi, theta, psi]}", "orientation must be zyx"),
    ("{type: floating, orientation: zyx, coordinates: [x, y, z]}", "coordinates are six"),
    ("{type: floating, orientation: zyx, coordinate: x}", "a floating joint has no coordinate"),
    ("{type: revolute, coordinate: x, orientation: zyx}", "'orientation' belongs to a floating joint"),
])
def test_bad_floating_joints_are_located(joint, message, write_spec, run_cli):
    path = write_spec(SATELLITE.replace("{type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]}",
                                        joint))
    status, _, err = run_cli("derive", path)
    assert status == 2 and message in err and f"{path}:5:" in err, err


def test_a_floating_joint_moves_a_body_in_the_world_only(write_spec, run_cli):
    path = write_spec(SATELLITE + """      panel: {parent: bus, joint: {type: floating, orientation: zyx,
                                   coordinates: [x, y, z, phi, theta, psi]}, mass: 1}
""")
    status, _, err = run_cli("derive", path)
    assert status == 2 and "its parent must be the world, not 'bus'" in err and f"{path}:7:" in err, err


def test_the_quadrotor_about_hover_as_a_textbook_has_it(run_cli):
    """About hover (each rotor m g / 4): x'' = g theta, y'' = -g phi, z'' = sum(u)/m, the roll and
    pitch accelerations l (u2 - u4)/Jx and l (u3 - u1)/Jy; yaw is not driven by thrusts."""
    from lagrangegen.derivation import derive_for_people
    from lagrangegen.linearize import linearized
    import sympy as sp
    equations = derive_for_people(load_spec(SPECS / "quadrotor.yaml"))
    A, B, point, drift, _ = linearized(equations, "", "u1=m*g/4, u2=m*g/4, u3=m*g/4, u4=m*g/4")
    names = {p.symbol.name: p.symbol for p in equations.model.parameters}
    m, l, Jx, Jy, g = (names[k] for k in ("m", "l", "Jx", "Jy", "g"))
    expected_A = sp.zeros(12, 12)
    for k in range(6):
        expected_A[k, 6 + k] = 1
    expected_A[6, 4], expected_A[7, 3] = g, -g
    expected_B = sp.zeros(12, 4)
    expected_B[8, :] = sp.Matrix([[1 / m] * 4])
    expected_B[9, 1], expected_B[9, 3], expected_B[10, 0], expected_B[10, 2] = l / Jx, -l / Jx, -l / Jy, l / Jy
    assert (A - expected_A).applyfunc(sp.cancel) == sp.zeros(12, 12) and all(e == 0 for e in drift)
    assert (B - expected_B).applyfunc(sp.cancel) == sp.zeros(12, 4)


REACTION_WHEEL = """
    name: wheel_satellite
    coordinates: [x, y, z, phi, theta, psi, w]
    parameters: {m: 50.0, Ixx: 4.0, Iyy: 5.0, Izz: 6.0, mw: 2.0, Jt: 0.01, Ja: 0.02}
    bodies:
      bus: {parent: world, joint: {type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]},
            mass: m, inertia: [Ixx, Iyy, Izz]}
      wheel: {parent: bus, joint: {type: revolute, coordinate: w, axis: [0, 0, 1]}, mass: mw, inertia: [Jt, Jt, Ja]}
    inputs:
      tau: w            # the motor between bus and wheel
"""


def test_a_satellite_with_a_reaction_wheel_against_its_hand_derivation(write_spec, tmp_path):
    """Body axes: h = (I + diag(Jt, Jt, Ja)) w + Ja w' e_z is conserved, h' + w x h = 0, and the
    motor spins the wheel: Ja (w_z' + w'') = tau."""
    _, module = _derived(write_spec, REACTION_WHEEL, tmp_path)
    total = np.diag([4.0 + 0.01, 5.0 + 0.01, 6.0 + 0.02])
    Ja = 0.02
    rng = np.random.default_rng(8)
    for _ in range(5):
        q, qd, tau = rng.uniform(-1.2, 1.2, 7), rng.uniform(-2, 2, 7), rng.uniform(-1, 1, 1)
        qdd = module.forward_dynamics(q, qd, tau)
        w, dw = _body_rates(q[3:6], qd[3:6], qdd[3:6])
        h = total @ w + Ja * qd[6] * np.array([0, 0, 1.0])
        dh = total @ dw + Ja * qdd[6] * np.array([0, 0, 1.0])
        assert np.allclose(dh + np.cross(w, h), 0, atol=1e-10)
        assert np.isclose(Ja * (dw[2] + qdd[6]), tau[0], atol=1e-12)
        assert np.allclose(qdd[:3], 0, atol=1e-12)


def test_the_quadrotors_derivation_step_by_step(run_cli):
    """--steps of the textbook form: the Lagrangian, then each coordinate's Euler-Lagrange equation
    with its thrusts, as lecture notes derive a quadrotor (z: the total thrust tilted by roll and
    pitch against the weight); a free-flyer's equations, in v, are refused with the way to them."""
    status, out, err = run_cli("derive", SPECS / "quadrotor.yaml", "--steps")
    assert status == 0, err
    assert "V = g*m*z" in out and "The Lagrangian:" in out
    assert "(u1 + u2 + u3 + u4)*cos(phi)*cos(theta) = m*(g + z'')" in out
    assert "l*(u2 - u4) = Jx*phi'' - Jx*psi'*theta'*cos(theta) - Jx*psi''*sin(theta)" in out
    status, out, err = run_cli("derive", SPECS / "tennis_racket.yaml", "--steps")
    assert status == 2 and "orientation: zyx" in err and "Traceback" not in err, err
