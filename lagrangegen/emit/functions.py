"""The generated functions, each declared once: its name, arguments, results and what it
computes. The Python and C backends (emit/python.py, emit/c.py), their templates, the code
generator (emit/code.py::routines) and the names generated code keeps for itself
(lagrangegen/reserved.py) all read this table: a new function is one entry here and its
expressions in code.py. Pure data: the description's checks import it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class GeneratedFunction:
    name: str
    arguments: tuple[str, ...]  # of "q", "qd", "qdd", "u", "t" (time, one number), in order
    results: tuple[str, ...]  # the outputs' keys (code.py); C's output arguments bear these names
    python_doc: str  # {n}, {m}: the numbers of coordinates and inputs
    c_doc: str
    solves: bool = False  # D x = rhs is solved for its result (forward dynamics): C returns a status
    # written in the templates from the other functions (linearize), not from expressions of its own
    composed: bool = False
    scalars: bool = False  # its results are numbers, not vectors or matrices (Python returns floats)
    internal: bool = False  # a step of the C's composed functions: static there, not in the header nor the Python


FUNCTIONS = (
    GeneratedFunction("D", ("q",), ("D",), "Inertia matrix D(q), shape (..., {n}, {n}).",
                      "Inertia matrix D(q): D[NV*NV], row-major."),
    GeneratedFunction("C", ("q", "qd"), ("C",), "Coriolis and centrifugal matrix C(q, q'), shape (..., {n}, {n}).",
                      "Coriolis and centrifugal matrix C(q, qd): C[NV*NV], row-major."),
    GeneratedFunction("G", ("q",), ("G",), "Gravity and spring forces G(q) = dV/dq, shape (..., {n}).",
                      "Gravity and spring forces G(q) = dV/dq: G[NV]."),
    GeneratedFunction("DCG", ("q", "qd"), ("D", "C", "G"),
                      "(D, C, G) in one call: the values of D(q), C(q, q'), G(q), in less time than the three\n"
                      "    calls (sin, cos and the kinematics they share are computed once).",
                      "D[NV*NV], C[NV*NV] and G[NV] in one call: the values of the three functions above, in\n"
                      " * less time than the three calls (sin, cos and the kinematics they share are computed once)."),
    GeneratedFunction("F", ("q", "qd"), ("F",), "Dissipative forces F(q, q') = dR/dq', shape (..., {n}).",
                      "Dissipative forces F(q, qd) = dR/dqd: F[NV]."),
    GeneratedFunction("B", ("q",), ("B",), "Input matrix B(q), shape (..., {n}, {m}).",
                      "Input matrix B(q): B[NV*NU], row-major."),
    GeneratedFunction("forward_dynamics", ("q", "qd", "u"), ("qdd",),
                      "Accelerations q'' solving D q'' = B u - C q' - G - F, shape (..., {n}).\n\n"
                      "    Raises ValueError where D(q) is not positive definite.",
                      "Accelerations qdd[NV] solving D qdd = B u - C qd - G - F by an LDL^T\n"
                      " * factorisation on the stack. Returns 0, or -1 where D is not positive definite\n"
                      " * (qdd is then left unspecified).", solves=True),
    GeneratedFunction("inverse_dynamics", ("q", "qd", "qdd"), ("tau",), "Forces D q'' + C q' + G + F, shape (..., {n}).",
                      "Forces tau[NV] = D qdd + C qd + G + F."),
    GeneratedFunction("energy", ("q", "qd"), ("T", "V"),
                      "(T, V): the kinetic energy q'^T D q' / 2 and the potential energy (gravity, springs,\n"
                      "    potential terms; zero where the description puts it), each of shape (...).",
                      "The kinetic energy T[0] = qd^T D qd / 2 and the potential energy V[0] (gravity, springs,\n"
                      " * potential terms; zero where the description puts it).", scalars=True),
)


def frame_functions(frame: str) -> tuple[GeneratedFunction, ...]:
    """The three functions of a named frame (model.frames)."""
    return (
        GeneratedFunction(f"frame_{frame}", ("q",), ("pos", "R"),
                          f"(position (..., 3), rotation (..., 3, 3)) of frame {frame!r}: its origin in the world and\n"
                          "    its world-from-frame rotation.",
                          f"Placement of frame {frame!r}: its origin pos[3] in the world and its world-from-frame\n"
                          " * rotation R[9], row-major."),
        GeneratedFunction(f"jacobian_{frame}", ("q",), ("J",),
                          f"Jacobian of frame {frame!r}, shape (..., 6, {{n}}): rows 0-2 the linear velocity of its origin,\n"
                          "    rows 3-5 its angular velocity, both in world axes (Pinocchio's LOCAL_WORLD_ALIGNED).",
                          f"Jacobian J[6*NV] of frame {frame!r}, row-major: rows 0-2 the linear velocity of its origin,\n"
                          " * rows 3-5 its angular velocity, both in world axes (Pinocchio's LOCAL_WORLD_ALIGNED)."),
        GeneratedFunction(f"jacobian_dot_qd_{frame}", ("q", "qd"), ("a",),
                          f"J' q' of frame {frame!r}, shape (..., 6): its classical acceleration at q'' = 0 (linear\n"
                          "    then angular, world axes), so that the acceleration is jacobian(q) @ qdd + this.",
                          f"J' qd of frame {frame!r}: a[6], its classical acceleration at qdd = 0 (linear, then\n"
                          " * angular, world axes); the acceleration is J qdd + a."),
    )


# Identification (derivation/regressor.py): the regressor in the standard parameters, and in the base ones.
REGRESSOR_FUNCTIONS = (
    GeneratedFunction("regressor", ("q", "qd", "qdd"), ("Y",),
                      "Regressor Y(q, q', q''), shape (..., {n}, NPI): Y @ parameter_vector() = inverse_dynamics(q, qd, qdd),\n"
                      "    linear in the standard parameters PARAMETER_VECTOR_NAMES.",
                      "Regressor Y[NQ*NPI], row-major: Y pi = inverse dynamics, pi the standard parameters\n"
                      " * (NAME_parameter_vector)."),
    GeneratedFunction("parameter_vector", (), ("pi",),
                      "The standard parameters pi (PARAMETER_VECTOR_NAMES) of the parameter values, shape (NPI,).",
                      "The standard parameters pi[NPI] of the parameter values (see the list above)."),
    GeneratedFunction("base_regressor", ("q", "qd", "qdd"), ("Yb",),
                      "Base regressor, shape (..., {n}, NBASE): Y's independent columns, so that\n"
                      "    Yb @ base_parameter_vector() = inverse_dynamics(q, qd, qdd), of full column rank.",
                      "Base regressor Yb[NQ*NBASE], row-major: Yb beta = inverse dynamics, beta the base\n"
                      " * parameters (NAME_base_parameter_vector), of full column rank."),
    GeneratedFunction("base_parameter_vector", (), ("beta",),
                      "The base parameters (BASE_PARAMETER_NAMES: their combinations of the standard ones),\n"
                      "    shape (NBASE,).",
                      "The base parameters beta[NBASE]: the combinations of the standard ones listed above."),
)


REGRESSOR_NAMES = tuple(f.name for f in REGRESSOR_FUNCTIONS)


# Derivatives, for optimal control and linearization: through the recursions' intermediates
# (algebra.derivatives), in the recursive formulation.
DERIVATIVE_FUNCTIONS = (
    GeneratedFunction("inverse_dynamics_derivatives", ("q", "qd", "qdd"), ("dtau_dq", "dtau_dqd"),
                      "(dtau_dq, dtau_dqd), each of shape (..., {n}, {n}): the derivatives of inverse_dynamics(q, qd, qdd)\n"
                      "    in q and q' (in q'' it is D(q)); sign(q') of Coulomb friction counts as constant.",
                      "The derivatives dtau_dq[NQ*NQ] and dtau_dqd[NQ*NQ] (row-major, row i: tau_i) of the\n"
                      " * inverse dynamics in q and qd (in qdd it is D); Coulomb friction's sign(qd) counts as constant."),
    GeneratedFunction("input_jacobian", ("q", "u"), ("dBu_dq",),
                      "d(B(q) u)/dq, shape (..., {n}, {n}): how the generalized inputs change with q at fixed u.",
                      "dBu_dq[NQ*NQ], row-major: the derivative of the generalized inputs B(q) u in q."),
    GeneratedFunction("linearize", ("q", "qd", "u"), ("A", "B"),
                      "(A, B) of x' = f(x, u) linearized at (q, q', u), x = (q, q'): A = [[0, I], [dq''/dq, dq''/dq']],\n"
                      "    shape (..., {n2}, {n2}), B = [[0], [D^-1 B(q)]], shape (..., {n2}, {m}); from -D^-1 times the\n"
                      "    derivatives of inverse dynamics at q'' = forward_dynamics(q, qd, u), as Pinocchio's ABA\n"
                      "    derivatives. Raises ValueError where D(q) is not positive definite.",
                      "A[2NQ*2NQ] and B[2NQ*NU] (row-major) of x' = f(x, u) linearized at (q, qd, u), x = (q, qd):\n"
                      " * A = [0 I; dqdd/dq dqdd/dqd], B = [0; D^-1 B(q)], from D^-1 times the derivatives of the\n"
                      " * inverse dynamics at qdd = forward dynamics. Returns 0, or -1 where D is not positive definite.",
                      solves=True, composed=True),
)


# A free-flyer's (model/free_flyer.py): the functions of legged control, from the recursions;
# integrate, difference, normalize and configuration_rate (the configuration space's) are written
# in the templates (templates/*/free_flyer.*.j2).
FREE_FLYER_FUNCTIONS = (
    GeneratedFunction("nonlinear_effects", ("q", "qd"), ("nle",),
                      "The nonlinear effects C v + G + F, shape (..., {n}): the forces at v' = 0 (Pinocchio's\n"
                      "    nonLinearEffects), so that D v' + nonlinear_effects = B u.",
                      "The nonlinear effects nle[NV] = C v + G + F: the forces at v' = 0 (Pinocchio's\n"
                      " * nonLinearEffects), so that D v' + nle = B u."),
    GeneratedFunction("center_of_mass", ("q",), ("com",),
                      "The centre of mass of the whole system in the world, shape (..., 3).",
                      "The centre of mass com[3] of the whole system in the world."),
    GeneratedFunction("center_of_mass_jacobian", ("q",), ("Jcom",),
                      "The centre of mass' Jacobian, shape (..., 3, {n}): its velocity is Jcom @ v (world axes).",
                      "The centre of mass' Jacobian Jcom[3*NV], row-major: its velocity is Jcom v (world axes)."),
    GeneratedFunction("centroidal_map", ("q",), ("AG",),
                      "The centroidal momentum matrix A_G, shape (..., 6, {n}): A_G @ v is the momentum, linear\n"
                      "    (rows 0-2) then angular about the centre of mass (rows 3-5), world axes (Pinocchio's\n"
                      "    computeCentroidalMap).",
                      "The centroidal momentum matrix AG[6*NV], row-major: AG v is the momentum, linear (rows\n"
                      " * 0-2) then angular about the centre of mass (rows 3-5), world axes."),
    GeneratedFunction("centroidal_map_dot_v", ("q", "qd"), ("dAG_v",),
                      "A_G' v, shape (..., 6): the rate of the centroidal momentum at v' = 0 (gravity left\n"
                      "    out), so that its rate is centroidal_map(q) @ v' + this.",
                      "dAG_v[6] = AG' v: the rate of the centroidal momentum at v' = 0 (gravity left out); its\n"
                      " * rate is AG v' + dAG_v."),
)
# written in the templates (the exponential map is no expression of the table's kind)
CONFIGURATION_FUNCTIONS = ("integrate", "difference", "normalize", "configuration_rate")


# A constrained system's (model/constraints.py): A q' + b = 0 row by row, {c} of them; the
# functions that solve with them (constrained_dynamics, assemble, project) are written in the
# templates from these and D, C, G, F, B.
CONSTRAINT_FUNCTIONS = (
    GeneratedFunction("constraint", ("q", "t"), ("phi",),
                      "The holonomic constraints' residuals phi(q, t), shape (..., {c}): zero on the constraint\n"
                      "    (0 in the rows of velocity constraints).",
                      "The holonomic constraints' residuals phi[NC] (0 in the rows of velocity constraints)."),
    GeneratedFunction("constraint_jacobian", ("q", "t"), ("A",),
                      "The constraint Jacobian A(q, t), shape (..., {c}, {n}): the constraints are A q' + b = 0.",
                      "The constraint Jacobian A[NC*NQ], row-major: the constraints are A qd + b = 0."),
    GeneratedFunction("constraint_rate", ("q", "qd", "t"), ("rate",),
                      "A(q, t) q' + b(q, t), shape (..., {c}): zero where the rates keep the constraints.",
                      "rate[NC] = A qd + b: zero where the rates keep the constraints."),
    GeneratedFunction("constraint_bias", ("q", "qd", "t"), ("bias",),
                      "The bias A' q' + the time terms, shape (..., {c}): the accelerations that keep the\n"
                      "    constraints satisfy A(q, t) q'' = -bias.",
                      "bias[NC] = A' qd + the time terms: the accelerations that keep the constraints satisfy\n"
                      " * A qdd = -bias."),
)


# With constraints, forward_dynamics is theirs (written in the templates from the functions above);
# the accelerations without them keep this name.
UNCONSTRAINED_FORWARD_DYNAMICS = replace(
    next(f for f in FUNCTIONS if f.name == "forward_dynamics"), name="unconstrained_forward_dynamics",
    python_doc="Accelerations q'' without the constraints, solving D q'' = B u - C q' - G - F, shape (..., {n}).\n\n"
               "    Raises ValueError where D(q) is not positive definite.",
    c_doc="Accelerations qdd[NV] without the constraints, solving D qdd = B u - C qd - G - F by an LDL^T\n"
          " * factorisation on the stack. Returns 0, or -1 where D is not positive definite\n"
          " * (qdd is then left unspecified).")

# The C's constrained_dynamics from one CSE of all it needs (each routine computes its own sines and
# cosines: the four-bar's three routines took 40 % longer than this one)
CONSTRAINED_TERMS = GeneratedFunction(
    "constrained_terms", ("q", "qd", "u", "t"), ("L", "qdd", "A", "bias"), "",
    "D's upper triangle in L[NQ*NQ] (its lower one zero), B u - C qd - G - F in qdd[NQ], A[NC*NQ] and bias[NC].",
    internal=True)

COMPOSED = {f.name: f for f in DERIVATIVE_FUNCTIONS if f.composed}  # written in the templates


def functions_of(frames: tuple[str, ...] = (), identification: bool = False,
                 constrained: bool = False, free_flyer: bool = False) -> tuple[GeneratedFunction, ...]:
    """The generated functions of a system with these named frames (and, from the recursive
    formulation, the regressor and derivatives; with constraints, theirs; with a free-flyer, its),
    in order."""
    plain = tuple(UNCONSTRAINED_FORWARD_DYNAMICS if constrained and f.name == "forward_dynamics" else f
                  for f in FUNCTIONS)
    return (plain + tuple(f for frame in frames for f in frame_functions(frame))
            + (REGRESSOR_FUNCTIONS + DERIVATIVE_FUNCTIONS if identification else ())
            + (CONSTRAINT_FUNCTIONS + (CONSTRAINED_TERMS,) if constrained else ())
            + (FREE_FLYER_FUNCTIONS if free_flyer else ()))


# the names every system's code uses, whatever its frames
ALL_RESULTS = frozenset({r for f in functions_of(("F",), True, True, True) for r in (f.name, *f.results, *f.arguments)}
                        | set(CONFIGURATION_FUNCTIONS))


# --functions and `functions:` (contract section 7): the functions written are those asked for and
# those the asked ones are computed from. The templates write these from the table's functions:
TEMPLATE_FUNCTIONS_NEED = {
    "linearize": ("forward_dynamics", "inverse_dynamics_derivatives", "input_jacobian", "D", "B"),
}
# with constraints, their solving functions (forward_dynamics then is theirs) come together, from:
CONSTRAINED_FUNCTIONS = ("constrained_dynamics", "forward_dynamics", "assemble", "project")
CONSTRAINED_NEED = ("constraint", "constraint_jacobian", "constraint_rate", "constraint_bias", "D", "B",
                    "inverse_dynamics", "constrained_terms")


def wants(functions: frozenset | None, *names: str) -> bool:
    """Whether any of these generated functions is among `functions` (None: all are)."""
    return functions is None or any(name in functions for name in names)


def selectable_names(frames: tuple[str, ...], identification: bool, constrained: bool, free_flyer: bool) -> tuple[str, ...]:
    """The names --functions takes for a system: its generated functions, in the table's order."""
    table = [f.name for f in functions_of(frames, identification, constrained, free_flyer) if not f.internal]
    composed = ([name for name in TEMPLATE_FUNCTIONS_NEED if identification and not constrained]
                + [name for name in CONSTRAINED_FUNCTIONS if constrained and name not in table]
                + (list(CONFIGURATION_FUNCTIONS) if free_flyer else []))
    return tuple(dict.fromkeys(table + composed))  # (linearize is both the table's and a template's)


def selected(asked, frames: tuple[str, ...], identification: bool, constrained: bool,
             free_flyer: bool) -> frozenset[str] | None:
    """The names of the functions to write (the table's, the templates', and the internal ones
    they need) for `asked` (spec.schema.Name each; None: all, returned as None). A name the
    system does not have is the user's error, located, listing the valid names. Where an
    asked function is computed from others, they are written too: a free-flyer's four
    configuration functions come together (state_derivative takes configuration_rate), and so
    do a constrained system's solving functions."""
    from lagrangegen.errors import SpecError, did_you_mean

    if asked is None:
        return None
    valid = selectable_names(frames, identification, constrained, free_flyer)
    chosen = set()
    for name in asked:
        if name.text not in valid:
            hint = ("" if name.text not in ALL_RESULTS | set(TEMPLATE_FUNCTIONS_NEED) | set(CONSTRAINED_FUNCTIONS)
                    else " (not one of this system's)")
            raise SpecError(name.where, f"functions: unknown generated function {name.text!r}{hint}"
                                        f"{did_you_mean(name.text, valid)}; this system's "
                                        f"functions are: {', '.join(valid)}")
        chosen.add(name.text)
    if constrained and chosen & set(CONSTRAINED_FUNCTIONS):
        chosen |= set(CONSTRAINED_FUNCTIONS) | set(CONSTRAINED_NEED)
    if free_flyer and chosen & ({"forward_dynamics"} | set(CONFIGURATION_FUNCTIONS)):
        chosen |= set(CONFIGURATION_FUNCTIONS)
    for name, needs in TEMPLATE_FUNCTIONS_NEED.items():
        if name in chosen:
            chosen |= set(needs)
    return frozenset(chosen)
