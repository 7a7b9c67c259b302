"""Helpers for the tests of generated code: write, import, compile and load it."""

from __future__ import annotations

import ctypes
import itertools
import importlib.util
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np
import sympy as sp

from lagrangegen.emit.c import render_c
from lagrangegen.emit.python import render_python

_LIBRARIES = itertools.count()
C_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror"]
# CModel compiles without optimization: the values are the point, and gcc -O2 of a large function
# takes 20 times as long (a general 18-joint chain's D and forward dynamics: 25 s against 1.1 s;
# without -ffast-math both give the same doubles). The warning checks compile with C_WARNING_FLAGS:
# at -O2, where gcc's flow analysis adds its warnings.
C_MODEL_OPTIMIZATION = "-O0"
C_WARNING_FLAGS = [*C_FLAGS, "-O2"]
CXX_FLAGS = ["-x", "c++", "-Wall", "-Wextra", "-Werror"]


@lru_cache(maxsize=None)
def python_text(equations) -> str:
    return render_python(equations)  # Equations are immutable: one rendering per session


@lru_cache(maxsize=None)
def c_files(equations) -> dict[str, str]:
    return render_c(equations)


def import_python(equations, folder: Path):
    path = folder / f"{equations.model.name}.py"
    path.write_text(python_text(equations))
    return load_module(path, f"generated_{equations.model.name}")


def load_module(path: Path, name: str):
    """The Python file at `path`, imported as module `name` (not put in sys.modules)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_c(equations, folder: Path) -> tuple[Path, Path]:
    files = c_files(equations)
    for name, text in files.items():
        (folder / name).write_text(text)
    name = equations.model.name
    return folder / f"{name}.h", folder / f"{name}.c"


class CModel:
    """The generated C, compiled into a shared library and called through ctypes."""

    def __init__(self, equations, folder: Path, extra_flags=(), files: dict[str, str] | None = None):
        """`files`: the C to compile ({name: text}), if not the one render_c writes."""
        if files is None:
            _, source = write_c(equations, folder)
        else:
            for name, text in files.items():
                (folder / name).write_text(text)
            source = folder / f"{equations.model.name}.c"
        # A new file name each time: the loader keeps a loaded library by path, and rewriting a
        # loaded library in place corrupts the process.
        library = folder / f"lib{equations.model.name}_{next(_LIBRARIES)}.so"
        subprocess.run(["gcc", *C_FLAGS, C_MODEL_OPTIMIZATION, "-shared", "-fPIC", *extra_flags, str(source),
                        "-o", str(library)], check=True, capture_output=True, text=True)
        self.lib = ctypes.CDLL(str(library))
        self.prefix = equations.model.name
        self.n = len(equations.model.coordinates)
        self.m = len(equations.model.inputs)
        fields = [(p.symbol.name, ctypes.c_double) for p in equations.model.parameters] or [("no_parameters", ctypes.c_double)]
        self.Params = type("Params", (ctypes.Structure,), {"_fields_": fields})

    def params(self, values: dict | None = None):
        p = self.Params()
        getattr(self.lib, f"{self.prefix}_default_params")(ctypes.byref(p))
        for key, value in (values or {}).items():
            setattr(p, key, value)
        return p

    def outputs(self, function: str, arguments, sizes, params) -> tuple[int, list[np.ndarray]]:
        """(status, outputs) of NAME_function(arguments..., &params, outputs...): each output an
        array of its size (NULL for 0), NaN before the call, so an entry the function leaves unset
        fails a test. A float argument is passed as a double (the time t), the rest as arrays."""
        pointer = lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        arrays = [a if isinstance(a, float) else np.ascontiguousarray(a, dtype=float) for a in arguments]
        inputs = [ctypes.c_double(a) if isinstance(a, float) else pointer(a) for a in arrays]
        results = [np.full(size, np.nan) for size in sizes]
        status = getattr(self.lib, f"{self.prefix}_{function}")(*inputs, ctypes.byref(params),
                                                               *[pointer(r) if r.size else None for r in results])
        return status, results

    def call(self, function: str, arguments, size: int, params):
        status, (out,) = self.outputs(function, arguments, (size,), params)
        return status, out

    def DCG(self, q, qd, params):
        """D (n x n), C (n x n), G (n) from the one call NAME_DCG."""
        n = len(q)
        _, (D, C, G) = self.outputs("DCG", [q, qd], (n * n, n * n, n), params)
        return D.reshape(n, n), C.reshape(n, n), G


def reference_functions(equations, values: dict):
    """The symbolic result, lambdified here independently of the generated code."""
    model = equations.model
    q, qd = model.coordinates, model.velocities
    fix = lambda M: sp.Matrix(M).xreplace({s: sp.Float(v) for s, v in values.items()})
    return {
        "D": sp.lambdify([q], fix(equations.D), "numpy"),
        "C": sp.lambdify([q, qd], fix(equations.C), "numpy"),
        "G": sp.lambdify([q], fix(equations.G), "numpy"),
        "F": sp.lambdify([q, qd], fix(equations.F), "numpy"),
        "B": sp.lambdify([q], fix(equations.B), "numpy"),
    }


def random_parameters(equations, rng) -> dict:
    return {p.symbol: float(rng.uniform(0.5, 2.0)) for p in equations.model.parameters}


def close(a, b, tolerance=1e-10) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= tolerance * np.maximum(1.0, np.abs(b))))
