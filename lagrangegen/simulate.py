"""`lagrangegen simulate`: the motion of a system, integrated from its generated Python.

The right-hand side is the generated module's `state_derivative` (the code users embed is the
code simulated); scipy's `solve_ivp` integrates it. Initial values, inputs and parameter
overrides come from the command line as expressions, parsed by the description's own safe
parser (no Python is evaluated); anything wrong is a located error before anything runs.
"""

from __future__ import annotations

import math
import sys
import time
import types
from dataclasses import dataclass, replace

import numpy as np
import sympy as sp

from lagrangegen.errors import Location, SpecError, did_you_mean
from lagrangegen.model.free_flyer import QUATERNION
from lagrangegen.progress import no_progress
from lagrangegen.spec.expressions import parse_expression
from lagrangegen.spec.schema import Expr

# solve_ivp's defaults here: tight enough that the double pendulum's energy drifts by less
# than 1e-8 of itself over 10 s (tests/test_simulate.py).
METHOD = "DOP853"
RTOL = 1e-11
ATOL = 1e-12
SAMPLES_PER_SECOND = 100  # rows of the output, evenly spaced
MAX_SAMPLES = 1_000_000  # rows: the table, its energies and the CSV stay within a few hundred MB
TIME_LIMIT = 600.0  # seconds of integration before a run is stopped (--time-limit)
FORECAST_AFTER = 5.0  # seconds: from then on, a run whose pace would exceed the limit stops at once
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")  # solve_ivp's
EXPLICIT = ("RK45", "RK23", "DOP853")
STIFF_STEPS = 100_000  # an explicit method that needs more steps than this for stability alone: stiff


@dataclass(frozen=True)
class Settings:
    duration: float = 10.0
    initial: str = ""  # "q1=0.3, q2'=0"
    inputs: tuple[str, ...] = ()  # "u1=0.5*sin(t)", one per input
    parameters: tuple[str, ...] = ()  # "m1=2", overrides of the defaults
    method: str | None = None  # None: METHOD, or Radau where the system is stiff at the start
    rtol: float = RTOL
    atol: float = ATOL
    samples: int | None = None  # output rows; SAMPLES_PER_SECOND * duration + 1 by default
    time_limit: float = TIME_LIMIT  # seconds of integration at most
    guess: str = ""  # "q2=0.5": where a constrained system's assembly starts (not kept, unlike initial)

    @property
    def rows(self) -> int:
        return self.samples or int(round(SAMPLES_PER_SECOND * self.duration)) + 1


class Stopped(Exception):
    """The integration cannot go on (a value not finite, the time limit): why, and where."""


@dataclass(frozen=True)
class Run:
    names: tuple[str, ...]  # the columns: t, each q, each velocity (Model.rate_names), each u, T, V, the multipliers
    table: np.ndarray  # one row per sample time
    coordinates: tuple[str, ...]
    conservative: bool  # no damping, friction nor input: the energy is constant
    work: np.ndarray  # the work of inputs and dissipation since the start, per row (0 if conservative)
    points: np.ndarray  # (rows, points, 3): the bodies' reference points, for animations
    solution: object  # solve_ivp's result, with dense output
    multipliers: tuple[str, ...] = ()  # a constrained system's (the forces of its constraints)
    rates: tuple[str, ...] = ()  # the velocities' columns (Model.rate_names): q1', ..., or a free-flyer's hub_vx, ...
    angles: np.ndarray | None = None  # (rows, points): each drawn body's planar angle, NaN where it has none
    title: str = ""  # the system's name and description, for the plot
    units: tuple[tuple[str, str], ...] = ()  # (name or t, its unit): the description's `units:`
    bodies: tuple[str, ...] = ()  # the names of the drawn bodies, in the order of points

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
        if self.model.free_flyer is not None and name in (v.name for v in self.model.free_flyer.velocities):
            if self.allow_state:  # (a free-flyer's rates are no coordinate's: they go by their own names)
                return next(v for v in self.model.free_flyer.velocities if v.name == name)
            raise SpecError(where, f"{self.option}: {name!r} is a velocity: give a number")
        for p in self.model.parameters:
            if p.symbol.name == name:
                if self.values is None:
                    return p.symbol
                value = self.values.get(p.symbol)
                if value is None:
                    raise SpecError(where, f"{self.option}: parameter {name!r} has no value: set it with --param")
                return sp.Rational(repr(float(value)))
        known = ("t, the coordinates, dot(q)" + (", the free-flyer's velocities" if self.model.free_flyer else "")
                 + " and the parameters") if self.allow_state else "the parameters"
        names = [p.symbol.name for p in self.model.parameters]
        if self.allow_state:
            names += ["t"] + [q.name for q in self.model.coordinates]
        raise SpecError(where, f"{self.option}: unknown name {name!r}{did_you_mean(name, names)} (allowed: {known})")

    def time_derivative(self, name: str, where: Location) -> sp.Expr:
        for q, v in zip(self.model.rate_coordinates(), self.model.velocities):
            if q is not None and q.name == name and self.allow_state:
                return v
        free = self.model.free_flyer
        if free is not None and name in (c.name for c in free.coordinates):
            raise SpecError(where, f"{self.option}: {name!r} is the free-flyer's: its rates are no coordinate's; the "
                                   f"velocities {', '.join(v.name for v in free.velocities)} (in its own axes) are")
        raise SpecError(where, f"{self.option}: dot() takes a coordinate, not {name!r}")


def assignments(text: str, option: str, seen: dict | None = None) -> list[tuple[str, str, Location]]:
    """'a=1, b=2' as (name, expression text, location of the expression) in the option's text; a
    name given twice (here or in `seen`, the names an option repeated before gave) is an error."""
    seen = {} if seen is None else seen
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
        if name.strip() in seen:
            raise SpecError(where, f"{option}: {name.strip()!r} is given twice (first as {seen[name.strip()]!r})")
        seen[name.strip()] = piece.strip()
        out.append((name.strip(), value, Location(option, 1, offset + len(name) + 2)))
    return out


def parameter_values(model, options) -> dict:
    """symbol -> value of every parameter: its default, or as the --param options give it
    ("m1=2, l1=0.5", expressions of the parameters); one left without a value is an error."""
    values = {p.symbol: p.default for p in model.parameters}
    by_name = {p.symbol.name: p.symbol for p in model.parameters}
    given: dict = {}
    for option_text in options:
        for name, text, where in assignments(option_text, "--param", given):
            if name not in by_name:
                raise SpecError(where, f"--param: {name!r} is not a parameter{did_you_mean(name, by_name)} (they are: "
                                       f"{', '.join(by_name) or 'none'})")
            values[by_name[name]] = _number(parsed(text, where, Names(model, values, False, "--param")), where, "--param")
    missing = [s.name for s, v in values.items() if v is None]
    if missing:
        raise SpecError(Location("--param", 1, 1), f"--param: parameter {missing[0]!r} has no default: give it a value")
    return values


def _number(expr: sp.Expr, where: Location, option: str) -> float:
    try:
        value = complex(sp.N(expr, 17))
    except (TypeError, ValueError, OverflowError):
        value = complex(math.nan)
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
    frictions = [(f"chain link {k + 1}", link.coulomb, link.coulomb_smoothing, None) for k, link in enumerate(links)]
    frictions += [(f"damper {k + 1}", d.coulomb, d.coulomb_smoothing, d.on.text) for k, d in enumerate(spec.dampers)]
    direct_urdf, robot = str(spec.path).lower().endswith(".urdf"), bool(spec.files)
    for what, coulomb, smoothing, joint in frictions:
        if coulomb is None or smoothing is not None:
            continue
        if direct_urdf or robot:  # a robot's joint: its description takes the smoothing per joint
            fix = f"give coulomb_smoothing: {{{joint}: 0.01}} (for fc tanh(q'/0.01)) in " + (
                f"a description that reads it (urdf: {spec.path})" if direct_urdf else "the description")
            what = f"joint {joint!r}"
        else:
            fix = "give coulomb_smoothing (such as 0.01, for fc tanh(q'/0.01))"
        raise SpecError(coulomb.where, f"{what}: Coulomb friction fc sign(q') jumps at rest, where the integrator "
                                       f"stalls: {fix} to simulate it")


def prepare(equations, settings: Settings):
    """(parameter values, initial state, input functions) from the settings, every mistake a
    located error: nothing runs before all of them are read."""
    model = equations.model
    if not (settings.duration > 0 and math.isfinite(settings.duration)):
        raise SpecError(Location("--duration", 1, 1), "--duration: must be a positive number of seconds")
    if settings.samples is not None and not 2 <= settings.samples <= MAX_SAMPLES:
        raise SpecError(Location("--samples", 1, 1),
                        f"--samples: from 2 to {MAX_SAMPLES:,} rows, not {settings.samples:,}")
    if settings.samples is None and SAMPLES_PER_SECOND * settings.duration + 1 > MAX_SAMPLES:
        raise SpecError(Location("--duration", 1, 1), f"--duration: {settings.duration:g} s at {SAMPLES_PER_SECOND} rows "
                                                      f"a second is more than {MAX_SAMPLES:,} rows: give --samples")
    if not (settings.time_limit > 0 and math.isfinite(settings.time_limit)):
        raise SpecError(Location("--time-limit", 1, 1), "--time-limit: must be a positive number of seconds")
    if settings.method is not None and settings.method not in METHODS:
        raise SpecError(Location("--method", 1, 1), f"--method: {settings.method!r} is not one of {', '.join(METHODS)}")
    for option, value in (("--rtol", settings.rtol), ("--atol", settings.atol)):
        if not (value > 0 and math.isfinite(value)):
            raise SpecError(Location(option, 1, 1), f"{option}: must be a positive number")
    values = parameter_values(model, settings.parameters)
    n = len(model.coordinates)
    state = np.zeros(n + len(model.velocities))
    quaternion = QUATERNION if model.free_flyer is not None else None  # (where it is in x = (q, v))
    if quaternion is not None:
        state[quaternion.stop - 1] = 1.0  # the free-flyer at rest in the world's axes: qw = 1
    slots = {q.name: k for k, q in enumerate(model.coordinates)}
    slots.update({name: n + k for k, name in enumerate(model.rate_names())})
    seen: dict = {}  # (a name in --initial and --guess is given twice)
    for option, text_of in (("--initial", settings.initial), ("--guess", settings.guess)):
        if text_of.strip() and option == "--guess" and not model.constraints:
            raise SpecError(Location("--guess", 1, 1), "--guess: the assembly's starting values go with constraints; "
                                                       "give initial values with --initial")
        for name, text, where in assignments(text_of, option, seen):
            if name not in slots or (option == "--guess" and name.endswith("'")):
                rates = "one's rate (q or q')" + (" nor a free-flyer's velocity" if quaternion is not None else "")
                raise SpecError(where, f"{option}: {name!r} is neither a coordinate nor {rates}"
                                if name not in slots else f"--guess: {name!r} is a rate; guesses are of coordinates")
            state[slots[name]] = _number(parsed(text, where, Names(model, values, False, option)), where, option)
    if quaternion is not None:  # given as any nonzero multiple of the unit quaternion it means
        largest = float(np.abs(state[quaternion]).max())
        if largest == 0:
            raise SpecError(Location("--initial", 1, 1), "--initial: the free-flyer's quaternion "
                                                         f"({', '.join(c.name for c in model.free_flyer.coordinates[3:])}) is zero")
        state[quaternion] /= largest  # (first: 1e300 squared would overflow)
        state[quaternion] /= np.linalg.norm(state[quaternion])
    inputs = {u.symbol.name: k for k, u in enumerate(model.inputs)}
    functions: list = [None] * len(model.inputs)
    names = Names(model, values, True, "--input")
    given = {}
    for option_text in settings.inputs:
        for name, text, where in assignments(option_text, "--input", given):
            if name not in inputs:
                raise SpecError(where, f"--input: {name!r} is not an input (they are: {', '.join(inputs) or 'none'})")
            expr = parsed(text, where, names)
            functions[inputs[name]] = _input_function(name, sp.lambdify([names.t, model.coordinates, model.velocities],
                                                                        expr, "math"))
    return values, state, functions


def _input_function(name: str, function):
    """An input's value at (t, q, q'), or Stopped where it is not a finite number there."""

    def value(t, q, qd):
        try:
            result = float(function(t, q, qd))
        except (ArithmeticError, ValueError, TypeError) as error:  # math's overflow and domain errors
            raise Stopped(f"--input {name} cannot be computed at t = {t:.6g} ({error})") from None
        if not math.isfinite(result):
            raise Stopped(f"--input {name} is {result} at t = {t:.6g}")
        return result

    return value


def module_of(equations) -> types.ModuleType:
    """The generated Python module of the equations, loaded (code we generated, from no user text)."""
    from lagrangegen.emit.python import render_python

    module = types.ModuleType(equations.model.name)
    exec(compile(render_python(equations), f"<{equations.model.name}.py>", "exec"), module.__dict__)
    return module


def simulate(equations, settings: Settings = Settings(), step=no_progress) -> Run:
    """Integrate the equations (derived for code: derive.derive_for_code) from the settings.
    Every way the integration can fail is a SpecError saying what failed and at which time."""
    from scipy.integrate import solve_ivp

    model = equations.model
    values, start, functions = prepare(equations, settings)
    module = module_of(equations)
    params = {s.name: float(v) for s, v in values.items()}
    n, m = len(model.coordinates), len(model.inputs)

    def inputs(t, q, qd):
        return np.array([f(t, q, qd) if f is not None else 0.0 for f in functions]) if m else np.zeros(0)

    duration = float(settings.duration)
    reached = [0.0]
    began = time.monotonic()

    def rhs(t, x):
        step("integrating", int(100 * min(t, duration) / duration), 100)
        with np.errstate(all="ignore"):
            try:
                rates = module.state_derivative(t, x, inputs, params)
            except ValueError as error:  # D not positive definite at a state the run reached
                raise Stopped(f"at t = {t:.6g}: {error}") from None
        if not np.all(np.isfinite(rates)):
            rates_named = [*(f"{q.name}'" for q in model.coordinates), *(f"{v}'" for v in model.rate_names())]
            which = [name for name, ok in zip(rates_named, np.isfinite(rates)) if not ok]
            raise Stopped(f"{', '.join(which[:3])} {'is' if len(which) == 1 else 'are'} not finite at t = {t:.6g} "
                          f"(the state {_shown(x)}): an overflow? Smaller initial values or parameters would stay "
                          "within double range")
        reached[0] = max(reached[0], t)
        _keep_to_the_limit(began, t, duration, settings.time_limit)
        return rates

    if model.constraints:  # on the constraint from the start: what --initial left out is assembled
        start = _consistent(module, params, start, settings.initial, model)
    settings = _with_a_method(settings, rhs, start, duration)
    times = np.linspace(0.0, duration, settings.rows)
    try:
        with np.errstate(all="ignore"):  # (an overflow inside the integrator is caught by rhs's check next)
            if model.constraints:
                solution = _projected_run(solve_ivp, rhs, start, times, settings, module, params, n)
            else:
                solution = solve_ivp(rhs, (0.0, duration), start, method=settings.method, t_eval=times,
                                     rtol=settings.rtol, atol=settings.atol, dense_output=True)
    except Stopped as stop:
        raise SpecError(None, f"the simulation stopped: {stop}") from None
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as error:  # scipy's own refusals
        raise SpecError(None, f"the simulation stopped at t = {reached[0]:.6g}: {error}") from None
    if not solution.success:
        raise SpecError(None, f"the simulation stopped at t = {reached[0]:.6g}: {solution.message}")
    q, qd = solution.y[:n].T, solution.y[n:].T
    if model.free_flyer is not None:
        # Every function reads a quaternion as the rotation it points to, so its norm (kept by
        # q' = q (x) (w, 0) / 2 but for the integrator's rounding) never moves the body: the rows
        # show it unit.
        q = module.normalize(q)
    with np.errstate(all="ignore"):
        try:
            u = np.array([inputs(t, a, b) for t, a, b in zip(solution.t, q, qd)]).reshape(len(solution.t), m)
        except Stopped as stop:
            raise SpecError(None, f"the simulation stopped: {stop}") from None
        kinetic, potential, power = _energies(equations, module, params, values, q, qd, u)
        work = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(solution.t))])
    names = ("t", *(s.name for s in model.coordinates), *model.rate_names(),
             *(i.symbol.name for i in model.inputs), "T", "V", *(r.multiplier.name for r in model.constraints))
    columns = [solution.t, q, qd, u, kinetic, potential]
    if model.constraints:  # the multipliers at each row (the constraint forces), after T and V
        with np.errstate(all="ignore"):
            columns.append(module.constrained_dynamics(q, qd, u, params, solution.t)[1])
    table = np.column_stack(columns)
    conservative = m == 0 and not np.any(power)
    points, angles, drawn = _points(equations, values, q)
    return Run(names, table, tuple(s.name for s in model.coordinates), conservative, work, points, solution,
               tuple(r.multiplier.name for r in model.constraints), model.rate_names(), angles,
               f"{model.name}: {model.description}" if model.description else model.name, model.units, drawn)


def _consistent(module, params, start: np.ndarray, initial: str, model) -> np.ndarray:
    """The initial state moved onto the constraints at t = 0: the coordinates and rates --initial
    gave (else the description's independent ones) kept, the others assembled; a mechanism that
    cannot close there is an error with the residual."""
    n = len(model.coordinates)
    given = {name for name, _, _ in assignments(initial, "--initial")}
    keep = [k for k, c in enumerate(model.coordinates) if c.name in given] or list(module.INDEPENDENT)
    try:
        with np.errstate(all="ignore"):
            q = module.assemble(start[:n], params, 0.0, keep=keep)
    except ValueError as error:
        shown = ", ".join(c.name for c in model.coordinates if c.name in given) or "none"
        raise SpecError(Location("--initial", 1, 1), f"--initial: {error} (the coordinates given: {shown})") from None
    kept_rates = [k for k, c in enumerate(model.coordinates) if c.name + "'" in given]
    qd = start[n:].copy()
    with np.errstate(all="ignore"):
        A, rate = module.constraint_jacobian(q, 0.0, params), module.constraint_rate(q, qd, 0.0, params)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(rate))):
        raise SpecError(Location("--initial", 1, 1), f"--initial: the constraints' rows are not finite at the "
                                                     f"initial configuration {_shown(q)} (outside their domain)")
    free = [k for k in range(n) if k not in kept_rates]
    qd[free] -= np.linalg.lstsq(A[:, free], rate, rcond=None)[0]  # the other rates: A q' + b = 0
    return np.concatenate([q, qd])


def _projected_run(solve_ivp, rhs, start, times, settings, module, params, n):
    """A constrained system integrated from sample to sample, its state projected back onto the
    constraints (positions and rates, module.project) after each: the closure cannot drift."""
    import types

    states, x = [start], start
    for a, b in zip(times[:-1], times[1:]):
        piece = solve_ivp(rhs, (a, b), x, method=settings.method, rtol=settings.rtol, atol=settings.atol)
        if not piece.success:
            return types.SimpleNamespace(success=False, message=piece.message)
        try:
            q, qd = module.project(piece.y[:n, -1], piece.y[n:, -1], params, b)
        except ValueError as error:
            raise Stopped(f"at t = {b:.6g}: {error}") from None
        x = np.concatenate([q, qd])
        states.append(x)
    return types.SimpleNamespace(success=True, t=times, y=np.array(states).T, sol=None)


def _shown(x) -> str:
    return "(" + ", ".join(f"{v:.3g}" for v in x[:6]) + (", ..." if len(x) > 6 else "") + ")"


def _keep_to_the_limit(began: float, t: float, duration: float, limit: float) -> None:
    """Stopped once the run has taken `limit` seconds, or once its pace says it would."""
    elapsed = time.monotonic() - began
    if elapsed > limit:
        raise Stopped(f"--time-limit: {limit:g} s of integration reached at t = {t:.6g} of {duration:g} s: "
                      "a shorter --duration, looser --rtol/--atol, --method Radau if the system is stiff, or a "
                      "longer --time-limit")
    if elapsed > FORECAST_AFTER and 0 < t < duration and elapsed * duration / t > 4 * limit:
        raise Stopped(f"at t = {t:.6g} after {elapsed:.0f} s, the run would take about "
                      f"{elapsed * duration / t:.3g} s, past --time-limit ({limit:g} s): a shorter --duration, "
                      "looser --rtol/--atol, --method Radau if the system is stiff, or a longer --time-limit")


def fastest_decay(rhs, start: np.ndarray) -> float:
    """The largest decay rate -Re(lambda) among the modes of the state derivative's Jacobian at
    the start (by central differences) that decay more than they oscillate; 0 where there is none
    or it cannot be computed."""
    size = len(start)
    jacobian = np.empty((size, size))
    try:
        for k in range(size):
            h = 1e-6 * max(1.0, abs(start[k]))
            up, down = start.copy(), start.copy()
            up[k] += h
            down[k] -= h
            with np.errstate(all="ignore"):
                jacobian[:, k] = (rhs(0.0, up) - rhs(0.0, down)) / (2 * h)
        modes = np.linalg.eigvals(jacobian)
    except (Stopped, ArithmeticError, ValueError, np.linalg.LinAlgError):
        return 0.0
    decaying = [-z.real for z in modes if np.isfinite(z) and z.real < 0 and -z.real >= abs(z.imag)]
    return max(decaying, default=0.0)


def _with_a_method(settings: Settings, rhs, start: np.ndarray, duration: float) -> Settings:
    """The settings with their method: the one given, else METHOD, or Radau where the system is
    stiff at the start (an explicit method would need more than STIFF_STEPS steps for stability
    alone: about 3.3 / rate each). Said on standard error either way."""
    rate = fastest_decay(rhs, start)
    steps = duration * rate / 3.3
    chosen = settings.method or METHOD
    if chosen in EXPLICIT and steps > STIFF_STEPS:
        stiff = (f"the system is stiff: a mode decays at {rate:.3g} 1/s, for which {chosen} needs about "
                 f"{steps:.2g} steps over {duration:g} s")
        if settings.method is None:
            sys.stderr.write(f"note: {stiff}; integrating with Radau (an implicit method; --method {METHOD} "
                             "to insist)\n")
            chosen = "Radau"
        else:
            sys.stderr.write(f"note: {stiff}; --method Radau or BDF would take far fewer\n")
    return replace(settings, method=chosen)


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


def _points(equations, values, q) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """The bodies' reference points (the origin of a link's or body's frame, else the centre of
    mass; a planar body known by its angle alone: the origin) at each row, in 3-D: (rows, bodies,
    3); each one's planar angle, NaN where it has none: (rows, bodies); and the drawn bodies' names."""
    from lagrangegen.numeric import Program

    model = equations.model
    drawn = [b for b in model.bodies if b.position is not None]
    if not drawn:
        return np.zeros((len(q), 0, 3)), np.zeros((len(q), 0)), ()
    flat = [b.position[k] if k < b.position.shape[0] else 0 for b in drawn for k in range(3)]
    flat += [b.angle if b.angle is not None else 0 for b in drawn]
    values_at = Program([*model.coordinates], flat, (), values)(q.T).T.reshape(len(q), -1)
    angles = values_at[:, 3 * len(drawn):]
    angles[:, [b.angle is None for b in drawn]] = np.nan
    return values_at[:, :3 * len(drawn)].reshape(len(q), len(drawn), 3), angles, tuple(b.name for b in drawn)
