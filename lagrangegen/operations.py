"""sympy's `count_ops(expr)`, the same number, at a fraction of its time.

Choosing the most readable form of an entry counts the operations of every candidate, and
sympy's count_ops splits every product into numerator and denominator (`fraction`, which
rebuilds both and asks assumptions of each factor): a fifth of the time the PUMA's entries took
to become readable, for its 419 candidates. Here a product with no denominator (nearly all) is
counted from its factors as they are; where there is one, or anything but sums, products,
powers of numbers and functions, sympy's own steps are followed or it counts itself.
tests/test_operations.py compares the two on random expressions.
"""

from __future__ import annotations

import sympy as sp
from sympy.core.operations import LatticeOp


class _NotCounted(Exception):
    """A node count_ops treats in a way this module does not follow: sympy counts the whole."""


def count_ops(expr) -> int:
    """sympy's count_ops(expr): of a sympy expression, or of an engine's, which it converts first."""
    if not isinstance(expr, sp.Basic):
        expr = sp.sympify(expr)
    try:
        return _count(expr)
    except _NotCounted:
        return sp.count_ops(expr)


def _count(a) -> int:
    # (the branches follow sympy's count_ops, in its order)
    if a.is_Symbol:
        return 0
    if a.is_Rational:
        return 0 if a is sp.S.One else (a.p < 0) + (a.q != 1)
    if a.is_Number or a.is_NumberSymbol and a is not sp.S.Exp1:  # (a Float, pi)
        return 0
    if a.is_Add:
        total = len(a.args) - 1
        negatives = 0
        for term in a.args:
            if _negative_coefficient(term):
                negatives += 1
                total += _count(-term)
            else:
                total += _count(term)
        return total + (negatives == len(a.args))  # -x - y: NEG and SUB
    if a.is_Mul:
        return _count_product(a)
    return _count_rest(a)


def _count_product(a) -> int:
    total = 0
    if _negative_coefficient(a):
        total += 1
        a = a.as_two_terms()[1] if a.args[0] is sp.S.NegativeOne else -a
    numerator, denominator = _fraction(a)
    if denominator is None:  # (the numerator is then a itself: count_ops goes on with a)
        return total + _count_rest(a)
    numerator, denominator = sp.Mul(*numerator), sp.Mul(*denominator)
    if numerator.is_Integer:  # 1/x, 2/x
        return total + 1 + bool(numerator < 0) + _count(denominator)
    if denominator is sp.S.One:
        return total + _count_rest(a)
    return total + 1 + _count(numerator) + (0 if denominator.is_Integer else _count(denominator))


def _count_rest(a) -> int:
    """count_ops of a node past its branches for numbers, sums and products with a denominator
    (a product negated can be a sum, a symbol, a function: count_ops goes on with that)."""
    if a.is_Pow:
        if a.exp is sp.S.NegativeOne:
            return 1 + _count(a.base)
        if a.base is sp.S.Exp1:
            return 1 + _count(a.exp)
        return 1 + _count(a.base) + _count(a.exp)
    if a is sp.S.Exp1:
        return 1
    if a.is_Mul:
        return len(a.args) - 1 + sum(_count(f) for f in a.args)
    if a.is_Symbol or a.is_Number or a.is_NumberSymbol:
        return 0
    if a.is_Add:  # (count_ops counts its terms here, not its additions)
        return sum(_count(t) for t in a.args)
    if a.is_Function and isinstance(a, sp.Expr) and a.args and not a.is_Piecewise and not isinstance(a, LatticeOp):
        return 1 + sum(_count(x) for x in a.args)
    raise _NotCounted


def _fraction(a) -> tuple[list, list | None]:
    """sympy's fraction(a) as the lists of factors it multiplies out; the denominator None where
    it has none and the numerator is a's own factors."""
    numerator, denominator = [], []
    for factor in sp.Mul.make_args(a):
        if factor.is_commutative and (factor.is_Pow or isinstance(factor, sp.exp)):
            base, exponent = factor.as_base_exp()
            if not exponent.is_Number:
                raise _NotCounted  # (x**-y: fraction asks its sign)
            if exponent.is_negative:
                denominator.append(base if exponent is sp.S.NegativeOne else sp.Pow(base, -exponent))
            else:
                numerator.append(factor)
        elif factor.is_Rational and not factor.is_Integer:
            if factor.p != 1:
                numerator.append(sp.Integer(factor.p))
            denominator.append(sp.Integer(factor.q))
        else:
            numerator.append(factor)
    return numerator, denominator if denominator else None


def _negative_coefficient(a) -> bool:
    if a.is_Mul:
        a = a.args[0]
    return a.is_Number and a.is_extended_negative
