"""`--format text`: the equations for a terminal."""

from __future__ import annotations

import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.emit.header import header_facts
from lagrangegen.emit.presentation import blocks
from lagrangegen.emit.templating import render


def to_text(expr: sp.Expr) -> str:
    return sp.sstr(expr).replace("**", "^")


def render_text(equations: Equations) -> str:
    model = equations.model
    compact = len(model.coordinates) < 10 and len(model.inputs) < 10

    def label(symbol, entry):
        if entry.column is None:
            return f"{symbol}{entry.row}" if compact else f"{symbol}[{entry.row}]"
        return f"{symbol}{entry.row}{entry.column}" if compact else f"{symbol}[{entry.row},{entry.column}]"

    shown = [
        {"title": b.title, "entries": [{"label": label(b.symbol, e), "text": to_text(e.value)} for e in b.entries]}
        for b in blocks(equations)
    ]
    return render(
        "text/equations.txt.j2",
        **header_facts(equations),
        blocks=shown,
        parameters=[{"name": p.symbol.name, "default": "no default" if p.default is None else repr(p.default)}
                    for p in model.parameters],
    )
