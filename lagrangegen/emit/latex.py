"""`--format latex`: the equations for lecture notes, as a fragment (needs amsmath) or, with
--standalone, a document that compiles with pdflatex."""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.latex import LatexPrinter

from lagrangegen.derivation import Equations
from lagrangegen.emit.header import header_facts
from lagrangegen.emit.presentation import Block, presented, reduced_facts, short_names
from lagrangegen.emit.readable import DIGITS, decimal_text
from lagrangegen.emit.steps import derivation_symbols
from lagrangegen.emit.escape import latex_text
from lagrangegen.emit.templating import render
from lagrangegen.model.namespace import acceleration_symbol
from lagrangegen.progress import no_progress
from lagrangegen.spec.typeset import GREEK

LINE_WIDTH = 55  # visible characters of mathematics per line, a label included
DISPLAY_LINES = 1000  # lines of one align* display at most (pdflatex held 4,700, not 30,000)
EQUATION_WIDTH = 45  # visible characters of D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u, spaces included
MULTIPLIERS_WIDTH = 11  # of " + A(q, t)^T lambda"
LABEL_ALLOWANCE = 5  # visible characters of a label that LINE_WIDTH leaves room for (d_{12} = d_{21})
MATRIX_ROWS = 30  # entries of q or u that a column vector may have (an 11pt article's page holds about 35)

TITLES = {
    "D": r"Inertia matrix $D(q)$, symmetric:",
    "C": r"Coriolis and centrifugal matrix $C(q,\dot{q})$:",
    "G": r"Gravity and spring forces $G(q) = \partial V / \partial q$:",
    "F": r"Dissipative forces $F(q,\dot{q}) = \partial R / \partial \dot{q}$:",
    "B": r"Input matrix $B(q)$:",
    "phi": r"Holonomic constraints $\varphi(q,t) = 0$:",
    "A": r"Constraint Jacobian $A(q,t)$, a row per multiplier:",
    "bias": r"Constraint bias $\gamma = \dot{A}\,\dot{q}$ and the time terms, so that $A\,\ddot{q} + \gamma = 0$:",
    "S": r"Rates from the independent ones, $\dot{q} = S(q)\,\nu + s$:",
    "s": r"The rates' offset $s$ (terms without rates, and time):",
    "w": r"The dependent accelerations at $\dot{\nu} = 0$, $w = -A_d^{-1} \gamma$ (with $\dot{q}_d$ from $S$):",
    "Dr": r"Reduced inertia matrix $D_r = S^{T} D S$, symmetric:",
    "kr": r"Reduced velocity terms $k_r = S^{T} (D w + C \dot{q})$:",
    "Gr": r"Reduced gravity and spring forces $G_r = S^{T} G$:",
    "Fr": r"Reduced dissipative forces $F_r = S^{T} F$:",
    "Br": r"Reduced input matrix $B_r = S^{T} B$:",
}
# With a free-flyer (model.free_flyer) the equations are in v, which is not q': its titles
FREE_FLYER_TITLES = {
    "C": r"Coriolis and centrifugal matrix $C(q,v)$:",
    "G": r"Gravity and spring forces $G(q)$, each $V$'s derivative along its velocity's motion:",
    "F": r"Dissipative forces $F(q,v) = \partial R / \partial v$:",
}
FREE_FLYER_EQUATION = r"D(q)\,\dot{v} + C(q,v)\,v + G(q) + F(q,v)"
EQUATION = r"D(q)\,\ddot{q} + C(q,\dot{q})\,\dot{q} + G(q) + F(q,\dot{q})"
# a block's entries' letter, where not its symbol lower-cased
_LETTERS = {"phi": r"\varphi", "bias": r"\gamma", "S": "S", "Dr": "d^{r}", "kr": "k^{r}", "Gr": "g^{r}", "Fr": "f^{r}",
            "Br": "b^{r}"}


class _Printer(LatexPrinter):
    """sympy's LaTeX with \\sin q_{2} for a plain symbol but \\sin(q_{1} + q_{2}) otherwise, and
    decimals to a number of significant digits (7.42775 \\cdot 10^{-6})."""

    def __init__(self, names: dict[sp.Symbol, str], digits: int = DIGITS, order: dict | None = None):
        super().__init__({"symbol_names": names, "fold_func_brackets": True})
        self._digits = digits
        self._order = order or {}  # --short-names: a sum of coordinates in their order (q_{2} + q_{3})

    def _print_Add(self, expr, order=None):
        if self._order and all(a in self._order for a in expr.args):
            return " + ".join(self._print(a) for a in sorted(expr.args, key=self._order.get))
        return super()._print_Add(expr, order)

    def _needs_function_brackets(self, expr) -> bool:
        return not expr.is_Symbol

    def _print_Float(self, number):
        mantissa, exponent = decimal_text(number, self._digits)
        return mantissa if exponent is None else rf"{mantissa} \cdot 10^{{{exponent}}}"


def _name_parts(name: str) -> tuple[str, str]:
    r"""(head, subscript) of a declared name in LaTeX: a Greek name is its letter, and what
    follows the head becomes the subscript: lc1 -> (l, c1), J2yz -> (J, 2yz), Ixx -> (I, xx),
    theta_m -> (\theta, m), tau_q1 -> (\tau, q1), cz_3 -> (c, z,3), x_elbow -> (x, \mathrm{elbow}),
    mass1 -> (\mathit{mass}, 1), pivot -> (\mathit{pivot}, "")."""
    head, _, tail = name.partition("_")
    letters = len(head) - len(head.lstrip("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"))
    word, rest = head[:letters], head[letters:]
    if word in GREEK:
        base = "\\" + word
    elif len(word) <= 2 or set(word[1:]) <= set("xyz"):  # lc1, m1, Ix, Ixx, I3xz
        base, rest = word[:1], word[1:] + rest
    else:  # a word: mass1, pivot
        base = r"\mathit{" + word + "}"
    parts = [p for p in (rest, *tail.split("_")) if p]
    shown = ["\\" + p if p in GREEK else r"\mathrm{" + p + "}" if len(p) >= 3 and p.isalpha() else p for p in parts]
    return base, ",".join(shown)


def _latex_name(name: str) -> str:
    base, subscript = _name_parts(name)
    return f"{base}_{{{subscript}}}" if subscript else base


def _dotted(name: str, dots: int) -> str:
    r"""theta_m -> \dot{\theta}_{m}: the dot goes on the symbol's head, not on its subscript."""
    base, subscript = _name_parts(name)
    accent = r"\dot" if dots == 1 else r"\ddot"
    return f"{accent}{{{base}}}" + (f"_{{{subscript}}}" if subscript else "")


def _visible_width(latex: str) -> int:
    """About how wide a piece of LaTeX prints: a command counts as one character; braces, _ and ^
    as none."""
    return len(re.sub(r"[{}_^]", "", re.sub(r"\\(left|right)\b", "", re.sub(r"\\[A-Za-z]+", "x", latex))))


def _lines(printer: _Printer, expr: sp.Expr, width: int = LINE_WIDTH) -> list[str]:
    """The expression in lines of at most `width` visible characters: broken between the terms
    of a sum, and inside the bracket of a product too wide for a line (a factor that cannot be
    broken, a long function argument, stays whole)."""
    terms = printer._as_ordered_terms(expr) if expr.is_Add else [expr]
    lines, current = [], ""
    for index, term in enumerate(terms):
        negative = term.could_extract_minus_sign()
        magnitude = -term if negative else term
        sign = ("- " if negative else "") if index == 0 else (" - " if negative else " + ")
        body = printer.doprint(magnitude)
        if magnitude.is_Add:
            body = rf"\left({body}\right)"
        broken = _broken_product(printer, magnitude, width) if _visible_width(body) > width else None
        if broken is not None and len(broken) > 1:
            if current:
                lines.append(current)
            lines.append((sign if not (lines or current) else sign.lstrip()) + broken[0])
            lines.extend(broken[1:])
            current = lines.pop()
        elif current and _visible_width(current + sign + body) > width:
            lines.append(current)
            current = sign.lstrip() + body
        else:
            current += sign + body
    lines.append(current)
    return lines


def _broken_factors(printer: _Printer, term: sp.Expr, width: int) -> list[str] | None:
    """A product of no sum, too wide for a line, as lines of its factors, each continued with
    \\cdot (the long names of a URDF's joints make such monomials); None if it has one factor."""
    factors = term.as_ordered_factors()
    if len(factors) < 2:
        return None
    lines, current = [], ""
    for factor in factors:
        piece = _factor(printer, factor)
        if current and _visible_width(current + " " + piece) > width:
            lines.append(current)
            current = r"\cdot " + piece
        else:
            current = f"{current} {piece}" if current else piece
    lines.append(current)
    return lines


def _factor(printer: _Printer, factor: sp.Expr) -> str:
    """A factor printed on its own: a sum in brackets (printed alone it would have none, and
    (a + b) c would read a + b c)."""
    return rf"\left({printer.doprint(factor)}\right)" if factor.is_Add else printer.doprint(factor)


def _row_lines(printer: _Printer, label: str, expr: sp.Expr) -> list[str]:
    """The lines of an aligned row `label &= ...`: every line starts at the alignment point, so
    the label's width is taken from each."""
    return _lines(printer, expr, LINE_WIDTH - max(0, _visible_width(label) - LABEL_ALLOWANCE))


def _broken_product(printer: _Printer, term: sp.Expr, width: int) -> list[str] | None:
    """A product with a sum among its factors as lines: the other factors, then the widest sum
    in \\bigl( \\bigr), itself in lines (which \\left( \\right) cannot span); None if it has no sum."""
    if not term.is_Mul:
        return None
    sums = [f for f in term.args if f.is_Add]
    if not sums:
        return _broken_factors(printer, term, width)
    widest = max(sums, key=lambda f: _visible_width(printer.doprint(f)))
    others = sp.Mul(*[f for f in term.args if f is not widest])
    prefix = "" if others == 1 else _factor(printer, others) + r" \,"
    lines = []
    if _visible_width(prefix) > width // 2:  # the other factors on lines of their own, the bracket after them
        lines = _broken_factors(printer, others, width) or [prefix]
        prefix = r"\cdot "
    inner = _lines(printer, widest, max(20, width - 4 - _visible_width(prefix)))  # (the first line holds the prefix)
    inner[0] = prefix + r"\bigl(" + inner[0]
    inner[-1] += r"\bigr)"
    return lines + inner


def _entry_label(symbol: str, row: int, column: int | None, wide: bool) -> str:
    letter = _LETTERS.get(symbol, symbol.lower())
    if column is None:
        return f"{letter}_{{{row}}}"
    return f"{letter}_{{{row},{column}}}" if wide else f"{letter}_{{{row}{column}}}"


def _in_displays(rows: list[dict]) -> list[list[dict]]:
    """Aligned rows ({"label", "lines"}) in displays of at most DISPLAY_LINES lines each, one align*
    environment a display: TeX holds an environment's whole body in memory, and a 101-joint
    robot's 30,000 lines of quantities overflow pdflatex's. A row split across two displays
    goes on in the second without its label (None)."""
    displays, current, held = [], [], 0  # held: the lines in `current`
    for row in rows:
        label, lines = row["label"], row["lines"]
        while lines:
            if held == DISPLAY_LINES:
                displays.append(current)
                current, held = [], 0
            piece = lines[:DISPLAY_LINES - held]
            current.append({"label": label, "lines": piece})
            held += len(piece)
            label, lines = None, lines[len(piece):]
    return displays + [current] if current else displays


def _listed(names: list[str], end: str) -> list[str]:
    """A long vector as its transposed row, broken between entries into lines: a column of more
    than MATRIX_ROWS entries is taller than the page."""
    lines, current = [], r"\bigl("
    for index, name in enumerate(names):
        entry = name + (r"\bigr)^{T}" + end if index == len(names) - 1 else ",\\ ")
        if current.strip() and _visible_width(current + entry) > LINE_WIDTH - LABEL_ALLOWANCE:
            lines.append(current.rstrip("\\ ").rstrip())
            current = ""
        current += entry
    return lines + [current]


def _block(block: Block, printer: _Printer, wide: bool, titles: dict) -> dict:
    rows = []
    for entry in block.entries:
        label = _entry_label(block.symbol, entry.row, entry.column, wide)
        if block.symbol == "D" and entry.column != entry.row:
            label += " = " + _entry_label(block.symbol, entry.column, entry.row, wide)
        rows.append({"label": label, "lines": _row_lines(printer, label, entry.value)})
    count = block.shape[0] * block.shape[1]
    shown = sum(2 if block.symbol == "D" and e.row != e.column else 1 for e in block.entries)
    letter = _LETTERS.get(block.symbol, block.symbol.lower())
    others = (f"{letter}_{{ij}}" if block.shape[1] > 1 or block.symbol in ("D", "C", "B", "A", "S", "Dr", "Br")
              else f"{letter}_{{i}}")
    return {"symbol": block.symbol, "title": titles[block.symbol], "displays": _in_displays(rows), "others": others,
            "others_zero": 0 < shown < count, "all_zero": not block.entries, "empty": count == 0}


# How the kinds of named quantities (emit.named) are typeset: the head, before link and component.
_HEADS = {"w": r"\omega", "v": "v", "dw": r"\dot{\omega}", "dv": r"\dot{v}", "a": "a", "U": "U", "n": "n",
          "f": "f", "nc": "n^{c}", "fc": "f^{c}", "m": "m", "h": "h", "I": "I", "mc": "m^{c}", "hc": "h^{c}",
          "Ic": "I^{c}", "t": "t"}


def _quantity_name(quantity) -> str:
    r"""\omega_{3x}: link 3's angular velocity, x component; t_{12}: shared term 12."""
    if quantity.link is None:
        return f"{_HEADS[quantity.kind]}_{{{quantity.component}}}"
    return f"{_HEADS[quantity.kind]}_{{{quantity.link}{quantity.component}}}"


def _latex_steps(equations: Equations, digits: int, printer: _Printer, names: dict) -> list[dict]:
    """The derivation's steps (emit.steps) as aligned rows."""
    from lagrangegen.emit.steps import clash_note, clashing_symbols, derivation_steps, labelled

    coordinate = {q.name: q for q in equations.model.coordinates}
    clashing = clashing_symbols(equations.model)
    symbol = derivation_symbols(equations.model, _distinct)  # (\mathcal{R}: not the description's R)
    body = lambda name: r"\mathrm{" + latex_text(name) + "}"

    forces = {}  # a wide generalized force's label Q_i -> its value, shown on a row of its own first

    def scalar(row):
        if row.kind == "EL":
            force = printer.doprint(row.right)
            if _visible_width(force) <= LINE_WIDTH // 3:
                return force
            label = rf"Q_{{{names[coordinate[row.subject]]}}}"  # (a wide label pushes every line right)
            forces[label] = row.right
            return label
        if row.kind in ("p", "dp", "dq"):
            x = coordinate[row.subject]
            partial = (rf"\frac{{\partial {symbol['L']}}}{{\partial {_dotted(x.name, 1)}}}" if row.kind != "dq"
                       else rf"\frac{{\partial {symbol['L']}}}{{\partial {names[x]}}}")
            return (r"\frac{d}{dt}" + partial) if row.kind == "dp" else partial
        if row.kind in ("phi", "rate"):
            return (r"\varphi_{" if row.kind == "phi" else r"(A \dot{q} + b)_{") + row.subject + "}"
        return f"{symbol['T']}_{{{body(row.subject)}}}" if row.kind == "T_body" else symbol[row.kind]

    def vector(row, axis):
        head = {"position": axis, "velocity": rf"\dot{{{axis}}}", "velocity_axes": f"v_{{{axis}}}" if axis else "v",
                "angular": rf"\omega_{{{axis}}}" if axis else r"\omega"}[row.kind]
        return f"{head}^{{{body(row.subject)}}}" if row.kind in ("velocity_axes", "angular") else f"{head}_{{{body(row.subject)}}}"

    steps = labelled(derivation_steps(equations, digits), scalar, vector)
    rows = lambda s: [row for label, value in s["rows"]
                      for row in ([(label, forces[label])] if label in forces else []) + [(label, value)]]
    note = ([{"title": "Note: " + clash_note(clashing, lambda k: f"${symbol[k]}$", lambda k: f"${k}$") + ".",
              "displays": []}] if clashing else [])
    return note + [{"title": latex_text(s["title"]) + (f" ${names[coordinate[s['subject']]]}$" if s["subject"] else "") + ":",
                    "displays": _in_displays([{"label": label, "lines": _row_lines(printer, label, value)}
                                              for label, value in rows(s)])}
                   for s in steps]


def _distinct(symbol: str) -> str:
    """A derivation's symbol (T, V, R, L) that the description also declares, typeset apart."""
    return rf"\mathcal{{{symbol}}}"


def _base_velocity_name(suffix: str) -> str:
    """A free-flyer's velocity (model.free_flyer.VELOCITY: vx, ..., wz) as a textbook prints it."""
    return ("v" if suffix[0] == "v" else r"\omega") + "_{" + suffix[1] + "}"


def render_latex(equations: Equations, standalone: bool = False, digits: int = DIGITS,
                 step=no_progress, steps: bool = False, short: bool = False) -> str:
    """The equations as LaTeX; `short`: coordinates and inputs as q_1, u_1, ... with a legend."""
    model = equations.model
    shown = presented(equations, digits, step)
    declared = list(model.coordinates) + [p.symbol for p in model.parameters] + [u.symbol for u in model.inputs]
    declared += [r.multiplier for r in model.constraints]
    given = dict(model.latex)  # the description's `latex:` key
    renamed = {}  # --short-names: declared name -> its LaTeX
    if short:
        renamed = {name: _latex_name(text) for name, text in short_names(model).items() if not name.endswith("'")}
        given.update(renamed)
    names = {s: given.get(s.name) or _latex_name(s.name) for s in declared}
    names.update({v: _base_velocity_name(v.name[len(model.free_flyer.body) + 1:]) if q is None else
                  rf"\dot{{{given[q.name]}}}" if q.name in given else _dotted(q.name, 1)
                  for q, v in zip(model.rate_coordinates(), model.velocities)})
    names.update({q.symbol: _quantity_name(q) for q in shown.quantities})
    names.update({acceleration_symbol(q): rf"\ddot{{{given[q.name]}}}" if q.name in given else _dotted(q.name, 2)
                  for q in model.coordinates})
    printer = _Printer(names, digits, {q: k for k, q in enumerate(model.coordinates)} if short else None)
    wide = len(model.coordinates) > 9 or len(model.inputs) > 9
    symbols = lambda items: [printer.doprint(s) for s in items]
    q, u = symbols(model.coordinates), symbols([i.symbol for i in model.inputs])
    widest = lambda names: max(map(_visible_width, names), default=0)
    # q and u beside the equation where they fit, else in a display of their own, or one each
    room = LINE_WIDTH + LABEL_ALLOWANCE
    equation = EQUATION_WIDTH + (MULTIPLIERS_WIDTH if model.constraints else 0)
    vectors = ("listed" if max(len(q), len(u)) > MATRIX_ROWS else
               "beside" if widest(q) + widest(u) + equation <= room else
               "apart" if widest(q) + widest(u) + 8 <= room else "each")
    context = dict(
        header_facts(equations),
        q=q,
        u=u,
        short=[f"${latex}$ = {latex_text(name)}" for name, latex in renamed.items()],
        vectors=vectors,
        right_side=(r"B(q)\,u" if u else "0") if not model.constraints else
                   (r"B(q)\,u + " if u else "") + r"A(q,t)^{T} \lambda",
        multipliers=symbols([r.multiplier for r in model.constraints]),
        reduced=reduced_facts(shown.reduced, printer.doprint, lambda x: _dotted(x.name, 1)),
        listed=_in_displays([{"label": label, "lines": _listed(names, end)}
                             for label, names, end in (("q", q, "," if u else "."), ("u", u, ".")) if names]),
        meanings=[(_HEADS[kind], meaning) for kind, meaning in shown.meanings],
        per_link=shown.per_link,
        quantities=_in_displays([{"label": names[q.symbol], "lines": _row_lines(printer, names[q.symbol], q.value)}
                                 for q in shown.quantities]),
        blocks=[_block(b, printer, wide, TITLES | (FREE_FLYER_TITLES if model.free_flyer else {}))
                for b in shown.blocks],
        left_side=FREE_FLYER_EQUATION if model.free_flyer else EQUATION,
        free_flyer_v=",\\allowbreak ".join(symbols(model.velocities)) if model.free_flyer else None,
        frames=_in_displays([{"label": label, "lines": _row_lines(printer, label, value)}
                             for name, position in shown.frames
                             for label, value in zip((rf"{axis}_{{\mathrm{{{latex_text(name)}}}}}" for axis in "xyz"),
                                                     position)]),
        steps=_latex_steps(equations, digits, printer, names) if steps else [],
        symbols=derivation_symbols(model, _distinct),
        standalone=standalone,
    )
    return render("latex/equations.tex.j2", **context)
