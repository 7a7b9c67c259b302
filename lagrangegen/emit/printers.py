"""Code printers for the generated Python and C: they own the maths of one expression (numbers,
powers, functions); the templates own everything around it.

They print the algebra engine's expressions directly (SymEngine or sympy: both have the same
node kinds), so the code path never converts large expressions to sympy. Terms and factors are
printed in the order the engine stores them, which is deterministic.
"""

from __future__ import annotations

import decimal
import math
from fractions import Fraction

from lagrangegen.algebra import UNDEFINED_KINDS, undefined_error
from lagrangegen.errors import SpecError

_SMALL_POWER = 4  # x**k up to this is written as products in C

# precedence of what an expression prints as; a leading minus is parenthesized inside products
_ADD, _UNARY, _MUL, _POW, _ATOM = 1, 2, 3, 4, 5

FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "log", "sqrt",
             "Abs", "sign")


def _kind(expr) -> str:
    return type(expr).__name__


def _is_number(expr) -> bool:
    return bool(expr.is_Number)


HUGE_DIGITS = 4000  # (Python converts at most 4,300 digits of text to an int)


def double_of(number) -> float:
    """The correctly rounded double of an engine number. SymEngine's own float() of a rational
    whose numerator and denominator exceed a double is NaN (1.0 in value), so rationals go
    through Python's exact Fraction. A value a double cannot hold is an error, never inf."""
    found = _DOUBLES.get(number)
    if found is None:
        found = _DOUBLES[number] = _double(number)
        if len(_DOUBLES) > 100_000:  # (a bound on the memo: the printers ask for the same few numbers)
            _DOUBLES.clear()
    return found


_DOUBLES: dict = {}


def not_real_error(number) -> SpecError:
    return SpecError(None, f"a constant of the equations ({str(number)[:40]}) is not a real number: a function of "
                           "the parameters' values is outside its domain (asin or acos beyond 1, the root or log "
                           "of a negative number); check the parameters' values")


def _double(number) -> float:
    if type(number).__name__ in UNDEFINED_KINDS:
        raise undefined_error(type(number).__name__)
    if number.is_Number and number.is_real is False:  # asin(2.0), (-1.0)**0.5 with the parameters' values put in
        raise not_real_error(number)
    try:
        text = str(number) if number.is_Rational else ""
        if len(text) > HUGE_DIGITS:  # past what Python's int() takes from text
            numerator, _, denominator = text.partition("/")
            with decimal.localcontext() as context:
                context.prec = 40  # then rounded to the double: off by far less than its last bit
                value = float(decimal.Decimal(numerator) / decimal.Decimal(denominator or "1"))
        elif number.is_Integer:
            value = float(int(number))
        elif number.is_Rational:
            value = float(Fraction(text))
        else:
            value = float(number)
    except OverflowError:
        value = math.inf
    if not math.isfinite(value):
        raise SpecError(None, f"a constant of the derived equations ({str(number)[:40]}...) is beyond the range of "
                              "double precision: scale the description's units")
    return value


def _negative(expr) -> bool:
    """Whether the expression prints with a leading minus (a negative number or coefficient)."""
    if _is_number(expr):
        return double_of(expr) < 0
    return bool(expr.is_Mul) and _is_number(expr.args[0]) and double_of(expr.args[0]) < 0


class _Printer:
    def __init__(self):
        self.used: set[str] = set()  # the FUNCTIONS called, for the Python module's namespace

    def doprint(self, expr) -> str:
        return self._print(expr)[0]

    def _wrap(self, expr, precedence: int) -> str:
        text, own = self._print(expr)
        return f"({text})" if own < precedence else text

    def _print(self, expr) -> tuple[str, int]:
        if expr.is_Symbol:
            return expr.name, _ATOM
        if _is_number(expr):
            return self.number(expr)
        if expr.is_Add:
            return self.add(expr)
        if expr.is_Mul:
            return self.mul(expr)
        if expr.is_Pow:
            return self.power(*expr.args)
        kind = _kind(expr)
        if kind == "Pi":
            return self.pi(), _ATOM
        if kind == "Exp1":
            return self.call("exp", ["1.0"]), _ATOM
        if kind == "exp":  # sympy's; SymEngine writes exp(x) as E**x
            return self.call("exp", [self.doprint(expr.args[0])]), _ATOM
        if kind in FUNCTIONS:
            return self.call(kind, [self.doprint(a) for a in expr.args]), _ATOM
        if kind in UNDEFINED_KINDS:
            raise undefined_error(kind)
        if kind == "ImaginaryUnit":  # (sympy's complex number is a sum: a + b*I; SymEngine's a number)
            raise not_real_error(expr)
        raise ValueError(f"cannot print {expr!r} ({kind}) as code")

    def add(self, expr) -> tuple[str, int]:
        parts = []
        signs = [(term, _negative(term)) for term in expr.args]  # (each term's sign found once)
        ordered = [(t, False) for t, minus in signs if not minus] + [(t, True) for t, minus in signs if minus]
        for index, (term, minus) in enumerate(ordered):
            if minus:
                text = self._wrap(-term, _ADD + 1)
                parts.append(f"- {text}" if index else f"-{text}")
            else:
                parts.append(f"+ {self._wrap(term, _ADD)}" if index else self._wrap(term, _ADD))
        return " ".join(parts), _ADD

    def mul(self, expr) -> tuple[str, int]:
        factors = list(expr.args)
        sign = ""
        if _is_number(factors[0]):
            coefficient = factors.pop(0)
            if double_of(coefficient) < 0:
                sign, coefficient = "-", -coefficient
            if coefficient != 1:
                factors.insert(0, coefficient)
        numerator, denominator = [], []
        for factor in factors:
            if factor.is_Pow and _is_number(factor.args[1]) and double_of(factor.args[1]) < 0:
                denominator.append(factor.args[0] ** -factor.args[1])
            else:
                numerator.append(factor)
        text = "*".join(self._wrap(f, _MUL) for f in numerator) if numerator else self.one()
        if denominator:
            below = "*".join(self._wrap(f, _MUL) for f in denominator)
            text += "/" + (below if len(denominator) == 1 and self._print(denominator[0])[1] > _MUL else f"({below})")
        return (sign + text, _UNARY) if sign else (text, _MUL)

    def power(self, base, exponent) -> tuple[str, int]:
        if _kind(base) == "Exp1":
            return self.call("exp", [self.doprint(exponent)]), _ATOM
        if _is_number(exponent):
            value = double_of(exponent)
            if value == 0.5:
                return self.call("sqrt", [self.doprint(base)]), _ATOM
            if value == -0.5:
                return f"{self.one()}/{self.call('sqrt', [self.doprint(base)])}", _MUL
            if value < 0:
                return f"{self.one()}/{self._wrap(base ** -exponent, _POW)}", _MUL
        return self.positive_power(base, exponent)

    def call(self, function: str, arguments: list[str]) -> str:
        self.used.add(function)
        return f"{self.function_name(function)}({', '.join(arguments)})"


class PythonPrinter(_Printer):
    """Python arithmetic; functions from the namespace `fn` that the module chooses per call
    (the math module for one state, numpy for a batch)."""

    def number(self, expr) -> tuple[str, int]:
        value = double_of(expr)
        # integers beyond 2**53 as doubles too: Python's int times a float would overflow
        text = str(int(expr)) if expr.is_Integer and abs(value) < 2**53 else repr(value)
        return text, _ATOM if not text.startswith("-") else _UNARY

    def one(self) -> str:
        return "1"

    def pi(self) -> str:
        return repr(math.pi)

    def function_name(self, function: str) -> str:
        return f"fn.{function}"

    def positive_power(self, base, exponent) -> tuple[str, int]:
        return f"{self._wrap(base, _POW + 1)}**{self._wrap(exponent, _POW + 1)}", _POW


class CPrinter(_Printer):
    """C99 with <math.h> only: doubles everywhere, small powers as products."""

    _NAMES = {"Abs": "fabs"}

    def number(self, expr) -> tuple[str, int]:
        value = double_of(expr)
        text = f"{int(expr)}.0" if expr.is_Integer and abs(value) < 2**53 else repr(value)
        return text, _ATOM if value >= 0 else _UNARY

    def one(self) -> str:
        return "1.0"

    def pi(self) -> str:
        return "3.14159265358979323846"

    def function_name(self, function: str) -> str:
        return self._NAMES.get(function, function)

    def call(self, function: str, arguments: list[str]) -> str:
        if function == "sign":  # not in <math.h>; sign(0) = 0
            x = arguments[0]
            return f"(double)(({x}) > 0.0) - (double)(({x}) < 0.0)"
        return super().call(function, arguments)

    def _print(self, expr) -> tuple[str, int]:
        text, precedence = super()._print(expr)
        if _kind(expr) == "sign":
            return f"({text})", _ATOM
        return text, precedence

    def positive_power(self, base, exponent) -> tuple[str, int]:
        if exponent.is_Integer and 2 <= int(exponent) <= _SMALL_POWER:
            return "*".join([self._wrap(base, _POW)] * int(exponent)), _MUL
        return self.call("pow", [self.doprint(base), self.doprint(exponent)]), _ATOM


def c_code(expr) -> str:
    return CPrinter().doprint(expr)


def operation_counts(expr) -> tuple[int, int]:
    """(arithmetic operations, function calls) the printed code performs: a + b + c is 2
    operations, x**3 is 2 (x*x*x), a/b is 1, -x folds into the enclosing sum, sin(x) is 1 call."""
    operations = calls = 0
    pending = [expr]
    while pending:
        e = pending.pop()
        if e.is_Symbol or _is_number(e) or not e.args:
            continue
        if e.is_Pow and e.args[1].is_Integer:
            exponent = int(e.args[1])
            operations += max(abs(exponent) - 1, 0) + (exponent < 0)
            pending.append(e.args[0])
            continue
        if e.is_Add or e.is_Mul:
            operations += len(e.args) - 1
            if e.is_Mul and _is_number(e.args[0]) and abs(double_of(e.args[0])) == 1:
                operations -= 1
        else:  # a function, or a power with a fractional exponent
            calls += 1
        pending.extend(e.args)
    return operations, calls


class CppPrinter(CPrinter):
    """C++ templated on the scalar: C's arithmetic, the functions unqualified so that
    argument-dependent lookup finds them for an automatic-differentiation scalar (the function
    brings std's into scope with `using`)."""

    _NAMES = {}

    def call(self, function: str, arguments: list[str]) -> str:
        if function == "sign":  # sign(0) = 0, a double: its derivative is zero
            x = arguments[0]
            self.used.add(function)
            return f"(double(({x}) > 0.0) - double(({x}) < 0.0))"
        return _Printer.call(self, function, arguments)


class OctavePrinter(_Printer):
    """MATLAB and Octave: scalars only, so * / ^ are the elementwise ones; pi as its digits (a
    parameter may be named pi)."""

    _NAMES = {"Abs": "abs"}

    def number(self, expr) -> tuple[str, int]:
        value = double_of(expr)
        text = str(int(expr)) if expr.is_Integer and abs(value) < 2**53 else repr(value)
        return text, _ATOM if value >= 0 else _UNARY

    def one(self) -> str:
        return "1"

    def pi(self) -> str:
        return repr(math.pi)

    def function_name(self, function: str) -> str:
        return self._NAMES.get(function, function)

    def positive_power(self, base, exponent) -> tuple[str, int]:
        # (MATLAB's ^ is left-associative and binds tighter than unary minus: both sides wrapped)
        return f"{self._wrap(base, _POW + 1)}^{self._wrap(exponent, _POW + 1)}", _POW


class CasadiPrinter(PythonPrinter):
    """Python arithmetic on CasADi's SX, its functions from the module `ca`."""

    _NAMES = {"Abs": "fabs"}

    def function_name(self, function: str) -> str:
        return f"ca.{self._NAMES.get(function, function)}"
