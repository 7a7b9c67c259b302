"""The entries of D, C, G, F, B in readable form, shared by the formats meant for people: in
the expanded formulation the entries themselves, in the recursive one the named quantities they
are written in first (emit.named); numbers from decimals as decimals (readable.decimals)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.emit.named import Quantity, named
from lagrangegen.emit.readable import DIGITS, decimals, readable
from lagrangegen.model.constraints import constraint_matrices
from lagrangegen.progress import no_progress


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
    # (name, (x, y, z)): the named frames' origins in world axes, in the expanded formulation
    frames: tuple[tuple[str, tuple[sp.Expr, ...]], ...] = ()


def presented(equations: Equations, digits: int = DIGITS, step=no_progress) -> Presentation:
    model = equations.model
    if equations.formulation == "expanded":
        named_quantities, meanings = (), ()
        matrices = {"D": equations.D, "C": equations.C, "G": equations.G, "F": equations.F, "B": equations.B}
    else:
        step("naming the intermediate quantities")
        shown = named(equations)
        named_quantities, meanings, matrices = shown.quantities, shown.meanings, shown.matrices
    shown_constraints = constraint_matrices(model)
    matrices = {**matrices, **{k: shown_constraints[k] for k in ("phi", "A", "bias") if k in shown_constraints}}
    upper = {"D"}  # of D, symmetric, the upper triangle
    places = {symbol: [(i, j) for i in range(M.shape[0]) for j in range(M.shape[1])
                       if M[i, j] != 0 and (symbol not in upper or j >= i)] for symbol, M in matrices.items()}
    total = len(named_quantities) + sum(map(len, places.values()))
    done = [0]

    def tidy(value, masses=(), velocities=(), regroup=True):
        step("bringing the entries to a readable form", done[0], total)
        done[0] += 1
        value = decimals(value, digits)
        return readable(value, masses, velocities) if regroup else value

    # a quantity as its recursion step made it (R^T times the parent's, ...): regrouping thousands
    # of them would take long (a 12-joint chain's 1,133: 25 s) and show the recursion less
    quantities = tuple(Quantity(q.symbol, q.kind, q.link, q.component, tidy(q.value, regroup=False))
                       for q in named_quantities)
    titles = {"D": "Inertia matrix D(q), symmetric", "C": "Coriolis and centrifugal matrix C(q, q')",
              "G": "Gravity and spring forces G(q) = dV/dq", "F": "Dissipative forces F(q, q') = dR/dq'",
              "B": "Input matrix B(q)", "phi": "Holonomic constraints phi(q, t) = 0",
              "A": "Constraint Jacobian A(q, t), a row per multiplier", "bias": "Constraint bias A' q' + time terms "
              "(A q'' + bias = 0)"}
    blocks = []
    for symbol, M in matrices.items():
        vector = symbol in ("G", "F", "phi", "bias")
        entries = tuple(Entry(i + 1, None if vector else j + 1, tidy(M[i, j], model.masses, model.velocities))
                        for i, j in places[symbol])
        blocks.append(Block(symbol, titles[symbol], entries, M.shape))
    frames = ()
    if equations.formulation == "expanded":  # (large systems' frame positions are read in the code)
        frames = tuple((frame.name, tuple(tidy(model.symbols.to_sympy(e)) for e in frame.position))
                       for frame in model.frames)
    return Presentation(quantities, meanings, tuple(blocks), frames)
