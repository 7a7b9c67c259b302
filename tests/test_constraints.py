"""Constrained systems (issue 24, first part): the equations with multipliers,
D q'' + C q' + G + F = B u + A^T lambda with A q'' + bias = 0, against independent results: the
pendulum in Cartesian coordinates (its angle form and the rod's tension), the four-bar linkage
against sympy.physics.mechanics' LagrangesMethod, a knife edge (nonholonomic) and a pendulum on a
pivot driven in time, by hand; bad constraints are located errors."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import SWEEP
from lagrangegen.derivation import derive_for_people
from lagrangegen.derivation.constrained import constrained_accelerations
from lagrangegen.spec import load_spec

CARTESIAN_PENDULUM = """
    name: cartesian_pendulum
    coordinates: [x, y]
    parameters: {m: 1.0, l: 0.5, g: 9.81}
    bodies:
      bob: {mass: m, com: [x, y]}
    gravity: [0, -g]
    constraints:
      - {name: rod, holonomic: [x**2 + y**2 - l**2]}
"""


def _numeric_kkt(equations):
    """(q, q') -> (q'', lambda) from the derived D, C, G, F, A and bias at the default
    parameters, the KKT system solved by numpy (the linkages' symbolic solution is too large)."""
    from lagrangegen.model.constraints import constraint_matrices
    model = equations.model
    values = {p.symbol: p.default for p in model.parameters}
    matrices = constraint_matrices(model)
    qd = sp.Matrix(model.velocities)
    parts = [equations.D, equations.C * qd + equations.G + equations.F, matrices["A"], matrices["bias"]]
    function = sp.lambdify([model.coordinates, model.velocities], [p.subs(values) for p in parts], "numpy")

    def solve(q, v):
        D, h, A, bias = (np.array(x, dtype=float) for x in function(q, v))
        n, k = D.shape[0], A.shape[0]
        kkt = np.block([[D, -A.T], [A, np.zeros((k, k))]])
        x = np.linalg.solve(kkt, np.concatenate([-h.ravel(), -bias.ravel()]))
        return x[:n], x[n:]

    return solve


def _solved(write_spec, text):
    equations = derive_for_people(load_spec(write_spec(text)))
    qdd, lam = constrained_accelerations(equations)
    return equations, qdd, lam


def test_the_cartesian_pendulum_moves_as_its_angle_form_and_the_multiplier_is_the_tension(write_spec, run_cli):
    equations, qdd, lam = _solved(write_spec, CARTESIAN_PENDULUM)
    x, y = equations.model.coordinates
    xd, yd = equations.model.velocities
    m, l, g = (p.symbol for p in equations.model.parameters)
    theta, omega = sp.symbols("theta omega", real=True)
    on_the_circle = {x: l * sp.sin(theta), y: -l * sp.cos(theta), xd: l * sp.cos(theta) * omega,
                     yd: l * sp.sin(theta) * omega}
    theta_dd = -g / l * sp.sin(theta)  # the angle form
    expected = [l * sp.cos(theta) * theta_dd - l * sp.sin(theta) * omega**2,
                l * sp.sin(theta) * theta_dd + l * sp.cos(theta) * omega**2]
    for ours, theirs in zip(qdd, expected):
        assert sp.simplify(ours.xreplace(on_the_circle) - theirs) == 0
    # the rod pulls the bob toward the pivot with the tension m (g cos(theta) + l omega^2): A^T lambda
    # = 2 (x, y) lambda is that force, so lambda = -tension / (2 l)
    tension = m * (g * sp.cos(theta) + l * omega**2)
    assert sp.simplify(lam[0].xreplace(on_the_circle) + tension / (2 * l)) == 0
    status, out, err = run_cli("derive", write_spec(CARTESIAN_PENDULUM))
    assert status == 0, err
    assert "= A(q, t)^T lambda," in out and "lambda = (lambda_rod)" in out
    assert "phi1 = -l^2 + x^2 + y^2" in out and "A11 = 2*x" in out and "bias1 = 2*(x'^2 + y'^2)" in out
    status, out, err = run_cli("derive", write_spec(CARTESIAN_PENDULUM), "-f", "latex")
    assert status == 0, err
    assert r"= A(q,t)^{T} \lambda" in out and r"\lambda = \begin{pmatrix} \lambda_{\mathrm{rod}} \end{pmatrix}" in out
    assert r"\varphi_{1} &= - l^{2} + x^{2} + y^{2}" in out and r"\gamma_{1} &=" in out


FOUR_BAR = """
    name: four_bar
    coordinates: [q1, q2, q3]
    parameters: {m1: 1.0, m2: 0.7, m3: 1.3, l1: 0.4, l2: 1.0, l3: 0.8, d: 0.9, g: 9.81}
    definitions:
      x2: l1*cos(q1) + l2/2*cos(q2)
      y2: l1*sin(q1) + l2/2*sin(q2)
    bodies:
      crank: {mass: m1, com: [l1/2*cos(q1), l1/2*sin(q1)], angle: q1, inertia: m1*l1**2/12}
      coupler: {mass: m2, com: [x2, y2], angle: q2, inertia: m2*l2**2/12}
      rocker: {mass: m3, com: [d + l3/2*cos(q3), l3/2*sin(q3)], angle: q3, inertia: m3*l3**2/12}
    gravity: [0, -g]
    constraints:
      - {name: closure, holonomic: [l1*cos(q1) + l2*cos(q2) - d - l3*cos(q3), l1*sin(q1) + l2*sin(q2) - l3*sin(q3)]}
"""


def _four_bar_reference():
    """sympy.physics.mechanics' LagrangesMethod on the same linkage, its right-hand side
    (q', q'', lambda) as a function of (q, q') at the same parameters."""
    from sympy.physics import mechanics as me
    q = me.dynamicsymbols("q1 q2 q3")
    t = me.dynamicsymbols._t
    values = dict(m1=1.0, m2=0.7, m3=1.3, l1=0.4, l2=1.0, l3=0.8, d=0.9, g=9.81)
    m1, m2, m3, l1, l2, l3, d, g = (sp.Rational(str(v)) for v in values.values())
    centres = [(l1 / 2 * sp.cos(q[0]), l1 / 2 * sp.sin(q[0])),
               (l1 * sp.cos(q[0]) + l2 / 2 * sp.cos(q[1]), l1 * sp.sin(q[0]) + l2 / 2 * sp.sin(q[1])),
               (d + l3 / 2 * sp.cos(q[2]), l3 / 2 * sp.sin(q[2]))]
    masses, lengths = (m1, m2, m3), (l1, l2, l3)
    T = sum(m / 2 * (sp.diff(x, t)**2 + sp.diff(y, t)**2) + m * length**2 / 24 * sp.diff(angle, t)**2
            for m, (x, y), length, angle in zip(masses, centres, lengths, q))
    V = g * sum(m * y for m, (_, y) in zip(masses, centres))
    closure = [l1 * sp.cos(q[0]) + l2 * sp.cos(q[1]) - d - l3 * sp.cos(q[2]),
               l1 * sp.sin(q[0]) + l2 * sp.sin(q[1]) - l3 * sp.sin(q[2])]
    method = me.LagrangesMethod(T - V, q, hol_coneqs=closure)
    method.form_lagranges_equations()
    rates = [sp.diff(c, t) for c in q]
    plain = sp.symbols("a1:4 b1:4")
    swap = dict(zip(rates + q, plain[3:] + plain[:3]))
    return sp.lambdify(plain, [e.subs(swap) for e in method.rhs()], "numpy"), closure, values


def _consistent_states(count: int, seed: int = 3):
    """(q, q') of the four-bar on its closure, the crank at random angles (the rocker's branch
    found by Newton from a nearby guess)."""
    from scipy.optimize import fsolve
    l1, l2, l3, d = 0.4, 1.0, 0.8, 0.9
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(count):
        q1 = rng.uniform(0, 2 * np.pi)
        closure = lambda v: [l1 * np.cos(q1) + l2 * np.cos(v[0]) - d - l3 * np.cos(v[1]),
                             l1 * np.sin(q1) + l2 * np.sin(v[0]) - l3 * np.sin(v[1])]
        q2, q3 = fsolve(closure, [0.5, 1.5], xtol=1e-12)
        assert np.abs(closure([q2, q3])).max() < 1e-12
        A = np.array([[-l1 * np.sin(q1), -l2 * np.sin(q2), l3 * np.sin(q3)],
                      [l1 * np.cos(q1), l2 * np.cos(q2), -l3 * np.cos(q3)]])
        w1 = rng.uniform(-2, 2)
        w23 = np.linalg.solve(A[:, 1:], -A[:, 0] * w1)
        states.append((np.array([q1, q2, q3]), np.array([w1, *w23])))
    return states


def test_the_four_bar_agrees_with_sympy_mechanics(write_spec):
    ours = _numeric_kkt(derive_for_people(load_spec(write_spec(FOUR_BAR))))
    reference, _, _ = _four_bar_reference()
    for q, qd in _consistent_states(5):
        qdd, lam = ours(q, qd)
        theirs = np.array(reference(*q, *qd), dtype=float)
        assert np.allclose(qdd, theirs[3:6], rtol=1e-10, atol=1e-10)
        # LagrangesMethod's multipliers: the same convention, d/dt dL/dq' - dL/dq = A^T lambda
        assert np.allclose(lam, theirs[6:], rtol=1e-10, atol=1e-10)


KNIFE_EDGE = """
    name: knife_edge
    coordinates: [x, y, theta]
    parameters: {m: 2.0, J: 0.3}
    bodies:
      sled: {mass: m, com: [x, y], angle: theta, inertia: J}
    constraints:
      - {name: edge, velocity: [-sin(theta)*dot(x) + cos(theta)*dot(y)]}
"""

DRIVEN_PIVOT = """
    name: driven_pivot
    coordinates: [x, y]
    parameters: {m: 1.0, l: 0.5, g: 9.81, a: 0.1, w: 3.0}
    bodies:
      bob: {mass: m, com: [x, y]}
    gravity: [0, -g]
    constraints:
      - {name: rod, holonomic: [(x - a*sin(w*t))**2 + y**2 - l**2]}
"""


def test_a_knife_edge_rolls_on_its_heading(write_spec):
    """Nonholonomic: a sled at (x, y) heading theta slides only along its heading. Without forces
    its speed v and turning rate stay constant; the constraint force m v theta' is sideways."""
    equations, qdd, lam = _solved(write_spec, KNIFE_EDGE)
    x, y, theta = equations.model.coordinates
    xd, yd, thetad = equations.model.velocities
    m = equations.model.parameters[0].symbol
    v = sp.Symbol("v", real=True)
    along = {xd: v * sp.cos(theta), yd: v * sp.sin(theta)}
    expected = [-v * thetad * sp.sin(theta), v * thetad * sp.cos(theta), 0]
    for ours, theirs in zip(qdd, expected):
        assert sp.simplify(ours.xreplace(along) - theirs) == 0
    assert sp.simplify(lam[0].xreplace(along) - m * v * thetad) == 0


def test_a_pendulum_on_a_pivot_driven_in_time(write_spec):
    """The pivot moves as s(t) = a sin(w t) along x: the constraint moves with t, and the bob
    follows theta'' = -(g sin(theta) + s'' cos(theta)) / l."""
    equations, qdd, _ = _solved(write_spec, DRIVEN_PIVOT)
    x, y = equations.model.coordinates
    xd, yd = equations.model.velocities
    _, l, g, a, w = (p.symbol for p in equations.model.parameters)
    t = sp.Symbol("t", real=True)
    theta, omega = sp.symbols("theta omega", real=True)
    s = a * sp.sin(w * t)
    on_the_circle = {x: s + l * sp.sin(theta), y: -l * sp.cos(theta),
                     xd: sp.diff(s, t) + l * sp.cos(theta) * omega, yd: l * sp.sin(theta) * omega}
    theta_dd = -(g * sp.sin(theta) + sp.diff(s, t, 2) * sp.cos(theta)) / l
    expected = [sp.diff(s, t, 2) + l * sp.cos(theta) * theta_dd - l * sp.sin(theta) * omega**2,
                l * sp.sin(theta) * theta_dd + l * sp.cos(theta) * omega**2]
    for ours, theirs in zip(qdd, expected):
        assert sp.simplify(ours.xreplace(on_the_circle) - theirs) == 0


def test_a_loop_between_bodies_on_joints_is_the_four_bar(write_spec):
    """The same four-bar as bodies on joints, relative angles, closed by a loop between the
    coupler's end and the rocker's: the same motion as the absolute angles' (theta2 = q1 + q2)."""
    equations = derive_for_people(load_spec(write_spec("""
        name: four_bar_joints
        coordinates: [q1, q2, q3]
        parameters: {m1: 1.0, m2: 0.7, m3: 1.3, l1: 0.4, l2: 1.0, l3: 0.8, d: 0.9, g: 9.81}
        gravity: [0, -g, 0]
        bodies:
          crank: {parent: world, joint: {type: revolute, coordinate: q1, axis: [0, 0, 1]},
                  mass: m1, com: [l1/2, 0, 0], inertia: [0, m1*l1**2/12, m1*l1**2/12]}
          coupler: {parent: crank, joint: {type: revolute, coordinate: q2, axis: [0, 0, 1],
                                           origin: {xyz: [l1, 0, 0]}},
                    mass: m2, com: [l2/2, 0, 0], inertia: [0, m2*l2**2/12, m2*l2**2/12]}
          rocker: {parent: world, joint: {type: revolute, coordinate: q3, axis: [0, 0, 1],
                                          origin: {xyz: [d, 0, 0]}},
                   mass: m3, com: [l3/2, 0, 0], inertia: [0, m3*l3**2/12, m3*l3**2/12]}
        constraints:
          - {name: pin, loop: {a: {body: coupler, point: [l2, 0, 0]}, b: {body: rocker, point: [l3, 0, 0]}},
             axes: [x, y]}
    """)))
    ours = _numeric_kkt(equations)
    reference, _, _ = _four_bar_reference()
    assert [r.multiplier.name for r in equations.model.constraints] == ["lambda_pin_x", "lambda_pin_y"]
    for q, qd in _consistent_states(4, seed=5):
        relative, rates = np.array([q[0], q[1] - q[0], q[2]]), np.array([qd[0], qd[1] - qd[0], qd[2]])
        qdd, lam = ours(relative, rates)
        theirs = np.array(reference(*q, *qd), dtype=float)
        assert np.allclose(qdd, [theirs[3], theirs[4] - theirs[3], theirs[5]], rtol=1e-9, atol=1e-9)
        # lambda_pin is the force on the coupler's end in world axes: the closure's multipliers (the
        # coupler's end minus the rocker's, as the absolute angles' closure is written)
        assert np.allclose(lam, theirs[6:], rtol=1e-9, atol=1e-9)


def test_the_four_bar_in_relative_angles_is_the_same_motion(write_spec):
    """The third way: explicit bodies in relative angles (the coupler at q1 + q2 to the x axis),
    closed by two holonomic equations: the same q'' (q2'' relative) and the same multipliers as
    LagrangesMethod's in absolute angles."""
    ours = _numeric_kkt(derive_for_people(load_spec(write_spec("""
        name: four_bar_relative
        coordinates: [q1, q2, q3]
        parameters: {m1: 1.0, m2: 0.7, m3: 1.3, l1: 0.4, l2: 1.0, l3: 0.8, d: 0.9, g: 9.81}
        bodies:
          crank: {mass: m1, com: [l1/2*cos(q1), l1/2*sin(q1)], angle: q1, inertia: m1*l1**2/12}
          coupler: {mass: m2, com: [l1*cos(q1) + l2/2*cos(q1 + q2), l1*sin(q1) + l2/2*sin(q1 + q2)], angle: q1 + q2,
                    inertia: m2*l2**2/12}
          rocker: {mass: m3, com: [d + l3/2*cos(q3), l3/2*sin(q3)], angle: q3, inertia: m3*l3**2/12}
        gravity: [0, -g]
        constraints:
          - {name: closure, holonomic: [l1*cos(q1) + l2*cos(q1 + q2) - d - l3*cos(q3),
                                        l1*sin(q1) + l2*sin(q1 + q2) - l3*sin(q3)]}
    """))))
    reference, _, _ = _four_bar_reference()
    for q, qd in _consistent_states(3, seed=9):
        qdd, lam = ours(np.array([q[0], q[1] - q[0], q[2]]), np.array([qd[0], qd[1] - qd[0], qd[2]]))
        theirs = np.array(reference(*q, *qd), dtype=float)
        assert np.allclose(qdd, [theirs[3], theirs[4] - theirs[3], theirs[5]], rtol=1e-10, atol=1e-10)
        assert np.allclose(lam, theirs[6:], rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("constraints, message, line", [
    ("  - {name: c, holonomic: [x + zz]}\n", "undefined name 'zz'", 8),
    ("  - {name: c, velocity: [dot(x)**2]}\n", "must be linear in the rates", 8),
    ("  - {name: c, holonomic: [dot(x)]}\n", "cannot depend on rates", 8),
    ("  - {name: c, loop: {a: {body: bob, point: [0, 0]}, b: {body: bob, point: [1, 0]}}}\n",
     "both ends are on 'bob'", 8),
    ("  - {name: c, loop: {a: {body: rod, point: [0, 0]}, b: {body: world, point: [1, 0]}}}\n",
     "'rod' is not a body", 8),
    ("  - {name: c, holonomic: [x, y]}\n", "they leave no degree of freedom", 8),
    ("  - {name: c, holonomic: [x]}\n  - {name: c, holonomic: [y]}\n", "is named twice", 9),
    ("  - {name: c, holonomic: [m]}\n", "does not involve the coordinates' rates", 8),
    ("  - {name: c}\n", "needs one of holonomic:, velocity: or loop:", 8),
    ("  - {name: c, holonomic: [x], velocity: [dot(y)]}\n", "needs one of holonomic:, velocity: or loop:", 8),
    ("  - {name: rod, holonomic: [x]}\nparameters: {lambda_rod: 1}\n", "is declared as a parameter", 7),
    ("  - {name: c, holonomic: [x]}\nindependent: [zz]\n", "independent: 'zz' is not a coordinate", 9),
])
def test_bad_constraints_are_located(constraints, message, line, write_spec, run_cli):
    text = ("name: bad\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n  bob: {mass: m, com: [x, y]}\n"
            "gravity: [0, -9.81]\nconstraints:\n" + constraints)
    if "parameters: {lambda_rod" in constraints:
        text = text.replace("parameters: {m: 1.0}\n", "").replace("mass: m", "mass: 1")
    path = write_spec(text)
    status, _, err = run_cli("derive", path)
    assert status == 2 and message in err and f"{path}:{line}:" in err, err


def test_the_regressor_of_a_constrained_system_says_it_is_not_built(write_spec, run_cli):
    """(Its identification needs the multipliers or the projection S^T: never a regressor that
    silently leaves them out.)"""
    path = write_spec(CARTESIAN_PENDULUM)
    status, out, err = run_cli("derive", path, "--regressor")
    assert status == 2 and "of a system with constraints is not built yet" in err and f"{path}:8:" in err, err


def test_steps_show_the_constraints_and_their_forces(write_spec, run_cli):
    status, out, err = run_cli("derive", write_spec(CARTESIAN_PENDULUM), "--steps")
    assert status == 0, err
    assert "(Lagrange's equations d/dt dL/dq' - dL/dq + dR/dq' = B u + A^T lambda)" in out
    assert "The constraints:\n  phi1 = -l^2 + x^2 + y^2\n" in out
    assert "2*lambda_rod*x = m*x''" in out and "2*lambda_rod*y = m*(g + y'')" in out
    status, out, err = run_cli("derive", write_spec(KNIFE_EDGE), "--steps", "-f", "latex")
    assert status == 0, err
    assert r"(A \dot{q} + b)_{1} &= " in out and r"\lambda_{\mathrm{edge}} \sin" in out


# -- generated Python and simulate -----------------------------------------------------------------

def _module(write_spec, text, tmp_path):
    from generated import import_python
    from lagrangegen.derivation import derive_for_code
    return import_python(derive_for_code(load_spec(write_spec(text))), tmp_path)


def test_the_generated_python_solves_the_constrained_equations(write_spec, tmp_path):
    module = _module(write_spec, FOUR_BAR, tmp_path)
    reference = _numeric_kkt(derive_for_people(load_spec(write_spec(FOUR_BAR))))
    assert module.CONSTRAINTS == ("lambda_closure_1", "lambda_closure_2")
    states = _consistent_states(6, seed=11)
    for q, qd in states:
        assert np.abs(module.constraint(q)).max() < 1e-12 and np.abs(module.constraint_rate(q, qd)).max() < 1e-12
        qdd, lam = module.constrained_dynamics(q, qd)
        expected_qdd, expected_lam = reference(q, qd)
        assert np.allclose(qdd, expected_qdd, rtol=1e-12, atol=1e-12)
        assert np.allclose(lam, expected_lam, rtol=1e-12, atol=1e-12)
        assert np.allclose(module.forward_dynamics(q, qd), qdd, rtol=0, atol=0)
        # A q'' = -bias, and the state derivative is (q', q'')
        assert np.allclose(module.constraint_jacobian(q) @ qdd, -module.constraint_bias(q, qd), atol=1e-12)
        assert np.allclose(module.state_derivative(0.0, np.concatenate([q, qd])), np.concatenate([qd, qdd]))
    Q, V = np.array([s[0] for s in states]), np.array([s[1] for s in states])
    qdd, lam = module.constrained_dynamics(Q, V)  # a batch, one row per state
    assert qdd.shape == (6, 3) and lam.shape == (6, 2)
    assert np.allclose(qdd[2], module.constrained_dynamics(Q[2], V[2])[0], rtol=1e-14, atol=1e-14)


def test_assemble_and_project_bring_a_state_onto_the_constraints(write_spec, tmp_path):
    module = _module(write_spec, FOUR_BAR + "    independent: [q1]\n", tmp_path)
    (q, qd), = _consistent_states(1, seed=2)
    assert module.INDEPENDENT == (0,)
    guess = q + np.array([0.0, 0.05, -0.04])
    assembled = module.assemble(guess)
    assert assembled[0] == guess[0] and np.abs(module.constraint(assembled)).max() < 1e-12
    assert np.allclose(assembled, q, atol=1e-10)  # the same branch, near the guess
    moved, rates = module.project(q + 0.01, qd + 0.1)
    assert np.abs(module.constraint(moved)).max() < 1e-12 and np.abs(module.constraint_rate(moved, rates)).max() < 1e-12
    with pytest.raises(ValueError, match="no configuration satisfies the constraints near the guess"):
        module.assemble([0.0, 3.0, 0.0], {"l2": 0.1})  # a coupler too short to close


REDUNDANT = """
        name: redundant
        coordinates: [x, y, z]
        parameters: {l: 1.0}
        bodies:
          bob: {mass: 1, com: [x, y, z]}
        gravity: [0, 0, -9.81]
        constraints:
          - {name: rod, holonomic: [x**2 + y**2 + z**2 - l**2, 2*(x**2 + y**2 + z**2 - l**2)]}
"""  # the rod's equation twice: A has rank 1 everywhere


def test_redundant_constraints_are_a_value_error_not_nan(write_spec, tmp_path):
    module = _module(write_spec, REDUNDANT, tmp_path)
    with pytest.raises(ValueError, match="loses rank"):
        module.constrained_dynamics([0.0, 0.0, -1.0], [0.1, 0.0, 0.0])


def test_simulate_keeps_the_four_bar_on_its_closure(write_spec, run_cli, tmp_path):
    """10 s of the conservative four-bar from its crank angle alone: the closure within 1e-9 and
    the energy within 1e-8 (measured 4e-13 and 2e-12), the multipliers in the CSV."""
    path = write_spec(FOUR_BAR)
    status, _, err = run_cli("simulate", path, "--initial", "q1=1.0", "--duration", "10", "-o", tmp_path / "run.csv",
                             "--plot", tmp_path / "run.png")
    assert status == 0, err
    assert (tmp_path / "run.png").read_bytes().startswith(b"\x89PNG")  # with the multipliers' panel
    run = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
    l1, l2, l3, d = 0.4, 1.0, 0.8, 0.9
    q1, q2, q3 = run["q1"], run["q2"], run["q3"]
    closure = np.maximum(np.abs(l1 * np.cos(q1) + l2 * np.cos(q2) - d - l3 * np.cos(q3)),
                         np.abs(l1 * np.sin(q1) + l2 * np.sin(q2) - l3 * np.sin(q3)))
    energy = run["T"] + run["V"]
    assert closure.max() < 1e-9 and np.abs(energy - energy[0]).max() < 1e-8 * np.abs(energy).max()
    assert q1[0] == 1.0 and q1.min() < 0  # it moved, from the crank angle given
    assert "lambda_closure_1" in run.dtype.names and np.all(np.isfinite(run["lambda_closure_2"]))


def test_a_mechanism_that_cannot_close_is_said_with_the_residual(write_spec, run_cli):
    path = write_spec(FOUR_BAR)
    status, _, err = run_cli("simulate", path, "--initial", "q1=1.0", "--param", "l2=0.01", "--duration", "1")
    assert status == 2 and "--initial:1:1: --initial: assemble: no configuration satisfies the constraints" in err
    assert "residual" in err and "(the coordinates given: q1)" in err, err


# -- check ------------------------------------------------------------------------------------------

def test_check_of_a_constrained_system(write_spec, run_cli):
    """The degrees of freedom are n - rank A at assembled states; redundant rows are named; a
    mechanism nothing satisfies is said; D need be positive definite only on the motions A allows."""
    status, out, err = run_cli("check", write_spec(FOUR_BAR))
    assert status == 0, out + err
    assert out.startswith("four_bar: 1 degree of freedom (q1, q2, q3 under 2 constraint equations")
    assert "ok    constraints independent (rank A = 2) at 20 assembled states" in out
    assert "ok    D positive definite on the null space of A at 20 assembled states" in out
    assert "ok    energy balance dE/dt = q'^T (B u - F) (the multipliers do no work) at 20 assembled states" in out
    status, out, err = run_cli("check", write_spec(  # pulled at a constant rate against gravity: that work counts
        "name: pulled\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n  b: {mass: m, com: [x, y]}\n"
        'gravity: [-9.81, 0]\nconstraints:\n  - {name: c, holonomic: ["x - 0.5*t"]}\n'))
    assert status == 0 and "ok    energy balance dE/dt = q'^T (B u - F) + the moving constraints' work" in out, out
    status, out, err = run_cli("check", write_spec(DRIVEN_PIVOT))
    assert status == 0, out + err
    assert "ok    energy balance dE/dt = q'^T (B u - F) + the moving constraints' work" in out
    status, out, _ = run_cli("check", write_spec(REDUNDANT))
    assert status == 1 and "the row of lambda_rod_2 depends on those of lambda_rod_1 (rank A = 1)" in out
    assert out.startswith("redundant: 2 degrees of freedom")
    status, out, _ = run_cli("check", write_spec(REDUNDANT.replace(
        "[x**2 + y**2 + z**2 - l**2, 2*(x**2 + y**2 + z**2 - l**2)]", "[x**2 + y**2 + z**2 + l**2]")))
    assert status == 1 and "FAIL  constraints satisfiable: no configuration satisfies the constraints" in out
    # a coordinate with no inertia of its own, tied to one that has: D singular, yet sound
    status, out, err = run_cli("check", write_spec("""
        name: tied
        coordinates: [x, y, s]
        bodies:
          bob: {mass: 1, com: [x, y]}
        constraints:
          - {name: tie, holonomic: [s - x]}
    """))
    assert status == 0 and "ok    D positive definite on the null space of A" in out, out + err
    assert out.startswith("tied: 2 degrees of freedom")


# -- more mechanisms against LagrangesMethod ---------------------------------------------------

def _lagranges_rhs(names: str, energies, values: dict):
    """LagrangesMethod's (q', q'', lambda) as a numeric function of (q, q'): `energies(q, t, p)`
    gives (T, V, holonomic equations) in its dynamic symbols q and parameters p (exact, from
    `values`)."""
    from sympy.physics import mechanics as me
    q = me.dynamicsymbols(names)
    t = me.dynamicsymbols._t
    p = {k: sp.Rational(str(v)) for k, v in values.items()}
    T, V, closure = energies(q, t, p)
    method = me.LagrangesMethod(T - V, q, hol_coneqs=closure)
    method.form_lagranges_equations()
    n = len(q)
    plain = sp.symbols(f"a1:{n + 1} b1:{n + 1}")
    swap = dict(zip([sp.diff(c, t) for c in q] + q, plain[n:] + plain[:n]))
    return sp.lambdify(plain, [e.subs(swap) for e in method.rhs()], "numpy")


def _agree_on(text: str, reference, states, write_spec, tmp_path):
    """The generated Python's constrained_dynamics equals the reference's q'' and lambda."""
    module = _module(write_spec, text, tmp_path)
    n = len(states[0][0])
    for q, qd in states:
        assert np.abs(module.constraint(q)).max() < 1e-12 and np.abs(module.constraint_rate(q, qd)).max() < 1e-12
        qdd, lam = module.constrained_dynamics(q, qd)
        theirs = np.array(reference(*q, *qd), dtype=float)
        assert np.allclose(qdd, theirs[n:2 * n], rtol=1e-10, atol=1e-10)
        assert np.allclose(lam, theirs[2 * n:], rtol=1e-10, atol=1e-10)


def _on_the_constraints(module_rates, q, rng):
    """Rates that keep the constraints at q: A q' = 0 solved for all but the first ones."""
    A = module_rates(q)
    k = A.shape[0]
    free = rng.uniform(-2, 2, A.shape[1] - k)
    rest = np.linalg.solve(A[:, A.shape[1] - k:], -A[:, :A.shape[1] - k] @ free)
    return np.concatenate([free, rest])


SLIDER_CRANK = """
    name: slider_crank
    coordinates: [theta, phi, s]
    parameters: {m1: 0.5, m2: 0.8, m3: 1.5, r: 0.2, l: 0.6, g: 9.81}
    bodies:
      crank: {mass: m1, com: [r/2*cos(theta), r/2*sin(theta)], angle: theta, inertia: m1*r**2/12}
      rod: {mass: m2, com: [r*cos(theta) + l/2*cos(phi), r*sin(theta) + l/2*sin(phi)], angle: phi,
            inertia: m2*l**2/12}
      piston: {mass: m3, com: [s, 0]}
    gravity: [0, -g]
    constraints:
      - {name: pin, holonomic: [r*cos(theta) + l*cos(phi) - s, r*sin(theta) + l*sin(phi)]}
"""


def test_a_slider_crank_agrees_with_sympy_mechanics(write_spec, tmp_path):
    values = dict(m1=0.5, m2=0.8, m3=1.5, r=0.2, l=0.6, g=9.81)

    def energies(q, t, p):
        theta, phi, s = q
        r, length = p["r"], p["l"]
        centres = [(r / 2 * sp.cos(theta), r / 2 * sp.sin(theta)),
                   (r * sp.cos(theta) + length / 2 * sp.cos(phi), r * sp.sin(theta) + length / 2 * sp.sin(phi)),
                   (s, 0)]
        masses = (p["m1"], p["m2"], p["m3"])
        T = sum(m / 2 * (sp.diff(x, t)**2 + sp.diff(y, t)**2) for m, (x, y) in zip(masses, centres))
        T += p["m1"] * p["r"]**2 / 24 * sp.diff(theta, t)**2 + p["m2"] * p["l"]**2 / 24 * sp.diff(phi, t)**2
        V = p["g"] * sum(m * y for m, (_, y) in zip(masses, centres))
        return T, V, [p["r"] * sp.cos(theta) + p["l"] * sp.cos(phi) - s, p["r"] * sp.sin(theta) + p["l"] * sp.sin(phi)]

    reference = _lagranges_rhs("theta phi s", energies, values)
    rng = np.random.default_rng(4)
    states = []
    for _ in range(5):
        theta = rng.uniform(0, 2 * np.pi)
        phi = np.arcsin(-0.2 * np.sin(theta) / 0.6)
        q = np.array([theta, phi, 0.2 * np.cos(theta) + 0.6 * np.cos(phi)])
        A = lambda q: np.array([[-0.2 * np.sin(q[0]), -0.6 * np.sin(q[1]), -1.0],
                                [0.2 * np.cos(q[0]), 0.6 * np.cos(q[1]), 0.0]])
        states.append((q, _on_the_constraints(A, q, rng)))
    _agree_on(SLIDER_CRANK, reference, states, write_spec, tmp_path)


FIVE_BAR = """
    name: five_bar
    coordinates: [a1, a2, b1, b2]
    parameters: {m: 0.4, L: 0.3, M: 0.5, K: 0.45, w: 0.2, g: 9.81}
    bodies:
      arm1: {mass: m, com: [L/2*cos(a1), L/2*sin(a1)], angle: a1, inertia: m*L**2/12}
      arm2: {mass: m, com: [w + L/2*cos(a2), L/2*sin(a2)], angle: a2, inertia: m*L**2/12}
      fore1: {mass: M, com: [L*cos(a1) + K/2*cos(b1), L*sin(a1) + K/2*sin(b1)], angle: b1, inertia: M*K**2/12}
      fore2: {mass: M, com: [w + L*cos(a2) + K/2*cos(b2), L*sin(a2) + K/2*sin(b2)], angle: b2, inertia: M*K**2/12}
    gravity: [0, -g]
    constraints:
      - {name: tool, holonomic: [L*cos(a1) + K*cos(b1) - w - L*cos(a2) - K*cos(b2),
                                 L*sin(a1) + K*sin(b1) - L*sin(a2) - K*sin(b2)]}
"""


def test_a_planar_five_bar_has_two_degrees_of_freedom_and_agrees_with_sympy_mechanics(write_spec, tmp_path, run_cli):
    values = dict(m=0.4, L=0.3, M=0.5, K=0.45, w=0.2, g=9.81)

    def energies(q, t, p):
        a1, a2, b1, b2 = q
        L, K, w = p["L"], p["K"], p["w"]
        bodies = [(p["m"], L, a1, (L / 2 * sp.cos(a1), L / 2 * sp.sin(a1))),
                  (p["m"], L, a2, (w + L / 2 * sp.cos(a2), L / 2 * sp.sin(a2))),
                  (p["M"], K, b1, (L * sp.cos(a1) + K / 2 * sp.cos(b1), L * sp.sin(a1) + K / 2 * sp.sin(b1))),
                  (p["M"], K, b2, (w + L * sp.cos(a2) + K / 2 * sp.cos(b2), L * sp.sin(a2) + K / 2 * sp.sin(b2)))]
        T = sum(m / 2 * (sp.diff(x, t)**2 + sp.diff(y, t)**2) + m * length**2 / 24 * sp.diff(angle, t)**2
                for m, length, angle, (x, y) in bodies)
        V = p["g"] * sum(m * y for m, _, _, (_, y) in bodies)
        closure = [L * sp.cos(a1) + K * sp.cos(b1) - w - L * sp.cos(a2) - K * sp.cos(b2),
                   L * sp.sin(a1) + K * sp.sin(b1) - L * sp.sin(a2) - K * sp.sin(b2)]
        return T, V, closure

    reference = _lagranges_rhs("a1 a2 b1 b2", energies, values)
    (tmp_path / "assembled").mkdir()
    module = _module(write_spec, FIVE_BAR, tmp_path / "assembled")
    rng = np.random.default_rng(8)
    states = []
    for _ in range(5):  # the arms at random angles about up, the forearms assembled from a guess
        a1, a2 = rng.uniform(1.2, 2.0), rng.uniform(1.0, 1.8)
        q = module.assemble([a1, a2, 0.3, 2.8], keep=(0, 1))
        states.append((q, _on_the_constraints(lambda q: module.constraint_jacobian(q), q, rng)))
    _agree_on(FIVE_BAR, reference, states, write_spec, tmp_path)
    status, out, err = run_cli("check", write_spec(FIVE_BAR))
    assert status == 0 and out.startswith("five_bar: 2 degrees of freedom"), out + err


def test_a_rolling_disk_keeps_its_speed_and_turning_rate(write_spec, tmp_path):
    """A disk rolling upright without slipping (the unicycle): x' = r cos(psi) phi',
    y' = r sin(psi) phi'. With no force, phi' and psi' stay constant and the contact point
    circles; the multipliers are the ground's pushes that turn it."""
    module = _module(write_spec, """
        name: unicycle
        coordinates: [x, y, psi, phi]
        parameters: {m: 2.0, r: 0.3, Jspin: 0.09, Jturn: 0.045}
        bodies:
          disk: {mass: m, com: [x, y]}
        kinetic: [Jspin/2*dot(phi)**2 + Jturn/2*dot(psi)**2]
        constraints:
          - {name: roll, velocity: [dot(x) - r*cos(psi)*dot(phi), dot(y) - r*sin(psi)*dot(phi)]}
    """, tmp_path)
    q, spin, turn = np.array([0.1, -0.2, 0.7, 0.0]), 2.0, 0.5
    qd = np.array([0.3 * np.cos(0.7) * spin, 0.3 * np.sin(0.7) * spin, turn, spin])
    qdd, lam = module.constrained_dynamics(q, qd)
    # the centre turns with the heading at constant speed r phi': x'' = -r phi' psi' sin(psi), ...
    assert np.allclose(qdd, [-0.3 * spin * turn * np.sin(0.7), 0.3 * spin * turn * np.cos(0.7), 0, 0], atol=1e-12)
    assert np.allclose(lam, 2.0 * qdd[:2], atol=1e-12)  # m x'' = lambda_roll_1: the ground's force
    x = np.concatenate([q, qd])
    from scipy.integrate import solve_ivp
    run = solve_ivp(lambda t, x: module.state_derivative(t, x), (0, 10), x, rtol=1e-11, atol=1e-12)
    end = run.y[:, -1]
    assert np.allclose(end[4:], [0.3 * np.cos(0.7 + 5) * spin, 0.3 * np.sin(0.7 + 5) * spin, turn, spin], atol=1e-8)


SPATIAL_CHAIN = """
    name: {name}
    coordinates: [q1, q2, q3, q4]
    parameters: {{m: 0.6, g: 9.81}}
    gravity: [0, 0, -g]
    bodies:
      l1: {{parent: world, joint: {{type: revolute, coordinate: q1, axis: [0, 0, 1]}},
           mass: m, com: [0.15, 0, 0], inertia: [0.001, 0.004, 0.004]}}
      l2: {{parent: l1, joint: {{type: revolute, coordinate: q2, axis: [0, 1, 0], origin: {{xyz: [0.3, 0, 0]}}}},
           mass: m, com: [0.15, 0, 0], inertia: [0.001, 0.004, 0.004]}}
      l3: {{parent: l2, joint: {{type: revolute, coordinate: q3, axis: [1, 0, 1], origin: {{xyz: [0.3, 0, 0]}}}},
           mass: m, com: [0, 0.15, 0], inertia: [0.004, 0.001, 0.004]}}
      l4: {{parent: l3, joint: {{type: revolute, coordinate: q4, axis: [0, 1, 1], origin: {{xyz: [0, 0.3, 0]}}}},
           mass: m, com: [0.1, 0, 0.05], inertia: [0.002, 0.003, 0.004, 0.0002, 0, 0]}}
{extra}"""


def test_a_spatial_closed_chain_stays_closed_and_keeps_its_energy(write_spec, run_cli, tmp_path):
    """Four revolute joints on skew axes, the last link's point pinned to where it is at a start
    configuration (a loop of 3 equations: 1 degree of freedom). The closure is measured by the
    unconstrained chain's own frame (its kinematics, compared with Pinocchio elsewhere), the energy
    from T and V: both kept while it swings for 5 s."""
    from generated import import_python
    from lagrangegen.derivation import derive_for_code
    free = import_python(derive_for_code(load_spec(write_spec(SPATIAL_CHAIN.format(name="open_chain", extra=""),
                                                              "open.yaml"))), tmp_path)
    start = np.array([0.3, -0.4, 0.5, 0.2])
    tip, rotation = free.frame_l4(start)
    pinned = rotation @ np.array([0.2, 0.0, 0.0]) + tip  # a point 0.2 along l4's x axis
    loop = (f"    constraints:\n      - {{name: pin, loop: {{a: {{body: l4, point: [0.2, 0, 0]}}, "
            f"b: {{body: world, point: [{', '.join(repr(float(v)) for v in pinned)}]}}}}}}\n")
    path = write_spec(SPATIAL_CHAIN.format(name="closed_chain", extra=loop), "closed.yaml")
    status, out, err = run_cli("check", path)
    assert status == 0 and out.startswith("closed_chain: 1 degree of freedom"), out + err
    status, _, err = run_cli("simulate", path, "--initial", "q1=0.3, q2=-0.4, q3=0.5, q4=0.2", "--duration", "5",
                             "-o", tmp_path / "run.csv")
    assert status == 0, err
    run = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
    q = np.column_stack([run[f"q{k}"] for k in range(1, 5)])
    positions, rotations = free.frame_l4(q)
    points = np.einsum("pij,j->pi", rotations, [0.2, 0.0, 0.0]) + positions
    energy = run["T"] + run["V"]
    assert np.abs(points - pinned).max() < 1e-9
    assert np.abs(energy - energy[0]).max() < 1e-8 * np.abs(energy).max()
    assert np.ptp(run["q1"]) > 0.1  # it moved
    assert {"lambda_pin_x", "lambda_pin_y", "lambda_pin_z"} <= set(run.dtype.names)


# -- generated C ---------------------------------------------------------------------------------

def _both(write_spec, text, tmp_path):
    """The generated Python and the generated C (compiled) of one description."""
    from generated import CModel, import_python
    from lagrangegen.derivation import derive_for_code
    equations = derive_for_code(load_spec(write_spec(text)))
    return import_python(equations, tmp_path), CModel(equations, tmp_path)


@pytest.mark.parametrize("text", [FOUR_BAR, SLIDER_CRANK, KNIFE_EDGE, DRIVEN_PIVOT, FIVE_BAR,
                                  pytest.param(SPATIAL_CHAIN.format(name="chain", extra="""    constraints:
      - {name: pin, loop: {a: {body: l4, point: [0.2, 0, 0]}, b: {body: world, point: [0.3, 0.2, 0.1]}}}
"""), marks=SWEEP)], ids=["four_bar", "slider_crank", "knife_edge", "driven_pivot", "five_bar", "spatial_loop"])
def test_the_generated_c_equals_the_python(text, write_spec, tmp_path):
    """Every constrained function of the C against the Python at random states (the Python's own
    tests compare it with independent references): the constraint functions with their time,
    constrained_dynamics with and without Baumgarte's terms, forward_dynamics, assemble and project."""
    module, c = _both(write_spec, text, tmp_path)
    n, k = c.n, len(module.CONSTRAINTS)
    p = c.params()
    rng = np.random.default_rng(12)
    for _ in range(4):
        q, qd, u, t = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, c.m), float(rng.uniform(0, 2))
        for name, arguments, size in [("constraint", [q, t], k), ("constraint_jacobian", [q, t], k * n),
                                      ("constraint_rate", [q, qd, t], k), ("constraint_bias", [q, qd, t], k)]:
            _, out = c.call(name, arguments, size, p)
            assert np.allclose(out, np.ravel(getattr(module, name)(*arguments[:-1], t=t)), rtol=1e-12, atol=1e-12)
        for gains in [(), (2.0, 3.0)]:
            status, (qdd, lam) = c.outputs("constrained_dynamics_baumgarte" if gains else "constrained_dynamics",
                                           [q, qd, u, t, *map(float, gains)], (n, k), p)
            expected_qdd, expected_lam = module.constrained_dynamics(q, qd, u, t=t, alpha=gains[0] if gains else 0.0,
                                                                     beta=gains[1] if gains else 0.0)
            assert status == 0
            assert np.allclose(qdd, expected_qdd, rtol=1e-9, atol=1e-9) and np.allclose(lam, expected_lam, rtol=1e-9,
                                                                                       atol=1e-9)
        status, qdd = c.call("forward_dynamics", [q, qd, u], n, p)
        assert status == 0 and np.allclose(qdd, module.forward_dynamics(q, qd, u), rtol=1e-9, atol=1e-9)
        try:
            expected_q, expected_qd = module.project(q, qd, t=t)
        except ValueError:
            continue  # no configuration near this guess: the C says so too
        status, (q_out, qd_out) = c.outputs("project", [q, qd, t], (n, n), p)
        assert status == 0
        assert np.abs(module.constraint(q_out, t=t)).max() < 1e-11
        assert np.abs(module.constraint_rate(q_out, qd_out, t=t)).max() < 1e-10
        assert np.allclose(q_out, expected_q, atol=1e-8) and np.allclose(qd_out, expected_qd, atol=1e-8)
        status, (assembled, residual) = c.outputs("assemble", [q, t], (n, 1), p)
        assert status == 0 and residual[0] <= 1e-12
        kept = list(module.INDEPENDENT)
        assert np.array_equal(assembled[kept], q[kept]) and np.abs(module.constraint(assembled, t=t)).max() < 1e-11


def test_the_c_status_says_what_went_wrong(write_spec, tmp_path):
    """Never a NaN: redundant constraints are CONSTRAINTS_SINGULAR, a coupler too short to close
    NOT_ASSEMBLED (with the residual), D singular D_NOT_POSITIVE_DEFINITE."""
    (tmp_path / "redundant").mkdir()
    _, c = _both(write_spec, REDUNDANT, tmp_path / "redundant")
    status, _ = c.outputs("constrained_dynamics", [[0.0, 0.0, -1.0], [0.1, 0.0, 0.0], [], 0.0], (3, 2), c.params())
    assert status == -2
    status, (q, residual) = c.outputs("assemble", [[0.1, 0.0, -1.2], 0.0], (3, 1), c.params())
    assert status == 0 and residual[0] <= 1e-12 and abs(np.linalg.norm(q) - 1.0) < 1e-12  # redundant rows: no harm
    status, _ = c.outputs("project", [[0.1, 0.0, -1.0], [0.1, 0.0, 0.0], 0.0], (3, 3), c.params())
    assert status == -2  # but the rates' projection needs the rows independent
    module, c = _both(write_spec, FOUR_BAR + "    independent: [q1]\n", tmp_path)
    status, (_, residual) = c.outputs("assemble", [[0.0, 3.0, 0.0], 0.0], (3, 1), c.params({"l2": 0.1}))
    assert status == -3 and residual[0] > 0.1
    status, _ = c.outputs("constrained_dynamics", [[0.1, 0.2, 0.3], [0.0] * 3, [], 0.0], (3, 2),
                          c.params({"m1": 0.0, "m2": 0.0, "m3": 0.0}))
    assert status == -1
    header = next(tmp_path.glob("four_bar.h")).read_text()
    assert "#define FOUR_BAR_NC 2" in header and "lambda = (lambda_closure_1, lambda_closure_2)" in header
    assert "int four_bar_assemble(const double *q_guess, double t, const four_bar_params *p, double *q" in header


# -- the reduced equations and linearize ------------------------------------------------------------

def _reduced_rates(equations, reduced, values):
    """(q, q_i', u, t) -> (q_i'', q'') from the reduced equations at the parameters `values`:
    D_r nu' = B_r u - k_r - G_r - F_r with q' = S nu + s, w written in q'."""
    model = equations.model
    kept = [model.coordinates.index(x) for x in reduced.independent]
    nu = sp.Matrix([model.velocities[k] for k in kept])
    u = sp.Matrix([i.symbol for i in model.inputs])
    t = sp.Symbol("t", real=True)
    rates = reduced.S * nu + reduced.s
    w = [reduced.w[model.coordinates.index(x)] for x in reduced.dependent]
    forces = (reduced.B * u if model.inputs else sp.zeros(len(kept), 1)) - reduced.k - reduced.G - reduced.F
    parts = [reduced.D, forces.xreplace(dict(zip(reduced.accelerations, w))), reduced.S, rates,
             sp.Matrix(w)]
    function = sp.lambdify([model.coordinates, list(nu), list(u), t],
                           [p.xreplace(dict(zip(model.velocities, rates))).xreplace(values) for p in parts], "numpy")

    def solve(q, nu_value, u_value=(), time=0.0):
        D_r, f, S, qd, w_value = (np.array(x, dtype=float) for x in function(q, nu_value, u_value, time))
        independent = np.linalg.solve(D_r, f.ravel())
        qdd = S @ independent
        qdd[[model.coordinates.index(x) for x in reduced.dependent]] += w_value.ravel()
        return independent, qdd, qd.ravel()

    return solve


@pytest.mark.parametrize("text, independent", [(FOUR_BAR, ("q1",)), (SLIDER_CRANK, ("theta",)),
                                               pytest.param(FIVE_BAR, ("a1", "a2"), marks=SWEEP),
                                               (KNIFE_EDGE, ("x", "theta")), (DRIVEN_PIVOT, ("x",)),
                                               (CARTESIAN_PENDULUM, ("x",))],
                         ids=["four_bar", "slider_crank", "five_bar", "knife_edge", "driven_pivot", "cartesian"])
def test_the_reduced_equations_move_as_the_multiplier_equations(text, independent, write_spec, tmp_path):
    """q'' of the reduced equations (in the independent coordinates the tool chose, the earliest
    it can) equals the generated constrained_dynamics' (against LagrangesMethod above) at
    consistent states, for holonomic, nonholonomic and moving constraints."""
    from lagrangegen.derivation.reduced import reduced_equations
    equations = derive_for_people(load_spec(write_spec(text)))
    reduced = reduced_equations(equations)
    assert tuple(x.name for x in reduced.independent) == independent and reduced.chosen
    values = {p.symbol: p.default for p in equations.model.parameters}
    solve = _reduced_rates(equations, reduced, values)
    module = _module(write_spec, text, tmp_path)
    rng = np.random.default_rng(5)
    n = len(equations.model.coordinates)
    kept = [equations.model.coordinates.index(x) for x in reduced.independent]
    tried = 0
    for _ in range(40):
        t = float(rng.uniform(0, 1))
        try:
            q = module.assemble(rng.uniform(-1.5, 1.5, n), t=t, keep=kept)
        except ValueError:
            continue
        nu = rng.uniform(-1, 1, len(kept))
        u = rng.uniform(-1, 1, len(equations.model.inputs))
        independent_dd, qdd, qd = solve(q, nu, u, t)
        assert np.abs(module.constraint_rate(q, qd, t=t)).max() < 1e-10  # q' = S nu + s keeps the constraints
        expected, _ = module.constrained_dynamics(q, qd, u, t=t)
        assert np.allclose(qdd, expected, rtol=1e-9, atol=1e-9), (qdd, expected)
        tried += 1
        if tried == 5:
            break
    assert tried == 5


def test_the_four_bar_text_and_latex_show_its_one_reduced_equation(write_spec, run_cli):
    path = write_spec(FOUR_BAR + "    independent: [q1]\n")
    status, out, err = run_cli("derive", path)
    assert status == 0, err
    assert "The reduced equations in the independent coordinates q1;" in out and "nu = (q1')" in out
    assert "S21 = -l1*sin(q1 - q3)/(l2*sin(q2 - q3))" in out and "Dr11 = " in out and "Gr1 = " in out
    status, out, err = run_cli("derive", write_spec(FOUR_BAR), "-f", "latex")
    assert status == 0, err
    assert "chosen by lagrangegen" in out and r"D_r(q)\,\dot{\nu} + k_r + G_r(q) = 0" in out
    assert (r"S_{21} &= - \frac{l_{1} \sin{\left(q_{1} - q_{3} \right)}}{l_{2} \sin{\left(q_{2} - q_{3} \right)}}"
            in out)


def test_linearize_of_a_constrained_system_is_in_its_independent_coordinates(write_spec, run_cli, tmp_path):
    """The four-bar about a point on its closure, in (q1, q1'): f0 and A against central
    differences of the generated constrained_dynamics along the constraint (q2, q3 assembled)."""
    from lagrangegen.linearize import linearized
    equations = derive_for_people(load_spec(write_spec(FOUR_BAR)))
    found = linearized(equations, "q1=1.0, q2=0.5, q3=1.5, q1'=0.3")
    assert [x.name for x in found.coordinates] == ["q1"] and found.A.shape == (2, 2)
    module = _module(write_spec, FOUR_BAR, tmp_path)

    def f(q1, w1):
        q = module.assemble([q1, 0.5, 1.5], keep=[0])
        A = module.constraint_jacobian(q)
        qd = np.concatenate([[w1], np.linalg.solve(A[:, 1:], -A[:, :1] @ [w1])])
        return module.constrained_dynamics(q, qd)[0][0]

    h = 1e-6
    expected = [(f(1.0 + h, 0.3) - f(1.0 - h, 0.3)) / (2 * h), (f(1.0, 0.3 + h) - f(1.0, 0.3 - h)) / (2 * h)]
    A = np.array(found.A, dtype=float)
    assert np.allclose(A[0], [0, 1]) and np.allclose(A[1], expected, rtol=1e-6, atol=1e-6)
    assert np.isclose(float(found.drift[1]), f(1.0, 0.3), rtol=1e-12)
    status, out, err = run_cli("linearize", write_spec(FOUR_BAR), "--at", "q1=1.0, q2=0.5, q3=1.5")
    assert status == 0 and "x = (q1, q1')" in out and "In the independent coordinates (q1)" in out, out + err
    status, _, err = run_cli("linearize", write_spec(FOUR_BAR), "--at", "q1=1.0, q2'=1")
    assert status == 2 and "q2' follows from the constraints" in err
    status, _, err = run_cli("linearize", write_spec(KNIFE_EDGE))
    assert status == 2 and "velocity constraints is not built" in err


def test_the_energy_balance_finds_rates_off_the_constraints(write_spec):
    """The finding fails where it should: rates that break A q' = 0 let the multipliers work."""
    from dataclasses import replace

    from lagrangegen.check import TOLERANCE, _Numeric
    from lagrangegen.check_constraints import assembled_states, energy_balance
    equations = derive_for_people(load_spec(write_spec(FOUR_BAR)))
    values = {p.symbol: p.default for p in equations.model.parameters}
    rng = np.random.default_rng(1)
    states = assembled_states(equations, values, rng.uniform(-2, 2, (6, 3)), rng.uniform(-1, 1, (6, 3)))
    numeric = _Numeric(equations, values)
    assert energy_balance(equations, values, states, numeric, TOLERANCE)[1]
    name, ok, detail = energy_balance(equations, values, replace(states, qd=states.qd + 0.1), numeric, TOLERANCE)
    assert not ok and "the multipliers do work" in detail


# -- against Pinocchio's constraintDynamics ----------------------------------------------------------

@pytest.mark.parametrize("name", ["four_bar", "five_bar", "delta", "spatial_chain", "ur5"])
def test_the_mechanisms_agree_with_pinocchio(name, write_spec, tmp_path):
    """specs/four_bar, five_bar and delta (planar and spatial loops between bodies on joints), the
    skew spatial chain and the UR5's URDF (a loop on its last link) pinned to a world point, as
    Pinocchio's models with 3-D point constraints (RigidConstraintModel): its constraintDynamics
    gives the same q'' and the same forces (lambda, the force on point a in world axes; a planar
    loop's z row is Pinocchio's redundant one, its force 0) at consistent random states, to 1e-10."""
    pin = pytest.importorskip("pinocchio")
    from conftest import SPECS
    from lagrangegen.examples import pinocchio_mechanism, robots_folder, se3
    if name == "spatial_chain":
        path = write_spec(SPATIAL_CHAIN.format(name="chain", extra="""    constraints:
      - {name: pin, loop: {a: {body: l4, point: [0.2, 0, 0]}, b: {body: world, point: [0.3, 0.2, 0.1]}}}
"""))
    elif name == "ur5":
        robots = robots_folder()
        if robots is None:
            pytest.skip("example-robot-data is not installed")
        urdf = robots / "ur_description/urdf/ur5_robot.urdf"
        path = write_spec(f"""
            urdf: {urdf}
            constraints:
              - {{name: tool, loop: {{a: {{body: wrist_3_link, point: [0, 0.1, 0]}},
                                      b: {{body: world, point: [0.4, 0.2, 0.3]}}}}}}
        """)
    else:
        path = SPECS / f"{name}.yaml"
    if name == "ur5":  # Pinocchio's own URDF reader; a link's frame is its joint's, q in the same order
        model = pin.buildModelFromUrdf(str(urdf))
        loops = [pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, model.getJointId("wrist_3_joint"),
                                          se3(translation=(0, 0.1, 0)), 0, se3(translation=(0.4, 0.2, 0.3)),
                                          pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)]
        order = list(range(model.nq))
    else:
        model, loops, order = pinocchio_mechanism(path)
    data = model.createData()
    models, datas = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    for loop in loops:
        models.append(loop)
        datas.append(loop.createData())
    pin.initConstraintDynamics(model, data, models, datas)
    settings = pin.ProximalSettings(1e-14, 1e-12, 50)
    module = _module(write_spec, path.read_text(), tmp_path)
    n = model.nq
    rng = np.random.default_rng(2)
    compared = 0
    while compared < 4:
        guess = rng.uniform(-1, 1, n)
        if name == "delta":  # the platform below the base, the arms down, the forearms down
            guess[:9], guess[9:] = rng.uniform(-0.3, 0.3, 9) + [0.5, 0, 0.6] * 3, [0.02, -0.03, -0.45]
        try:
            q, qd = module.project(module.assemble(guess), rng.uniform(-1, 1, n))
        except ValueError:
            continue
        u = rng.uniform(-1, 1, len(module.INPUTS))
        qdd, lam = module.constrained_dynamics(q, qd, u)
        to_pinocchio = lambda x: np.array(x)[np.argsort(order)]  # (ours = theirs[order])
        theirs = pin.constraintDynamics(model, data, to_pinocchio(q), to_pinocchio(qd), to_pinocchio(module.B(q) @ u),
                                        models, datas, settings)
        assert np.allclose(qdd, theirs[order], rtol=1e-10, atol=1e-10)
        forces = np.concatenate([d.contact_force.linear[:len(lam) // len(loops)] for d in datas])
        assert np.allclose(lam, forces, rtol=1e-10, atol=1e-10)
        compared += 1


@pytest.mark.parametrize("row, message", [
    ('{name: c, velocity: ["(1/x)*dot(x) + dot(y)"]}', "the constraints' rows are not finite at the initial"),
    ('{name: c, holonomic: ["log(x)"]}', "assemble: the constraints are not finite near the guess"),
])
def test_constraints_outside_their_domain_are_said_not_crashed(row, message, write_spec, run_cli, tmp_path):
    """(The fuzzer's: an SVD of NaN rows was an internal error in simulate and check.)"""
    path = write_spec("name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n  b: {mass: m, com: [x, y]}\n"
                      f"gravity: [0, -9.81]\nconstraints:\n  - {row}\n")
    status, _, err = run_cli("simulate", path, "--duration", "0.2", "-o", tmp_path / "run.csv")
    assert status == 2 and message in err and "--initial:1:1:" in err, err
    assert not (tmp_path / "run.csv").exists()
    status, out, err = run_cli("check", path)
    assert status in (0, 1) and "Traceback" not in err, out + err


def test_guess_picks_the_branch_the_mechanism_starts_in(run_cli, tmp_path):
    """The four-bar closes two ways at a crank angle: --guess (not kept, unlike --initial) starts
    the assembly near the other one; a guess without constraints, or of a rate, is refused."""
    from conftest import SPECS
    branches = []
    for guess in ("q2=-0.5, q3=1.3", "q2=-2.3, q3=-2.2"):
        status, _, err = run_cli("simulate", SPECS / "four_bar.yaml", "--initial", "q1=1.0", "--guess", guess,
                                 "--duration", "0.1", "-o", tmp_path / "run.csv")
        assert status == 0, err
        run = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
        branches.append((run["q1"][0], run["q2"][0], run["q3"][0]))
    assert branches[0][0] == branches[1][0] == 1.0
    assert np.allclose(branches[0][1:], [-0.5518306, 1.2956337], atol=1e-6)
    assert np.allclose(branches[1][1:], [-2.3629059, -2.2103702], atol=1e-6)
    status, _, err = run_cli("simulate", SPECS / "quadrotor.yaml", "--guess", "x=1", "--duration", "0.1")
    assert status == 2 and "--guess: the assembly's starting values go with constraints" in err
    status, _, err = run_cli("simulate", SPECS / "four_bar.yaml", "--guess", "q2'=1", "--duration", "0.1")
    assert status == 2 and "guesses are of coordinates" in err and "--guess:1:5:" in err
    status, _, err = run_cli("simulate", SPECS / "four_bar.yaml", "--initial", "q1=1", "--guess", "q1=2")
    assert status == 2 and "'q1' is given twice" in err
