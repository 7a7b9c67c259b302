"""Facts every generated file states at its top: what system, which tool, which description."""

from __future__ import annotations

from pathlib import Path

from lagrangegen import __version__
from lagrangegen.algebra import ENGINE_NAME, ENGINE_VERSION
from lagrangegen.derive import Equations
from lagrangegen.derive.regressor import BASE_TOLERANCE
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
        "inputs": [u.symbol.name for u in model.inputs],
    }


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
