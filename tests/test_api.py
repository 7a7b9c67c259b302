"""The Python API (contract section 7): lagrangegen.derive on a path and on text, its sympy
equations against the lecture's, its code and module, its LaTeX for Jupyter, its errors
(docs/python-api.md runs as written in test_docs)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import lagrangegen
from conftest import SPECS
from lagrangegen.errors import SpecError


def test_derive_gives_the_lecture_equations_as_sympy():
    arm = lagrangegen.derive(SPECS / "two_link_planar.yaml")
    q1, q2 = arm.coordinates
    m1, m2, l1, lc1, lc2, I1, I2, g = (arm.symbols[n] for n in "m1 m2 l1 lc1 lc2 I1 I2 g".split())
    D11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)) + I1 + I2
    assert sp.simplify(arm.D[0, 0] - D11) == 0
    assert sp.simplify(arm.G[1] - m2 * g * lc2 * sp.cos(q1 + q2)) == 0
    assert [u.name for u in arm.inputs] == ["tau1", "tau2"] and len(arm.parameters) == 8


def test_code_module_and_latex(tmp_path):
    arm = lagrangegen.derive(str(SPECS / "two_link_planar.yaml"))
    assert sorted(arm.code("c")) == ["two_link_planar.c", "two_link_planar.h"]
    assert list(arm.code("cpp", functions=["D"])) == ["two_link_planar.hpp"]
    model = arm.module()
    q = np.array([0.3, -0.4])
    D = np.array(arm.D.subs(dict(zip(arm.coordinates, q))).subs(arm.parameters), dtype=float)
    assert np.allclose(model.D(q), D, rtol=1e-12)
    assert "\\begin" in arm._repr_latex_() and "q_{1}" in arm.latex()
    with pytest.raises(ValueError, match="unknown format 'fortran'"):
        arm.code("fortran")


def test_text_and_its_mistakes_are_located():
    pendulum = lagrangegen.derive("name: p\ncoordinates: [theta]\nparameters: {m: 1, l: 1, g: 9.81}\ngravity: [0, -g]\n"
                                  "bodies:\n  bob: {mass: m, com: [l*sin(theta), -l*cos(theta)]}\n")
    (theta,) = pendulum.coordinates
    g, l, m = (pendulum.symbols[n] for n in "glm")
    assert sp.simplify(pendulum.G[0] - g * l * m * sp.sin(theta)) == 0
    with pytest.raises(SpecError, match=r"<text>\.yaml:3:22: .*did you mean 'l'"):
        lagrangegen.derive("name: p\ncoordinates: [theta]\nbodies: {bob: {mass: ll, com: [sin(theta), 0]}}\n"
                           "parameters: {l: 1}\n")
    with pytest.raises(SpecError, match="no such file"):
        lagrangegen.derive("missing.yaml")
