"""Compact C (emit/compact.py, templates/c/compact.c.j2): D, C, G, DCG, inverse and forward
dynamics as loops over a table of the links give what the straight-line C gives, on general
chains, trees of bodies on joints, chains with springs, friction, motors, coupled inputs and
symbolic parameters, and Pinocchio's results; they compile warning-free whatever subset is
asked; systems the loops do not model keep straight-line code; --compact is checked."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from conftest import ARMED_SATELLITE, BRANCHED_TREE, SPECS, SWEEP, require_tool
from generated import C_WARNING_FLAGS, CXX_FLAGS, CModel, close, random_parameters
from lagrangegen.derivation import derive_for_code
from lagrangegen.emit import compact
from lagrangegen.emit.c import render_c
from lagrangegen.emit.code import CodeNames, routines
from lagrangegen.examples import random_chain_description
from lagrangegen.spec import load_spec
from lagrangegen.spec.schema import Name

SPRINGY = """
name: springy
description: springs, a potential term, friction, a motor, a prismatic joint and a coupled input
coordinates: [q1, q2, q3]
parameters: {m1: 1.2, m2: 0.8, m3: 0.5, l1: 0.4, k: 30.0, b: 0.2, g: 9.81}
gravity: [0, 0, -g]
inputs: {u1: q1, u2: q2 - q3}
chain:
  convention: dh
  links:
    - {joint: revolute, coordinate: q1, d: 0.1, a: l1, alpha: pi/2, mass: m1, com: [-0.2, 0, 0],
       inertia: [0.01, 0.02, 0.02], motor: {ratio: 50, inertia: 1e-5}, damping: b, coulomb: 0.3}
    - {joint: prismatic, coordinate: q2, theta: 0.3, a: 0.2, alpha: -pi/2, mass: m2, com: [0, 0.05, -0.1],
       inertia: [0.01, 0.01, 0.005]}
    - {joint: revolute, coordinate: q3, a: 0.3, alpha: 0.4, mass: m3, com: [-0.15, 0.01, 0],
       inertia: [0.002, 0.01, 0.01], damping: 0.1}
springs:
  - {stiffness: k, on: q2, rest: 0.1}
  - {stiffness: 5, on: q1 - q3}
potential: [m3*g*0.01*sin(q3)]
"""

LOOPED = ("D", "C", "G", "DCG", "inverse_dynamics", "forward_dynamics")
SUBSETS = [("G",), ("inverse_dynamics",), ("forward_dynamics",), ("D",), ("C", "G"), LOOPED]  # of the looped functions


def both(equations, folder):
    """The straight-line and the compact C of the equations, compiled."""
    (folder / "straight").mkdir()
    (folder / "loops").mkdir()
    files = render_c(equations, "always")
    source = files[f"{equations.model.name}.c"]
    assert "_tree_" in source and "_tree_solve(links" in source and "_ldlt_substitute" not in source
    return (CModel(equations, folder / "straight", files=render_c(equations, "never")),
            CModel(equations, folder / "loops", files=files))


def assert_same_functions(equations, straight, loops, seed: int = 1, states: int = 3):
    """Every looped function gives the straight-line one's values, at random parameters and states."""
    n, m = straight.n, straight.m
    rng = np.random.default_rng(seed)
    compared = 0
    for _ in range(states):
        values = {s.name: v for s, v in random_parameters(equations, rng).items()}
        p, p2 = straight.params(values), loops.params(values)
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, n))
        u = rng.uniform(-1, 1, m)
        for name, arguments, size in [("D", [q], n * n), ("C", [q, qd], n * n), ("G", [q], n),
                                      ("inverse_dynamics", [q, qd, qdd], n)]:
            assert close(loops.call(name, arguments, size, p2)[1], straight.call(name, arguments, size, p)[1], 1e-10), name
        assert all(close(a, b, 1e-10) for a, b in zip(loops.DCG(q, qd, p2), straight.DCG(q, qd, p)))
        status, expected = straight.call("forward_dynamics", [q, qd, u], n, p)
        got_status, got = loops.call("forward_dynamics", [q, qd, u], n, p2)
        assert (status == 0) == (got_status == 0)  # (random parameters may make D indefinite)
        if status == 0:
            assert close(got, expected, 1e-8)
            compared += 1
        # linearize solved by D's factor, and by the links' articulated inertias (tree_solve)
        shapes = (4 * n * n, 2 * n * m)
        status, expected = straight.outputs("linearize", [q, qd, u], shapes, p)
        got_status, got = loops.outputs("linearize", [q, qd, u], shapes, p2)
        assert (status == 0) == (got_status == 0)
        if status == 0:
            assert all(close(a, b, 1e-8) for a, b in zip(got, expected))
    return compared


@pytest.mark.parametrize("seed,convention", [pytest.param(0, "dh", marks=SWEEP), (3, "modified_dh")])
def test_loops_give_the_straight_line_functions_on_general_chains(seed, convention, tmp_path):
    require_tool("gcc")
    path = tmp_path / "chain.yaml"
    path.write_text(random_chain_description(seed, convention, links=7, general=True))
    equations = derive_for_code(load_spec(path))
    assert assert_same_functions(equations, *both(equations, tmp_path)) > 0


@pytest.mark.parametrize("text", [SPRINGY, BRANCHED_TREE], ids=["springs_friction_inputs", "tree_with_fixed_joint"])
def test_loops_give_the_straight_line_functions_with_what_the_links_do_not_give(text, tmp_path, write_spec):
    """Springs, potential terms, friction, motors and coupled inputs (straight-line beside the
    loops), and a branched tree with a fixed joint, a tilted prismatic axis and a turned origin."""
    require_tool("gcc")
    equations = derive_for_code(load_spec(write_spec(text)))
    assert assert_same_functions(equations, *both(equations, tmp_path)) > 0


def test_loops_take_symbolic_parameters_from_the_params_struct(tmp_path):
    """The RX-90's inertial parameters and gravity are all symbolic: the table's entries are set
    from p on each call, so other values than the defaults give other results, correctly."""
    require_tool("gcc")
    equations = derive_for_code(load_spec(SPECS / "rx90.yaml"))
    table = compact.link_table(equations, CodeNames(equations))
    assert table is not None and len(table.filled) > 30
    straight, loops = both(equations, tmp_path)
    assert_same_functions(equations, straight, loops, seed=5, states=4)
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, 6)
    heavier = loops.params({"MX2": 8.0, "M3": 30.0})
    assert not close(loops.call("G", [q], 6, heavier)[1], loops.call("G", [q], 6, loops.params())[1])


def test_loops_agree_with_pinocchio_on_a_general_chain(tmp_path):
    """A general 12-joint chain: the compact D, G, inverse and forward dynamics are Pinocchio's
    crba, computeGeneralizedGravity, rnea and aba, and C satisfies C q' = rnea(q, q', 0) - G."""
    require_tool("gcc")
    pin = pytest.importorskip("pinocchio")
    from lagrangegen.examples import pinocchio_model

    path = tmp_path / "general12.yaml"
    path.write_text(random_chain_description(4, "dh", links=12, general=True))
    equations = derive_for_code(load_spec(path), functions=tuple(Name(f, None) for f in LOOPED))
    (tmp_path / "c").mkdir()
    files = render_c(equations, "always")
    loops = CModel(equations, tmp_path / "c", files=files)
    reference = pinocchio_model(path)
    data = reference.createData()
    p = loops.params()
    rng = np.random.default_rng(7)
    n = 12
    for _ in range(3):
        q, v, a = rng.uniform(-2, 2, (3, n))
        D = loops.call("D", [q], n * n, p)[1].reshape(n, n)
        M = pin.crba(reference, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert close(D, M, 1e-9)
        G = loops.call("G", [q], n, p)[1]
        assert close(G, pin.computeGeneralizedGravity(reference, data, q), 1e-9)
        assert close(loops.call("inverse_dynamics", [q, v, a], n, p)[1], pin.rnea(reference, data, q, v, a), 1e-9)
        C = loops.call("C", [q, v], n * n, p)[1].reshape(n, n)
        assert close(C @ v + G, pin.rnea(reference, data, q, v, np.zeros(n)), 1e-9)
        status, qdd = loops.call("forward_dynamics", [q, v, a], n, p)
        assert status == 0 and close(qdd, pin.aba(reference, data, q, v, a), 1e-8)
    q[2] = np.nan
    assert loops.call("forward_dynamics", [q, v, a], n, p)[0] == -1


@pytest.mark.parametrize("spec, asked", [(spec, asked) for asked in SUBSETS for spec in ("puma560", "rx90")
                                         if spec == "puma560" or asked in (("G",), LOOPED)]
                         + [pytest.param("rx90", asked, marks=SWEEP) for asked in SUBSETS[1:-1]])
def test_any_subset_of_looped_functions_compiles_warning_free_as_c99_and_cpp(spec, asked, tmp_path):
    """Each subset writes only the helpers it calls (an unused static function or constant is a
    warning), with numbers in the table (the PUMA) or parameters set from p (the RX-90's)."""
    require_tool("gcc"), require_tool("g++")
    equations = derive_for_code(load_spec(SPECS / f"{spec}.yaml"), functions=tuple(Name(f, None) for f in asked))
    files = render_c(equations, "always")
    assert f"{spec}_links[" in files[f"{spec}.c"]
    assert_compiles_warning_free(files, spec, tmp_path)


def assert_compiles_warning_free(files: dict, name: str, folder):
    """The C files written to `folder` compile without a diagnostic as C99 at -O2 (where gcc's
    flow analysis warns too) and as C++."""
    for file, text in files.items():
        (folder / file).write_text(text)
    for command in (["gcc", *C_WARNING_FLAGS], ["g++", *CXX_FLAGS]):
        result = subprocess.run([*command, "-c", str(folder / f"{name}.c"), "-o", str(folder / "x.o")],
                                capture_output=True, text=True)
        assert result.returncode == 0 and result.stderr == "", result.stderr


def test_systems_the_loops_do_not_model_keep_straight_line_code(write_spec):
    """Explicit bodies (no joints), constraints and a free-flyer: --compact always changes nothing
    (the quadrotor's six joints, three of them sliding, are a chain the loops do model)."""
    paths = [SPECS / "two_link_planar.yaml", SPECS / "four_bar.yaml", write_spec(ARMED_SATELLITE)]
    for path in paths:
        equations = derive_for_code(load_spec(path))
        assert compact.link_table(equations, CodeNames(equations)) is None
        assert render_c(equations, "always") == render_c(equations, "never")
    equations = derive_for_code(load_spec(SPECS / "quadrotor.yaml"))
    assert compact.link_table(equations, CodeNames(equations)) is not None


def test_the_compact_option(tmp_path, run_cli):
    """--compact always writes the table; never does not; with another format it is exit 2."""
    for choice, looped in (("always", True), ("never", False)):
        out = tmp_path / choice
        status, _, error = run_cli("derive", SPECS / "puma560.yaml", "--format", "c", "--compact", choice,
                                   "-o", out, "--no-cache")
        assert status == 0, error
        assert ("puma560_links[" in (out / "puma560.c").read_text()) is looped
    status, _, error = run_cli("derive", SPECS / "puma560.yaml", "--format", "python", "--compact", "always")
    assert status == 2 and "--compact" in error and "Traceback" not in error


def test_auto_takes_the_loops_only_where_the_cost_model_finds_them_cheaper():
    """On the PUMA every straight-line function is small: auto keeps them all; the choice is the
    cost model's (compact.cheaper), by operations and code size, not by the number of joints."""
    equations = derive_for_code(load_spec(SPECS / "puma560.yaml"))
    names = CodeNames(equations)
    made = routines(equations, names)
    table = compact.link_table(equations, names)
    assert compact.compact_functions(made, table, "auto") == set()
    assert compact.compact_functions(made, table, "always") == set(LOOPED)
    for routine in made:
        if routine.name in LOOPED:
            assert compact.cheaper(routine, table) is False
    assert not re.search(r"_links\[", render_c(equations)["puma560.c"])


def test_all_functions_with_the_loops_linearize_as_the_straight_line_code(tmp_path):
    """The default set of functions with --compact always: linearize (composed from the looped
    forward dynamics and D) and the functions left straight-line give the same values."""
    require_tool("gcc")
    equations = derive_for_code(load_spec(SPECS / "puma560.yaml"))
    straight, loops = both(equations, tmp_path)
    n, m = straight.n, straight.m
    rng = np.random.default_rng(2)
    p, p2 = straight.params(), loops.params()
    for _ in range(3):
        q, qd = rng.uniform(-2, 2, (2, n))
        u = rng.uniform(-1, 1, m)
        shapes = (4 * n * n, 2 * n * m)
        status, expected = straight.outputs("linearize", [q, qd, u], shapes, p)
        got_status, got = loops.outputs("linearize", [q, qd, u], shapes, p2)
        assert status == got_status == 0
        assert all(close(a, b, 1e-8) for a, b in zip(got, expected))


def test_linearize_solves_by_the_links_only_where_the_cost_model_finds_it_cheaper():
    """Linearize's 2 n + m columns: D's LDL^T factor costs O(n^2) per column on a chain, the links'
    articulated inertias O(n): the links win on long chains, never on the PUMA, and not on a tree
    of as many links in short branches (its factor is sparse): by operations, not by a size."""
    equations = derive_for_code(load_spec(SPECS / "puma560.yaml"))
    names = CodeNames(equations)
    made = routines(equations, names)
    table = compact.link_table(equations, names)
    parents = list(range(-1, 5))
    assert not compact.solves_by_links(made, table, set(), parents, 6, "auto")
    assert compact.solves_by_links(made, table, set(), parents, 6, "always")
    assert "_tree_solve" not in render_c(equations)["puma560.c"]

    def links_win(parents: list[int]) -> bool:
        rows = tuple({"parent": parent, "index": k} for k, parent in enumerate(parents))
        fake = compact.LinkTable(rows, (), (), ("0.0",) * 3, ())
        return compact.solves_by_links((), fake, {"D"}, parents, len(parents), "auto")  # (D as loops)

    chain = lambda n: list(range(-1, n - 1))
    crossover = next(n for n in range(2, 400) if links_win(chain(n)))
    assert 20 < crossover < 300
    assert all(links_win(chain(n)) for n in range(crossover, crossover + 20))
    fingers = [-1 if k % 4 == 0 else k - 1 for k in range(crossover + 20)]  # four-link branches off the base
    assert not links_win(fingers)


@pytest.mark.parametrize("text", ["puma560", SPRINGY], ids=["puma560", "springs_friction_inputs"])
def test_linearize_by_the_links_beside_straight_line_forward_dynamics(text, tmp_path, write_spec, monkeypatch):
    """Linearize alone (--functions linearize), its solve by the links where forward dynamics
    stays straight-line (the choice auto makes on long chains, forced here) and where it is
    looped too (always): warning-free as C99 and C++, and the factor's A and B."""
    require_tool("gcc"), require_tool("g++")
    path = SPECS / f"{text}.yaml" if text == "puma560" else write_spec(text)
    equations = derive_for_code(load_spec(path), functions=(Name("linearize", None),))
    name = equations.model.name
    for folder in ("factor", "looped", "beside"):
        (tmp_path / folder).mkdir()
    factor = CModel(equations, tmp_path / "factor", files=render_c(equations, "never"))
    looped = CModel(equations, tmp_path / "looped", files=render_c(equations, "always"))
    monkeypatch.setattr(compact, "solves_by_links", lambda *arguments: True)
    files = render_c(equations, "auto")
    source = files[f"{name}.c"]
    assert "_tree_solve(links" in source and "_ldlt_substitute" in source  # (forward dynamics' own solve)
    assert "_tree_accelerations" not in source and f"{name}_forward_dynamics_factored(q, qd, u, p, qdd, L)" in source
    assert_compiles_warning_free(files, name, tmp_path)
    beside = CModel(equations, tmp_path / "beside", files=files)
    n, m = factor.n, factor.m
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd = rng.uniform(-2, 2, (2, n))
        u = rng.uniform(-1, 1, m)
        shapes = (4 * n * n, 2 * n * m)
        status, expected = factor.outputs("linearize", [q, qd, u], shapes, factor.params())
        assert status == 0
        for model in (looped, beside):
            got_status, got = model.outputs("linearize", [q, qd, u], shapes, model.params())
            assert got_status == 0 and all(close(a, b, 1e-8) for a, b in zip(got, expected))
