"""The same description gives byte-identical files, whatever the hash seed."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import SPECS

SCRIPT = """
import hashlib, sys
from lagrangegen.cli import _render, Format
from lagrangegen.derivation import derive
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
for path in sys.argv[1:]:
    equations = derive(build_model(load_spec(path)))
    for format in Format:
        for name, text in sorted(_render(equations, format, False).items()):
            print(name, hashlib.sha256(text.encode()).hexdigest())
"""


def test_output_does_not_depend_on_the_hash_seed():
    specs = [str(SPECS / n) for n in ("two_link_planar.yaml", "spherical_pendulum.yaml", "cart_pole.yaml")]
    runs = []
    for seed in ("1", "12345"):
        result = subprocess.run([sys.executable, "-c", SCRIPT, *specs], capture_output=True, text=True,
                                env=dict(os.environ, PYTHONHASHSEED=seed), check=True)
        runs.append(result.stdout)
    assert runs[0] == runs[1]
    names = [line.split()[0] for line in runs[0].splitlines()]
    for suffix in (".txt", ".tex", ".h", ".c", ".hpp", "_D.m", "_casadi.py"):  # every format, each spec
        assert sum(name.endswith(suffix) for name in names) == 3, suffix
    assert sum(name.endswith(".py") for name in names) == 6  # the Python module and the CasADi one
