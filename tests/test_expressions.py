"""The expression parser: what it builds, and a located error for everything it must refuse."""

from __future__ import annotations

import pytest
import sympy as sp

from lagrangegen.errors import Location, SpecError
from lagrangegen.spec.expressions import MAX_DEPTH, MAX_LENGTH, parse_expression
from lagrangegen.spec.schema import Expr

x, y, q1, q2, m = sp.symbols("x y q1 q2 m", real=True)
QD1 = sp.Symbol("q1'", real=True)


class Names:
    symbols = {"x": x, "y": y, "q1": q1, "q2": q2, "m": m}

    def value(self, name, where):
        if name not in self.symbols:
            raise SpecError(where, f"undefined name {name!r}")
        return self.symbols[name]

    def time_derivative(self, name, where):
        if name != "q1":
            raise SpecError(where, f"no derivative of {name!r}")
        return QD1


def parse(text: str) -> sp.Expr:
    return parse_expression(Expr(text, Location("s.yaml", 3, 10)), Names())


@pytest.mark.parametrize("text, expected", [
    ("x + y", x + y),
    ("-x**2/2", -x**2 / 2),
    ("0.5*m", sp.Rational(1, 2) * m),
    ("1e-3", sp.Rational(1, 1000)),
    ("pi/2", sp.pi / 2),
    ("atan2(y, x)", sp.atan2(y, x)),
    ("sqrt(abs(x)) + sign(y)", sp.sqrt(sp.Abs(x)) + sp.sign(y)),
    ("exp(log(m))", m),
    ("sin(q1 + q2)*cos(q1)", sp.sin(q1 + q2) * sp.cos(q1)),
    ("m/2*dot(q1)**2", m * QD1**2 / 2),
    ("tan(x) + asin(x) + acos(x) + atan(x) + sinh(x) + cosh(x) + tanh(x)",
     sp.tan(x) + sp.asin(x) + sp.acos(x) + sp.atan(x) + sp.sinh(x) + sp.cosh(x) + sp.tanh(x)),
    ("  +x ", x),
    ("7", sp.Integer(7)),
])
def test_builds_sympy_objects(text, expected):
    assert parse(text) == expected


@pytest.mark.parametrize("text, message, column", [
    ("__import__('os').system('ls')", "only the functions of the expression language", 10),
    ("x.real", "attribute access", 10),
    ("x[0]", "subscripts", 10),
    ("lambda: 1", "lambda", 10),
    ("x < 1", "comparisons", 10),
    ("'abc'", "strings", 10),
    ("open('f')", "unknown function 'open'", 10),
    ("eval('1')", "unknown function 'eval'", 10),
    ("x if y else m", "conditional", 10),
    ("[x, y]", "lists", 10),
    ("(x, y)", "tuples", 10),
    ("x ^ 2", "use ** for powers", 10),
    ("x // 2", "'//'", 10),
    ("not x", "'not'", 10),
    ("x and y", "'and'/'or'", 10),
    ("q1 + bogus", "undefined name 'bogus'", 15),
    ("sin + 1", "'sin' is a function", 10),
    ("sin(x, y)", "takes 1 argument", 10),
    ("atan2(x)", "takes 2 arguments", 10),
    ("sin(x=1)", "no keyword arguments", 10),
    ("sin(*x)", "unpacking", 14),
    ("x**100000", "exponent 100000 is too large", 13),
    ("2**2**2**2**2", "too large", 13),
    ("dot(x + 1)", "dot() takes one name", 10),
    ("dot(m)", "no derivative of 'm'", 14),
    ("1/0", "division by zero", 10),
    ("log(0)", "undefined", 10),
    ("x + * 2", "cannot read the expression", 14),
    ("x +", "cannot read the expression", 10),
    ("f'{x}'", "f-strings", 10),
    ("(y := 1)", "assignment expressions", 11),
    ("x @ y", "'@'", 10),
    ("True", "constant True", 10),
])
def test_refuses_with_located_message(text, message, column):
    with pytest.raises(SpecError) as error:
        parse(text)
    assert message in error.value.message
    assert (error.value.where.file, error.value.where.line) == ("s.yaml", 3)
    assert error.value.where.column == column


def test_refuses_overlong_and_overdeep_expressions():
    with pytest.raises(SpecError, match="characters long"):
        parse("x + " * (MAX_LENGTH // 4) + "x")
    with pytest.raises(SpecError, match="nested"):
        parse("sin(" * (MAX_DEPTH + 5) + "x" + ")" * (MAX_DEPTH + 5))
    with pytest.raises(SpecError):
        parse("(" * 300 + "x" + ")" * 300)  # Python's own parser limit, still a SpecError


def test_a_long_sum_is_its_terms_added_and_as_deep_as_it_is_long():
    """A sum nested nearly MAX_DEPTH deep is one sum (built at once, not two at a time), equal to
    its terms added in turn; past MAX_DEPTH it is refused where the sum begins, as any nesting is."""
    terms = [x, q1 * m, sp.Rational(1, 3), y**2, -x, 2 * sp.sin(q2)]
    texts = ["x", "q1*m", "1/3", "y**2", "(-x)", "2*sin(q2)"]
    expected, text = terms[0], texts[0]
    for k in range(1, MAX_DEPTH - 2):  # (sin(q2) in 2*sin(q2): two levels more)
        term, written = terms[k % len(terms)], texts[k % len(texts)]
        expected, text = (expected - term, f"{text} - {written}") if k % 3 else (expected + term, f"{text} + {written}")
    assert parse(text) == expected
    with pytest.raises(SpecError, match=f"nested more than {MAX_DEPTH} levels") as error:
        parse(text + " + x" * 5)
    assert error.value.where.column == 10
