"""`lagrangegen linearize` (issue 15): A and B about a point, symbolically, against hand
derivations (the cart-pole about upright, the inverted double pendulum) and, numerically,
against central differences of the generated forward dynamics."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import ALL_SPECS, SPECS, code_equations_of
from generated import import_python
from lagrangegen.derivation import derive_for_people
from lagrangegen.linearize import LINEARIZE_UP_TO, linearized
from lagrangegen.spec import load_spec


def _symbols(equations, *names):
    by_name = {p.symbol.name: p.symbol for p in equations.model.parameters}
    return [by_name[n] for n in names]


def test_the_cart_pole_about_upright_as_a_textbook_has_it():
    """D0 = [[M + m, m l], [m l, I + m l^2]] at theta = 0; dG/dtheta = -m g l; F = b x'."""
    eq = derive_for_people(load_spec(SPECS / "cart_pole.yaml"))
    A, B, *_ = linearized(eq, "theta=0, x=0")
    M, m, l, I, b, g = _symbols(eq, "M", "m", "l", "I", "b", "g")
    p = I * (M + m) + M * m * l**2  # det D0
    expected_A = sp.Matrix([[0, 0, 1, 0], [0, 0, 0, 1],
                            [0, -m**2 * g * l**2 / p, -(I + m * l**2) * b / p, 0],
                            [0, m * g * l * (M + m) / p, m * l * b / p, 0]])
    expected_B = sp.Matrix([0, 0, (I + m * l**2) / p, -m * l / p])
    assert (A - expected_A).applyfunc(sp.cancel) == sp.zeros(4, 4)
    assert (B - expected_B).applyfunc(sp.cancel) == sp.zeros(4, 1)


def test_the_inverted_double_pendulum():
    """Absolute angles from hanging: upright at pi; A's lower left is D0^-1 diag(g (m1 + m2) l1, g m2 l2)."""
    eq = derive_for_people(load_spec(SPECS / "double_pendulum.yaml"))
    A, B, *_ = linearized(eq, "theta1=pi, theta2=pi")
    m1, m2, l1, l2, g = _symbols(eq, "m1", "m2", "l1", "l2", "g")
    D0 = sp.Matrix([[l1**2 * (m1 + m2), l1 * l2 * m2], [l1 * l2 * m2, l2**2 * m2]])
    stiffness = sp.diag(g * (m1 + m2) * l1, g * m2 * l2)
    assert (A[2:, :2] - D0.inv() * stiffness).applyfunc(sp.cancel) == sp.zeros(2, 2)
    assert A[:2, 2:] == sp.eye(2) and A[2:, 2:] == sp.zeros(2, 2) and B.shape == (4, 0)


@pytest.mark.parametrize("path", [p for p in ALL_SPECS if p.stem not in ("puma560", "panda", "scara", "arm3_symbolic",
                                                                   "two_link_planar", "rx90")],  # (slow: see the note)
                         ids=lambda p: p.stem)
def test_linearize_equals_central_differences_of_forward_dynamics(path, tmp_path):
    eq = derive_for_people(load_spec(path))
    module = import_python(code_equations_of(path), tmp_path)
    n, m = len(eq.model.coordinates), len(eq.model.inputs)
    point = ", ".join(f"{q.name}=pi/{k + 2}" for k, q in enumerate(eq.model.coordinates))
    A, B, *_ = linearized(eq, point)
    values = {p.symbol: p.default for p in eq.model.parameters}
    A, B = (np.array(M.xreplace(values).evalf(), dtype=float).reshape(M.shape) for M in (A, B))
    q0 = np.array([np.pi / (k + 2) for k in range(n)])
    f = lambda x, u: np.concatenate([x[n:], module.forward_dynamics(x[:n], x[n:], u)])
    x0, u0, h = np.concatenate([q0, np.zeros(n)]), np.zeros(m), 1e-6
    numeric_A = np.column_stack([(f(x0 + e, u0) - f(x0 - e, u0)) / (2 * h) for e in h * np.eye(2 * n)])
    assert np.allclose(A, numeric_A, rtol=1e-5, atol=1e-6)
    if m:
        numeric_B = np.column_stack([(f(x0, u0 + e) - f(x0, u0 - e)) / (2 * h) for e in h * np.eye(m)])
        assert np.allclose(B, numeric_B, rtol=1e-5, atol=1e-6)


def test_the_command_and_its_errors(run_cli):
    status, out, _ = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=0")
    assert status == 0 and "  A3,2 = -g*l^2*m^2/(I*M + I*m + M*l^2*m)" in out
    status, out, _ = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=0", "-f", "latex")
    assert status == 0 and r"a_{3,2} &= - \frac{g l^{2} m^{2}}{I M + I m + M l^{2} m}" in out
    for arguments, message in ((["--at", "phi=1"], "neither a coordinate"), (["--at", "theta=__import__('os')"], "--at:1:"),
                               (["--input", "push=1"], "not an input"), (["-f", "c"], "'c' is not one of 'text', 'latex'")):
        status, _, err = run_cli("linearize", SPECS / "cart_pole.yaml", *arguments)
        assert status == 2 and message in err, err
    status, _, err = run_cli("linearize", SPECS / "panda.yaml")
    assert status == 2 and f"at most {LINEARIZE_UP_TO} coordinates" in err


def test_the_numbers_eigenvalues_stability_and_controllability(run_cli, tmp_path):
    """At the defaults (or --param): the cart-pole upright is unstable and controllable; hanging,
    its pendulum oscillates (damped through the cart) with the cart's free position an eigenvalue
    0; a damped pendulum hanging is asymptotically stable; the eigenvalues are those of A."""
    from lagrangegen.linearize import numbers
    from lagrangegen.simulate import parameter_values

    equations = derive_for_people(load_spec(SPECS / "cart_pole.yaml"))
    found = linearized(equations, "theta=0")
    numeric = numbers(found, parameter_values(equations.model, []))
    A = np.array(found.A.xreplace({p.symbol: p.default for p in equations.model.parameters}), dtype=float)
    assert np.allclose(numeric.A, A) and np.allclose(sorted(numeric.eigenvalues.real), sorted(np.linalg.eigvals(A).real))
    assert numeric.stability.startswith("unstable") and numeric.rank == 4
    status, out, _ = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=pi")
    assert status == 0 and "the point is not asymptotically stable" in out and "rank 4 of 4 (controllable)" in out
    heavier = numbers(found, parameter_values(equations.model, ["m=1"]))
    assert heavier.eigenvalues.real.max() > numeric.eigenvalues.real.max()  # a heavier pole falls faster
    pendulum = tmp_path / "pendulum.yaml"
    pendulum.write_text("name: pendulum\ncoordinates: [theta]\nparameters: {m: 1, l: 1, g: 9.81, c: 0.5}\n"
                        "gravity: [0, -g]\nbodies:\n  bob: {mass: m, com: [l*sin(theta), -l*cos(theta)]}\n"
                        "dampers:\n  - {on: theta, coefficient: c}\n")
    status, out, _ = run_cli("linearize", pendulum, "--at", "theta=0", "--param", "c=2")
    assert status == 0 and "asymptotically stable: every eigenvalue" in out and "c = 2" in out
    assert "rank 0 of 2 (not controllable from the inputs)" in out
    status, out, _ = run_cli("linearize", pendulum, "--at", "theta=0", "-f", "latex")
    assert status == 0 and "the eigenvalues of $A$ are" in out
