"""What the code backends share: routines (one generated function each) prepared for printing.

The steps are separate, as in PyDy: the equations are *prepared* into routines (which outputs
each function computes), *names* are allocated for everything the code declares, then one
*CSE* pass runs over all outputs of a routine, with sin and cos of each angle computed once;
the backends only *print* and render templates.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import E, to_engine, to_sympy_plain
from lagrangegen.derive import Equations
from lagrangegen.model.namespace import acceleration_symbol

# Names the templates use themselves, in Python or C: a declared name equal to one of them is
# renamed in the code (m -> m_ stays readable and cannot collide, see CodeNames).
TEMPLATE_NAMES = frozenset("""
q qd u qdd p params D C G F B tau out shape np math i j k n L x y s d
""".split())


@dataclass(frozen=True)
class Assignment:
    name: str
    value: sp.Expr  # in code symbols


@dataclass(frozen=True)
class Routine:
    """One generated function: its arguments, the locals it reads from them, its temporaries
    and its outputs, each output a list of (flat row-major index, expression)."""

    name: str
    arguments: tuple[str, ...]  # from q, qd, u, qdd (the parameters are always passed)
    inputs: tuple[tuple[str, str, int], ...]  # (local name, argument, index) for the used entries
    parameters: tuple[str, ...]  # code names of the parameters used
    temporaries: tuple[Assignment, ...]
    outputs: dict[str, tuple[tuple[int, sp.Expr], ...]]
    shapes: dict[str, tuple[int, ...]]  # per output: (n,) for vectors, (rows, columns) for matrices


class CodeNames:
    """The code name of every symbol, unique and clear of the templates' own names."""

    def __init__(self, equations: Equations):
        model = equations.model
        self.taken = set(TEMPLATE_NAMES)
        self.of: dict[sp.Symbol, str] = {}
        declared = list(model.coordinates) + [p.symbol for p in model.parameters] + [u.symbol for u in model.inputs]
        for symbol in declared:
            self.of[symbol] = self.fresh(symbol.name)
        for q, v in zip(model.coordinates, model.velocities):
            self.of[v] = self.fresh(q.name + "_dot")
        self.accelerations = tuple(acceleration_symbol(q) for q in model.coordinates)
        for q, a in zip(model.coordinates, self.accelerations):
            self.of[a] = self.fresh(q.name + "_ddot")
        self.temporary_prefix = self.fresh_prefix("t")
        self._trig: dict[sp.Expr, str] = {}

    def trig(self, call: sp.Expr) -> str:
        """The local holding sin(x) or cos(x): sin_q1 for a coordinate q1, else sin1, sin2, ..."""
        if call not in self._trig:
            function, argument = call.func.__name__, call.args[0]
            if argument in self.of:
                self._trig[call] = self.fresh(f"{function}_{self.of[argument]}")
            else:
                self._trig[call] = self.fresh(f"{function}{sum(1 for c in self._trig if c.func == call.func) + 1}")
        return self._trig[call]

    def fresh(self, base: str) -> str:
        name = base
        while name in self.taken:
            name += "_"
        self.taken.add(name)
        return name

    def fresh_prefix(self, base: str) -> str:
        """A prefix P such that no taken name is P followed by digits."""
        prefix = base
        while any(n.startswith(prefix) and n[len(prefix):].isdigit() for n in self.taken):
            prefix += "t"
        return prefix


def common_subexpressions(expressions, renames: dict, prefix: str):
    """One CSE pass over all the expressions, in the algebra engine, with every symbol renamed to
    its code name on the way: ([(temporary, value)], reduced), as sympy expressions of plain
    symbols, the temporaries named prefix0, prefix1, ... in order of computation.

    `renames` maps engine symbols and sin/cos calls to code names. The CSE names its own
    temporaries x0, x1, ...: our names hide behind a prefix no identifier has until it is done."""
    hidden = {old: E.Symbol("@" + new) for old, new in renames.items()}
    calls = {k: v for k, v in hidden.items() if not k.is_Symbol}
    plain = {k: v for k, v in hidden.items() if k.is_Symbol}
    pairs, reduced = E.cse([to_engine(e).xreplace(calls).xreplace(plain) for e in expressions])
    shown = {v: E.Symbol(renames[k]) for k, v in hidden.items()}
    shown.update({t: E.Symbol(f"{prefix}{index}") for index, (t, _) in enumerate(pairs)})
    # (one small dict per expression: the engine converts the whole dict on every call)
    back = lambda e: to_sympy_plain(e.xreplace({x: shown[x] for x in e.free_symbols if x in shown}))
    return [(back(t), back(v)) for t, v in pairs], [back(e) for e in reduced]


MAX_TERMS = 32  # a longer sum is computed in parts: compilers (Python's too) nest a sum's terms


def _split_long_sums(replacements, reduced, prefix: str):
    """Sums of more than MAX_TERMS terms become sums of partial-sum temporaries."""
    count = len(replacements)
    out = []

    def shorten(expr):
        nonlocal count
        while expr.is_Add and len(expr.args) > MAX_TERMS:
            parts = []
            for start in range(0, len(expr.args), MAX_TERMS):
                symbol = sp.Symbol(f"{prefix}{count}")
                count += 1
                out.append((symbol, sp.Add(*expr.args[start:start + MAX_TERMS])))
                parts.append(symbol)
            expr = sp.Add(*parts)
        return expr

    for symbol, value in replacements:
        value = shorten(value)
        out.append((symbol, value))
    reduced = [shorten(e) for e in reduced]
    return out, reduced


def routines(equations: Equations, names: CodeNames) -> tuple[Routine, ...]:
    """The functions of the contract, each with its outputs."""
    model = equations.model
    D, C, G, F, B = equations.D, equations.C, equations.G, equations.F, equations.B
    qd = sp.Matrix(model.velocities)
    u = sp.Matrix([i.symbol for i in model.inputs])
    qdd = sp.Matrix(names.accelerations)
    n = D.shape[0]
    upper = sp.Matrix(n, n, lambda i, j: D[i, j] if j >= i else 0)  # forward dynamics factors D in place
    rhs = (B * u if u.shape[0] else sp.zeros(n, 1)) - C * qd - G - F
    tau = D * qdd + C * qd + G + F
    plan = [
        ("D", ("q",), {"D": D}),
        ("C", ("q", "qd"), {"C": C}),
        ("G", ("q",), {"G": G}),
        ("F", ("q", "qd"), {"F": F}),
        ("B", ("q",), {"B": B}),
        ("forward_dynamics", ("q", "qd", "u"), {"D": upper, "rhs": rhs}),
        ("inverse_dynamics", ("q", "qd", "qdd"), {"tau": tau}),
    ]
    return tuple(_routine(name, arguments, outputs, equations, names) for name, arguments, outputs in plan)


VECTORS = ("G", "F", "rhs", "tau")


def _routine(name, arguments, outputs, equations: Equations, names: CodeNames) -> Routine:
    model = equations.model
    shapes = {key: matrix.shape[:1] if key in VECTORS else matrix.shape for key, matrix in outputs.items()}
    flat = {key: [(k, e) for k, e in enumerate(matrix) if e != 0] for key, matrix in outputs.items()}
    expressions = [e for entries in flat.values() for _, e in entries]

    # sin and cos of every angle once, then one CSE over all outputs, all in code names
    trig = sorted(set().union(*(e.atoms(sp.sin, sp.cos) for e in expressions)) if expressions else set(),
                  key=sp.default_sort_key)
    local = names.of
    renames = {to_engine(s): code for s, code in local.items()}
    symbols_only = dict(renames)
    renames.update({to_engine(call): names.trig(call) for call in trig})
    replacements, reduced = common_subexpressions(expressions, renames, names.temporary_prefix)
    replacements, reduced = _split_long_sums(replacements, reduced, names.temporary_prefix)

    in_code = lambda e: to_sympy_plain(to_engine(e).xreplace({k: E.Symbol(v) for k, v in symbols_only.items()}))
    temporaries = [Assignment(names.trig(c), in_code(c)) for c in trig]
    temporaries += [Assignment(str(s), v) for s, v in replacements]
    out, position = {}, 0
    for key, entries in flat.items():
        out[key] = tuple((k, reduced[position + m]) for m, (k, _) in enumerate(entries))
        position += len(entries)

    used = set()
    for e in [t.value for t in temporaries] + [e for entries in out.values() for _, e in entries]:
        used |= {s.name for s in e.free_symbols}
    sources = [("q", model.coordinates), ("qd", model.velocities), ("u", [i.symbol for i in model.inputs]),
               ("qdd", names.accelerations)]
    inputs = tuple((local[s], argument, index) for argument, symbols in sources if argument in arguments
                   for index, s in enumerate(symbols) if local[s] in used)
    parameters = tuple(local[p.symbol] for p in model.parameters if local[p.symbol] in used)
    return Routine(name, tuple(arguments), inputs, parameters, tuple(temporaries), out, shapes)

