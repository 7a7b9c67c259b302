"""Readable forms of derived entries, for people (text and LaTeX): angle sums recombined, terms
grouped by mass or by trigonometric factor, whichever is shorter, and sin^2 or cos^2 kept,
whichever is shorter. Every step is an identity; nothing here changes the maths.
"""

from __future__ import annotations

import mpmath
import sympy as sp
from sympy.core.mul import _keep_coeff  # c (a + b) kept so: sympy's own Mul would distribute c

from lagrangegen.algebra import USE_SYMENGINE, Symbols, to_engine
from lagrangegen.trig import (expanded_size, most_readable, products_rewritten, recombine_angle_sums,
                              shorter_pythagoras, squares_rewritten)


# Past this many terms an entry is shown as derived: regrouping it would take long and read no better.
MAX_TERMS = 60
# Up to this many its angle sums are recombined still (pairs of terms, found by a hash: quick), which
# can bring it below MAX_TERMS: parallel joint axes make cos(q2)cos(q3) - sin(q2)sin(q3) everywhere.
MAX_RECOMBINED = 400
MAX_EXPANDED = 1000  # nor is one regrouped whose expansion could have more terms ((a + b + 1)**63)


# Significant digits of a number shown as a decimal (`--digits`).
DIGITS = 6

# A fraction p/q with q up to this, q not a multiple of 5, and |p| up to SIMPLE_NUMERATOR stays a
# fraction (1/2, 2/3, 3/4, 5/12): the structure of a symbolic system. Any other is shown as a
# decimal (0.2, 0.3, 0.0219: what a description writes, 0.2 being exactly 1/5 to us).
SIMPLE_DENOMINATOR = 12
SIMPLE_NUMERATOR = 100


# An integer of more bits than this (about 30 digits) is shown as a decimal too: a double's powers
# can have thousands of digits (1e-308**-64), past what Python even converts to text.
MAX_INTEGER_BITS = 100


def decimals(expr: sp.Expr, digits: int = DIGITS) -> sp.Expr:
    """Every fraction that is not simple as a decimal: 29711/4000000000 as 7.42775e-6, 219/10000
    as 0.0219. Kept to 15 digits while terms are grouped; printers show `digits` of them."""
    numbers = {r: sp.Float(r, max(15, digits)) for r in expr.atoms(sp.Rational)
               if r.q > SIMPLE_DENOMINATOR or r.q % 5 == 0 or abs(r.p) > SIMPLE_NUMERATOR and not r.is_Integer
               or abs(r.p).bit_length() > MAX_INTEGER_BITS}
    return expr.xreplace(numbers) if numbers else expr


def decimal_text(number: sp.Float, digits: int) -> tuple[str, int | None]:
    """(mantissa, exponent of 10 or None) of a decimal to `digits` significant digits, with no
    trailing zeros: (7.42775, -6), (0.0219, None)."""
    text = mpmath.nstr(mpmath.mpf(number._mpf_ if isinstance(number, sp.Float) else number), digits,
                       min_fixed=-4, max_fixed=digits, strip_zeros=True)
    mantissa, _, exponent = text.partition("e")
    if mantissa.endswith(".0"):
        mantissa = mantissa[:-2]
    return mantissa, int(exponent) if exponent else None


def readable(expr: sp.Expr, masses: tuple[sp.Expr, ...] = (), velocities: tuple[sp.Expr, ...] = ()) -> sp.Expr:
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_RECOMBINED):
        return expr
    engine = to_engine(expr)
    if expanded_size(engine) > MAX_EXPANDED:
        return expr
    if expr.is_Add and len(expr.args) > MAX_TERMS:  # too long to regroup, not to recombine (the UR5's sums)
        recombined = recombine_angle_sums(expr)
        if not (recombined.is_Add and len(recombined.args) > MAX_TERMS):
            return readable(recombined, masses, velocities)
        return most_readable((expr, recombined))
    expr = _expanded(expr, engine)
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_TERMS):
        return expr
    expr = _shorter_double_angles(shorter_pythagoras(recombine_angle_sums(expr, expanded=True)))
    candidates = []
    if masses:
        candidates.append(sp.Add(*(k * sp.Add(*c) for k, c in _collected(expr, list(masses)).items())))
    factors = sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key) + list(velocities)
    candidates.append(_grouped(expr, factors))
    candidates.append(-_grouped(-expr, factors))  # -a (b + c) rather than a (-b - c)
    candidates.append(drawn_out(expr))
    return most_readable(candidates)


def _expanded(expr: sp.Expr, engine) -> sp.Expr:
    """sp.expand(expr) (`engine`: expr in the engine), by the engine where the expression holds
    only what both expand alike (sums, products, whole powers, sin and cos of symbols and
    numbers): sympy's expand of the PUMA's Coriolis entries was a fifth of its text's time. The
    same sum, but for the last bit of a decimal coefficient, which the engine may add up in
    another order."""
    symbols = expr.free_symbols
    alike = lambda node: (type(node) in _EXPANDED_ALIKE or node.is_Rational or node.is_Float
                          or node.is_Pow and node.exp.is_Integer)
    # (the engine knows symbols by name only)
    if USE_SYMENGINE and len({s.name for s in symbols}) == len(symbols) and all(map(alike, sp.preorder_traversal(expr))):
        return Symbols(symbols).to_sympy(engine.expand())
    return sp.expand(expr)


_EXPANDED_ALIKE = {sp.Add, sp.Mul, sp.sin, sp.cos, sp.Symbol}  # (and numbers: rationals, decimals)


def _collected(expr: sp.Expr, symbols: list) -> dict:
    """sympy's collect(expr, symbols, evaluate=False), faster, each sum as its terms: {power of a
    symbol: the terms (divided by it) whose first symbol, in the order given, is that power's}."""
    order = {s: k for k, s in enumerate(symbols)}
    groups: dict = {}
    for term in sp.Add.make_args(expr):
        held = [(order[base], f) for f in sp.Mul.make_args(term) if (base := f.as_base_exp()[0]) in order]
        key = min(held, key=lambda pair: pair[0])[1] if held else sp.Integer(1)
        groups.setdefault(key, []).append(term / key)
    return groups


def _grouped(expr: sp.Expr, factors: list) -> sp.Expr:
    """Terms gathered by their trig or velocity factor (as collect does), each coefficient's
    common factors drawn out, then those of the whole."""
    return drawn_out(sp.Add(*(_times(drawn_out(sp.Add(*c), inner=k != 1), k)
                              for k, c in _collected(expr, factors).items())))


def drawn_out(expr: sp.Expr, inner: bool = False) -> sp.Expr:
    """sympy's factor_terms of an expanded sum, faster (it was most of a text's time): the terms'
    numeric content (a rational, or a number all share in size), a minus sign where all terms
    are negative, and their common powers drawn out, and so in the arguments of functions
    (sin(2 a - 2 b) as sin(2 (a - b))). A fraction's denominator is drawn out only where no term
    is left a whole coefficient (x/3 + y and r^2 (m1/3 + m2) stay), unless the sum is to be a
    factor of a product (`inner`: l1 (m1 + 2 m2)/2 of cos q1). Sums with other than whole
    positive exponents go to factor_terms itself."""
    if expr.is_Mul:
        return _arguments_drawn_out(expr)
    if not expr.is_Add:
        return sp.factor_terms(expr) if expr.args else expr
    content, primitive = expr.as_content_primitive(clear=inner)
    terms = [_arguments_drawn_out(t) for t in sp.Add.make_args(primitive)]
    coefficients = [t.as_coeff_Mul()[0] for t in terms]
    if all(c.is_negative for c in coefficients):
        content, terms, coefficients = -content, [-t for t in terms], [-c for c in coefficients]
    sizes = {abs(c) for c in coefficients}
    if len(sizes) == 1 and (size := sizes.pop()) != 1:  # 0.37 a - 0.37 b: 0.37 (a - b)
        content, terms = content * size, [_times(sp.sign(c), t.as_coeff_Mul()[1]) for c, t in zip(coefficients, terms)]
    split = [t.as_coeff_Mul() for t in terms]
    powers = [rest.as_powers_dict() for _, rest in split]
    common: dict | None = None
    for found in powers:
        whole = {b: e for b, e in found.items() if not b.is_Number}
        if any(not (e.is_Integer and e > 0) for e in whole.values()):
            return sp.factor_terms(expr)
        common = whole if common is None else {b: min(e, whole[b]) for b, e in common.items() if b in whole}
    if not common:
        return _keep_coeff(content, sp.Add(*terms), clear=inner, sign=True)
    rest = sp.Add(*(_times(c, sp.Mul(*(b**(e - common.get(b, 0)) for b, e in found.items())))
                    for (c, _), found in zip(split, powers)))
    return _keep_coeff(content, sp.Mul(*(b**e for b, e in common.items())) * rest, sign=True)


def _times(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    """a b with a's number kept in front (sympy's Mul would distribute it over a sum)."""
    number, rest = a.as_coeff_Mul()
    return _keep_coeff(number, rest * b, sign=True)


def _arguments_drawn_out(term: sp.Expr) -> sp.Expr:
    functions = [f for f in term.atoms(sp.Function) if f.args[0].is_Add]
    return term.xreplace({f: f.func(drawn_out(f.args[0])) for f in functions}) if functions else term


def _shorter_double_angles(expr: sp.Expr) -> sp.Expr:
    """2 sin(x) cos(x) as sin(2 x), and cos(x)^2, sin(x)^2 through cos(2 x), where that is shorter
    (J sin(2 theta), not 2 J sin(theta) cos(theta))."""
    for sine in sorted(expr.atoms(sp.sin), key=sp.default_sort_key):
        x = sine.args[0]
        cosine = sp.cos(x)
        if not expr.has(cosine):
            continue
        halved = products_rewritten(expr, sine, cosine, sp.sin(2 * x) / 2)
        doubled = squares_rewritten(halved, {cosine: (1 + sp.cos(2 * x)) / 2, sine: (1 - sp.cos(2 * x)) / 2})
        expr = most_readable((expr, halved, doubled))
    return expr
