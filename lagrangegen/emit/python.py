"""`--format python`: one module, numpy only (section 4 of the contract).

Each function computes one state with Python floats and the `math` module (numpy scalars are
several times slower), and a batch with numpy arrays; the printed expressions are the same for
both and call their functions through the namespace `fn` chosen on entry.
"""

from __future__ import annotations

from lagrangegen.derivation import Equations
from lagrangegen.emit.code import Assignment, CodeNames, Routine, articulated, composes_linearize, routines
from lagrangegen.emit.functions import COMPOSED
from lagrangegen.emit.header import constraint_facts, header_facts, identification_facts, written_facts
from lagrangegen.emit.printers import PythonPrinter
from lagrangegen.emit.templating import render

# Our function names (lagrangegen.emit.printers.FUNCTIONS) in `math` (one state) and numpy.
_ONE_STATE = {"asin": "math.asin", "acos": "math.acos", "atan": "math.atan", "atan2": "math.atan2",
              "Abs": "abs", "sign": "np.sign"}
_BATCH = {"asin": "np.arcsin", "acos": "np.arccos", "atan": "np.arctan", "atan2": "np.arctan2", "Abs": "np.abs"}


def render_python(equations: Equations) -> str:
    names = CodeNames(equations)
    model = equations.model
    n, m = len(model.velocities), len(model.inputs)
    made = routines(equations, names, factorization_counts=False)  # (numpy solves)
    c = len(model.constraints)
    functions = [_function(r, n, m, c) for r in made if not r.function.internal]
    linearize = ({"doc": COMPOSED["linearize"].python_doc.format(n=n, m=m, n2=2 * n)}
                 if composes_linearize(equations, made) else None)
    called = sorted(set().union(*(f["called"] for f in functions)))
    return render(
        "python/module.py.j2",
        **header_facts(equations),
        parameters=[{"name": p.symbol.name, "default": "None" if p.default is None else repr(float(p.default))}
                    for p in model.parameters],
        parameter_keys={names.of[p.symbol]: p.symbol.name for p in model.parameters},
        m=m,
        frames=[frame.name for frame in model.frames],
        identification=identification_facts(equations),
        linearize=linearize,
        functions=functions,
        one_state={f: _ONE_STATE.get(f, f"math.{f}") for f in called},
        batch={f: _BATCH.get(f, f"np.{f}") for f in called},
        uses_math=any(_ONE_STATE.get(f, "math.").startswith("math.") for f in called),
        constraints=constraint_facts(equations),
        **written_facts(equations, made),
    )


def _function(routine: Routine, n: int, m: int, c: int = 0) -> dict:
    printer = PythonPrinter()
    statements = []
    for step in routine.steps:
        if isinstance(step, Assignment):
            statements.append({"targets": step.name, "value": step.printed(printer)})
            continue
        shape = routine.shapes[step.key]
        if len(shape) == 1:
            targets = [f"{step.key}[..., {step.index}]"]
        else:
            i, j = divmod(step.index, shape[1])
            targets = [f"{step.key}[..., {i}, {j}]"]
            if routine.function.solves and i != j:  # only the upper triangle is derived there
                targets.append(f"{step.key}[..., {j}, {i}]")
        statements.append({"targets": " = ".join(targets), "value": step.printed(printer)})
    declared = routine.function
    outputs = [{"name": key, "shape": ", ".join(map(str, shape)) + ("," if len(shape) == 1 else "")}
               for key, shape in routine.shapes.items()]
    optional_inputs = "u" in routine.arguments and m == 0  # forward_dynamics(q, qd) of an unactuated system
    arguments = [a + "=None" if a == "u" and optional_inputs else a for a in routine.arguments if a != "t"]
    timed = "t" in routine.arguments  # t comes last, optional: constraint(q, t=0.0)
    return {
        "name": routine.name,
        "signature": ", ".join(arguments + (["t=0.0"] if timed else []) + ["params=None"]),
        "optional_inputs": optional_inputs,
        "doc": declared.python_doc.format(n=n, m=m, n2=2 * n, c=c),
        "solves": declared.solves,
        "articulated": articulated(routine),
        "scalars": declared.scalars,
        "arguments": list(routine.arguments),
        "inputs": routine.inputs,
        "parameters": routine.parameters,
        "outputs": outputs,
        "statements": statements,
        "called": printer.used,
    }
