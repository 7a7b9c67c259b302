"""`--format octave` (MATLAB and Octave): a folder of function files (contract section 7).

NAME_default_params.m gives the parameters as a struct; one file per generated function,
NAME_D.m, ..., each with a help block; NAME_ldlt_factor.m and NAME_ldlt_substitute.m solve with
D along the tree of joints as the C does; a constrained system has NAME_constrained_dynamics.m and
NAME_forward_dynamics.m (its constrained accelerations) written from them; a free-flyer its
configuration space's NAME_integrate.m, NAME_difference.m, NAME_normalize.m, NAME_configuration_rate.m. Only syntax both languages accept: % comments, ~=,
`end` closing blocks and functions, no ++ nor +=. One state per call; vectors are columns.
"""

from __future__ import annotations

from lagrangegen import reserved
from lagrangegen.derivation import Equations
from lagrangegen.emit.functions import CONFIGURATION_FUNCTIONS
from lagrangegen.emit.code import CodeNames, composes_linearize, coordinate_parents, routines
from lagrangegen.emit.header import constraint_facts, header_facts, written_facts
from lagrangegen.emit.printers import OctavePrinter
from lagrangegen.emit.program import function_facts, struct_fields, wrapped
from lagrangegen.emit.templating import render


def render_octave(equations: Equations) -> dict[str, str]:
    """{file name: text}, one function per file."""
    names = CodeNames(equations)
    model = equations.model
    n, m = len(model.velocities), len(model.inputs)
    made = routines(equations, names, factorization_counts=False)  # (constrained_terms: for constrained_dynamics)
    fields = struct_fields(equations, lambda name: name in reserved.MATLAB_KEYWORDS)
    context = dict(
        header_facts(equations),
        m=m,
        parameters=[{"field": fields[p.symbol], "declared": p.symbol.name,
                     "default": "NaN" if p.default is None else repr(float(p.default))} for p in model.parameters],
        field_of={names.of[p.symbol]: fields[p.symbol] for p in model.parameters},
        parents=[k + 1 for k in coordinate_parents(equations)],  # 1-based, 0 at a root
        constraints=constraint_facts(equations),
        **written_facts(equations, made),
    )
    prefix = model.name
    files = {f"{prefix}_default_params.m": render("octave/default_params.m.j2", **context)}
    solves = False
    for routine in made:
        facts = function_facts(routine, OctavePrinter(), n, m, len(model.constraints))
        facts["doc_lines"] = wrapped(facts["doc"], 88)
        solves |= facts["solves"] and not facts["articulated"]
        files[f"{prefix}_{routine.name}.m"] = render("octave/function.m.j2", f=facts, **context)
    linearize = composes_linearize(equations, made)
    solving = context["solving"]  # a constrained system's constrained_dynamics and forward_dynamics
    if solves or linearize or solving:
        files[f"{prefix}_ldlt_factor.m"] = render("octave/ldlt_factor.m.j2", **context)
        files[f"{prefix}_ldlt_substitute.m"] = render("octave/ldlt_substitute.m.j2", **context)
    if linearize:
        files[f"{prefix}_linearize.m"] = render("octave/linearize.m.j2", **context)
    if solving:
        for function in ("constrained_dynamics", "forward_dynamics"):
            files[f"{prefix}_{function}.m"] = render(f"octave/{function}.m.j2", **context)
    if model.free_flyer is not None and context["configuration"]:
        for function in CONFIGURATION_FUNCTIONS:
            files[f"{prefix}_{function}.m"] = render("octave/free_flyer.m.j2", which=function, **context)
    return files

