"""The reference systems of the lecture: derived equations equal the lecture's formulas,
compared symbolically entry by entry (simplify(got - expected) == 0)."""

from __future__ import annotations

import sympy as sp

from conftest import SPECS, equations_of
from lagrangegen.emit.readable import readable


def symbols(names: str):
    return sp.symbols(names, real=True)


def velocity(name: str) -> sp.Symbol:
    return sp.Symbol(name + "'", real=True)


def assert_equal(got: sp.Matrix, expected, message: str = ""):
    expected = sp.Matrix(expected)
    assert got.shape == expected.shape, message
    for i in range(got.shape[0]):
        for j in range(got.shape[1]):
            difference = sp.simplify(got[i, j] - expected[i, j])
            assert difference == 0, f"{message}[{i + 1},{j + 1}]: got {got[i, j]}, expected {expected[i, j]}"


def test_spring_mass():
    m, k = symbols("m k")
    eq = equations_of(SPECS / "spring_mass.yaml")
    assert_equal(eq.D, [[m]], "D")
    assert_equal(eq.C, [[0]], "C")
    assert_equal(eq.G, [k * symbols("x")], "G")
    assert_equal(eq.F, [0], "F")
    assert_equal(eq.B, [[1]], "B")


def test_rigid_belt_drive_reflects_inertia_and_damping():
    J_m, J_l, N, B_m, B_l = symbols("J_m J_l N B_m B_l")
    eq = equations_of(SPECS / "belt_drive_rigid.yaml")
    assert_equal(eq.D, [[J_m + J_l / N**2]], "J_eq")
    assert_equal(eq.F, [(B_m + B_l / N**2) * velocity("theta_m")], "B_eq")
    assert_equal(eq.G, [0], "G")
    assert_equal(eq.B, [[1]], "B")


def test_flexible_belt_drive_is_underactuated_with_belt_spring():
    J_m, J_l, r_m, r_l, k, th_m, th_l = symbols("J_m J_l r_m r_l k theta_m theta_l")
    eq = equations_of(SPECS / "belt_drive_flexible.yaml")
    x = r_m * th_m - r_l * th_l
    V = k * x**2 / 2
    assert_equal(eq.D, [[J_m, 0], [0, J_l]], "D")
    assert_equal(eq.C, sp.zeros(2, 2), "C")
    assert_equal(eq.G, [sp.diff(V, th_m), sp.diff(V, th_l)], "G")
    assert_equal(eq.B, [[1], [0]], "B")


def test_single_link_with_gearbox():
    J_m, J_l, M, g, l, n, B_m, B_l, th = symbols("J_m J_l M g l n B_m B_l theta_m")
    eq = equations_of(SPECS / "single_link_gearbox.yaml")
    J, B, C = J_m + J_l / n**2, B_m + B_l / n**2, M * g * l / n
    assert_equal(eq.D, [[J]], "J")
    assert_equal(eq.F, [B * velocity("theta_m")], "B")
    assert_equal(eq.G, [C * sp.sin(th / n)], "C sin(theta_m / n)")
    assert_equal(eq.B, [[1]], "input")


def test_two_link_planar_arm():
    m1, m2, l1, lc1, lc2, I1, I2, g, q1, q2 = symbols("m1 m2 l1 lc1 lc2 I1 I2 g q1 q2")
    qd1, qd2 = velocity("q1"), velocity("q2")
    eq = equations_of(SPECS / "two_link_planar.yaml")
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)) + I1 + I2
    d12 = m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2
    d22 = m2 * lc2**2 + I2
    h = -m2 * l1 * lc2 * sp.sin(q2)
    assert_equal(eq.D, [[d11, d12], [d12, d22]], "D")
    assert_equal(eq.C, [[h * qd2, h * qd1 + h * qd2], [-h * qd1, 0]], "C")
    assert_equal(eq.G, [(m1 * lc1 + m2 * l1) * g * sp.cos(q1) + m2 * lc2 * g * sp.cos(q1 + q2),
                        m2 * lc2 * g * sp.cos(q1 + q2)], "G")
    assert_equal(eq.B, sp.eye(2), "B")
    assert not any(entry.has(q1) for entry in eq.D), "D must not depend on q1"


def test_two_link_planar_arm_reads_as_in_the_textbook():
    """Not only equal: the readable D is the textbook's expression, term for term."""
    m1, m2, l1, lc1, lc2, I1, I2, q2 = symbols("m1 m2 l1 lc1 lc2 I1 I2 q2")
    eq = equations_of(SPECS / "two_link_planar.yaml")
    shown = eq.D.applyfunc(lambda e: readable(e, eq.model.masses, eq.model.velocities))
    assert shown[0, 0] == m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)) + I1 + I2
    assert shown[0, 1] == m2 * (lc2**2 + l1 * lc2 * sp.cos(q2)) + I2
    assert shown[1, 1] == m2 * lc2**2 + I2
    h = -m2 * l1 * lc2 * sp.sin(q2)
    C = eq.C.applyfunc(lambda e: readable(e, eq.model.masses, eq.model.velocities))
    assert C[0, 1] == h * (velocity("q1") + velocity("q2"))
