"""The model: a description turned into symbols and energies, ready for differentiation."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import sympy as sp

from lagrangegen.algebra import E, Symbols, matrix_to_engine, to_engine
from lagrangegen.errors import Location, SpecError
from lagrangegen.model.bodies import Body, build_bodies, in_space, tree_joints
from lagrangegen.model.forces import input_column, tree_input_columns
from lagrangegen.model.frames import NamedFrame, named_frames
from lagrangegen.model.free_flyer import NQ_BASE, NV_BASE, FreeFlyer, velocity_symbols
from lagrangegen.model.chain import FrictionTerm, Joint, build_chain, coulomb_parts, fixed_links_carried
from lagrangegen.model.constraints import ConstraintRow, build_constraints
from lagrangegen.spec.names import IDENTIFIER
from lagrangegen.model.kinematics import as_built
from lagrangegen.model.namespace import LocatedValue, SymbolTable
from lagrangegen.spec.schema import Spec, free_flyer_body
from lagrangegen.trig import MAX_EXPANDED_TERMS, canonical, canonical_in_doubles, expanded_size, require_expandable


@dataclass(frozen=True)
class Parameter:
    symbol: sp.Symbol
    default: float | None


@dataclass(frozen=True)
class Input:
    symbol: sp.Symbol
    on: sp.Expr | None  # the input does virtual work u * d(on); its column of B is grad(on)
    column: object = None  # else its column of B (n x 1, engine): a force or torque on a body (model.forces)


@dataclass(frozen=True, repr=False)  # (a repr would print every expression: deep ones crash the printer)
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
    potential: sp.Expr  # V: gravity, springs and the `potential` terms; but see `weights`
    dissipation: sp.Expr  # R: Rayleigh's function of the dampers and joint damping
    friction: tuple[sp.Expr, ...]  # generalized Coulomb friction forces, added to F = dR/dq'
    symbols: Symbols  # converts engine expressions back to sympy with this model's symbols
    expanded: bool  # kinematics in the trigonometric normal form (else as built, for code)
    # For a serial chain with no other bodies: its links in spatial form, for the recursions of
    # derivation.spatial; else None.
    joints: tuple[Joint, ...] | None = None
    # With joints and no potential but gravity: gravity in the chain base's axes (3 x 1), so that
    # the Newton-Euler recursion gives C q' + G at once; else None.
    chain_gravity: object | None = None
    # The masses, inertias, positions and kinetic terms that move with the state: each must be
    # real and finite wherever the system goes (`check` samples them).
    moving_values: tuple[LocatedValue, ...] = ()
    # The recursive model's bodies' potential, not in `potential`: an engine expression of nested
    # products, which a conversion to sympy would walk as trees (a 30-joint chain: minutes).
    weights: object = 0
    latex: tuple[tuple[str, str], ...] = ()  # (declared name, its LaTeX) from the description's `latex:` key
    units: tuple[tuple[str, str], ...] = ()  # (declared name or t, its unit) from the `units:` key, for plots
    frames: tuple[NamedFrame, ...] = ()  # named frames on bodies and links (model.frames)
    friction_terms: tuple[FrictionTerm, ...] = ()  # F, coefficient by coefficient (for the regressor)
    # With joints: gravity in the base's axes (3 x 1; None: no gravity), whatever else the
    # description has (unlike chain_gravity)
    joints_gravity: object | None = None
    joints_base: tuple = (E.eye(3), E.zeros(3, 1))  # with joints: (world-from-base rotation, base origin)
    constraints: tuple[ConstraintRow, ...] = ()  # rows of A q' + b = 0 with their multipliers (model.constraints)
    independent: tuple[int, ...] = ()  # the coordinates (indices) that assembling keeps (`independent:`)
    # A floating base with a quaternion (model.free_flyer): q starts with its 7 coordinates and the
    # velocities v (NV = NQ - 1) with its 6 rates; else None, and the velocities are q'
    free_flyer: FreeFlyer | None = None

    def rate_coordinates(self) -> tuple:
        """Per velocity, the coordinate it is the rate of (None for the free-flyer's six)."""
        if self.free_flyer is None:
            return self.coordinates
        return (None,) * len(self.free_flyer.velocities) + self.coordinates[len(self.free_flyer.coordinates):]

    def rate_names(self) -> tuple[str, ...]:
        """Each velocity's name on the command line and in reports: `q1'` for a coordinate's rate,
        a free-flyer's own names for its six (hub_vx, ..., hub_wz: they are no coordinate's rate)."""
        return tuple(v.name if q is None else q.name + "'" for q, v in zip(self.rate_coordinates(), self.velocities))

    @property
    def total_potential(self) -> sp.Expr:
        """V in sympy, the bodies' weights included."""
        return self.potential + self.symbols.to_sympy(self.weights) if self.weights != 0 else self.potential

    @property
    def masses(self) -> tuple[sp.Expr, ...]:
        """Body masses that are plain symbols: the natural factors to group terms by."""
        seen = []
        for body in self.bodies:
            mass = self.symbols.to_sympy(body.mass)
            if mass.is_Symbol and mass not in seen:
                seen.append(mass)
        return tuple(seen)


def build_model(spec: Spec, expanded: bool = True, doubles: bool = False) -> Model:
    """The model of a description; `expanded=False` leaves the kinematics as nested products
    (see model.kinematics), the start of the recursive formulation for generated code; `doubles`
    (expanded, for generated code) takes sin and cos of numbers as their doubles."""
    table = SymbolTable(spec, (canonical_in_doubles if doubles else canonical) if expanded else as_built)
    table.resolve_all()
    gravity = _gravity(spec, table)
    gravity = matrix_to_engine(gravity) if gravity is not None else None
    chain = build_chain(spec.chain, table, gravity) if spec.chain else None
    frames = chain.frames if chain else {}
    own_bodies, placements, frames = build_bodies(spec.bodies, table, gravity, frames)
    bodies = (chain.bodies if chain else ()) + own_bodies
    # A tree of bodies on joints alone gets the recursions of derivation.spatial, as a chain does.
    tree = tree_joints(spec.bodies, own_bodies, placements, table) if spec.is_tree else None
    symbols = table.symbols

    # the recursive model keeps the bodies' potential in the engine (`weights`): only `derive` reads it
    potential = [symbols.to_sympy(body.potential) for body in bodies] if expanded else []
    for spring in spec.springs:
        stretch = table.parse_position(spring.on, "a spring's 'on'")
        if spring.rest is not None:
            stretch -= table.parse_position(spring.rest, "a spring's rest length")
        potential.append(table.parse_position(spring.stiffness, "a stiffness") * stretch**2 / 2)
    for term in spec.potential:
        potential.append(table.parse_position(term, "a potential energy term"))

    dissipation = [symbols.to_sympy(chain.dissipation)] if chain else []
    friction = list(chain.friction) if chain else [sp.Integer(0)] * len(table.coordinates)
    friction_terms = list(chain.friction_terms) if chain else []
    for number, damper in enumerate(spec.dampers, start=1):
        rate = table.total_derivative(table.parse_position(damper.on, "a damper's 'on'"))
        along = [sp.diff(rate, v) for v in table.velocities]  # the force on the rate, per coordinate
        name = damper.on.text.strip() if IDENTIFIER.match(damper.on.text.strip()) else f"damper{number}"
        if damper.coefficient is not None:
            coefficient = table.parse_position(damper.coefficient, "a damping coefficient")
            dissipation.append(coefficient * rate**2 / 2)
            friction_terms.append(FrictionTerm(f"{name}.fv", coefficient, tuple(rate * a for a in along)))
        if damper.coulomb is not None:  # the force fc sign(rate) along the rate
            level, shape = coulomb_parts(table, damper.coulomb, damper.coulomb_smoothing, rate, "a damper")
            for k, a in enumerate(along):
                friction[k] += level * shape * a
            friction_terms.append(FrictionTerm(f"{name}.fc", level, tuple(shape * a for a in along)))

    extra_kinetic = []
    for term in spec.kinetic:
        value = table.parse(term)
        table.require_differentiable(value, term, "a kinetic energy term")
        table.require_real(value, term, "a kinetic energy term")
        _require_quadratic(value, table.velocities, term.where)
        if expanded_size(to_engine(value)) > MAX_EXPANDED_TERMS:  # every formulation expands its Hessian
            raise SpecError(term.where, f"this kinetic energy term expands to more than {MAX_EXPANDED_TERMS:,} terms "
                                        "(its second derivatives in the velocities are taken expanded): write it "
                                        "with smaller powers of sums, or describe the motion by a body")
        extra_kinetic.append(value)

    joints = chain.joints if chain and not spec.bodies else tree
    joints = fixed_links_carried(joints) if joints is not None else None
    by_name = {body.name: body for body in own_bodies}
    constraints = build_constraints(spec, table, _point_finder(spec, table, frames)) if spec.constraints else ()
    free = _free_flyer(spec, table)
    if free is not None and spec.constraints:
        raise SpecError(spec.constraints[0].name.where, "constraints on a system with a free-flyer (a floating joint with a "
                                                   "quaternion) are not built yet; orientation: zyx takes them")
    column = (tree_input_columns(spec, tree, table) if free is not None  # (forces and torques on bodies)
              else lambda given: input_column(given, spec, by_name, frames, table))
    inputs = tuple(Input(symbol, table.parse_position(i.on, f"input {i.name.text!r}")) if i.on is not None
                   else Input(symbol, None, column(i))
                   for symbol, i in zip(table.inputs, spec.inputs))
    return Model(
        name=spec.name.text,
        description=spec.description,
        source=spec.path,
        digest=spec.digest,
        coordinates=table.coordinates,
        velocities=table.velocities if free is None else free.velocities + table.velocities[len(free.coordinates):],
        parameters=tuple(Parameter(s, p.default) for s, p in zip(table.parameters, spec.parameters)),
        inputs=inputs,
        bodies=bodies,
        extra_kinetic=_total(extra_kinetic),
        potential=_total(potential),
        weights=E.Integer(0) if expanded else E.Add(*[body.potential for body in bodies]),
        dissipation=_total(dissipation),
        # (a free-flyer's 7 coordinates have 6 velocities: no friction acts on them)
        friction=tuple(friction) if free is None else (sp.Integer(0),) * NV_BASE + tuple(friction[NQ_BASE:]),
        symbols=symbols if free is None else Symbols(table.coordinates + table.velocities + free.velocities
                                                     + table.parameters),
        expanded=expanded,
        joints=joints,
        moving_values=tuple(table.moving_values.values()),
        chain_gravity=_recursion_gravity(spec, chain, tree, gravity),
        latex=spec.latex,
        units=spec.units,
        frames=named_frames(spec, table, frames, gravity, kinematics=expanded or joints is None),
        friction_terms=tuple(friction_terms),
        joints_base=chain.base_placement if chain is not None else (E.eye(3), E.zeros(3, 1)),
        constraints=constraints,
        independent=tuple(table.coordinates.index(table.value(n.text, n.where)) for n in spec.independent),
        joints_gravity=(chain.base_gravity if chain is not None and not spec.bodies
                        else in_space(gravity) if tree is not None and gravity is not None else None),
        free_flyer=free,
    )


def _free_flyer(spec: Spec, table: SymbolTable) -> FreeFlyer | None:
    body = free_flyer_body(spec)
    if body is None:
        return None
    return FreeFlyer(body.name.text, table.coordinates[:NQ_BASE], velocity_symbols(body.name.text))


def _recursion_gravity(spec: Spec, chain, tree, gravity):
    """Gravity in the base's axes where the recursions give C q' + G at once: a chain or a tree
    of bodies on joints alone, with no potential but gravity; else None."""
    if spec.springs or spec.potential:
        return None
    if chain is not None:
        return chain.base_gravity if chain.joints and not spec.bodies else None
    return in_space(gravity) if tree is not None and gravity is not None else None


def _total(terms: list[sp.Expr]) -> sp.Expr:
    """The sum of the terms, each distinct one once with its count: a YAML alias may repeat one
    term many thousand times, and sympy's sum grown term by term would take quadratic time."""
    counts = Counter(terms)
    return sp.Add(*(term * count if count > 1 else term for term, count in counts.items()))


def _gravity(spec: Spec, table: SymbolTable) -> sp.ImmutableMatrix | None:
    """The gravity vector, after checking that it and all world centres of mass agree in size."""
    sizes = {len(b.com) for b in spec.bodies if b.com is not None and b.frame is None and b.joint is None}
    if spec.chain or any(b.joint is not None and not b.joint.planar for b in spec.bodies):
        sizes.add(3)
    if any(b.joint is not None and b.joint.planar for b in spec.bodies):
        sizes.add(2)  # (embedded in 3-D: they take gravity as (gx, gy, 0))
    if len(sizes) > 1:
        where = spec.chain.where if spec.chain else spec.bodies[0].name.where
        raise SpecError(where, "all centres of mass must have the same number of components (2 or 3; "
                               "3 with a chain or spatial bodies on joints, 2 with planar ones)")
    if spec.gravity is None:
        return None
    gravity = sp.ImmutableMatrix([table.parse_position(e, "gravity") for e in spec.gravity])
    if sizes and sizes != {len(gravity)}:
        raise SpecError(spec.gravity_where, f"gravity has {len(gravity)} components but the centres of mass "
                                            f"have {sizes.pop()}")
    return gravity


def _point_finder(spec: Spec, table: SymbolTable, frames: dict):
    """point_of(body, point, what): a body point's world position (3 sympy expressions): for a
    body in the world, the point is given in world coordinates; on a chain link or a joint, in its
    frame (its origin plus its rotation times the point)."""
    world = {b.name.text for b in spec.bodies if b.joint is None and b.frame is None}

    def point_of(body: str, point, what: str) -> list[sp.Expr]:
        values = [table.parse_position(e, f"{what}: point") for e in point] + [sp.Integer(0)] * (3 - len(point))
        if body == "world" or body in world:
            return values
        frame = frames[body]
        placed = frame.origin + frame.rotation * E.Matrix([to_engine(v) for v in values])
        return [table.symbols.to_sympy(e) for e in placed]

    return point_of


def _require_quadratic(term: sp.Expr, velocities: tuple[sp.Symbol, ...], where: Location) -> None:
    """T must be a quadratic form in q' whose matrix depends on q only (so D = Hessian of T).
    Decided from the expression's structure where it can be (bounds on the degree of every
    term), else by expanding it, which is bounded first."""
    velocity_set = set(velocities)
    low, high = _velocity_degrees(term, velocity_set)
    if (low, high) == (2, 2):
        return
    if high is not None and high < 2 or low is not None and low > 2:
        raise SpecError(where, "a kinetic energy term must be quadratic in the velocities "
                               f"(its terms have degree {low} to {high} in them)")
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


def _velocity_degrees(expr: sp.Expr, velocities: set) -> tuple[int | None, int | None]:
    """(lowest, highest) degree in the velocities over the terms of the expanded expression, as
    bounds from its structure alone; None where it is not a polynomial in them (or unknown)."""
    if not expr.free_symbols & velocities:
        return 0, 0
    if expr in velocities:
        return 1, 1
    if expr.is_Add:
        degrees = [_velocity_degrees(a, velocities) for a in expr.args]
        if any(d is None for pair in degrees for d in pair):
            return None, None
        return min(d[0] for d in degrees), max(d[1] for d in degrees)
    if expr.is_Mul:
        low = high = 0
        for factor in expr.args:
            a, b = _velocity_degrees(factor, velocities)
            if a is None or b is None:
                return None, None
            low, high = low + a, high + b
        return low, high
    if expr.is_Pow and expr.exp.is_Integer and expr.exp >= 0:
        a, b = _velocity_degrees(expr.base, velocities)
        return (None, None) if a is None else (a * int(expr.exp), b * int(expr.exp))
    return None, None
