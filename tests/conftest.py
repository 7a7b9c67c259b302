from __future__ import annotations

import os
import shutil
import sys
import textwrap
from functools import lru_cache
from pathlib import Path

import pytest

from lagrangegen.derivation import derive, derive_for_code
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
from lagrangegen.spec.schema import free_flyer_body

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
# The open trees (the loops over every spec test what they have: inverse dynamics, linearize, the
# regressor); the mechanisms with constraints are tested in test_constraints.
CONSTRAINED_SPECS = sorted(p for p in SPECS.glob("*.yaml") if "\nconstraints:" in p.read_text())
# Free-flyers (a quaternion, the equations in v: no expanded formulation, no regressor) in test_free_flyer
FREE_FLYER_SPECS = sorted(p for p in SPECS.glob("*.yaml") if free_flyer_body(load_spec(p)) is not None)
ALL_SPECS = sorted(p for p in SPECS.glob("*.yaml") if p not in CONSTRAINED_SPECS + FREE_FLYER_SPECS)
# The expanded equations of the Panda and of the RX-90 (78 symbolic parameters) take minutes to
# print and lambdify: they are left out of the per-spec loops that need them; their generated code
# (seconds to derive) has its own tests in test_chains and test_formulations.
EXPANDABLE_SPECS = [p for p in ALL_SPECS if p.stem not in ("panda", "rx90")]
# Described by explicit bodies, small enough for sympy's simplify in an independent check.
EXPLICIT_SPECS = [p for p in ALL_SPECS if "\nchain:" not in p.read_text()]
# A branched tree of bodies on joints: one joint carries two, a tilted prismatic axis, a turned
# origin, a fixed joint between two moving ones (test_general_chains, test_compact)
BRANCHED_TREE = """
name: tree
coordinates: [a, b, c, d]
parameters: {g: 9.81}
gravity: [0, 0, -g]
inputs: {ta: a, tb: b, tc: c, td: d}
bodies:
  hip: {parent: world, joint: {type: revolute, coordinate: a, axis: [0, 0, 1]}, mass: 2, com: [0.1, 0, 0],
        inertia: [0.1, 0.2, 0.3]}
  left: {parent: hip, joint: {type: revolute, coordinate: b, axis: [0, 1, 0], origin: {xyz: [0.2, 0.1, 0]}},
         mass: 1, com: [0, 0, -0.3], inertia: [0.05, 0.05, 0.01, 0.01, 0, 0]}
  right: {parent: hip, joint: {type: prismatic, coordinate: c, axis: [0.6, 0, 0.8],
          origin: {xyz: [0.2, -0.1, 0], rpy: [0.3, -0.2, 0.1]}}, mass: 1.5, com: [0, 0.1, -0.2], inertia: [0.04, 0.06, 0.02]}
  tool: {parent: right, joint: {type: fixed, origin: {xyz: [0, 0, -0.2], rpy: [0.5, 0, 0]}}, mass: 0.3,
         com: [0.02, 0, 0], inertia: [0.001, 0.002, 0.003]}
  foot: {parent: tool, joint: {type: revolute, coordinate: d, axis: [-1, 0, 0], origin: {xyz: [0, 0, -0.2]}},
         mass: 0.5, com: [0.05, 0, 0], inertia: [0.01, 0.01, 0.01]}
"""

# A free-flyer with a revolute and a prismatic joint on it, gravity and friction (test_free_flyer, test_latex)
ARMED_SATELLITE = """
name: armed
coordinates: [a, b]
parameters: {m: 1.5, g: 9.81}
gravity: [0, 0, -g]
bodies:
  hub: {joint: {type: floating}, mass: 2*m, com: [0.1, 0, -0.1], inertia: [2, 2.5, 3, 0.1, 0, -0.2]}
  arm: {parent: hub, joint: {type: revolute, coordinate: a, axis: [0, 1, 1]}, mass: m, com: [1, 0, 0],
        inertia: [0.1, 0.2, 0.2]}
  hand: {parent: arm, joint: {type: prismatic, coordinate: b, axis: [1, 0, 0], origin: {xyz: [1, 0, 0]}},
         mass: m, com: [0.2, 0.1, 0], inertia: [0.1, 0.1, 0.1]}
dampers:
  - {on: a, coulomb: 0.5, coulomb_smoothing: 0.1}
  - {on: b, coefficient: 0.3}
"""


@lru_cache(maxsize=None)
def equations_of(path: Path):
    """The expanded equations (text, LaTeX, check), derived once per session: Equations are immutable."""
    return derive(build_model(load_spec(path)))


@lru_cache(maxsize=None)
def code_equations_of(path: Path):
    """The equations generated code is made from (`derive --format python/c`): for the Panda
    the recursive formulation, so comparing them with `equations_of` tests one against the other."""
    return derive_for_code(load_spec(path))


def require_tool(name: str) -> str:
    """The tool's path; the test is skipped where it is missing, but in CI that is a failure."""
    found = shutil.which(name)
    if found is None:
        if os.environ.get("CI"):
            pytest.fail(f"{name} is missing in CI: .ci/run must install it")
        pytest.skip(f"{name} is not installed")
    return found


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true",
                     help="rewrite the golden files in tests/golden from the current output")


@pytest.fixture(autouse=True)
def own_cache(tmp_path_factory, monkeypatch):
    """Each test its own empty cache folder (for the commands it runs, in this process or in
    others): no result of another test, or of the user, is ever found."""
    monkeypatch.setenv("LAGRANGEGEN_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))


@pytest.fixture
def write_spec(tmp_path):
    """Write a description (dedented) to a file and return its path."""

    def write(text: str, name: str = "system.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write


@pytest.fixture
def run_cli(monkeypatch, capsys):
    """Run `lagrangegen ARGS...` in this process; returns (exit status, stdout, stderr)."""
    from lagrangegen import cli

    def run(*args) -> tuple[int, str, str]:
        monkeypatch.setattr(sys, "argv", ["lagrangegen", *map(str, args)])
        try:
            cli.main()
            status = 0
        except SystemExit as exit_:
            status = exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
        out = capsys.readouterr()
        return status, out.out, out.err

    return run


# The long sweeps (HYPOTHESIS_PROFILE=long, docs/testing.md): many more cases of the property
# tests, and the cases of the per-case comparisons marked `sweep`, which every run leaves out
# otherwise: the larger robots and chains, whose kind the cases kept already cover (the suite's
# budget is ten minutes on two cores).
LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
SWEEP = pytest.mark.sweep


def sweep(cases, kept: set[str] | None = None, left_out: set[str] = frozenset()) -> list:
    """A parametrized test's cases: those named in `kept` (or all but those `left_out`) in every
    run, the others marked `sweep` (long runs only). A case's name: a path's stem, a string, a
    tuple's first element's name."""
    def name(case) -> str:
        case = case[0] if isinstance(case, tuple) else case
        return case.stem if isinstance(case, Path) else Path(str(case)).stem
    names = {name(c) for c in cases}
    unknown = ((kept or set()) | set(left_out)) - names
    assert not unknown, f"no such cases: {sorted(unknown)}"
    kept = names - set(left_out) if kept is None else kept
    return [case if name(case) in kept else pytest.param(*(case if isinstance(case, tuple) else (case,)), marks=SWEEP)
            for case in cases]


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running (the Panda); run with -m slow or by default in CI")
    config.addinivalue_line("markers", "sweep: a case of a long sweep, run with HYPOTHESIS_PROFILE=long only")


def pytest_collection_modifyitems(config, items):
    if LONG:
        return
    left_out = [item for item in items if item.get_closest_marker("sweep")]
    if left_out:
        config.hook.pytest_deselected(items=left_out)
        items[:] = [item for item in items if not item.get_closest_marker("sweep")]


def pinocchio_chains(seeds: tuple[int, int]) -> list:
    """(name, source) of the chains compared with Pinocchio: the PUMA (standard DH), the Panda
    (modified DH) and random chains of both conventions; a source is a spec or (seed, convention).
    The Panda and the second seed's chains are the long sweep's (the Panda has its own tests in
    test_chains)."""
    return sweep([("puma560", SPECS / "puma560.yaml"), ("panda", SPECS / "panda.yaml")] + [
        (f"random_{convention}_{seed}", (seed, convention)) for seed in seeds for convention in ("dh", "modified_dh")],
        {"puma560", f"random_dh_{seeds[0]}", f"random_modified_dh_{seeds[0]}"})


def generated_and_pinocchio(name: str, source, folder: Path):
    """For one of `pinocchio_chains`: (the generated Python module, the compiled C (CModel), and
    Pinocchio's model of it with its data)."""
    from generated import CModel, import_python
    from lagrangegen.examples import pinocchio_model
    path = chain_path(name, source, folder)
    equations = derive_for_code(load_spec(path))
    model = pinocchio_model(path)
    return import_python(equations, folder), CModel(equations, folder), model, model.createData()


def chain_path(name: str, source, folder: Path, extra: str = "") -> Path:
    """The description of one of `pinocchio_chains`: a random chain written to `folder` (with
    `extra` appended), a spec as it is."""
    if not isinstance(source, tuple):
        return source
    from lagrangegen.examples import random_chain_description
    path = folder / f"{name}.yaml"
    path.write_text(random_chain_description(*source) + extra)
    return path
