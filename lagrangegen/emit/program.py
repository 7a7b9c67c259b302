"""What the C++, Octave and CasADi backends share: each routine (emit/code.py) as the facts of
one straight-line function, its expressions printed by the target's printer, its outputs' entries
at (row, column) in the shape of the result they belong to.

A solving routine (forward dynamics) computes the right side `rhs` and D's upper triangle, or,
by the articulated-body algorithm, q'' and the pivots; the templates then solve with
the LDL^T elimination over the tree of joints that the C writes out (code.coordinate_parents).
"""

from __future__ import annotations

import re

from lagrangegen.emit.code import Assignment, Routine, articulated


def function_facts(routine: Routine, printer, n: int, m: int, c: int = 0) -> dict:
    """name, doc, arguments, inputs [(local, argument, index)], parameters, outputs [{name,
    shape}], steps [{local: name or None, key, row, column, value}], solves, articulated, and
    the functions the expressions call."""
    steps = []
    for step in routine.steps:
        value = step.printed(printer)
        if isinstance(step, Assignment):
            steps.append({"local": step.name, "value": value})
            continue
        shape = routine.shapes[step.key]
        row, column = divmod(step.index, shape[1]) if len(shape) == 2 else (step.index, None)
        steps.append({"local": None, "key": step.key, "row": row, "column": column, "value": value})
    declared = routine.function
    return {
        "name": routine.name,
        "doc": plain_doc((declared.python_doc or declared.c_doc).format(n=n, m=m, n2=2 * n, c=c)),
        "arguments": list(routine.arguments),
        "inputs": list(routine.inputs),
        "parameters": list(routine.parameters),
        "outputs": [{"name": key, "shape": shape} for key, shape in routine.shapes.items()],
        "results": list(declared.results),
        "steps": steps,
        "solves": declared.solves,
        "articulated": articulated(routine),
        "scalars": declared.scalars,
        "internal": declared.internal,  # a step of the composed functions, not the API (constrained_terms)
        "called": sorted(printer.used),
    }


def plain_doc(doc: str) -> str:
    """A function's docstring without the numpy module's batch shapes and exceptions: the
    targets here compute one state and return a status."""
    doc = re.sub(r",?\s*(each )?of shape \(\.\.\.[^)]*\)", "", doc)
    doc = re.sub(r",?\s*shape \(\.\.\.[^)]*\)", "", doc)
    doc = re.sub(r"\(\.\.\., (\d+)\)", r"(\1)", doc)
    doc = re.sub(r"\s*Raises ValueError [^.]*\.", "", doc)
    return re.sub(r"\n\s*", " ", doc).strip()


def struct_fields(equations, forbidden) -> dict:
    """The parameters struct's field of each parameter symbol: its declared name, with trailing
    underscores while `forbidden(name)` (a macro, a keyword of the target) or taken."""
    fields, taken = {}, set()
    for parameter in equations.model.parameters:
        field = parameter.symbol.name
        while forbidden(field) or field in taken:
            field += "_"
        taken.add(field)
        fields[parameter.symbol] = field
    return fields


def wrapped(text: str, width: int = 92) -> list[str]:
    """A doc string in lines of at most `width` characters."""
    import textwrap

    return textwrap.wrap(text, width) or [""]


def elimination(parents: list[int]) -> dict:
    """The steps of the LDL^T factorization of D and of its substitutions, as the C and the C++
    write them out for the tree of joints `parents` (code.coordinate_parents): D is zero between
    coordinates on different branches, and stays so, so only the pairs (ancestor, descendant) appear.
    factor: per coordinate k, last first, its ancestors i, each with i and i's ancestors j
    (A[j][i] -= L[k][i] A[j][k]); pairs: (i, j) for each ancestor i of j, j from the last."""
    ancestors = []
    for k, parent in enumerate(parents):
        ancestors.append([] if parent < 0 else [parent] + ancestors[parent])
    factor = [(k, [(i, [i] + ancestors[i]) for i in ancestors[k]]) for k in reversed(range(len(parents)))]
    pairs = [(i, j) for j in reversed(range(len(parents))) for i in ancestors[j]]
    return {"factor": factor, "pairs": pairs}
