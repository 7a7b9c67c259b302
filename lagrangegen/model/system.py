"""The model: a description turned into symbols and energies, ready for differentiation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import Symbols, matrix_to_engine, to_engine
from lagrangegen.errors import Location, SpecError
from lagrangegen.model.bodies import Body, build_body
from lagrangegen.model.chain import Joint, build_chain
from lagrangegen.model.kinematics import as_built
from lagrangegen.model.namespace import SymbolTable
from lagrangegen.spec.schema import Spec
from lagrangegen.trig import canonical, require_expandable


@dataclass(frozen=True)
class Parameter:
    symbol: sp.Symbol
    default: float | None


@dataclass(frozen=True)
class Input:
    symbol: sp.Symbol
    on: sp.Expr  # the input does virtual work u * d(on); its column of B is grad(on)


@dataclass(frozen=True)
class Model:
    """Symbols and energies in sympy; the bodies' kinematics in the algebra engine."""

    name: str
    description: str
    source: str  # the description's path, as given
    digest: str  # sha256 of the description file
    coordinates: tuple[sp.Symbol, ...]
    velocities: tuple[sp.Symbol, ...]
    parameters: tuple[Parameter, ...]
    inputs: tuple[Input, ...]
    bodies: tuple[Body, ...]
    extra_kinetic: sp.Expr  # the description's `kinetic` terms, quadratic in the velocities
    potential: sp.Expr  # V: gravity, springs and the `potential` terms
    dissipation: sp.Expr  # R: Rayleigh's function of the dampers and joint damping
    friction: tuple[sp.Expr, ...]  # generalized Coulomb friction forces, added to F = dR/dq'
    symbols: Symbols  # converts engine expressions back to sympy with this model's symbols
    expanded: bool  # kinematics in the trigonometric normal form (else as built, for code)
    # For a serial chain with no other bodies: its links in spatial form, for the recursions of
    # derive.spatial; else None.
    joints: tuple[Joint, ...] | None = None
    # With joints and no potential but gravity: gravity in the chain base's axes (3 x 1), so that
    # the Newton-Euler recursion gives C q' + G at once; else None.
    chain_gravity: object | None = None

    @property
    def masses(self) -> tuple[sp.Expr, ...]:
        """Body masses that are plain symbols: the natural factors to group terms by."""
        seen = []
        for body in self.bodies:
            mass = self.symbols.to_sympy(body.mass)
            if mass.is_Symbol and mass not in seen:
                seen.append(mass)
        return tuple(seen)


def build_model(spec: Spec, expanded: bool = True) -> Model:
    """The model of a description; `expanded=False` leaves the kinematics as nested products
    (see model.kinematics), the start of the recursive formulation for generated code."""
    table = SymbolTable(spec, canonical if expanded else as_built)
    table.resolve_all()
    gravity = _gravity(spec, table)
    gravity = matrix_to_engine(gravity) if gravity is not None else None
    chain = build_chain(spec.chain, table, gravity) if spec.chain else None
    frames = chain.frames if chain else {}
    bodies = (chain.bodies if chain else ()) + tuple(build_body(b, table, gravity, frames) for b in spec.bodies)
    symbols = table.symbols

    potential = sp.Add(*(symbols.to_sympy(body.potential) for body in bodies))
    for spring in spec.springs:
        stretch = table.parse_position(spring.on, "a spring's 'on'")
        if spring.rest is not None:
            stretch -= table.parse_position(spring.rest, "a spring's rest length")
        potential += table.parse_position(spring.stiffness, "a stiffness") * stretch**2 / 2
    for term in spec.potential:
        potential += table.parse_position(term, "a potential energy term")

    dissipation = symbols.to_sympy(chain.dissipation) if chain else sp.Integer(0)
    for damper in spec.dampers:
        rate = table.total_derivative(table.parse_position(damper.on, "a damper's 'on'"))
        dissipation += table.parse_position(damper.coefficient, "a damping coefficient") * rate**2 / 2

    extra_kinetic = sp.Integer(0)
    for term in spec.kinetic:
        value = table.parse(term)
        table.require_differentiable(value, term, "a kinetic energy term")
        _require_quadratic(value, table.velocities, term.where)
        extra_kinetic += value

    inputs = tuple(Input(symbol, table.parse_position(i.on, f"input {i.name.text!r}"))
                   for symbol, i in zip(table.inputs, spec.inputs))
    return Model(
        name=spec.name.text,
        description=spec.description,
        source=spec.path,
        digest=spec.digest,
        coordinates=table.coordinates,
        velocities=table.velocities,
        parameters=tuple(Parameter(s, p.default) for s, p in zip(table.parameters, spec.parameters)),
        inputs=inputs,
        bodies=bodies,
        extra_kinetic=extra_kinetic,
        potential=potential,
        dissipation=dissipation,
        friction=chain.friction if chain else (sp.Integer(0),) * len(table.coordinates),
        symbols=symbols,
        expanded=expanded,
        joints=chain.joints if chain and not spec.bodies else None,
        chain_gravity=(chain.base_gravity if chain and chain.joints and not spec.bodies and not spec.springs
                       and not spec.potential else None),
    )


def _gravity(spec: Spec, table: SymbolTable) -> sp.ImmutableMatrix | None:
    """The gravity vector, after checking that it and all world centres of mass agree in size."""
    sizes = {len(b.com) for b in spec.bodies if b.com is not None and b.frame is None}
    if spec.chain:
        sizes.add(3)
    if len(sizes) > 1:
        where = spec.chain.where if spec.chain else spec.bodies[0].name.where
        raise SpecError(where, "all centres of mass must have the same number of components (2 or 3; "
                               "3 with a chain)")
    if spec.gravity is None:
        return None
    gravity = sp.ImmutableMatrix([table.parse_position(e, "gravity") for e in spec.gravity])
    if sizes and sizes != {len(gravity)}:
        raise SpecError(spec.gravity_where, f"gravity has {len(gravity)} components but the centres of mass "
                                            f"have {sizes.pop()}")
    return gravity


def _require_quadratic(term: sp.Expr, velocities: tuple[sp.Symbol, ...], where: Location) -> None:
    """T must be a quadratic form in q' whose matrix depends on q only (so D = Hessian of T)."""
    velocity_set = set(velocities)
    require_expandable(to_engine(term))
    for product in sp.Add.make_args(sp.expand(term)):
        degree = 0
        for base, exponent in product.as_powers_dict().items():
            if base in velocity_set:
                degree += exponent
            elif base.free_symbols & velocity_set:
                degree = None
                break
        if degree != 2:
            raise SpecError(where, "a kinetic energy term must be quadratic in the velocities "
                                   f"(found the term {product})")
