"""`--format casadi`: one Python module NAME_casadi.py with a casadi.Function per generated
function (contract section 7).

Each Function is built, on first use, from the C's routines (emit/code.py): the same common
subexpressions as SX nodes, so its graph is as small as the C; forward dynamics eliminates D's
LDL^T along the tree of joints as the C does. The parameters are one vector `p` in declaration
order (`default_parameters()`); inputs and outputs are named as in the Python module.
"""

from __future__ import annotations

from lagrangegen.derivation import Equations
from lagrangegen.emit.code import CodeNames, composes_linearize, coordinate_parents, routines
from lagrangegen.emit.header import constraint_facts, header_facts, written_facts
from lagrangegen.emit.printers import CasadiPrinter
from lagrangegen.emit.program import function_facts
from lagrangegen.emit.templating import render


def render_casadi(equations: Equations) -> dict[str, str]:
    """{"NAME_casadi.py": the module}."""
    names = CodeNames(equations)
    model = equations.model
    n, m = len(model.velocities), len(model.inputs)
    made = routines(equations, names)  # (an internal one, constrained_terms, is no name of FUNCTIONS)
    index_of = {names.of[p.symbol]: k for k, p in enumerate(model.parameters)}
    functions = [function_facts(r, CasadiPrinter(), n, m, len(model.constraints)) for r in made]
    return {f"{model.name}_casadi.py": render(
        "casadi/module.py.j2",
        **header_facts(equations),
        m=m,
        parameters=[{"name": p.symbol.name, "default": "float('nan')" if p.default is None else repr(float(p.default))}
                    for p in model.parameters],
        index_of=index_of,
        functions=functions,
        parents=coordinate_parents(equations),
        linearize=composes_linearize(equations, made),
        constraints=constraint_facts(equations),
        **written_facts(equations, made),
    )}
