"""Declared names never break the generated code (issue 11, class 3): a description that declares
every identifier the generated files mention, every macro of the C compilers and system headers,
every Python builtin and every word of the templates compiles (C99 pedantic, gnu11, C++, and
included after all the system headers) and imports, and computes what the symbolic equations say.
Names of the files themselves (NAME.py, NAME.h) that would shadow a module or a header are refused."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import LONG, SPECS, code_equations_of, require_tool
from generated import C_FLAGS, CModel, close, import_python, reference_functions
from lagrangegen import reserved
from lagrangegen.derivation import derive_for_code
from lagrangegen.emit.c import render_c
from lagrangegen.emit.python import render_python
from lagrangegen.spec import load_spec
from lagrangegen.spec.names import name_problem

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


def hostile_names() -> list[str]:
    """Every name a declared name could collide with in generated code, that a description may
    declare (keywords and the words of the expression language are refused before)."""
    equations = code_equations_of(SPECS / "two_link_planar.yaml")
    generated = render_python(equations) + "".join(render_c(equations).values())
    candidates = (set(_IDENTIFIER.findall(generated)) | reserved.c_macros() | reserved.PYTHON_BUILTINS
                  | reserved.template_identifiers() | {"hostile_NQ", "hostile_NU", "hostile_H", "HOSTILE_NQ",
                                                       "HOSTILE_NU", "HOSTILE_H", "hostile_ldlt_solve", "hostile_D"})
    return sorted(n for n in candidates if name_problem(n) is None and not n.startswith(("zzsum", "zzbody")))


def hostile_description(names: list[str]) -> str:
    """Two coordinates, an input and every other name a parameter, all of them in the equations."""
    first, second, force, *parameters = names
    chunks = [parameters[i:i + 90] for i in range(0, len(parameters), 90)]  # sums nest 100 deep at most
    definitions = "".join(f"  zzsum{k}: {' + '.join(chunk)}\n" for k, chunk in enumerate(chunks))
    total = " + ".join(f"zzsum{k}" for k in range(len(chunks)))
    return (f"name: hostile\ncoordinates: [{first}, {second}]\n"
            f"parameters: {{{', '.join(f'{p!r}: 0.001' for p in parameters)}}}\n"  # quoted: NULL is YAML's null
            f"inputs: {{{force}: {first} - {second}}}\n"
            f"definitions:\n{definitions}"
            f"bodies:\n  zzbody: {{mass: 1 + {total}, com: [{first}, {second}*cos({first})]}}\n"
            f"potential: [\"({total})*({first}**2 + {second}**2)\"]\n")


def _compare_generated(equations, tmp_path) -> None:
    """The generated Python and C against the symbolic equations at a random state."""
    rng = np.random.default_rng(3)
    n, m = len(equations.model.coordinates), len(equations.model.inputs)
    q, qd, u = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, m)
    values = {p.symbol: p.default for p in equations.model.parameters}
    reference = reference_functions(equations, values)
    module = import_python(equations, tmp_path)
    assert close(module.D(q), reference["D"](q)) and close(module.G(q), np.ravel(reference["G"](q)))
    assert close(module.C(q, qd), reference["C"](q, qd)) and close(module.B(q), reference["B"](q))
    D, C, G = module.DCG(q, qd)
    assert close(D, reference["D"](q)) and close(G, np.ravel(reference["G"](q)))
    qdd = module.forward_dynamics(q, qd, u)
    assert close(module.inverse_dynamics(q, qd, qdd), np.ravel(reference["B"](q) @ u), 1e-8)
    compiled = CModel(equations, tmp_path)
    params = compiled.params()
    assert close(compiled.call("D", [q], n * n, params)[1].reshape(n, n), reference["D"](q))
    assert close(compiled.call("G", [q], n, params)[1], np.ravel(reference["G"](q)))
    status, c_qdd = compiled.call("forward_dynamics", [q, qd, u], n, params)
    assert status == 0 and close(c_qdd, qdd, 1e-8)


def _compile_everywhere(header, source, folder) -> None:
    """The source in C99 (pedantic), gnu11 and C++; the header after every system header."""
    everything_c = "".join(f"#include <{h}.h>\n" for h in reserved.C_HEADERS + reserved.POSIX_HEADERS)
    everything_cpp = ("".join(f"#include <{h}.h>\n" for h in reserved.POSIX_HEADERS)
                      + "".join(f"#include <{h}>\n" for h in reserved.CPP_HEADERS))
    user = "#include \"{}\"\nint main(void) {{ {}_params p; {}_default_params(&p); return (int)p.{}; }}\n"
    prefix = header.stem
    program = user.format(header.name, prefix, prefix, _first_field(header))
    (folder / "user.c").write_text(everything_c + program)
    (folder / "user.cpp").write_text(everything_cpp + program)
    runs = [["gcc", *C_FLAGS, "-c", str(source)], ["gcc", "-std=gnu11", "-Wall", "-Wextra", "-Werror", "-c", str(source)],
            ["g++", "-x", "c++", "-Wall", "-Wextra", "-Werror", "-c", str(source)],
            ["gcc", "-std=gnu11", "-Wall", "-Werror", "-c", str(folder / "user.c")],
            ["gcc", "-std=c99", "-Wall", "-Werror", "-c", str(folder / "user.c")],
            ["g++", "-std=gnu++17", "-Wall", "-Werror", "-c", str(folder / "user.cpp")]]
    for command in runs:
        result = subprocess.run([*command, "-o", str(folder / "out.o")], capture_output=True, text=True, cwd=folder)
        assert result.returncode == 0, (command, result.stderr[:3000])


def _first_field(header) -> str:
    """A field of the struct that no system header defines as a macro, for the user's program."""
    fields = re.findall(r"^    double (\w+);", header.read_text(), flags=re.M)
    return next(f for f in fields if f not in reserved.c_macros())


def test_every_name_the_generated_code_could_meet(write_spec, tmp_path):
    require_tool("gcc")
    require_tool("g++")
    names = hostile_names()
    assert len(names) > 2500 and {"unix", "rhs", "ValueError", "pow", "fabs", "MAXFLOAT", "EXIT_SUCCESS"} <= set(names)
    # The coordinates and the input are among the worst: a predefined macro, a builtin, a local.
    ordered = ["unix", "ValueError", "rhs"] + [n for n in names if n not in ("unix", "ValueError", "rhs")]
    equations = derive_for_code(load_spec(write_spec(hostile_description(ordered), "hostile.yaml")))
    files = render_c(equations)
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    _compile_everywhere(tmp_path / "hostile.h", tmp_path / "hostile.c", tmp_path)
    _compare_generated(equations, tmp_path)


def test_the_header_defines_only_the_macros_it_says(tmp_path):
    equations = code_equations_of(SPECS / "two_link_planar.yaml")
    header = render_c(equations)["two_link_planar.h"]
    assert set(re.findall(r"#define (\w+)", header)) == set(reserved.header_macros("two_link_planar"))


def test_the_macro_list_knows_every_macro_of_this_compiler():
    """c_macros.txt must cover what gcc and g++ here define (refresh: python -m lagrangegen.reserved)."""
    require_tool("gcc")
    require_tool("g++")
    try:
        found = reserved._compiler_macros()
    except subprocess.CalledProcessError as exc:
        pytest.skip(f"a system header is missing here: {exc.stderr[:200]}")
    missing = {m.rstrip("(") for m in found} - reserved.c_macros()
    assert not missing, sorted(missing)[:50]


@pytest.mark.parametrize("name, message", [
    ("numpy", "numpy.py would shadow it"), ("math", "math.py would shadow it"), ("sys", "sys.py would shadow it"),
    ("stdlib", "stdlib.h would shadow"), ("INT8", "INT8_C"), ("unistd", "unistd.h would shadow")])
def test_system_names_that_would_shadow_are_refused(name, message, write_spec, run_cli):
    path = write_spec((SPECS / "spring_mass.yaml").read_text().replace("name: spring_mass", f"name: {name}"))
    status, _, err = run_cli("derive", path, "--format", "python")
    assert status == 2 and message in err and re.search(r":\d+:7: ", err), err


_SMALL = [n for n in ("unix", "linux", "rhs", "ValueError", "pow", "fabs", "MAXFLOAT", "EXIT_SUCCESS", "I", "stdin",
                      "errno", "shape", "fn", "np", "math", "dict", "list", "NAME", "PARAMETERS", "tau", "L", "d",
                      "inverse", "w", "x0", "t0", "sin_q", "small_D", "small_ldlt_solve", "SMALL_NQ", "SMALL_H")]


@settings(max_examples=300 if LONG else 12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(names=st.lists(st.sampled_from(_SMALL), min_size=6, max_size=9, unique=True))
def test_random_hostile_names_in_a_small_system(names, tmp_path_factory):
    """A cart-like system whose every name is drawn from the worst ones."""
    folder = tmp_path_factory.mktemp("small")
    x, y, force, m, k, b, *others = names
    text = (f"name: small\ncoordinates: [{x}, {y}]\n"
            f"parameters: {{{m}: 1.5, {k}: 2.0, {b}: 0.3{''.join(f', {o}: 0.25' for o in others)}}}\n"
            f"inputs: {{{force}: {x}}}\n"
            f"bodies:\n  cart: {{mass: {m}, com: [{x}, 0]}}\n"
            f"  bob: {{mass: {m} + {' + '.join(others) or '0'}, com: [{x} + sin({y}), -cos({y})], angle: {y}, "
            f"inertia: {b}}}\n"
            f"springs: [{{stiffness: {k}, on: {x}}}]\ndampers: [{{coefficient: {b}, on: {y}}}]\n")
    path = folder / "small.yaml"
    path.write_text(text)
    equations = derive_for_code(load_spec(path))
    _compare_generated(equations, folder)
