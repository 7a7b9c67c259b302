"""Facts every generated file states at its top: what system, which tool, which description."""

from __future__ import annotations

import textwrap
from pathlib import Path

from lagrangegen import __version__
from lagrangegen.algebra import ENGINE_NAME, ENGINE_VERSION
from lagrangegen.derivation import Equations
from lagrangegen.derivation.regressor import BASE_TOLERANCE
from lagrangegen.model.constraints import TIME


def header_facts(equations: Equations) -> dict:
    model = equations.model
    return {
        "name": model.name,
        "description": model.description,
        "version": __version__,
        "engine": f"{ENGINE_NAME} {ENGINE_VERSION}",  # the algebra engine: its term order shapes the output
        # The file name only: a generated file must not depend on where it was generated.
        "source": Path(model.source).name,
        "digest": model.digest,
        "coordinates": [q.name for q in model.coordinates],
        "velocities": [v.name for v in model.velocities],
        "inputs": [u.symbol.name for u in model.inputs],
        "n": len(model.velocities),  # NV: the size of v (q' where there is no free-flyer), D, C, ...
        "nq": len(model.coordinates),  # NQ: the size of q
        "free_flyer": free_flyer_facts(equations),
        "velocities_comment": ("v: the free-flyer's rates, then the joints' q' (NV = NQ - 1)" if model.free_flyer
                               else "v = q'"),
        # the equations' left side in plain text (a free-flyer's are in v, which is not q')
        "left_side_text": ("D(q) v' + C(q, v) v + G(q) + F(q, v)" if model.free_flyer
                           else "D(q) q'' + C(q, q') q' + G(q) + F(q, q')"),
    }


# What every generated file of a system with a free-flyer says of its conventions (contract
# section 7), the same words in each language's comments.
FREE_FLYER_CONVENTIONS = """The floating base {body} is Pinocchio's free-flyer (JointModelFreeFlyer): q starts with the
position x, y, z of its frame's origin in the world and the unit quaternion qx, qy, qz, qw of its
rotation (w last), then the joints: NQ = NV + 1. v starts with the base's linear velocity, then
its angular velocity, both in the base's own axes (Pinocchio's LOCAL), then the joint rates; D,
C, F, B and everything else that takes rates take v. Every function accepts an unnormalised
quaternion and means the rotation it points to (normalize() returns it unit; Pinocchio itself
expects it unit). Frame Jacobians are LOCAL_WORLD_ALIGNED (world axes at the frame's origin).
integrate(q, v, dt) is Pinocchio's integrate(q, v dt) (the exponential map of SE(3)),
difference(q0, q1) its difference (log of q0^-1 q1); v' is the rate of v, not q''."""


def free_flyer_facts(equations: Equations) -> dict | None:
    free = equations.model.free_flyer
    if free is None:
        return None
    text = FREE_FLYER_CONVENTIONS.format(body=repr(free.body))
    velocities = ", ".join(v.name for v in equations.model.velocities)
    n = len(equations.model.velocities)
    c_text = f"    v = ({velocities}), NV = {n}\n\n{text}"
    return {"body": free.body, "text": text, "c_doc": "\n".join((" * " + line).rstrip() for line in c_text.splitlines()),
            "python_velocities": f"    v = ({velocities})",
            "python_usage": PYTHON_USAGE.format(nq=len(equations.model.coordinates), n=n)}


PYTHON_USAGE = """\
    q = model.integrate(q, v, dt)                   # the exponential map: q moved at v for dt
    M = model.centroidal_map(q)                     # A_G: M @ v is the centroidal momentum

Every function takes a batch: q of shape (..., {nq}), the rates v (the arguments named qd and qdd
as for every system) of shape (..., {n}), give one result per state."""


def identification_facts(equations: Equations) -> dict | None:
    """What the generated files say of the regressor's parameters (None: no regressor)."""
    found, base = equations.engine.regressor, equations.base_parameters
    if found is None:
        return None
    return {"names": found.names, "kept": base.kept, "base_names": base.names, "states": base.states,
            "tolerance": BASE_TOLERANCE, "combination": [[repr(float(k)) for k in row] for row in base.combination]}


def constraint_facts(equations: Equations) -> dict | None:
    """What the templates' constrained functions need (None: no constraints): the multipliers,
    which rows are holonomic (the others velocity rows), the coordinates `assemble` keeps."""
    model = equations.model
    if not model.constraints:
        return None
    holonomic = [k for k, r in enumerate(model.constraints) if r.holonomic]
    return {"multipliers": [r.multiplier.name for r in model.constraints], "holonomic": holonomic,
            "independent": list(model.independent), "c": len(model.constraints),
            "timed": any(r.residual is not None and r.residual.has(TIME) or r.rest.has(TIME) or
                         any(a.has(TIME) for a in r.row) for r in model.constraints)}


def written_facts(equations: Equations, made) -> dict:
    """Which functions a generated file has (--functions, contract section 7): the routines made
    (emit.code.routines) and those the templates write from them. Without a selection, all."""
    from lagrangegen.emit.code import composes_linearize
    from lagrangegen.emit.functions import CONFIGURATION_FUNCTIONS, CONSTRAINED_FUNCTIONS

    model = equations.model
    written = {r.name for r in made if not r.function.internal}
    solving = bool(model.constraints) and equations.wants(*CONSTRAINED_FUNCTIONS)
    configuration = model.free_flyer is not None and equations.wants(*CONFIGURATION_FUNCTIONS)
    linearize = composes_linearize(equations, made)
    written |= (set(CONSTRAINED_FUNCTIONS) if solving else set()) | (set(CONFIGURATION_FUNCTIONS) if configuration
                                                                      else set()) | ({"linearize"} if linearize else set())
    order = None if equations.functions is None else sorted(written, key=_table_order(equations))
    return {"written": written, "solving": solving, "configuration": configuration,
            "state_derivative": "forward_dynamics" in written,
            # the header's list of what was asked, in lines, where something was left out, and the
            # option that regenerates the file
            "selection": None if order is None else textwrap.wrap(", ".join(order), 88),
            "functions_option": "" if order is None else " --functions " + ",".join(order)}


def _table_order(equations: Equations):
    from lagrangegen.emit.code import has_identification
    from lagrangegen.emit.functions import selectable_names

    model = equations.model
    order = selectable_names(tuple(f.name for f in model.frames), has_identification(equations),
                             bool(model.constraints), model.free_flyer is not None)
    return lambda name: order.index(name) if name in order else len(order)
