"""`lagrangegen simulate`: the motion of a system, integrated from its generated Python.

The right-hand side is the generated module's `state_derivative` (the code users embed is the
code simulated); scipy's `solve_ivp` integrates it. Initial values, inputs and parameter
overrides come from the command line as expressions, parsed by the description's own safe
parser (no Python is evaluated); anything wrong is a located error before anything runs.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass

import numpy as np
import sympy as sp

from lagrangegen.errors import Location, SpecError
from lagrangegen.progress import no_progress
from lagrangegen.spec.expressions import parse_expression
from lagrangegen.spec.schema import Expr

# solve_ivp's defaults here: tight enough that the double pendulum's energy drifts by less
# than 1e-8 of itself over 10 s (tests/test_simulate.py).
METHOD = "DOP853"
RTOL = 1e-11
ATOL = 1e-12
SAMPLES_PER_SECOND = 100  # rows of the output, evenly spaced
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")  # solve_ivp's


@dataclass(frozen=True)
class Settings:
    duration: float = 10.0
    initial: str = ""  # "q1=0.3, q2'=0"
    inputs: tuple[str, ...] = ()  # "u1=0.5*sin(t)", one per input
    parameters: tuple[str, ...] = ()  # "m1=2", overrides of the defaults
    method: str = METHOD
    rtol: float = RTOL
    atol: float = ATOL
    samples: int | None = None  # output rows; SAMPLES_PER_SECOND * duration + 1 by default


@dataclass(frozen=True)
class Run:
    names: tuple[str, ...]  # the columns: t, each q, each q', each u, T, V
    table: np.ndarray  # one row per sample time
    coordinates: tuple[str, ...]
    conservative: bool  # no damping, friction nor input: the energy is constant
    work: np.ndarray  # the work of inputs and dissipation since the start, per row (0 if conservative)
    points: np.ndarray  # (rows, points, 3): the bodies' reference points, for animations
    solution: object  # solve_ivp's result, with dense output

    def column(self, name: str) -> np.ndarray:
        return self.table[:, self.names.index(name)]


class Names:
    """The namespace of command-line expressions: parameters (at their values), t, the
    coordinates and their rates (`dot(q)`), where `allow_state`."""

    def __init__(self, model, values: dict | None, allow_state: bool, option: str):
        """`values` None: the parameters stay symbols."""
        self.model, self.values, self.allow_state, self.option = model, values, allow_state, option
        self.t = sp.Symbol("t", real=True)

    def value(self, name: str, where: Location) -> sp.Expr:
        if self.allow_state and name == "t":
            return self.t
        for q in self.model.coordinates:
            if q.name == name:
                if self.allow_state:
                    return q
                raise SpecError(where, f"{self.option}: {name!r} is a coordinate: give a number")
        for p in self.model.parameters:
            if p.symbol.name == name:
                if self.values is None:
                    return p.symbol
                value = self.values.get(p.symbol)
                if value is None:
                    raise SpecError(where, f"{self.option}: parameter {name!r} has no value: set it with --param")
                return sp.Rational(repr(float(value)))
        known = "t, the coordinates, dot(q) and the parameters" if self.allow_state else "the parameters"
        raise SpecError(where, f"{self.option}: unknown name {name!r} (allowed: {known})")

    def time_derivative(self, name: str, where: Location) -> sp.Expr:
        for q, v in zip(self.model.coordinates, self.model.velocities):
            if q.name == name and self.allow_state:
                return v
        raise SpecError(where, f"{self.option}: dot() takes a coordinate, not {name!r}")


def assignments(text: str, option: str) -> list[tuple[str, str, Location]]:
    """'a=1, b=2' as (name, expression text, location of the expression) in the option's text."""
    out, pieces, start, depth = [], [], 0, 0
    for k, character in enumerate(text):
        if character in "([":
            depth += 1
        elif character in ")]":
            depth -= 1
        elif character == "," and depth == 0:
            pieces.append((start, text[start:k]))
            start = k + 1
    pieces.append((start, text[start:]))  # (unbalanced brackets: the parser says where)
    for offset, piece in pieces:
        if not piece.strip():
            continue
        name, equals, value = piece.partition("=")
        where = Location(option, 1, offset + 1 + len(piece) - len(piece.lstrip()))
        if not equals or not name.strip() or not value.strip():
            raise SpecError(where, f"{option}: expected NAME=VALUE, not {piece.strip()!r}")
        out.append((name.strip(), value, Location(option, 1, offset + len(name) + 2)))
    return out


def _number(expr: sp.Expr, where: Location, option: str) -> float:
    value = complex(sp.N(expr, 17))
    if value.imag != 0 or not math.isfinite(value.real):
        raise SpecError(where, f"{option}: {expr} is not a finite real number")
    return value.real


def parsed(text: str, where: Location, names: Names) -> sp.Expr:
    return parse_expression(Expr(text.strip(), where.shifted(len(text) - len(text.lstrip()))), names)


def require_continuous_friction(spec) -> None:
    """Coulomb friction fc sign(q') jumps at q' = 0, where an adaptive integrator shrinks its
    step without end (the RX-90 from rest: not 0.4 s simulated in a minute): refused, located,
    before anything runs; its smoothed form (coulomb_smoothing) simulates."""
    links = spec.chain.links if spec.chain is not None else ()
    for what, coulomb, smoothing in [(f"chain link {k + 1}", link.coulomb, link.coulomb_smoothing)
                                     for k, link in enumerate(links)] + [
                                        (f"damper {k + 1}", d.coulomb, d.coulomb_smoothing)
                                        for k, d in enumerate(spec.dampers)]:
        if coulomb is not None and smoothing is None:
            raise SpecError(coulomb.where, f"{what}: Coulomb friction fc sign(q') jumps at rest, where the integrator "
                                           "stalls: give coulomb_smoothing (such as 0.01, for fc tanh(q'/0.01)) to "
                                           "simulate it")


def prepare(equations, settings: Settings):
    """(parameter values, initial state, input functions) from the settings, every mistake a
    located error: nothing runs before all of them are read."""
    model = equations.model
    if not (settings.duration > 0 and math.isfinite(settings.duration)):
        raise SpecError(Location("--duration", 1, 1), "--duration: must be a positive number of seconds")
    if settings.method not in METHODS:
        raise SpecError(Location("--method", 1, 1), f"--method: {settings.method!r} is not one of {', '.join(METHODS)}")
    for option, value in (("--rtol", settings.rtol), ("--atol", settings.atol)):
        if not (value > 0 and math.isfinite(value)):
            raise SpecError(Location(option, 1, 1), f"{option}: must be a positive number")
    values = {p.symbol: p.default for p in model.parameters}
    by_name = {p.symbol.name: p.symbol for p in model.parameters}
    for option_text in settings.parameters:
        for name, text, where in assignments(option_text, "--param"):
            if name not in by_name:
                raise SpecError(where, f"--param: {name!r} is not a parameter (they are: {', '.join(by_name) or 'none'})")
            values[by_name[name]] = _number(parsed(text, where, Names(model, values, False, "--param")), where, "--param")
    missing = [s.name for s, v in values.items() if v is None]
    if missing:
        raise SpecError(Location("--param", 1, 1), f"--param: parameter {missing[0]!r} has no default: give it a value")
    n = len(model.coordinates)
    state = np.zeros(2 * n)
    slots = {q.name: k for k, q in enumerate(model.coordinates)}
    slots.update({q.name + "'": n + k for k, q in enumerate(model.coordinates)})
    for name, text, where in assignments(settings.initial, "--initial"):
        if name not in slots:
            raise SpecError(where, f"--initial: {name!r} is neither a coordinate nor one's rate (q or q')")
        state[slots[name]] = _number(parsed(text, where, Names(model, values, False, "--initial")), where, "--initial")
    inputs = {u.symbol.name: k for k, u in enumerate(model.inputs)}
    functions: list = [None] * len(model.inputs)
    names = Names(model, values, True, "--input")
    for option_text in settings.inputs:
        for name, text, where in assignments(option_text, "--input"):
            if name not in inputs:
                raise SpecError(where, f"--input: {name!r} is not an input (they are: {', '.join(inputs) or 'none'})")
            expr = parsed(text, where, names)
            functions[inputs[name]] = sp.lambdify([names.t, model.coordinates, model.velocities], expr, "math")
    return values, state, functions


def module_of(equations) -> types.ModuleType:
    """The generated Python module of the equations, loaded (code we generated, from no user text)."""
    from lagrangegen.emit.python import render_python

    module = types.ModuleType(equations.model.name)
    exec(compile(render_python(equations), f"<{equations.model.name}.py>", "exec"), module.__dict__)
    return module


def simulate(equations, settings: Settings = Settings(), step=no_progress) -> Run:
    """Integrate the equations (derived for code: derive.derive_for_code) from the settings."""
    from scipy.integrate import solve_ivp

    model = equations.model
    values, start, functions = prepare(equations, settings)
    module = module_of(equations)
    params = {s.name: float(v) for s, v in values.items()}
    n, m = len(model.coordinates), len(model.inputs)

    def inputs(t, q, qd):
        return np.array([f(t, q, qd) if f is not None else 0.0 for f in functions]) if m else np.zeros(0)

    duration = float(settings.duration)

    def rhs(t, x):
        step("integrating", int(100 * min(t, duration) / duration), 100)
        return module.state_derivative(t, x, inputs, params)

    samples = settings.samples or int(round(SAMPLES_PER_SECOND * duration)) + 1
    times = np.linspace(0.0, duration, samples)
    try:
        solution = solve_ivp(rhs, (0.0, duration), start, method=settings.method, t_eval=times,
                             rtol=settings.rtol, atol=settings.atol, dense_output=True)
    except ValueError as error:  # D not positive definite at a state the run reached, a bad method
        raise SpecError(None, f"the simulation stopped: {error}") from None
    if not solution.success:
        raise SpecError(None, f"the simulation stopped at t = {solution.t[-1]:.6g}: {solution.message}")
    q, qd = solution.y[:n].T, solution.y[n:].T
    u = np.array([inputs(t, a, b) for t, a, b in zip(solution.t, q, qd)]).reshape(len(solution.t), m)
    kinetic, potential, power = _energies(equations, module, params, values, q, qd, u)
    work = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(solution.t))])
    names = ("t", *(s.name for s in model.coordinates), *(s.name + "'" for s in model.coordinates),
             *(i.symbol.name for i in model.inputs), "T", "V")
    table = np.column_stack([solution.t, q, qd, u, kinetic, potential])
    conservative = m == 0 and not np.any(power)
    return Run(names, table, tuple(s.name for s in model.coordinates), conservative, work,
               _points(equations, values, q), solution)


def _energies(equations, module, params, values, q, qd, u):
    """(T, V, the power of the inputs and the dissipative forces q'.(B u - F)) at each row."""
    from lagrangegen.algebra import to_engine
    from lagrangegen.numeric import Program

    model = equations.model
    D = module.D(q, params)
    kinetic = 0.5 * np.einsum("pi,pij,pj->p", qd, D, qd)
    potential = Program([*model.coordinates, *model.velocities], [to_engine(model.potential) + model.weights],
                        equations.engine.intermediates, values)(np.concatenate([q, qd], axis=1).T)[0]
    forces = -module.F(q, qd, params)
    if u.shape[1]:
        forces = forces + np.einsum("pij,pj->pi", module.B(q, params), u)
    return kinetic, potential, np.einsum("pi,pi->p", qd, forces)


def _points(equations, values, q) -> np.ndarray:
    """The bodies' reference points (the origin of a link's or body's frame, else the centre of
    mass) at each row, in 3-D: (rows, bodies, 3)."""
    from lagrangegen.numeric import Program

    model = equations.model
    positions = [b.position for b in model.bodies if b.position is not None]
    if not positions:
        return np.zeros((len(q), 0, 3))
    flat = [p[k] if k < p.shape[0] else 0 for p in positions for k in range(3)]
    values_at = Program([*model.coordinates], flat, (), values)(q.T)
    return values_at.T.reshape(len(q), len(positions), 3)
