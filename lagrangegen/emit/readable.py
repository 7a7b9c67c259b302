"""Readable forms of derived entries, for people (text and LaTeX): angle sums recombined, terms
grouped by mass or by trigonometric factor, whichever is shorter, and sin^2 or cos^2 kept,
whichever is shorter. Every step is an identity; nothing here changes the maths.
"""

from __future__ import annotations

import sympy as sp

from lagrangegen.trig import recombine_angle_sums


# Past this many terms an entry is shown as derived: regrouping it would take long and read no better.
MAX_TERMS = 60


# A fraction whose numerator or denominator has more bits than this (about 30 digits) is shown as
# a 17-digit decimal: exact, it would be thousands of digits (a double's powers: 1e-308**-64),
# past what Python even converts to text.
MAX_FRACTION_BITS = 100


def readable(expr: sp.Expr, masses: tuple[sp.Expr, ...] = (), velocities: tuple[sp.Expr, ...] = ()) -> sp.Expr:
    huge = {r: sp.Float(r, 17) for r in expr.atoms(sp.Rational)
            if max(abs(r.p).bit_length(), abs(r.q).bit_length()) > MAX_FRACTION_BITS}
    if huge:
        expr = expr.xreplace(huge)
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_TERMS):
        return expr
    expr = sp.expand(expr)
    if expr.is_Atom or (expr.is_Add and len(expr.args) > MAX_TERMS):
        return expr
    expr = _shorter_pythagoras(recombine_angle_sums(expr))
    candidates = []
    if masses:
        candidates.append(sp.collect(expr, list(masses)))
    factors = sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key) + list(velocities)
    candidates.append(_grouped(expr, factors))
    candidates.append(-_grouped(-expr, factors))  # -a (b + c) rather than a (-b - c)
    candidates.append(sp.factor_terms(expr))
    return min(candidates, key=_cost)


def _grouped(expr: sp.Expr, factors: list[sp.Expr]) -> sp.Expr:
    """Terms gathered by their product of trig and velocity factors, each coefficient factored."""
    if not factors:
        return sp.factor_terms(expr)
    groups = sp.collect(expr, factors, evaluate=False, exact=False)
    combined = sp.Add(*(sp.factor_terms(c) * k for k, c in groups.items()))
    return sp.factor_terms(combined)


def _shorter_pythagoras(expr: sp.Expr) -> sp.Expr:
    """cos(x)**2 written as 1 - sin(x)**2 where that is shorter (m l^2 sin^2 q, not m l^2 - m l^2 cos^2 q)."""
    for cosine in sorted(expr.atoms(sp.cos), key=sp.default_sort_key):
        if not expr.has(cosine**2):
            continue
        sine = sp.sin(cosine.args[0])
        alternative = sp.expand(expr.subs(cosine**2, 1 - sine**2))
        if _cost(alternative) < _cost(expr):
            expr = alternative
    return expr


def _cost(expr: sp.Expr) -> tuple[int, ...]:
    """Fewer operations (an overall sign is free), then fewer sums that open with a minus."""
    ops = sp.count_ops(-expr if expr.could_extract_minus_sign() else expr)
    text = str(expr)
    return ops, text.count("(-"), text.count("-"), len(text)
