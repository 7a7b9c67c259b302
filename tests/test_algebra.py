"""The engine's one CSE (lagrangegen.algebra.cse): in windows, every sin and cos once; for
generated code, every constant its double, folded into the products around it."""

from __future__ import annotations

import math
import random

from lagrangegen.algebra import CSE_WINDOW, USE_SYMENGINE, E, cse, replaced


def _expressions(count: int):
    """Sums of products of the sin and cos of five angles and of symbols, one named like the
    engine's own temporaries (x0), sharing products between expressions far apart."""
    rng = random.Random(4)
    q = E.symbols("q1:6")
    a = E.symbols("a0:40")
    x0 = E.Symbol("x0")
    out = []
    for k in range(count):
        i, j = rng.randrange(5), rng.randrange(5)
        out.append(E.sin(q[i]) * E.cos(q[j]) * a[k % 40] + E.cos(q[i] + q[j]) * x0 * a[(7 * k) % 40]
                   + rng.randint(1, 9) * a[(3 * k) % 40] * a[(k + 1) % 40])
    return out


def test_a_cse_in_windows_computes_every_sin_and_cos_once_and_keeps_every_value():
    expressions = _expressions(2 * CSE_WINDOW + 7)  # three windows
    kept, reduced = cse(expressions)
    calls = [value for _, value in kept if type(value).__name__ in ("sin", "cos")]
    assert len(calls) == len(set(calls))
    distinct = {c for e in expressions for c in e.atoms(E.Function)}
    assert sorted(map(str, calls)) == sorted(map(str, distinct))
    for _, value in kept:  # no temporary calls sin or cos but the calls' own
        if type(value).__name__ not in ("sin", "cos"):
            assert not value.atoms(E.Function)
    full: dict = {}
    for symbol, value in kept:
        full[symbol] = replaced(value, full)
    for original, shared in zip(expressions, reduced):
        assert not shared.atoms(E.Function)
        assert E.expand(replaced(shared, full) - original) == 0


def test_for_code_a_constant_becomes_its_double_and_a_tape_entry_that_is_one_passes_it_on():
    """sin(1.14), sqrt(2), atan2(1, 2) and pi become doubles the products fold (0.3 sin(1.14) is
    one number); a tape entry whose value is then a number is that number where it is read; a
    constant that is not real (sqrt(-2)) stays, for the printer to refuse. Without `numbers`
    (text, LaTeX, the derivation's own CSE) every function call stays as written."""
    if not USE_SYMENGINE:
        return
    q = E.Symbol("q")
    first, second = E.Symbol("tape#0"), E.Symbol("tape#1")
    values = [E.Rational(3, 10) * E.sin(E.Rational(57, 50)),
              first * q + E.sqrt(2) * E.atan2(1, 2) + E.pi * q**2,
              E.sqrt(-2) * q * second + first * E.cos(q)]
    kept, reduced = cse(values, numbers=[first, second])
    assert reduced[0].is_Number and math.isclose(float(reduced[0]), 0.3 * math.sin(1.14), rel_tol=1e-15)
    full: dict = {}
    for symbol, value in kept:
        full[symbol] = replaced(value, full)
    second_value = replaced(reduced[1], full)
    assert not second_value.atoms(E.Function) and second_value.free_symbols == {q}
    expected = 0.3 * math.sin(1.14) * 0.7 + math.sqrt(2) * math.atan2(1, 2) + math.pi * 0.49
    assert math.isclose(float(second_value.subs({q: 0.7})), expected, rel_tol=1e-15)
    third = replaced(reduced[2], full)
    assert "I" in str(third) and first not in third.free_symbols, third  # I left; tape#0 read as its number
    kept, reduced = cse(values)
    assert "sin(57/50)" in str(reduced[0]) + str(kept) and "atan2(1, 2)" in str(reduced[1]) + str(kept)


def test_results_come_back_to_sympy_as_the_engines_conversion_gives_them_with_our_symbols():
    """Symbols.to_sympy builds sympy node by node (one construction, each shared subtree once):
    on random expressions of sums, products, powers, fractions, decimals, the functions the
    description allows and one it converts by the engine's own path (a Heaviside step), it gives
    exactly what the engine's conversion followed by a substitution of our symbols gives, with
    the model's real symbols and the renamed ones in place."""
    import sympy

    from lagrangegen.algebra import USE_SYMENGINE, Symbols

    if not USE_SYMENGINE:
        return
    real = [sympy.Symbol(name, real=True) for name in ("q1", "q2", "m", "l")]
    shown = {"tape#3": sympy.Symbol("w3_x", real=True)}
    symbols = Symbols(real).with_names(shown)
    plain = [E.Symbol(s.name) for s in real] + [E.Symbol("tape#3"), E.Symbol("other")]
    draw = random.Random(7)

    def random_expression(depth: int):
        if depth == 0 or draw.random() < 0.2:
            return draw.choice(plain + [E.Integer(draw.randint(-3, 3)), E.Rational(draw.randint(1, 5), 7),
                                        E.Float(draw.uniform(-2, 2))])
        kind = draw.randrange(6)
        a, b = random_expression(depth - 1), random_expression(depth - 1)
        if kind == 0:
            return a + b + random_expression(depth - 1)
        if kind == 1:
            return a * b
        if kind == 2:
            return a ** draw.choice([2, -1, E.Rational(1, 2)])
        if kind == 3:
            return draw.choice([E.sin, E.cos, E.tanh, E.exp, E.Abs])(a)
        if kind == 4:
            return E.atan2(a, b)
        return E.Function("Heaviside")(a) if hasattr(E, "Function") else a - b

    names = {**{s.name: s for s in real}, **shown}
    identical = 0
    for _ in range(300):
        expr = random_expression(4)
        converted = sympy.sympify(expr._sympy_())
        expected = converted.xreplace({s: names[s.name] for s in converted.free_symbols if s.name in names})
        got = symbols.to_sympy(expr)
        assert {s.name: s.is_real for s in got.free_symbols} == {s.name: s.is_real for s in expected.free_symbols}
        identical += got == expected
        if got != expected:  # sympy evaluates some nodes built on real symbols another way: equal values
            point = {s: draw.uniform(0.2, 1.5) for s in got.free_symbols}
            a, b = complex(got.evalf(subs=point)), complex(expected.evalf(subs=point))
            assert abs(a - b) <= 1e-9 * (1 + abs(b)), expr
    assert identical >= 290


def test_expressions_go_to_the_engine_node_by_node_each_shared_subtree_once(monkeypatch):
    """Definitions that each use the one before twice (d_k = sin(d_{k-1}) + d_{k-1} q1) nest into
    a tree of 2^k nodes over a DAG of about 4 k: to_engine converts each distinct node once (the
    engine's own conversion walked the tree: 31 s of the text's 45 s at 9 levels), and gives what
    the engine's conversion gives."""
    import sympy
    import symengine

    from lagrangegen import algebra

    if not algebra.USE_SYMENGINE:
        return
    q1 = sympy.Symbol("q1", real=True)

    def nested(levels, sin, x):
        d = x
        for _ in range(levels):
            d = sin(d) + d * x
        return d

    assert algebra.to_engine(nested(6, sympy.sin, q1)) == symengine.sympify(nested(6, sympy.sin, q1))
    assert algebra.to_engine(nested(6, sympy.sin, q1)) == nested(6, symengine.sin, symengine.Symbol("q1"))
    converted = []
    engine_sympify = symengine.sympify
    monkeypatch.setattr(symengine, "sympify", lambda e: converted.append(e) or engine_sympify(e))
    algebra.to_engine(nested(16, sympy.sin, q1))  # (a tree of 2^16 nodes; each level doubles the engine's own time)
    assert converted and all(not e.args for e in converted)  # only the leaves, each once
    assert len(converted) == len(set(converted))
