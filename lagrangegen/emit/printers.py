"""sympy code printers for the generated Python and C: they own the maths of one expression
(numbers, powers, functions); the templates own everything around it."""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

_SMALL_POWER = 4  # x**k up to this is written as products in C


class PythonPrinter(NumPyPrinter):
    """numpy code with `np.` as the module name; 1/x rather than x**(-1.0)."""

    def _module_format(self, fqn, register=True):
        if fqn.startswith("numpy."):
            return "np." + fqn[len("numpy."):]
        return super()._module_format(fqn, register)

    def _print_Pow(self, expr, rational=False):
        base, exponent = expr.as_base_exp()
        if exponent.is_Integer and exponent < 0:
            return f"1/{self.parenthesize(base ** -exponent, 49)}"
        return super()._print_Pow(expr, rational)


class CPrinter(C99CodePrinter):
    """C99 with <math.h> only: small powers as products, pi as a literal (M_PI is not C99)."""

    def _print_Pow(self, expr):
        base, exponent = expr.as_base_exp()
        if exponent.is_Integer and 2 <= abs(exponent) <= _SMALL_POWER:
            # parenthesized: the Mul printer puts a power after '/' as it stands
            product = "(" + "*".join([self.parenthesize(base, 50)] * abs(int(exponent))) + ")"
            return product if exponent > 0 else f"1.0/{product}"
        if exponent == -1:
            return f"1.0/{self.parenthesize(base, 50)}"
        return super()._print_Pow(expr)

    def _print_Pi(self, expr):
        return "3.14159265358979323846"

    def _print_Integer(self, expr):
        return f"{int(expr)}.0" if abs(int(expr)) < 2**53 else super()._print_Integer(expr)


# order="none": terms as sympy stores them (a deterministic order), without sorting each sum again.
_PYTHON = PythonPrinter({"fully_qualified_modules": True, "order": "none"})
_C = CPrinter({"order": "none"})


def python_code(expr: sp.Expr) -> str:
    return _PYTHON.doprint(expr)


def c_code(expr: sp.Expr) -> str:
    return _C.doprint(expr)
