"""The regressor and base parameters (issue 15, item 3): Y against Pinocchio's
computeJointTorqueRegressor (its inertias' dynamic parameters moved to our link frames by
Pinocchio's own SE3 action), Y pi = inverse dynamics for every spec in Python and C, and the base
regressor of full column rank reproducing inverse dynamics, its size for the PUMA and the Panda."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import generated_and_pinocchio, pinocchio_chains, sweep, ALL_SPECS, SPECS, code_equations_of
from generated import CModel, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.derivation.regressor import STANDARD, base_parameters
from lagrangegen.examples import robots_folder
from lagrangegen.spec import load_spec

pin = pytest.importorskip("pinocchio")


def _states(rng, n, count=5):
    return [tuple(rng.uniform(-2, 2, n) for _ in range(3)) for _ in range(count)]


def pinocchio_in_our_frames(model, data, q, qd, qdd, placements):
    """Pinocchio's regressor with each joint's 10 columns for the parameters in the link's frame
    at `placements[joint]` (an SE3 in the joint's frame): Y_joint T, with T the linear map from
    parameters there to parameters in the joint frame, found from ten random inertias moved by
    Pinocchio's SE3.act."""
    Y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd)
    rng = np.random.default_rng(7)
    blocks = []
    for joint in range(1, model.njoints):
        inertias = [pin.Inertia.Random() for _ in range(10)]
        here = np.array([i.toDynamicParameters() for i in inertias]).T
        there = np.array([placements[joint].act(i).toDynamicParameters() for i in inertias]).T
        blocks.append(Y[:, 10 * (joint - 1):10 * joint] @ there @ np.linalg.inv(here))
    del rng
    return np.hstack(blocks)



@pytest.mark.parametrize("name, source", pinocchio_chains((8, 9)), ids=lambda x: x if isinstance(x, str) else "")
def test_regressor_of_chains_equals_pinocchios(name, source, tmp_path):
    python, c, model, data = generated_and_pinocchio(name, source, tmp_path)
    # the link frames (frames linkN of pinocchio_model): standard DH's far-end ones, else the joints'
    placements = {model.frames[model.getFrameId(f"link{j}")].parentJoint: model.frames[model.getFrameId(f"link{j}")].placement
                  for j in range(1, model.njoints)}
    names = python.PARAMETER_VECTOR_NAMES
    links = [names.index(f"link{j}.{p}") for j in range(1, model.njoints) for p in STANDARD]
    n = model.nq
    for q, qd, qdd in _states(np.random.default_rng(4), n):
        Y = python.regressor(q, qd, qdd)
        assert np.allclose(Y[:, links], pinocchio_in_our_frames(model, data, q, qd, qdd, placements), rtol=1e-9, atol=1e-9)
        tau = python.inverse_dynamics(q, qd, qdd)
        assert np.allclose(Y @ python.parameter_vector(), tau, rtol=1e-10, atol=1e-10)
        expected = pin.rnea(model, data, q, qd, qdd) + python.F(q, qd)  # (its rnea has the motors' armature)
        assert np.allclose(tau, expected, rtol=1e-9, atol=1e-9)
        _, Y_c = c.call("regressor", [q, qd, qdd], n * len(names), c.params())
        assert np.allclose(Y_c.reshape(n, -1), Y, rtol=1e-12, atol=1e-12)


def test_regressor_of_urdf_robots_equals_pinocchios(tmp_path):
    """URDF link frames are the joints': Pinocchio's columns as they are (fixed links merged into
    the link carrying them, as ours)."""
    folder = robots_folder()
    if folder is None:
        pytest.skip("example-robot-data is not installed")
    path = folder / "ur_description/urdf/ur5_robot.urdf"
    equations = derive_for_code(load_spec(path))
    python = import_python(equations, tmp_path)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    names = python.PARAMETER_VECTOR_NAMES
    moving = [name for name in dict.fromkeys(n.rsplit(".", 1)[0] for n in names)]
    columns = [names.index(f"{link}.{p}") for link in moving for p in STANDARD]
    for q, qd, qdd in _states(np.random.default_rng(5), model.nv, 3):
        Y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd)
        assert np.allclose(python.regressor(q, qd, qdd)[:, columns], Y, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("path", sweep(ALL_SPECS, left_out={"panda", "rx90"}), ids=lambda p: p.stem)
def test_regressor_and_base_regressor_give_inverse_dynamics_for_every_spec(path, tmp_path):
    equations = code_equations_of(path)
    python, c = import_python(equations, tmp_path), CModel(equations, tmp_path)
    n = len(equations.model.coordinates)
    # (the base parameters are found at the defaults, 1 where there is none: arm3_symbolic's
    # symbolic geometry makes its combinations hold for those values)
    missing = {p.symbol.name: 1.0 for p in equations.model.parameters if p.default is None}
    params = c.params(missing)
    pi, beta = python.parameter_vector(missing), python.base_parameter_vector(missing)
    stacked = []
    for q, qd, qdd in _states(np.random.default_rng(6), n, 40):
        tau = python.inverse_dynamics(q, qd, qdd, missing)
        assert np.allclose(python.regressor(q, qd, qdd, missing) @ pi, tau, rtol=1e-10, atol=1e-10)
        Yb = python.base_regressor(q, qd, qdd, missing)
        assert np.allclose(Yb @ beta, tau, rtol=1e-9, atol=1e-9)
        stacked.append(Yb)
    _, Yb_c = c.call("base_regressor", [q, qd, qdd], n * len(beta), params)
    assert np.allclose(Yb_c.reshape(n, -1), Yb, rtol=1e-12, atol=1e-12)
    _, beta_c = c.call("base_parameter_vector", [], len(beta), params)
    assert np.allclose(beta_c, beta, rtol=1e-12, atol=1e-12)
    # full column rank: the smallest singular value of the scaled columns well away from zero
    W = np.vstack(stacked)
    W = W / np.linalg.norm(W, axis=0)
    assert np.linalg.matrix_rank(W, tol=1e-8) == W.shape[1] == len(python.BASE_PARAMETER_NAMES)
    assert np.allclose(python.BASE_COMBINATION @ pi, beta, rtol=1e-12, atol=1e-12)
    assert python.regressor(q, qd, qdd, missing)[:, list(python.BASE_COLUMNS)] == pytest.approx(Yb)


@pytest.mark.parametrize("name, standard, base", [("puma560", 78, 52), ("panda", 70, 43)])
def test_the_number_of_base_parameters(name, standard, base, tmp_path):
    """The Panda: 43 (Gaz et al. 2019 find the same); the PUMA 560: 36 of the links, 4 rotor
    inertias (those of joints 1 and 2 regroup with the links'), 12 friction coefficients."""
    python = import_python(code_equations_of(SPECS / f"{name}.yaml"), tmp_path)
    assert len(python.PARAMETER_VECTOR_NAMES) == standard
    assert len(python.BASE_PARAMETER_NAMES) == base
    if name == "puma560":
        inertial = [b for b in python.BASE_PARAMETER_NAMES if ".fv" not in b and ".fc" not in b]
        assert len(inertial) == 40 and sum(b.startswith("motor") for b in inertial) == 4


def test_base_parameters_of_a_known_regressor():
    """Columns 0 and 2 equal, column 3 twice column 1, column 4 zero: base (0, 1) as
    pi0 + pi2 and pi1 + 2 pi3."""
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(2, 30, 2))
    Y = np.stack([a, b, a, 2 * b, 0 * a], axis=-1)
    found = base_parameters(Y, ("p0", "p1", "p2", "p3", "p4"))
    assert found.kept == (0, 1)
    assert np.allclose(found.combination, [[1, 0, 1, 0, 0], [0, 1, 0, 2, 0]])
    assert found.names == ("p0 + p2", "p1 + 2*p3")


def test_derive_regressor_prints_the_base_parameters(run_cli):
    status, out, err = run_cli("derive", SPECS / "puma560.yaml", "--regressor")
    assert status == 0, err
    assert "Base parameters (52)" in out and "Standard parameters pi (78" in out
    assert "beta8 = -0.18645124*link2.m + link2.Izz" in out
    assert max(map(len, out.splitlines())) <= 100
    status, _, err = run_cli("derive", SPECS / "puma560.yaml", "--regressor", "--format", "c")
    assert status == 2 and "--regressor goes with --format text" in err
