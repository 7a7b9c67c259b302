"""Structural properties for every example, checked independently of `check`, and `check`
shown to detect violations."""

from __future__ import annotations

import dataclasses

import pytest
import sympy as sp

import numpy as np

from conftest import EXPLICIT_SPECS, SPECS, EXPANDABLE_SPECS, equations_of
from generated import import_python, random_parameters
from lagrangegen.algebra import E, Tape, to_engine
from lagrangegen.check import check
from lagrangegen.derivation import derive, derive_for_people
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec


@pytest.mark.parametrize("path", EXPLICIT_SPECS, ids=lambda p: p.stem)
def test_skew_symmetry_of_dD_dt_minus_2C(path):
    eq = equations_of(path)
    q, qd = eq.model.coordinates, eq.model.velocities
    n = len(q)
    D_dot = sp.zeros(n, n)
    for coordinate, rate in zip(q, qd):
        D_dot += eq.D.diff(coordinate) * rate
    N = D_dot - 2 * eq.C
    for i in range(n):
        for j in range(i, n):
            assert sp.simplify(N[i, j] + N[j, i]) == 0, (i, j)
    assert eq.D == eq.D.T


@pytest.mark.parametrize("path", [p for p in EXPANDABLE_SPECS if p not in EXPLICIT_SPECS], ids=lambda p: p.stem)
def test_skew_symmetry_of_chains_numerically(path, tmp_path):
    """dD/dt by central differences of the generated D; N = dD/dt - 2C must satisfy N + N^T = 0."""
    eq = equations_of(path)
    module = import_python(eq, tmp_path)
    rng = np.random.default_rng(8)
    n = len(eq.model.coordinates)
    params = {s.name: v for s, v in random_parameters(eq, rng).items()}
    for _ in range(10):
        q, qd = rng.uniform(-np.pi, np.pi, (2, n))
        h = 1e-6
        D_dot = sum((module.D(q + h * e, params) - module.D(q - h * e, params)) / (2 * h) * v
                    for e, v in zip(np.eye(n), qd))
        N = D_dot - 2 * module.C(q, qd, params)
        assert np.abs(N + N.T).max() < 1e-6 * max(1.0, np.abs(D_dot).max())


@pytest.mark.parametrize("path", EXPANDABLE_SPECS, ids=lambda p: p.stem)
def test_check_passes_for_every_example(path):
    """Every property holds, but the PUMA 560's consensus inertias (link 1 has only its joint
    axis's moment, link 3's moments break the triangle inequality): what check must report."""
    report = check(equations_of(path))
    failed = [f for f in report.findings if not f.ok]
    if path.stem == "puma560":
        assert [f.name for f in failed] == [INERTIAS_PHYSICAL] and "'link1'" in failed[0].detail
    else:
        assert report.ok, failed
    assert len(report.findings) == 7


def _altered(equations, **matrices):
    """The equations with some engine matrices replaced (the sympy views follow)."""
    return dataclasses.replace(equations, engine=dataclasses.replace(equations.engine, **matrices))


def test_check_detects_a_wrong_coriolis_matrix():
    eq = equations_of(SPECS / "two_link_planar.yaml")
    doubled = {f.name.split(" at ")[0]: f.ok for f in check(_altered(eq, C=eq.engine.C * 2)).findings}
    assert doubled["dD/dt - 2C skew-symmetric"] is False
    # C^T keeps C + C^T, hence the skew property, but it gives other forces C q':
    transposed = {f.name.split(" at ")[0]: f.ok for f in check(_altered(eq, C=eq.engine.C.T)).findings}
    assert transposed["dD/dt - 2C skew-symmetric"] is True
    assert transposed["D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq'"] is False


def test_check_detects_a_wrong_gravity_vector():
    eq = equations_of(SPECS / "two_link_planar.yaml")
    broken = _altered(eq, G=eq.engine.G * 2)
    assert not {f.name: f.ok for f in check(broken).findings}["G = dV/dq"]


def _recursive_equations_of(path):
    return derive(build_model(load_spec(path), expanded=False), tape=Tape())


INERTIAS_PHYSICAL = "inertias physical (principal moments >= 0, each at most the sum of the other two)"


def _failed(equations) -> set[str]:
    """The properties that fail, but for the inertias that are not physical (a fact of the
    description, not of the equations: the PUMA's consensus parameters are such)."""
    report = check(equations)
    return {f.name.split(" at ")[0] for f in report.findings if not f.ok and f.name != INERTIAS_PHYSICAL}


def _mutations(equations):
    """Wrong equations, each breaking some property: by name, the altered equations."""
    D, C, G = equations.engine.D, equations.engine.C, equations.engine.G
    n = D.shape[0]
    asymmetric = E.Matrix(D)
    asymmetric[0, n - 1] = asymmetric[0, n - 1] + 1
    shifted = E.Matrix(G)
    shifted[n - 1] = shifted[n - 1] + E.sin(to_engine(equations.model.coordinates[0]))
    return {"C doubled": _altered(equations, C=C * 2), "C transposed": _altered(equations, C=C.T),
            "G doubled": _altered(equations, G=G * 2), "G shifted": _altered(equations, G=shifted),
            "D asymmetric": _altered(equations, D=asymmetric), "D negated": _altered(equations, D=-D)}


@pytest.mark.parametrize("name", ["puma560", "scara", "arm3_symbolic", "spherical_pendulum", "cart_pole"])
def test_check_of_the_recursive_formulation_finds_what_the_expanded_one_finds(name):
    """The recursive formulation is checked numerically, the expanded one symbolically: the same
    wrong equations must fail the same properties (and the right ones none)."""
    path = SPECS / f"{name}.yaml"
    expanded, recursive = equations_of(path), _recursive_equations_of(path)
    assert recursive.formulation == "recursive" and expanded.formulation == "expanded"
    assert _failed(recursive) == _failed(expanded) == set()
    found = {}
    for (what, wrong_expanded), wrong_recursive in zip(_mutations(expanded).items(), _mutations(recursive).values()):
        found[what] = _failed(wrong_recursive)
        assert found[what] == _failed(wrong_expanded), what
    assert "dD/dt - 2C skew-symmetric" in found["C doubled"]
    assert "D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq'" in found["C transposed"]
    assert "G = dV/dq" in found["G doubled"] and "G = dV/dq" in found["G shifted"]
    assert "D symmetric" in found["D asymmetric"] and "D positive definite" in found["D negated"]


def test_check_reads_the_recursive_formulation_where_the_expanded_one_is_large(run_cli):
    """The Panda's D expanded has 3,421 terms: `check` verifies its recursive equations, numerically."""
    equations = derive_for_people(load_spec(SPECS / "panda.yaml"))
    assert equations.formulation == "recursive" and equations.engine.intermediates
    assert derive_for_people(load_spec(SPECS / "puma560.yaml")).formulation == "expanded"
    assert _failed(equations) == set()
    status, out, _ = run_cli("check", SPECS / "panda.yaml")
    assert status == 0 and out.count("  ok  ") == 7 and "D symmetric at 20 sampled states" in out
    wrong = _altered(equations, C=equations.engine.C.T)
    assert _failed(wrong) == {"D q'' + C q' + G + F equals d/dt(dL/dq') - dL/dq + dR/dq'"}


def test_check_command_exits_1_for_an_indefinite_inertia(write_spec, run_cli):
    path = write_spec("""
        name: negative_mass
        coordinates: [x]
        parameters: {m: 1.0}
        kinetic: [-m/2*dot(x)**2]
    """)
    status, out, _ = run_cli("check", path)
    assert status == 1
    assert "FAIL  D positive definite" in out


def test_check_names_the_coordinate_that_moves_no_mass(write_spec, run_cli):
    """Romeo's URDF turns its hands' finger joints on massless links: D is singular there (its
    smallest eigenvalue -2e-19, rounding), which `check` says in those words."""
    path = write_spec("""
        name: massless_wrist
        coordinates: [theta, phi]
        parameters: {m: 1.0, l: 0.5, g: 9.81}
        bodies:
          arm: {mass: m, com: [l*sin(theta), -l*cos(theta)]}
          wrist: {mass: 0, inertia: 0, com: [2*l*sin(theta), -2*l*cos(theta)], angle: phi}
    """)
    status, out, _ = run_cli("check", path)
    assert status == 1
    assert "FAIL  D positive definite" in out and "D is singular, phi moves no mass or inertia" in out
    path = write_spec("""
        name: only_the_sum_moves
        coordinates: [theta, phi]
        parameters: {m: 1.0, l: 0.5}
        bodies:
          bob: {mass: m, com: [l*sin(theta + phi), -l*cos(theta + phi)]}
    """)
    status, out, _ = run_cli("check", path)
    assert status == 1 and "the motion 0.707 theta' - 0.707 phi' moves no mass or inertia" in out, out


def test_check_command_reports_actuation(run_cli):
    status, out, _ = run_cli("check", SPECS / "cart_pole.yaml")
    assert status == 0
    assert "2 degrees of freedom (x, theta), 1 input (force): underactuated" in out
    status, out, _ = run_cli("check", SPECS / "two_link_planar.yaml")
    assert "fully actuated" in out and out.count("  ok  ") == 7


def test_parameters_without_default_are_sampled_and_said(write_spec, run_cli):
    path = write_spec("""
        name: no_defaults
        coordinates: [x]
        parameters: {m: null, k: 3.0}
        inputs: {f: x}
        bodies: {b: {mass: m, com: [x, 0]}}
        springs: [{stiffness: k, on: x}]
    """)
    status, out, _ = run_cli("check", path)
    assert status == 0 and "sampled in [0.5, 2]: m" in out
