"""`--format python`: one module, numpy only (section 4 of the contract)."""

from __future__ import annotations

from lagrangegen.derive import Equations
from lagrangegen.emit.code import CodeNames, Routine, routines
from lagrangegen.emit.header import header_facts
from lagrangegen.emit.printers import python_code
from lagrangegen.emit.templating import render

_DOCS = {
    "D": ("q, params=None", "Inertia matrix D(q), shape (..., {n}, {n})."),
    "C": ("q, qd, params=None", "Coriolis and centrifugal matrix C(q, q'), shape (..., {n}, {n})."),
    "G": ("q, params=None", "Gravity and spring forces G(q) = dV/dq, shape (..., {n})."),
    "F": ("q, qd, params=None", "Dissipative forces F(q, q') = dR/dq', shape (..., {n})."),
    "B": ("q, params=None", "Input matrix B(q), shape (..., {n}, {m})."),
    "forward_dynamics": ("q, qd, u, params=None",
                         "Accelerations q'' solving D q'' = B u - C q' - G - F, shape (..., {n}).\n\n"
                         "    Raises ValueError where D(q) is not positive definite."),
    "inverse_dynamics": ("q, qd, qdd, params=None", "Forces D q'' + C q' + G + F, shape (..., {n})."),
}


def render_python(equations: Equations) -> str:
    names = CodeNames(equations)
    model = equations.model
    n, m = len(model.coordinates), len(model.inputs)
    shapes = {"D": (n, n), "C": (n, n), "B": (n, m), "G": (n,), "F": (n,), "rhs": (n,), "tau": (n,)}
    return render(
        "python/module.py.j2",
        **header_facts(equations),
        n=n,
        parameters=[{"name": p.symbol.name, "default": "None" if p.default is None else repr(float(p.default))}
                    for p in model.parameters],
        parameter_keys={names.of[p.symbol]: p.symbol.name for p in model.parameters},
        m=m,
        functions=[_function(r, shapes, n, m) for r in routines(equations, names)],
    )


def _function(routine: Routine, shapes, n: int, m: int) -> dict:
    signature, doc = _DOCS[routine.name]
    doc = doc.format(n=n, m=m)
    outputs = []
    for key, entries in routine.outputs.items():
        shape = shapes[key]
        assignments = []
        for flat, value in entries:
            if len(shape) == 1:
                targets = [f"{key}[..., {flat}]"]
            else:
                i, j = divmod(flat, shape[1])
                targets = [f"{key}[..., {i}, {j}]"]
                if routine.name == "forward_dynamics" and i != j:  # only the upper triangle is derived there
                    targets.append(f"{key}[..., {j}, {i}]")
            assignments.append({"targets": " = ".join(targets), "value": python_code(value)})
        outputs.append({"name": key, "shape": ", ".join(map(str, shape)) + ("," if len(shape) == 1 else ""),
                        "assignments": assignments})
    return {
        "name": routine.name,
        "signature": signature,
        "doc": doc,
        "arguments": [a for a in ("q", "qd", "u", "qdd") if a in routine.arguments],
        "inputs": routine.inputs,
        "parameters": routine.parameters,
        "temporaries": [{"name": t.name, "value": python_code(t.value)} for t in routine.temporaries],
        "outputs": outputs,
    }
