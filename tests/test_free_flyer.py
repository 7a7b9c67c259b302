"""The free-flyer (a floating base with a unit quaternion, contract section 7): legged robots and
a humanoid against Pinocchio's JointModelFreeFlyer, a satellite against Euler's equations, the
configuration space (integrate, difference, normalize), the generated C against the Python, and
bad input."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from conftest import ARMED_SATELLITE, SPECS, sweep
from generated import CModel, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.examples import robots_folder
from lagrangegen.spec import load_spec

pin = pytest.importorskip("pinocchio")

ROBOTS = {  # quadrupeds and a humanoid of example-robot-data, each with its feet
    "solo12": "solo_description/robots/solo12.urdf",
    "anymal": "anymal_b_simple_description/robots/anymal.urdf",
    "hyq": "hyq_description/robots/hyq_no_sensors.urdf",
    "talos": "talos_data/robots/talos_reduced.urdf",
}


def _robot(key: str):
    folder = robots_folder()
    if folder is None:
        pytest.skip("example-robot-data is not installed")
    return str(folder / ROBOTS[key])


@pytest.fixture(scope="module")
def derived(tmp_path_factory):
    cache = {}

    def get(key: str):
        if key not in cache:
            path = _robot(key)
            equations = derive_for_code(load_spec(path, floating_base=True))
            cache[key] = (path, equations, import_python(equations, tmp_path_factory.mktemp(key)))
        return cache[key]

    return get


def _states(model, rng, count=3):
    for _ in range(count):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        q[:3] = rng.normal(size=3)
        yield q, rng.normal(size=model.nv), rng.normal(size=model.nv)


@pytest.mark.parametrize("key", sweep(list(ROBOTS), left_out={"talos"}))
def test_the_floating_robots_agree_with_pinocchio(key, derived):
    path, equations, module = derived(key)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    data = model.createData()
    assert (module.NQ, module.NV) == (model.nq, model.nv)
    # our joints in Pinocchio's order (both depth first; joint names made identifiers)
    assert [c.replace("_", "") for c in module.COORDINATES[7:]] == [
        n.replace("_", "").replace("-", "") for n in model.names[2:]]
    rng = np.random.default_rng(7)
    for q, v, a in _states(model, rng):
        scale = lambda x: 1e-10 * max(1.0, np.abs(x).max())
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T  # (Pinocchio fills the upper triangle)
        assert np.abs(module.D(q) - M).max() < scale(M)
        # Pinocchio leaves the URDF's <dynamics damping> out (HyQ has it): F, which it is here
        damping = module.F(q, v)
        nle = pin.nonLinearEffects(model, data, q, v)
        assert np.abs(module.nonlinear_effects(q, v) - damping - nle).max() < scale(nle)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        assert np.abs(module.G(q) - gravity).max() < scale(gravity)
        tau = pin.rnea(model, data, q, v, a)
        assert np.abs(module.inverse_dynamics(q, v, a) - damping - tau).max() < scale(tau)
        torques = rng.normal(size=model.nv - 6)  # the joints' inputs; the base unactuated
        assert module.B(q).shape == (model.nv, model.nv - 6)
        acceleration = pin.aba(model, data, q, v, np.r_[np.zeros(6), torques])
        ours = module.forward_dynamics(q, v, torques + damping[6:])
        assert np.abs(ours - acceleration).max() < scale(acceleration)
        assert np.abs(module.center_of_mass(q) - pin.centerOfMass(model, data, q)).max() < 1e-12
        assert np.abs(module.center_of_mass_jacobian(q) - pin.jacobianCenterOfMass(model, data, q)).max() < 1e-12
        AG = pin.computeCentroidalMap(model, data, q)
        assert np.abs(module.centroidal_map(q) - AG).max() < scale(AG)
        rate = pin.computeCentroidalMapTimeVariation(model, data, q, v) @ v
        assert np.abs(module.centroidal_map_dot_v(q, v) - rate).max() < scale(rate)
        moved = pin.integrate(model, q, v * 0.3)
        ours = module.integrate(q, v, 0.3)
        sign = np.sign(ours[3:7] @ moved[3:7])  # a quaternion and its negative are one rotation
        assert np.abs(ours[:3] - moved[:3]).max() < 1e-12 and np.abs(ours[7:] - moved[7:]).max() < 1e-12
        assert np.abs(sign * ours[3:7] - moved[3:7]).max() < 1e-12
        assert np.abs(module.difference(q, moved) - pin.difference(model, q, moved)).max() < 1e-10
        # the feet (leaf links' frames), LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for frame in module.FRAMES:
            found = [k for k, f in enumerate(model.frames) if f.name.replace("-", "_") == frame]
            if not found:
                continue
            J = pin.getFrameJacobian(model, data, found[0], pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(getattr(module, f"jacobian_{frame}")(q) - J).max() < 1e-10
            position, _ = getattr(module, f"frame_{frame}")(q)
            assert np.abs(position - data.oMf[found[0]].translation).max() < 1e-12


def test_an_unnormalised_quaternion_means_the_rotation_it_points_to(derived):
    path, _, module = derived("solo12")
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    q, v, _ = next(_states(model, np.random.default_rng(3), 1))
    scaled = q.copy()
    scaled[3:7] *= 2.5
    assert np.abs(module.D(scaled) - module.D(q)).max() < 1e-12
    assert np.abs(module.nonlinear_effects(scaled, v) - module.nonlinear_effects(q, v)).max() < 1e-11
    assert np.abs(module.normalize(scaled) - q).max() < 1e-15


def test_the_generated_c_equals_the_python(derived, tmp_path):
    path, equations, module = derived("solo12")
    c = CModel(equations, tmp_path)
    params = c.params()
    rng = np.random.default_rng(5)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    nq, nv = model.nq, model.nv
    header = (tmp_path / "solo.h").read_text()
    assert "#define SOLO_NQ 19" in header and "#define SOLO_NV 18" in header and "LOCAL_WORLD_ALIGNED" in header
    pointer = lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    for q, v, a in _states(model, rng):
        u = rng.normal(size=nv - 6)
        for name, arguments, size, expected in [
                ("D", [q], nv * nv, module.D(q).ravel()),
                ("nonlinear_effects", [q, v], nv, module.nonlinear_effects(q, v)),
                ("inverse_dynamics", [q, v, a], nv, module.inverse_dynamics(q, v, a)),
                ("forward_dynamics", [q, v, u], nv, module.forward_dynamics(q, v, u)),
                ("centroidal_map", [q], 6 * nv, module.centroidal_map(q).ravel()),
                ("centroidal_map_dot_v", [q, v], 6, module.centroidal_map_dot_v(q, v)),
                ("center_of_mass", [q], 3, module.center_of_mass(q))]:
            status, out = c.call(name, arguments, size, params)
            assert status in (0, None) or name != "forward_dynamics"
            assert np.abs(out - expected).max() < 1e-9 * max(1.0, np.abs(expected).max()), name
        out = np.full(nq, np.nan)
        c.lib.solo_integrate(pointer(q), pointer(v), ctypes.c_double(0.2), pointer(out))
        assert np.abs(out - module.integrate(q, v, 0.2)).max() < 1e-13
        rates = np.full(nv, np.nan)
        c.lib.solo_difference(pointer(q), pointer(out), pointer(rates))
        assert np.abs(rates - module.difference(q, out)).max() < 1e-12
        c.lib.solo_configuration_rate(pointer(q), pointer(v), pointer(out))
        assert np.abs(out - module.configuration_rate(q, v)).max() < 1e-13


SATELLITE = """
name: satellite
coordinates: []
parameters: {m: 3.0, Jx: 1.0, Jy: 2.0, Jz: 3.5, g: 9.81}
gravity: [0, 0, -g]
bodies:
  hub: {joint: {type: floating}, mass: m, com: [0.1, -0.2, 0.3],
        inertia: [Jx, Jy, Jz, 0.1, -0.05, 0.2]}
inputs:
  tx: {torque: [1, 0, 0], body: hub, axes: body}
  fz: {force: [0, 0, 1], body: hub, at: [0.5, 0, 0]}
"""


def test_a_satellite_moves_by_newton_and_euler(tmp_path, write_spec):
    """One free body: about its centre of mass, J w' + w x J w = torque and m a = force + m g, with
    the body's frame away from the centre of mass (the recursions see an origin that is not it)."""
    equations = derive_for_code(load_spec(write_spec(SATELLITE)))
    module = import_python(equations, tmp_path)
    assert module.COORDINATES == ("hub_x", "hub_y", "hub_z", "hub_qx", "hub_qy", "hub_qz", "hub_qw")
    assert module.VELOCITIES == ("hub_vx", "hub_vy", "hub_vz", "hub_wx", "hub_wy", "hub_wz")
    rng = np.random.default_rng(11)
    m, c = 3.0, np.array([0.1, -0.2, 0.3])
    J = np.array([[1.0, 0.1, -0.05], [0.1, 2.0, 0.2], [-0.05, 0.2, 3.5]])  # about the com, body axes
    for _ in range(4):
        quaternion = rng.normal(size=4)
        q = np.r_[rng.normal(size=3), quaternion / np.linalg.norm(quaternion)]
        v, u = rng.normal(size=6), rng.normal(size=2)
        qdd = module.forward_dynamics(q, v, u)
        R = module._rotation(q[3:7])
        w, wd = v[3:], qdd[3:]
        # the com's acceleration in body axes: a_origin + w' x c + w x (w x c), a_origin = v_lin' + w x v_lin
        com_acceleration = qdd[:3] + np.cross(w, v[:3]) + np.cross(wd, c) + np.cross(w, np.cross(w, c))
        force = R.T @ np.array([0, 0, u[1]])  # fz in world axes, at (0.5, 0, 0)
        torque = np.array([u[0], 0, 0]) + np.cross(np.array([0.5, 0, 0]) - c, force)
        weight = R.T @ np.array([0, 0, -9.81 * m])
        assert np.abs(m * com_acceleration - force - weight).max() < 1e-12
        assert np.abs(J @ wd + np.cross(w, J @ w) - torque).max() < 1e-12
        # the energy and the momentum agree with the same body
        T, _ = module.energy(q, v)
        velocity = v[:3] + np.cross(w, c)
        assert abs(T - (m * velocity @ velocity + w @ J @ w) / 2) < 1e-12
        assert np.abs(module.centroidal_map(q) @ v - np.r_[R @ (m * velocity), R @ (J @ w)]).max() < 1e-12


def test_the_text_says_the_equations_are_in_v(write_spec, run_cli):
    status, out, err = run_cli("derive", write_spec(SATELLITE))
    assert status == 0, err
    assert "D(q) v' + C(q, v) v + G(q) + F(q, v) = B(q) u" in out and "q'' " not in out
    assert "v = (hub_vx, hub_vy, hub_vz, hub_wx, hub_wy, hub_wz)" in out and "LOCAL_WORLD_ALIGNED" in out
    status, out, err = run_cli("derive", write_spec(SATELLITE), "-f", "python")  # its docstring too
    assert status == 0 and "    D(q) v' + C(q, v) v + G(q) + F(q, v) = B(q) u\n" in out and "q''" not in out[:300], err


@pytest.fixture(scope="module")
def satellite(tmp_path_factory):
    folder = tmp_path_factory.mktemp("satellite")
    (folder / "satellite.yaml").write_text(SATELLITE)
    equations = derive_for_code(load_spec(folder / "satellite.yaml"))
    return import_python(equations, folder)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-4, 1e-3, 0.5, 3.0, np.pi - 1e-6])
def test_integrate_and_difference_undo_each_other(satellite, angle):
    rng = np.random.default_rng(int(angle * 1e6) % 1000)
    quaternion = rng.normal(size=4)
    q = np.r_[rng.normal(size=3), quaternion / np.linalg.norm(quaternion)]
    axis = rng.normal(size=3)
    v = np.r_[rng.normal(size=3), axis / np.linalg.norm(axis) * angle]
    moved = satellite.integrate(q, v)
    assert abs(np.linalg.norm(moved[3:7]) - 1) < 1e-15
    assert np.abs(satellite.difference(q, moved) - v).max() < 1e-12
    # q' = configuration_rate(q, v): one small step of integrate agrees with it
    step = 1e-7
    rate = (satellite.integrate(q, v, step) - satellite.integrate(q, v, -step)) / (2 * step)
    assert np.abs(rate - satellite.configuration_rate(q, v)).max() < 1e-6


def test_bad_floating_bases_are_located(tmp_path, write_spec, run_cli):
    path = write_spec("""
        name: bad
        coordinates: [a]
        parameters: {m: 1.0}
        bodies:
          base: {joint: {type: revolute, coordinate: a}, mass: m, inertia: [1, 1, 1]}
          top: {parent: base, joint: {type: floating}, mass: m, inertia: [1, 1, 1]}
        """)
    status, out, err = run_cli("derive", path, "-f", "python", "-o", tmp_path / "bad.py")
    assert status == 2 and "parent must be the world" in err and ":6:" in err, err
    path = write_spec(SATELLITE.replace("mass: m, com", "mass: m*hub_z, com"))
    status, out, err = run_cli("derive", path, "-f", "python", "-o", tmp_path / "bad.py")
    assert status == 2 and "free-flyer" in err and "no expression" in err, err
    status, out, err = run_cli("derive", write_spec(SATELLITE), "--floating-base", "-f", "python",
                               "-o", tmp_path / "bad.py")
    assert status == 2 and "--floating-base goes with a URDF" in err, err
    status, out, err = run_cli("derive", write_spec(SATELLITE.replace("{type: floating}", "{type: floating, origin: {xyz: [0, 0, 1]}}")))
    assert status == 2 and "has no origin" in err, err
    status, out, err = run_cli("linearize", write_spec(SATELLITE))  # not built yet: said where the free-flyer is
    assert status == 2 and "not built yet" in err and ":6:" in err, err
    assert not list(tmp_path.glob("bad*"))


def test_three_ways_to_float_a_urdf_give_one_robot(derived, tmp_path, write_spec):
    """--floating-base, `base: floating` in a description, and the URDF's own floating joint from
    a massless root link (world) to the base: the same equations."""
    path, _, module = derived("solo12")
    text = open(path).read()
    start = text.index(">", text.index("<robot")) + 1
    own = tmp_path / "solo_world.urdf"
    own.write_text(text[:start] + '\n  <link name="world"/>\n  <joint name="float" type="floating">'
                   '<parent link="world"/><child link="base_link"/></joint>' + text[start:])
    described = write_spec(f"urdf: {path}\nbase: floating\n", "solo.yaml")
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    q, v, a = next(_states(model, np.random.default_rng(17), 1))
    for source in (own, described):
        other = import_python(derive_for_code(load_spec(source)), tmp_path)
        assert other.COORDINATES == module.COORDINATES
        assert np.abs(other.D(q) - module.D(q)).max() < 1e-12
        assert np.abs(other.inverse_dynamics(q, v, a) - module.inverse_dynamics(q, v, a)).max() < 1e-10


def test_the_configuration_functions_take_batches(satellite):
    """A batch of configurations with one v: each row as the function gives it alone."""
    rng = np.random.default_rng(23)
    q = satellite.normalize(rng.normal(size=(5, 7)))
    v = rng.normal(size=6)
    moved = satellite.integrate(q, v, 0.2)
    assert moved.shape == (5, 7)
    assert np.abs(moved - np.array([satellite.integrate(row, v, 0.2) for row in q])).max() < 1e-15
    assert np.abs(satellite.difference(q, moved) - 0.2 * v).max() < 1e-12
    rates = satellite.configuration_rate(q, v)
    assert np.abs(rates - np.array([satellite.configuration_rate(row, v) for row in q])).max() < 1e-15


def test_a_spinning_racket_turns_over_and_keeps_its_energy_and_momentum(tmp_path, run_cli):
    """simulate of a free body spun about its intermediate axis: T and |L| constant to 1e-9 over
    20 s, the quaternion unit to 1e-12 at every row, and the spin about y reverses (the flip)."""
    path = SPECS / "tennis_racket.yaml"
    status, out, err = run_cli("simulate", path, "--duration", "20", "--initial",
                               "racket_wx=0.05, racket_wy=10, racket_wz=0.01", "--plot", tmp_path / "flip.png",
                               "-o", tmp_path)
    assert status == 0, err
    assert (tmp_path / "flip.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = np.genfromtxt(tmp_path / "tennis_racket.csv", delimiter=",", names=True)
    module = import_python(derive_for_code(load_spec(path)), tmp_path)
    q = np.column_stack([rows[name] for name in module.COORDINATES])
    v = np.column_stack([rows[name] for name in module.VELOCITIES])
    assert len(rows) == 2001 and np.abs(np.linalg.norm(q[:, 3:7], axis=1) - 1).max() < 1e-12
    T = np.einsum("pi,pij,pj->p", v, module.D(q), v) / 2
    assert np.abs(T - rows["T"]).max() < 1e-12 and np.abs(T / T[0] - 1).max() < 1e-9
    momentum = np.einsum("pij,pj->pi", module.centroidal_map(q), v)  # (linear, angular about the com), world
    L = np.linalg.norm(momentum[:, 3:], axis=1)
    assert np.abs(L / L[0] - 1).max() < 1e-9 and np.abs(momentum[:, :3]).max() < 1e-12
    assert np.abs(momentum[:, 3:] - momentum[0, 3:]).max() < 1e-9 * L[0]  # the vector, in the world's axes
    flips = np.count_nonzero(np.diff(np.sign(rows["racket_wy"])))
    assert flips >= 4 and rows["racket_wy"].min() < -9.9  # turned right over, again and again


def test_simulate_reads_a_free_flyers_velocities_and_refuses_a_zero_quaternion(write_spec, run_cli):
    path = SPECS / "tennis_racket.yaml"
    status, out, err = run_cli("simulate", path, "--duration", "0.1", "--initial",
                               "racket_qw=2, racket_qx=2, racket_x=1, racket_vz=0.5")
    assert status == 0, err
    header, first, *_, last = out.splitlines()
    start, end = dict(zip(header.split(","), map(float, first.split(",")))), dict(
        zip(header.split(","), map(float, last.split(","))))
    assert abs(start["racket_qw"] - 0.5**0.5) < 1e-15 and start["racket_qx"] == start["racket_qw"]
    # the body moves along its own z axis, which the quaternion (a quarter turn about x) turned to -y
    assert abs(end["racket_y"] + 0.05) < 1e-12 and abs(end["racket_x"] - 1) < 1e-12
    status, out, err = run_cli("simulate", path, "--duration", "0.01", "--samples", "2", "--initial",
                               "racket_qw=1e300, racket_qy=-1e300")  # (its square would overflow)
    assert status == 0 and out.splitlines()[1].split(",")[5:8] == [repr(-0.5**0.5), "0.0", repr(0.5**0.5)], out + err
    for initial, expected in (("racket_qw=0", "quaternion"), ("racket_wq=1", "free-flyer's velocity"),
                              ("racket_x'=1", "neither a coordinate")):
        status, out, err = run_cli("simulate", path, "--initial", initial)
        assert status == 2 and expected in err and "Traceback" not in err, (initial, err)
    path = write_spec("""
        name: sat
        coordinates: []
        parameters: {m: 1.0}
        bodies:
          hub: {joint: {type: floating}, mass: m, inertia: [1, 2, 3]}
        inputs:
          tx: {torque: [1, 0, 0], body: hub, axes: body}
        """)
    status, out, err = run_cli("simulate", path, "--duration", "1", "--samples", "3", "--initial", "hub_wx=1",
                               "--input", "tx=-hub_wx")  # feedback on a base velocity: w' = -w
    assert status == 0 and abs(float(out.splitlines()[-1].split(",")[11]) - np.exp(-1)) < 1e-9, out + err
    status, out, err = run_cli("simulate", path, "--input", "tx=dot(hub_x)")
    assert status == 2 and "its rates are no coordinate's" in err and "hub_vx" in err, err


def _rpy_matrix(roll, pitch, yaw):
    """Rz(yaw) Ry(pitch) Rx(roll), the zyx form's rotation."""
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(roll), -s(roll)], [0, s(roll), c(roll)]])
    Ry = np.array([[c(pitch), 0, s(pitch)], [0, 1, 0], [-s(pitch), 0, c(pitch)]])
    Rz = np.array([[c(yaw), -s(yaw), 0], [s(yaw), c(yaw), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def test_the_quadrotor_in_zyx_angles_and_with_a_quaternion_is_one_motion(tmp_path):
    """specs/quadrotor.yaml (roll-pitch-yaw coordinates, q' the velocity) and the same quadrotor
    on a free-flyer: at states matched by the map between their rates (v_linear = R^T p', the body
    rates = E(roll, pitch) (roll', pitch', yaw')), the same energy, and under the same thrusts the
    same motion for a second (the position and the rotation matrix to 1e-9)."""
    from scipy.integrate import solve_ivp
    from scipy.spatial.transform import Rotation

    text = (SPECS / "quadrotor.yaml").read_text()
    (tmp_path / "zyx").mkdir(), (tmp_path / "flyer").mkdir()
    zyx = import_python(derive_for_code(load_spec(SPECS / "quadrotor.yaml")), tmp_path / "zyx")
    quaternion_text = text.replace("coordinates: [x, y, z, phi, theta, psi]\n", "coordinates: []\n").replace(
        "{type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]}", "{type: floating}")
    (tmp_path / "quadrotor.yaml").write_text(quaternion_text)
    flyer = import_python(derive_for_code(load_spec(tmp_path / "quadrotor.yaml")), tmp_path / "flyer")
    assert flyer.NQ == 7 and zyx.NQ == 6
    rng = np.random.default_rng(5)
    for _ in range(3):
        q0, qd0 = np.r_[rng.normal(size=3), rng.uniform(-0.6, 0.6, size=3)], rng.normal(size=6)
        roll, pitch, yaw = q0[3:]
        R = _rpy_matrix(roll, pitch, yaw)
        E = np.array([[1, 0, -np.sin(pitch)], [0, np.cos(roll), np.sin(roll) * np.cos(pitch)],
                      [0, -np.sin(roll), np.cos(roll) * np.cos(pitch)]])
        q, v = np.r_[q0[:3], Rotation.from_matrix(R).as_quat()], np.r_[R.T @ qd0[:3], E @ qd0[3:]]
        assert abs(zyx.energy(q0, qd0)[0] - flyer.energy(q, v)[0]) < 1e-12
        u = 1.2 * 9.81 / 4 + rng.normal(scale=0.3, size=4)
        ends = []
        for module, start in ((zyx, np.r_[q0, qd0]), (flyer, np.r_[q, v])):
            run = solve_ivp(lambda t, x: module.state_derivative(t, x, u), (0, 1), start, method="DOP853",
                            rtol=1e-12, atol=1e-12)
            ends.append(run.y[:, -1])
        end_zyx, end_flyer = ends
        assert np.abs(end_zyx[:3] - end_flyer[:3]).max() < 1e-9
        turned = Rotation.from_quat(end_flyer[3:7] / np.linalg.norm(end_flyer[3:7])).as_matrix()
        assert np.abs(_rpy_matrix(*end_zyx[3:6]) - turned).max() < 1e-9
        assert np.abs(turned.T @ end_zyx[6:9] - end_flyer[7:10]).max() < 1e-9  # the linear velocity


def test_a_sole_point_and_the_forces_on_it_agree_with_pinocchio(tmp_path, write_spec, run_cli):
    """Solo12 on a free-flyer with a `frames:` point at a sole (below the foot link's frame) and a
    contact force there as three world-axes inputs: the point's Jacobian is Pinocchio's of a frame
    placed there (LOCAL_WORLD_ALIGNED), and the force's columns of B are its linear rows
    transposed (J^T f, the generalized force of f at the point)."""
    path = _robot("solo12")
    spec = write_spec(f"""
        urdf: {path}
        base: floating
        frames:
          FL_sole: {{body: FL_FOOT, position: [0.01, -0.02, -0.016]}}
        inputs:
          f_x: {{force: [1, 0, 0], body: FL_FOOT, at: [0.01, -0.02, -0.016]}}
          f_y: {{force: [0, 1, 0], body: FL_FOOT, at: [0.01, -0.02, -0.016]}}
          f_z: {{force: [0, 0, 1], body: FL_FOOT, at: [0.01, -0.02, -0.016]}}
        """, name="solo_contact.yaml")
    module = import_python(derive_for_code(load_spec(spec)), tmp_path)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    foot = model.frames[model.getFrameId("FL_FOOT")]
    sole = pin.SE3(np.eye(3), np.array([0.01, -0.02, -0.016]))
    model.addFrame(pin.Frame("FL_sole", foot.parentJoint, model.getFrameId("FL_FOOT"), foot.placement * sole,
                             pin.FrameType.OP_FRAME))
    data = model.createData()
    assert module.INPUTS[-3:] == ("f_x", "f_y", "f_z") and module.B(pin.neutral(model)).shape == (18, 15)
    for q, v, _ in _states(model, np.random.default_rng(3)):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, model.getFrameId("FL_sole"), pin.LOCAL_WORLD_ALIGNED)
        assert np.abs(module.jacobian_FL_sole(q) - J).max() < 1e-10
        assert np.abs(module.frame_FL_sole(q)[0] - data.oMf[model.getFrameId("FL_sole")].translation).max() < 1e-12
        assert np.abs(module.B(q)[:, 12:] - J[:3].T).max() < 1e-10
    bad = write_spec(spec.read_text().replace("f_z: {force: [0, 0, 1], body: FL_FOOT", "f_z: {force: [0, 0, 1], body: FL_TOE"),
                     name="bad_contact.yaml")
    status, _, err = run_cli("derive", bad, "-f", "python", "-o", tmp_path / "bad.py")
    assert status == 2 and "there is no body 'FL_TOE'" in err and ":8:33:" in err and not (tmp_path / "bad.py").exists(), err




def test_check_holds_for_a_free_flyer_and_finds_wrong_equations(write_spec, run_cli):
    """check in v: D symmetric and positive definite, dD/dt - 2C skew along the motion, G the
    derivative of V along each velocity's motion, and Hamel's equations (Kirchhoff's w x p terms on
    the base's rows) computed from T, V and R alone; wrong C and G fail them."""
    import dataclasses

    from lagrangegen.check import check

    equations = derive_for_code(load_spec(write_spec(ARMED_SATELLITE)))
    report = check(equations)
    assert report.ok and len(report.findings) == 7, report.findings
    assert report.degrees_of_freedom == 8 and report.coordinates[-2:] == ("a'", "b'")
    failed = lambda **matrices: {f.name.split(" at ")[0] for f in check(dataclasses.replace(
        equations, engine=dataclasses.replace(equations.engine, **matrices))).findings if not f.ok}
    C, G = equations.engine.C, equations.engine.G
    hamel = "D v' + C v + G + F equals Hamel's equations of L = T - V and R (in v)"
    assert failed(C=C * 2) == {"dD/dt - 2C skew-symmetric", hamel}
    assert failed(C=C.T) == {hamel}  # skew still, but other forces
    assert failed(G=G * 2) == {"G = V's derivative along each velocity's motion", hamel}
    # the joints' friction is theirs (a free-flyer's 7 coordinates have 6 velocities)
    module = import_python(equations, write_spec(ARMED_SATELLITE).parent)
    v = np.r_[np.zeros(6), 0.05, 0.7]
    assert np.abs(module.F(module.normalize(np.r_[np.zeros(3), 0, 0, 0, 1, 0.1, 0.2]), v)
                  - np.r_[np.zeros(6), 0.5 * np.tanh(0.5), 0.21]).max() < 1e-15
    status, out, err = run_cli("check", SPECS / "tennis_racket.yaml", "--no-cache")
    assert status == 0 and "6 degrees of freedom (racket_vx, racket_vy" in out and "FAIL" not in out, out + err
