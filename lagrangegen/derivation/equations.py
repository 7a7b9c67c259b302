"""D, C, G, F, B of D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u, entry by entry.

D is assembled from the bodies' Jacobians (m Jv^T Jv + Jw^T I Jw) instead of differentiating
an expanded T twice. All the algebra runs in the engine of `lagrangegen.algebra` (SymEngine
when installed); sympy views of the results are made on demand, for text, LaTeX and `check`.

Two formulations give the same equations:
- expanded (model.expanded): every entry in the trigonometric normal form of
  `lagrangegen.trig.canonical` (exact, never `simplify`), with C from the Christoffel symbols
  of the expanded D. This is the form people read, and the most compact one for small systems.
- recursive: entries left as the nested products the body-frame kinematics builds; C q' from
  the Newton-Euler forces at q'' = 0, and the Christoffel C as half its Jacobian in q' (see
  `newton_euler_coriolis_forces`); for a serial chain with no other bodies, the recursions of
  `derivation.spatial` instead (composite inertias for D and C, Newton-Euler for C q' + G). The
  code generator's CSE then shares the products. Nothing is ever expanded, so dense 3-D arms
  derive in a fraction of a second.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import sympy as sp

from lagrangegen.algebra import E, Tape, replaced, terms, to_engine, written_out
from lagrangegen.derivation.articulated import applies, articulated_accelerations
from lagrangegen.derivation.regressor import regressor, sampled_base_parameters
from lagrangegen.derivation.spatial import (as_is, centroidal_quantities, composite_inertia_matrix, frame_kinematics,
                                        inertia_and_christoffel_matrices, kinetic_energy, newton_euler_forces)
from lagrangegen.emit.functions import REGRESSOR_NAMES, frame_functions, wants
from lagrangegen.model.kinematics import as_built, cross
from lagrangegen.model.namespace import rate_symbol
from lagrangegen.model.bodies import angular_acceleration, linear_acceleration
from lagrangegen.model.frames import NamedFrame
from lagrangegen.model.system import Model
from lagrangegen.progress import no_progress
from lagrangegen.trig import canonical


@dataclass(frozen=True, repr=False)  # (a repr would print every entry: deep ones crash the printer)
class EngineMatrices:
    """The equations as engine matrices: D, C (n x n), G, F (n x 1), B (n x m)."""

    D: object
    C: object
    G: object
    F: object
    B: object
    bias_forces: object  # C q' + G (n x 1), computed directly where that is cheaper than from C and G
    D_with_C: object  # D as derived beside C, from C's own intermediate quantities where it has them
    # (for code computing both at once; the same values as D)
    # D q'' + C q' + G + F (n x 1, in the model's acceleration symbols) by the recursive Newton-Euler
    # algorithm where the recursions apply (a chain or tree), else None (code takes D q'' + C q' + G + F)
    inverse_dynamics: object = None
    # Y(q, q', q'') pi = inverse dynamics (derivation.regressor), in the recursive formulation; else None
    regressor: object = None
    frames: tuple = ()  # the named frames' kinematics (model.frames.NamedFrame), in these equations' form
    # with a free-flyer (model.free_flyer): (mass, centre of mass, A_G, A_G' v), see
    # derivation.spatial.centroidal_quantities; else None
    centroidal: tuple | None = None
    # (q'', pivots) by the articulated-body algorithm (derivation.articulated), in the model's input
    # symbols, where it applies; else None
    articulated: tuple | None = None
    # the kinetic energy by the recursion where the recursions apply (derivation.spatial.kinetic_energy),
    # else None (code takes q'^T D q' / 2)
    kinetic: object = None
    intermediates: tuple = ()  # (symbol, value) that the entries above are written in (algebra.Tape)
    labels: tuple = ()  # (symbol, label): what an intermediate is, where the recursion said (Tape.labels)


def _sympy_view(name: str) -> cached_property:
    """The engine matrix `name` as a sympy ImmutableMatrix, converted once."""
    return cached_property(lambda self: self._sympy(getattr(self.engine, name)))


@dataclass(frozen=True, repr=False)
class Equations:
    model: Model
    engine: EngineMatrices
    # the same equations in the other formulation, for code to take whichever is cheaper per
    # function (derivation.formulation); None where only one was derived
    alternative: Equations | None = None
    # the names of the generated functions to write (emit.functions.selected); None: all
    functions: frozenset | None = None

    def wants(self, *names: str) -> bool:
        """Whether code is to be written for any of these generated functions."""
        return wants(self.functions, *names)

    def __repr__(self) -> str:
        return f"<Equations of {self.model.name!r}, {self.formulation}, {len(self.model.coordinates)} coordinates>"

    @property
    def formulation(self) -> str:
        """"expanded" (the trigonometric normal form) or "recursive" (nested, as built)."""
        return "expanded" if self.model.expanded else "recursive"

    # sympy views with the model's own symbols, converted when first asked for
    D = _sympy_view("D")
    C = _sympy_view("C")
    G = _sympy_view("G")
    F = _sympy_view("F")
    B = _sympy_view("B")

    def _sympy(self, matrix) -> sp.ImmutableMatrix:
        return self.model.symbols.matrix_to_sympy(self.in_declared_symbols(matrix), *matrix.shape)

    def in_declared_symbols(self, matrix):
        """An engine matrix of the equations with the intermediates (if any) written out."""
        if not self.engine.intermediates:
            return matrix
        return E.Matrix(*matrix.shape, [replaced(e, self._written_out) for e in matrix])

    @cached_property
    def base_parameters(self):
        """The base parameters (derivation.regressor.BaseParameters) where there is a regressor, else None."""
        return sampled_base_parameters(self) if self.engine.regressor is not None else None

    @cached_property
    def _written_out(self) -> dict:
        return written_out(self.engine.intermediates)


def derive(model: Model, step=no_progress, D=None, tape: Tape | None = None,
           functions: frozenset | None = None) -> Equations:
    """The equations of the model (D, if given, is its inertia matrix, already derived). With a
    tape, the recursions of a chain or tree name their intermediate quantities on it (for code).
    `functions`: the generated functions wanted (None: all); the regressor and the frames'
    kinematics are derived only for those."""
    wanted = lambda *names: wants(functions, *names)
    keep = tape.keep if tape is not None else as_is
    # per velocity, the coordinate it is the rate of (a free-flyer's six rates are none's: 0 below)
    q = [to_engine(s) if s is not None else E.Symbol("_no_coordinate") for s in model.rate_coordinates()]
    qd = [to_engine(s) for s in model.velocities]
    n, m = len(qd), len(model.inputs)
    form = canonical if model.expanded else as_built
    chain = model.joints if not model.expanded else None  # the recursions of derivation.spatial apply
    step("deriving the inertia matrix D")
    extra_inertia = _extra_inertia(model, qd)
    if D is None and chain is not None:
        D = composite_inertia_matrix(chain, n, keep) + extra_inertia
    elif D is None:
        D = inertia_matrix(model, qd, form)
    step("deriving the Coriolis matrix C and G")
    potential, dissipation = to_engine(model.potential) + model.weights, to_engine(model.dissipation)
    if chain is not None and model.chain_gravity is not None:  # the links' weights, carried down the tree
        G = newton_euler_forces(chain, [E.Integer(0)] * n, n, model.chain_gravity, keep)
    elif model.free_flyer is not None:  # the weights by the recursion (in v), the springs' by their gradient
        weights = (newton_euler_forces(chain, [E.Integer(0)] * n, n, model.joints_gravity, keep)
                   if model.joints_gravity is not None else E.zeros(n, 1))
        G = weights + E.Matrix([form(to_engine(model.potential).diff(x)) for x in q])
    else:
        G = E.Matrix([form(potential.diff(x)) for x in q])
    D_with_C = D
    if chain is not None:  # the chain's recursions (derivation.spatial): the fewest operations
        extra_C = coriolis_matrix(extra_inertia, q, qd) if model.extra_kinetic != 0 else E.zeros(n, n)  # of the description's own kinetic terms
        extra = extra_C * E.Matrix(qd)
        links_D, links_C = inertia_and_christoffel_matrices(chain, qd, n, keep)
        C = links_C + extra_C
        D_with_C = links_D + extra_inertia
        bias = (newton_euler_forces(chain, qd, n, model.chain_gravity, keep) + extra if model.chain_gravity is not None
                else newton_euler_forces(chain, qd, n, keep=keep) + extra + G)
    elif model.expanded:
        C = coriolis_matrix(D, q, qd)
        bias = C * E.Matrix(qd) + G
    else:
        coriolis_forces, C = newton_euler_coriolis_forces(model, q, qd)
        bias = coriolis_forces + G
    step("deriving F and B")
    F = E.Matrix([form(dissipation.diff(v)) + to_engine(f) for v, f in zip(qd, model.friction)])
    B = E.zeros(n, m)
    for j, given in enumerate(model.inputs):
        on = to_engine(given.on) if given.on is not None else None
        for k in range(n):
            B[k, j] = form(on.diff(q[k]) if on is not None else given.column[k])
    qdd = [to_engine(rate_symbol(v)) for v in model.velocities]
    # the forces of the description's own kinetic terms, D_own q'' + C_own q'
    own_kinetic = (extra_inertia * E.Matrix(qdd) + coriolis_matrix(extra_inertia, q, qd) * E.Matrix(qd)
                   if model.extra_kinetic != 0 else E.zeros(n, 1))
    inverse = None
    if chain is not None:  # the links' D q'' + C q' (+ G) in one pass; motors, kinetic terms, springs beside
        motors = E.Matrix([sum((j.armature for j in chain if j.index == k), E.Integer(0)) * qdd[k] for k in range(n)])
        links = newton_euler_forces(chain, qd, n, model.chain_gravity, keep, qdd)
        inverse = links + motors + own_kinetic + F + (G if model.chain_gravity is None else E.zeros(n, 1))
    standard = None
    if not model.expanded and model.free_flyer is None and wanted(*REGRESSOR_NAMES):  # (a free-flyer's: not built yet)
        step("deriving the regressor")
        own_potential = to_engine(model.potential)  # springs and the description's terms (bodies: weights)
        rest = own_kinetic + E.Matrix([own_potential.diff(x) for x in q])
        standard = regressor(model, qd, qdd, keep, rest)
    frames = tuple(f for f in model.frames if wanted(*(g.name for g in frame_functions(f.name))))
    if chain is not None and frames:  # the links' kinematics of the recursions, on the tape
        step("deriving the frames' kinematics")
        frames = _on_the_tape(frames, chain, model, qd, keep)
    centroidal = None
    if model.free_flyer is not None:
        step("deriving the centre of mass and the centroidal map")
        centroidal = centroidal_quantities(chain, qd, n, keep)
    articulated = None
    if (model.extra_kinetic == 0 and applies(chain, n)
            and wanted("forward_dynamics", "unconstrained_forward_dynamics", "linearize")):
        step("deriving the forward dynamics by the articulated-body algorithm")
        inputs = B * E.Matrix([to_engine(i.symbol) for i in model.inputs]) if m else E.zeros(n, 1)
        applied = inputs - F - (G if model.chain_gravity is None else E.zeros(n, 1))
        articulated = articulated_accelerations(chain, qd, n, applied, model.chain_gravity, keep)
    kinetic = None
    if chain is not None and wanted("energy"):
        kinetic = kinetic_energy(chain, qd, keep) + to_engine(model.extra_kinetic)
    if tape is not None and chain is None:  # explicit bodies: nested trees, shared by every function
        # (one CSE with the regressor: its trees are built of the same objects, model.bodies' rates)
        D, C, G, bias, *Y = _shared_on(tape, D, C, G, bias, *([standard.Y] if standard is not None else []))
        if standard is not None:
            standard = replace(standard, Y=Y[0])
        D_with_C = D
    intermediates = tuple(tape.entries) if tape is not None else ()
    labels = tuple(tape.labels.items()) if tape is not None else ()
    return Equations(model, EngineMatrices(D, C, G, F, B, bias, D_with_C, inverse, standard, frames, centroidal,
                                           articulated, kinetic, intermediates, labels), functions=functions)


def _shared_on(tape: Tape, *matrices) -> tuple:
    """The matrices with their common subexpressions named on the tape, in one CSE."""
    values = iter(tape.shared([e for matrix in matrices for e in matrix]))
    return tuple(E.Matrix(m.rows, m.cols, [next(values) for _ in range(m.rows * m.cols)]) for m in matrices)


def _on_the_tape(frames: tuple[NamedFrame, ...], joints, model: Model, qd, keep) -> tuple[NamedFrame, ...]:
    """The frames' kinematics from the recursions' own (derivation.spatial.frame_kinematics): each
    body is a link, and each point and axes are given in the link's own frame
    (model.chain.Joint.body_frame)."""
    placed = []
    for frame in frames:
        link = next(k for k, joint in enumerate(joints) if joint.name == frame.body)
        rotation, origin = joints[link].body_frame or (E.eye(3), E.zeros(3, 1))
        placed.append((link, origin + rotation * frame.point, rotation * frame.turn))
    values = frame_kinematics(joints, len(qd), qd, model.joints_base, placed, keep)
    return tuple(replace(frame, position=p, rotation=R, jacobian=J, jacobian_dot_qd=a)
                 for frame, (p, R, J, a) in zip(frames, values))


def inertia_matrix(model: Model, qd, form=canonical):
    """D as an engine matrix, from the bodies' Jacobians and the extra kinetic terms."""
    return symmetric(inertia_sums(model, qd), len(qd), form)


def inertia_sums(model: Model, qd) -> dict[tuple[int, int], object]:
    """D's upper triangle as sums of the bodies' terms, not yet in any form: (i, j) for j >= i."""
    n = len(qd)
    products = []
    for body in model.bodies:
        if body.linear_jacobian is not None and body.mass != 0:
            products.append((body.linear_jacobian, body.linear_jacobian, body.mass))
        if body.inertia is not None:
            products.append((body.angular_jacobian, body.inertia * body.angular_jacobian, E.Integer(1)))
    terms = weighted_products(products, n, upper=True)
    if model.extra_kinetic != 0:
        extra = _extra_inertia(model, qd)
        for i in range(n):
            for j in range(i, n):
                if extra[i, j] != 0:
                    terms.setdefault((i, j), []).append(extra[i, j])
    return {(i, j): E.Add(*terms.get((i, j), ())) for i in range(n) for j in range(i, n)}


def weighted_products(products, n: int, upper: bool = False) -> dict[tuple[int, int], list]:
    """The entries' terms of sum_b w_b L_b^T R_b over (L_b, R_b, w_b) (L_b with n columns), bodies
    with the same column j of L taken together: their entry (j, k) is L_j . (sum_b w_b R_bk), and
    the weights of equal columns R_bk are added first. An arm in absolute angles has link j's
    Jacobian column the same for every body beyond it: its entry (j, k) is (m_a + m_b + ...)
    L_j . R_k once, and its forces L_j . (m_a a_a + m_b a_b + ...), where a product per body would
    make n^3 terms of an n^2 matrix (and of its derivatives). `upper`: the entries k >= j only."""
    columns: dict = {}  # a column's entries -> its index (columns compared by index, hashed once)

    def indexed(M, count):
        out = []
        for j in range(count):
            column = tuple(M[r, j] for r in range(M.rows))
            out.append(None if all(e == 0 for e in column) else columns.setdefault(column, len(columns)))
        return out

    # (j, k, column j of L) -> {column k of R: its weights}, in the bodies' order
    groups: dict = {}
    for L, R, w in products:
        left, right = indexed(L, n), indexed(R, R.cols)
        for j in range(n):
            if left[j] is None:
                continue
            for k in range(j if upper else 0, R.cols):
                if right[k] is not None:
                    groups.setdefault((j, k, left[j]), {}).setdefault(right[k], []).append(w)
    vectors = list(columns)
    dot = lambda a, b: E.Add(*[x * y for x, y in zip(a, b)])
    terms: dict = {}
    for (j, k, a), weighted in groups.items():
        total = [E.Add(*[E.Add(*ws) * vectors[b][r] for b, ws in weighted.items()]) for r in range(len(vectors[a]))]
        term = dot(vectors[a], total)
        if term != 0:
            terms.setdefault((j, k), []).append(term)
    return terms


def symmetric(upper: dict, n: int, form):
    D = E.zeros(n, n)
    for (i, j), entry in upper.items():
        D[i, j] = D[j, i] = form(entry)
    return D


def _extra_inertia(model: Model, qd):
    """The Hessian in q' of the description's own kinetic terms."""
    if model.extra_kinetic == 0:
        return E.zeros(len(qd), len(qd))
    kinetic = to_engine(model.extra_kinetic)
    return E.Matrix(len(qd), len(qd), [kinetic.diff(a).diff(b) for a in qd for b in qd])


# Beyond this many terms in D, the entries of C are left as sums of derivatives of D (which the
# code generator's CSE shares) instead of being expanded: expanding C grows like n^3 terms of D.
EXPAND_C_UP_TO_TERMS_OF_D = 2000


def coriolis_is_expanded(D) -> bool:
    """Whether the entries of C are brought to the normal form (else left as sums of dD/dq)."""
    n = D.shape[0]
    return sum(len(terms(D[i, j])) for i in range(n) for j in range(i, n)) <= EXPAND_C_UP_TO_TERMS_OF_D


def coriolis_matrix(D, q, qd):
    """C[k][j] = sum_i Gamma[k][j][i] q'_i with the Christoffel symbols of the first kind
    Gamma[k][j][i] = 1/2 (dD[k][j]/dq_i + dD[k][i]/dq_j - dD[i][j]/dq_k), an engine matrix.

    Each symbol is put in the normal form and multiplied by its velocity, not expanded with it:
    Gamma[k][j][i] = Gamma[k][i][j], so C[k][j] and C[k][i] share it in the generated code."""
    n = len(q)
    expand = coriolis_is_expanded(D)
    dD = [D.diff(x) for x in q]  # dD[i][k, j] = dD[k][j]/dq_i; symmetric in k, j
    C = E.zeros(n, n)
    for k in range(n):
        symbols = {}
        for j in range(n):
            for i in range(j, n):
                value = (dD[i][k, j] + dD[j][k, i] - dD[k][i, j]) / 2
                symbols[i, j] = symbols[j, i] = canonical(value) if expand else value
        for j in range(n):
            C[k, j] = E.Add(*[symbols[j, i] * qd[i] for i in range(n) if symbols[j, i] != 0])
    return C


def newton_euler_coriolis_forces(model: Model, q, qd):
    """(C q', C): the Coriolis and centrifugal forces body by body, the Newton-Euler forces at
    q'' = 0 projected by the Jacobians,
        Jv^T m (a + w_axes x v) + Jw^T (I alpha + w x I w),
    with v = Jv q' in axes that turn with w_axes (a chain link's frame) or stay (the world), w =
    Jw q' in body axes, and a, alpha the rates of their components where q'' = 0 (propagated
    link to link by the kinematics, else differentiated here). That is d/dt(dT/dq') - dT/dq at
    q'' = 0, as C q' is for the Christoffel C.

    It gives the Christoffel C too: C(q, x) y = C(q, y) x (the symbols are symmetric in their
    last two indices), so d(C(q, q') q')/dq'_j = 2 C(q, q') e_j, column j of C. The Jacobians do
    not hold q', so each body's few force components are differentiated, not the n sums of all
    bodies' (which share every body's terms: differentiating those trees was half of a 10-body
    arm's 29 s)."""
    qd_column = E.Matrix(qd)
    n = len(q)
    forces, rates = [], []  # (J, force, weight), (J, its q'-Jacobian / 2, weight): weighted_products
    for body in model.bodies:
        if body.linear_jacobian is not None and body.mass != 0:
            if body.linear_rate is None and body.linear_axes is None:
                # J = dp/dq of the com in world axes: d(J' q')/dq'_j = 2 J'[:, j], and J' = d(J q')/dq
                half_rates = (body.linear_jacobian * qd_column).jacobian(E.Matrix(q))
                forces.append((body.linear_jacobian, half_rates * qd_column, body.mass))
                rates.append((body.linear_jacobian, half_rates, body.mass))
            else:
                force = linear_acceleration(body, q, qd) * body.mass
                forces.append((body.linear_jacobian, force, E.Integer(1)))
                rates.append((body.linear_jacobian, force.jacobian(qd_column) / 2, E.Integer(1)))
        if body.inertia is not None:
            angular = body.angular_jacobian * qd_column
            torque = body.inertia * angular_acceleration(body, q, qd)
            if angular.shape[0] == 3:
                torque += cross(angular, body.inertia * angular)
            forces.append((body.angular_jacobian, torque, E.Integer(1)))
            rates.append((body.angular_jacobian, torque.jacobian(qd_column) / 2, E.Integer(1)))
    C, total = E.zeros(n, n), E.zeros(n, 1)
    for (j, k), entry in weighted_products(rates, n).items():
        C[j, k] = E.Add(*entry)
    for (j, _), entry in weighted_products(forces, n).items():
        total[j] = E.Add(*entry)
    extra = _extra_coriolis_forces(model, q, qd)
    return total + extra, C + extra.jacobian(qd_column) / 2


def _extra_coriolis_forces(model: Model, q, qd):
    """C q' of the description's own kinetic terms (rare, small): by their Christoffel symbols."""
    if model.extra_kinetic == 0:
        return E.zeros(len(q), 1)
    return coriolis_matrix(_extra_inertia(model, qd), q, qd) * E.Matrix(qd)
