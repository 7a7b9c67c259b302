"""The LaTeX compiles with pdflatex, standalone and as a fragment, and uses textbook notation."""

from __future__ import annotations

import subprocess

import pytest

from conftest import SPECS_BUT_PANDA, SPECS, equations_of, require_tool
from lagrangegen.emit.escape import latex_text
from lagrangegen.emit.latex import _dotted, _lines, _Printer, LINE_WIDTH, _visible_width, render_latex

MINIMAL_DOCUMENT = "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\begin{{document}}\n\\input{{{name}}}\n\\end{{document}}\n"


def pdflatex(folder, name):
    result = subprocess.run([require_tool("pdflatex"), "-halt-on-error", "-interaction=nonstopmode", name],
                            cwd=folder, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-3000:]
    assert (folder / name).with_suffix(".pdf").exists()


@pytest.mark.parametrize("path", SPECS_BUT_PANDA, ids=lambda p: p.stem)
def test_latex_compiles_standalone_and_as_fragment(path, tmp_path):
    eq = equations_of(path)
    name = eq.model.name
    (tmp_path / f"{name}_doc.tex").write_text(render_latex(eq, standalone=True))
    pdflatex(tmp_path, f"{name}_doc.tex")
    (tmp_path / f"{name}.tex").write_text(render_latex(eq))
    (tmp_path / "notes.tex").write_text(MINIMAL_DOCUMENT.format(name=name))
    pdflatex(tmp_path, "notes.tex")


def test_two_link_arm_reads_like_the_textbook():
    text = render_latex(equations_of(SPECS / "two_link_planar.yaml"))
    assert (r"d_{11} &= I_{1} + I_{2} + l_{c1}^{2} m_{1} + m_{2} \left(l_{1}^{2} + 2 l_{1} l_{c2} \cos {q_{2}}"
            r" + l_{c2}^{2}\right)") in text
    assert r"d_{12} = d_{21} &= I_{2} + m_{2} \left(l_{1} l_{c2} \cos {q_{2}} + l_{c2}^{2}\right)" in text
    assert r"c_{12} &= - l_{1} l_{c2} m_{2} \left(\dot{q}_{1} + \dot{q}_{2}\right) \sin {q_{2}}" in text
    assert r"D(q)\,\ddot{q} + C(q,\dot{q})\,\dot{q} + G(q) + F(q,\dot{q}) = B(q)\,u" in text
    assert r"\begin{document}" not in text


def test_greek_names_and_dots():
    assert _dotted("theta_m", 1) == r"\dot{\theta}_{m}"
    assert _dotted("q1", 2) == r"\ddot{q}_{1}"
    text = render_latex(equations_of(SPECS / "single_link_gearbox.yaml"))
    assert r"\dot{\theta}_{m}" in text and r"\sin{\left(\frac{\theta_{m}}{n} \right)}" in text


def test_long_entries_are_broken_between_terms():
    import sympy as sp
    symbols = sp.symbols("a0:30", real=True)
    long_sum = sum(s * sp.cos(s) for s in symbols)
    lines = _lines(_Printer({}), long_sum)
    assert len(lines) > 3
    assert all(_visible_width(line) <= LINE_WIDTH + 20 for line in lines)
    assert " ".join(lines).count("+") == 29


def test_description_text_cannot_inject_latex():
    assert latex_text(r"\input{/etc/passwd} $x$ 50% a_b") == r"\textbackslash{}input\{/etc/passwd\} \$x\$ 50\% a\_b"
