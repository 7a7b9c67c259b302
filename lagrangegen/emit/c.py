"""`--format c`: NAME.h and NAME.c, C99 with <math.h> only, no allocation (section 5)."""

from __future__ import annotations

import math

from lagrangegen.derivation import Equations
from lagrangegen.emit.code import (Assignment, CodeNames, Output, Routine, _routine, articulated, composes_linearize,
                                   coordinate_parents, routines)
from lagrangegen.emit import compact as compact_code
from lagrangegen.emit.functions import COMPOSED
from lagrangegen.emit.header import constraint_facts, header_facts, identification_facts, written_facts
from lagrangegen.emit.printers import CPrinter
from lagrangegen.emit.program import elimination
from lagrangegen.emit.templating import render

def render_c(equations: Equations, compact: str = "auto") -> dict[str, str]:
    """{"NAME.h": header, "NAME.c": source}; `compact`: which functions are loops over the links
    (emit/compact.py): "auto" (where cheaper), "always" (wherever they apply) or "never"."""
    names = CodeNames(equations)
    model = equations.model
    table = compact_code.link_table(equations, names) if compact != "never" else None
    # (always: the loops' functions are not derived straight-line at all)
    looped = frozenset(compact_code.COMPACT) if table is not None and compact == "always" else frozenset()
    made = routines(equations, names, looped=looped)
    if table is not None and compact == "auto":
        looped = compact_code.compact_functions(made, table, compact)
    looped = {r.name for r in made if r.name in looped}
    field_of = {names.of[p.symbol]: names.field_of[p.symbol] for p in model.parameters}
    written = written_facts(equations, made)
    functions, rests = [], {}
    for routine in made:
        if routine.name in looped:
            functions += _compact_function(routine, equations, names, field_of, rests)
        else:
            functions.append(_function(routine, field_of))
    solves = any(r.function.solves and not articulated(r) and r.name not in looped for r in made)  # D factored, then solved
    linearize = composes_linearize(equations, made)
    # linearize's solve by the links' articulated inertias, or by D's LDL^T factor
    by_links = (linearize and table is not None
                and compact_code.solves_by_links(made, table, looped, coordinate_parents(equations),
                                                 len(model.inputs), compact))
    context = dict(
        header_facts(equations),
        prefix=model.name,
        macro=model.name.upper(),
        m=len(model.inputs),
        parameters=[{"field": names.field_of[p.symbol], "local": names.of[p.symbol],
                     "default": "NAN" if p.default is None else repr(float(p.default)),
                     "comment": "no default: set it" if p.default is None else f"default {float(p.default)!r}"}
                    for p in model.parameters],
        functions=functions,
        compact=compact_code.template_facts(table, looped, by_links) if looped or by_links else None,
        # the factorization's helpers, written where something calls them
        solves=solves,
        factorizes=solves or (linearize and not by_links) or written["solving"],
        linearize={"doc": COMPOSED["linearize"].c_doc, "by_links": by_links} if linearize else None,
        constraints=constraint_facts(equations),
        **written,
        **elimination(coordinate_parents(equations)),
        field_of=field_of,
        shielded=names.shielded,
        identification=identification_facts(equations),
    )
    return {f"{model.name}.h": render("c/header.h.j2", **context),
            f"{model.name}.c": render("c/source.c.j2", **context)}


# A result with more entries that no expression sets has them zeroed by a loop over a table of
# their indices, not one line each: the code stays small (a 101-joint robot's B had 10,000 lines
# of zeros).
ZEROS_WRITTEN_OUT = 16


def _function(routine: Routine, field_of: dict[str, str]) -> dict:
    declared = routine.function
    arguments = list(routine.arguments)
    # a solving function's outputs: the right-hand side in its result, D factored in L
    target = lambda key: {"rhs": declared.results[0], "D": "L"}.get(key, key) if declared.solves else key
    # the entries no expression sets (forward dynamics' L starts zeroed, and only its upper triangle is read)
    written = {(s.key, s.index) for s in routine.steps if isinstance(s, Output)}
    zeros, cleared = [], []  # entries set to zero one by one, or by a loop over a table of them
    for key, shape in routine.shapes.items():
        if declared.solves and key == "D":
            continue
        unset = [k for k in range(math.prod(shape)) if (key, k) not in written]
        if len(unset) > ZEROS_WRITTEN_OUT:  # (a fully actuated robot's B: n^2 - n zeros)
            rows = [", ".join(map(str, unset[k:k + 16])) for k in range(0, len(unset), 16)]
            cleared.append({"target": target(key), "rows": rows, "count": len(unset)})
        else:
            zeros += [f"{target(key)}[{k}]" for k in unset]
    printer = CPrinter()
    statements = [{"declared": isinstance(s, Assignment), "value": s.printed(printer),
                   "target": s.name if isinstance(s, Assignment) else f"{target(s.key)}[{s.index}]"}
                  for s in routine.steps]
    used = {argument for _, argument, _ in routine.inputs}
    arrays = sorted({target(s.key) for s in routine.steps if isinstance(s, Output)})
    parts, kept = _parts(routine, statements, arguments, arrays, field_of)
    return {
        "name": routine.name,
        "arguments": arguments,
        # the time t is one number; the vectors are arrays
        "declarations": ["double t" if a == "t" else f"const double *{a}" for a in arguments],
        "inputs": _input_reads(routine),
        "results": declared.results,
        "doc": declared.c_doc,
        "solves": declared.solves,
        "articulated": articulated(routine),
        "internal": declared.internal,
        "unused": [a for a in arguments if a not in used] + ([] if routine.parameters else ["p"]),
        "parameters": routine.parameters,
        "zeros": zeros,
        "cleared": cleared,
        "statements": statements,
        "unused_results": [key for key in routine.shapes if math.prod(routine.shapes[key]) == 0],
        "parts": parts,
        "kept": kept,
        "arrays": arrays,
        "compact": None,
    }


def _compact_function(routine: Routine, equations: Equations, names: CodeNames, field_of: dict,
                      rests: dict) -> list[dict]:
    """A function written as loops over the links (templates/c/compact.c.j2), after the
    straight-line function of what the links do not give, where that is not zero and not
    already written (`rests`: by name; G and DCG share one)."""
    declared = routine.function
    outputs = compact_code.rest_outputs(equations, routine.name) if routine.name in compact_code.RESTS else {}
    written = []
    rest = None
    if any(e != 0 for matrix in outputs.values() for e in matrix):
        function = compact_code.RESTS[routine.name]
        if function.name not in rests:
            rest_routine = _routine(function, outputs, compact_code.recursive_equations(equations), names)
            written.append(_function(rest_routine, field_of))
            rests[function.name] = {"name": rest_routine.name, "arguments": list(rest_routine.arguments)}
        rest = rests[function.name]
    read = set(compact_code.LOOPS_READ[routine.name]) | (set(rest["arguments"]) if rest else set())
    arguments = list(routine.arguments)
    written.append({
        "name": routine.name,
        "arguments": arguments,
        "declarations": [f"const double *{a}" for a in arguments],
        "results": declared.results,
        "doc": declared.c_doc,
        "internal": False,
        "solves": declared.solves,
        "articulated": False,
        "parts": [],
        "compact": {"kind": routine.name, "rest": rest,
                    "unused": [a for a in arguments if a not in read] + ["p"]},  # (p: harmless where read)
    })
    return written


# A function of more statements than this is written in parts, static functions called in turn
# that pass the values later parts read in one local array: compilers' register allocation takes
# time growing faster than a function's length (gcc -O2 on the TIAGo dual's C, 20,000 lines in
# one function: 124 s and 2 GB).
STATEMENTS_PER_PART = 2000


def _parts(routine: Routine, statements: list[dict], arguments: list[str], arrays: list[str],
           field_of: dict[str, str]) -> tuple[list, int]:
    """([part: its statements, the locals it reads (inputs, parameters, earlier parts' values) and
    saves, the arguments and arrays it leaves unused], how many values the parts pass) for a long
    function; ([], 0) for one that stays whole."""
    if len(statements) <= STATEMENTS_PER_PART:
        return [], 0
    inputs = dict(_input_reads(routine) + [(local, f"p->{field_of[local]}") for local in routine.parameters])
    chunks = [range(start, min(start + STATEMENTS_PER_PART, len(statements)))
              for start in range(0, len(statements), STATEMENTS_PER_PART)]
    made_in = {step.name: k for k, chunk in enumerate(chunks) for i in chunk
               if isinstance(step := routine.steps[i], Assignment)}
    reads = [sorted({str(s) for i in chunk for s in routine.steps[i].value.free_symbols}, key=_natural)
             for chunk in chunks]
    slot: dict = {}  # a value a later part reads -> its place in the array passed
    for k, names in enumerate(reads):
        for name in names:
            if made_in.get(name, k) < k and name not in slot:
                slot[name] = len(slot)
    parts = []
    for k, chunk in enumerate(chunks):
        earlier = [(name, slot[name]) for name in reads[k] if made_in.get(name, k) < k]
        locals_read = [(name, inputs[name]) for name in reads[k] if name in inputs]
        body = [statements[i] for i in chunk]
        saves = [(st["target"], slot[st["target"]]) for st in body if st["declared"] and st["target"] in slot]
        touched = {a for a in arrays if any(not st["declared"] and st["target"].startswith(a + "[") for st in body)}
        needs_p = any(value.startswith("p->") for _, value in locals_read)
        read_arguments = {value.split("[")[0] for _, value in locals_read}
        parts.append({
            "index": k + 1,
            "locals": locals_read,
            "earlier": earlier,
            "statements": body,
            "saves": saves,
            "unused": [a for a in arguments if a not in read_arguments] + ([] if needs_p else ["p"])
                      + ([] if earlier or saves else ["kept"]) + [a for a in arrays if a not in touched],
        })
    return parts, max(len(slot), 1)


def _input_reads(routine: Routine) -> list[tuple[str, str]]:
    """(local, the entry of an argument it reads) of a function's inputs."""
    return [(local, "t" if argument == "t" else f"{argument}[{index}]") for local, argument, index in routine.inputs]


def _natural(name: str):
    """x2 before x10: the order the values were computed in."""
    head = name.rstrip("0123456789")
    return head, int(name[len(head):] or -1)
