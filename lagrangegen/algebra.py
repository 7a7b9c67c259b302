"""The algebra engine for the heavy work (kinematics, D, C, G): SymEngine when it is installed,
else sympy. Both give the same equations; SymEngine is about a hundred times faster at the
expansions and derivatives that dominate a derivation.

Expressions are parsed into sympy (our parser builds sympy objects), moved into the engine with
`to_engine`, and the results come back with `to_sympy`, which restores our real-valued symbols.
Set LAGRANGEGEN_ENGINE=sympy to force pure sympy.
"""

from __future__ import annotations

import math
import os
import re

import sympy

try:
    import symengine
except ImportError:  # an optional dependency
    symengine = None

USE_SYMENGINE = symengine is not None and os.environ.get("LAGRANGEGEN_ENGINE", "symengine") != "sympy"
E = symengine if USE_SYMENGINE else sympy  # Symbol, Matrix, sin, cos, expand, zeros, eye, ...
ENGINE_NAME = "symengine" if USE_SYMENGINE else "sympy"
ENGINE_VERSION = (symengine if USE_SYMENGINE else sympy).__version__

# The nodes that cross between sympy and the engine node by node, by the name of their class (the
# same in both); any other kind: the engine's own conversion, of that subtree.
_CROSSING = ("Add", "Mul", "Pow", "sin", "cos", "tan", "exp", "log", "Abs", "sign", "atan2", "tanh", "sinh", "cosh",
             "asin", "acos", "atan")
SYMPY_HEADS = {name: getattr(sympy, name) for name in _CROSSING}
ENGINE_HEADS = {name: getattr(symengine, name) for name in _CROSSING} if USE_SYMENGINE else {}


def to_engine(expr):
    """A sympy expression in the engine, built node by node, each shared subtree once: definitions
    that each use the one before twice nest into a tree of 2^k nodes over a DAG of k, which the
    engine's own conversion walks whole (12 levels: minutes, gigabytes)."""
    if not USE_SYMENGINE:
        return sympy.sympify(expr)
    if not isinstance(expr, sympy.Basic) or not expr.args:
        return symengine.sympify(expr)
    try:
        return _node_by_node(expr, ENGINE_HEADS, symengine.sympify, symengine.sympify, {})
    except RecursionError:  # (nested deeper than Python's stack: the engine's conversion)
        return symengine.sympify(expr)


def _node_by_node(expr, heads: dict, leaf, whole, done: dict):
    """The expression rebuilt in the other algebra, each shared subtree once (`done`): its nodes
    by `heads` (by class name), its atoms by `leaf`, a subtree of any other kind by `whole`."""
    found = done.get(expr)
    if found is not None:
        return found
    if not expr.args:
        out = leaf(expr)
    else:
        head = heads.get(type(expr).__name__)
        out = head(*[_node_by_node(a, heads, leaf, whole, done) for a in expr.args]) if head else whole(expr)
    done[expr] = out
    return out


def matrix_to_engine(matrix) -> "E.Matrix":
    return E.Matrix([[to_engine(e) for e in row] for row in sympy.Matrix(matrix).tolist()])


class Symbols:
    """Converts engine results back to sympy with the model's own (real) symbols, and the
    symbols `renamed` ({name: sympy symbol}) put in place of those they name."""

    def __init__(self, symbols, renamed: dict | None = None):
        self.by_name = {s.name: s for s in symbols}
        self.renamed = dict(renamed or {})
        self._symbols = {**self.by_name, **self.renamed}

    def with_names(self, renamed: dict) -> "Symbols":
        """The same conversion, with these symbols put in place of those they name too."""
        return Symbols(self.by_name.values(), renamed)

    def to_sympy(self, expr) -> sympy.Expr:
        if not USE_SYMENGINE:
            return expr.xreplace({s: self.renamed[s.name] for s in expr.free_symbols if s.name in self.renamed}) \
                if self.renamed else expr
        try:
            return _node_by_node(expr, SYMPY_HEADS, self._atom, self._whole, {})
        except RecursionError:  # (deeper than Python's stack: the engine's own conversion)
            return self._whole(expr)

    def _atom(self, atom) -> sympy.Expr:
        if atom.is_Symbol:
            found = self._symbols.get(atom.name)
            return found if found is not None else sympy.Symbol(atom.name)
        return sympy.sympify(atom._sympy_())

    def _whole(self, expr) -> sympy.Expr:
        """The engine's own conversion, then our symbols put in."""
        converted = sympy.sympify(expr._sympy_() if hasattr(expr, "_sympy_") else expr)
        return converted.xreplace({s: self._symbols[s.name] for s in converted.free_symbols if s.name in self._symbols})

    def matrix_to_sympy(self, matrix, rows: int, columns: int) -> sympy.ImmutableMatrix:
        return sympy.ImmutableMatrix(rows, columns, lambda i, j: self.to_sympy(matrix[int(i), int(j)]))


def terms(expr):
    """The terms of a sum (the expression itself if it is not one)."""
    return expr.args if isinstance(expr, E.Add) else (expr,)


def powers(term) -> list[tuple]:
    """A product as [(base, exponent)]."""
    factors = term.args if isinstance(term, E.Mul) else (term,)
    return [tuple(f.args) if isinstance(f, E.Pow) else (f, E.Integer(1)) for f in factors]



# What an expression holds where it is undefined: 0**x differentiated (log 0), 1/0 in a derivative.
UNDEFINED_KINDS = ("ComplexInfinity", "NaN", "Infinity", "NegativeInfinity")


def undefined_error(kind: str):
    from lagrangegen.errors import Undefined
    return Undefined(f"the derived equations are undefined ({kind}): a derivative of the description meets "
                     "log(0) or a division by zero (0**x, x**0.5 at 0, ...); rewrite that term")


def rebuilt(expressions, substitutions=None, leaf=None, call=None, numbers=None) -> list:
    """The expressions rebuilt node by node, each shared subexpression once, so that every sum
    and product is flattened. SymEngine's differentiation can leave a sum as a term of another
    sum, and its CSE then drops terms (SymEngine 0.15: found by tests/test_fuzz_systems.py).
    `substitutions` ({subexpression: replacement}) are made in the same walk: one walk for all
    the expressions keeps a subtree they share one object (an xreplace per expression would copy
    it for each, and comparing equal copies walks them whole: exponential in nested rotations).
    `leaf(atom)`, if given, replaces each atom not substituted, and `call(f)` each sin and cos
    call f as rebuilt (in the same walk). With `numbers` (the symbols the first expressions are
    the values of: a tape's, in order; or none), what holds no symbol (sin(1.14), sqrt(2), pi)
    becomes its double (`as_double`), which the products around it then fold, and a symbol
    whose value so became a number becomes that number in the expressions after it."""
    if not USE_SYMENGINE:
        return [e.xreplace(substitutions) for e in expressions] if substitutions else list(expressions)
    done: dict = dict(substitutions or {})
    evaluated = numbers is not None
    for k, root in enumerate(expressions):
        stack = [(root, None)]  # (node, its arguments once they are pushed)
        while stack:
            node, args = stack[-1]
            if args is None:  # (node.args makes new objects: taken once per node)
                if node in done:
                    stack.pop()
                    continue
                kind = type(node).__name__
                if kind in UNDEFINED_KINDS:
                    raise undefined_error(kind)
                if kind == "Derivative":  # the engine could not differentiate it
                    from lagrangegen.errors import SpecError
                    raise SpecError(None, f"the derived equations hold a derivative the engine cannot take ({node}): a "
                                          "term of the description is not differentiable in a coordinate (sign or abs "
                                          "of it, also through atan2(x, x) and alike); rewrite that term")
                args = node.args
                stack[-1] = (node, args)
                pending = [(a, None) for a in args if a not in done]
                if pending:
                    stack.extend(pending)
                    continue
            stack.pop()
            if not args:
                value = leaf(node) if leaf is not None else node
                constant = evaluated and not value.is_Number and not value.is_Symbol and not value.free_symbols
                done[node] = as_double(value) if constant else value
                continue
            value = node.func(*[done[a] for a in args])
            if evaluated and not value.is_Number and all(a.is_Number for a in value.args):
                value = as_double(value)
            if call is not None and type(value).__name__ in ("sin", "cos"):
                value = call(value)
            done[node] = value
        if evaluated and k < len(numbers) and done[root].is_Number:
            done[numbers[k]] = done[root]
    return [done[e] for e in expressions]


def as_double(value):
    """A constant of the equations (sin(1.14), sqrt(2), pi) as the correctly rounded double of its
    value (80 bits worked): generated code then computes no function of numbers at every call
    (Python evaluates math.cos(1.5708) each time; C's products around it cannot fold, as a
    compiler may not reassociate them). A value that is not real, or beyond a double, is left as
    it is. (SymEngine's expressions: `rebuilt` walks them.)"""
    try:
        found = value.n(80)
        if not found.is_Number:  # (SymEngine does not evaluate every function: atan2)
            found = value._sympy_().evalf(25)
    except RuntimeError:  # (SymEngine: zoo)
        return value
    if not (found.is_Number and found.is_real) or not math.isfinite(float(found)):
        return value  # (beyond a double: the printer says so, located)
    return E.Float(float(found))


_CSE_NAME = re.compile(r"x[0-9]+")  # the engine's CSE names its temporaries x0, x1, ...


def cse(expressions, numbers=None) -> tuple[list[tuple], list]:
    """One common subexpression elimination over the engine expressions: ([(temporary, value)]
    in order of computation, the expressions in terms of them); with `numbers` (for generated
    code: the symbols the first expressions are the values of), each constant first becomes its
    double (`rebuilt`). The one place that works around the engine's CSE:
    - sums are flattened first (`rebuilt`): SymEngine's CSE drops terms of a sum nested in a sum;
    - symbols named like its own temporaries (x0, x1, ...) are hidden from it, and restored;
    - a temporary that is a number or a bare symbol (SymEngine makes some that are 0) is put in
      place where it is used: a C compiler cannot fold 0 * x, since x might be infinite."""
    hidden: dict = {}  # found and made in the one walk that flattens the sums (free_symbols walks trees)

    def hide(atom):
        if atom.is_Symbol and _CSE_NAME.fullmatch(atom.name):
            hidden[atom] = E.Symbol("@" + atom.name)
            return hidden[atom]
        return atom

    kept, reduced = [], []
    by_value: dict = {}  # a value already computed, by an earlier window: its temporary

    def computed_once(call):  # every sin and cos once, whichever windows call it
        if call not in by_value:  # (calls that differ only in how their sums nest are one: rebuilt)
            by_value[call] = E.Symbol(f"cse#{len(kept)}")
            kept.append((by_value[call], call))
        return by_value[call]

    expressions = rebuilt(expressions, None, hide, computed_once if len(expressions) > CSE_WINDOW else None, numbers)
    restored = {v: k for k, v in hidden.items()}
    kept[:] = [(symbol, replaced(call, restored)) for symbol, call in kept]
    for start in range(0, len(expressions), CSE_WINDOW):
        pairs, window = E.cse(expressions[start:start + CSE_WINDOW])
        # each temporary renamed where no declared name can be ('#'), each hidden symbol restored
        known = dict(restored)
        for temporary, value in pairs:
            value = replaced(value, known)
            if value.is_Number or value.is_Symbol:
                known[temporary] = value
            elif value in by_value:
                known[temporary] = by_value[value]
            else:
                known[temporary] = by_value[value] = E.Symbol(f"cse#{len(kept)}")
                kept.append((known[temporary], value))
        reduced.extend(replaced(e, known) for e in window)
    return kept, reduced


# The engine's CSE takes time growing like N^1.7 in the expressions it is given (a general
# 20-joint chain's derivatives: 7,076 expressions, 3.8 s; an eighth of them 0.14 s): more are
# taken in windows of this many, in order (the recursions' tape is in order of computation, and
# its sharing is mostly between neighbours), a value an earlier window computed reused by name.
# The derivatives of a general 30-joint chain (17,921 expressions) in windows of 8,000 / 4,000 /
# 2,000 / 1,000: 29 / 17 / 12 / 10 s for 155,595 / 157,760 / 158,167 / 158,676 operations; of a
# body turned by 300 rotations (35,522): 47 / 30 / 16 / 11 s for 173,400 (+-0.01 %). At 1,000 an
# arm of 32 bodies lost 25 % on its regressor (one of 2,890 operations, cut in three), at 2,000 8 %.
CSE_WINDOW = 2000


def replaced(expr, values: dict):
    """expr.xreplace(values) for a dict of symbols, passing the engine only the symbols in expr:
    SymEngine converts the whole dict on every call (thousands of temporaries, thousands of
    calls: the time grew like n^4 in the joints)."""
    used = {s: values[s] for s in expr.free_symbols if s in values}
    return expr.xreplace(used) if used else expr


class Tape:
    """The intermediate quantities of a recursion, each named once as it is made: the recursions
    of derivation.spatial pass every link's velocities, composite inertias and carried forces through
    `keep`, and the equations come out in terms of these names. Expressions then stay the size of
    one recursion step (nested, they would share subtrees that the engine's sums flatten and its
    numbers distribute over, which costs the CSE time growing like n^4 and loses sharing). The
    same value kept twice gets the same name. Names hold '#', which no declared name can."""

    def __init__(self, prefix: str = "tape"):
        self.prefix = prefix  # of the names: two tapes of one system need two
        self.entries: list[tuple] = []  # (symbol, value) in order of computation
        self.labels: dict = {}  # symbol -> (kind, link, component) where the recursion said what it is
        self._named: dict = {}

    def keep(self, quantity, label=None):
        """The quantity (an expression, a matrix, or a tuple of them) with each entry named.
        `label` says what it is, for people: (kind, link) for a vector or matrix, whose entries
        are then labelled (kind, link, "x"), (kind, link, "xy"), ...; a tuple of them for a tuple."""
        if isinstance(quantity, tuple):
            labels = label if label is not None else (None,) * len(quantity)
            return tuple(self.keep(x, part) for x, part in zip(quantity, labels))
        if hasattr(quantity, "shape"):
            rows, columns = quantity.shape
            return E.Matrix(rows, columns, [
                self.named(quantity[i, j], label and (*label, _component(i, j, rows, columns)))
                for i in range(rows) for j in range(columns)])
        return self.named(quantity, label and (*label, ""))

    def shared(self, expressions) -> list:
        """The expressions with their common subexpressions named on the tape (one CSE): for
        expressions nested as built (explicit bodies have no recursion to name their steps),
        which every later walk and each function's own CSE would otherwise see whole."""
        pairs, reduced = cse(list(expressions))
        named: dict = {}
        for temporary, value in pairs:
            named[temporary] = self.named(replaced(value, named))
        return [replaced(e, named) for e in reduced]

    def named(self, value, label=None):
        if _is_leaf(value):
            return value
        if value not in self._named:
            symbol = E.Symbol(f"{self.prefix}#{len(self.entries)}")
            self.entries.append((symbol, value))
            self._named[value] = symbol
            if label is not None:
                self.labels[symbol] = label
        return self._named[value]


def _component(i: int, j: int, rows: int, columns: int) -> str:
    """"x", "y", "z" of a 3-vector; "xy" of a 3 x 3 matrix; else the indices from 1."""
    if rows == 3 and columns == 1:
        return "xyz"[i]
    if rows == 3 and columns == 3:
        return "xyz"[i] + "xyz"[j]
    return f"{i + 1}{j + 1}"


class TapeIndex:
    """Intermediates (symbol, value) with what each one's value reads among them, found once for
    the many walks of one tape (each generated function's, and its CSE's size)."""

    def __init__(self, intermediates):
        self.entries = tuple(intermediates)
        self.position = {symbol: k for k, (symbol, _) in enumerate(self.entries)}
        self._reads: dict = {}

    def reads(self, symbol) -> list:
        if symbol not in self._reads:
            value = self.entries[self.position[symbol]][1]
            self._reads[symbol] = [s for s in value.free_symbols if s in self.position]
        return self._reads[symbol]


def intermediate_uses(expressions, intermediates) -> dict:
    """{symbol: how many of the expressions and of the other needed intermediates read it} of the
    intermediates (symbol, value, or a TapeIndex of them) that the expressions need."""
    index = intermediates if isinstance(intermediates, TapeIndex) else TapeIndex(intermediates)
    position = index.position
    uses: dict = {}
    pending = [s for e in expressions for s in e.free_symbols if s in position]
    seen = set()
    for symbol in pending:
        uses[symbol] = uses.get(symbol, 0) + 1
    while pending:
        symbol = pending.pop()
        if symbol in seen:
            continue
        seen.add(symbol)
        for s in index.reads(symbol):
            uses[s] = uses.get(s, 0) + 1
            pending.append(s)
    return uses


def needed_intermediates(expressions, intermediates, inline=lambda symbol, value: True) -> tuple[list[tuple], dict]:
    """(the intermediates (symbol, value; or a TapeIndex of them), in their order, that the
    expressions need, {symbol: value} of those used only once and `inline`d): these are written
    into where they are used instead (numbers then meet and merge, and no temporary holds a value
    read once). The values returned are in terms of the kept ones."""
    uses = intermediate_uses(expressions, intermediates)
    kept, inlined = [], {}
    for symbol, value in (intermediates.entries if isinstance(intermediates, TapeIndex) else intermediates):
        if symbol not in uses:
            continue
        value = replaced(value, inlined)
        if uses[symbol] == 1 and inline(symbol, value):
            inlined[symbol] = value
        else:
            kept.append((symbol, value))
    return kept, inlined


def derivatives(expressions, variables, intermediates, tape: Tape) -> list[list]:
    """The Jacobian of the expressions in the variables (rows: expressions), through the
    intermediates they are written in: forward mode, each intermediate's derivatives made once
    from its own (small) value and those of the intermediates it uses, and kept on `tape`.
    sign and abs are differentiated almost everywhere: d sign(x) = 0, d |x| = sign(x) dx."""
    index = {v: j for j, v in enumerate(variables)}
    known: dict = {}  # intermediate -> {variable's index: its derivative}

    def rates(value) -> dict:
        smooth, restore = _without_sign_and_abs(value)
        found: dict = {}
        for a in smooth.free_symbols:
            parts = {index[a]: E.Integer(1)} if a in index else known.get(a)
            if parts:
                partial = smooth.diff(a)
                for j, d in parts.items():
                    found.setdefault(j, []).append(partial * d)
        return {j: replaced(E.Add(*terms), restore) for j, terms in found.items()}

    # the expressions' shared subexpressions first, as intermediates of their own: nested as built,
    # a derivative would walk each shared subtree again
    start = len(tape.entries)
    expressions = tape.shared(expressions)
    intermediates = tuple(intermediates) + tuple(tape.entries[start:])
    needed, _ = needed_intermediates(expressions, intermediates, lambda symbol, value: False)
    for symbol, value in needed:
        found = rates(value)
        found = {j: d for j, d in found.items() if d != 0}
        if found:
            known[symbol] = {j: tape.named(d) for j, d in found.items()}
    rows = []
    for e in expressions:
        found = rates(e)
        rows.append([found.get(j, E.Integer(0)) for j in range(len(variables))])
    return rows


def _without_sign_and_abs(value):
    """(the value with each sign(u) a symbol and each |u| that symbol times u, {symbol: sign(u)}):
    differentiable, with the derivatives almost everywhere of the original."""
    restore: dict = {}
    while True:
        found = [f for f in value.atoms(E.Function) if type(f).__name__ in ("sign", "Abs")]
        if not found:
            return value, restore
        swap = {}
        for f in found:
            argument = f.args[0]
            symbol = E.Symbol(f"sign#{len(restore)}")
            restore[symbol] = E.sign(argument)
            swap[f] = symbol if type(f).__name__ == "sign" else argument * symbol
        value = value.xreplace(swap)


def written_out(intermediates) -> dict:
    """{name: value in the declared symbols} of a tape's entries (for what reads the equations
    whole: text, check; small systems)."""
    full: dict = {}
    for symbol, value in intermediates:
        full[symbol] = replaced(value, full)
    return full


def _is_leaf(value) -> bool:
    """A number, a symbol, -x or sin(x) of a symbol x: naming it would save nothing."""
    if not value.args:
        return True
    if value.is_Mul and len(value.args) == 2 and value.args[0].is_Number:
        return not value.args[1].args
    return not (value.is_Add or value.is_Mul or value.is_Pow) and all(not a.args for a in value.args)
