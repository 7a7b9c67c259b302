"""Large equations for people: the quantities they are written in, named, each printed once.

The recursive formulation's entries are written in the intermediate quantities of its
recursions (`algebra.Tape`): each link's velocities, momenta, forces, composite inertias, in the
link's own axes. Text and LaTeX print those quantities one per line, in order of computation,
then D, C, G in terms of them, so the reader can follow from the links to the equations. A
quantity the recursion named keeps its name (w3_x: the x component of link 3's angular
velocity); the others are shared terms, t1, t2, ...; one used once and small is written where it
is used. Equations without a tape (bodies on no joints) get their shared terms from one CSE.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import cse, needed_intermediates, replaced
from lagrangegen.derivation import Equations
from lagrangegen.derivation.spatial import MEANINGS
from lagrangegen.operations import count_ops

# A shared term used once with at most this many operations is written where it is used.
INLINE_UP_TO_OPERATIONS = 6


@dataclass(frozen=True)
class Quantity:
    symbol: sp.Symbol  # as the entries use it; its name is the text name
    kind: str  # a kind of derivation.spatial (w, v, Ic, ...), or "t" for a shared term
    link: int | None  # numbered from 1; None for a shared term
    component: str  # "x", "xy", "" (a scalar); a shared term's number
    value: sp.Expr


@dataclass(frozen=True)
class Named:
    quantities: tuple[Quantity, ...]  # in order of computation
    matrices: dict  # "D", "C", "G", "F", "B" -> sympy matrix in the quantities' symbols
    meanings: tuple[tuple[str, str], ...]  # (kind, what it is) of the kinds that occur


def named(equations: Equations) -> Named:
    engine, model = equations.engine, equations.model
    D = engine.D_with_C if engine.intermediates else engine.D  # shares the quantities of C
    matrices = {"D": D, "C": engine.C, "G": engine.G, "F": engine.F, "B": engine.B}
    entries = [e for matrix in matrices.values() for e in matrix]
    labels = dict(engine.labels)
    if engine.intermediates:
        small = lambda symbol, value: symbol not in labels and count_ops(value) <= INLINE_UP_TO_OPERATIONS
        kept, inline = needed_intermediates(entries, engine.intermediates, small)
        entries = [replaced(e, inline) for e in entries]
    else:
        kept, entries = cse(entries)
    declared = {s.name for s in (*model.coordinates, *model.velocities, *(p.symbol for p in model.parameters),
                                 *(u.symbol for u in model.inputs))}
    shown, quantities, number, taken = {}, [], 0, set()
    for symbol, _ in kept:
        if symbol in labels:
            kind, link, component = labels[symbol]
            name = f"{kind}{link}" + (f"_{component}" if component else "")
        else:
            number += 1
            kind, link, component = "t", None, str(number)
            name = f"t{number}"
        while name in declared or name in taken:  # a declared name is never shadowed, nor a quantity
            name += "@"
        taken.add(name)
        shown[symbol.name] = sp.Symbol(name, real=True)
        quantities.append((symbol, kind, link, component))
    values = dict(kept)
    symbols = model.symbols.with_names(shown)
    out, first, same = [], {}, {}  # a value computed twice (I_xy and I_yx of a symmetric I) is shown once
    in_sympy = lambda e: symbols.to_sympy(e).xreplace(same) if same else symbols.to_sympy(e)
    for symbol, kind, link, component in quantities:
        value = in_sympy(values[symbol])
        if value in first:
            same[shown[symbol.name]] = first[value]
            continue
        first[value] = shown[symbol.name]
        out.append(Quantity(shown[symbol.name], kind, link, component, value))
    position, sized = 0, {}
    for name, matrix in matrices.items():
        rows, columns = matrix.shape
        sized[name] = sp.ImmutableMatrix(rows, columns, [in_sympy(e)
                                                         for e in entries[position:position + rows * columns]])
        position += rows * columns
    kinds = {q.kind for q in out}
    meanings = tuple((kind, meaning) for kind, meaning in (*MEANINGS.items(), ("t", "a shared term")) if kind in kinds)
    return Named(tuple(out), sized, meanings)
