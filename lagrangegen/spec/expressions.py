"""The expression language: Python's `ast` reads the text, and this module builds sympy
objects node by node from a whitelist. Nothing is evaluated as Python; every construct that is
not allowed is an error naming it and its place.
"""

from __future__ import annotations

import ast
import math
import sys
from typing import Callable, Protocol

import sympy as sp

from lagrangegen.errors import Location, SpecError
from lagrangegen.spec.names import FUNCTION_ARITY
from lagrangegen.spec.schema import Expr

MAX_LENGTH = 4000  # characters of one expression
MAX_DEPTH = 100  # nesting of operations and calls
MAX_EXPONENT = 64  # largest |n| of a numeric power x**n, as written or as powers combine
# Numbers must be doubles in generated code: nonzero, at most the largest, at least the smallest.
LARGEST_DOUBLE = sp.Rational(sys.float_info.max)
SMALLEST_DOUBLE = sp.Rational(5e-324)  # the smallest subnormal; anything smaller rounds to 0
# Characters that would change what Python's tokenizer reads: '#' starts a comment (the rest
# would silently vanish), a backslash continues a line.
_FORBIDDEN_CHARACTERS = {"#": "'#' (comments are not part of expressions)", "\\": "a backslash"}

FUNCTIONS: dict[str, Callable[..., sp.Expr]] = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos,
    "atan": sp.atan, "atan2": sp.atan2, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
    "exp": sp.exp, "log": sp.log, "sqrt": sp.sqrt, "abs": sp.Abs, "sign": sp.sign,
}
assert set(FUNCTIONS) == set(FUNCTION_ARITY)

_UNDEFINED_COMBINATION = "this expression is undefined (division by zero?)"
_BINARY = {ast.Mult: sp.Mul, ast.Div: lambda a, b: a / b, ast.Pow: sp.Pow}  # (+ and -: _Builder.sum_of_terms)

# Friendly names for what is not allowed, so the message says what the user wrote.
_CONSTRUCTS = {
    ast.Attribute: "attribute access (a.b)", ast.Subscript: "subscripts (a[i])", ast.Lambda: "lambda",
    ast.Compare: "comparisons", ast.BoolOp: "'and'/'or'", ast.IfExp: "conditional expressions",
    ast.List: "lists", ast.Tuple: "tuples", ast.Dict: "dicts", ast.Set: "sets",
    ast.ListComp: "comprehensions", ast.SetComp: "comprehensions", ast.DictComp: "comprehensions",
    ast.GeneratorExp: "generator expressions", ast.Starred: "'*' unpacking",
    ast.NamedExpr: "assignment expressions (:=)", ast.JoinedStr: "f-strings", ast.Await: "await",
    ast.Yield: "yield", ast.YieldFrom: "yield", ast.FormattedValue: "f-strings", ast.Slice: "slices",
}
_OPERATORS = {
    ast.FloorDiv: "'//'", ast.Mod: "'%'", ast.MatMult: "'@'", ast.BitXor: "'^' (use ** for powers)",
    ast.BitAnd: "'&'", ast.BitOr: "'|'", ast.LShift: "'<<'", ast.RShift: "'>>'",
    ast.Invert: "'~'", ast.Not: "'not'",
}


class Namespace(Protocol):
    """What the names of an expression mean; raises SpecError at `where` for a name it refuses."""

    def value(self, name: str, where: Location) -> sp.Expr: ...

    def time_derivative(self, name: str, where: Location) -> sp.Expr: ...


def parse_expression(expr: Expr, names: Namespace) -> sp.Expr:
    """The sympy object for `expr`, built only from the whitelisted constructs."""
    text = expr.text
    if len(text) > MAX_LENGTH:
        raise SpecError(expr.where, f"expression is {len(text)} characters long; the limit is {MAX_LENGTH}")
    for index, character in enumerate(text):
        if character in _FORBIDDEN_CHARACTERS or (not character.isprintable() and not character.isspace()):
            shown = _FORBIDDEN_CHARACTERS.get(character, f"the control character {character!r}")
            raise SpecError(expr.where.shifted(index), f"{shown} is not allowed in an expression")
    if "\n" in text.strip():
        text = " ".join(text.split())  # a folded YAML scalar: positions past line one are approximate
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        column = (exc.offset or 1) - 1 + (len(text) - len(text.lstrip()))
        raise SpecError(expr.where.shifted(column), f"cannot read the expression {text.strip()!r}: {exc.msg}") from None
    except (ValueError, RecursionError, MemoryError):
        raise SpecError(expr.where, "cannot read the expression: it is malformed or too deeply nested") from None
    indent = len(text) - len(text.lstrip())
    return _Builder(expr.where.shifted(indent), names, text.strip()).build(tree.body, 0)


class _Builder:
    def __init__(self, origin: Location, names: Namespace, text: str):
        self.origin = origin
        self.names = names
        self.text = text
        self.checked: set = set()  # subexpressions already found within limits

    def at(self, node: ast.AST) -> Location:
        return self.origin.shifted(getattr(node, "col_offset", 0))

    def fail(self, node: ast.AST, message: str) -> SpecError:
        return SpecError(self.at(node), message)

    def too_deep(self, node: ast.AST) -> SpecError:
        return self.fail(node, f"expression is nested more than {MAX_DEPTH} levels deep")

    def build(self, node: ast.AST, depth: int) -> sp.Expr:
        if depth > MAX_DEPTH:
            raise self.too_deep(node)
        if isinstance(node, ast.BinOp):
            return self.binary(node, depth)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.build(node.operand, depth + 1)
            if isinstance(node.op, ast.UAdd):
                return self.build(node.operand, depth + 1)
            raise self.fail(node, f"operator {_OPERATORS[type(node.op)]} is not allowed")
        if isinstance(node, ast.Constant):
            return self.constant(node)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.Call):
            return self.call(node, depth)
        construct = _CONSTRUCTS.get(type(node), type(node).__name__)
        raise self.fail(node, f"{construct} not allowed in expressions")

    def binary(self, node: ast.BinOp, depth: int) -> sp.Expr:
        if isinstance(node.op, (ast.Add, ast.Sub)):
            return self.sum_of_terms(node, depth)
        combine = _BINARY.get(type(node.op))
        if combine is None:
            raise self.fail(node, f"operator {_OPERATORS.get(type(node.op), type(node.op).__name__)} is not allowed")
        left = self.build(node.left, depth + 1)
        right = self.build(node.right, depth + 1)
        if isinstance(node.op, ast.Pow) and right.is_Number and abs(right) > MAX_EXPONENT:
            raise self.fail(node.right, f"exponent {right} is too large (the limit is {MAX_EXPONENT})")
        if isinstance(node.op, ast.Div) and right == 0:
            raise self.fail(node, "division by zero")
        result = combine(left, right)
        return self.within_limits(result, node, _UNDEFINED_COMBINATION)

    def sum_of_terms(self, node: ast.BinOp, depth: int) -> sp.Expr:
        """a + b - c + ...: one sum of all terms. Added two at a time, each partial sum sorted its
        terms again: a sum of 80 names took about 0.3 s. (The operators nest to the left, each a
        level deeper, as they are counted for MAX_DEPTH.)"""
        chain = [node]  # the additions, outermost first
        while isinstance(chain[-1].left, ast.BinOp) and isinstance(chain[-1].left.op, (ast.Add, ast.Sub)):
            if depth + len(chain) > MAX_DEPTH:
                raise self.too_deep(chain[-1].left)
            chain.append(chain[-1].left)
        terms = [self.build(chain[-1].left, depth + len(chain))]
        for level in range(len(chain) - 1, -1, -1):
            term = self.build(chain[level].right, depth + level + 1)
            terms.append(-term if isinstance(chain[level].op, ast.Sub) else term)
        result = sp.Add(*terms)
        return self.within_limits(result, node, _UNDEFINED_COMBINATION)

    def within_limits(self, result: sp.Expr, node: ast.AST, undefined: str) -> sp.Expr:
        """The result, after checking what combining may have made of it: defined (else the
        message `undefined`), numbers a double can hold, powers within MAX_EXPONENT ((x**64)**64
        is x**4096), real constants."""
        if result.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            raise self.fail(node, undefined)
        pending = [result]
        while pending:
            e = pending.pop()
            if e in self.checked:
                continue
            self.checked.add(e)
            if e.is_Number:
                self.require_double(e, node)
            elif e.is_Pow and e.exp.is_Number and abs(e.exp) > MAX_EXPONENT:
                raise self.fail(node, f"this gives the power {e.exp}, too large (the limit is {MAX_EXPONENT})")
            elif e.is_Pow and e.base.is_Number and e.base < 0 and not e.exp.is_Integer:
                raise self.fail(node, f"{e} is not real: a negative number to a power that is not an integer")
            pending.extend(e.args)
        if not result.free_symbols and not result.is_Number:
            self.require_real_constant(result, node)
        return result

    def require_double(self, number: sp.Expr, node: ast.AST) -> None:
        if number == 0 or not number.is_Rational:
            return
        size = abs(number)
        if size > LARGEST_DOUBLE:
            raise self.fail(node, f"the number {_short(number)} is beyond the range of double precision "
                                  "(about 1.8e308)")
        if size < SMALLEST_DOUBLE:
            raise self.fail(node, f"the number {_short(number)} is smaller than the smallest double "
                                  "(about 4.9e-324): it would be 0 in generated code")

    def require_real_constant(self, value: sp.Expr, node: ast.AST) -> None:
        """A constant must be a real number in double range: sqrt(-1), log(-1), acos(2) are not."""
        written = ast.get_source_segment(self.text, node) or str(value)
        if value.has(sp.I) or value.is_extended_real is False:
            raise self.fail(node, f"{written} is not a real number")
        number = value.evalf(20)
        if not number.is_Number:  # not decided numerically (no real value)
            raise self.fail(node, f"{written} is not a real number")
        if number.is_infinite or abs(number) > LARGEST_DOUBLE:
            raise self.fail(node, f"{written} is beyond the range of double precision (about 1.8e308)")

    def constant(self, node: ast.Constant) -> sp.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            kind = "strings" if isinstance(value, (str, bytes)) else f"the constant {value!r}"
            raise self.fail(node, f"{kind} not allowed in expressions")
        # Exact, from the digits as written: 0.5 is 1/2, so that derived equations cancel exactly,
        # and 1e-400 is not the 0.0 Python would read.
        written = ast.get_source_segment(self.text, node) or repr(value)
        number = sp.Integer(value) if isinstance(value, int) else sp.Rational(written.replace("_", ""))
        self.require_double(number, node)
        return number

    def name(self, node: ast.Name) -> sp.Expr:
        if node.id == "pi":
            return sp.pi
        if node.id in FUNCTIONS or node.id == "dot":
            raise self.fail(node, f"{node.id!r} is a function: write {node.id}(...)")
        return self.names.value(node.id, self.at(node))

    def call(self, node: ast.Call, depth: int) -> sp.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.fail(node, "only the functions of the expression language may be called")
        function = node.func.id
        if node.keywords:
            raise self.fail(node, f"{function}() takes no keyword arguments")
        if function == "dot":
            if len(node.args) != 1 or not isinstance(node.args[0], ast.Name):
                raise self.fail(node, "dot() takes one name: dot(x) is the time derivative of x")
            return self.names.time_derivative(node.args[0].id, self.at(node.args[0]))
        if function not in FUNCTIONS:
            raise self.fail(node, f"unknown function {function!r}; allowed: {', '.join(sorted(FUNCTIONS))}, dot")
        arity = FUNCTION_ARITY[function]
        if len(node.args) != arity:
            raise self.fail(node, f"{function}() takes {arity} argument{'s' if arity > 1 else ''}, not {len(node.args)}")
        arguments = [self.build(a, depth + 1) for a in node.args]
        try:
            result = FUNCTIONS[function](*arguments)
        except (TypeError, ValueError, AttributeError, RecursionError):  # sympy's own evaluation failed
            try:                                                          # (acos(cos(1e308)) does)
                result = FUNCTIONS[function](*arguments, evaluate=False)
            except (TypeError, ValueError, AttributeError, RecursionError):
                raise self.fail(node, f"{function}() cannot be evaluated here") from None
        return self.within_limits(result, node, f"{function}() is undefined here")


def _short(number: sp.Expr) -> str:
    """A number for a message: a few digits and its power of ten, not its 400 digits."""
    if 1e-20 < abs(number) < 1e20 and len(str(number)) <= 24:
        return str(number)
    # from logarithms: str() of a 5,000-digit integer is refused by Python itself
    magnitude = math.log10(abs(int(number.p))) - math.log10(int(number.q))
    exponent = math.floor(magnitude)
    return f"{'-' if number < 0 else ''}{10 ** (magnitude - exponent):.3f}e{exponent:+d}"
