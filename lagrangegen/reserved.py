"""The identifiers generated code cannot leave to chance: the macros of C compilers and system
headers, Python's builtins, and the names the templates use themselves.

Declared names meet them in the generated code: as C struct fields (kept as declared, but
shielded from a macro of the same name), as locals of the generated functions (renamed with a
trailing underscore where they would collide), and in the file names (`NAME.py`, `NAME.h`),
which must not shadow a module or header that the generated code or its users include.

`c_macros.txt` lists the macros gcc and g++ define with the C99/C11 standard headers, the POSIX
headers and common C++ headers included (in strict and GNU modes), plus some notorious ones of
Windows headers; a name followed by "(" is a function-like macro. Refresh it with
`python -m lagrangegen.reserved > lagrangegen/c_macros.txt` (tests/test_names_in_code.py checks
it against the compiler at hand).
"""

from __future__ import annotations

import builtins
import re
import subprocess
import sys
from functools import lru_cache

from lagrangegen.emit.functions import DERIVATIVE_FUNCTIONS, FUNCTIONS, REGRESSOR_FUNCTIONS
from pathlib import Path

C_HEADERS = """
assert complex ctype errno fenv float inttypes iso646 limits locale math setjmp signal stdalign
stdarg stdatomic stdbool stddef stdint stdio stdlib stdnoreturn string tgmath threads time uchar
wchar wctype
""".split()
POSIX_HEADERS = """
aio arpa/inet cpio dirent dlfcn fcntl fmtmsg fnmatch ftw glob grp iconv langinfo libgen monetary
mqueue net/if netdb netinet/in netinet/tcp nl_types poll pthread pwd regex sched search semaphore
spawn strings sys/ipc sys/mman sys/msg sys/resource sys/select sys/sem sys/shm sys/socket sys/stat
sys/statvfs sys/time sys/times sys/types sys/uio sys/un sys/utsname sys/wait syslog tar termios
ulimit unistd utime utmpx wordexp
""".split()
CPP_HEADERS = "cmath cstdlib cstdio iostream string vector algorithm complex atomic thread chrono functional memory".split()
# Object-like macros of Windows headers that are ordinary words elsewhere.
WINDOWS_MACROS = "near far small hyper pascal cdecl interface IN OUT OPTIONAL CONST VOID TRUE FALSE ERROR DELETE".split()

# The generated functions, in this order in both backends (emit/functions.py).
ROUTINE_NAMES = tuple(f.name for f in FUNCTIONS + REGRESSOR_FUNCTIONS + DERIVATIVE_FUNCTIONS)  # (and each frame's three)
# What the C file declares at file scope besides the routines, after the prefix NAME_.
C_FILE_SCOPE = ("params", "default_params", "ldlt_solve", "ldlt_factor", "ldlt_substitute",
                # compact code's (templates/c/compact.c.j2)
                "link", "links", "gravity", "fill_links", "fill_gravity", "cross", "place_links", "twist_in_link",
                "add_force_in_parent", "inertia_times", "motion_cross", "force_cross", "pair", "joint_twist",
                "add_inertia_in_parent", "tree_inertia", "tree_forces", "add_articulated_in_parent",
                "tree_accelerations", "tree_rest_G", "tree_rest_tau", "tree_rest_rhs")

# The functions the generated C calls (emit/printers.py): a local of that name would hide one.
C_FUNCTIONS_CALLED = "sin cos tan asin acos atan atan2 sinh cosh tanh exp log sqrt fabs pow".split()

# Eigen 3's macros (with <unsupported/Eigen/AutoDiff>), which the generated C++ includes: all named
# EIGEN_..., none ending in an underscore, and these.
EIGEN_OTHER_MACROS = frozenset("""
BF16_PACKET_FUNCTION F16_PACKET_FUNCTION ei_declare_aligned_stack_constructed_variable
ei_declare_local_nested_eval eigen_assert eigen_internal_assert eigen_plain_assert vec2d_duplane
vec2d_swizzle1 vec2d_swizzle2 vec4f_duplane vec4f_swizzle1 vec4f_swizzle2 vec4i_swizzle1 vec4i_swizzle2
""".split())


def eigen_macro(name: str) -> bool:
    """Whether Eigen's headers define a macro of this name (a trailing underscore clears it)."""
    return (name.startswith("EIGEN_") and not name.endswith("_")) or name in EIGEN_OTHER_MACROS


# MATLAB's and Octave's keywords: no local nor struct field may be one.
MATLAB_KEYWORDS = frozenset("""
break case catch classdef continue else elseif end for function global if otherwise parfor
persistent return spmd switch try while do until unwind_protect unwind_protect_cleanup
end_try_catch end_unwind_protect endfor endfunction endif endswitch endwhile
""".split())
# With the built-in names a local would hide from the generated functions or surprise a reader
# with (i, j: the imaginary unit; pi, e, eps, Inf, NaN).
MATLAB_RESERVED = MATLAB_KEYWORDS | frozenset("""
i j I J pi e eps Inf inf NaN nan NA true false ans zeros ones eye size numel isstruct isfield
struct error nargin nargout abs sign sin cos tan asin acos atan atan2 sinh cosh tanh exp log sqrt
power mtimes disp
""".split())


@lru_cache(maxsize=1)
def _macro_lines() -> tuple[str, ...]:
    return tuple((Path(__file__).with_name("c_macros.txt")).read_text().split())


@lru_cache(maxsize=1)
def c_object_macros() -> frozenset[str]:
    """Macros that replace a bare identifier: no struct field or variable may be named so."""
    return frozenset(m for m in _macro_lines() if not m.endswith("("))


@lru_cache(maxsize=1)
def c_macros() -> frozenset[str]:
    """Every macro name, function-like ones included."""
    return frozenset(m.rstrip("(") for m in _macro_lines())


# Headers and modules a generated file must not be named like: `NAME.h` beside the source would
# shadow <NAME.h> for a compiler given -I., `NAME.py` would shadow a module numpy imports.
C_HEADER_NAMES = frozenset(h for h in C_HEADERS + POSIX_HEADERS if "/" not in h) | frozenset(CPP_HEADERS)
PYTHON_MODULE_NAMES = frozenset(getattr(sys, "stdlib_module_names", ())) | {"numpy"}

PYTHON_BUILTINS = frozenset(dir(builtins))


@lru_cache(maxsize=1)
def template_identifiers() -> frozenset[str]:
    """Every identifier the code templates write as they stand (their text outside Jinja's tags;
    the words of their comments too, which is harmless)."""
    from lagrangegen.emit.templating import template_folder

    words: set[str] = set()
    for folder in ("python", "c", "cpp", "octave", "casadi"):
        for template in sorted((template_folder() / folder).glob("*.j2")):
            # self-contained functions, their locals their own (compact code's fill functions share
            # theirs with the parameters: links, gravity, k, p, in CODE_NAMES)
            if template.name.startswith(("free_flyer.", "compact.")):
                continue
            literal = re.sub(r"\{\{.*?\}\}|\{%.*?%\}|\{#.*?#\}", " ", template.read_text(), flags=re.S)
            # (a letter after a digit is a number's exponent, 1e-12, or a format's type, .3g: no name)
            words.update(re.findall(r"(?<![0-9])[A-Za-z][A-Za-z0-9_]*", literal))
    return frozenset(words)


def header_macros(prefix: str) -> tuple[str, ...]:
    """The macros the generated header defines (tests/test_names_in_code.py keeps this true)."""
    upper = prefix.upper()
    return (f"{upper}_H", f"{upper}_NQ", f"{upper}_NV", f"{upper}_NU", f"{upper}_NPI", f"{upper}_NBASE")


def _compiler_macros() -> list[str]:
    """The macros gcc and g++ define with all the headers above included, for c_macros.txt."""
    c_source = "".join(f"#include <{h}.h>\n" for h in C_HEADERS + POSIX_HEADERS)
    cpp_source = "".join(f"#include <{h}.h>\n" for h in POSIX_HEADERS) + "".join(f"#include <{h}>\n" for h in CPP_HEADERS)
    found: set[str] = set()
    runs = [("gcc", "c", "-std=gnu11", c_source), ("gcc", "c", "-std=c99", c_source), ("gcc", "c", "-std=c11", c_source),
            ("g++", "c++", "-std=gnu++17", cpp_source), ("g++", "c++", "-std=c++11", cpp_source)]
    for compiler, language, standard, source in runs:
        for flags in ([], ["-D_GNU_SOURCE"]):
            result = subprocess.run([compiler, "-x", language, standard, *flags, "-dM", "-E", "-"], input=source,
                                    capture_output=True, text=True, check=True)
            for line in result.stdout.splitlines():
                match = re.match(r"#define ([A-Za-z][A-Za-z0-9_]*)(\()?", line)
                if match:
                    found.add(match.group(1) + ("(" if match.group(2) else ""))
    return sorted(found)


if __name__ == "__main__":
    print("\n".join(sorted(set(_compiler_macros()) | set(WINDOWS_MACROS))))
