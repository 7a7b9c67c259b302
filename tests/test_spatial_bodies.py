"""Spatial bodies: the three ways of giving an orientation agree, and the kinetic energy matches
an independent computation of omega from R^T dR/dt."""

from __future__ import annotations

import sympy as sp

from conftest import equations_of
from test_lecture_examples import assert_equal

HEAD = """
name: tumbling_body
coordinates: [a, b, c]
parameters: {m: 2.0, r: 0.3, Ixx: 0.1, Iyy: 0.2, Izz: 0.3, Ixy: 0.01, Ixz: -0.02, Iyz: 0.03, g: 9.81}
gravity: [0, 0, -g]
bodies:
  body:
    mass: m
    com: [r*cos(a), r*sin(a), r*b]
"""
SEQUENCE = HEAD + "    rotation: [[z, a], [y, b], [x, c]]\n"
MATRIX = HEAD + """    rotation:
      - [cos(a)*cos(b), cos(a)*sin(b)*sin(c) - sin(a)*cos(c), cos(a)*sin(b)*cos(c) + sin(a)*sin(c)]
      - [sin(a)*cos(b), sin(a)*sin(b)*sin(c) + cos(a)*cos(c), sin(a)*sin(b)*cos(c) - cos(a)*sin(c)]
      - [-sin(b), cos(b)*sin(c), cos(b)*cos(c)]
"""
INERTIA_6 = "    inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]\n"
INERTIA_3X3 = "    inertia: [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]\n"


def test_rotation_list_and_matrix_and_inertia_forms_agree(write_spec):
    reference = equations_of(write_spec(SEQUENCE + INERTIA_6, "a.yaml"))
    for text in (MATRIX + INERTIA_6, SEQUENCE + INERTIA_3X3, MATRIX + INERTIA_3X3):
        other = equations_of(write_spec(text, "b.yaml"))
        for name in "DCGFB":
            assert_equal(getattr(other, name), getattr(reference, name), name)


def test_kinetic_energy_matches_omega_from_rotation_matrix(write_spec):
    eq = equations_of(write_spec(SEQUENCE + INERTIA_6))
    a, b, c, m, r, Ixx, Iyy, Izz, Ixy, Ixz, Iyz = sp.symbols("a b c m r Ixx Iyy Izz Ixy Ixz Iyz", real=True)
    t = sp.Symbol("t")
    angles = [sp.Function(n)(t) for n in "abc"]
    Rz = sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])
    Ry = sp.Matrix([[sp.cos(b), 0, sp.sin(b)], [0, 1, 0], [-sp.sin(b), 0, sp.cos(b)]])
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(c), -sp.sin(c)], [0, sp.sin(c), sp.cos(c)]])
    timed = dict(zip((a, b, c), angles))
    R = (Rz * Ry * Rx).subs(timed)
    W = sp.simplify(R.T * R.diff(t))
    omega = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    inertia = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    com = sp.Matrix([r * sp.cos(a), r * sp.sin(a), r * b]).subs(timed).diff(t)
    T = (m * (com.T * com)[0] + (omega.T * inertia * omega)[0]) / 2
    rates = [sp.Symbol(n + "'", real=True) for n in "abc"]
    plain = {sp.Derivative(f, t): v for f, v in zip(angles, rates)}
    T = T.subs(plain).subs({f: s for f, s in zip(angles, (a, b, c))})
    assert_equal(eq.D, sp.hessian(T, rates), "D")
