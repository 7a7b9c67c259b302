"""`lagrangegen linearize SPEC --at ...`: A and B of x' = f(x, u), x = (q, q'), about a point,
symbolically in the parameters, for systems small enough to read (the expanded formulation, at
most steps.MAX_COORDINATES coordinates): the cart-pole about upright as a textbook has it.

f = (q', D^-1 (B u - C q' - G - F)); at the point the entries are rational in the parameters,
brought to lowest terms entry by entry (`cancel`, `factor`), never `simplify`. A point that is not
an equilibrium has a drift f(x0, u0) != 0: it is said, and the affine model printed with it.
"""

from __future__ import annotations

import sympy as sp

from lagrangegen.derive import Equations
from lagrangegen.emit.steps import MAX_COORDINATES
from lagrangegen.errors import SpecError
from lagrangegen.simulate import Names, assignments, parsed

TIDY_UP_TO_OPERATIONS = 400


def linearized(equations: Equations, at: str, inputs: str = "") -> tuple[sp.Matrix, sp.Matrix, dict, sp.Matrix]:
    """(A, B, the point, the drift f(x0, u0)) about `at` ("theta=pi, x=0": coordinates and rates,
    others 0) and the inputs `inputs` ("force=0", others 0)."""
    model = equations.model
    n = len(model.coordinates)
    if equations.formulation != "expanded" or n > MAX_COORDINATES:
        raise SpecError(None, f"linearize shows A and B of systems of at most {MAX_COORDINATES} coordinates in "
                              f"the expanded form; {model.name} has {n} coordinates (its generated Python and C "
                              "give them as numbers at any state: linearize(q, qd, u))")
    names = Names(model, None, False, "--at")
    point = {s: sp.Integer(0) for s in (*model.coordinates, *model.velocities)}
    slots = {q.name: q for q in model.coordinates} | {q.name + "'": v for q, v in zip(model.coordinates, model.velocities)}
    for name, text, where in assignments(at, "--at"):
        if name not in slots:
            raise SpecError(where, f"--at: {name!r} is neither a coordinate nor one's rate (q or q')")
        point[slots[name]] = parsed(text, where, names)
    u = [i.symbol for i in model.inputs]
    by_name = {s.name: s for s in u}
    for name, text, where in assignments(inputs, "--input"):
        if name not in by_name:
            raise SpecError(where, f"--input: {name!r} is not an input (they are: {', '.join(by_name) or 'none'})")
        point[by_name[name]] = parsed(text, where, Names(model, None, False, "--input"))
    point.update({s: sp.Integer(0) for s in u if s not in point})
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
    tidy = lambda e: sp.factor(sp.cancel(e)) if sp.count_ops(e) <= TIDY_UP_TO_OPERATIONS else e
    drift = sp.Matrix.vstack(qd.xreplace(point), acceleration)
    return A.applyfunc(tidy), B.applyfunc(tidy), point, drift.applyfunc(tidy)


def _entries(M: sp.Matrix):
    return [(i + 1, j + 1, M[i, j]) for i in range(M.shape[0]) for j in range(M.shape[1]) if M[i, j] != 0]


def linearization_text(equations: Equations, A, B, point: dict, drift: sp.Matrix) -> str:
    from lagrangegen.emit.text import to_text, wrapped

    model = equations.model
    state = [*(q.name for q in model.coordinates), *(q.name + "'" for q in model.coordinates)]
    at = ", ".join(f"{s.name} = {to_text(v)}" for s, v in point.items())
    inputs = ", ".join(u.symbol.name for u in model.inputs)
    lines = [f"{model.name} linearized at {at}:", ""]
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
    return "\n".join(lines) + "\n"


def linearization_latex(equations: Equations, A, B, point: dict, drift: sp.Matrix) -> str:
    from lagrangegen.emit.latex import _latex_name, _Printer, _row_lines

    model = equations.model
    names = {s: _latex_name(s.name) for s in (*model.coordinates, *(p.symbol for p in model.parameters),
                                            *(u.symbol for u in model.inputs))}
    printer = _Printer(names)
    at = ", ".join(f"{printer.doprint(s) if s in names else s.name} = {printer.doprint(v)}" for s, v in point.items()
                   if s in names)
    out = [f"% {model.name}: x' = A x + B u linearized at the point below (lagrangegen linearize).",
           rf"\noindent Linearized at ${at}$, $x = (q, \dot{{q}})$:"]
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
    return "\n".join(out) + "\n"
