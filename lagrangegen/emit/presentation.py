"""The entries of D, C, G, F, B in readable form, shared by the formats meant for people: in
the expanded formulation the entries themselves, in the recursive one the named quantities they
are written in first (emit.named); numbers from decimals as decimals (readable.decimals)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.emit.named import Quantity, named
from lagrangegen.emit.readable import DIGITS, decimals, readable


@dataclass(frozen=True)
class Entry:
    row: int  # from 1
    column: int | None  # from 1; None for vectors
    value: sp.Expr


@dataclass(frozen=True)
class Block:
    symbol: str  # "D", "C", "G", "F", "B"
    title: str
    entries: tuple[Entry, ...]  # the nonzero ones (for D, the upper triangle)
    shape: tuple[int, int]


@dataclass(frozen=True)
class Presentation:
    quantities: tuple[Quantity, ...]  # what the entries are written in (none in the expanded formulation)
    meanings: tuple[tuple[str, str], ...]  # (kind of quantity, what it is)
    blocks: tuple[Block, ...]


def presented(equations: Equations, digits: int = DIGITS, step=lambda description: None) -> Presentation:
    model = equations.model
    if equations.formulation == "expanded":
        quantities, meanings = (), ()
        matrices = {"D": equations.D, "C": equations.C, "G": equations.G, "F": equations.F, "B": equations.B}
    else:
        step("naming the intermediate quantities")
        shown = named(equations)
        quantities = tuple(Quantity(q.symbol, q.kind, q.link, q.component, readable(decimals(q.value, digits)))
                           for q in shown.quantities)
        meanings, matrices = shown.meanings, shown.matrices
    tidy = lambda e: readable(decimals(e, digits), model.masses, model.velocities)

    def matrix(symbol, title, M, upper=False):
        entries = tuple(Entry(i + 1, j + 1, tidy(M[i, j])) for i in range(M.shape[0]) for j in range(M.shape[1])
                        if M[i, j] != 0 and (not upper or j >= i))
        return Block(symbol, title, entries, M.shape)

    def vector(symbol, title, M):
        return Block(symbol, title, tuple(Entry(i + 1, None, tidy(M[i])) for i in range(M.shape[0]) if M[i] != 0),
                     M.shape)

    step("bringing the entries to a readable form")
    return Presentation(quantities, meanings, (
        matrix("D", "Inertia matrix D(q), symmetric", matrices["D"], upper=True),
        matrix("C", "Coriolis and centrifugal matrix C(q, q')", matrices["C"]),
        vector("G", "Gravity and spring forces G(q) = dV/dq", matrices["G"]),
        vector("F", "Dissipative forces F(q, q') = dR/dq'", matrices["F"]),
        matrix("B", "Input matrix B(q)", matrices["B"]),
    ))
