"""Readable forms of derived entries, for people (text and LaTeX): angle sums recombined, terms
grouped by mass or by trigonometric factor, whichever is shorter, and sin^2 or cos^2 kept,
whichever is shorter. Every step is an identity; nothing here changes the maths.
"""

from __future__ import annotations

import mpmath
import sympy as sp

from lagrangegen.algebra import to_engine
from lagrangegen.trig import expanded_size, reading_cost, recombine_angle_sums, shorter_pythagoras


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
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_RECOMBINED) or expanded_size(to_engine(expr)) > MAX_EXPANDED:
        return expr
    if expr.is_Add and len(expr.args) > MAX_TERMS:  # too long to regroup, not to recombine (the UR5's sums)
        recombined = recombine_angle_sums(expr)
        if not (recombined.is_Add and len(recombined.args) > MAX_TERMS):
            return readable(recombined, masses, velocities)
        return min((expr, recombined), key=reading_cost)
    expr = sp.expand(expr)
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_TERMS):
        return expr
    expr = _shorter_double_angles(shorter_pythagoras(recombine_angle_sums(expr)))
    candidates = []
    if masses:
        candidates.append(sp.collect(expr, list(masses)))
    factors = sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key) + list(velocities)
    candidates.append(_grouped(expr, factors))
    candidates.append(-_grouped(-expr, factors))  # -a (b + c) rather than a (-b - c)
    candidates.append(sp.factor_terms(expr))
    return min(candidates, key=reading_cost)


def _grouped(expr: sp.Expr, factors: list[sp.Expr]) -> sp.Expr:
    """Terms gathered by their product of trig and velocity factors, each coefficient factored."""
    if not factors:
        return sp.factor_terms(expr)
    groups = sp.collect(expr, factors, evaluate=False, exact=False)
    combined = sp.Add(*(sp.factor_terms(c) * k for k, c in groups.items()))
    return sp.factor_terms(combined)


def _shorter_double_angles(expr: sp.Expr) -> sp.Expr:
    """2 sin(x) cos(x) as sin(2 x), and cos(x)^2, sin(x)^2 through cos(2 x), where that is shorter
    (J sin(2 theta), not 2 J sin(theta) cos(theta))."""
    for sine in sorted(expr.atoms(sp.sin), key=sp.default_sort_key):
        x = sine.args[0]
        cosine = sp.cos(x)
        if not expr.has(cosine):
            continue
        halved = sp.expand(expr.subs(sine * cosine, sp.sin(2 * x) / 2))
        doubled = sp.expand(halved.subs({cosine**2: (1 + sp.cos(2 * x)) / 2, sine**2: (1 - sp.cos(2 * x)) / 2}))
        expr = min((expr, halved, doubled), key=reading_cost)
    return expr
