"""Which formulation the equations are derived in, chosen in this one module.

- Text, LaTeX and `check` read the expanded formulation (the trigonometric normal form: what
  people read) where it stays readable, else the recursive one (`derive_for_people`).
- Generated code is made from whichever formulation gives the cheaper code, function by function
  (`emit.code.routines` counts the operations of both after CSE): `derive_for_code` derives the
  recursive formulation always (it expands nothing, so it is cheap at any size) and the expanded
  one beside it where a bound on its size, computed from the recursive D before anything is
  expanded, says the expansion is affordable. No threshold decides which is cheaper: only
  whether trying the expanded one is worth the time.
"""

from __future__ import annotations

from dataclasses import replace

from lagrangegen.algebra import Tape, terms, to_engine
from lagrangegen.derivation.equations import Equations, coriolis_is_expanded, derive, inertia_sums, symmetric
from lagrangegen.emit.functions import selected
from lagrangegen.errors import TooLarge
from lagrangegen.model.system import build_model
from lagrangegen.progress import no_progress
from lagrangegen.spec.schema import Spec
from lagrangegen.trig import canonical, expanded_size

# The expanded formulation is tried for code while the expansion of D is bounded by this many
# terms (trig.expanded_size, before cancellation): beyond it the expansion itself takes seconds
# (a planar 6R arm in relative angles: 122,976 terms). Where it is tried, the cheaper code wins.
EXPAND_FOR_CODE_UP_TO_TERMS = 25_000

# People read the expanded formulation while D has at most this many terms in it (the PUMA 560's:
# 167; a page holds about 60): beyond, the recursive one, its intermediate quantities named
# (emit.named). The Panda's D has 3,421: expanded, its text was 4.3 MB.
SHOW_EXPANDED_UP_TO_TERMS = 400


def derive_for_code(spec: Spec, step=no_progress, functions=None) -> Equations:
    """The recursive equations (their intermediates on a tape), with the expanded ones as their
    `alternative` where expanding is affordable. `functions`: the generated functions asked for
    (spec.schema.Name each, from --functions or the description's `functions:`; None: all),
    checked against the system's (emit.functions.selected); nothing else is derived."""
    return _derived(spec, None, step, both=True, functions=functions)


def derive_for_people(spec: Spec, step=no_progress) -> Equations:
    """The equations that text, LaTeX and `check` read: expanded where that stays readable, else
    recursive (their intermediates on a tape, which the text names)."""
    return _derived(spec, SHOW_EXPANDED_UP_TO_TERMS, step, both=False, for_people=True)


def _derived(spec: Spec, limit: int | None, step, both: bool, functions=None, for_people: bool = False) -> Equations:
    """The expanded equations where they are affordable and D has at most `limit` terms (`both`:
    with the recursive ones, as `alternative`), else the recursive ones. A chain or tree's bound
    on the expansion comes from its recursive D, before anything is expanded."""
    step("building the model for the recursive formulation")
    recursive_model = build_model(spec, expanded=False)
    model = recursive_model
    # people read D, C, G, F and B: no generated function's own quantities (the regressor, ...)
    wanted = frozenset() if for_people else selected(functions, tuple(f.name for f in model.frames),
                                                     model.free_flyer is None, bool(model.constraints),
                                                     model.free_flyer is not None)
    recursive = None
    if recursive_model.joints is not None or both:
        recursive = derive(recursive_model, step, tape=Tape(), functions=wanted)
    if recursive_model.free_flyer is not None:  # its rates are not the coordinates' q': the recursions only
        return recursive
    bound = inertia_bound(recursive_model) if recursive_model.joints is None else expanded_bound(recursive)
    if bound <= EXPAND_FOR_CODE_UP_TO_TERMS:
        expanded = _expanded(spec, limit, step, wanted, doubles=not for_people)
        if expanded is not None:
            return replace(recursive, alternative=expanded) if both else expanded
    return recursive if recursive is not None else derive(recursive_model, step, tape=Tape(), functions=wanted)


def _expanded(spec: Spec, limit: int | None, step, functions=None, doubles: bool = False) -> Equations | None:
    """The expanded equations where D's expansion is affordable, D has at most `limit` terms and
    C expands too (left as sums of dD/dq, it is never cheaper nor more readable than the
    recursions); else None. `doubles`: for code (sin and cos of numbers as their doubles)."""
    try:
        step("building the model")
        model = build_model(spec, doubles=doubles)
        sums = inertia_sums(model, [to_engine(s) for s in model.velocities])
        if expanded_terms(sums) > EXPAND_FOR_CODE_UP_TO_TERMS:
            return None
        step("deriving the inertia matrix D")
        D = symmetric(sums, len(model.velocities), canonical)
        n = D.shape[0]
        if not coriolis_is_expanded(D) or limit is not None and sum(
                len(terms(D[i, j])) for i in range(n) for j in range(i, n)) > limit:
            return None
        return derive(model, step, D, functions=functions)
    except TooLarge:
        return None  # too large to expand: the recursive formulation expands nothing


def inertia_bound(model) -> int:
    """A bound on the terms of the bodies' D expanded (trig.expanded_size), from the model's
    D as sums of the bodies' terms: the recursive model's, before any expanded model is built
    (its sin and cos of sums are nested products, which expand to as many terms as the
    expanded model's)."""
    return expanded_terms(inertia_sums(model, [to_engine(s) for s in model.velocities]))


def expanded_terms(sums: dict) -> int:
    """A bound on the terms of D's entries (sums of the bodies' terms) expanded."""
    sizes: dict = {}  # (shared by the entries: they share the bodies' subexpressions)
    return sum(expanded_size(entry, sizes) for entry in sums.values())


def expanded_bound(equations: Equations) -> int:
    """A bound on the terms of D expanded (trig.expanded_size), from D as its recursions wrote
    it: each intermediate is sized once."""
    sizes: dict = {}
    for symbol, value in equations.engine.intermediates:
        sizes[symbol] = expanded_size(value, sizes)
    D = equations.engine.D
    n = D.shape[0]
    return sum(expanded_size(D[i, j], sizes) for i in range(n) for j in range(i, n))
