"""Inputs that are forces or torques on a body (issue 12, deliverable 6): B's column is J^T of
the direction, which need not be a gradient. Against hand derivations (a top in Euler angles,
a pendulum pushed at its tip), against the power the force or torque delivers computed
independently from the body's rotation and position, and for the located errors."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import code_equations_of, equations_of
from generated import import_python
from lagrangegen.errors import SpecError
from lagrangegen.spec import load_spec
from lagrangegen.model import build_model
from test_lecture_examples import symbols

TOP = """
name: top
coordinates: [phi, theta, psi]
parameters: {m: 1.0, l: 0.5, A: 0.1, Cz: 0.05, g: 9.81}
gravity: [0, 0, -g]
inputs:
  spin: {torque: [0, 0, 1], body: top, axes: body}   # about the top's own axis
  yaw: {torque: [0, 0, 1], body: top}                # about the vertical
  push: {force: [1, 0, 0], body: top, at: [0, 0, h], axes: body}
bodies:
  top:
    mass: m
    com: [l*sin(theta)*sin(phi), -l*sin(theta)*cos(phi), l*cos(theta)]
    rotation: [[z, phi], [x, theta], [z, psi]]       # world-from-body, ZXZ Euler angles
    inertia: [A, A, Cz]
"""


def _top(write_spec):
    return write_spec(TOP.replace("g: 9.81}", "g: 9.81, h: 0.2}"))


def test_torque_about_a_body_axis_of_a_top_in_euler_angles(write_spec):
    """By hand: the body-z component of the angular velocity is phi' cos(theta) + psi', the
    world-z one phi' + psi' cos(theta): those are the torques' columns (neither is a gradient)."""
    eq = equations_of(_top(write_spec))
    phi, theta, psi = symbols("phi theta psi")
    assert sp.simplify(eq.B[:, 0] - sp.Matrix([sp.cos(theta), 0, 1])) == sp.zeros(3, 1)
    assert sp.simplify(eq.B[:, 1] - sp.Matrix([1, 0, sp.cos(theta)])) == sp.zeros(3, 1)


def test_force_at_a_body_point_delivers_its_power(write_spec):
    """Column . q' = f . v of the point, with v differentiated here from R and the com (sympy),
    and the force turned to world axes by R: independent of the model's Jacobians."""
    eq = equations_of(_top(write_spec))
    phi, theta, psi, l, h = symbols("phi theta psi l h")
    rates = sp.Matrix(eq.model.velocities)
    t = sp.Symbol("t")
    angles = [sp.Function(n)(t) for n in ("phi", "theta", "psi")]
    back = dict(zip(angles, (phi, theta, psi)))
    R = sp.rot_axis3(-angles[0]) * sp.rot_axis1(-angles[1]) * sp.rot_axis3(-angles[2])  # world-from-body
    com = l * sp.Matrix([sp.sin(angles[1]) * sp.sin(angles[0]), -sp.sin(angles[1]) * sp.cos(angles[0]),
                         sp.cos(angles[1])])
    point = com + R * sp.Matrix([0, 0, h])
    velocity = point.diff(t)
    velocity = velocity.subs({a.diff(t): v for a, v in zip(angles, rates)}).subs(back)
    power = ((R * sp.Matrix([1, 0, 0])).subs(back).T * velocity)[0]
    assert sp.simplify((eq.B[:, 2].T * rates)[0] - power) == 0


def test_torque_on_a_chain_link_and_on_a_body_on_a_joint(write_spec):
    """A planar 2R chain turning about z: a world-z torque on link 2 acts on both joints (1, 1); a
    Furuta pendulum's torque about the pendulum's hinge axis (body x) acts on q2 alone."""
    chain = equations_of(write_spec("""
        name: arm
        parameters: {g: 9.81}
        gravity: [0, -g, 0]
        inputs: {wrist: {torque: [0, 0, 1], body: link2}, tip: {force: [0, 1, 0], body: link2, at: [0, 0, 0]}}
        chain:
          convention: dh
          links:
            - {joint: revolute, coordinate: q1, a: 1, mass: 1, com: [-0.5, 0, 0], inertia: [0, 0, 0.1]}
            - {joint: revolute, coordinate: q2, a: 1, mass: 1, com: [-0.5, 0, 0], inertia: [0, 0, 0.1]}
        """))
    q1, q2 = symbols("q1 q2")
    assert chain.B[:, 0] == sp.Matrix([1, 1])
    # a world-y force at link 2's frame origin (the arm's tip): d(tip y)/dq
    tip_y = sp.sin(q1) + sp.sin(q1 + q2)
    assert sp.simplify(chain.B[:, 1] - sp.Matrix([tip_y.diff(q1), tip_y.diff(q2)])) == sp.zeros(2, 1)
    from test_bodies_on_joints import FURUTA
    furuta = equations_of(write_spec(FURUTA.replace("inputs: {tau: q1}", "inputs:\n  hinge: {torque: [1, 0, 0], "
                                                                          "body: pendulum, axes: body}"), "furuta.yaml"))
    assert furuta.B == sp.Matrix([[0], [1]])


def test_generated_code_takes_the_forces_columns(write_spec, tmp_path):
    path = _top(write_spec)
    module = import_python(code_equations_of(path), tmp_path)
    eq = equations_of(path)
    q = np.array([0.3, 0.7, -0.4])
    values = {s: v for s, v in zip(eq.model.coordinates, q)}
    values.update({p.symbol: p.default for p in eq.model.parameters})
    expected = np.array(eq.B.subs(values), dtype=float)
    assert np.allclose(module.B(q), expected, atol=1e-12)


@pytest.mark.parametrize("inputs, message", [
    ("{u: {torque: [0, 0, 1]}}", "needs the 'body'"),
    ("{u: {torque: [0, 0, 1], body: nobody}}", "no body or chain link 'nobody'"),
    ("{u: {torque: [0, 0, 1], body: top, at: [0, 0, 1]}}", "'at' is for a force"),
    ("{u: {torque: [0, 0, 1], body: top, axes: sideways}}", "axes must be 'world' or 'body'"),
    ("{u: {on: theta, torque: [0, 0, 1], body: top}}", "give one of"),
    ("{u: {on: theta, body: top}}", "'body' belongs to a torque or force"),
    ("{u: {torque: [1], body: top}}", "has 3 components"),
    ("{u: {force: [1, 0, 0], body: top, at: [1, 2]}}", "'at' has 2 components"),
])
def test_bad_forces_are_located_errors(inputs, message, write_spec):
    text = TOP.replace("g: 9.81}", "g: 9.81, h: 0.2}")
    start, end = text.index("inputs:"), text.index("bodies:")
    path = write_spec(text[:start] + f"inputs: {inputs}\n" + text[end:])
    with pytest.raises(SpecError) as error:
        build_model(load_spec(path))
    assert message in str(error.value)
    assert error.value.where is not None and error.value.where.line >= 1
