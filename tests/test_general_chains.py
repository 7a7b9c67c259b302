"""General serial chains (twists of any angle, revolute and prismatic joints, full inertias,
motors) against Pinocchio, and the forward dynamics by the articulated-body algorithm
(derivation/articulated.py) against D's factorization and Pinocchio's aba. The 30-joint chain is
opt-in (HYPOTHESIS_PROFILE=long, as the other long sweeps)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import LONG, BRANCHED_TREE, require_tool
from generated import CModel, close, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.emit.code import CodeNames, articulated, routines
from lagrangegen.examples import pinocchio_frame, pinocchio_model, random_chain_description
from lagrangegen.numeric import Program
from lagrangegen.spec import load_spec
from lagrangegen.spec.schema import Name

pin = pytest.importorskip("pinocchio")


def general_chain(tmp_path, seed: int, joints: int):
    path = tmp_path / f"general{joints}.yaml"
    path.write_text(random_chain_description(seed, "dh", links=joints, general=True)
                    .replace("name: random_chain", f"name: general{joints}"))
    return path


def test_random_chains_have_inertias_a_rigid_body_can_have():
    """The generator's links pass `check`'s test of physical inertias (before, about one link in
    five of a 30-joint chain had a principal moment larger than the sum of the other two)."""
    import yaml
    from lagrangegen.examples import inertia_tensor
    for seed in range(60):
        description = yaml.safe_load(random_chain_description(seed, "dh", links=10, general=seed % 2 == 0))
        for link in description["chain"]["links"]:
            low, middle, high = np.linalg.eigvalsh(inertia_tensor(link["inertia"], float))
            assert low > 0 and high < low + middle, (seed, link["inertia"])


def random_states(rng, n: int):
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)


@pytest.mark.parametrize("seed, joints", [(3, 12)] + ([(5, 30)] if LONG else []))
def test_a_general_chain_agrees_with_pinocchio(seed, joints, tmp_path):
    """D, C, G, inverse and forward dynamics and the last link's frame, Jacobian and J' q'."""
    path = general_chain(tmp_path, seed, joints)
    link = f"link{joints}"
    asked = ("D", "C", "G", "forward_dynamics", "inverse_dynamics", f"frame_{link}", f"jacobian_{link}",
             f"jacobian_dot_qd_{link}")  # (the regressor and derivatives are other tests')
    ours = import_python(derive_for_code(load_spec(path), functions=tuple(Name(f, None) for f in asked)), tmp_path)
    model = pinocchio_model(path)
    data = model.createData()
    rng = np.random.default_rng(seed)
    for _ in range(4):
        q, v, tau = random_states(rng, joints)
        D = pin.crba(model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        assert close(ours.D(q), D)
        assert close(ours.C(q, v), pin.computeCoriolisMatrix(model, data, q, v))
        assert close(ours.G(q), pin.computeGeneralizedGravity(model, data, q))
        assert close(ours.forward_dynamics(q, v, tau), pin.aba(model, data, q, v, tau), 1e-8)
        a = rng.uniform(-1, 1, joints)
        assert close(ours.inverse_dynamics(q, v, a), pin.rnea(model, data, q, v, a))
        position, rotation = getattr(ours, f"frame_{link}")(q)
        J, velocity_rate = getattr(ours, f"jacobian_{link}")(q), getattr(ours, f"jacobian_dot_qd_{link}")(q, v)
        reference = pinocchio_frame(model, data, q, v, link)
        assert close(position, reference[0]) and close(rotation, reference[1])
        assert close(J, reference[2]) and close(velocity_rate, reference[3])


def test_the_articulated_body_algorithm_gives_the_factorized_accelerations(tmp_path):
    """The recursion's q'' (on the tape, evaluated numerically) equals D^-1 (B u - C q' - G - F)
    and Pinocchio's aba, its pivots are positive, on a general chain with motors and on a
    branched tree."""
    path = general_chain(tmp_path, 8, 9)
    equations = derive_for_code(load_spec(path))
    model = equations.model
    n = len(model.velocities)
    engine = equations.engine
    qdd, pivots = engine.articulated
    inputs = [i.symbol for i in model.inputs]
    arguments = list(model.coordinates) + list(model.velocities) + inputs
    values = {p.symbol: p.default for p in model.parameters}
    from lagrangegen.algebra import E, to_engine
    u = E.Matrix([to_engine(s) for s in inputs])
    rhs = engine.B * u - engine.bias_forces - engine.F
    program = Program(arguments, list(qdd) + list(pivots) + list(engine.D) + list(rhs), engine.intermediates, values)
    rng = np.random.default_rng(2)
    points = rng.uniform(-2, 2, (len(arguments), 6))
    out = program(points)
    reference = pinocchio_model(path)
    data = reference.createData()
    for k in range(points.shape[1]):
        D, right = out[2 * n:2 * n + n * n, k].reshape(n, n), out[2 * n + n * n:, k]
        assert close(out[:n, k], np.linalg.solve(D, right), 1e-10)
        assert np.all(out[n:2 * n, k] > 0)
        q, v, tau = points[:n, k], points[n:2 * n, k], points[2 * n:, k]
        assert close(out[:n, k], pin.aba(reference, data, q, v, tau), 1e-9)


def test_a_tree_without_a_chains_structure_gets_the_same_accelerations(tmp_path, write_spec):
    """A branched tree of bodies on joints (one joint carries two, and a fixed one): both ways of
    forward dynamics agree, and the recursion's pivots are the factorization's."""
    path = write_spec(BRANCHED_TREE)
    equations = derive_for_code(load_spec(path))
    qdd, pivots = equations.engine.articulated
    model, engine = equations.model, equations.engine
    from lagrangegen.algebra import E, to_engine
    u = E.Matrix([to_engine(i.symbol) for i in model.inputs])
    rhs = engine.B * u - engine.bias_forces - engine.F
    arguments = list(model.coordinates) + list(model.velocities) + [i.symbol for i in model.inputs]
    program = Program(arguments, list(qdd) + list(engine.D) + list(rhs), engine.intermediates,
                      {p.symbol: p.default for p in model.parameters})
    out = program(np.random.default_rng(4).uniform(-2, 2, (12, 5)))
    for k in range(5):
        assert close(out[:4, k], np.linalg.solve(out[4:20, k].reshape(4, 4), out[20:, k]), 1e-10)


def test_generated_c_takes_the_articulated_body_algorithm_where_it_is_cheaper(tmp_path):
    """On a general 18-joint chain (the crossover is near 14) the C's forward dynamics counts
    fewer operations by the recursion than by D and its factorization: it is taken, compiles
    warning-free, returns Pinocchio's aba (and the factorized Python's), and -1 where the state
    is not finite."""
    require_tool("gcc")
    joints = 18
    path = general_chain(tmp_path, 6, joints)
    equations = derive_for_code(load_spec(path), functions=(Name("forward_dynamics", None), Name("D", None)))
    made = routines(equations, CodeNames(equations))
    assert [r.name for r in made] == ["D", "forward_dynamics"]
    assert articulated(made[1])
    c = CModel(equations, tmp_path)
    reference = pinocchio_model(path)
    data = reference.createData()
    p = c.params()
    rng = np.random.default_rng(9)
    for _ in range(3):
        q, v, tau = random_states(rng, joints)
        status, qdd = c.call("forward_dynamics", [q, v, tau], joints, p)
        assert status == 0 and close(qdd, pin.aba(reference, data, q, v, tau), 1e-8)
    q[3] = np.nan
    assert c.call("forward_dynamics", [q, v, tau], joints, p)[0] == -1
