"""Random valid systems (planar bodies on random kinematic trees, random springs, dampers and
inputs; spatial bodies turned by random rotation sequences, on a cart or not; random chains with
mixed joints) are derived, and must satisfy every property `check`
verifies in both formulations (expanded and recursive), with the generated Python and C of the
recursive one agreeing with each other and with the expanded equations.

More cases: HYPOTHESIS_PROFILE=long python -m pytest tests/test_fuzz_systems.py
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from hypothesis import given, settings, strategies as st

import test_fuzz_descriptions  # noqa: F401  (registers and loads the hypothesis profiles)
from conftest import LONG, require_tool
from generated import CModel, close, import_python
from lagrangegen.check import check
from lagrangegen.derivation import derive
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec


@st.composite
def planar_system(draw):
    n = draw(st.integers(1, 3))
    q = [f"q{i + 1}" for i in range(n)]
    lines = ["name: random_planar", f"coordinates: [{', '.join(q)}]", "parameters: {g: 9.81, k: 3.0, b: 0.2}",
             "gravity: [0, -g]"]
    inputs = [f"  u{i + 1}: {draw(st.sampled_from([q[i], f'{q[i]} - {q[0]}', f'2*{q[i]}']))}"
              for i in range(draw(st.integers(0, n)))]
    lines += ["inputs:", *inputs] if inputs else []
    lines += ["bodies:"]
    points = [("0", "0", "0")]  # (x, y, angle) of attachment points
    for i in range(n):
        x, y, angle = draw(st.sampled_from(points))
        joint = draw(st.sampled_from(["revolute", "prismatic"]))
        length = draw(st.sampled_from(["0.5", "1", "1.5"]))
        if joint == "revolute":
            angle = f"{angle} + {q[i]}"
            x2, y2 = f"{x} + {length}*cos({angle})", f"{y} + {length}*sin({angle})"
        else:
            x2, y2 = f"{x} + ({length} + {q[i]})*cos({angle})", f"{y} + ({length} + {q[i]})*sin({angle})"
        mass = draw(st.sampled_from(["0.5", "1", "2"]))
        inertia = draw(st.sampled_from(["0.01", "0.1"]))
        lines += [f"  body{i + 1}: {{mass: {mass}, com: [{x2}, {y2}], angle: {angle}, inertia: {inertia}}}"]
        points.append((x2, y2, angle))
    lines += springs_and_dampers(draw, q, ", rest: 0.1")
    return "\n".join(lines) + "\n"


def springs_and_dampers(draw, coordinates, spring_extra=""):
    """Perhaps a spring (stiffness k) and perhaps a damper (coefficient b) on random coordinates."""
    lines = []
    if draw(st.booleans()):
        lines += ["springs:", f"  - {{stiffness: k, on: {draw(st.sampled_from(coordinates))}{spring_extra}}}"]
    if draw(st.booleans()):
        lines += ["dampers:", f"  - {{coefficient: b, on: {draw(st.sampled_from(coordinates))}}}"]
    return lines


@st.composite
def spatial_system(draw):
    """One or two rigid bodies, each turned by a sequence of rotations about random axes through
    all coordinates (no axis twice in a row, else two angles would act as one), with an offset
    centre of mass and a full inertia tensor; the first may ride on a cart."""
    n = draw(st.integers(1, 3))
    q = [sp.Symbol(f"q{i + 1}") for i in range(n)]
    cart = draw(st.booleans())
    coordinates = [str(s) for s in q] + (["x"] if cart else [])
    lines = ["name: random_spatial", f"coordinates: [{', '.join(coordinates)}]",
             "parameters: {g: 9.81, k: 2.0, b: 0.3}", "gravity: [0, 0, -g]", "bodies:"]
    rotation = {"x": lambda a: sp.rot_axis1(-a), "y": lambda a: sp.rot_axis2(-a), "z": lambda a: sp.rot_axis3(-a)}
    for number in range(draw(st.integers(1, 2))):
        axes = [draw(st.sampled_from("xyz"))]
        for _ in range(n - 1):
            axes.append(draw(st.sampled_from([a for a in "xyz" if a != axes[-1]])))
        R = sp.eye(3)
        for axis, angle in zip(axes, q):
            R = R * rotation[axis](angle)  # world-from-body, as the description's sequence means it
        offset = sp.Matrix([draw(st.sampled_from([sp.Rational(1, 2), 0, -sp.Rational(3, 10)])) for _ in range(3)])
        if offset == sp.zeros(3, 1):
            offset[2] = 1
        com = list(R * offset)
        if cart and number == 0:
            com[0] += sp.Symbol("x")
        # moments a rigid body can have (check verifies the triangle inequality), products included
        diagonal = [draw(st.sampled_from(["0.04", "0.05", "0.06"])) for _ in range(3)]
        products = [draw(st.sampled_from(["0", "0.001", "-0.002"])) for _ in range(3)]
        sequence = ", ".join(f"[{a}, {angle}]" for a, angle in zip(axes, q))
        lines += [f"  body{number + 1}:", f"    mass: {draw(st.sampled_from(['0.5', '1', '2']))}",
                  f"    com: [{', '.join(str(c) for c in com)}]", f"    rotation: [{sequence}]",
                  f"    inertia: [{', '.join(diagonal + products)}]"]
    if cart:
        lines += ["  cart: {mass: 1, com: [x, 0, 0]}"]
    lines += springs_and_dampers(draw, coordinates)
    if draw(st.booleans()):
        lines += ["inputs:", f"  u: {draw(st.sampled_from(coordinates))}"]
    return "\n".join(lines) + "\n"


@st.composite
def chain_system(draw):
    n = draw(st.integers(1, 3))
    rows = []
    for i in range(n):
        joint = draw(st.sampled_from(["revolute", "prismatic"]))
        moving = "theta" if joint == "prismatic" else "d"
        rows.append(f"    - {{joint: {joint}, coordinate: q{i + 1}, a: {draw(st.sampled_from(['0', '0.3']))}, "
                    f"alpha: {draw(st.sampled_from(['0', 'pi/2', '-pi/2']))}, {moving}: {draw(st.sampled_from(['0', '0.2']))}, "
                    f"mass: {draw(st.sampled_from(['1', '2']))}, com: [0.1, {draw(st.sampled_from(['0', '0.05']))}, 0], "
                    f"inertia: [0.02, 0.03, 0.04, {draw(st.sampled_from(['0', '0.001']))}, 0, 0]}}")
    convention = draw(st.sampled_from(["dh", "modified_dh"]))
    return (f"name: random_chain\nparameters: {{g: 9.81}}\nchain:\n  convention: {convention}\n  links:\n"
            + "\n".join(rows) + "\n")


@settings(max_examples=1000 if LONG else 15)
@given(text=st.one_of(planar_system(), spatial_system(), chain_system()))
def test_random_systems_have_every_property_and_agree_in_python_and_c(text, tmp_path):
    require_tool("gcc")
    path = tmp_path / "system.yaml"
    path.write_text(text)
    spec = load_spec(path)
    expanded, recursive = derive(build_model(spec)), derive(build_model(spec, expanded=False))
    for derived in (expanded, recursive):
        report = check(derived)
        assert report.ok, ([f for f in report.findings if not f.ok], text)
    py = import_python(recursive, tmp_path)
    c = CModel(recursive, tmp_path)
    n, m = c.n, c.m
    rng = np.random.default_rng(0)
    q, qd = rng.uniform(-1, 1, (2, n))
    u = rng.uniform(-1, 1, m)
    p = c.params()
    assert close(c.call("D", [q], n * n, p)[1].reshape(n, n), py.D(q))
    assert close(c.call("C", [q, qd], n * n, p)[1].reshape(n, n), py.C(q, qd))
    state = dict(zip(expanded.model.coordinates + expanded.model.velocities, np.concatenate([q, qd])))
    defaults = {p.symbol: p.default for p in expanded.model.parameters}
    reference = {name: np.array(getattr(expanded, name).xreplace(defaults).xreplace(state).evalf(), dtype=float)
                 for name in "DCGF"}
    assert close(py.D(q), reference["D"]) and close(py.C(q, qd), reference["C"])
    qdd = rng.uniform(-1, 1, n)
    tau = reference["D"] @ qdd + reference["C"] @ qd + reference["G"].ravel() + reference["F"].ravel()
    assert close(py.inverse_dynamics(q, qd, qdd), tau)
    status, qdd = c.call("forward_dynamics", [q, qd, u], n, p)
    assert status == 0 and close(qdd, py.forward_dynamics(q, qd, u), 1e-9)


@settings(max_examples=50 if LONG else 4, deadline=None)
@given(text=st.one_of(planar_system(), spatial_system(), chain_system()))
def test_latex_of_random_systems_compiles(text, tmp_path):
    from lagrangegen.emit.latex import render_latex
    from test_latex import pdflatex
    path = tmp_path / "system.yaml"
    path.write_text(text)
    (tmp_path / "system.tex").write_text(render_latex(derive(build_model(load_spec(path))), True))
    pdflatex(tmp_path, "system.tex")
