"""--functions and the description's functions: (contract section 7): only the functions asked
for, and those they are computed from, are derived and written; an unknown name is exit 2,
located where the description has it, listing the system's names, and nothing is written."""

from __future__ import annotations

import ast
import subprocess

import pytest

from conftest import SPECS, require_tool
from generated import C_FLAGS

PUMA = SPECS / "puma560.yaml"


def defined_functions(source: str) -> set[str]:
    return {node.name for node in ast.parse(source).body if isinstance(node, ast.FunctionDef)
            and not node.name.startswith("_")}


def c_functions(header: str, prefix: str) -> set[str]:
    found = set()
    for line in header.splitlines():
        if line.startswith(("void ", "int ")) and f" {prefix}_" in line:
            found.add(line.split(f"{prefix}_", 1)[1].split("(", 1)[0])
    return found - {"default_params"}


def test_python_has_only_the_functions_asked_for(run_cli, tmp_path):
    status, _, error = run_cli("derive", PUMA, "--format", "python", "-o", tmp_path, "--functions", "D, G,forward_dynamics",
                               "--no-cache")
    assert status == 0, error
    source = (tmp_path / "puma560.py").read_text()
    assert defined_functions(source) == {"D", "G", "forward_dynamics", "state_derivative"}
    assert "Only these functions were asked for" in source and "--functions D,G,forward_dynamics" in source
    namespace: dict = {}
    exec(compile(source, "puma560.py", "exec"), namespace)
    assert namespace["forward_dynamics"]([0.1] * 6, [0.2] * 6, [0.0] * 6).shape == (6,)


def test_c_has_only_the_functions_asked_for_and_compiles_warning_free(run_cli, tmp_path):
    require_tool("gcc")
    status, _, error = run_cli("derive", PUMA, "--format", "c", "-o", tmp_path, "--functions", "linearize", "--no-cache")
    assert status == 0, error
    header = (tmp_path / "puma560.h").read_text()
    # linearize is computed from these: they are written with it
    assert c_functions(header, "puma560") == {"D", "B", "forward_dynamics", "inverse_dynamics_derivatives",
                                              "input_jacobian", "linearize"}
    subprocess.run(["gcc", *C_FLAGS, "-O1", "-c", str(tmp_path / "puma560.c"), "-o", str(tmp_path / "puma560.o")],
                   check=True, capture_output=True, text=True)
    status, _, error = run_cli("derive", PUMA, "--format", "c", "-o", tmp_path / "DCG", "--functions", "DCG", "--no-cache")
    assert status == 0, error
    assert c_functions((tmp_path / "DCG" / "puma560.h").read_text(), "puma560") == {"DCG"}
    # no factorization is written without anything that solves (it would be an unused static function)
    subprocess.run(["gcc", *C_FLAGS, "-O1", "-c", str(tmp_path / "DCG" / "puma560.c"), "-o", str(tmp_path / "d.o")],
                   check=True, capture_output=True, text=True)


def test_an_unknown_function_is_refused_listing_the_valid_ones(run_cli, tmp_path):
    out = tmp_path / "out"
    status, _, error = run_cli("derive", PUMA, "--format", "c", "-o", out, "--functions", "D,Coriolis", "--no-cache")
    assert status == 2
    assert "unknown generated function 'Coriolis'" in error and "D, C, G, DCG" in error and "frame_link6" in error
    assert "Traceback" not in error and not out.exists()
    status, _, error = run_cli("derive", PUMA, "--format", "latex", "--functions", "D")
    assert status == 2 and "--functions goes with a code format (python, c, cpp, octave, casadi)" in error


def test_the_descriptions_functions_key(run_cli, write_spec, tmp_path):
    text = PUMA.read_text() + "functions: [DCG, jacobian_link6]\n"
    path = write_spec(text, "arm.yaml")
    status, _, error = run_cli("derive", path, "--format", "python", "-o", tmp_path, "--no-cache")
    assert status == 0, error
    assert defined_functions((tmp_path / "puma560.py").read_text()) == {"DCG", "jacobian_link6"}
    # the option overrides the key
    (tmp_path / "g").mkdir()
    status, _, error = run_cli("derive", path, "--format", "python", "-o", tmp_path / "g", "--functions", "G", "--no-cache")
    assert status == 0, error
    assert defined_functions((tmp_path / "g" / "puma560.py").read_text()) == {"G"}
    line = text.count("\n")
    bad = write_spec(PUMA.read_text() + "functions: [D, jacobian_link9]\n", "bad.yaml")
    status, _, error = run_cli("derive", bad, "--format", "c", "-o", tmp_path / "bad", "--no-cache")
    assert status == 2 and f"bad.yaml:{line}:16: functions: unknown generated function 'jacobian_link9'" in error
    assert not (tmp_path / "bad").exists()
    empty = write_spec(PUMA.read_text() + "functions: []\n", "empty.yaml")
    status, _, error = run_cli("derive", empty, "--format", "c", "-o", tmp_path / "e")
    assert status == 2 and "list at least one" in error


@pytest.mark.parametrize("spec, asked, expected", [
    ("four_bar.yaml", "constrained_dynamics",
     {"D", "B", "inverse_dynamics", "constraint", "constraint_jacobian", "constraint_rate", "constraint_bias",
      "constrained_dynamics", "constrained_dynamics_baumgarte", "forward_dynamics", "assemble", "project"}),
    ("four_bar.yaml", "constraint_jacobian", {"constraint_jacobian"}),
    ("tennis_racket.yaml", "D", {"D"}),
    ("tennis_racket.yaml", "forward_dynamics",
     {"forward_dynamics", "integrate", "difference", "normalize", "configuration_rate"}),
])
def test_constrained_and_free_flyer_systems_take_a_selection(spec, asked, expected, run_cli, tmp_path):
    require_tool("gcc")
    status, _, error = run_cli("derive", SPECS / spec, "--format", "c", "-o", tmp_path, "--functions", asked, "--no-cache")
    assert status == 0, error
    name = spec.removesuffix(".yaml")
    assert c_functions((tmp_path / f"{name}.h").read_text(), name) == expected
    subprocess.run(["gcc", *C_FLAGS, "-O1", "-c", str(tmp_path / f"{name}.c"), "-o", str(tmp_path / "x.o")],
                   check=True, capture_output=True, text=True)
    status, _, error = run_cli("derive", SPECS / spec, "--format", "python", "-o", tmp_path, "--functions", asked,
                               "--no-cache")
    assert status == 0, error
    compile((tmp_path / f"{name}.py").read_text(), "x.py", "exec")
