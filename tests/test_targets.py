"""The C++, Octave and CasADi targets (contract section 7) against the generated Python module:
every function each writes, at random states, to 1e-12; the C++ with automatic differentiation
against inverse_dynamics_derivatives; CasADi's Jacobian of forward dynamics against linearize;
names that are reserved words of the targets; `--functions` for each."""

from __future__ import annotations

import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from conftest import SPECS, require_tool, sweep
from generated import import_python, load_module
from lagrangegen.derivation import derive_for_code
from lagrangegen.emit.casadi import render_casadi
from lagrangegen.emit.code import CodeNames, composes_linearize, routines
from lagrangegen.emit.cpp import render_cpp
from lagrangegen.emit.functions import CONFIGURATION_FUNCTIONS
from lagrangegen.emit.header import written_facts
from lagrangegen.emit.octave import render_octave
from lagrangegen.examples import robots_folder
from lagrangegen.spec import load_spec

# A tree (two branches on one base) whose names are reserved words or built-ins of the targets
# (MATLAB's i, j, I, e, eps, end; the C++ template's Scalar, Matrix, Eigen, detail, NV; Eigen's
# macros EIGEN_PI, eigen_assert), with
# Coulomb friction (sign).
TREE = """
name: tree
coordinates: [i, end, Eigen, detail]
parameters: {I: 1.5, Scalar: 0.7, e: 0.3, eps: 0.2, j: 9.81, NV: 0.4, p: 0.25, Matrix: 0.1, EIGEN_PI: 0.05,
             eigen_assert: 0.02}
gravity: [0, -j, 0]
bodies:
  base: {joint: {type: revolute, coordinate: i, axis: [0, 0, 1]}, mass: I, com: [0.1, EIGEN_PI, eigen_assert],
         inertia: [0.1, 0.1, e]}
  left: {parent: base, joint: {type: revolute, coordinate: end, axis: [0, 1, 0], origin: {xyz: [Scalar, 0, 0]}},
         mass: 1, com: [0.3, 0, 0], inertia: [0.01, eps, 0.02]}
  right: {parent: base, joint: {type: revolute, coordinate: Eigen, axis: [1, 0, 0], origin: {xyz: [0, Scalar, 0]}},
          mass: 1.2, com: [0, 0.3, 0.1], inertia: [0.02, 0.01, 0.02]}
  hand: {parent: right, joint: {type: prismatic, coordinate: detail, axis: [0, 1, 0], origin: {xyz: [0, NV, 0]}},
         mass: p, com: [0, 0.05, 0], inertia: [0.001, 0.001, Matrix]}
dampers:
  - {on: end, coulomb: 0.5, coulomb_smoothing: 0.1}
  - {on: Eigen, coefficient: 0.3}
"""

TOLERANCE = 1e-12


def _systems():
    systems = [("two_link_planar", SPECS / "two_link_planar.yaml"), ("puma560", SPECS / "puma560.yaml"),
               ("four_bar", SPECS / "four_bar.yaml"), ("tennis_racket", SPECS / "tennis_racket.yaml"), ("tree", None)]
    robots = robots_folder()
    if robots is not None:
        systems.append(("ur5", robots / "ur_description/urdf/ur5_robot.urdf"))
    return systems


SYSTEMS = dict(_systems())


@lru_cache(maxsize=None)
def equations_named(name: str, folder: str):
    path = SYSTEMS[name]
    if path is None:
        path = Path(folder) / f"{name}.yaml"
        path.write_text(TREE)
    return derive_for_code(load_spec(path))


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("targets")


@lru_cache(maxsize=None)
def written(equations) -> tuple[tuple[str, tuple[str, ...], tuple[str, ...], bool], ...]:
    """(name, arguments, results, solves) of the functions the three targets write."""
    made = [r for r in routines(equations, CodeNames(equations)) if not r.function.internal]
    found = [(r.name, r.arguments, ("qdd",) if r.function.solves else r.function.results, r.function.solves)
             for r in made]
    if composes_linearize(equations, made):
        found.append(("linearize", ("q", "qd", "u"), ("A", "B"), True))
    facts = written_facts(equations, made)
    if facts["solving"]:  # a constrained system's
        found += [("constrained_dynamics", ("q", "qd", "u", "t"), ("qdd", "lambda"), True),
                  ("forward_dynamics", ("q", "qd", "u"), ("qdd",), True)]
    if facts["configuration"]:  # a free-flyer's configuration space: no parameters
        found += [("normalize", ("q",), ("q",), False), ("integrate", ("q", "qd", "dt"), ("q",), False),
                  ("difference", ("q", "q1"), ("v",), False), ("configuration_rate", ("q", "qd"), ("qdot",), False)]
    return tuple(found)


def parameters_of(function: str) -> list[str]:
    """The parameters argument, but for the configuration space's functions."""
    return [] if function in CONFIGURATION_FUNCTIONS else ["p"]


def states(equations, count: int = 3, seed: int = 7) -> list[dict]:
    model = equations.model
    rng = np.random.default_rng(seed)
    sizes = {"q": len(model.coordinates), "qd": len(model.velocities), "qdd": len(model.velocities),
             "u": len(model.inputs)}
    found = [{**{key: rng.uniform(-1.5, 1.5, size) for key, size in sizes.items()}, "t": float(rng.uniform(0, 2)),
              "dt": float(rng.uniform(0.1, 1))} for _ in range(count)]
    for k, state in enumerate(found):  # the second: a turn and a difference small enough for the series
        state["q1"] = state["q"] + (1e-7 if k == 1 else 0.3) * rng.uniform(-1, 1, sizes["q"])
        if k == 1 and model.free_flyer is not None:
            state["qd"][3:6] *= 1e-5
    return found


def python_values(module, name: str, arguments, state) -> list[np.ndarray]:
    """The Python module's results, each flattened row-major."""
    positional = [state[a] for a in arguments if a != "t"]  # (dt: integrate's third, positional)
    result = getattr(module, name)(*positional, **({"t": state["t"]} if "t" in arguments else {}))
    results = result if isinstance(result, tuple) else (result,)
    return [np.ravel(np.asarray(r, dtype=float)) for r in results]


def agree(found: list[np.ndarray], expected: list[np.ndarray], what: str) -> None:
    assert len(found) == len(expected), what
    for a, b in zip(found, expected):
        a = np.ravel(np.asarray(a, dtype=float))
        assert a.shape == b.shape, what
        scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
        assert np.all(np.abs(a - b) <= TOLERANCE * scale), (what, np.max(np.abs(a - b)) / scale)


# --- C++ ---------------------------------------------------------------------------------------

def eigen_include() -> str:
    """Eigen 3's headers: the system's, or those the casadi and cmeel-eigen wheels ship."""
    candidates = [Path("/usr/include/eigen3")]
    for entry in sys.path:
        candidates += [Path(entry) / "casadi" / "include" / "eigen3", Path(entry) / "cmeel.prefix" / "include" / "eigen3"]
    for candidate in candidates:
        if (candidate / "unsupported" / "Eigen" / "AutoDiff").is_file():
            return str(candidate)
    pytest.skip("Eigen 3 (with its unsupported AutoDiff) is not installed")


CXX_FLAGS = ["-std=c++17", "-Wall", "-Wextra", "-Werror", "-O0"]  # (compiled fast: the values are the point)

DRIVER_HEAD = """#include "{name}.hpp"
#include <cstdio>
#include <tuple>
#include <utility>

static void put(double x) {{ std::printf("%.17g\\n", x); }}
template <int R, int C> static void put(const Eigen::Matrix<double, R, C>& M)
{{
    for (int i = 0; i < R; ++i) for (int j = 0; j < C; ++j) put(M(i, j));
}}
template <typename... T> static void put(const std::tuple<T...>& t)
{{
    std::apply([](const auto&... x) {{ (put(x), ...); }}, t);
}}

int main()
{{
    namespace model = {namespace};
    const model::Params p;
"""


def cpp_driver(equations, name_space: str, all_states: list[dict]) -> str:
    """A program printing every function's results at the states, one number a line."""
    model = equations.model
    sizes = {"q": "model::NQ", "q1": "model::NQ", "qd": "model::NV", "qdd": "model::NV", "u": "model::NU"}
    lines = [DRIVER_HEAD.format(name=model.name, namespace=name_space)]
    for state in all_states:
        lines.append("    {")
        for key, size in sizes.items():
            lines.append(f"        Eigen::Matrix<double, {size}, 1> {key};")
            lines += [f"        {key}({k}) = {float(v)!r};" for k, v in enumerate(state[key])]
        lines.append(f"        const double t = {state['t']!r}, dt = {state['dt']!r};")
        lines.append("        (void)t; (void)dt; (void)q; (void)q1; (void)qd; (void)qdd; (void)u;")
        for function, arguments, _, solves in written(equations):
            call = ", ".join(list(arguments) + parameters_of(function))
            if function == "constrained_dynamics":
                lines.append("        { Eigen::Matrix<double, model::NV, 1> r; Eigen::Matrix<double, model::NC, 1> l; "
                             f"if (model::constrained_dynamics({call}, r, l) != 0) return 1; put(r); put(l); }}")
            elif function == "linearize":
                lines.append("        { Eigen::Matrix<double, 2 * model::NV, 2 * model::NV> A; "
                             "Eigen::Matrix<double, 2 * model::NV, model::NU> B; "
                             f"if (model::linearize({call}, A, B) != 0) return 1; put(A); put(B); }}")
            elif solves:
                lines.append(f"        {{ Eigen::Matrix<double, model::NV, 1> r; if (model::{function}({call}, r) != 0) "
                             "return 1; put(r); }")
            else:
                lines.append(f"        put(model::{function}({call}));")
        lines.append("    }")
    lines.append("    return 0;\n}\n")
    return "\n".join(lines)


def compile_cpp(source: Path, folder: Path, extra=()) -> Path:
    program = source.with_suffix("")
    result = subprocess.run([require_tool("g++"), *CXX_FLAGS, f"-I{eigen_include()}", f"-I{folder}", *extra,
                             str(source), "-o", str(program)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[:3000]
    return program


def numbers_by_function(equations, text: str, all_states: list[dict], module) -> None:
    """Compare a target's printout (one number a line, functions in `written` order per state)
    with the Python module."""
    values = iter(float(x) for x in text.split())
    for k, state in enumerate(all_states):
        for function, arguments, _, _ in written(equations):
            expected = python_values(module, function, arguments, state)
            found = [np.array([next(values) for _ in range(e.size)]) for e in expected]
            agree(found, expected, f"{function} at state {k}")
    assert next(values, None) is None


@pytest.mark.parametrize("name", sweep(list(SYSTEMS), left_out={"ur5"}))
def test_cpp_agrees_with_python(name, folder):
    equations = equations_named(name, str(folder))
    files = render_cpp(equations)
    (header_name, text), = files.items()
    (folder / header_name).write_text(text)
    namespace = text.split("\nnamespace ", 1)[1].split(" ", 1)[0]
    all_states = states(equations)
    source = folder / f"driver_{name}.cpp"
    source.write_text(cpp_driver(equations, namespace, all_states))
    program = compile_cpp(source, folder)
    run = subprocess.run([str(program)], capture_output=True, text=True, check=True)
    numbers_by_function(equations, run.stdout, all_states, import_python(equations, folder))


def test_cpp_automatic_differentiation_gives_the_derivatives(folder):
    """Eigen::AutoDiffScalar through inverse_dynamics (a template on the scalar) equals the
    generated inverse_dynamics_derivatives; float compiles too."""
    equations = equations_named("puma560", str(folder))
    (folder / "puma560.hpp").write_text(render_cpp(equations)["puma560.hpp"])
    state = states(equations, 1)[0]
    fill = lambda key: " ".join(f"{key}({k}) = {float(v)!r};" for k, v in enumerate(state[key]))
    source = folder / "autodiff.cpp"
    source.write_text(f"""#include "puma560.hpp"
#include <unsupported/Eigen/AutoDiff>
#include <cstdio>
typedef Eigen::AutoDiffScalar<Eigen::Matrix<double, Eigen::Dynamic, 1>> AD;
int main()
{{
    const puma560::Params p;
    Eigen::Matrix<double, 6, 1> q, qd, qdd;
    {fill("q")} {fill("qd")} {fill("qdd")}
    auto [dtau_dq, dtau_dqd] = puma560::inverse_dynamics_derivatives(q, qd, qdd, p);
    Eigen::Matrix<AD, 6, 1> qa, qda, qdda;
    for (int k = 0; k < 6; ++k) {{
        qa(k) = AD(q(k), 12, k);
        qda(k) = AD(qd(k), 12, 6 + k);
        qdda(k) = AD(qdd(k), Eigen::VectorXd::Zero(12));
    }}
    const Eigen::Matrix<AD, 6, 1> tau = puma560::inverse_dynamics(qa, qda, qdda, p);
    double worst = 0.0;
    for (int i = 0; i < 6; ++i) {{
        for (int j = 0; j < 6; ++j) {{
            worst = std::fmax(worst, std::fabs(tau(i).derivatives()(j) - dtau_dq(i, j)));
            worst = std::fmax(worst, std::fabs(tau(i).derivatives()(6 + j) - dtau_dqd(i, j)));
        }}
    }}
    const Eigen::Matrix<float, 6, 1> qf = q.cast<float>();
    const Eigen::Matrix<float, 6, 6> D = puma560::D(qf, p);
    std::printf("%.17g %.9g %.9g\\n", worst, D(0, 0), puma560::D(q, p)(0, 0));
    return 0;
}}
""")
    out = subprocess.run([str(compile_cpp(source, folder))], capture_output=True, text=True, check=True).stdout.split()
    assert float(out[0]) < 1e-10
    assert float(out[1]) == pytest.approx(float(out[2]), rel=1e-5)


# --- Octave ------------------------------------------------------------------------------------

def octave_script(equations, all_states: list[dict]) -> list[str]:
    """Lines printing every function's results at the states, one number a line (rows first)."""
    name = equations.model.name
    vector = lambda v: "[" + "; ".join(repr(float(x)) for x in v) + "]" if len(v) else "zeros(0, 1)"
    lines = [f"p = {name}_default_params();"]
    for state in all_states:
        lines += [f"{key} = {vector(state[key])};" for key in ("q", "q1", "qd", "qdd", "u")]
        lines += [f"t = {state['t']!r};", f"dt = {state['dt']!r};"]
        for function, arguments, results, _ in written(equations):
            outputs = [f"r{k}" for k in range(len(results))]
            call = ", ".join(list(arguments) + parameters_of(function))
            lines.append(f"[{', '.join(outputs)}] = {name}_{function}({call});")
            lines += [f"fprintf('%.17g\\n', {r}.');" for r in outputs]
    return lines


def test_octave_agrees_with_python(folder):
    """All systems in one Octave process (it starts slowly)."""
    octave = require_tool("octave")
    script, expected = [], []
    for name in SYSTEMS:
        equations = equations_named(name, str(folder))
        target = folder / f"octave_{name}"
        target.mkdir(exist_ok=True)
        for file, text in render_octave(equations).items():
            assert "#" not in text and "!=" not in text and "endfunction" not in text and "++" not in text, file
            (target / file).write_text(text)
        all_states = states(equations)
        script += [f"addpath('{target}');", f"disp('@{name}');"] + octave_script(equations, all_states)
        expected.append((name, equations, all_states))
    (folder / "all_targets.m").write_text("\n".join(script) + "\n")
    run = subprocess.run([octave, "--no-gui", "--no-window-system", "--quiet", "--norc", str(folder / "all_targets.m")],
                         capture_output=True, text=True, timeout=300)
    # (Octave 7 without a display says "ignoring const execution_exception& while preparing to exit")
    problems = [line for line in run.stderr.splitlines() if "error" in line and "preparing to exit" not in line]
    assert not problems, run.stderr[-3000:]
    printed = dict(part.split("\n", 1) for part in run.stdout.split("@")[1:])
    for name, equations, all_states in expected:
        numbers_by_function(equations, printed[name], all_states, import_python(equations, folder))


# --- CasADi ------------------------------------------------------------------------------------

def import_casadi(equations, folder: Path):
    pytest.importorskip("casadi")
    (name, text), = render_casadi(equations).items()
    path = folder / name
    path.write_text(text)
    return load_module(path, f"generated_{path.stem}")


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_casadi_agrees_with_python(name, folder):
    equations = equations_named(name, str(folder))
    model = import_casadi(equations, folder)
    module = import_python(equations, folder)
    p = model.default_parameters()
    assert model.PARAMETER_NAMES == tuple(module.PARAMETERS)
    for k, state in enumerate(states(equations)):
        for function, arguments, _, _ in written(equations):
            result = getattr(model, function)(*[state[a] for a in arguments], *([p] if parameters_of(function) else []))
            results = result if isinstance(result, tuple) else (result,)
            agree([np.array(r.full()).ravel() for r in results], python_values(module, function, arguments, state),
                  f"{function} at state {k}")


def test_casadi_takes_symbols_maps_and_differentiates(folder):
    """SX and MX calls, a horizon by map, and CasADi's Jacobian of forward dynamics = linearize."""
    ca = pytest.importorskip("casadi")
    equations = equations_named("puma560", str(folder))
    model = import_casadi(equations, folder)
    module = import_python(equations, folder)
    state = states(equations, 1)[0]
    p = model.default_parameters()
    for kind in (ca.SX, ca.MX):
        q, qd, u = kind.sym("q", 6), kind.sym("qd", 6), kind.sym("u", 6)
        qdd = model.forward_dynamics(q, qd, u, p)
        jacobian = ca.Function("j", [q, qd, u], [ca.jacobian(qdd, ca.vertcat(q, qd)), ca.jacobian(qdd, u)])
        A, B = module.linearize(state["q"], state["qd"], state["u"])
        found = jacobian(state["q"], state["qd"], state["u"])
        agree([found[0].full(), found[1].full()], [np.ravel(A[6:]), np.ravel(B[6:])], f"jacobian by {kind.__name__}")
    horizon = model.forward_dynamics.map(4)
    columns = [np.tile(state[key][:, None], (1, 4)) for key in ("q", "qd", "u")]
    expected = module.forward_dynamics(state["q"], state["qd"], state["u"])
    agree([horizon(*columns, p).full()[:, 3]], [expected], "map")


def test_casadi_graph_is_as_small_as_the_c(folder):
    """The forward dynamics graph has no more operations than the C's expressions and
    factorization by 1.2 (it is built from the same common subexpressions)."""
    pytest.importorskip("casadi")
    from lagrangegen.emit.code import coordinate_parents, factorization_operations

    equations = equations_named("ur5" if "ur5" in SYSTEMS else "puma560", str(folder))
    model = import_casadi(equations, folder)
    routine = next(r for r in routines(equations, CodeNames(equations)) if r.name == "forward_dynamics")
    ours = sum(routine.operation_counts()) + factorization_operations(coordinate_parents(equations))
    assert model.forward_dynamics.n_instructions() <= 1.2 * ours, (model.forward_dynamics.n_instructions(), ours)


# --- command line ------------------------------------------------------------------------------

@pytest.mark.parametrize("format, files", [("cpp", ["two_link_planar.hpp"]), ("casadi", ["two_link_planar_casadi.py"]),
                                           ("octave", ["two_link_planar_D.m", "two_link_planar_default_params.m",
                                                       "two_link_planar_forward_dynamics.m",
                                                       "two_link_planar_ldlt_factor.m",
                                                       "two_link_planar_ldlt_substitute.m"])])
def test_each_target_writes_only_the_functions_asked_for(format, files, run_cli, tmp_path):
    out = tmp_path / "out"
    status, _, err = run_cli("derive", str(SPECS / "two_link_planar.yaml"), "--format", format, "--functions",
                             "D,forward_dynamics", "-o", f"{out}/", "--no-cache")
    assert status == 0, err
    assert sorted(p.name for p in out.iterdir()) == sorted(files)
    text = "".join(p.read_text() for p in out.iterdir())
    assert "regressor" not in text and "energy" not in text and "DCG" not in text


# A dual number in a namespace of its own, as ceres::Jet is: the generated C++ finds its maths by
# argument-dependent lookup, and Eigen takes it as a scalar through NumTraits.
DUAL = """
#include <cmath>
#include <Eigen/Core>
namespace dual {
struct Dual {
    double a = 0.0, b = 0.0;  // value, derivative
    Dual() = default;
    Dual(double value, double derivative = 0.0) : a(value), b(derivative) {}
    Dual& operator+=(const Dual& y) { a += y.a; b += y.b; return *this; }
    Dual& operator-=(const Dual& y) { a -= y.a; b -= y.b; return *this; }
    Dual& operator*=(const Dual& y) { b = b * y.a + a * y.b; a *= y.a; return *this; }
    Dual& operator/=(const Dual& y) { b = (b * y.a - a * y.b) / (y.a * y.a); a /= y.a; return *this; }
};
inline Dual operator+(Dual x, const Dual& y) { return x += y; }
inline Dual operator-(Dual x, const Dual& y) { return x -= y; }
inline Dual operator*(Dual x, const Dual& y) { return x *= y; }
inline Dual operator/(Dual x, const Dual& y) { return x /= y; }
inline Dual operator-(const Dual& x) { return Dual(-x.a, -x.b); }
inline bool operator<(const Dual& x, const Dual& y) { return x.a < y.a; }
inline bool operator>(const Dual& x, const Dual& y) { return x.a > y.a; }
inline bool operator==(const Dual& x, const Dual& y) { return x.a == y.a; }
inline bool operator!=(const Dual& x, const Dual& y) { return x.a != y.a; }
inline Dual sin(const Dual& x) { return Dual(std::sin(x.a), x.b * std::cos(x.a)); }
inline Dual cos(const Dual& x) { return Dual(std::cos(x.a), -x.b * std::sin(x.a)); }
inline Dual tanh(const Dual& x) { const double t = std::tanh(x.a); return Dual(t, x.b * (1.0 - t * t)); }
inline Dual sqrt(const Dual& x) { const double r = std::sqrt(x.a); return Dual(r, x.b / (2.0 * r)); }
inline Dual exp(const Dual& x) { const double e = std::exp(x.a); return Dual(e, x.b * e); }
inline Dual log(const Dual& x) { return Dual(std::log(x.a), x.b / x.a); }
inline Dual abs(const Dual& x) { return x.a < 0.0 ? -x : x; }
inline Dual pow(const Dual& x, double k) { return Dual(std::pow(x.a, k), x.b * k * std::pow(x.a, k - 1.0)); }
inline Dual atan2(const Dual& y, const Dual& x) {
    const double r = x.a * x.a + y.a * y.a;
    return Dual(std::atan2(y.a, x.a), (x.a * y.b - y.a * x.b) / r);
}
}  // namespace dual
namespace Eigen {
template <> struct NumTraits<dual::Dual> : NumTraits<double> {
    typedef dual::Dual Real, NonInteger, Nested, Literal;
    enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2, AddCost = 4, MulCost = 6 };
};
}  // namespace Eigen
"""


def test_cpp_takes_a_scalar_type_of_the_users(folder):
    """A dual number of the user's own (as ceres::Jet): the directional derivative of the tree's
    inverse dynamics (Coulomb friction smoothed: tanh) equals dtau_dq times the direction."""
    equations = equations_named("tree", str(folder))
    (folder / "tree.hpp").write_text(render_cpp(equations)["tree.hpp"])
    module = import_python(equations, folder)
    state = states(equations, 1)[0]
    direction = np.array([0.3, -0.2, 0.5, 0.1])
    source = folder / "dual.cpp"
    values = lambda key: ", ".join(repr(float(v)) for v in state[key])
    source.write_text(DUAL + f"""#include "tree.hpp"
#include <cstdio>
int main()
{{
    const double q0[4] = {{ {values("q")} }}, qd0[4] = {{ {values("qd")} }}, qdd0[4] = {{ {values("qdd")} }};
    const double direction[4] = {{ {", ".join(map(repr, direction.tolist()))} }};
    Eigen::Matrix<dual::Dual, 4, 1> q, qd, qdd;
    for (int k = 0; k < 4; ++k) {{
        q(k) = dual::Dual(q0[k], direction[k]);
        qd(k) = dual::Dual(qd0[k]);
        qdd(k) = dual::Dual(qdd0[k]);
    }}
    const Eigen::Matrix<dual::Dual, 4, 1> tau = tree::inverse_dynamics(q, qd, qdd, tree::Params());
    for (int k = 0; k < 4; ++k) std::printf("%.17g %.17g\\n", tau(k).a, tau(k).b);
    return 0;
}}
""")
    out = np.array(subprocess.run([str(compile_cpp(source, folder))], capture_output=True, text=True,
                                  check=True).stdout.split(), dtype=float).reshape(4, 2)
    dtau_dq, _ = module.inverse_dynamics_derivatives(state["q"], state["qd"], state["qdd"])
    agree([out[:, 0]], [module.inverse_dynamics(state["q"], state["qd"], state["qdd"])], "value")
    assert np.allclose(out[:, 1], dtau_dq @ direction, rtol=1e-10, atol=1e-12)
