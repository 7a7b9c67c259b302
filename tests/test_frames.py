"""Named frames (issue 15): frame_F, jacobian_F and jacobian_dot_qd_F in Python and C, against
Pinocchio's frame placements, getFrameJacobian and getFrameClassicalAcceleration (both
LOCAL_WORLD_ALIGNED) on chains in both DH conventions with a tool frame of their own; and, for
bodies in the world (which Pinocchio does not describe), against central differences of the
generated placement."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import chain_path, pinocchio_chains
from generated import CModel, import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.examples import number, pinocchio_frame, pinocchio_model, random_chain_description, rot, se3
from lagrangegen.spec import load_spec
from lagrangegen.errors import SpecError

pin = pytest.importorskip("pinocchio")

TOOL = "frames:\n  tool: {body: link3, position: [0.1, -0.2, 0.05], rotation: [[z, 0.3], [x, -0.7]]}\n"


def c_frame_functions(c: CModel, frame: str, q, qd, params):
    """(position, rotation, J, J' q') from the generated C."""
    _, (position, rotation) = c.outputs(f"frame_{frame}", [q], (3, 9), params)
    _, (J,) = c.outputs(f"jacobian_{frame}", [q], (6 * c.n,), params)
    _, (a,) = c.outputs(f"jacobian_dot_qd_{frame}", [q, qd], (6,), params)
    return position, rotation.reshape(3, 3), J.reshape(6, c.n), a



@pytest.mark.parametrize("name, source", pinocchio_chains((5, 6)), ids=lambda x: x if isinstance(x, str) else "")
def test_frames_of_chains_equal_pinocchios(name, source, tmp_path):
    path = chain_path(name, source, tmp_path, TOOL)
    equations = derive_for_code(load_spec(path))
    frames = [f.name for f in equations.model.frames]
    links = len(load_spec(path).chain.links)
    assert f"link{links}" in frames  # the leaf link's own frame, by default
    model = pinocchio_model(path)
    for given in load_spec(path).frames:  # on a link's frame, placed there as the description says
        link = model.frames[model.getFrameId(given.body.text)]
        turn = np.eye(3)
        for step in given.rotation.sequence if given.rotation is not None else ():
            turn = turn @ rot(step.axis, number(step.angle))
        offset = [number(e) for e in given.position] if given.position is not None else (0, 0, 0)
        model.addFrame(pin.Frame(given.name.text, link.parentJoint, 0, link.placement * se3(turn, offset),
                                 pin.FrameType.OP_FRAME))
    data = model.createData()
    python, c = import_python(equations, tmp_path), CModel(equations, tmp_path)
    params = c.params()
    rng = np.random.default_rng(15)
    for _ in range(5):
        q, v = rng.uniform(-np.pi, np.pi, model.nq), rng.uniform(-2, 2, model.nq)
        for frame in frames:
            expected = pinocchio_frame(model, data, q, v, frame)
            ours = (*getattr(python, f"frame_{frame}")(q), getattr(python, f"jacobian_{frame}")(q),
                    getattr(python, f"jacobian_dot_qd_{frame}")(q, v))
            for got, want in zip(ours, expected):
                assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (frame, np.abs(got - want).max())
            for got, want in zip(c_frame_functions(c, frame, q, v, params), expected):
                assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (frame, np.abs(got - want).max())
    batch = rng.uniform(-1, 1, (4, model.nq))
    J = getattr(python, f"jacobian_{frames[0]}")(batch)
    assert J.shape == (4, 6, model.nq)
    assert np.allclose(J[2], getattr(python, f"jacobian_{frames[0]}")(batch[2]), rtol=1e-12, atol=1e-12)


WORLD_BODIES = """\
name: frames_in_the_world
coordinates: [theta, phi, x]
parameters: {m: 1.0, l: 0.5, g: 9.81, Ixx: 0.02, Iyy: 0.02, Izz: 0.001}
gravity: [0, 0, -g]
bodies:
  rod:
    mass: m
    com: [x - l*sin(theta)*cos(phi), -l*sin(theta)*sin(phi), -l*cos(theta)]
    rotation: [[z, phi], [y, theta]]
    inertia: [Ixx, Iyy, Izz]
  cart: {mass: 2*m, com: [x, 0, 0]}
frames:
  tip: {body: rod, position: [0, 0.1, -l], rotation: [[x, 0.4]]}
  pivot: {body: cart}
"""

PLANAR = """\
name: planar_frames
coordinates: [q1, q2]
parameters: {m: 1.0, l: 1.0, I: 0.1, g: 9.81}
gravity: [0, -g]
bodies:
  link1: {mass: m, com: [l/2*cos(q1), l/2*sin(q1)], angle: q1, inertia: I}
  link2: {mass: m, com: [l*cos(q1) + l/2*cos(q1 + q2), l*sin(q1) + l/2*sin(q1 + q2)], angle: q1 + q2, inertia: I}
frames:
  tip: {body: link2, position: [l/2, 0, 0]}
"""


@pytest.mark.parametrize("text", [WORLD_BODIES, PLANAR], ids=["spatial", "planar"])
def test_frames_of_bodies_in_the_world_are_the_derivatives_of_their_placement(text, tmp_path):
    """v = J q' and [w]x = R' R^T, and J' q' = d(J q')/dt at q'' = 0, by central differences of the
    generated placement; for the planar arm the tip is also where the arm's geometry puts it."""
    path = tmp_path / "frames.yaml"
    path.write_text(text)
    equations = derive_for_code(load_spec(path))
    python = import_python(equations, tmp_path)
    n = len(equations.model.coordinates)
    rng = np.random.default_rng(3)
    h = 1e-6
    for frame in (f.name for f in equations.model.frames):
        place, jacobian = getattr(python, f"frame_{frame}"), getattr(python, f"jacobian_{frame}")
        for _ in range(4):
            q, v = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
            (p_plus, R_plus), (p_minus, R_minus) = place(q + h * v), place(q - h * v)
            _, R = place(q)
            J = jacobian(q)
            assert np.allclose(J[:3] @ v, (p_plus - p_minus) / (2 * h), atol=1e-7)
            spin = (R_plus - R_minus) / (2 * h) @ R.T
            assert np.allclose(J[3:] @ v, [spin[2, 1], spin[0, 2], spin[1, 0]], atol=1e-7)
            assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
            rate = (jacobian(q + h * v) @ v - jacobian(q - h * v) @ v) / (2 * h)
            assert np.allclose(getattr(python, f"jacobian_dot_qd_{frame}")(q, v), rate, atol=1e-6)
    if "planar" in text:
        q = np.array([0.3, -1.1])
        tip, _ = python.frame_tip(q)
        assert np.allclose(tip, [np.cos(0.3) + np.cos(-0.8), np.sin(0.3) + np.sin(-0.8), 0], atol=1e-12)


@pytest.mark.parametrize("frames, message", [
    ("  tool: {body: nothing}\n", "'nothing' is not a body or chain link"),
    ("  tool: {body: link1, position: [q1, 0, 0]}\n", "cannot depend on the coordinates"),
    ("  tool: {body: link1, speed: 3}\n", "unknown key 'speed'"),
    ("  dot_qd_x: {body: link1}\n", "cannot start with 'dot_qd_'"),
    ("  tool: {body: link1, position: [0, 0]}\n", "position"),
], ids=["no such body", "moving position", "unknown key", "clashing name", "two components"])
def test_bad_frames_are_located(frames, message, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(random_chain_description(1, "dh", links=2) + "frames:\n" + frames)
    with pytest.raises(SpecError) as error:
        derive_for_code(load_spec(path))
    assert message in str(error.value)
    assert error.value.where is not None and error.value.where.line >= 9
