"""A plain `pip install .` into a fresh virtual environment works from another folder: the
templates ship inside the wheel."""

from __future__ import annotations

import subprocess
import sys
import zipfile

from conftest import ROOT, SPECS


def test_wheel_carries_templates_and_runs_elsewhere(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path), str(ROOT)],
                   check=True, capture_output=True)
    (wheel,) = tmp_path.glob("lagrangegen-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "lagrangegen/templates/text/equations.txt.j2" in names
    assert "lagrangegen/c_macros.txt" in names  # read by lagrangegen.reserved for every code format
    # A fresh venv; its dependencies are borrowed from this interpreter to stay offline and fast.
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([python, "-m", "pip", "install", "-q", "--no-deps", "--force-reinstall", str(wheel)],
                   check=True, capture_output=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    result = subprocess.run([venv / "bin" / "lagrangegen", "derive", str(SPECS / "two_link_planar.yaml")],
                            cwd=elsewhere, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "D22 = I2 + lc2^2*m2" in result.stdout
    result = subprocess.run([venv / "bin" / "lagrangegen", "derive", str(SPECS / "two_link_planar.yaml"), "-f", "c",
                             "-o", "out/"], cwd=elsewhere, capture_output=True, text=True)
    assert result.returncode == 0 and (elsewhere / "out" / "two_link_planar.c").exists(), result.stderr
    located = subprocess.run([python, "-c", "import lagrangegen.emit.templating as t; print(t.template_folder())"],
                             cwd=elsewhere, capture_output=True, text=True, check=True)
    assert str(venv) in located.stdout  # the installed copy, not this checkout's
