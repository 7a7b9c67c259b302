"""The engine's one CSE (lagrangegen.algebra.cse): in windows, every sin and cos once."""

from __future__ import annotations

import random

from lagrangegen.algebra import CSE_WINDOW, E, cse, replaced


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
