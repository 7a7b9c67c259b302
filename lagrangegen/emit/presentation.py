"""The entries of D, C, G, F, B in readable form, shared by the formats meant for people."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.emit.readable import readable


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


def blocks(equations: Equations) -> tuple[Block, ...]:
    model = equations.model
    tidy = lambda e: readable(e, model.masses, model.velocities)

    def matrix(symbol, title, M, upper=False):
        entries = tuple(Entry(i + 1, j + 1, tidy(M[i, j])) for i in range(M.shape[0]) for j in range(M.shape[1])
                        if M[i, j] != 0 and (not upper or j >= i))
        return Block(symbol, title, entries, M.shape)

    def vector(symbol, title, M):
        return Block(symbol, title, tuple(Entry(i + 1, None, tidy(M[i])) for i in range(M.shape[0]) if M[i] != 0),
                     M.shape)

    return (
        matrix("D", "Inertia matrix D(q), symmetric", equations.D, upper=True),
        matrix("C", "Coriolis and centrifugal matrix C(q, q')", equations.C),
        vector("G", "Gravity and spring forces G(q) = dV/dq", equations.G),
        vector("F", "Dissipative forces F(q, q') = dR/dq'", equations.F),
        matrix("B", "Input matrix B(q)", equations.B),
    )
