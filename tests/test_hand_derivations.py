"""Systems beyond the lecture, against hand derivations."""

from __future__ import annotations

import sympy as sp

from conftest import SPECS, equations_of
from test_lecture_examples import assert_equal, symbols, velocity


def test_double_pendulum():
    m1, m2, l1, l2, g, t1, t2 = symbols("m1 m2 l1 l2 g theta1 theta2")
    eq = equations_of(SPECS / "double_pendulum.yaml")
    c = m2 * l1 * l2 * sp.cos(t1 - t2)
    s = m2 * l1 * l2 * sp.sin(t1 - t2)
    assert_equal(eq.D, [[(m1 + m2) * l1**2, c], [c, m2 * l2**2]], "D")
    assert_equal(eq.C, [[0, s * velocity("theta2")], [-s * velocity("theta1"), 0]], "C")
    assert_equal(eq.G, [(m1 + m2) * g * l1 * sp.sin(t1), m2 * g * l2 * sp.sin(t2)], "G")
    assert eq.B.shape == (2, 0)


def test_cart_pole():
    M, m, l, I, b, g, th = symbols("M m l I b g theta")
    eq = equations_of(SPECS / "cart_pole.yaml")
    assert_equal(eq.D, [[M + m, m * l * sp.cos(th)], [m * l * sp.cos(th), m * l**2 + I]], "D")
    assert_equal(eq.C, [[0, -m * l * sp.sin(th) * velocity("theta")], [0, 0]], "C")
    assert_equal(eq.G, [0, -m * g * l * sp.sin(th)], "G")
    assert_equal(eq.F, [b * velocity("x"), 0], "F")
    assert_equal(eq.B, [[1], [0]], "B")


def test_spherical_pendulum():
    """omega_body = (-sin(theta) phi', theta', cos(theta) phi') for R = Rz(phi) Ry(theta)."""
    m, l, Ixx, Iyy, Izz, g, th = symbols("m l Ixx Iyy Izz g theta")
    eq = equations_of(SPECS / "spherical_pendulum.yaml")
    d22 = (m * l**2 + Ixx) * sp.sin(th)**2 + Izz * sp.cos(th)**2
    assert_equal(eq.D, [[m * l**2 + Iyy, 0], [0, d22]], "D")
    assert_equal(eq.G, [m * g * l * sp.sin(th), 0], "G")
    # C from Christoffel symbols of this D, by hand: dd22/dtheta = 2 k sin cos, k = m l^2 + Ixx - Izz
    k = m * l**2 + Ixx - Izz
    th_d, ph_d = velocity("theta"), velocity("phi")
    sc = sp.sin(th) * sp.cos(th)
    assert_equal(eq.C, [[0, -k * sc * ph_d], [k * sc * ph_d, k * sc * th_d]], "C")


def test_dampers_with_coulomb_friction(write_spec):
    """A damper's dry friction fc sign(rate) acts along its rate: F_k gains fc sign(r') dr'/dq'_k
    (issue 12, deliverable 6), smoothed as fc tanh(r'/eps) where asked."""
    from lagrangegen.derivation import derive
    from lagrangegen.model import build_model
    from lagrangegen.spec import load_spec
    fc, b, r, eps = symbols("fc b r eps")
    eq = derive(build_model(load_spec(write_spec("""
        name: dry
        coordinates: [x, th]
        parameters: {m: 1.0, fc: 0.4, b: 0.1, r: 0.5, eps: 0.01}
        bodies:
          cart: {mass: m, com: [x, 0]}
        dampers:
          - {on: x, coulomb: fc}
          - {on: r*th, coefficient: b, coulomb: fc, coulomb_smoothing: eps}
        kinetic: [m/2*dot(th)**2]
    """))))
    x_d, th_d = velocity("x"), velocity("th")
    assert_equal(eq.F, [fc * sp.sign(x_d), r * (b * r * th_d + fc * sp.tanh(r * th_d / eps))], "F")
