"""`lagrangegen simulate` (issue 14): the motion integrated from the generated Python, checked
against conservation of energy, the power balance, and the pendulum's closed-form period."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from conftest import ALL_SPECS, SPECS, sweep
from lagrangegen.derivation import derive_for_code
from lagrangegen.spec import load_spec

scipy = pytest.importorskip("scipy")
pytest.importorskip("matplotlib")

from lagrangegen.simulate import Settings, module_of, simulate  # noqa: E402 (after the skips)

PENDULUM = """
    name: pendulum
    coordinates: [theta]
    parameters: {m: 1.0, l: 0.7, g: 9.81, b: 0.0}
    bodies:
      bob: {mass: m, com: [l*sin(theta), -l*cos(theta)]}
    gravity: [0, -g]
    dampers:
      - {coefficient: b, on: theta}
"""


def _code(path):
    return derive_for_code(load_spec(path))


def _energy(run):
    return run.column("T") + run.column("V")


def test_the_double_pendulums_energy_drifts_less_than_1e_8_in_10_s():
    run = simulate(_code(SPECS / "double_pendulum.yaml"), Settings(duration=10, initial="theta1=1.2, theta2=-0.7"))
    energy = _energy(run)
    scale = max(np.abs(run.column("T")).max(), np.abs(run.column("V")).max())
    assert run.conservative and np.abs(energy - energy[0]).max() / scale < 1e-8
    assert np.ptp(run.column("theta2")) > 1  # it moved


def test_a_damped_systems_energy_never_increases_and_balances_its_dissipation(write_spec):
    equations = _code(write_spec(PENDULUM))
    run = simulate(equations, Settings(duration=5, initial="theta=2.5", parameters=("b=0.3",)))
    energy = _energy(run)
    assert not run.conservative
    assert np.all(np.diff(energy) <= 1e-12 * np.abs(energy).max())
    assert energy[-1] < energy[0] - 1  # it lost energy
    assert np.abs(energy - energy[0] - run.work).max() < 1e-4 * np.abs(energy).max()  # the trapezoid rule's error


def test_the_pendulums_period_equals_the_closed_form_to_1e_8(write_spec):
    """T = 4 sqrt(l/g) K(sin^2(theta0/2)), K the complete elliptic integral of the first kind."""
    from scipy.optimize import brentq
    from scipy.special import ellipk

    theta0, l, g = 1.3, 0.7, 9.81
    run = simulate(_code(write_spec(PENDULUM)), Settings(duration=6, initial=f"theta={theta0}"))
    rate = lambda t: run.solution.sol(t)[1]
    t = run.column("t")
    changes = [brentq(rate, t[k], t[k + 1], xtol=1e-14) for k in range(1, len(t) - 1)
               if np.sign(rate(t[k])) != np.sign(rate(t[k + 1]))]
    period = changes[1] - 0.0 if len(changes) >= 2 else None  # q' = 0 at 0, T/2, T, ...
    expected = 4 * np.sqrt(l / g) * ellipk(np.sin(theta0 / 2) ** 2)
    assert period == pytest.approx(expected, rel=1e-8)
    assert changes[0] == pytest.approx(expected / 2, rel=1e-8)


def test_the_csv_names_its_columns_and_keeps_full_precision(run_cli, tmp_path):
    target = tmp_path / "run.csv"
    status, _, err = run_cli("simulate", SPECS / "cart_pole.yaml", "--duration", "1", "--initial", "theta=0.2",
                             "--input", "force=0.5*sin(t)", "-o", target)
    assert status == 0, err
    rows = list(csv.reader(io.StringIO(target.read_text())))
    assert rows[0] == ["t", "x", "theta", "x'", "theta'", "force", "T", "V"]
    table = np.array(rows[1:], dtype=float)
    assert len(table) == 101 and table[0, 0] == 0 and table[-1, 0] == 1.0
    assert table[0, 2] == 0.2 and np.allclose(table[:, 5], 0.5 * np.sin(table[:, 0]), rtol=0, atol=1e-15)
    assert all(float(repr(float(x))) == float(x) for x in rows[5][1:])


@pytest.mark.parametrize("path", sweep(ALL_SPECS, left_out={"panda", "puma560"}), ids=lambda p: p.stem)
def test_every_spec_simulates_with_a_plot_and_an_animation(path, run_cli, tmp_path):
    missing = [p.name.text for p in load_spec(path).parameters if p.default is None]  # (arm3_symbolic's)
    values = ["--param", ", ".join(f"{name}=1" for name in missing)] if missing else []
    if "coulomb:" in path.read_text() and "coulomb_smoothing:" not in path.read_text():  # (the RX-90's)
        status, _, err = run_cli("simulate", path, "--duration", "0.4", *values)
        assert status == 2 and ":16: chain link 1: Coulomb friction fc sign(q') jumps at rest" in err
        return
    drawn = any(b.position is not None for b in derive_for_code(load_spec(path)).model.bodies)
    if not drawn:  # rotors alone (a belt drive's): no animation, said; the CSV and the plot are written
        status, _, err = run_cli("simulate", path, "--duration", "0.2", "--animate", tmp_path / "run.gif",
                                 "--plot", tmp_path / "first.png", *values)
        assert status == 0 and "no animation written" in err and not (tmp_path / "run.gif").exists()
        assert (tmp_path / "first.png").is_file()
    status, out, err = run_cli("simulate", path, "--duration", "0.4", "--plot", tmp_path / "run.png",
                               *(["--animate", tmp_path / "run.gif"] if drawn else []), *values)
    assert status == 0, err
    assert out.startswith("t,") and len(out.splitlines()) == 42
    assert (tmp_path / "run.png").stat().st_size > 10_000
    assert not drawn or (tmp_path / "run.gif").stat().st_size > 1_000
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".lagrangegen-")]


@pytest.mark.parametrize("arguments, message", [
    (["--initial", "theta1=__import__('os').system('true')"], "--initial:1:"),
    (["--initial", "theta1=(1"], "--initial:1:"),
    (["--initial", "theta3=1"], "is neither a coordinate"),
    (["--initial", "theta1=theta2"], "is a coordinate"),
    (["--initial", "theta1=sqrt(-1)"], "--initial:1:8: sqrt(-1) is not a real number"),
    (["--initial", "theta1=1e308*10"], "--initial:1:8: the number 1.000e+309 is beyond the range"),
    (["--initial", "theta1"], "expected NAME=VALUE"),
    (["--param", "m1=lambda: 0"], "--param:1:"),
    (["--param", "zz=1"], "is not a parameter"),
    (["--input", "u=1"], "is not an input"),
    (["--duration", "-1"], "--duration"),
    (["--method", "euler"], "--method:1:1: --method: 'euler' is not one of"),
    (["--rtol", "0"], "--rtol"),
    (["--plot", "run.txt"], "--plot"),
    # issue 23: bounded before the run, and no name given twice
    (["--duration", "1e308"], "--duration: 1e+308 s at 100 rows a second is more than 1,000,000 rows"),
    (["--duration", "1e7"], "--duration: 1e+07 s"),
    (["--samples", "1000000000"], "--samples: from 2 to 1,000,000 rows"),
    (["--samples", "1"], "--samples: from 2"),
    (["--time-limit", "0"], "--time-limit: must be a positive number"),
    (["--initial", "theta1=0.3, theta1=0.5"], "--initial:1:13: --initial: 'theta1' is given twice"),
    (["--param", "m1=2", "--param", "m1=3"], "--param: 'm1' is given twice"),
])
def test_hostile_options_are_located_errors_and_nothing_runs(arguments, message, run_cli, tmp_path, monkeypatch):
    import lagrangegen.simulate as simulation

    monkeypatch.setattr(simulation, "simulate", lambda *a, **k: pytest.fail("ran"))
    status, out, err = run_cli("simulate", SPECS / "double_pendulum.yaml", *arguments, "-o", tmp_path / "run.csv")
    assert status == 2 and message in err and "Traceback" not in err, err
    assert not (tmp_path / "run.csv").exists()


def test_generated_python_for_solve_ivp():
    """forward_dynamics without u for an unactuated system; state_derivative as solve_ivp's right-hand side."""
    module = module_of(_code(SPECS / "double_pendulum.yaml"))
    q, qd = np.array([0.3, -0.2]), np.array([0.5, 1.0])
    assert np.array_equal(module.forward_dynamics(q, qd), module.forward_dynamics(q, qd, []))
    x = np.concatenate([q, qd])
    assert np.array_equal(module.state_derivative(0.0, x), np.concatenate([qd, module.forward_dynamics(q, qd)]))
    actuated = module_of(_code(SPECS / "cart_pole.yaml"))
    x = np.array([0.1, 0.2, 0.3, 0.4])
    pushed = actuated.state_derivative(1.0, x, lambda t, q, qd: [t * 2.0])
    assert np.array_equal(pushed[2:], actuated.forward_dynamics(x[:2], x[2:], [2.0]))
    assert np.array_equal(actuated.state_derivative(0.0, np.stack([x, x]), [2.0])[1], pushed)


def test_a_body_known_by_its_angle_is_drawn_as_a_bar(run_cli, tmp_path):
    """The ball-and-beam's beam (an angle and an inertia, no centre of mass) turns at the origin
    as a bar: the animation's points include it, and its angle is the coordinate."""
    from lagrangegen.simulate import Settings, prepare, simulate

    path = tmp_path / "beam.yaml"
    path.write_text("name: beam\ncoordinates: [theta, r]\nparameters: {m: 0.1, J: 0.5, g: 9.81}\ngravity: [0, -g]\n"
                    "bodies:\n  beam: {angle: theta, inertia: J}\n"
                    "  ball: {mass: m, com: [r*cos(theta), r*sin(theta)]}\n")
    equations = derive_for_code(load_spec(path))
    settings = Settings(0.3, "theta=0.1, r=0.5", (), ())
    prepare(equations, settings)
    run = simulate(equations, settings)
    assert run.points.shape[1] == 2 and np.allclose(run.points[:, 0], 0)
    assert np.allclose(run.angles[:, 0], run.column("theta")) and np.isnan(run.angles[:, 1]).all()
    status, _, err = run_cli("simulate", path, "--duration", "0.3", "--initial", "theta=0.1, r=0.5",
                             "--animate", tmp_path / "beam.gif")
    assert status == 0, err
    assert (tmp_path / "beam.gif").stat().st_size > 1_000


def test_a_drive_train_is_drawn_as_turning_disks(run_cli, tmp_path, monkeypatch):
    """The belt drive's motor and load (angles and inertias, nothing that moves from its place) are
    disks in a row, each named, each spoke at its own angle; the ball-and-beam keeps its bar."""
    import lagrangegen.plots as plots

    drawn = {}
    for kind in ("_rotors", "_links"):
        monkeypatch.setattr(plots, kind, lambda axes, run, angles, *rest, _real=getattr(plots, kind), _kind=kind:
                            drawn.setdefault(_kind, (run, angles, _real(axes, run, angles, *rest)))[2])
    status, _, err = run_cli("simulate", SPECS / "belt_drive_flexible.yaml", "--duration", "0.5", "--input", "tau=1",
                             "--output", tmp_path / "run.csv", "--animate", tmp_path / "belt.gif")
    assert status == 0, err
    run, angles, _ = drawn.pop("_rotors")
    assert not drawn and run.bodies == ("motor", "load") and (tmp_path / "belt.gif").stat().st_size > 1_000
    assert np.allclose(angles[:, 0], run.column("theta_m")) and not np.allclose(angles[:, 0], 0)
    path = tmp_path / "beam.yaml"
    path.write_text("name: beam\ncoordinates: [theta, r]\nparameters: {m: 0.1, J: 0.5, g: 9.81}\ngravity: [0, -g]\n"
                    "bodies:\n  beam: {angle: theta, inertia: J}\n"
                    "  ball: {mass: m, com: [r*cos(theta), r*sin(theta)]}\n")
    status, _, err = run_cli("simulate", path, "--duration", "0.3", "--initial", "theta=0.1, r=0.5",
                             "--output", tmp_path / "beam.csv", "--animate", tmp_path / "beam.gif")
    assert status == 0 and list(drawn) == ["_links"], err


def test_plots_are_titled_and_labelled_with_the_units(run_cli, tmp_path, monkeypatch):
    """The description's units: label the axes and the legends (rates per the unit of t), the
    title names the system; a unit of a name that is not declared, or no plain text, is refused."""
    from lagrangegen import plots

    text = ("name: pendulum\ndescription: A damped pendulum\ncoordinates: [theta]\n"
            "parameters: {m: 1, l: 1, g: 9.81, c: 0.5}\nunits: {theta: rad, t: s}\ngravity: [0, -g]\n"
            "bodies:\n  bob: {mass: m, com: [l*sin(theta), -l*cos(theta)]}\ndampers:\n  - {on: theta, coefficient: c}\n")
    path = tmp_path / "pendulum.yaml"
    path.write_text(text)
    seen = {}
    original = plots.plot
    monkeypatch.setattr(plots, "plot", lambda run, target: (seen.setdefault("run", run), original(run, target)))
    status, _, err = run_cli("simulate", path, "--duration", "0.5", "--initial", "theta=1", "--plot", tmp_path / "p.png")
    assert status == 0, err
    run = seen["run"]
    assert run.title == "pendulum: A damped pendulum" and dict(run.units) == {"theta": "rad", "t": "s"}
    import matplotlib.pyplot as plt
    monkeypatch.setattr(plt, "close", lambda figure: seen.setdefault("figure", figure))
    original(run, tmp_path / "again.png")
    figure = seen["figure"]
    assert [axes.get_ylabel() for axes in figure.axes[:2]] == ["q [rad]", "q' [rad/s]"]
    assert figure.axes[-1].get_xlabel() == "t [s]" and figure._suptitle.get_text() == run.title
    assert [t.get_text() for t in figure.axes[1].get_legend().get_texts()] == ["theta' [rad/s]"]
    path.write_text(text.replace("theta: rad,", "thetaa: rad,"))
    status, _, err = run_cli("derive", path, "--no-cache")
    assert status == 2 and "units: 'thetaa' is not a coordinate, input, parameter or t (did you mean 'theta'?)" in err
    path.write_text(text.replace("theta: rad,", "theta: '$\\\\input{x}',"))
    status, _, err = run_cli("derive", path, "--no-cache")
    assert status == 2 and "is not a unit as plots show it" in err
