"""Cheap, exact trigonometric normal forms, used instead of `simplify`.

`canonical` writes an expression as an expanded polynomial in sin and cos of simple arguments
(angle sums expanded, sin(x)**2 replaced by 1 - cos(x)**2). That form is unique for polynomials
in sin/cos of independent angles, so identities cancel exactly (the q1 of a 2R arm's D vanishes),
it costs one sin and one cos per angle in generated code, and it takes milliseconds.

`recombine_angle_sums` goes the other way for people: cos a cos b - sin a sin b -> cos(a + b),
and so on, term by term.
"""

from __future__ import annotations

import functools
import math
from collections import defaultdict

import sympy as sp
from sympy.printing.str import StrPrinter

from lagrangegen.algebra import E, USE_SYMENGINE, Symbols, as_double, powers, terms, to_engine
from lagrangegen.errors import TooLarge
from lagrangegen.operations import count_ops

# The most terms one expansion may produce (before cancellation). The largest example, the
# Panda's D, has entries of about 10,000; a hostile description (a long sum to the 64th power)
# would have billions, and would swap for hours instead of failing.
MAX_EXPANDED_TERMS = 50_000

_TRIG = (sp.sin, sp.cos)


# sin(k x) and cos(k x) are expanded into polynomials in sin x and cos x for |k| up to this. The
# polynomial of a larger k cancels catastrophically (sin 50x: coefficients near 1e14, an error
# of 13 against an amplitude of 0.1), so a larger multiple stays one angle of its own.
MAX_EXPANDED_MULTIPLE = 4
# The most terms the expansion of one sin or cos of a sum may have: sin of a sum of k terms has
# 2^(k-1). Counted before anything is expanded.
MAX_TRIG_EXPANSION = 4096


def expanded_trig(expr: sp.Expr, required: bool = True) -> sp.Expr:
    """sympy: tan as sin/cos, and sin and cos of sums and of small multiples expanded (the input
    of the normal form). Where one expansion would exceed MAX_TRIG_EXPANSION terms, TooLarge if
    the expansion is `required` (the normal form needs it), else that call is left as it is.
    Not `required` (the recursive formulation), a sum's sin and cos stay nested products,
    sin(a + b + c) = sin a cos(b + c) + cos a sin(b + c): one sin and cos per angle in the code,
    and k angles cost k steps, where multiplied out they are 2^(k-1) terms (a planar 10-link arm
    in relative angles: its C took 80 s, now 15 s)."""
    if expr.has(sp.tan):  # sin/cos (sympy's rewrite gives 2 sin^2(x)/sin(2x): 0/0 at x = 0)
        expr = expr.replace(sp.tan, lambda angle: sp.sin(angle) / sp.cos(angle))
    if any(not a.args[0].is_Atom for a in expr.atoms(*_TRIG)):
        expr = expr.replace(lambda e: isinstance(e, _TRIG) and not e.args[0].is_Atom,
                            lambda e: _expanded_call(e, required))
    return expr


def _expanded_call(call: sp.Expr, required: bool) -> sp.Expr:
    terms = sp.Add.make_args(call.args[0])
    size = 2 ** (len(terms) - 1)
    for term in terms:
        size *= abs(_multiple(term)) + 1
    if size > MAX_TRIG_EXPANSION:
        if required:
            raise TooLarge(f"{type(call).__name__} of a sum of {len(terms)} terms would expand to about {size:,} "
                           f"terms (the limit is {MAX_TRIG_EXPANSION:,}): too large for the expanded form that text, "
                           "LaTeX and check use; --format c and --format python derive it without expanding")
        return call
    sine, cosine = _sine_cosine(list(terms))
    nested = sine if isinstance(call, sp.sin) else cosine
    return sp.expand_mul(nested) if required else nested


def _multiple(term: sp.Expr) -> int:
    """k where the term is k x with 2 <= |k| <= MAX_EXPANDED_MULTIPLE (expanded as a multiple
    angle), else 0."""
    coefficient, rest = term.as_coeff_Mul()
    if coefficient.is_Integer and 2 <= abs(coefficient) <= MAX_EXPANDED_MULTIPLE and not rest.is_Number:
        return int(coefficient)
    return 0


def _sine_cosine(terms: list) -> tuple[sp.Expr, sp.Expr]:
    """(sin, cos) of the sum of the terms, as nested products (multiplied out by the caller)."""
    first = terms[0]
    if _multiple(first):
        sine, cosine = sp.expand_trig(sp.sin(first)), sp.expand_trig(sp.cos(first))
    else:
        sine, cosine = sp.sin(first), sp.cos(first)
    if len(terms) == 1:
        return sine, cosine
    other_sine, other_cosine = _sine_cosine(terms[1:])
    return sine * other_cosine + cosine * other_sine, cosine * other_cosine - sine * other_sine


def canonical(expr, doubles: bool = False):
    """The normal form of an engine expression, or of a sympy one (returned as sympy).
    `doubles`: sin and cos of numbers (a URDF's rpy angles, a DH twist of 1.14 rad) are taken as
    their doubles (`canonical_in_doubles`)."""
    if isinstance(expr, sp.Basic):
        expr = expanded_trig(sp.sympify(expr))
        if USE_SYMENGINE:
            return Symbols(expr.free_symbols).to_sympy(_canonical(to_engine(expr), doubles))
    return _canonical(expr, doubles)


def canonical_in_doubles(expr):
    """The normal form with sin and cos of numbers as their doubles: the expanded formulation of
    generated code, which prints them so (algebra.as_double). Kept as atoms, each is one more
    variable of the polynomial to expand (the UR5's expanded model: 1 s of its 3); text and
    LaTeX keep them as written."""
    return canonical(expr, doubles=True)


def _canonical(expr, doubles: bool = False):
    """Expanded polynomial in sin/cos of the arguments present, sin**2 replaced by 1 - cos**2.

    Works in either engine; the arguments' own sums must be expanded already (expanded_trig)."""
    require_expandable(expr)  # first: walks of a large nested expression (atoms, xreplace) are slow too
    atoms = expr.atoms(E.sin, E.cos)
    numbers = {}  # sin(c) -> its double, where it has one (not beyond a double, not complex)
    for a in (a for a in atoms if doubles and USE_SYMENGINE and not a.args[0].free_symbols):
        if (value := as_double(a)) is not a:
            numbers[a] = value
    if numbers:
        expr = expr.xreplace(numbers)
        atoms = {a for a in atoms if a not in numbers}
    if not atoms:
        return E.expand(expr)
    arguments = sorted({a.args[0] for a in atoms}, key=str)
    # Placeholder symbols for sin(x) and cos(x); '#' keeps them apart from any declared name.
    sines = {x: E.Symbol(f"sin#{i}") for i, x in enumerate(arguments)}
    cosines = {x: E.Symbol(f"cos#{i}") for i, x in enumerate(arguments)}
    forward = {E.sin(x): sines[x] for x in arguments}
    forward.update({E.cos(x): cosines[x] for x in arguments})
    polynomial = E.expand(expr.xreplace(forward))
    pythagoras = {sines[x]: cosines[x] for x in arguments}
    reduced = E.expand(E.Add(*[_reduce_term(t, pythagoras) for t in terms(polynomial)]))
    return reduced.xreplace({v: k for k, v in forward.items()})


def expanded_size(expr, sizes: dict | None = None) -> int:
    """An upper bound on the number of terms of E.expand(expr), without expanding: products
    multiply, sums add, (k terms)**e has at most C(e + k - 1, k - 1). Each shared subexpression
    is looked at once."""
    sizes = {} if sizes is None else sizes
    if expr in sizes:
        return sizes[expr]
    if isinstance(expr, E.Add):
        size = sum(expanded_size(a, sizes) for a in expr.args)
    elif isinstance(expr, E.Mul):
        size = 1
        for factor in expr.args:
            size *= expanded_size(factor, sizes)
    elif isinstance(expr, E.Pow) and expr.args[1].is_Integer and int(expr.args[1]) > 1:
        base = expanded_size(expr.args[0], sizes)
        size = math.comb(int(expr.args[1]) + base - 1, base - 1)
    else:
        size = 1
    sizes[expr] = size = min(size, 10 * MAX_EXPANDED_TERMS)  # (no need to count further)
    return size


def require_expandable(expr) -> None:
    size = expanded_size(expr)
    if size > MAX_EXPANDED_TERMS:
        raise TooLarge(f"the expanded equations would have more than {MAX_EXPANDED_TERMS:,} terms in one entry: "
                       "the system is too large for the expanded form that text, LaTeX "
                       "and check use; --format c and --format python derive it without expanding")


def _reduce_term(term, pythagoras):
    """sin**k -> sin**(k mod 2) * (1 - cos**2)**(k div 2) in one product of powers."""
    factors = powers(term)
    whole = lambda exponent: exponent.is_Number and exponent >= 2 and int(exponent) == exponent  # (sin(x)**x: no)
    if not any(base in pythagoras and whole(exponent) for base, exponent in factors):
        return term
    out = []
    for base, exponent in factors:
        cosine = pythagoras.get(base)
        if cosine is not None and whole(exponent):
            k = int(exponent)
            out.append(base ** (k % 2) * (1 - cosine**2) ** (k // 2))
        else:
            out.append(base**exponent)
    return E.Mul(*out)


def recombine_angle_sums(expr: sp.Expr, expanded: bool = False) -> sp.Expr:
    """Pairs of terms c*cos(a)cos(b)*M -/+ c*sin(a)sin(b)*M become c*cos(a +/- b)*M, likewise sin.
    (`expanded`: expr is expanded already.)"""
    terms = [_split(t) for t in sp.Add.make_args(expr if expanded else sp.expand(expr))]
    changed = True
    while changed:
        changed = False
        index = defaultdict(list)
        for i, (coefficient, trig) in enumerate(terms):
            index[(coefficient, trig)].append(i)
        used: set[int] = set()
        merged = []
        for i, (coefficient, trig) in enumerate(terms):
            if i in used:
                continue
            partner = _find_partner(i, coefficient, trig, index, used)
            if partner is None:
                continue
            j, factor, combined = partner
            used.update((i, j))
            merged.append((factor * coefficient, combined))
        if merged:
            changed = True
            terms = [t for i, t in enumerate(terms) if i not in used] + [
                _split(c * sp.Mul(*(f**e for f, e in trig))) for c, trig in merged
            ]
    return sp.Add(*(c * sp.Mul(*(f**e for f, e in trig)) for c, trig in terms))


def _split(term: sp.Expr) -> tuple[sp.Expr, frozenset]:
    """A product as (non-trig coefficient, frozenset of (sin/cos factor, exponent))."""
    coefficient, trig = sp.Integer(1), []
    for base, exponent in term.as_powers_dict().items():
        if isinstance(base, _TRIG):
            trig.append((base, exponent))
        else:
            coefficient *= base**exponent
    return coefficient, frozenset(trig)


def _find_partner(i, coefficient, trig, index, used):
    singles = sorted((f for f, e in trig if e == 1), key=sp.default_sort_key)
    for m, first in enumerate(singles):
        for second in singles[m + 1:]:
            rest = trig - {(first, 1), (second, 1)}
            for other_first, other_second, sign, result, factor in _identities(first, second):
                partner_trig = _times(_times(rest, other_first), other_second)
                for j in index.get((sign * coefficient, partner_trig), ()):
                    if j != i and j not in used:
                        return j, factor, _times(rest, result)
    return None


def _times(trig: frozenset, factor: sp.Expr) -> frozenset:
    """The product of a trig monomial (frozenset of (factor, exponent)) with one more factor."""
    powers = dict(trig)
    powers[factor] = powers.get(factor, 0) + 1
    return frozenset(powers.items())


def _identities(f1, f2):
    """For the product f1*f2 with coefficient k: the partner's factors and coefficient sign, and the
    combined factor with its sign: k f1 f2 + sign k p1 p2 = factor k combined."""
    a, b = f1.args[0], f2.args[0]
    if isinstance(f1, sp.cos) and isinstance(f2, sp.cos):  # cos a cos b -/+ sin a sin b
        yield sp.sin(a), sp.sin(b), -1, sp.cos(a + b), 1
        yield sp.sin(a), sp.sin(b), 1, sp.cos(a - b), 1
    elif isinstance(f1, sp.sin) and isinstance(f2, sp.sin):  # sin a sin b -/+ cos a cos b
        yield sp.cos(a), sp.cos(b), -1, sp.cos(a + b), -1
        yield sp.cos(a), sp.cos(b), 1, sp.cos(a - b), 1
    else:  # one sin, one cos: sin s cos c +/- cos s sin c
        s, c = (a, b) if isinstance(f1, sp.sin) else (b, a)
        yield sp.cos(s), sp.sin(c), 1, sp.sin(s + c), 1
        yield sp.cos(s), sp.sin(c), -1, sp.sin(s - c), 1


def shorter_pythagoras(expr: sp.Expr) -> sp.Expr:
    """cos(x)**2 written as 1 - sin(x)**2 where that is shorter (m l^2 sin^2 q, not m l^2 - m l^2 cos^2 q)."""
    for cosine in sorted(expr.atoms(sp.cos), key=sp.default_sort_key):
        if not expr.has(cosine**2):
            continue
        sine = sp.sin(cosine.args[0])
        alternative = squares_rewritten(expr, {cosine: 1 - sine**2})
        expr = most_readable((expr, alternative))
    return expr


def squares_rewritten(expr: sp.Expr, squares: dict) -> sp.Expr:
    """expr.subs({f**2: value}) expanded, for an expanded sum and {f: value of f**2}: each even
    power f**(2k) as value**k, term by term (odd powers stay, as subs leaves them). subs and
    expand of the whole were most of a text's time."""
    out = []
    for term in sp.Add.make_args(expr):
        factors, changed = [], False
        for factor in sp.Mul.make_args(term):
            base, exponent = factor.as_base_exp()
            if base in squares and exponent.is_Integer and exponent > 0 and exponent % 2 == 0:
                factors.append(squares[base] ** (exponent // 2))
                changed = True
            else:
                factors.append(factor)
        out.append(sp.expand(sp.Mul(*factors)) if changed else term)
    return sp.Add(*out)


def products_rewritten(expr: sp.Expr, first: sp.Expr, second: sp.Expr, value: sp.Expr) -> sp.Expr:
    """expr.subs(first * second, value) for an expanded sum: first**a second**b as
    value**min(a, b) times the rest, term by term."""
    out = []
    for term in sp.Add.make_args(expr):
        powers = term.as_powers_dict()
        a, b = sp.S(powers.get(first, 0)), sp.S(powers.get(second, 0))
        if a.is_Integer and b.is_Integer and a > 0 and b > 0:
            k = min(a, b)
            term = term / (first**k * second**k) * value**k
        out.append(term)
    return sp.Add(*out)


def most_readable(candidates) -> sp.Expr:
    """The candidate that reads best: fewest operations (an overall sign is free), then, among
    those tied only (printing is slow), fewer sums that open with a minus, fewer minus signs, the
    shorter text."""
    candidates = list(dict.fromkeys(candidates))  # a rewriting that found nothing gives the same sum
    counts = [_operations(c) for c in candidates]
    fewest = [c for c, n in zip(candidates, counts) if n == min(counts)]
    return fewest[0] if len(fewest) == 1 else min(fewest, key=_text_cost)


# Both costs are asked again of the sum kept by each rewriting of a loop (shorter_pythagoras, the
# double angles), and printing or counting a sum of 60 terms takes milliseconds.
@functools.lru_cache(maxsize=4096)
def _text_cost(expr: sp.Expr) -> tuple[int, int, int]:
    text = _PRINTER.doprint(expr)
    return text.count("(-"), text.count("-"), len(text)


class _RememberingPrinter(StrPrinter):
    """str(expr), each subexpression's text remembered: the candidates of one entry share most
    of their terms (printing them was a quarter of the PUMA's regrouping). A subexpression prints
    alike wherever it stands, but for a decimal at the top (full precision: printed anew)."""

    MAX_REMEMBERED = 50_000

    def __init__(self):
        super().__init__()
        self._texts: dict = {}

    def _print(self, expr, **kwargs) -> str:
        if self._print_level == 0 or kwargs:
            return super()._print(expr, **kwargs)
        text = self._texts.get(expr)
        if text is None:
            if len(self._texts) > self.MAX_REMEMBERED:
                self._texts.clear()
            text = self._texts[expr] = super()._print(expr)
        return text


_PRINTER = _RememberingPrinter()


@functools.lru_cache(maxsize=4096)
def _operations(expr: sp.Expr) -> int:
    return count_ops(-expr if expr.could_extract_minus_sign() else expr)
