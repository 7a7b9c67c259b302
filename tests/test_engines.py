"""SymEngine and pure sympy give identical equations (the trigonometric normal form is unique)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import SPECS

SCRIPT = """
import sys
from lagrangegen.algebra import ENGINE_NAME
from lagrangegen.derive import derive
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
print(ENGINE_NAME)
for path in sys.argv[1:]:
    eq = derive(build_model(load_spec(path)))
    for name in "DCGFB":
        print(path, name, [str(e) for e in getattr(eq, name)])
"""


def equations_with(engine: str, specs) -> list[str]:
    result = subprocess.run([sys.executable, "-c", SCRIPT, *map(str, specs)], capture_output=True, text=True,
                            env=dict(os.environ, LAGRANGEGEN_ENGINE=engine), check=True)
    lines = result.stdout.splitlines()
    assert lines[0] == engine
    return lines[1:]


def test_sympy_and_symengine_give_the_same_equations():
    pytest.importorskip("symengine")
    specs = [SPECS / f"{name}.yaml" for name in ("two_link_planar", "spherical_pendulum", "single_link_gearbox",
                                                  "scara", "flexible_joint")]
    assert equations_with("sympy", specs) == equations_with("symengine", specs)
