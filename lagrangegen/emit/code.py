"""What the code backends share: routines (one generated function each) prepared for printing.

The steps are separate, as in PyDy: the equations are *prepared* into routines (which outputs
each function computes), *names* are allocated for everything the code declares, then one
*CSE* pass runs over all outputs of a routine, with sin and cos of each angle computed once;
the backends only *print* and render templates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from lagrangegen import reserved
from lagrangegen.algebra import (E, Tape, TapeIndex, cse, derivatives, intermediate_uses, needed_intermediates, powers,
                               replaced, to_engine)
from lagrangegen.emit.functions import ALL_RESULTS, FUNCTIONS, GeneratedFunction, functions_of
from lagrangegen.derivation import Equations
from lagrangegen.errors import Undefined
from lagrangegen.derivation.spatial import columns, tree_parents as spatial_parents
from lagrangegen.emit.printers import double_of, operation_counts
from lagrangegen.model.constraints import TIME, constraint_outputs
from lagrangegen.model.namespace import rate_symbol

# Names the code uses that the templates do not spell out (outputs, arguments, helpers): with
# the templates' own identifiers, Python's builtins and C's macros and functions (see
# lagrangegen.reserved) no local may take them; a declared name equal to one is renamed in the
# code (m -> m_ stays readable and cannot collide, see CodeNames).
CODE_NAMES = frozenset("""
q qd u qdd p params D C G DCG F B rhs tau out shape np math fn i j k n L x y s d links gravity
""".split()) | {f.name for f in FUNCTIONS} | ALL_RESULTS  # (the table's own)


class _Step:
    """What assignments and outputs share: their cost and the names they read, each found once
    (a temporary of a shared CSE is a step of every function that needs it)."""

    @cached_property
    def counts(self) -> tuple[int, int]:
        return operation_counts(self.value)

    @cached_property
    def names_read(self) -> frozenset[str]:
        return frozenset(s.name for s in self.value.free_symbols)

    def printed(self, printer) -> str:
        """The value as `printer` prints it (the functions it calls added to printer.used),
        printed once for each kind of printer."""
        kind = type(printer)
        if kind not in self._printed:
            fresh = kind()
            self._printed[kind] = fresh.doprint(self.value), frozenset(fresh.used)
        text, used = self._printed[kind]
        printer.used |= used
        return text

    @cached_property
    def _printed(self) -> dict:
        return {}


@dataclass(frozen=True)
class Assignment(_Step):
    name: str
    value: object  # an engine expression of code symbols


@dataclass(frozen=True)
class Output(_Step):
    key: str  # which output: "D", "C", "rhs", ...
    index: int  # flat, row-major
    value: object  # an engine expression of code symbols


@dataclass(frozen=True)
class Routine:
    """One generated function: its arguments, the locals it reads from them, and its steps in
    order of computation: temporaries, and the nonzero entries of its outputs, each right after
    the temporaries it needs. All expressions are in the algebra engine, with symbols named as in
    the code."""

    function: GeneratedFunction  # what it is (emit/functions.py)
    name: str
    arguments: tuple[str, ...]  # from q, qd, u, qdd (the parameters are always passed)
    inputs: tuple[tuple[str, str, int], ...]  # (local name, argument, index) for the used entries
    parameters: tuple[str, ...]  # code names of the parameters used
    steps: tuple[Assignment | Output, ...]
    shapes: dict[str, tuple[int, ...]]  # per output, in order: (n,) for vectors, (rows, columns) for matrices
    formulation: str  # of the equations it was made from: "expanded" or "recursive"

    def operation_counts(self) -> tuple[int, int]:
        """(arithmetic operations, function calls) of the code, after CSE (counted once: the
        choices of formulation, of loops and of linearize's solve each ask)."""
        return self._counts

    @cached_property
    def _counts(self) -> tuple[int, int]:
        return sum(s.counts[0] for s in self.steps), sum(s.counts[1] for s in self.steps)


class CodeNames:
    """The code name of every symbol, unique and clear of every name the generated code uses
    itself; and the C struct field of every parameter: its declared name, unless the header
    defines a macro of that name (then renamed), with `shielded` listing the fields that some
    compiler or system header defines as a macro (the header guards them, see header.h.j2)."""

    def __init__(self, equations: Equations):
        model = equations.model
        header = reserved.header_macros(model.name)
        self.taken = set(CODE_NAMES | reserved.template_identifiers() | reserved.PYTHON_BUILTINS
                         | reserved.c_macros() | set(reserved.C_FUNCTIONS_CALLED) | set(header)
                         | reserved.MATLAB_RESERVED
                         | {f"{model.name}_{n}" for n in reserved.ROUTINE_NAMES + reserved.C_FILE_SCOPE}
                         | {name for f in functions_of(tuple(fr.name for fr in model.frames))
                            for name in (f.name, f"{model.name}_{f.name}")})
        self.of: dict[sp.Symbol, str] = {}
        fields_taken = set(header)
        self.field_of: dict[sp.Symbol, str] = {}
        for parameter in model.parameters:
            field = parameter.symbol.name
            while field in fields_taken:
                field += "_"
            fields_taken.add(field)
            self.field_of[parameter.symbol] = field
        self.shielded = sorted(f for f in self.field_of.values() if f in reserved.c_object_macros())
        declared = list(model.coordinates) + [p.symbol for p in model.parameters] + [u.symbol for u in model.inputs]
        for symbol in declared:
            self.of[symbol] = self.fresh(symbol.name)
        for q, v in zip(model.rate_coordinates(), model.velocities):  # (a free-flyer's rates: their own names)
            self.of[v] = self.fresh(q.name + "_dot" if q is not None else v.name)
        self.accelerations = tuple(rate_symbol(v) for v in model.velocities)
        for q, v, a in zip(model.rate_coordinates(), model.velocities, self.accelerations):
            self.of[a] = self.fresh(q.name + "_ddot" if q is not None else v.name + "_dot")
        self.of[TIME] = self.fresh("time")  # the argument t's value (constraints that move)
        self.engine_of = {to_engine(s): name for s, name in self.of.items()}  # the same, by engine symbol
        self.code_names = {name for s, name in self.of.items() if s in model.coordinates}
        self.temporary_prefix = self.fresh_prefix("t")
        self._trig: dict[object, str] = {}

    def trig(self, call) -> str:
        """The local holding sin(x) or cos(x), an engine call in code names: sin_q1 for a
        coordinate q1, else sin1, sin2, ..."""
        if call not in self._trig:
            function, argument = type(call).__name__, call.args[0]
            if argument.is_Symbol and argument.name in self.code_names:
                self._trig[call] = self.fresh(f"{function}_{argument.name}")
            else:
                number = sum(1 for c in self._trig if type(c).__name__ == function) + 1
                self._trig[call] = self.fresh(f"{function}{number}")
        return self._trig[call]

    def fresh(self, base: str) -> str:
        name = base
        while name in self.taken or reserved.eigen_macro(name):
            name += "_"
        self.taken.add(name)
        return name

    def fresh_prefix(self, base: str) -> str:
        """A prefix P such that no taken name is P followed by digits."""
        prefix = base
        while any(n.startswith(prefix) and n[len(prefix):].isdigit() for n in self.taken):
            prefix += "t"
        return prefix


def common_subexpressions(expressions, names: CodeNames, prefix: str, intermediates=()):
    """One CSE pass over all the (engine) expressions (`algebra.cse`) and the intermediates they
    are written in (`algebra.Tape` entries, each (symbol, value)): ([(temporary, value)], reduced),
    the intermediates among the temporaries, named prefix0, prefix1, ..., sin(x) and cos(x)
    computed by temporaries named as `CodeNames.trig` says, and every symbol renamed to its code
    name.

    The CSE runs on the expressions as derived: nested products share subtrees, which the CSE
    sees at once while any walk of them as trees (atoms, substitutions) would visit each shared
    subtree again. Renaming and the search for sin and cos happen on its small results."""
    count = len(intermediates)
    pairs, reduced = cse([value for _, value in intermediates] + list(expressions),
                         numbers=[symbol for symbol, _ in intermediates])
    shown = {s: E.Symbol(n) for s, n in names.engine_of.items()}
    shown.update({symbol: E.Symbol(f"{prefix}{k}") for k, (symbol, _) in enumerate(intermediates)})
    in_code = lambda e: replaced(e, shown)
    for temporary, value in pairs:
        function = type(value).__name__
        if function in ("sin", "cos"):
            shown[temporary] = E.Symbol(names.trig(getattr(E, function)(in_code(value.args[0]))))
        else:
            shown[temporary] = E.Symbol(f"{prefix}{count}")
            count += 1
    for (symbol, _), value in zip(intermediates, reduced):
        if value.is_Number or value.is_Symbol:  # the CSE found its whole value elsewhere: an alias
            shown[symbol] = in_code(value)
        else:
            pairs.append((symbol, value))
    return [(shown[t], in_code(v)) for t, v in pairs], [in_code(e) for e in reduced[len(intermediates):]]


MAX_TERMS = 32  # a longer sum is computed in parts: compilers (Python's too) nest a sum's terms


def _split_long_sums(replacements, reduced, prefix: str):
    """Sums of more than MAX_TERMS terms, wherever they stand (2*(a + b + ...) too), become sums
    of partial-sum temporaries, numbered after the highest temporary (aliases left gaps)."""
    numbers = [int(str(t)[len(prefix):]) for t, _ in replacements if str(t)[len(prefix):].isdigit()]
    count = max(numbers, default=-1) + 1
    out = []
    done: dict = {}

    def shorten(expr):
        nonlocal count
        if not expr.args or not _has_long_sum(expr):
            return expr
        if expr in done:
            return done[expr]
        args = [shorten(a) for a in expr.args]
        while expr.is_Add and len(args) > MAX_TERMS:
            parts = []
            for start in range(0, len(args), MAX_TERMS):
                symbol = E.Symbol(f"{prefix}{count}")
                count += 1
                out.append((symbol, E.Add(*args[start:start + MAX_TERMS])))
                parts.append(symbol)
            args = parts
        done[expr] = result = expr.func(*args)
        return result

    for symbol, value in replacements:
        value = shorten(value)
        out.append((symbol, value))
    reduced = [shorten(e) for e in reduced]
    return out, reduced


def _has_long_sum(expr) -> bool:
    pending = [expr]
    while pending:
        e = pending.pop()
        if e.is_Add and len(e.args) > MAX_TERMS:
            return True
        pending.extend(a for a in e.args if a.args)
    return False


def routines(equations: Equations, names: CodeNames, factorization_counts: bool = True,
             looped: frozenset = frozenset()) -> tuple[Routine, ...]:
    """The functions of the contract, each with its outputs; each made from whichever
    formulation (the equations, or their `alternative`) gives it fewer operations, and forward
    dynamics by the articulated-body algorithm where that takes fewer than D, the right side and
    D's factorization (`factorization_counts`: the factorization is the generated code's; False
    where a library solves, numpy's). The functions in `looped` (emit/compact.py) get a routine
    without steps: the loops compute them."""
    identification = has_identification(equations)
    candidates = [_plan(equations, names, identification)]
    if equations.alternative is not None:
        candidates.append(_plan(equations.alternative, names, identification))
    derived = candidates[0][2]  # the derivatives' intermediates (of the recursive formulation)
    made: dict = {}  # (formulation, function name) -> its routine
    shared: dict = {}  # formulation -> (its intermediates, its functions cut from one CSE, that CSE)

    def prepared(formulation, plan) -> tuple:
        if id(formulation) not in shared:
            tape = _tape(formulation, derived if formulation is equations else ())
            shared[id(formulation)] = (tape, *_shared_cse(formulation, plan, names, tape, looped))
        return shared[id(formulation)]

    def made_from(k: int, formulation, plan):
        function, outputs = plan[k]
        if (id(formulation), function.name) not in made:
            tape, large, whole = prepared(formulation, plan)
            made[id(formulation), function.name] = (_cut(function, outputs, whole, formulation, names)
                                                    if function.name in large
                                                    else _routine(function, outputs, formulation, names, tape))
        return made[id(formulation), function.name]

    chosen = []
    for k, (function, _) in enumerate(candidates[0][1]):
        if function.composed:
            continue  # written in the templates, from the others
        options = []  # (operations, not expanded, routine)
        if not equations.wants(function.name):
            continue  # not asked for (--functions)
        if function.name in looped:
            chosen.append(Routine(function, function.name, function.arguments, (), (), (), {}, "loops"))
            continue
        for formulation, plan, _ in candidates:
            if plan[k][1] is None:
                continue  # not derived in this formulation (the regressor: in the recursive one)
            if options and unshared_operations(plan[k][1]) * CSE_KEEPS_AT_LEAST > min(o[0] for o in options):
                continue  # cannot be cheaper: not worth its CSE
            routine = made_from(k, formulation, plan)
            solving = factorization_operations(coordinate_parents(equations)) if function.solves else 0
            options.append((sum(routine.operation_counts()) + solving * factorization_counts,
                            routine.formulation != "expanded", routine))
        if function.solves and equations.engine.articulated is not None:
            qdd, pivots = equations.engine.articulated
            tape = prepared(equations, candidates[0][1])[0]
            try:
                routine = _routine(function, {"qdd": qdd, "pivots": pivots}, equations, names, tape)
                options.append((sum(routine.operation_counts()), True, routine))
            except Undefined:  # a pivot is the number 0 (a joint moving no mass: D is singular, Romeo's
                pass  # massless fingers): the factorization's code says so at run time
        # at equal cost the expanded form, which reads like the equations
        if options:
            chosen.append(min(options, key=lambda option: option[:2])[2])
    return tuple(chosen)


def articulated(routine: Routine) -> bool:
    """Whether a solving function's routine computes its accelerations by the articulated-body
    algorithm (derivation.articulated: q'' and the pivots) rather than D and the right side."""
    return "pivots" in routine.shapes


def has_identification(equations: Equations) -> bool:
    """Whether the system's generated functions include the regressor's and the derivatives'
    (the recursive formulation's; not built for a free-flyer)."""
    return not equations.model.expanded and equations.model.free_flyer is None


def composes_linearize(equations: Equations, made) -> bool:
    """Whether the templates write `linearize` (from the derivatives of inverse dynamics, so in
    the recursive formulation): not with constraints, whose linearization is in the independent
    coordinates (the `linearize` command)."""
    return (not equations.model.constraints and equations.wants("linearize")
            and any(r.name == "inverse_dynamics_derivatives" for r in made))


def _plan(equations: Equations, names: CodeNames, identification: bool):
    """(equations, [(generated function, {output: engine matrix} or None)] one for each generated
    function (emit/functions.py) in its order, None where these equations do not give it; the
    intermediates of the derivatives). `identification`: with the regressor's and the
    derivatives' functions."""
    model = equations.model
    D, C, G, F, B = (equations.engine.D, equations.engine.C, equations.engine.G, equations.engine.F,
                     equations.engine.B)
    n, m = D.shape[0], B.shape[1]
    qdd = E.Matrix([to_engine(a) for a in names.accelerations])
    upper = E.zeros(n, n)  # forward dynamics factors D in place: its upper triangle is enough
    for i in range(n):
        for j in range(i, n):
            upper[i, j] = D[i, j]
    forces = B * E.Matrix([to_engine(i.symbol) for i in model.inputs]) if m else E.zeros(n, 1)
    bias = equations.engine.bias_forces  # C q' + G
    rhs = forces - bias - F
    # by Newton-Euler where the recursions gave it, else from the matrices (the cheaper is taken
    # per function anyway, between this formulation and the other)
    tau = equations.engine.inverse_dynamics if equations.engine.inverse_dynamics is not None else D * qdd + bias + F
    qd = E.Matrix([to_engine(v) for v in model.velocities])
    kinetic = equations.engine.kinetic if equations.engine.kinetic is not None else (qd.T * D * qd)[0, 0] / 2
    outputs = {
        "D": {"D": D},
        "C": {"C": C},
        "G": {"G": G},
        "DCG": {"D": equations.engine.D_with_C, "C": C, "G": G},  # one CSE: shared kinematics
        "F": {"F": F},
        "B": {"B": B},
        "forward_dynamics": {"D": upper, "rhs": rhs},
        "unconstrained_forward_dynamics": {"D": upper, "rhs": rhs},  # its name where there are constraints
        "inverse_dynamics": {"tau": tau},
        "energy": {"T": E.Matrix([kinetic]), "V": E.Matrix([to_engine(model.potential) + model.weights])},
    }
    for frame in equations.engine.frames:
        outputs[f"frame_{frame.name}"] = {"pos": frame.position, "R": frame.rotation}
        outputs[f"jacobian_{frame.name}"] = {"J": frame.jacobian}
        outputs[f"jacobian_dot_qd_{frame.name}"] = {"a": frame.jacobian_dot_qd}
    found = equations.engine.regressor
    if found is not None:
        base = equations.base_parameters
        Y = found.Y
        outputs["regressor"] = {"Y": Y}
        outputs["parameter_vector"] = {"pi": E.Matrix(list(found.values))}
        outputs["base_regressor"] = {"Yb": E.Matrix(Y.shape[0], len(base.kept),
                                                    [Y[i, j] for i in range(Y.shape[0]) for j in base.kept])}
        outputs["base_parameter_vector"] = {"beta": E.Matrix([
            E.Add(*[E.Float(float(k)) * value if k != 1 else value for k, value in zip(row, found.values) if k != 0])
            for row in base.combination])}
    derived = Tape("derived")
    if not model.expanded and identification and equations.wants("inverse_dynamics_derivatives", "input_jacobian"):
        # derivatives through the intermediates, themselves new intermediates
        coordinates = [to_engine(x) for x in model.coordinates]
        square = lambda rows: E.Matrix(n, n, [rows[i][j] for i in range(n) for j in range(n)])
        of_tau = square(derivatives(list(tau), coordinates, equations.engine.intermediates, derived))
        # in q', C q' is quadratic with C(q, x) y = C(q, y) x (Christoffel's C): its derivative is 2 C
        of_friction = square(derivatives(list(F), list(qd), equations.engine.intermediates, derived))
        of_forces = square(derivatives(list(forces), coordinates, equations.engine.intermediates, derived))
        outputs["inverse_dynamics_derivatives"] = {"dtau_dq": of_tau, "dtau_dqd": C * 2 + of_friction}
        outputs["input_jacobian"] = {"dBu_dq": of_forces}
    outputs.update(constraint_outputs(model))
    if equations.engine.centroidal is not None:  # a free-flyer's
        mass, com, AG, rate = equations.engine.centroidal
        outputs["nonlinear_effects"] = {"nle": bias + F}
        outputs["center_of_mass"] = {"com": com}
        outputs["center_of_mass_jacobian"] = {"Jcom": AG[:3, :] / mass}
        outputs["centroidal_map"] = {"AG": AG}
        outputs["centroidal_map_dot_v"] = {"dAG_v": rate}
    if "constrained_terms" in outputs:  # D's upper triangle and the forces, in the C's names
        outputs["constrained_terms"] = {"L": upper, "qdd": rhs, **outputs["constrained_terms"]}
    functions = functions_of(tuple(frame.name for frame in model.frames), identification, bool(model.constraints),
                             model.free_flyer is not None)
    return equations, [(f, outputs.get(f.name)) for f in functions], tuple(derived.entries)


# A function whose CSE would take more expressions than this is cut from one CSE of all such
# functions of its formulation (_shared_cse): the intermediates they share are eliminated once,
# not once per function. Its own CSE writes more intermediates into their one use and makes no
# temporaries for what only other functions share (small functions read better so); above this
# the shared one's code has at most 1 % more operations (a general 12-joint chain: 0.24 %, its
# routines 6.6 s in place of 8.8; 30 joints: C in 41 s in place of 59; the specs: all below)
CUT_ABOVE = 1000


def _shared_cse(equations: Equations, plan, names: CodeNames, tape: TapeIndex, looped) -> tuple[set, SharedCSE | None]:
    """(the functions these equations give whose own CSE would take more than CUT_ABOVE
    expressions, one CSE of all their outputs); none without intermediates to share."""
    if not equations.engine.intermediates:
        return set(), None
    large = {function.name: outputs for function, outputs in plan
             if outputs is not None and not function.composed and function.name not in looped
             and equations.wants(function.name) and _cse_size(outputs, tape) > CUT_ABOVE}
    if not large:
        return set(), None
    return set(large), _common([e for outputs in large.values() for e in _entries(outputs)], tape, names)


# The CSE of generated code never left fewer than this fraction of the operations its input has
# with each distinct subexpression counted once (measured on the specs and random chains: 0.34 at
# the lowest, the symbolic 3R arm's expanded C; tests/test_formulations.py checks that no winner
# is skipped): the expanded formulation, whose input falls short of the other's code by more,
# cannot win, and its CSE (the expensive step) is skipped.
CSE_KEEPS_AT_LEAST = 0.15


def unshared_operations(outputs: dict) -> int:
    """The arithmetic operations of the outputs (of equations without intermediates), each
    distinct subexpression counted once."""
    seen, count = set(), 0
    pending = [e for matrix in outputs.values() for e in matrix]
    while pending:
        e = pending.pop()
        if e in seen or not e.args:
            continue
        seen.add(e)
        count += max(len(e.args) - 1, 1)
        pending.extend(e.args)
    return count


def coordinate_parents(equations: Equations) -> list[int]:
    """Each coordinate's parent in the tree of the system's joints (the nearest ancestor joint
    with a coordinate of its own; -1 at a root), where D is zero between coordinates on different
    branches and every parent comes before its children; else the chain k - 1, which fits any D.
    The factorization of D in generated C visits only the pairs on each path."""
    n = len(equations.model.velocities)
    chain = list(range(-1, n - 1))
    joints = equations.model.joints
    moving = [index for joint in joints or () for index, _ in columns(joint)]
    if joints is None or sorted(moving) != list(range(n)):  # no tree, or coordinates shared (mimic)
        return chain
    parents = spatial_parents(joints)
    of_coordinate = [-1] * n
    for k, joint in enumerate(joints):
        own = [index for index, _ in columns(joint)]
        if not own:
            continue
        above = parents[k]
        while above >= 0 and joints[above].index is None:  # through fixed joints
            above = parents[above]
        # a free-flyer's six rates are a chain of their own, below the nearest ancestor's last
        of_coordinate[own[0]] = [index for index, _ in columns(joints[above])][-1] if above >= 0 else -1
        for before, index in zip(own, own[1:]):
            of_coordinate[index] = before
    if any(parent >= child for child, parent in enumerate(of_coordinate)):
        return chain
    D = equations.engine.D
    for i in range(n):
        for j in range(i + 1, n):
            related, k = False, j
            while k >= 0 and not related:
                k = of_coordinate[k]
                related = k == i
            if not related and D[i, j] != 0:  # (description's own kinetic terms)
                return chain
    return of_coordinate


def factorization_operations(parents: list[int], right_sides: int = 1) -> int:
    """The arithmetic operations of the generated LDL^T factorization of D and its solve for
    `right_sides` right sides (the C template's ldlt_factor and ldlt_substitute) on the tree
    `parents`."""
    ancestors: list[list[int]] = []
    for parent in parents:
        ancestors.append([] if parent < 0 else [parent] + ancestors[parent])
    n = len(parents)
    factor = sum(1 + sum(1 + 2 * (1 + len(ancestors[i])) for i in ancestors[k]) for k in range(n))
    pairs = sum(len(a) for a in ancestors)
    return factor + right_sides * (2 * n + 4 * pairs)


VECTORS = ("G", "F", "rhs", "tau", "qdd", "pivots", "T", "V", "pos", "a", "pi", "beta", "phi", "rate", "bias", "nle", "com", "dAG_v")


def numbers_distributed(expr):
    """A number times a sum multiplied out, in the expression or its terms, where each term of
    the sum has a number of its own to take it: 2 (3 a + 5 b) -> 6 a + 10 b (one operation
    fewer; with numeric parameters, masses times moments come out so)."""
    if expr.is_Add:
        terms = [numbers_distributed(t) for t in expr.args]
        return E.Add(*terms) if any(a != b for a, b in zip(terms, expr.args)) else expr
    if expr.is_Mul and len(expr.args) == 2:
        number, rest = expr.args
        if number.is_Number and rest.is_Add and all(_has_coefficient(t) for t in rest.args):
            return E.Add(*[number * t for t in rest.args])
    return expr


def _has_coefficient(term) -> bool:
    return term.is_Number or (term.is_Mul and term.args[0].is_Number and abs(double_of(term.args[0])) != 1)


def factored(expr):
    """A sum with its common factors drawn out, greedily (a multivariate Horner form):
    a*b*x + a*c*x + d -> x*a*(b + c) + d. The factor in most terms goes first."""
    if not expr.is_Add:
        return expr
    return _horner([dict(powers(t)) for t in expr.args])


def _horner(terms: list[dict]):
    counts: dict = {}
    for term in terms:
        for base, exponent in term.items():
            if not base.is_Number and exponent.is_Integer and exponent > 0:  # factors, not divisors or roots
                counts[base] = counts.get(base, 0) + 1
    common = [b for b, c in counts.items() if c >= 2]
    if not common:
        return E.Add(*[E.Mul(*[b**e for b, e in t.items()]) for t in terms])
    best = max(common, key=lambda b: (counts[b], str(b)))
    inner, outer = [], []
    for term in terms:
        if best in term and term[best].is_Integer and term[best] > 0:
            rest = dict(term)
            rest[best] -= 1
            if rest[best] == 0:
                del rest[best]
            inner.append(rest)
        else:
            outer.append(term)
    return best * _horner(inner) + (_horner(outer) if outer else 0)


def _in_order_of_need(shared: SharedCSE, outputs: list[Output]) -> list[Assignment | Output]:
    """The outputs in order, each right after the temporaries it needs that are not yet computed
    (depth first). Values then live shorter than with every output written at the end, and fewer
    spill to the stack: the Panda's DCG runs 5 % faster. Temporaries nothing needs (the CSE can
    leave some) are dropped."""
    placed, steps = set(), []
    for output in outputs:
        pending = [(s, False) for s in shared.read(output.value)]
        while pending:
            symbol, ready = pending.pop()
            if symbol in placed:
                continue
            if ready:
                placed.add(symbol)
                steps.append(shared.assignment(symbol))
                continue
            pending.append((symbol, True))
            pending.extend((s, False) for s in shared.needs(symbol) if s not in placed)
        steps.append(output)
    return steps


def _column_major(output: Output, shapes: dict) -> tuple:
    """Where an output entry comes in its function's outputs taken in order, each matrix column
    by column."""
    keys = list(shapes)
    shape = shapes[output.key]
    if len(shape) != 2:
        return keys.index(output.key), output.index, 0
    return keys.index(output.key), output.index % shape[1], output.index // shape[1]


def _routine(function: GeneratedFunction, outputs, equations: Equations, names: CodeNames,
             tape: TapeIndex | None = None) -> Routine:
    """The routine of a function's outputs ({key: engine matrix}) by a CSE of its own, in the
    intermediates of `tape` (default: the equations')."""
    common = _common(_entries(outputs), tape if tape is not None else _tape(equations), names)
    return _cut(function, outputs, common, equations, names)


def _tape(equations: Equations, derived=()) -> TapeIndex:
    """The equations' intermediates and the derivatives' (`derived`), indexed for the walks of
    every function's CSE."""
    return TapeIndex(equations.engine.intermediates + tuple(derived))


def _entries(outputs: dict) -> list:
    """The nonzero entries of outputs ({key: engine matrix}), in order."""
    return [e for matrix in outputs.values() for e in matrix if e != 0]


@dataclass(frozen=True)
class SharedCSE:
    """One CSE of expressions (one function's outputs, or all of a formulation's) with the
    intermediates they need: the temporaries in order of computation, and each expression as
    derived -> its value in them. The functions cut from it share its assignments."""

    replacements: tuple
    by_expression: dict

    def needs(self, symbol) -> list:
        """The temporaries a temporary reads, latest first."""
        if symbol not in self._needs:
            self._needs[symbol] = self.read(self._values[symbol])
        return self._needs[symbol]

    def read(self, value) -> list:
        """The temporaries a value reads, latest first."""
        return sorted((s for s in value.free_symbols if s in self._position), key=self._position.__getitem__,
                      reverse=True)

    def assignment(self, symbol) -> Assignment:
        if symbol not in self._assignments:
            self._assignments[symbol] = Assignment(str(symbol), self._values[symbol])
        return self._assignments[symbol]

    @cached_property
    def _position(self) -> dict:
        return {symbol: k for k, (symbol, _) in enumerate(self.replacements)}

    @cached_property
    def _values(self) -> dict:
        return dict(self.replacements)

    @cached_property
    def _needs(self) -> dict:
        return {}

    @cached_property
    def _assignments(self) -> dict:
        return {}


def _common(expressions: list, tape: TapeIndex, names: CodeNames) -> SharedCSE:
    """The CSE of the expressions; sin and cos of every angle computed once, as any subexpression;
    then common factors drawn out of each piece (before the CSE, that would hide shared products)."""
    intermediates, inline = needed_intermediates(expressions, tape)
    written = [replaced(e, inline) for e in expressions]
    replacements, reduced = common_subexpressions(written, names, names.temporary_prefix, intermediates)
    replacements = [(t, factored(numbers_distributed(v))) for t, v in replacements]
    reduced = [factored(numbers_distributed(e)) for e in reduced]
    replacements, reduced = _split_long_sums(replacements, reduced, names.temporary_prefix)
    return SharedCSE(tuple(replacements), dict(zip(expressions, reduced)))


def _cse_size(outputs, tape: TapeIndex) -> int:
    """How many expressions the CSE of these outputs would take: their entries and the
    intermediates they need that are not written into their one use (needed_intermediates)."""
    expressions = _entries(outputs)
    uses = intermediate_uses(expressions, tape)
    return len(expressions) + sum(1 for count in uses.values() if count != 1)


def _cut(function: GeneratedFunction, outputs, shared: SharedCSE, equations: Equations, names: CodeNames):
    """The routine of a function whose every output entry is among the expressions of `shared`:
    only the temporaries its own entries need."""
    shapes = {key: matrix.shape[:1] if key in VECTORS else matrix.shape for key, matrix in outputs.items()}
    found = [Output(key, k, shared.by_expression[e]) for key, matrix in outputs.items()
             for k, e in enumerate(matrix) if e != 0]
    return _assembled(function, shapes, found, shared, equations, names)


def _assembled(function: GeneratedFunction, shapes: dict, outputs: list, shared: SharedCSE, equations: Equations,
               names: CodeNames) -> Routine:
    """The routine of these outputs (in the temporaries of `shared`): its steps in order of
    need, and the arguments' entries and parameters it reads."""
    name, arguments = function.name, function.arguments
    model = equations.model
    recursive = equations.formulation == "recursive"
    # The recursions build composites from the last link to the first, and matrices column by
    # column (a joint's composite carried to every ancestor, a coordinate's derivative through the
    # tape, a parameter's column of Y): written last column first, last entry first, the values of
    # one column die before the next begins and fewer stay alive (the Panda's C: 15 % faster for
    # the reversed order; its inverse dynamics derivatives 27 % more for taking columns whole)
    if recursive:
        outputs = sorted(outputs, key=lambda o: _column_major(o, shapes))[::-1]
    steps = _in_order_of_need(shared, outputs)

    used = set().union(*(step.names_read for step in steps))
    local = names.of
    sources = [("q", model.coordinates), ("qd", model.velocities), ("u", [i.symbol for i in model.inputs]),
               ("qdd", names.accelerations), ("t", [TIME])]
    inputs = tuple((local[s], argument, index) for argument, symbols in sources if argument in arguments
                   for index, s in enumerate(symbols) if local[s] in used)
    parameters = tuple(local[p.symbol] for p in model.parameters if local[p.symbol] in used)
    return Routine(function, name, tuple(arguments), inputs, parameters, tuple(steps), shapes, equations.formulation)
