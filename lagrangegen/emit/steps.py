"""`--steps`: the derivation as a lecture shows it, for text and LaTeX.

Each body's position and velocity, the energies T, V and Rayleigh's R, the Lagrangian, then per
coordinate dL/dq'_i, d/dt dL/dq'_i, dL/dq_i and the Euler-Lagrange equation; D, C, G follow as
always. Computed here the long way, from the bodies (independent of how D, C, G were derived),
for systems small enough to read: at most MAX_COORDINATES coordinates in the expanded formulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.derivation import Equations
from lagrangegen.emit.readable import decimals, readable
from lagrangegen.errors import SpecError
from lagrangegen.model.namespace import acceleration_symbol
from lagrangegen.trig import canonical

MAX_COORDINATES = 6  # (a free body: the quadrotor, the satellite)


@dataclass(frozen=True)
class Row:
    # "position", "velocity", "angular", "T_body", "T", "V", "R", "L", "p", "dp", "dq", "EL",
    # "phi" and "rate" (a holonomic and a velocity constraint's row)
    kind: str
    subject: str  # the body's or coordinate's name ("" for T, V, R, L; a constraint row's number)
    value: sp.Expr  # (for "EL": the left side; the right side is `right`)
    right: sp.Expr | None = None


@dataclass(frozen=True)
class Step:
    title: str
    rows: tuple[Row, ...]
    subject: str | None = None  # the coordinate a step is about, after its title: typeset by each format


# The derivation's own symbols: the kinetic and potential energy, Rayleigh's function, the
# Lagrangian. A description may declare the same letters (R a radius, L a length): the steps then
# print these distinctly (text T*, LaTeX \mathcal{T}) and say so.
DERIVATION_SYMBOLS = {"T": "the kinetic energy", "V": "the potential energy", "R": "Rayleigh's dissipation function",
                      "L": "the Lagrangian"}


def clashing_symbols(model) -> list[str]:
    """The derivation's symbols that the description also declares, in DERIVATION_SYMBOLS' order."""
    declared = {s.name for s in (*model.coordinates, *(p.symbol for p in model.parameters),
                                 *(u.symbol for u in model.inputs))}
    return [symbol for symbol in DERIVATION_SYMBOLS if symbol in declared]


def derivation_symbols(model, distinct) -> dict[str, str]:
    """How each derivation symbol prints: itself, or distinct(symbol) where the description
    declares the same name."""
    clashing = clashing_symbols(model)
    return {symbol: distinct(symbol) if symbol in clashing else symbol for symbol in DERIVATION_SYMBOLS}


def clash_note(clashing: list[str], shown, declared=lambda symbol: symbol) -> str:
    """What the steps say where a symbol is printed distinctly: shown(symbol) is how, declared(symbol)
    how the description's name of the same letters prints."""
    meanings = ", ".join(f"{shown(symbol)} is {DERIVATION_SYMBOLS[symbol]}" for symbol in clashing)
    names = ", ".join(declared(symbol) for symbol in clashing)
    return f"{meanings} ({names}: the description's own {'name' if len(clashing) == 1 else 'names'})"


def derivation_steps(equations: Equations, digits: int) -> tuple[Step, ...]:
    model = equations.model
    n = len(model.coordinates)
    if model.free_flyer is not None:  # (its velocities are no coordinate's rates)
        raise SpecError(None, f"--steps shows Lagrange's equations in q and q'; {model.name}'s free-flyer has its "
                              "equations in v, the base's velocity in its own axes: orientation: zyx (roll-pitch-yaw "
                              "coordinates) gives the textbook derivation, step by step")
    if equations.formulation != "expanded" or n > MAX_COORDINATES:
        raise SpecError(None, f"--steps shows the derivation of systems of at most {MAX_COORDINATES} coordinates in "
                              f"the expanded form (a page each step); {model.name} has {n} coordinates"
                              f"{'' if equations.formulation == 'expanded' else ' and is too large to expand'}")
    q, qd = model.coordinates, model.velocities
    qdd = [acceleration_symbol(x) for x in q]
    to_sympy = model.symbols.to_sympy
    tidy = lambda e: readable(decimals(sp.expand(e), digits), model.masses, (*qdd, *qd))
    rate = lambda e: sum((sp.diff(e, x) * v for x, v in zip(q, qd)), sp.Integer(0))

    bodies, energies = [], []
    for body in model.bodies:
        kinetic = sp.Integer(0)
        if body.linear_jacobian is not None and body.mass != 0:
            if body.linear_axes is None and body.position is not None:  # a centre of mass given in the world
                position = sp.Matrix([to_sympy(canonical(e)) for e in body.position])
                velocity = position.applyfunc(rate)
                bodies.append(Row("position", body.name, _vector(position, tidy)))
                bodies.append(Row("velocity", body.name, _vector(velocity, tidy)))
            else:  # on a link's or joint's frame: the centre of mass's velocity in those axes
                velocity = sp.Matrix(to_sympy_matrix(body.linear_jacobian, to_sympy)) * sp.Matrix(qd)
                bodies.append(Row("velocity_axes", body.name, _vector(velocity, tidy)))
            kinetic += to_sympy(body.mass) * (velocity.T * velocity)[0, 0] / 2
        if body.inertia is not None and body.angular_jacobian is not None:
            omega = (sp.Matrix(to_sympy_matrix(body.angular_jacobian, to_sympy)) * sp.Matrix(qd))
            bodies.append(Row("angular", body.name, _vector(omega, tidy)))
            inertia = sp.Matrix(to_sympy_matrix(body.inertia, to_sympy))
            kinetic += (omega.T * inertia * omega)[0, 0] / 2
        if kinetic != 0:
            energies.append(Row("T_body", body.name, tidy(kinetic)))
    T = sum((r.value for r in energies), sp.Integer(0)) + model.extra_kinetic
    V, R = model.total_potential, model.dissipation
    lagrangian = T - V
    totals = [Row("T", "", tidy(T)), Row("V", "", tidy(V))] + ([Row("R", "", tidy(R))] if R != 0 else [])
    steps = [Step("Positions and velocities of the bodies", tuple(bodies))] if bodies else []
    steps += [Step("Energies", tuple(energies) + tuple(totals)), Step("The Lagrangian", (Row("L", "", tidy(lagrangian)),))]
    inputs = sp.Matrix([u.symbol for u in model.inputs]) if model.inputs else None
    forces = equations.B * inputs if inputs is not None else sp.zeros(n, 1)
    if model.constraints:  # each row's multiplier pushes along its row of A: A^T lambda joins the forces
        steps.append(Step("The constraints", tuple(
            Row("phi", str(k), tidy(r.residual)) if r.holonomic else
            Row("rate", str(k), tidy(sum((a * v for a, v in zip(r.row, qd)), r.rest)))
            for k, r in enumerate(model.constraints, start=1))))
        forces += sp.Matrix([sum((r.row[i] * r.multiplier for r in model.constraints), sp.Integer(0))
                             for i in range(n)])
    for i, (x, v) in enumerate(zip(q, qd)):
        momentum = sp.diff(lagrangian, v)
        derivative = rate(momentum) + sum((sp.diff(momentum, a) * b for a, b in zip(qd, qdd)), sp.Integer(0))
        gradient = sp.diff(lagrangian, x)
        left = derivative - gradient + sp.diff(R, v) + model.friction[i]
        steps.append(Step("The Euler-Lagrange equation of", (
            Row("p", x.name, tidy(momentum)), Row("dp", x.name, tidy(derivative)), Row("dq", x.name, tidy(gradient)),
            Row("EL", x.name, tidy(left), tidy(forces[i]))), x.name))
    return tuple(steps)


def labelled(steps: tuple[Step, ...], text_label, vector_label) -> list[dict]:
    """The steps as {"title", "rows": [(label, value)]} with labels made by the format's
    functions: text_label(row) for a scalar row, vector_label(row, axis) for a component."""
    out = []
    for step in steps:
        rows = []
        for row in step.rows:
            if isinstance(row.value, sp.MatrixBase):
                axes = "xyz" if len(row.value) > 1 else ("",)
                rows.extend((vector_label(row, axis), e) for axis, e in zip(axes, row.value))
            else:
                rows.append((text_label(row), row.value))
        out.append({"title": step.title, "subject": step.subject, "rows": rows})
    return out


def to_sympy_matrix(matrix, to_sympy) -> list[list]:
    return [[to_sympy(matrix[i, j]) for j in range(matrix.shape[1])] for i in range(matrix.shape[0])]


def _vector(vector: sp.Matrix, tidy) -> sp.Matrix:
    return sp.ImmutableMatrix([tidy(e) for e in vector])
