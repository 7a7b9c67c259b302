"""The entries of D, C, G, F, B in readable form, shared by the formats meant for people: in
the expanded formulation the entries themselves, in the recursive one the named quantities they
are written in first (emit.named); numbers from decimals as decimals (readable.decimals)."""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import sympy as sp

from lagrangegen.derivation import Equations
from lagrangegen.derivation.spatial import MEANINGS
from lagrangegen.emit.named import Quantity, named
from lagrangegen.emit.readable import DIGITS, decimals, readable
from lagrangegen.derivation.reduced import ReducedEquations, reduced_equations
from lagrangegen.model.constraints import constraint_matrices
from lagrangegen.operations import count_ops
from lagrangegen.progress import no_progress


@dataclass(frozen=True)
class Entry:
    row: int  # from 1
    column: int | None  # from 1; None for vectors
    value: sp.Expr


@dataclass(frozen=True)
class Block:
    symbol: str  # "D", "C", "G", "F", "B"
    title: str
    entries: tuple[Entry, ...]  # the nonzero ones (for D, the upper triangle)
    shape: tuple[int, int]


@dataclass(frozen=True)
class Presentation:
    quantities: tuple[Quantity, ...]  # what the entries are written in (none in the expanded formulation)
    meanings: tuple[tuple[str, str], ...]  # (kind of quantity, what it is)
    blocks: tuple[Block, ...]
    # (name, (x, y, z)): the named frames' origins in world axes, in the expanded formulation
    frames: tuple[tuple[str, tuple[sp.Expr, ...]], ...] = ()
    reduced: ReducedEquations | None = None  # a constrained system's, where they are shown (its blocks follow)

    @property
    def per_link(self) -> bool:
        """Whether some quantity is a link's, in its own axes (else all are shared terms: explicit bodies)."""
        return any(kind in MEANINGS for kind, _ in self.meanings)


# The reduced equations of constrained systems are shown up to this size (their entries are
# brought to lowest terms one by one: seconds for the four-bar)
REDUCED_UP_TO = 4


def _reduced(equations: Equations):
    model = equations.model
    if not model.constraints or equations.formulation != "expanded" or len(model.coordinates) > REDUCED_UP_TO:
        return None, {}
    reduced = reduced_equations(equations)
    if reduced is None:
        return None, {}
    shown = {"S": reduced.S, "s": reduced.s, "w": reduced.w, "Dr": reduced.D, "kr": reduced.k, "Gr": reduced.G,
             "Fr": reduced.F, "Br": reduced.B}
    return reduced, {k: M for k, M in shown.items() if k not in ("s", "Fr") or any(e != 0 for e in M)}


# A free-flyer's equations come from the recursions alone (they are in v, not q'): where their
# intermediate quantities are few and the entries written out in them stay short, the entries are
# shown written out (as a textbook prints a satellite's), not in the recursion's quantities.
WRITTEN_OUT_QUANTITIES = 200
WRITTEN_OUT_OPERATIONS = 400  # of the longest entry


def _written_out(equations: Equations) -> dict | None:
    """D, C, G, F, B with the intermediates written out, if they are short (see above); else None."""
    if equations.model.free_flyer is None or len(equations.engine.intermediates) > WRITTEN_OUT_QUANTITIES:
        return None
    matrices = {"D": equations.D, "C": equations.C, "G": equations.G, "F": equations.F, "B": equations.B}
    longest = max((count_ops(e) for M in matrices.values() for e in M), default=0)
    return matrices if longest <= WRITTEN_OUT_OPERATIONS else None


# The presentations made, by (equations, digits): text and LaTeX of one system (a document and its
# fragment, say) bring its entries to a readable form once (the PUMA's: 5-6 s). Equations
# are immutable; an entry goes with its equations (weakref.finalize).
_PRESENTED: dict[tuple[int, int], Presentation] = {}


def presented(equations: Equations, digits: int = DIGITS, step=no_progress) -> Presentation:
    key = (id(equations), digits)
    if key not in _PRESENTED:
        _PRESENTED[key] = _presentation(equations, digits, step)
        weakref.finalize(equations, _PRESENTED.pop, key, None)
    return _PRESENTED[key]


def _presentation(equations: Equations, digits: int, step) -> Presentation:
    model = equations.model
    written_out = _written_out(equations) if equations.formulation != "expanded" else None
    if written_out is not None:
        named_quantities, meanings, matrices = (), (), written_out
    elif equations.formulation == "expanded":
        named_quantities, meanings = (), ()
        matrices = {"D": equations.D, "C": equations.C, "G": equations.G, "F": equations.F, "B": equations.B}
    else:
        step("naming the intermediate quantities")
        shown = named(equations)
        named_quantities, meanings, matrices = shown.quantities, shown.meanings, shown.matrices
    shown_constraints = constraint_matrices(model)
    matrices = {**matrices, **{k: shown_constraints[k] for k in ("phi", "A", "bias") if k in shown_constraints}}
    step("the reduced equations")
    reduced, reduced_blocks = _reduced(equations)
    matrices.update(reduced_blocks)
    upper = {"D", "Dr"}  # of D, symmetric, the upper triangle
    places = {symbol: [(i, j) for i in range(M.shape[0]) for j in range(M.shape[1])
                       if M[i, j] != 0 and (symbol not in upper or j >= i)] for symbol, M in matrices.items()}
    total = len(named_quantities) + sum(map(len, places.values()))
    done = [0]

    def tidy(value, masses=(), velocities=(), regroup=True):
        step("bringing the entries to a readable form", done[0], total)
        done[0] += 1
        value = decimals(value, digits)
        return readable(value, masses, velocities) if regroup else value

    # a quantity as its recursion step made it (R^T times the parent's, ...): regrouping thousands
    # of them would take long (a 12-joint chain's 1,133: 25 s) and show the recursion less
    quantities = tuple(Quantity(q.symbol, q.kind, q.link, q.component, tidy(q.value, regroup=False))
                       for q in named_quantities)
    titles = {"D": "Inertia matrix D(q), symmetric", "C": "Coriolis and centrifugal matrix C(q, q')",
              "G": "Gravity and spring forces G(q) = dV/dq", "F": "Dissipative forces F(q, q') = dR/dq'",
              "B": "Input matrix B(q)", "phi": "Holonomic constraints phi(q, t) = 0",
              "A": "Constraint Jacobian A(q, t), a row per multiplier", "bias": "Constraint bias A' q' + time terms "
              "(A q'' + bias = 0)", **REDUCED_TITLES}
    if model.free_flyer is not None:  # (the equations are in v, which is not q')
        titles.update({"C": "Coriolis and centrifugal matrix C(q, v)", "F": "Dissipative forces F(q, v) = dR/dv",
                       "G": "Gravity and spring forces G(q), each V's derivative along its velocity's motion"})
    blocks = []
    for symbol, M in matrices.items():
        vector = symbol in VECTORS
        # (the reduced equations' entries come in lowest terms: regrouping them would take long)
        entries = tuple(Entry(i + 1, None if vector else j + 1, tidy(M[i, j], model.masses, model.velocities,
                                                                    symbol not in reduced_blocks))
                        for i, j in places[symbol])
        blocks.append(Block(symbol, titles[symbol], entries, M.shape))
    frames = ()
    if equations.formulation == "expanded":  # (large systems' frame positions are read in the code)
        frames = tuple((frame.name, tuple(tidy(model.symbols.to_sympy(e)) for e in frame.position))
                       for frame in model.frames)
    return Presentation(quantities, meanings, tuple(blocks), frames, reduced)


VECTORS = ("G", "F", "phi", "bias", "s", "w", "kr", "Gr", "Fr")
REDUCED_TITLES = {
    "S": "Rates from the independent ones, q' = S(q) nu + s", "s": "The rates' offset s (terms without rates, time)",
    "w": "The dependent accelerations at nu' = 0, w = -A_d^-1 bias (q_d' from S)",
    "Dr": "Reduced inertia matrix Dr = S^T D S, symmetric", "kr": "Reduced velocity terms kr = S^T (D w + C q')",
    "Gr": "Reduced gravity and spring forces Gr = S^T G", "Fr": "Reduced dissipative forces Fr = S^T F",
    "Br": "Reduced input matrix Br = S^T B"}


def reduced_facts(reduced, name, rate) -> dict | None:
    """What the templates say of the reduced equations, the names written by `name` and `rate`."""
    if reduced is None:
        return None
    return {"independent": ", ".join(map(name, reduced.independent)),
            "dependent": ", ".join(map(name, reduced.dependent)), "rates": ", ".join(map(rate, reduced.independent)),
            "chosen": reduced.chosen,
            "friction": any(e != 0 for e in reduced.F)}


def short_names(model) -> dict[str, str]:
    """`--short-names`: q1..qn for the coordinates (their rates q1', q1''), u1..um for the inputs,
    as text; a URDF's joint names (shoulder_lift_joint) make long lines. Where the description
    declares such a name for something else, the letter is doubled (qq1) until none is taken."""
    declared = {p.symbol.name for p in model.parameters}
    base = lambda letter: next(letter * k for k in range(1, 10)
                               if not any(n.startswith(letter * k) and n[k:].isdigit() for n in declared))
    q, u = base("q"), base("u")
    out = {}
    for k, coordinate in enumerate(model.coordinates, start=1):
        out.update({coordinate.name: f"{q}{k}", coordinate.name + "'": f"{q}{k}'", coordinate.name + "''": f"{q}{k}''"})
    out.update({i.symbol.name: f"{u}{k}" for k, i in enumerate(model.inputs, start=1)})
    return out
