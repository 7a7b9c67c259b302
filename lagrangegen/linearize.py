"""`lagrangegen linearize SPEC --at ...`: A and B of x' = f(x, u), x = (q, q'), about a point,
symbolically in the parameters, for systems small enough to read (the expanded formulation, at
most LINEARIZE_UP_TO coordinates): the cart-pole about upright as a textbook has it, the quadrotor
about hover.

f = (q', D^-1 (B u - C q' - G - F)); at the point the entries are rational in the parameters,
brought to lowest terms entry by entry (`cancel`, `factor`), never `simplify`. A point that is not
an equilibrium has a drift f(x0, u0) != 0: it is said, and the affine model printed with it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import sympy as sp

from lagrangegen.derivation import Equations
from lagrangegen.errors import SpecError
from lagrangegen.operations import count_ops
from lagrangegen.simulate import Names, assignments, parsed

TIDY_UP_TO_OPERATIONS = 400
LINEARIZE_UP_TO = 6  # coordinates (a free body's six: the quadrotor), in the expanded formulation


class Linearization(NamedTuple):
    A: sp.Matrix
    B: sp.Matrix
    point: dict  # symbol -> value: the coordinates, rates and inputs there
    drift: sp.Matrix  # f(x0, u0)
    coordinates: tuple  # those of the state x = (q, q'): all, or a constrained system's independent ones


def linearized(equations: Equations, at: str, inputs: str = "") -> Linearization:
    """A and B about `at` ("theta=pi, x=0": coordinates and rates, others 0) and the inputs
    `inputs` ("force=0", others 0)."""
    model = equations.model
    n = len(model.coordinates)
    if model.constraints:
        return _linearized_on_the_constraints(equations, at, inputs)
    if equations.formulation != "expanded" or n > LINEARIZE_UP_TO:
        raise SpecError(None, f"linearize shows A and B of systems of at most {LINEARIZE_UP_TO} coordinates in "
                              f"the expanded form; {model.name} has {n} coordinates (its generated Python and C "
                              "give them as numbers at any state: linearize(q, qd, u))")
    point, _ = _point(model, at, inputs, None)
    u = [i.symbol for i in model.inputs]
    qd = sp.Matrix(model.velocities)
    forces = equations.B * sp.Matrix(u) if u else sp.zeros(n, 1)
    rates = forces - equations.C * qd - equations.G - equations.F
    x = sp.Matrix([*model.coordinates, *model.velocities])
    D0 = equations.D.xreplace(point)
    if D0.det() == 0:
        shown = ", ".join(f"{s.name} = {v}" for s, v in point.items() if s in model.coordinates)
        raise SpecError(None, f"linearize: D is singular at the point ({shown}): the accelerations there are not "
                              "determined (a coordinate that moves no mass at this configuration); choose another "
                              "point")
    # d(D^-1 r)/dx = D^-1 (dr/dx - dD/dx D^-1 r): at the point D^-1 r is the acceleration there
    acceleration = D0.LUsolve(rates.xreplace(point))
    columns = []
    for variable in x:
        change = rates.diff(variable) - equations.D.diff(variable) * acceleration
        columns.append(D0.LUsolve(change.xreplace(point)))
    lower = sp.Matrix.hstack(*columns)
    A = sp.Matrix.vstack(sp.Matrix.hstack(sp.zeros(n, n), sp.eye(n)), lower)
    inputs_part = D0.LUsolve(equations.B.xreplace(point)) if u else sp.zeros(n, 0)
    B = sp.Matrix.vstack(sp.zeros(n, len(u)), inputs_part)
    # lowest terms where that is quick (a point of simple angles: 0, pi/2, pi); at a generic point
    # the entries are left as solved (sin(3/10) is no number cancel can reduce by)
    tidy = lambda e: sp.factor(sp.cancel(e)) if count_ops(e) <= TIDY_UP_TO_OPERATIONS else e
    drift = sp.Matrix.vstack(qd.xreplace(point), acceleration)
    return Linearization(A.applyfunc(tidy), B.applyfunc(tidy), point, drift.applyfunc(tidy), tuple(model.coordinates))


def _point(model, at: str, inputs: str, values: dict | None) -> tuple[dict, set]:
    """(symbol -> value of the coordinates, rates and inputs at `at` and `inputs`, the others 0;
    the symbols given). `values`: the parameters' (None: symbols)."""
    names = Names(model, values, False, "--at")
    point = {s: sp.Integer(0) for s in (*model.coordinates, *model.velocities)}
    slots = {q.name: q for q in model.coordinates} | {q.name + "'": v for q, v in zip(model.coordinates, model.velocities)}
    given = set()
    for name, text, where in assignments(at, "--at"):
        if name not in slots:
            raise SpecError(where, f"--at: {name!r} is neither a coordinate nor one's rate (q or q')")
        point[slots[name]] = parsed(text, where, names)
        given.add(slots[name])
    u = [i.symbol for i in model.inputs]
    by_name = {s.name: s for s in u}
    for name, text, where in assignments(inputs, "--input"):
        if name not in by_name:
            raise SpecError(where, f"--input: {name!r} is not an input (they are: {', '.join(by_name) or 'none'})")
        point[by_name[name]] = parsed(text, where, Names(model, values, False, "--input"))
    point.update({s: sp.Integer(0) for s in u if s not in point})
    return point, given


def _linearized_on_the_constraints(equations: Equations, at: str, inputs: str) -> Linearization:
    """A constrained system's linearization in its independent coordinates q_i and rates nu,
    about a point on the constraints (the dependent coordinates assembled from the values given,
    their guesses), numerically at the parameters' defaults: the reduced equations
    (derivation/reduced.py) D_r nu' = B_r u - k_r - G_r - F_r with q' = S nu, differentiated in nu, and
    in q_i along the constraints (d/dq_i + the sum over dependent q_d of S_di d/dq_d)."""
    from lagrangegen.check_constraints import assembled_states
    from lagrangegen.derivation.reduced import reduced_equations
    from lagrangegen.model.constraints import TIME, constraint_matrices

    model = equations.model
    rows = model.constraints
    if any(not r.holonomic for r in rows):
        raise SpecError(rows[0].where, "linearize of a system with velocity constraints is not built: its state "
                                       "(all the coordinates, the independent rates) has no configuration to hold "
                                       "still; the generated code gives constrained_dynamics at any state")
    matrices = constraint_matrices(model)
    if any(M.has(TIME) for M in matrices.values()):
        raise SpecError(rows[0].where, "linearize: these constraints move with t, so the reduced equations change in "
                                       "time and have no fixed point to linearize about")
    missing = [p.symbol.name for p in model.parameters if p.default is None]
    if missing:
        raise SpecError(None, f"linearize of a constrained system is numeric, at the parameters' defaults: "
                              f"{', '.join(missing)} ha{'s' if len(missing) == 1 else 've'} none")
    values = {p.symbol: sp.Float(float(p.default), 17) for p in model.parameters}
    reduced = reduced_equations(equations)
    if reduced is None:
        raise SpecError(None, "linearize: no set of independent coordinates leaves the constraints solvable for the "
                              "others (redundant constraints? `lagrangegen check` names them)")
    point, given = _point(model, at, inputs, {p.symbol: p.default for p in model.parameters})
    q = list(model.coordinates)
    kept = [q.index(x) for x in reduced.independent]
    dependent = [q.index(x) for x in reduced.dependent]
    for k in dependent:
        rate = model.velocities[k]
        if rate in given:
            independent = ", ".join(x.name for x in reduced.independent)
            raise SpecError(None, f"linearize: {rate.name.rstrip(chr(39))}' follows from the constraints; give the "
                                  f"rates of the independent coordinates ({independent})")
    guess = np.array([[float(point[x]) for x in q]])
    found = assembled_states(equations, {p.symbol: p.default for p in model.parameters}, guess, np.zeros_like(guess),
                             kept=tuple(kept))
    if not len(found.q):
        shown = ", ".join(f"{x.name} = {v:.6g}" for x, v in zip(q, guess[0]))
        raise SpecError(None, f"linearize: no configuration satisfies the constraints near the point ({shown}; the "
                              f"independent coordinates kept; residual {found.residual:.3g}): give guesses of the "
                              "others in --at")
    configuration = found.q[0]
    state = dict(zip(q, (sp.Float(v, 17) for v in configuration)))
    nu = sp.Matrix([model.velocities[k] for k in kept])
    accelerations = dict(zip(reduced.accelerations, [reduced.w[k] for k in dependent]))
    rates = dict(zip(model.velocities, reduced.S * nu))  # (after w, which is written in q')
    fix = lambda M: M.xreplace(accelerations).xreplace(rates).xreplace(values)
    inertia, S = fix(reduced.D), reduced.S.xreplace(values)
    u = sp.Matrix([i.symbol for i in model.inputs])
    inputs = fix(reduced.B) * u if model.inputs else sp.zeros(len(kept), 1)
    forces = inputs - fix(reduced.k) - fix(reduced.G) - fix(reduced.F)
    here = {**state, **{model.velocities[k]: point[model.velocities[k]] for k in kept},
            **{s: point[s] for s in u}}
    at_point = lambda M: M.xreplace(here).evalf(17)
    D0 = at_point(inertia)
    acceleration = D0.LUsolve(at_point(forces))
    along = lambda M, k: M.diff(q[k]) + sum((M.diff(q[d]) * S[d, column] for d in dependent), sp.zeros(*M.shape))
    columns = []
    for column, k in enumerate(kept):  # d/dq_i along the constraints
        change = along(forces, k) - along(inertia, k) * acceleration
        columns.append(D0.LUsolve(at_point(change)))
    for variable in nu:
        columns.append(D0.LUsolve(at_point(forces.diff(variable) - inertia.diff(variable) * acceleration)))
    count = len(kept)
    lower = sp.Matrix.hstack(*columns)
    A = sp.Matrix.vstack(sp.Matrix.hstack(sp.zeros(count, count), sp.eye(count)), lower)
    B = sp.Matrix.vstack(sp.zeros(count, len(u)), D0.LUsolve(at_point(fix(reduced.B))) if model.inputs
                         else sp.zeros(count, 0))
    shown = {**state, **{v: (S * nu)[k].xreplace(here).evalf(17) for k, v in enumerate(model.velocities)},
             **{s: point[s] for s in u}}
    drift = sp.Matrix.vstack(nu.xreplace(here), acceleration)
    clean = lambda M: M.applyfunc(lambda e: sp.Float(e, 15) if abs(e) > 1e-14 else sp.Integer(0))
    return Linearization(clean(A), clean(B), shown, clean(drift), tuple(reduced.independent))


class Numbers(NamedTuple):
    """A linearization at the parameters' values."""
    A: np.ndarray
    B: np.ndarray
    eigenvalues: np.ndarray  # of A, by real part, largest first
    stability: str  # in words
    rank: int  # of the controllability matrix [B, A B, ..., A^(2n-1) B]
    values: dict  # symbol -> the parameter's value used


def numbers(found: Linearization, values: dict) -> Numbers:
    """A and B at `values` (symbol -> number), with what engineers read from them: the
    eigenvalues of A, whether the point is stable, and the rank of the controllability matrix."""
    numbers_of = {s: sp.Float(v) for s, v in values.items()}
    A = np.array(found.A.xreplace(numbers_of).evalf(), dtype=float)
    B = np.array(found.B.xreplace(numbers_of).evalf(), dtype=float).reshape(A.shape[0], -1)
    eigenvalues = np.linalg.eigvals(A)
    eigenvalues = eigenvalues[np.argsort(-eigenvalues.real, kind="stable")]
    tolerance = 1e-9 * max(1.0, float(np.max(np.abs(A))))
    largest = float(eigenvalues.real.max()) if eigenvalues.size else 0.0
    if largest > tolerance:
        stability = "unstable: an eigenvalue has a positive real part"
    elif largest < -tolerance:
        stability = "asymptotically stable: every eigenvalue has a negative real part"
    else:
        stability = ("not asymptotically stable: an eigenvalue is on the imaginary axis (the linearization does not "
                     "decide whether the nonlinear system is stable there)")
    blocks, block = [], B
    for _ in range(A.shape[0]):
        blocks.append(block)
        block = A @ block
    controllability = np.hstack(blocks) if B.size else np.zeros((A.shape[0], 0))
    rank = int(np.linalg.matrix_rank(controllability, tol=1e-9 * max(1.0, float(np.max(np.abs(controllability), initial=0)))))
    return Numbers(A, B, eigenvalues, stability, rank, values)


def _number_text(z: complex) -> str:
    if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
        return f"{z.real:.6g}"
    return f"{z.real:.6g} {'+' if z.imag > 0 else '-'} {abs(z.imag):.6g}i"


def _numbers_text(numeric: Numbers) -> list[str]:
    from lagrangegen.emit.text import wrapped

    shown = ", ".join(f"{s.name} = {v:g}" for s, v in numeric.values.items()) or "none"
    n2 = numeric.A.shape[0]
    lines = [""] + wrapped(f"At the parameters' values ({shown}):")
    for symbol, M in (("A", numeric.A), ("B", numeric.B)):
        lines.append(f"  {symbol} =")
        lines += ["    [" + "  ".join(f"{x:11.5g}" for x in row) + "]" for row in M] if M.size else ["    (empty)"]
    lines += wrapped(f"  eigenvalues of A: {', '.join(_number_text(z) for z in numeric.eigenvalues)}")
    lines += wrapped(f"  the point is {numeric.stability}")
    lines.append(f"  controllability: rank {numeric.rank} of {n2}"
                 + (" (controllable)" if numeric.rank == n2 else " (not controllable from the inputs)"))
    return lines


def _entries(M: sp.Matrix):
    return [(i + 1, j + 1, M[i, j]) for i in range(M.shape[0]) for j in range(M.shape[1]) if M[i, j] != 0]


def linearization_text(equations: Equations, found: Linearization, numeric: Numbers | None = None) -> str:
    from lagrangegen.emit.text import to_text, wrapped

    model = equations.model
    A, B, point, drift = found.A, found.B, found.point, found.drift
    state = [*(q.name for q in found.coordinates), *(q.name + "'" for q in found.coordinates)]
    at = ", ".join(f"{s.name} = {to_text(v)}" for s, v in point.items())
    inputs = ", ".join(u.symbol.name for u in model.inputs)
    lines = [f"{model.name} linearized at {at}:", ""]
    if model.constraints:
        lines += [f"  In the independent coordinates ({', '.join(q.name for q in found.coordinates)}), on the "
                  "constraints (the others assembled there), at the parameters' defaults.", ""]
    if any(e != 0 for e in drift):
        lines += ["  The point is not an equilibrium: there f(x0, u0) = f0 is not zero (the residual below), and",
                  "  the model is affine, about the point x0, u0:", "",
                  f"  dx/dt = f0 + A (x - x0) + B (u - u0),  x = ({', '.join(state)}), u = ({inputs})", "",
                  f"f0 ({len(drift)}), its nonzero entries:"]
        lines += [t for i, _, e in _entries(drift) for t in wrapped(f"  f0_{i} = {to_text(e)}")]
    else:
        lines += [f"  dx/dt = A x + B u,  x = ({', '.join(state)}), u = ({inputs})"]
    for symbol, M in (("A", A), ("B", B)):
        lines += ["", f"{symbol} ({M.shape[0]} x {M.shape[1]}), its nonzero entries:"]
        lines += [t for i, j, e in _entries(M) for t in wrapped(f"  {symbol}{i},{j} = {to_text(e)}")] or ["  all zero"]
    if numeric is not None:
        lines += _numbers_text(numeric)
    return "\n".join(lines) + "\n"


def linearization_latex(equations: Equations, found: Linearization, numeric: Numbers | None = None) -> str:
    from lagrangegen.emit.latex import _latex_name, _Printer, _row_lines

    model = equations.model
    A, B, point, drift = found.A, found.B, found.point, found.drift
    names = {s: _latex_name(s.name) for s in (*model.coordinates, *(p.symbol for p in model.parameters),
                                            *(u.symbol for u in model.inputs))}
    printer = _Printer(names)
    at = ", ".join(f"{printer.doprint(s) if s in names else s.name} = {printer.doprint(v)}" for s, v in point.items()
                   if s in names)
    coordinates = [printer.doprint(q) for q in found.coordinates]
    state = ", ".join(coordinates + [rf"\dot{{{c}}}" for c in coordinates])
    out = [f"% {model.name}: x' = A x + B u linearized at the point below (lagrangegen linearize).",
           rf"\noindent Linearized at ${at}$, $x = ({state})$"
           + (" (the independent coordinates, on the constraints, at the parameters' defaults):" if model.constraints
              else ":")]
    matrices = [("A", A), ("B", B)]
    if any(e != 0 for e in drift):
        out.append(r"The point is not an equilibrium: $\dot{x} = f_0 + A\,(x - x_0) + B\,(u - u_0)$ with the "
                   r"residual $f_0 = f(x_0, u_0) \neq 0$:")
        matrices.insert(0, ("F_0", drift))
    for symbol, M in matrices:
        label = (lambda i, j: rf"f_{{0,{i}}}") if symbol == "F_0" else (lambda i, j: rf"{symbol.lower()}_{{{i},{j}}}")
        rows = [(label(i, j), e) for i, j, e in _entries(M)]
        out.append(r"\begin{align*}")
        body = []
        for label, e in rows:
            lines = _row_lines(printer, label, e)
            body.append(f"{label} &= " + " \\\\\n&\\quad ".join(lines))
        out.append(" \\\\\n".join(body) if body else f"{symbol} &= 0")
        out.append(r"\end{align*}")
    if numeric is not None:
        n2 = numeric.A.shape[0]
        eigenvalues = ", ".join(_number_text(z).replace("i", r"\,i") for z in numeric.eigenvalues)
        out.append(rf"\noindent At the parameters' values, the eigenvalues of $A$ are ${eigenvalues}$: the point is "
                   f"{numeric.stability}. The controllability matrix has rank {numeric.rank} of {n2}"
                   + (" (controllable)." if numeric.rank == n2 else " (not controllable from the inputs)."))
    return "\n".join(out) + "\n"
