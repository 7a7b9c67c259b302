"""The regressor: inverse dynamics as Y(q, q', q'') pi, linear in the inertial parameters pi,
and the base parameters, the identifiable combinations of them.

The parameters (`standard_parameters`):
- each link of a chain or tree, and each body on a joint: its standard inertial parameters in its
  own frame (the one its com and inertia are given in: standard DH's frame at the link's far end,
  modified DH's and URDF's at the joint), in Pinocchio's order
      m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz   (inertia about the frame's origin);
  links on fixed joints are merged into the link that carries them, as Pinocchio merges them;
- each body of a system described by explicit bodies: its mass, and its inertia about its centre
  of mass in its axes (1 entry planar, 6 spatial): its com is where the description puts it;
- each motor: its rotor's inertia (the ratio stays in Y);
- each viscous and Coulomb coefficient (joint damping, dampers);
- and, where the description has forces of its own terms (springs, `potential`, `kinetic`),
  one last column of them, whose parameter is 1.

The links' columns come from the recursions' own kinematics (derive.spatial): for link k moving
at v_k with spatial acceleration a_k (gravity as the base accelerating upwards) and each unit
parameter e_j, the force I(e_j) a_k + v_k x* I(e_j) v_k, paired with the motion of every joint
below it expressed in link k's axes. No expression is differentiated or expanded.

Base parameters (`base_parameters`): the columns of Y are stacked over random states and taken
in order, each kept where it is independent of those kept before it (Gram-Schmidt, residual above
BASE_TOLERANCE relative to the column): Y_base = Y[:, kept], and the others are combinations
Y[:, other] = Y_base K, found by least squares, so that Y pi = Y_base (pi_kept + K pi_other).
The sampling is numeric, at the parameters' default values: where the geometry is symbolic, the
combinations hold for those values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lagrangegen.algebra import E, to_engine
from lagrangegen.derive.spatial import (_added, _force_cross, _inertia_in_parent, _inertia_times, _link_inertia,
                                        _pair, _placed, _subspace, _twist_in_link, joint_kinematics, tree_parents)
from lagrangegen.model.kinematics import cross, rate

STANDARD = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")  # Pinocchio's order
_ROTATIONAL = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))  # Ixx, Ixy, Iyy, Ixz, Iyz, Izz

# A column is independent of those kept before it where the part of it they do not explain is
# larger than this, relative to its own size (over the sampled states).
BASE_TOLERANCE = 1e-8
SAMPLED_STATES = 30  # at least; and at least three rows of Y per parameter


@dataclass(frozen=True, repr=False)
class Regressor:
    names: tuple[str, ...]  # of the parameters, in order (PARAMETER_VECTOR_NAMES)
    values: tuple  # each parameter as an engine expression of the description's parameters
    Y: object  # n x p engine matrix, in q, q', q'' (and the intermediates of the equations' tape)


def _unit_inertias():
    """(mass, first moment, rotational inertia about the origin) with one standard parameter 1."""
    units = [(E.Integer(1), E.zeros(3, 1), E.zeros(3, 3))]
    for axis in range(3):
        moment = E.zeros(3, 1)
        moment[axis] = 1
        units.append((E.Integer(0), moment, E.zeros(3, 3)))
    for a, b in _ROTATIONAL:
        rotational = E.zeros(3, 3)
        rotational[a, b] = rotational[b, a] = 1
        units.append((E.Integer(0), E.zeros(3, 1), rotational))
    return units


def _standard_vector(inertia) -> list:
    mass, moment, rotational = inertia
    return [mass, *moment, *(rotational[a, b] for a, b in _ROTATIONAL)]


def regressor(model, qd, qdd, keep, rest) -> Regressor:
    """Y and pi of the model (see the module's text); `rest` (n x 1) the forces of the
    description's own terms, which get a column of their own where they are not zero."""
    n = len(qd)
    columns, names, values = [], [], []
    if model.joints is not None:
        _links(model, qd, qdd, keep, columns, names, values)
    for body in model.bodies:
        if model.joints is None or body.linear_jacobian is None:  # with joints, their rotors only
            _body(body, model, qd, qdd, columns, names, values)
    for term in model.friction_terms:
        columns.append(E.Matrix([to_engine(e) for e in term.column]))
        names.append(term.name)
        values.append(to_engine(term.value))
    if any(e != 0 for e in rest):
        columns.append(rest)
        names.append("other")  # forces of the description's own terms, times 1
        values.append(E.Integer(1))
    Y = E.zeros(n, len(columns))
    for j, column in enumerate(columns):
        for i in range(n):
            Y[i, j] = column[i]
    return Regressor(tuple(names), tuple(values), Y)


def _links(model, qd, qdd, keep, columns, names, values) -> None:
    """The columns of each moving link (with the fixed ones it carries), 10 each."""
    joints = model.joints
    n = len(qd)
    parents = tree_parents(joints)
    gravity = model.joints_gravity if model.joints_gravity is not None else E.zeros(3, 1)
    velocities, accelerations = joint_kinematics(joints, qd, gravity, keep, qdd)
    carrier = []  # the moving joint each link rides on (-1: the base)
    motions = []  # per link: [(coordinate, twist of that joint in this link's axes)] of the joints below it
    for k, joint in enumerate(joints):
        parent = parents[k]
        above = motions[parent] if parent >= 0 else []
        motion = [(index, keep(_twist_in_link(twist, joint))) for index, twist in above]
        if joint.index is not None:
            motion.append((joint.index, _subspace(joint)))
        motions.append(motion)
        carrier.append(k if joint.index is not None else (carrier[parent] if parent >= 0 else -1))
    groups = {k: E.Integer(0) for k in range(len(joints)) if joints[k].index is not None}
    composite = {k: None for k in groups}
    for c in range(len(joints) - 1, -1, -1):  # each link's inertia, carried to the link it rides on
        if carrier[c] < 0:
            continue
        inertia, at = _link_inertia(joints[c]), c
        while at != carrier[c]:
            inertia, at = _inertia_in_parent(inertia, joints[at]), parents[at]
        total = composite[carrier[c]]
        composite[carrier[c]] = inertia if total is None else _added(inertia, total)
    for k in sorted(groups):
        joint = joints[k]
        rotation, origin = joint.body_frame if joint.body_frame is not None else (E.eye(3), E.zeros(3, 1))
        inverse = (rotation.T, -(rotation.T * origin))
        own = _placed(composite[k], *inverse)  # in the link's own frame
        velocity, acceleration = velocities[k], accelerations[k]
        for label, unit, value in zip(STANDARD, _unit_inertias(), _standard_vector(own)):
            inertia = _placed(unit, rotation, origin)  # the unit parameter, in the recursion's frame
            force = _added(_inertia_times(inertia, *acceleration), _force_cross(velocity, _inertia_times(inertia, *velocity)))
            force = keep(force)
            column = E.zeros(n, 1)
            for index, twist in motions[k]:
                column[index] += _pair(twist, force)
            columns.append(column)
            names.append(f"{joint.name}.{label}")
            values.append(value)


def _body(body, model, qd, qdd, columns, names, values) -> None:
    """The columns of an explicit body (mass; inertia about its com) or a motor's rotor."""
    q = [to_engine(s) for s in model.coordinates]
    qd_column, qdd_column = E.Matrix(qd), E.Matrix(qdd)
    if body.linear_jacobian is not None and body.mass != 0:
        jacobian = body.linear_jacobian
        velocity = jacobian * qd_column
        acceleration = jacobian * qdd_column + (body.linear_rate if body.linear_rate is not None
                                                else rate(velocity, q, qd))
        if body.linear_axes is not None:
            acceleration = acceleration + cross(body.linear_axes * qd_column, velocity)
        column = jacobian.T * acceleration
        if body.height is not None:
            column = column - E.Matrix([body.height.diff(x) for x in q])
        columns.append(column)
        names.append(f"{body.name}.m")
        values.append(body.mass)
    if body.inertia is None:
        return
    jacobian = body.angular_jacobian
    angular = jacobian * qd_column
    acceleration = jacobian * qdd_column + (body.angular_rate if body.angular_rate is not None
                                            else rate(angular, q, qd))
    if body.inertia.shape == (1, 1):
        columns.append(jacobian.T * acceleration)
        names.append(f"{body.name}.{'J' if body.linear_jacobian is None else 'I'}")  # a rotor: J
        values.append(body.inertia[0, 0])
        return
    for (a, b), label in zip(_ROTATIONAL, STANDARD[4:]):
        unit = E.zeros(3, 3)
        unit[a, b] = unit[b, a] = 1
        columns.append(jacobian.T * (unit * acceleration + cross(angular, unit * angular)))
        names.append(f"{body.name}.{label}")
        values.append(body.inertia[a, b])


@dataclass(frozen=True, repr=False)
class BaseParameters:
    kept: tuple[int, ...]  # the columns of Y that make the base regressor
    combination: np.ndarray  # K (kept x p): base parameters = K @ pi (1 on the kept themselves)
    names: tuple[str, ...]  # each base parameter as its combination of the standard ones


def base_parameters(Y_samples: np.ndarray, names: tuple[str, ...]) -> BaseParameters:
    """The base parameters from Y sampled at random states (states x n x p), see the module's text."""
    W = Y_samples.reshape(-1, Y_samples.shape[-1])
    kept, basis = [], []
    for j in range(W.shape[1]):
        column = W[:, j]
        size = np.linalg.norm(column)
        if not np.isfinite(size) or size == 0:
            continue
        residual = column.copy()
        for _ in range(2):  # (twice: Gram-Schmidt loses orthogonality once)
            for b in basis:
                residual -= (b @ residual) * b
        if np.linalg.norm(residual) > BASE_TOLERANCE * size:
            kept.append(j)
            basis.append(residual / np.linalg.norm(residual))
    combination = np.zeros((len(kept), W.shape[1]))
    if kept:
        solution, *_ = np.linalg.lstsq(W[:, kept], W, rcond=None)
        solution[np.abs(solution) < 1e-10] = 0.0
        for row, j in enumerate(kept):
            solution[:, j] = 0.0
            solution[row, j] = 1.0
        combination = solution
    return BaseParameters(tuple(kept), combination, tuple(_combination_text(row, names) for row in combination))


def _combination_text(row: np.ndarray, names: tuple[str, ...]) -> str:
    """'link2.Izz + 0.0441*link3.m - ...' (coefficients to 12 significant digits)."""
    parts = []
    for coefficient, name in zip(row, names):
        if coefficient == 0:
            continue
        size = f"{abs(coefficient):.12g}"
        term = name if size == "1" else f"{size}*{name}"
        parts.append((" - " if coefficient < 0 else " + ") + term if parts else ("-" if coefficient < 0 else "") + term)
    return "".join(parts)
