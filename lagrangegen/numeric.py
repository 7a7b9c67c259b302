"""Derived expressions as one numpy function over many states at once, for `check`.

The recursive formulation's entries are written in the intermediate quantities of its tape
(`algebra.Tape`); written out, they would be too large to evaluate (a 30-joint chain's D:
millions of terms). A `Program` computes the needed intermediates in order, then the outputs
after one common subexpression elimination, every value an array over the states.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from lagrangegen.algebra import cse, needed_intermediates, replaced, to_engine
from lagrangegen.emit.printers import PythonPrinter
from lagrangegen.errors import SpecError


class _EnginePrinter(PythonPrinter):
    """The generated Python's printer (emit.printers: it prints engine expressions as they are,
    where converting them to sympy and printing them so took most of a 20-joint chain's check),
    with our own names for the symbols, its functions from numpy, and a number beyond a double's
    range as NaN (a finding, as any value that is not finite)."""

    def __init__(self, names: dict[str, str]):
        super().__init__()
        self._names = names

    def _print(self, expr):
        if expr.is_Symbol:
            return self._names[expr.name], 5
        return super()._print(expr)

    def number(self, expr):
        try:
            return super().number(expr)
        except SpecError:
            return "numpy.nan", 5


class Program:
    """outputs(arguments) for engine expressions, with `values` (engine symbol -> number) fixed
    and `intermediates` ((symbol, value) in order of computation) the outputs may be written in."""

    def __init__(self, arguments, outputs, intermediates=(), values=None):
        values = {to_engine(k): to_engine(v) for k, v in (values or {}).items()}
        names = {to_engine(a).name: f"x[{k}]" for k, a in enumerate(arguments)}
        outputs = [replaced(to_engine(e), values) for e in outputs]
        needed, inline = needed_intermediates(outputs, [(s, replaced(v, values)) for s, v in intermediates])
        for number, (symbol, _) in enumerate(needed):
            names[symbol.name] = f"t{number}"
        printer = _EnginePrinter(names)
        lines = [f"    {names[symbol.name]} = {printer.doprint(value)}" for symbol, value in needed]
        temporaries, reduced = cse([replaced(e, inline) for e in outputs])
        for number, (symbol, value) in enumerate(temporaries):
            names[symbol.name] = f"c{number}"
            lines.append(f"    c{number} = {printer.doprint(value)}")
        returned = ", ".join(printer.doprint(e) for e in reduced)
        source = "def program(x):\n" + "\n".join(lines) + f"\n    return [{returned}]\n"
        namespace = {"numpy": np, "fn": _FUNCTIONS}
        exec(compile(source, "<lagrangegen.numeric>", "exec"), namespace)  # code we printed, of no user text
        self._function = namespace["program"]
        self.size = len(outputs)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """points (arguments x P) -> outputs (outputs x P)."""
        points = np.asarray(points, dtype=float)
        with np.errstate(all="ignore"):  # a value that is not real or finite is a finding
            values = self._function(points)
        out = np.empty((self.size, points.shape[1]))
        for k, value in enumerate(values):
            if np.iscomplexobj(value):  # not real: a finding, as NaN
                value = np.where(np.imag(value) == 0, np.real(value), np.nan)
            out[k] = value
        return out


_NUMPY = {"sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan,
          "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh, "exp": np.exp, "log": np.log, "Abs": np.abs,
          "sign": np.sign, "atan2": np.arctan2}
_FUNCTIONS = SimpleNamespace(**_NUMPY, sqrt=np.sqrt)  # what the printed programs call as fn.f


def evaluated(expressions, intermediates, values: dict) -> list:
    """The engine expressions (written in `intermediates`, (symbol, value) in order) evaluated
    node by node with numpy, `values` giving each symbol a number or an array (of states): no
    printing, no compiling, each node of each intermediate once. (For many outputs over a few
    hundred states, where a Program's printing costs seconds.)"""
    known = {to_engine(k): v for k, v in values.items()}
    needed, inline = needed_intermediates(list(expressions), list(intermediates), lambda symbol, value: False)
    with np.errstate(all="ignore"):
        for symbol, value in needed:
            known[symbol] = _value(value, known, {})
        memo: dict = {}  # (one for all: the expressions share subtrees, a regressor's Y its bodies' terms)
        return [_value(e, known, memo) for e in expressions]


def _value(expr, known: dict, memo: dict):
    if expr in memo:
        return memo[expr]
    if expr.is_Symbol:
        result = known[expr]
    elif not expr.args:  # a number or a constant (pi, E)
        result = float(expr)
    else:
        args = [_value(a, known, memo) for a in expr.args]
        kind = type(expr).__name__
        if kind == "Add":
            result = sum(args[1:], args[0])
        elif kind == "Mul":
            result = args[0]
            for a in args[1:]:
                result = result * a
        elif kind == "Pow":
            result = np.power(args[0], args[1])
        elif kind in _NUMPY:
            result = _NUMPY[kind](*args)
        else:
            raise ValueError(f"cannot evaluate {kind} numerically")
    memo[expr] = result
    return result
