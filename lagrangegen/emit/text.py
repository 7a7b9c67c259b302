"""`--format text`: the equations for a terminal, no line longer than LINE_WIDTH."""

from __future__ import annotations

import contextvars

import sympy as sp
from sympy.printing.str import StrPrinter

from lagrangegen.derivation import Equations
from lagrangegen.emit.header import header_facts, identification_facts
from lagrangegen.errors import SpecError
from lagrangegen.emit.presentation import presented, reduced_facts, short_names
from lagrangegen.emit.readable import DIGITS, decimal_text, decimals
from lagrangegen.emit.steps import derivation_symbols
from lagrangegen.emit.templating import render
from lagrangegen.progress import no_progress

LINE_WIDTH = 100  # characters; a longer entry continues on the next lines, indented
INDENT = 6


# `--short-names`: declared name -> the name printed (q1, q1', u1, ...), for the one rendering
# under way (render_text sets it; every to_text of that rendering reads it).
_SHORT_NAMES: contextvars.ContextVar[dict] = contextvars.ContextVar("short_names", default={})


class _Printer(StrPrinter):
    """sympy's text with decimals to a number of significant digits (and --short-names')."""

    def __init__(self, digits: int):
        super().__init__()
        self._digits = digits
        self._names = _SHORT_NAMES.get()

    def _print_Symbol(self, symbol):
        return self._names.get(symbol.name, symbol.name)

    def _print_Add(self, expr, order=None):
        # an angle sum of renamed coordinates in their order: q2 + q3 + q4, not as the long names sort
        if self._names and all(a.is_Symbol for a in expr.args):
            key = lambda name: (name.rstrip("0123456789'"), int(name.rstrip("'")[len(name.rstrip("0123456789'")):] or 0))
            return " + ".join(sorted((self._print(a) for a in expr.args), key=key))
        return super()._print_Add(expr, order)

    def _print_Float(self, number):
        mantissa, exponent = decimal_text(number, self._digits)
        return mantissa if exponent is None else f"{mantissa}e{exponent}"


def to_text(expr: sp.Expr, digits: int = DIGITS) -> str:
    return _Printer(digits).doprint(expr).replace("**", "^")


def wrapped(text: str, width: int = LINE_WIDTH, indent: int = INDENT) -> list[str]:
    """The text in lines of at most `width`, each continuation indented by `indent`: broken
    before a ' + ' or ' - ', else after a ', ', else after a '*' or at a space, where it can."""
    lines, rest, room = [], text, width
    while len(rest) > room:
        cut = max(rest.rfind(" + ", 0, room), rest.rfind(" - ", 0, room))
        if cut <= indent:
            cut = rest.rfind(", ", 0, room - 1) + 2
        if cut <= indent + 1:
            cut = max(rest.rfind("*", 0, room), rest.rfind(" ", 0, room)) + 1
        if cut <= indent + 1:  # one unbreakable token (a long name or number): as it is
            break
        lines.append(rest[:cut].rstrip())
        rest = rest[cut:].lstrip()
        room = width - indent
    lines.append(rest)
    return [lines[0]] + [" " * indent + line for line in lines[1:] if line]


def _fitted(text: str) -> str:
    """Every line of the text within LINE_WIDTH, continued one level deeper than it starts."""
    out = []
    for line in text.split("\n"):
        depth = len(line) - len(line.lstrip(" "))
        out.extend(wrapped(line, indent=depth + 4) if len(line) > LINE_WIDTH else [line])
    return "\n".join(out)


_TEXT_LABELS = {"T_body": "{T}_{s}", "T": "{T}", "V": "{V}", "R": "{R}", "L": "{L}", "p": "d{L}/d{s}'",
                "dp": "d/dt d{L}/d{s}'", "dq": "d{L}/d{s}", "phi": "phi{s}", "rate": "(A q' + b){s}"}
_TEXT_VECTORS = {"position": "{axis}_{s}", "velocity": "{axis}_{s}'", "velocity_axes": "v{axis}_{s} (in its frame's axes)",
                 "angular": "w{axis}_{s} (in its own axes)"}


def _text_steps(equations: Equations, digits: int) -> list[dict]:
    from lagrangegen.emit.steps import clash_note, clashing_symbols, derivation_steps, labelled

    clashing = clashing_symbols(equations.model)
    symbols = derivation_symbols(equations.model, lambda k: k + "*")  # (R*: not the description's R)
    renamed = _SHORT_NAMES.get()

    def scalar(row):
        if row.kind == "EL":
            return to_text(row.right, digits)
        return _TEXT_LABELS[row.kind].format(s=renamed.get(row.subject, row.subject), **symbols)

    vector = lambda row, axis: _TEXT_VECTORS[row.kind].format(axis=axis or "", s=row.subject)
    note = [{"title": "Note", "subject": None, "rows": [], "note": clash_note(clashing, lambda k: k + "*")}] if clashing else []
    return note + labelled(derivation_steps(equations, digits), scalar, vector)


def render_text(equations: Equations, digits: int = DIGITS, step=no_progress, steps: bool = False,
                short: bool = False) -> str:
    """The equations for a terminal; `short`: coordinates and inputs as q1, u1, ... with a legend."""
    renamed = short_names(equations.model) if short else {}
    token = _SHORT_NAMES.set(renamed)
    try:
        return _render_text(equations, digits, step, steps, renamed)
    finally:
        _SHORT_NAMES.reset(token)


def _render_text(equations: Equations, digits: int, step, steps: bool, renamed: dict) -> str:
    model = equations.model
    compact = len(model.coordinates) < 10 and len(model.inputs) < 10

    def label(symbol, entry):
        if entry.column is None:
            return f"{symbol}{entry.row}" if compact else f"{symbol}[{entry.row}]"
        return f"{symbol}{entry.row}{entry.column}" if compact else f"{symbol}[{entry.row},{entry.column}]"

    def line(name: str, value) -> list[str]:
        return wrapped(f"  {name} = {to_text(value, digits)}", indent=INDENT)

    shown = presented(equations, digits, step)
    derivation = [{"title": s["title"] + (f" {renamed.get(s['subject'], s['subject'])}" if s["subject"] else ""),
                   "lines": wrapped("  " + s["note"], indent=INDENT) if "note" in s else
                   [t for label, value in s["rows"] for t in line(label, value)]}
                  for s in (_text_steps(equations, digits) if steps else [])]
    blocks = [{"symbol": b.symbol, "title": b.title,
               "lines": [text for e in b.entries for text in line(label(b.symbol, e), e.value)],
               "empty": b.shape[0] * b.shape[1] == 0} for b in shown.blocks]
    return _fitted(render(
        "text/equations.txt.j2",
        **header_facts(equations),
        meanings=[f"{kind}k: {meaning}" for kind, meaning in shown.meanings],
        per_link=shown.per_link,
        quantities=[text for q in shown.quantities for text in line(q.symbol.name, q.value)],
        steps=derivation,
        short=[f"{short} = {name}" for name, short in renamed.items() if not name.endswith("'")],
        shown_coordinates=[renamed.get(q.name, q.name) for q in model.coordinates],
        shown_inputs=[renamed.get(u.symbol.name, u.symbol.name) for u in model.inputs],
        symbols=derivation_symbols(model, lambda k: k + "*"),
        blocks=blocks,
        frames=[text for name, position in shown.frames
                for text in [f"  {name}:"] + [t for axis, e in zip("xyz", position) for t in
                                              wrapped(f"    {axis} = {to_text(e, digits)}", indent=INDENT + 2)]],
        parameters=[{"name": p.symbol.name, "default": "no default" if p.default is None else number_text(p.default)}
                    for p in model.parameters],
        multipliers=[r.multiplier.name for r in model.constraints],
        reduced=reduced_facts(shown.reduced, lambda x: x.name, lambda x: x.name + "'"),
    ))


def render_regressor_text(equations: Equations, digits: int = DIGITS) -> str:
    """`derive --regressor`: the standard parameters and the base ones as their combinations."""
    facts = identification_facts(equations)
    if facts is None:
        raise SpecError(None, "the regressor comes from the recursive formulation, which these equations are not in")
    model = equations.model
    values = [to_text(decimals(model.symbols.to_sympy(v), digits), digits) for v in equations.engine.regressor.values]
    standard = [text for k, (name, value) in enumerate(zip(facts["names"], values), start=1)
                for text in wrapped(f"  pi{k} = {name} = {value}", indent=INDENT)]
    base = [text for k, name in enumerate(facts["base_names"], start=1)
            for text in wrapped(f"  beta{k} = {name}", indent=INDENT)]
    return _fitted(render("text/regressor.txt.j2", **header_facts(equations), standard=standard, base=base,
                          standard_count=len(facts["names"]), base_count=len(facts["base_names"]), kept=", ".join(str(k + 1) for k in facts["kept"]), states=facts["states"],
                          tolerance=facts["tolerance"]))


def number_text(value: float) -> str:
    """A parameter's default as written for people: an integer without ".0" (n: 20 is 20)."""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 2**53 else repr(value)
