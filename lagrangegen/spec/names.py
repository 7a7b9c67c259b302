"""Which names a description may declare.

A declared name becomes a sympy symbol, a Python identifier, a C struct field and a LaTeX symbol,
so it must be an identifier that none of those languages reserves.
"""

from __future__ import annotations

import keyword
import re

IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")

# The functions of the expression language, with their number of arguments.
FUNCTION_ARITY = {
    "sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2,
    "sinh": 1, "cosh": 1, "tanh": 1, "exp": 1, "log": 1, "sqrt": 1, "abs": 1, "sign": 1,
}
# t is time: in simulate's --input, in the CSV's first column, in constraints that move with time
EXPRESSION_WORDS = set(FUNCTION_ARITY) | {"pi", "dot", "t"}

C_KEYWORDS = set("""
auto break case char const continue default do double else enum extern float for goto if inline
int long register restrict return short signed sizeof static struct switch typedef union unsigned
void volatile while bool true false
""".split())

CPP_KEYWORDS = set("""
alignas alignof and and_eq asm bitand bitor catch char8_t char16_t char32_t class compl concept
const_cast consteval constexpr constinit co_await co_return co_yield decltype delete dynamic_cast
explicit export friend mutable namespace new noexcept not not_eq nullptr operator or or_eq private
protected public reinterpret_cast requires static_assert static_cast template this thread_local
throw try typeid typename using virtual wchar_t xor xor_eq
""".split())

PYTHON_KEYWORDS = set(keyword.kwlist) | set(keyword.softkwlist)

# Macros of <math.h>, which the generated C includes: a variable of that name would not compile.
C_MATH_MACROS = set("""
NAN INFINITY HUGE_VAL HUGE_VALF HUGE_VALL isnan isinf isfinite isnormal signbit fpclassify
isgreater isgreaterequal isless islessequal islessgreater isunordered math_errhandling MATH_ERRNO
MATH_ERREXCEPT FP_NAN FP_INFINITE FP_ZERO FP_SUBNORMAL FP_NORMAL FP_FAST_FMA FP_FAST_FMAF
FP_FAST_FMAL FP_ILOGB0 FP_ILOGBNAN M_E M_LOG2E M_LOG10E M_LN2 M_LN10 M_PI M_PI_2 M_PI_4 M_1_PI
M_2_PI M_2_SQRTPI M_SQRT2 M_SQRT1_2
""".split())

RESERVED = EXPRESSION_WORDS | C_KEYWORDS | CPP_KEYWORDS | PYTHON_KEYWORDS | C_MATH_MACROS


def system_name_problem(text: str) -> str | None:
    """Why `text` cannot name a system (the Python module NAME.py, the C files NAME.h and NAME.c
    and the prefix NAME_ of the C identifiers), or None when it can."""
    from lagrangegen import reserved

    if text in reserved.PYTHON_MODULE_NAMES:
        return f"{text!r} is the name of a Python module: the generated {text}.py would shadow it"
    if text in reserved.C_HEADER_NAMES:
        return f"{text!r} is the name of a C or POSIX header: {text}.h would shadow <{text}.h>"
    for identifier in [f"{text}_{n}" for n in reserved.ROUTINE_NAMES + reserved.C_FILE_SCOPE] + list(reserved.header_macros(text)):
        if identifier in reserved.c_macros():
            return f"the generated C would declare {identifier}, which system headers define as a macro"
    return None


def name_problem(text: str) -> str | None:
    """Why `text` cannot be a declared name, or None when it can."""
    if not IDENTIFIER.match(text):
        return (f"{text!r} is not a valid name: use a letter, then letters, digits or '_'")
    if text == "t":
        return "'t' is time (in --input expressions, the CSV of simulate, constraints that move) and cannot be declared"
    if text in EXPRESSION_WORDS:
        return f"{text!r} is a word of the expression language and cannot be declared"
    if text in RESERVED:
        return f"{text!r} is a reserved word of C, C++ or Python (or a <math.h> macro) and cannot be a name"
    return None
