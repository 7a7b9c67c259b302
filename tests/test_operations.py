"""operations.count_ops gives sympy's count_ops, on random expressions of every kind the readable
forms build: sums and products as sympy makes them and as `_keep_coeff` keeps them (2 (a + b),
-(a - b)/2), negations, quotients, powers, floats, functions, and kinds it leaves to sympy."""

from __future__ import annotations

import sympy as sp
from hypothesis import given, settings, strategies as st
from sympy.core.mul import _keep_coeff

from conftest import LONG
from lagrangegen.algebra import to_engine
from lagrangegen.emit.readable import readable
from lagrangegen.operations import count_ops

x, y, m = sp.symbols("x y m", real=True)
z = sp.Symbol("z")
_NUMBERS = [sp.Integer(2), sp.Integer(-1), sp.Integer(-3), sp.Rational(1, 2), sp.Rational(-3, 4), sp.Float(0.37),
            sp.Float(-2.5), sp.pi, sp.E, sp.I, sp.Integer(0)]
_COEFFICIENTS = [sp.Integer(2), sp.Integer(-2), sp.Integer(-1), sp.Rational(1, 2), sp.Rational(-3, 2), sp.Float(1.5)]
_EXPONENTS = [2, 3, -1, -2, sp.Rational(1, 2), sp.Rational(-1, 2), sp.Float(0.5), y]
_FUNCTIONS = [sp.sin, sp.cos, sp.exp, sp.Abs, sp.tanh, sp.sign]


def _made(function, *args):
    """function(*args), or a symbol where sympy refuses them (Min of I)."""
    try:
        return function(*args)
    except (ValueError, TypeError):
        return z


def _combined(children):
    two = st.tuples(children, children)
    return st.one_of(
        two.map(lambda ab: ab[0] + ab[1]), two.map(lambda ab: ab[0] * ab[1]), two.map(lambda ab: ab[0] - ab[1]),
        two.filter(lambda ab: ab[1] != 0).map(lambda ab: ab[0] / ab[1]),
        st.tuples(children, st.sampled_from(_EXPONENTS)).filter(lambda ae: ae[0] != 0).map(lambda ae: ae[0] ** ae[1]),
        st.tuples(st.sampled_from(_COEFFICIENTS), two).map(lambda c: _keep_coeff(c[0], c[1][0] + c[1][1], sign=True)),
        children.map(lambda a: -a),
        st.tuples(st.sampled_from(_FUNCTIONS), children).map(lambda f: f[0](f[1])),
        two.map(lambda ab: _made(sp.atan2, *ab)), two.map(lambda ab: _made(sp.Min, *ab)),
        two.map(lambda ab: sp.Piecewise((ab[0], x > 0), (ab[1], True))),
        st.lists(children, min_size=3, max_size=6).map(lambda terms: sp.Add(*terms)),
        st.lists(children, min_size=3, max_size=5).map(lambda factors: sp.Mul(*factors)))


_EXPRESSIONS = st.recursive(st.sampled_from([x, y, m, z, *_NUMBERS]), _combined, max_leaves=24)


@settings(max_examples=3000 if LONG else 300, deadline=None)
@given(_EXPRESSIONS)
def test_the_count_is_sympys(expr):
    assert count_ops(expr) == sp.count_ops(expr)


def test_the_readable_forms_of_an_arm_are_counted_as_sympy_counts_them():
    """The candidates readable() weighs (sums of products of masses, lengths, sin and cos, drawn
    out and regrouped), and the forms it returns."""
    q1, q2, l1, l2, m1, m2 = sp.symbols("q1 q2 l1 l2 m1 m2", real=True)
    entries = [m1 * l1**2 / 3 + m2 * (l1**2 + l2**2 / 4 + l1 * l2 * sp.cos(q2)),
               -m2 * l1 * l2 * sp.sin(q2) * sp.Rational(1, 2) + sp.Float(0.37) * sp.cos(q1 + q2) ** 2,
               (m1 + m2) * sp.sin(q1) * sp.cos(q1) - 2 * m2 * sp.sin(q1) ** 2 / 5]
    for entry in entries:
        expanded = sp.expand(entry)
        # (-(a + b), kept so: sympy counts its minus, not its additions)
        negated = _keep_coeff(sp.Integer(-1), -expanded, sign=True)
        for form in (entry, expanded, negated, readable(entry, (m1, m2)), -readable(-entry, (m1, m2))):
            assert count_ops(form) == sp.count_ops(form)


def test_an_engine_expression_is_counted_as_sympy_counts_it():
    """(the named quantities' values are the engine's: count_ops converts them first)"""
    entry = sp.Float(0.37) * x * sp.sin(y) ** 2 - m / 2 + 2 * (x - y)
    assert count_ops(to_engine(entry)) == sp.count_ops(to_engine(entry)) == sp.count_ops(entry)
