"""Which formulation the equations are derived in, chosen in this one module.

- Text, LaTeX and `check` read the expanded formulation (the trigonometric normal form: what
  people read; `derive.equations.derive` of `build_model(spec)`).
- Generated code is made from whichever formulation gives the cheaper code, function by function
  (`emit.code.routines` counts the operations of both after CSE): `derive_for_code` derives the
  recursive formulation always (it expands nothing, so it is cheap at any size) and the expanded
  one beside it where a bound on its size, computed from the recursive D before anything is
  expanded, says the expansion is affordable. No threshold decides which is cheaper: only
  whether trying the expanded one is worth the time.
"""

from __future__ import annotations

from lagrangegen.algebra import Tape, to_engine
from lagrangegen.derive.equations import Equations, coriolis_is_expanded, derive, inertia_sums, symmetric
from lagrangegen.errors import TooLarge
from lagrangegen.model.system import build_model
from lagrangegen.spec.schema import Spec
from lagrangegen.trig import canonical, expanded_size

# The expanded formulation is tried for code while the expansion of D is bounded by this many
# terms (trig.expanded_size, before cancellation): beyond it the expansion itself takes seconds
# (a planar 6R arm in absolute angles: 122,976 terms). Where it is tried, the cheaper code wins.
EXPAND_FOR_CODE_UP_TO_TERMS = 25_000


def derive_for_code(spec: Spec, step=lambda description: None) -> Equations:
    """The recursive equations (their intermediates on a tape), with the expanded ones as their
    `alternative` where expanding is affordable."""
    step("building the model for the recursive formulation")
    recursive = derive(build_model(spec, expanded=False), step, tape=Tape())
    if recursive.model.joints is not None and expanded_bound(recursive) > EXPAND_FOR_CODE_UP_TO_TERMS:
        return recursive
    try:
        step("building the model")
        model = build_model(spec)
        sums = inertia_sums(model, [to_engine(s) for s in model.velocities])
        if sum(expanded_size(entry) for entry in sums.values()) > EXPAND_FOR_CODE_UP_TO_TERMS:
            return recursive
        step("deriving the inertia matrix D")
        D = symmetric(sums, len(model.velocities), canonical)
        if not coriolis_is_expanded(D):
            return recursive  # C would be left as sums of dD/dq: never cheaper than the recursions
        expanded = derive(model, step, D)
    except TooLarge:
        return recursive  # too large to expand: the recursive formulation expands nothing
    return Equations(recursive.model, recursive.engine, alternative=expanded)


def expanded_bound(equations: Equations) -> int:
    """A bound on the terms of D expanded (trig.expanded_size), from D as its recursions wrote
    it: each intermediate is sized once."""
    sizes: dict = {}
    for symbol, value in equations.engine.intermediates:
        sizes[symbol] = expanded_size(value, sizes)
    D = equations.engine.D
    n = D.shape[0]
    return sum(expanded_size(D[i, j], sizes) for i in range(n) for j in range(i, n))
