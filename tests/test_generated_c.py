"""The generated C compiles cleanly (C99 and C++), and agrees with the generated Python."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from conftest import EXPANDABLE_SPECS, SPECS, code_equations_of, equations_of, require_tool, sweep
from generated import C_FLAGS, C_WARNING_FLAGS, CXX_FLAGS, CModel, close, import_python, random_parameters, write_c


@pytest.mark.parametrize("path", [*EXPANDABLE_SPECS, SPECS / "rx90.yaml"], ids=lambda p: p.stem)
def test_c_compiles_warning_free_as_c99_and_cpp(path, tmp_path):
    """The C that `derive --format c` writes (the Panda's: test_chains), at -O2 as C99 (where
    gcc's flow analysis warns too) and as C++."""
    require_tool("gcc"), require_tool("g++")
    header, source = write_c(code_equations_of(path), tmp_path)
    for command in (["gcc", *C_WARNING_FLAGS], ["g++", *CXX_FLAGS]):
        result = subprocess.run([*command, "-c", str(source), "-o", str(tmp_path / "x.o")],
                                capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        assert result.stderr == ""
    # the header alone, included from C++, names only what the contract says
    user = tmp_path / "user.cpp"
    user.write_text(f'#include "{header.name}"\nint main() {{ return {code_equations_of(path).model.name.upper()}_NQ > 0 ? 0 : 1; }}\n')
    subprocess.run(["g++", *CXX_FLAGS[2:], "-I", str(tmp_path), "-c", str(user), "-o", str(tmp_path / "u.o")],
                   check=True, capture_output=True)


@pytest.mark.parametrize("path", EXPANDABLE_SPECS, ids=lambda p: p.stem)
def test_c_agrees_with_python(path, tmp_path):
    require_tool("gcc")
    eq = code_equations_of(path)
    c = CModel(eq, tmp_path)
    py = import_python(eq, tmp_path)
    n, m = c.n, c.m
    rng = np.random.default_rng(3)
    for _ in range(10):
        values = {s.name: v for s, v in random_parameters(eq, rng).items()}
        p = c.params(values)
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, n))
        u = rng.uniform(-1, 1, m)
        assert close(c.call("D", [q], n * n, p)[1].reshape(n, n), py.D(q, values))
        assert close(c.call("C", [q, qd], n * n, p)[1].reshape(n, n), py.C(q, qd, values))
        assert close(c.call("G", [q], n, p)[1], py.G(q, values))
        assert all(close(x, y) for x, y in zip(c.DCG(q, qd, p), py.DCG(q, qd, values)))
        assert close(c.call("F", [q, qd], n, p)[1], py.F(q, qd, values))
        assert close(c.call("B", [q], n * m, p)[1].reshape(n, m), py.B(q, values))
        status, qdd_c = c.call("forward_dynamics", [q, qd, u], n, p)
        assert status == 0 and close(qdd_c, py.forward_dynamics(q, qd, u, values), 1e-9)
        assert close(c.call("inverse_dynamics", [q, qd, qdd], n, p)[1], py.inverse_dynamics(q, qd, qdd, values))


def test_default_params_match_the_description(tmp_path):
    require_tool("gcc")
    eq = equations_of(SPECS / "two_link_planar.yaml")
    p = CModel(eq, tmp_path).params()
    assert [getattr(p, name) for name, _ in p._fields_] == [1.0, 1.0, 1.0, 0.5, 0.5, 0.083, 0.083, 9.81]


def test_forward_dynamics_reports_an_indefinite_inertia(tmp_path):
    require_tool("gcc")
    c = CModel(equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    status, _ = c.call("forward_dynamics", [[0, 0], [0, 0], [1, 1]], 2, c.params({"m1": -10.0, "I1": -1.0}))
    assert status == -1
    status, _ = c.call("forward_dynamics", [[0, 0], [0, 0], [1, 1]], 2, c.params({"m1": float("nan")}))
    assert status == -1


def test_c_has_no_allocation_and_includes_only_math(tmp_path):
    header, source = write_c(equations_of(SPECS / "two_link_planar.yaml"), tmp_path)
    text = header.read_text() + source.read_text()
    includes = [line for line in text.splitlines() if line.startswith("#include")]
    assert includes == ['#include "two_link_planar.h"', "#include <math.h>"]
    for word in ("malloc", "calloc", "realloc", "free", "alloca", "static double"):
        assert not re.search(rf"\b{word}\b", text), word


EVERY_FUNCTION = """
name: every_function
coordinates: [x]
parameters: {k: 1.5, c: -0.5}
bodies:
  m: {mass: 1, com: [x, 0]}
potential:
  - k*(sqrt(2 + x**2) + exp(x/3) + log(2 + x**2) + atan2(x, 2) + asin(x/4) + acos(x/4) + atan(x))
  - k*(sinh(x/2) + cosh(x/2) + tanh(x) + tan(x/5) + x**7/7 + 1/(1 + x**2) + pi*x)
  - abs(c)*sign(c)*x**3
"""


def test_every_function_prints_to_the_same_value_in_python_and_c(write_spec, tmp_path):
    """The code printers write each function of the expression language correctly, in C, and in
    Python for one state (math) and for a batch (numpy): G against sympy's own derivative."""
    import sympy as sp
    require_tool("gcc")
    eq = code_equations_of(write_spec(EVERY_FUNCTION))
    c, py = CModel(eq, tmp_path), import_python(eq, tmp_path)
    x = eq.model.coordinates[0]
    values = {p.symbol: p.default for p in eq.model.parameters}
    expected = sp.lambdify(x, eq.model.total_potential.diff(x).xreplace(values))
    states = np.linspace(-1.9, 1.9, 7)
    batch = py.G(states[:, None])
    for state, batched in zip(states, batch):
        assert close(c.call("G", [[state]], 1, c.params())[1], [expected(state)])
        assert close(py.G([state]), [expected(state)]) and close(batched, [expected(state)])


@pytest.mark.parametrize("path", sweep([SPECS / "puma560.yaml", SPECS / "delta.yaml"], left_out={"delta"}), ids=lambda p: p.stem)
def test_functions_written_in_parts_agree_with_whole_ones(path, tmp_path, monkeypatch):
    """A long function is written as parts passing values in an array (emit.c.STATEMENTS_PER_PART):
    with parts of 20 statements, every function compiles warning-free and gives what the whole
    one gives, forward dynamics' factorization and linearize included."""
    require_tool("gcc"), require_tool("g++")
    import lagrangegen.emit.c as emit_c
    eq = code_equations_of(path)
    whole = CModel(eq, tmp_path)
    monkeypatch.setattr(emit_c, "STATEMENTS_PER_PART", 20)
    files = emit_c.render_c(eq)
    source = files[f"{eq.model.name}.c"]
    assert source.count("_part1(") >= 4, "the test's functions are not written in parts"
    split_folder = tmp_path / "parts"
    split_folder.mkdir()
    parts = CModel(eq, split_folder, files=files)
    for command in (["gcc", *C_FLAGS], ["g++", *CXX_FLAGS]):
        result = subprocess.run([*command, "-c", str(split_folder / f"{eq.model.name}.c"), "-o", str(tmp_path / "x.o")],
                                capture_output=True, text=True)
        assert result.returncode == 0 and result.stderr == "", result.stderr
    n, m = whole.n, whole.m
    functions = re.findall(rf"^(int|void) {eq.model.name}_(\w+)\((.*?)\)$", source, re.M)
    called = 0
    rng = np.random.default_rng(5)
    sizes = {"D": n * n, "C": n * n, "G": n, "F": n, "B": n * m, "qdd": n, "tau": n, "A": 4 * n * n}
    for returns, name, arguments in functions:
        if "_part" in name or name == "default_params":
            continue
        declared = [a.strip() for a in arguments.split(",")]
        ins = [a.split("*")[-1] for a in declared if a.startswith("const double *")]
        outs = [a.split("*")[-1] for a in declared if a.startswith("double *")]
        if "t" in [a.split()[-1] for a in declared] or not all(o in sizes or o == "B" for o in outs):
            continue
        state = {"q": rng.uniform(-1, 1, n), "qd": rng.uniform(-1, 1, n), "qdd": rng.uniform(-1, 1, n),
                 "u": rng.uniform(-1, 1, max(m, 1))}
        out_sizes = [2 * n * max(m, 1) if (o == "B" and name == "linearize") else sizes[o] for o in outs]
        a = whole.outputs(name, [state[i] for i in ins], out_sizes, whole.params())
        b = parts.outputs(name, [state[i] for i in ins], out_sizes, parts.params())
        assert (returns == "void" or a[0] == b[0]) and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a[1], b[1])), name
        called += 1
    assert called >= 6
