"""The meaning of every declared name inside expressions.

Coordinates and parameters are symbols; definitions and geared angles stand for their value,
resolved when first used (so their order does not matter, and a cycle is an error); `dot(x)` is
the total time derivative, with the velocity of coordinate q written as the symbol q'.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import sympy as sp

from lagrangegen.algebra import E, Symbols, to_engine
from lagrangegen.errors import Location, SpecError, did_you_mean
from lagrangegen.spec.expressions import parse_expression
from lagrangegen.model.kinematics import Form, as_built
from lagrangegen.spec.schema import Expr, Spec, free_flyer_body
from lagrangegen.trig import canonical, expanded_trig


@dataclass(frozen=True)
class LocatedValue:
    """A value of the description that must be a real number (a mass, an inertia, a position),
    with where it was written: `check` evaluates those that move with the state."""

    where: Location
    what: str
    value: sp.Expr


def velocity_symbol(coordinate: sp.Symbol) -> sp.Symbol:
    # The prime cannot occur in a declared name, so q' never collides with a parameter.
    return sp.Symbol(coordinate.name + "'", real=True)


def acceleration_symbol(coordinate: sp.Symbol) -> sp.Symbol:
    return sp.Symbol(coordinate.name + "''", real=True)


def rate_symbol(velocity: sp.Symbol) -> sp.Symbol:
    """The rate of a velocity: q'' of q', and of a free-flyer's rate (model.free_flyer) its own."""
    return sp.Symbol(velocity.name + "'", real=True)


class SymbolTable:
    def __init__(self, spec: Spec, form: Form = canonical):
        self.form = form  # applied to the kinematics computed (see model.kinematics)
        self.coordinates = tuple(sp.Symbol(n.text, real=True) for n in spec.coordinates)
        self.velocities = tuple(velocity_symbol(q) for q in self.coordinates)
        self.parameters = tuple(sp.Symbol(p.name.text, real=True) for p in spec.parameters)
        self.inputs = tuple(sp.Symbol(i.name.text, real=True) for i in spec.inputs)
        # The same coordinates and velocities in the algebra engine, for the heavy work.
        self.q = [to_engine(s) for s in self.coordinates]
        self.qd = [to_engine(s) for s in self.velocities]
        self._symbols = {s.name: s for s in self.coordinates + self.parameters}
        self._velocity_of = dict(zip(self.coordinates, self.velocities))
        self._kinds = {n.text: kind for kind, n in spec.declared_names()}
        free = free_flyer_body(spec)  # its coordinates are its placement's alone (model.free_flyer)
        self._free_flyer = {n.text: free.name.text for n in free.joint.coordinates} if free is not None else {}
        # Names whose value is another expression, computed on first use.
        self._pending: dict[str, Callable[[], sp.Expr]] = {}
        for definition in spec.definitions:
            self._pending[definition.name.text] = (lambda d=definition: self.parse(d.value))
        for gear in spec.gears:
            self._pending[gear.driven.text] = (lambda g=gear: self._geared(g.driver, g.ratio))
        self._values: dict[str, sp.Expr] = {}
        self._resolving: list[str] = []
        self._parsed: dict[Expr, sp.Expr] = {}  # a YAML alias repeats one Expr: parse it once
        self._positions: dict[tuple[Expr, str], sp.Expr] = {}
        self._defaults = {s: sp.Float(p.default, 30) for s, p in zip(self.parameters, spec.parameters)
                          if p.default is not None}
        self.moving_values: dict[Expr, LocatedValue] = {}  # positions that depend on the state

    @property
    def symbols(self) -> Symbols:
        return Symbols(self.coordinates + self.velocities + self.parameters)

    def parse(self, expr: Expr) -> sp.Expr:
        if expr not in self._parsed:
            self._parsed[expr] = parse_expression(expr, self)
        return self._parsed[expr]

    def parse_position(self, expr: Expr, what: str) -> sp.Expr:
        """An expression that may depend on the coordinates but not on velocities; sums inside
        sin and cos expanded (trig.expanded_trig), for the trigonometric normal form."""
        if (expr, what) not in self._positions:
            value = self.parse(expr)
            if value.free_symbols & set(self.velocities):
                raise SpecError(expr.where, f"{what} must not depend on velocities (dot(...))")
            self.require_differentiable(value, expr, what)
            self.require_real(value, expr, what)
            self._positions[expr, what] = expanded_trig(value, required=self.form is not as_built)
        return self._positions[expr, what]

    def require_real(self, value: sp.Expr, expr: Expr, what: str) -> None:
        """A value must be a finite real number: checked here at the default parameters where it
        does not move with the state, and by `check` at sampled states where it does."""
        if value.free_symbols & set(self.coordinates + self.velocities):
            self.moving_values.setdefault(expr, LocatedValue(expr.where, what, value))
            return
        number = self.at_defaults(value)
        if number is None:
            return
        if number.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            raise SpecError(expr.where, f"{what} is not finite at the default parameters (a division by zero?)")
        if not number.is_Number or not number.is_real:
            raise SpecError(expr.where, f"{what} is not a real number at the default parameters ({number})")

    def at_defaults(self, value: sp.Expr) -> sp.Expr | None:
        """The value at the default parameters, or None where it depends on more than those."""
        if not value.free_symbols <= set(self._defaults):
            return None
        return value.xreplace(self._defaults).evalf(20) if value.free_symbols else value.evalf(20)

    def require_nonzero(self, value: sp.Expr, expr: Expr, what: str) -> None:
        """A value the equations divide by: neither 0 itself nor 0 at the default parameters."""
        at_defaults = self.at_defaults(value)
        if value == 0 or canonical(value) == 0:
            raise SpecError(expr.where, f"{what} is 0; the equations divide by it")
        if at_defaults is not None and at_defaults == 0:
            raise SpecError(expr.where, f"{what} is 0 at the default parameters; the equations divide by it")

    def require_differentiable(self, value: sp.Expr, expr: Expr, what: str) -> None:
        """Positions and kinetic terms are differentiated by the coordinates: abs and sign of an
        expression that moves with them have no derivative there (the engine would leave it
        unevaluated, and no code could be printed)."""
        # 0**x: its derivative is 0**x log(0); by the engine (sympy's diff of a long sum took 37 s
        # for the 64 positions of a planar arm in absolute angles)
        engine = to_engine(value)
        for x in value.free_symbols & set(self.coordinates):
            derivative = engine.diff(to_engine(x))
            if derivative.has(E.zoo) or derivative.has(E.nan):
                raise SpecError(expr.where, f"{what}: its derivative in {x.name} is not finite (as of 0**{x.name}): it "
                                            "cannot be differentiated")
        # (the engine's form too: it writes atan2(x, x) as a sign(x))
        calls = [(call, type(call).__name__ == "Abs", True) for call in engine.atoms(E.Function)
                 if type(call).__name__ in ("Abs", "sign")]
        for call, is_abs, reduced in [*((c, isinstance(c, sp.Abs), False) for c in value.atoms(sp.Abs, sp.sign)),
                                      *calls]:
            if {str(s) for s in call.free_symbols} & {c.name for c in self.coordinates}:
                raise SpecError(expr.where, f"{what}: {'abs' if is_abs else 'sign'}(...) of the coordinates cannot be "
                                            f"differentiated{f' (the expression reduces to {call})' if reduced else ''}"
                                            "; use it for parameters only (a smooth form such as "
                                            "sqrt(x**2 + eps**2) or tanh(x/eps) can stand in)")

    def engine_position(self, expr: Expr, what: str):
        return to_engine(self.parse_position(expr, what))

    def engine_constant(self, expr: Expr, what: str):
        """A quantity of a link given in the link's own frame (mass, com, inertia): one that
        changed with the coordinates would move within the link, which the recursions (a link
        is rigid) do not see."""
        value = self.parse_position(expr, what)
        if value.free_symbols & set(self.coordinates):
            raise SpecError(expr.where, f"{what} must not depend on the coordinates: it is fixed in its own frame")
        return to_engine(value)

    # -- Namespace protocol -------------------------------------------------------------------

    def value(self, name: str, where: Location) -> sp.Expr:
        if name in self._free_flyer:
            raise SpecError(where, f"{name!r} is a coordinate of body {self._free_flyer[name]!r}'s free-flyer (its "
                                   "position and quaternion), which no expression may use: forces on the body go "
                                   "in inputs (force, torque), its placement in frames")
        if name in self._symbols:
            return self._symbols[name]
        if name in self._pending:
            return self._resolve(name, where)
        kind = self._kinds.get(name)
        if kind == "input":
            raise SpecError(where, f"{name!r} is an input (a generalized force); inputs cannot appear in expressions")
        if kind is not None and kind.endswith("body"):
            raise SpecError(where, f"{name!r} is a body, not a value")
        known = set(self._symbols) | set(self._pending) | set(self._kinds)
        raise SpecError(where, f"undefined name {name!r}{did_you_mean(name, known)}: declare it as a coordinate, "
                               "parameter or definition")

    def time_derivative(self, name: str, where: Location) -> sp.Expr:
        if name in self._free_flyer:
            self.value(name, where)  # (says why not)
        if name in self._symbols and self._symbols[name] in self._velocity_of:
            return self._velocity_of[self._symbols[name]]
        if name in self._pending:
            value = self._resolve(name, where)
            if value.free_symbols & set(self.velocities):
                raise SpecError(where, f"dot({name}): {name!r} already depends on velocities")
            return self.total_derivative(value)
        if name in self._symbols:
            raise SpecError(where, f"dot({name}): {name!r} is a parameter, constant in time")
        return self.value(name, where)  # raises the message for inputs, bodies and unknown names

    def resolve_all(self) -> None:
        """Compute every definition and geared angle, used or not, so that each error shows."""
        for name in self._pending:
            self._resolve(name, None)

    # -- helpers ------------------------------------------------------------------------------

    def total_derivative(self, position: sp.Expr) -> sp.Expr:
        return sp.Add(*(sp.diff(position, q) * v for q, v in zip(self.coordinates, self.velocities)))

    def _resolve(self, name: str, where: Location | None) -> sp.Expr:
        if name not in self._values:
            if name in self._resolving:
                cycle = " -> ".join(self._resolving[self._resolving.index(name):] + [name])
                raise SpecError(where, f"definitions refer to each other in a cycle: {cycle}")
            self._resolving.append(name)
            self._values[name] = self._pending[name]()
            self._resolving.pop()
        return self._values[name]

    def _geared(self, driver, ratio: Expr) -> sp.Expr:
        if driver.text in self._kinds and self._kinds[driver.text] not in ("coordinate", "definition", "geared angle"):
            raise SpecError(driver.where, f"gear driver {driver.text!r} is a {self._kinds[driver.text]}; "
                                          "it must be a coordinate or a definition")
        value = self.parse_position(ratio, "a gear ratio")
        self.require_nonzero(value, ratio, "the gear ratio")
        return self.value(driver.text, driver.where) / value
