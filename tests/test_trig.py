"""The trigonometric normal form: equal to its input everywhere, and zero for identities."""

from __future__ import annotations

import random

import pytest
import sympy as sp

from lagrangegen.trig import canonical, recombine_angle_sums

a, b, c, k, n = sp.symbols("a b c k n", real=True)

IDENTITIES = [
    sp.sin(a)**2 + sp.cos(a)**2 - 1,
    sp.sin(a + b) - sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b),
    sp.cos(2 * a) - 1 + 2 * sp.sin(a)**2,
    (k * sp.cos(a) + sp.cos(a + b))**2 + (k * sp.sin(a) + sp.sin(a + b))**2 - k**2 - 1 - 2 * k * sp.cos(b),
    sp.sin(a / n)**4 - sp.cos(a / n)**4 + sp.cos(2 * a / n),
    sp.tan(a) * sp.cos(a) - sp.sin(a),
]

EXPRESSIONS = [
    k * sp.sin(a + b + c) * sp.cos(a - b) ** 2,
    sp.sin(a)**5 * sp.cos(b)**3 + k,
    (sp.cos(a + b) + k * sp.sin(a))**3 / n,
    sp.sin(a / n) * sp.cos(a),
]


@pytest.mark.parametrize("identity", IDENTITIES, ids=str)
def test_identities_reduce_to_zero(identity):
    assert canonical(identity) == 0


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=str)
def test_normal_form_and_recombination_keep_values(expr):
    rng = random.Random(1)
    forms = [canonical(expr), recombine_angle_sums(canonical(expr))]
    for _ in range(5):
        point = {s: rng.uniform(-3, 3) for s in (a, b, c, k)} | {n: rng.uniform(1, 3)}
        exact = complex(expr.evalf(subs=point))
        for form in forms:
            assert abs(complex(form.evalf(subs=point)) - exact) < 1e-9 * max(1, abs(exact))


def test_normal_form_has_sin_to_the_first_power_only():
    form = canonical(sp.sin(a)**4 * sp.cos(b)**2 + sp.sin(a + b)**3)
    assert not any(p.base.func is sp.sin and p.exp >= 2 for p in form.atoms(sp.Pow))


def test_recombination_finds_angle_sums_of_three():
    expanded = canonical(k * sp.cos(a + b + c) + sp.sin(a - b))
    assert recombine_angle_sums(expanded) == k * sp.cos(a + b + c) + sp.sin(a - b)


def test_random_trig_polynomials_keep_their_values():
    rng = random.Random(7)
    factors = [sp.sin(a), sp.cos(a), sp.sin(b), sp.cos(b), sp.sin(a + b), sp.cos(a - c), sp.sin(c), k]
    for _ in range(80):
        expr = sum(rng.choice([-3, -1, 1, 2]) * sp.Mul(*rng.choices(factors, k=rng.randint(1, 4)))
                   for _ in range(rng.randint(1, 5)))
        normal = canonical(expr)
        shown = recombine_angle_sums(normal)
        point = {s: rng.uniform(-3, 3) for s in (a, b, c, k)}
        exact = float(expr.subs(point))
        assert abs(float(normal.subs(point)) - exact) < 1e-9 * max(1, abs(exact)), expr
        assert abs(float(shown.subs(point)) - exact) < 1e-9 * max(1, abs(exact)), expr


def test_expanded_size_bounds_the_expansion():
    from lagrangegen.algebra import E, terms
    from lagrangegen.trig import MAX_EXPANDED_TERMS, expanded_size
    a, b, c, d = (E.Symbol(n) for n in "abcd")
    exact = [(a + b) * (c + d), (a + b + c) ** 3, (a + b) * (a + c) + d, (a + 1) ** 2 * (b + c)]
    for expr in exact:
        assert expanded_size(expr) >= len(terms(E.expand(expr)))
    assert expanded_size((a + b) * (c + d)) == 4
    assert expanded_size((a + b + c) ** 3) == 10  # C(5, 2): the monomials of degree 3 in 3 symbols
    assert expanded_size((a + b + c + d + 1) ** 64) > MAX_EXPANDED_TERMS  # C(68, 4), refused long before expanding


def test_long_entries_still_recombine_angle_sums():
    """An entry of more terms than are regrouped (readable.MAX_TERMS) has its angle sums
    recombined still, as a chain with parallel axes needs (the UR5's sin(q2 + q3 + q4)), and
    stays equal to itself."""
    from lagrangegen.emit.readable import MAX_TERMS, readable

    a, b = sp.symbols("a b", real=True)
    masses = sp.symbols(f"m1:{MAX_TERMS + 10}", positive=True)
    expr = sum((m * (sp.cos(a) * sp.cos(b) - sp.sin(a) * sp.sin(b)) for m in masses), sp.Integer(0))
    expr = sp.expand(expr)
    assert len(expr.args) > MAX_TERMS
    shown = readable(expr)
    assert shown.has(sp.cos(a + b)) and not shown.has(sp.sin(a) * sp.sin(b))
    assert sp.expand(sp.expand_trig(shown) - expr) == 0


def test_sums_in_sin_and_cos_stay_nested_where_no_normal_form_needs_them():
    """The recursive formulation's sin(q1 + ... + q12): nested products, one step per angle, of
    the same value; multiplied out (the normal form's input) it is 2^11 terms."""
    from lagrangegen.trig import expanded_trig
    angles = sp.symbols("q1:13", real=True)
    call = sp.sin(sum(angles))
    nested, expanded = expanded_trig(call, required=False), expanded_trig(call)
    assert not any(isinstance(f, sp.sin) and not f.args[0].is_Atom for f in nested.atoms(sp.sin))
    assert len(sp.Add.make_args(expanded)) == 2 ** 11
    # as a DAG (sympy shares the nested subexpressions) it has a few nodes per angle
    assert len(set(sp.preorder_traversal(nested))) < 12 * 20
    point = {x: random.uniform(-3, 3) for x in angles}
    assert abs(float(nested.subs(point)) - float(call.subs(point))) < 1e-9


def _random_sums(count: int, seed: int):
    """Expanded sums of products of symbols, sin and cos powers and numbers (fractions, decimals)."""
    x = sp.Symbol("x", real=True)
    atoms = [a, b, c, sp.sin(x), sp.cos(x), sp.sin(2 * x - 2 * a)]
    numbers = [sp.Integer(1), sp.Integer(-1), sp.Integer(2), sp.Rational(1, 2), sp.Rational(-3, 4), sp.Float(0.37),
               sp.Float(-0.37)]
    rng = random.Random(seed)
    for _ in range(count):
        terms = []
        for _ in range(rng.randint(1, 5)):
            term = rng.choice(numbers)
            for _ in range(rng.randint(0, 4)):
                term *= rng.choice(atoms) ** rng.randint(1, 3)
            terms.append(term)
        yield x, sp.expand(sp.Add(*terms))


def test_term_by_term_rewrites_are_subs_and_expand():
    """squares_rewritten and products_rewritten (readable's double angles and Pythagoras, term by
    term) give what sympy's subs of the whole and expand give."""
    from lagrangegen.trig import products_rewritten, squares_rewritten
    for x, e in _random_sums(300, seed=1):
        s, co = sp.sin(x), sp.cos(x)
        assert products_rewritten(e, s, co, sp.sin(2 * x) / 2) == sp.expand(e.subs(s * co, sp.sin(2 * x) / 2)), e
        assert squares_rewritten(e, {co: 1 - s**2}) == sp.expand(e.subs(co**2, 1 - s**2)), e
        halves = {co: (1 + sp.cos(2 * x)) / 2, s: (1 - sp.cos(2 * x)) / 2}
        assert squares_rewritten(e, halves) == sp.expand(e.subs({co**2: halves[co], s**2: halves[s]})), e


def test_readable_expands_in_the_engine_as_sympy_expands():
    """readable's expansion by the engine: sympy's expand exactly where there are no decimals,
    to the rounding of the decimals' sums where there are; sympy's own where the engine would
    read the expression otherwise (two symbols of one name, exp, a square root)."""
    from lagrangegen.algebra import to_engine
    from lagrangegen.emit.readable import _expanded
    sums = [e for _, e in _random_sums(120, seed=2)]
    x = sp.Symbol("x", real=True)
    for first, second in zip(sums[::2], sums[1::2]):
        product = first * (second + a) ** 2 - 2 * (first - c) * sp.cos(x) ** 2
        ours, sympys = _expanded(product, to_engine(product)), sp.expand(product)
        if not product.atoms(sp.Float):
            assert ours == sympys, product
        else:
            difference = sp.expand(ours - sympys)
            assert all(abs(k) < 1e-12 for k in difference.as_coefficients_dict().values()), product
    other_a = sp.Symbol("a")  # (not real: another symbol to sympy, the same name to the engine)
    for product in ((a + other_a) ** 2, (a + 1) * sp.exp(a + b), (a + b) * sp.sqrt(c + 1)):
        assert _expanded(product, to_engine(product)) == sp.expand(product), product


def test_the_text_cost_printer_prints_as_str_does():
    """most_readable's printer remembers each subexpression's text: it must print what str()
    prints, whatever it printed before (the terms alone, a decimal at the top, in full)."""
    from lagrangegen.trig import _PRINTER
    sums = [e for _, e in _random_sums(200, seed=3)]
    for e in sums:
        for part in (*sp.Add.make_args(e), e, -e, 2 * e + sp.Float(0.37), sp.Float(0.37) * e):
            assert _PRINTER.doprint(part) == str(part), part
    for number in (sp.Float(0.37), sp.Float(-2.5), sp.Float(0.37, 30)):
        assert _PRINTER.doprint(number) == str(number) and _PRINTER.doprint(number * a) == str(number * a)


def test_the_form_for_code_takes_sin_and_cos_of_numbers_as_their_doubles():
    """canonical_in_doubles (the expanded formulation of generated code): sin(1.5708) and
    cos(1.14) become numbers, the value stays; plain canonical (text, LaTeX) keeps them."""
    from lagrangegen.algebra import USE_SYMENGINE, to_engine
    from lagrangegen.trig import canonical_in_doubles
    if not USE_SYMENGINE:
        return
    twist, turn = sp.Rational(57, 50), sp.Rational(15708, 10000)
    expr = to_engine((sp.cos(twist) * sp.sin(a) + sp.sin(turn) * sp.cos(a + b))**2 + k * sp.cos(turn) * sp.sin(b))
    exact, doubled = canonical(expr), canonical_in_doubles(expr)
    constant = lambda e: {f for f in e.atoms(type(to_engine(sp.sin(a))), type(to_engine(sp.cos(a))))
                          if not f.args[0].free_symbols}
    assert constant(exact) and not constant(doubled)
    rng = random.Random(3)
    for _ in range(5):
        point = {to_engine(s): rng.uniform(-3, 3) for s in (a, b, k)}
        assert abs(float(exact.subs(point)) - float(doubled.subs(point))) < 1e-12
