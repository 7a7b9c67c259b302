"""`--format latex`: the equations for lecture notes, as a fragment (needs amsmath) or, with
--standalone, a document that compiles with pdflatex."""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.latex import LatexPrinter

from lagrangegen.derive import Equations
from lagrangegen.emit.header import header_facts
from lagrangegen.emit.presentation import Block, blocks
from lagrangegen.emit.templating import render

LINE_WIDTH = 55  # visible characters of mathematics per line before a sum is broken

TITLES = {
    "D": r"Inertia matrix $D(q)$, symmetric:",
    "C": r"Coriolis and centrifugal matrix $C(q,\dot{q})$:",
    "G": r"Gravity and spring forces $G(q) = \partial V / \partial q$:",
    "F": r"Dissipative forces $F(q,\dot{q}) = \partial R / \partial \dot{q}$:",
    "B": r"Input matrix $B(q)$:",
}


class _Printer(LatexPrinter):
    """sympy's LaTeX with \\sin q_{2} for a plain symbol but \\sin(q_{1} + q_{2}) otherwise."""

    def __init__(self, names: dict[sp.Symbol, str]):
        super().__init__({"symbol_names": names, "fold_func_brackets": True})

    def _needs_function_brackets(self, expr) -> bool:
        return not expr.is_Symbol


# Commands sympy's name modifiers (xscr, Mfrak) produce that amsmath alone does not define.
_NEEDS_PACKAGES = (r"\mathscr", r"\mathfrak")


def _latex_name(name: str) -> str:
    r"""A declared name in LaTeX, as sympy typesets it (theta_m -> \theta_{m}), unless that
    needs a package beyond amsmath: then the name as written, in italics."""
    printed = sp.latex(sp.Symbol(name))
    if any(command in printed for command in _NEEDS_PACKAGES):
        return r"\mathit{" + name.replace("_", r"\_") + "}"
    return printed


def _dotted(name: str, dots: int) -> str:
    r"""theta_m -> \dot{\theta}_{m}: the dot goes on the symbol's head, not on its subscript."""
    printed = _latex_name(name)
    accent = r"\dot" if dots == 1 else r"\ddot"
    if printed.startswith(r"\mathit{"):  # one piece: the accent goes over all of it
        return f"{accent}{{{printed}}}"
    cut = min((i for i in (printed.find("_"), printed.find("^")) if i > 0), default=len(printed))
    return f"{accent}{{{printed[:cut]}}}{printed[cut:]}"


def _visible_width(latex: str) -> int:
    """About how wide a piece of LaTeX prints: a command counts as one character; braces, _ and ^
    as none."""
    return len(re.sub(r"[{}_^]", "", re.sub(r"\\(left|right)\b", "", re.sub(r"\\[A-Za-z]+", "x", latex))))


def _lines(printer: _Printer, expr: sp.Expr) -> list[str]:
    """The expression in lines of at most LINE_WIDTH, broken only between the terms of a sum."""
    if not expr.is_Add:
        return [printer.doprint(expr)]
    lines, current = [], ""
    for index, term in enumerate(printer._as_ordered_terms(expr)):
        negative = term.could_extract_minus_sign()
        body = printer.doprint(-term if negative else term)
        if term.is_Add:
            body = rf"\left({body}\right)"
        piece = ("- " if negative else "") + body if index == 0 else (" - " if negative else " + ") + body
        if current and _visible_width(current + piece) > LINE_WIDTH:
            lines.append(current)
            current = piece.lstrip()
        else:
            current += piece
    lines.append(current)
    return lines


def _entry_label(symbol: str, row: int, column: int | None, wide: bool) -> str:
    letter = symbol.lower()
    if column is None:
        return f"{letter}_{{{row}}}"
    return f"{letter}_{{{row},{column}}}" if wide else f"{letter}_{{{row}{column}}}"


def _block(block: Block, printer: _Printer, wide: bool) -> dict:
    rows = []
    for entry in block.entries:
        label = _entry_label(block.symbol, entry.row, entry.column, wide)
        if block.symbol == "D" and entry.column != entry.row:
            label += " = " + _entry_label(block.symbol, entry.column, entry.row, wide)
        rows.append({"label": label, "lines": _lines(printer, entry.value)})
    count = block.shape[0] * block.shape[1]
    shown = sum(2 if block.symbol == "D" and e.row != e.column else 1 for e in block.entries)
    letter = block.symbol.lower()
    others = f"{letter}_{{ij}}" if block.shape[1] > 1 or block.symbol in "DCB" else f"{letter}_{{i}}"
    return {"symbol": block.symbol, "title": TITLES[block.symbol], "rows": rows, "others": others,
            "others_zero": 0 < shown < count, "all_zero": not block.entries, "empty": count == 0}


def render_latex(equations: Equations, standalone: bool = False) -> str:
    model = equations.model
    declared = list(model.coordinates) + [p.symbol for p in model.parameters] + [u.symbol for u in model.inputs]
    names = {s: _latex_name(s.name) for s in declared}
    names.update({v: _dotted(q.name, 1) for q, v in zip(model.coordinates, model.velocities)})
    printer = _Printer(names)
    wide = len(model.coordinates) > 9 or len(model.inputs) > 9
    symbols = lambda items: [printer.doprint(s) for s in items]
    context = dict(
        header_facts(equations),
        q=symbols(model.coordinates),
        u=symbols([i.symbol for i in model.inputs]),
        blocks=[_block(b, printer, wide) for b in blocks(equations)],
        standalone=standalone,
    )
    return render("latex/equations.tex.j2", **context)
