"""`--format cpp`: one header-only C++17 file NAME.hpp (contract section 7).

Namespace NAME, Eigen's fixed-size types, every function a template on its scalar (double,
float, Eigen::AutoDiffScalar, a ceres::Jet, ...), its maths found by argument-dependent lookup;
no allocation. The expressions are the C's routines (emit/code.py), printed by CppPrinter.
"""

from __future__ import annotations

from lagrangegen import reserved
from lagrangegen.derivation import Equations
from lagrangegen.emit.code import Assignment, CodeNames, composes_linearize, coordinate_parents, routines
from lagrangegen.emit.header import constraint_facts, header_facts, written_facts
from lagrangegen.emit.printers import CppPrinter
from lagrangegen.emit.program import elimination, function_facts, struct_fields, wrapped
from lagrangegen.emit.templating import render


def render_cpp(equations: Equations) -> dict[str, str]:
    """{"NAME.hpp": the header}."""
    names = CodeNames(equations)
    model = equations.model
    n, m = len(model.velocities), len(model.inputs)
    made = routines(equations, names)  # (an internal one, constrained_terms, in namespace detail)
    fields = struct_fields(equations, _macro)
    functions = []
    for routine in made:
        facts = function_facts(routine, CppPrinter(), n, m, len(model.constraints))
        facts["doc_lines"] = wrapped(facts["doc"])
        facts["unused"] = [a for a in routine.arguments if a not in {arg for _, arg, _ in routine.inputs}]
        facts["types"] = {o["name"]: _type(o["shape"], routine.function.scalars) for o in facts["outputs"]}
        facts["constant"] = _constants(routine)
        functions.append(facts)
    return {f"{model.name}.hpp": render(
        "cpp/header.hpp.j2",
        **header_facts(equations),
        namespace=cpp_identifier(model.name),
        guard=f"LAGRANGEGEN_{model.name.upper()}_HPP",
        m=m,
        parameters=[{"field": fields[p.symbol], "local": names.of[p.symbol],
                     "default": "std::numeric_limits<double>::quiet_NaN()" if p.default is None
                     else repr(float(p.default)), "declared": p.symbol.name} for p in model.parameters],
        field_of={names.of[p.symbol]: fields[p.symbol] for p in model.parameters},
        functions=functions,
        **elimination(coordinate_parents(equations)),
        linearize=composes_linearize(equations, made),
        constraints=constraint_facts(equations),
        **written_facts(equations, made),
    )}


def cpp_identifier(name: str) -> str:
    """A declared name as a C++ identifier: itself (the description's checks refuse C++'s
    keywords), unless a macro of a compiler, a system header or Eigen (then with a trailing
    underscore: the header is included among others)."""
    while _macro(name):
        name += "_"
    return name


def _macro(name: str) -> bool:
    return name in reserved.c_macros() or reserved.eigen_macro(name)


def _constants(routine) -> set[str]:
    """The locals that depend on the parameters and numbers alone: doubles, not Scalar. An
    automatic-differentiation scalar of no derivatives (a constant made Scalar) meeting one of
    some in an expression is an error for Eigen's AutoDiffScalar with dynamic derivatives; and
    constants cost no derivatives."""
    varying = {local for local, _, _ in routine.inputs}
    constant = set()
    for step in routine.steps:
        if isinstance(step, Assignment):
            if any(str(s) in varying for s in step.value.free_symbols):
                varying.add(step.name)
            else:
                constant.add(step.name)
    return constant


def _type(shape: tuple[int, ...], scalars: bool) -> str:
    if scalars:
        return "Scalar"
    if len(shape) == 1:
        return f"Eigen::Matrix<Scalar, {shape[0]}, 1>"
    return f"Eigen::Matrix<Scalar, {shape[0]}, {shape[1]}>"
