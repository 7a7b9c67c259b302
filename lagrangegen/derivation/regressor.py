"""The regressor: inverse dynamics as Y(q, q', q'') pi, linear in the inertial parameters pi,
and the base parameters, the identifiable combinations of them.

The parameters (`standard_parameters`):
- each link of a chain or tree, and each body on a joint: its standard inertial parameters in its
  own frame (the one its com and inertia are given in: standard DH's frame at the link's far end,
  modified DH's and URDF's at the joint), in Pinocchio's order
      m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz   (inertia about the frame's origin);
  links on fixed joints are merged into the link that carries them, as Pinocchio merges them
  (model.chain.fixed_links_carried);
- each body of a system described by explicit bodies: its mass, and its inertia about its centre
  of mass in its axes (1 entry planar, 6 spatial): its com is where the description puts it;
- each motor: its rotor's inertia (the ratio stays in Y);
- each viscous and Coulomb coefficient (joint damping, dampers);
- and, where the description has forces of its own terms (springs, `potential`, `kinetic`),
  one last column of them, whose parameter is 1.

The links' columns come from the recursions' own kinematics (derivation.spatial): for link k moving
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

from dataclasses import dataclass, replace

import numpy as np

from lagrangegen.algebra import E, to_engine
from lagrangegen.derivation.spatial import (_added, _force_cross, _inertia_times, _pair, joint_kinematics,
                                        joint_motions)
from lagrangegen.model.bodies import angular_acceleration, linear_acceleration
from lagrangegen.model.inertia import placed
from lagrangegen.model.kinematics import cross

STANDARD = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")  # Pinocchio's order
_ROTATIONAL = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))  # Ixx, Ixy, Iyy, Ixz, Iyz, Izz

# A column is independent of those kept before it where the part of it they do not explain is
# larger than this, relative to its own size (over the sampled states).
BASE_TOLERANCE = 1e-8
SAMPLED_STATES = 30  # at least; and at least three rows of Y per parameter
ZERO_COLUMN = 1e-11  # a column this small against the largest is zero (what remains is rounding)
COEFFICIENT_FLOOR = 1e-9  # a combination's coefficient below this (between unit columns) is zero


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
    gravity = model.joints_gravity if model.joints_gravity is not None else E.zeros(3, 1)
    velocities, accelerations = joint_kinematics(joints, qd, gravity, keep, qdd)
    motions = joint_motions(joints, keep)
    for k in (k for k, joint in enumerate(joints) if joint.index is not None):
        joint = joints[k]  # (with the links it carries on fixed joints: model.chain.fixed_links_carried)
        rotation, origin = joint.body_frame if joint.body_frame is not None else (E.eye(3), E.zeros(3, 1))
        inverse = (rotation.T, -(rotation.T * origin))
        own = placed(joint.inertia, *inverse)  # in the link's own frame
        velocity, acceleration = velocities[k], accelerations[k]
        for label, unit, value in zip(STANDARD, _unit_inertias(), _standard_vector(own)):
            inertia = placed(unit, rotation, origin)  # the unit parameter, in the recursion's frame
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
        column = jacobian.T * (jacobian * qdd_column + linear_acceleration(body, q, qd))
        if body.height is not None:
            column = column - E.Matrix([body.height.diff(x) for x in q])
        columns.append(column)
        names.append(f"{body.name}.m")
        values.append(body.mass)
    if body.inertia is None:
        return
    jacobian = body.angular_jacobian
    angular = jacobian * qd_column
    acceleration = jacobian * qdd_column + angular_acceleration(body, q, qd)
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
    states: int = 0  # how many random states Y was sampled at


def base_parameters(Y_samples: np.ndarray, names: tuple[str, ...]) -> BaseParameters:
    """The base parameters from Y sampled at random states (states x n x p), see the module's text."""
    if Y_samples.shape[-1] == 0:  # no parameters (massless bodies only)
        return BaseParameters((), np.zeros((0, 0)), ())
    W = Y_samples.reshape(-1, Y_samples.shape[-1])
    sizes = np.linalg.norm(W, axis=0)
    finite = np.isfinite(sizes)
    largest = sizes[finite].max(initial=0.0)
    usable = finite & (sizes > ZERO_COLUMN * largest)  # (a column of rounding errors is a zero column)
    scaled = W / np.where(usable, sizes, 1.0)  # unit columns: rotor inertias times ratio^2 ~ 1e4 meet m cx ~ 1
    kept, basis = [], []
    for j in _preference(names):
        if not usable[j]:
            continue
        residual = scaled[:, j].copy()
        for _ in range(2):  # (twice: Gram-Schmidt loses orthogonality once)
            for b in basis:
                residual -= (b @ residual) * b
        if np.linalg.norm(residual) > BASE_TOLERANCE:
            kept.append(int(j))
            basis.append(residual / np.linalg.norm(residual))
    kept.sort()
    combination = np.zeros((len(kept), W.shape[1]))
    if kept:
        solution, *_ = np.linalg.lstsq(scaled[:, kept], np.where(usable, scaled, 0.0), rcond=None)
        solution[np.abs(solution) < COEFFICIENT_FLOOR] = 0.0  # what the sampling's rounding leaves
        combination = solution * np.where(usable, sizes, 0.0)[None, :] / sizes[kept][:, None]
        combination = np.array([[float(f"{k:.11g}") for k in row] for row in combination])  # (0.99999999998 is 1)
        for row, j in enumerate(kept):
            combination[:, j] = 0.0
            combination[row, j] = 1.0
    return BaseParameters(tuple(kept), combination, tuple(_combination_text(row, names) for row in combination))


def _preference(names: tuple[str, ...]) -> list[int]:
    """The order columns are tried in: body by body as given, within a body its rotational
    inertia first and its mass last (Izz, Iyz, ..., m cx, m), so that masses and first moments
    regroup into inertias, as in the classical base parameters (ZZ1 + a2^2 m2 + ...)."""
    first: dict[str, int] = {}
    for j, name in enumerate(names):
        first.setdefault(name.rsplit(".", 1)[0], j)
    return sorted(range(len(names)), key=lambda j: (first[names[j].rsplit(".", 1)[0]], -j))


def _combination_text(row: np.ndarray, names: tuple[str, ...]) -> str:
    """'link2.Izz + 0.0441*link3.m - ...'."""
    parts = []
    for coefficient, name in zip(row, names):
        if coefficient == 0:
            continue
        size = f"{abs(coefficient):.11g}"
        term = name if size == "1" else f"{size}*{name}"
        parts.append((" - " if coefficient < 0 else " + ") + term if parts else ("-" if coefficient < 0 else "") + term)
    return "".join(parts)


def sampled_base_parameters(equations) -> BaseParameters:
    """The base parameters of recursive equations (with a regressor), from Y at random states
    (a fixed seed: the same description gives the same combinations), the parameters at their
    defaults (1 where there is none)."""
    from lagrangegen.model.namespace import acceleration_symbol
    from lagrangegen.numeric import evaluated

    model, found = equations.model, equations.engine.regressor
    n, p = found.Y.shape
    arguments = list(model.coordinates) + list(model.velocities) + [acceleration_symbol(x) for x in model.coordinates]
    values = {parameter.symbol: parameter.default if parameter.default is not None else 1.0
              for parameter in model.parameters}
    states = max(SAMPLED_STATES, 3 * p // max(n, 1) + 1)
    rng = np.random.default_rng(0)
    points = np.vstack([rng.uniform(-np.pi, np.pi, (n, states)), rng.uniform(-2, 2, (2 * n, states))])
    values.update(zip(arguments, points))
    entries = evaluated(list(found.Y), equations.engine.intermediates, values)
    samples = np.array([np.broadcast_to(np.asarray(e, dtype=float), (states,)) for e in entries]).reshape(n, p, states)
    samples = samples.transpose(2, 0, 1)
    with np.errstate(all="ignore"):  # (huge values overflow in the norms: such columns are not used)
        return replace(base_parameters(samples, found.names), states=states)
