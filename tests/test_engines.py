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
from lagrangegen.derivation import derive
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


def test_code_generated_with_pure_sympy_agrees(tmp_path):
    """The CSE and naming of emit/code.py run in either engine; the code computes the same."""
    import numpy as np

    from generated import close, import_python, load_module
    from conftest import equations_of
    spec = SPECS / "spherical_pendulum.yaml"
    folder = tmp_path / "sympy"
    subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(spec), "--format", "python",
                    "--output", f"{folder}/"], env=dict(os.environ, LAGRANGEGEN_ENGINE="sympy"), check=True)
    pure = load_module(folder / "spherical_pendulum.py", "pure_sympy_module")
    ours = import_python(equations_of(spec), tmp_path)
    q, qd, qdd = np.random.default_rng(2).uniform(-2, 2, (3, 2))
    assert close(pure.inverse_dynamics(q, qd, qdd), ours.inverse_dynamics(q, qd, qdd))
    assert close(pure.forward_dynamics(q, qd, np.zeros(0)), ours.forward_dynamics(q, qd, np.zeros(0)))


RECURSIVE = """
import sys
from lagrangegen.derivation import derive
from lagrangegen.emit.python import render_python
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
equations = derive(build_model(load_spec(sys.argv[1]), expanded=False))
open(sys.argv[2], "w").write(render_python(equations))
"""


@pytest.mark.parametrize("name", ["arm3_symbolic", "spherical_pendulum"])
def test_recursive_formulation_in_pure_sympy_agrees(name, tmp_path):
    """The recursive formulation (derive, CSE, printing) in pure sympy computes what it computes
    with SymEngine."""
    import numpy as np

    from generated import close, load_module
    modules = []
    for engine in ("sympy", "symengine"):
        target = tmp_path / f"{name}_{engine}.py"
        subprocess.run([sys.executable, "-c", RECURSIVE, str(SPECS / f"{name}.yaml"), str(target)],
                       env=dict(os.environ, LAGRANGEGEN_ENGINE=engine), check=True)
        modules.append(load_module(target, f"recursive_{engine}_{name}"))
    pure, fast = modules
    params = {key: 1.0 + 0.1 * i for i, key in enumerate(pure.PARAMETERS)}
    n = len(pure.COORDINATES)
    q, qd, qdd = np.random.default_rng(5).uniform(-2, 2, (3, n))
    for function in ("D", "G"):
        assert close(getattr(pure, function)(q, params), getattr(fast, function)(q, params)), function
    assert close(pure.C(q, qd, params), fast.C(q, qd, params))
    assert close(pure.inverse_dynamics(q, qd, qdd, params), fast.inverse_dynamics(q, qd, qdd, params))
