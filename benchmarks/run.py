"""Speed of lagrangegen, measured next to references in the same run on this machine.

    python benchmarks/run.py [--quick] [--no-pinocchio-cpp] [--people] [--identification] [--constraints]
                             [--floating] [--general] [--codegen] [--targets] [--hostile]

prints, for planar nR arms (n = 2..8), the PUMA 560 (numeric, and with all ten inertial
parameters of every link symbolic), the Panda, four URDF robots of example-robot-data (UR5,
xArm7, the Allegro hand and Baxter, read from their files; mimic joints as joints of their own,
which Pinocchio's C++ model here cannot mimic) and random DH chains of 12, 20 and 30 joints:
  1. `lagrangegen derive --format c` end to end (a new process: start-up included) and its peak
     memory, next to sympy.physics.mechanics' LagrangesMethod and KanesMethod deriving the same
     system (mass matrix and forcing), each in a new process with a time limit (the arms and the
     PUMA and Panda: mechanics reads no URDF, and takes past the limit for the long chains);
  2. operation counts (arithmetic, and function calls) of the generated D, C, G after CSE;
  3. the generated C per call (D + C + G as three calls and as the one call DCG; forward
     dynamics) and gcc's time for it, gcc -O2, next to Pinocchio's C++
     (crba + computeCoriolisMatrix + computeGeneralizedGravity; aba), g++ -O2 from the headers of
     the `pin` wheel (Eigen from `pip install cmeel-eigen`), on the same models and states;
  4. the generated Python per call, one state and per state in a batch of 10,000, next to
     Pinocchio's Python bindings;
  5. for people (`--people`: this section alone): wall time and peak memory of `derive` (text,
     LaTeX) and `check` for the 2R arm, the PUMA, the Panda and the 12- and 30-joint chains, and
     the start-up of the command (--version, --help, the 2R arm with and without the cache)
     next to the interpreter's own and KanesMethod's for the 2R arm;
  6. identification and derivatives (`--identification`: this section alone): `derive --format c`
     end to end, the operations of inverse dynamics (Newton-Euler), the regressor and the
     inverse dynamics' derivatives, and the generated C per call of inverse dynamics, the regressor
     and linearize next to Pinocchio's C++ rnea, computeJointTorqueRegressor and
     computeABADerivatives;
  7. constrained mechanisms (`--constraints`: this section alone): the four-bar, the slider-crank,
     the five-bar and the Delta-like robot of specs/: `derive --format c` end to end, and the
     generated C constrained_dynamics per call at states on the constraints, next to Pinocchio's
     C++ constraintDynamics (3-D point constraints, g++ -O2) on the same mechanisms and states,
     and next to a numpy KKT solve of our own D, C, G, A and bias (for the slider-crank, in
     absolute coordinates, which Pinocchio's joints do not express);
  8. floating base (`--floating`: this section alone): Solo12, ANYmal, HyQ and the Talos humanoid
     on a free-flyer: `derive --format c` end to end, gcc -O2's time, and the generated C per call
     of D + nonlinear_effects, forward_dynamics and centroidal_map next to Pinocchio's C++ crba +
     nonLinearEffects, aba and computeCentroidalMap (g++ -O2), on the same models and states;
  9. general chains (`--general`: this section alone): DH chains of 12 and 30 joints with twists
     of any angle, motors and full inertias: `derive --format c` end to end with all functions and
     with --functions D,C,G,DCG,forward_dynamics, gcc's time, and the C per call of D + C + G and
     forward dynamics (which says whether the articulated-body recursion was taken) next to
     Pinocchio's C++;
 10. against Pinocchio's own code generation (`--codegen`: this section alone; minutes and
     gigabytes of g++): the UR5, the Panda and the xArm7 (7 joints) of example-robot-data, their
     URDFs without <dynamics> and <mimic>: our C's inverse dynamics, D and forward dynamics next to
     CppADCodeGen's rnea, crba and aba (Pinocchio's CodeGenRNEA, CodeGenCRBA, CodeGenABA), both
     compiled gcc -O2 (Pinocchio's default is -Ofast), on the same models and states.
 11. the other targets (`--targets`: this section alone): on the robots of section 10, the C++
     (`--format cpp`, doubles, g++ -O2) next to our C (gcc -O2): inverse dynamics, D and forward
     dynamics per call; the CasADi forward dynamics (`--format casadi`): its graph's instructions
     next to our C's operations, and compiled from CasADi's own C code generation (gcc -O2) per
     call next to adam-robotics' CasADi `aba` (a floating-base algorithm: its base at H = I with
     zero velocity; it returns the base's acceleration too) generated and compiled the same way
     (`pip install adam-robotics liecasadi`).
 12. small hostile inputs (`--hostile`: this section alone): `derive` in every format (text,
     LaTeX, Python, C; a new process, --no-cache) of planar arms of explicit bodies in relative
     angles (10 and 64 links) and in absolute ones (16 and 64), and of one body turned by 300
     elementary rotations (examples.planar_arm, examples.turned_body): wall seconds, peak MiB.
Ratios are ours / reference: below 1 is faster than the reference. `--quick` takes smaller arms,
fewer repetitions and no Pinocchio C++ (whose header-only build takes minutes).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import re
import resource
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

from lagrangegen.examples import (frictionless, pinocchio_model, planar_arm, random_chain_description, robots_folder,
                                  symbolic_puma, turned_body)

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
# sympy.physics.mechanics derives these (and the planar arms) for comparison: the others are
# URDFs, which it cannot read, or chains it takes longer than the time limit for
REFERENCE_DERIVATIONS = ("puma560", "puma560_symbolic", "panda")
PEOPLE = ("planar2r", "puma560", "panda", "chain12", "chain30")  # section 5's systems
IDENTIFICATION = ("puma560", "puma560_nofric", "puma560_symbolic", "rx90", "panda", "ur5", "xarm7", "chain12")  # section 6's
URDF_ROBOTS = [("ur5", "ur_description/urdf/ur5_robot.urdf"), ("xarm7", "xarm_description/urdf/xarm7.urdf"),
               ("allegro", "allegro_hand_description/urdf/allegro_right_hand.urdf"),
               ("baxter", "baxter_description/urdf/baxter.urdf")]


# -- references: sympy.physics.mechanics -------------------------------------------------------

def _mechanics_planar(n: int):
    import sympy as sp
    from sympy.physics import mechanics as me
    q = me.dynamicsymbols(f"q1:{n + 1}")
    m, l, lc, inertia = (sp.symbols(f"{s}1:{n + 1}") for s in ("m", "l", "lc", "I"))
    g = sp.Symbol("g")
    N = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(N, 0)
    frame, joint, bodies = N, origin, []
    for i in range(n):
        link = frame.orientnew(f"L{i}", "Axis", [q[i], frame.z])
        centre = joint.locatenew(f"C{i}", lc[i] * link.x)
        centre.v2pt_theory(joint, N, link)
        body = me.RigidBody(f"B{i}", centre, link, m[i], (me.inertia(link, 0, 0, inertia[i]), centre))
        bodies.append((body, centre, m[i] * g, N.y))
        nxt = joint.locatenew(f"P{i}", l[i] * link.x)
        nxt.v2pt_theory(joint, N, link)
        frame, joint = link, nxt
    return N, origin, q, bodies


class _Values:
    """Reads a DH table's expressions into sympy: parameters as symbols (the parser is ours)."""

    def __init__(self, spec):
        import sympy as sp
        self.symbols = {p.name.text: sp.Symbol(p.name.text) for p in spec.parameters}

    def value(self, name, where):
        return self.symbols[name]

    def time_derivative(self, name, where):
        raise ValueError(name)

    def __call__(self, expr, default=0):
        from lagrangegen.spec.expressions import parse_expression
        return parse_expression(expr, self) if expr is not None else default


def _mechanics_chain(path: Path):
    """The DH chain of a description (revolute joints, motors as rotors), as sympy.physics.mechanics
    bodies with velocities by v2pt_theory."""
    import sympy as sp
    from sympy.physics import mechanics as me
    from lagrangegen.spec import load_spec
    spec = load_spec(path)
    value = _Values(spec)
    links = spec.chain.links
    q = me.dynamicsymbols(f"q1:{len(links) + 1}")
    g = value.symbols.get("g", sp.Symbol("g"))
    N = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(N, 0)
    frame, point, bodies = N, origin, []
    for i, link in enumerate(links):
        theta, a, d, alpha = q[i] + value(link.offset), value(link.a), value(link.d), value(link.alpha)
        if spec.chain.convention == "dh":
            turned = frame.orientnew(f"A{i}", "Axis", [theta, frame.z])
            child = turned.orientnew(f"F{i}", "Axis", [alpha, turned.x])
            nxt = point.locatenew(f"P{i}", d * frame.z + a * turned.x)
            nxt.v2pt_theory(point, N, turned)
        else:
            tilted = frame.orientnew(f"A{i}", "Axis", [alpha, frame.x])
            child = tilted.orientnew(f"F{i}", "Axis", [theta, tilted.z])
            nxt = point.locatenew(f"P{i}", a * frame.x + d * tilted.z)
            nxt.v2pt_theory(point, N, frame)
        com = [value(e) for e in link.com] if link.com else [0, 0, 0]
        centre = nxt.locatenew(f"C{i}", com[0] * child.x + com[1] * child.y + com[2] * child.z)
        centre.v2pt_theory(nxt, N, child)
        entries = [value(e) for e in link.inertia] if link.inertia else [0, 0, 0]
        xx, yy, zz, xy, xz, yz = entries if len(entries) == 6 else entries + [0, 0, 0]
        mass = value(link.mass)
        body = me.RigidBody(f"B{i}", centre, child, mass, (me.inertia(child, xx, yy, zz, xy, yz, xz), centre))
        bodies.append((body, centre, mass * g, N.z))
        if link.motor is not None:  # as in lagrangegen (and Pinocchio's armature): T = Jm (G q')^2 / 2
            rotor = N.orientnew(f"R{i}", "Axis", [value(link.motor.ratio) * q[i], N.z])
            body = me.RigidBody(f"M{i}", origin, rotor, 0, (me.inertia(rotor, 0, 0, value(link.motor.inertia)), origin))
            bodies.append((body, None, 0, N.z))
        frame, point = child, nxt
    return N, origin, q, bodies


def reference_derivation(method: str, system: str) -> None:
    """Run in a new process: derive with sympy.physics.mechanics, print seconds and peak MiB."""
    from sympy.physics import mechanics as me
    start = time.perf_counter()
    N, origin, q, bodies = _mechanics_planar(int(system[6:-1])) if system.startswith("planar") else \
        _mechanics_chain(Path(system))
    rigid = [b for b, *_ in bodies]
    if method == "lagrange":
        for body, centre, weight, up in bodies:
            body.potential_energy = weight * centre.pos_from(origin).dot(up) if centre is not None else 0
        lagrange = me.LagrangesMethod(me.Lagrangian(N, *rigid), q)
        lagrange.form_lagranges_equations()
        lagrange.mass_matrix, lagrange.forcing
    else:
        u = me.dynamicsymbols(f"u1:{len(q) + 1}")
        kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[a.diff() - b for a, b in zip(q, u)])
        loads = [(centre, -weight * up) for _, centre, weight, up in bodies if centre is not None and weight != 0]
        kane.kanes_equations(rigid, loads)
        kane.mass_matrix, kane.forcing
    print("RESULT", time.perf_counter() - start, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def _measured(command: list[str], timeout: float) -> tuple[float | None, float | None]:
    """(wall seconds of the whole process, start-up included, and the peak MiB it prints as
    'RESULT seconds MiB'); None past the time limit, NaN where the command failed (`seconds`
    prints that as "failed": a refused input is no time)."""
    start = time.perf_counter()
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, None
    wall = time.perf_counter() - start
    found = re.search(r"RESULT ([0-9.e+-]+) ([0-9.e+-]+)", result.stdout)
    return (wall, float(found.group(2))) if result.returncode == 0 and found else (math.nan, None)


def our_derivation(spec: Path, folder: Path, timeout: float) -> tuple[float | None, float | None]:
    """`lagrangegen derive SPEC --format c` in a new process, start-up included: wall s, peak MiB."""
    script = ("import sys, time, resource; start = time.perf_counter(); from lagrangegen.cli import main\n"
              "sys.argv = ['lagrangegen'] + sys.argv[1:]\ntry:\n    main()\nexcept SystemExit as e:\n"
              "    assert not e.code, e.code\n"
              "print('RESULT', time.perf_counter() - start, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    return _measured([sys.executable, "-c", script, "derive", str(spec), "--format", "c", "--output",
                      str(folder) + "/", "--no-cache", *_angles(spec)], timeout)


def _angles(spec: Path) -> list[str]:
    """A URDF's right angles are written out as the nearest doubles (right_angles_written_out),
    which Pinocchio reads: ours reads them as exact (--right-angles), the same robot to 1e-16."""
    return ["--right-angles"] if Path(spec).suffix == ".urdf" else []


def our_command(arguments: list[str], timeout: float) -> tuple[float | None, float | None]:
    """`lagrangegen ARGUMENTS` in a new process (exit 0 or 1, check's): wall s, peak MiB."""
    script = ("import sys, resource; from lagrangegen.launch import main\n"
              "sys.argv = ['lagrangegen'] + sys.argv[1:]\ntry:\n    main()\nexcept SystemExit as e:\n"
              "    assert e.code in (None, 0, 1), e.code\n"
              "print('RESULT 0', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    return _measured([sys.executable, "-c", script, *arguments], timeout)


def fastest_start(command: list[str], environment: dict, runs: int) -> float:
    """The shortest wall time of `runs` runs of a command in a new process."""
    best = float("inf")
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, env=environment, check=False)
        best = min(best, time.perf_counter() - start)
    return best


def for_people(systems: list[tuple[str, Path]], work: Path, quick: bool) -> None:
    """Section 5: text, LaTeX and check at every size, and the start-up of a small derivation."""
    print("\n== 5. For people: derive (text, LaTeX) and check, each in a new process, no cache ==")
    print(f"{'system':17} {'text [s]':>8} {'[MiB]':>6} {'LaTeX [s]':>9} {'[MiB]':>6} {'check [s]':>9} {'[MiB]':>6}")
    for label, path in systems:
        row = f"{label:17}"
        for arguments in (["derive", str(path)], ["derive", str(path), "--format", "latex"], ["check", str(path)]):
            wall, peak = our_command(arguments + ["--no-cache"], 600)
            row += f" {seconds(wall, 600):>8} {peak or float('nan'):6.0f}" if arguments[0] == "derive" and len(
                arguments) == 2 else f" {seconds(wall, 600):>9} {peak or float('nan'):6.0f}"
        print(row, flush=True)
    import os
    import shutil
    environment = dict(os.environ, LAGRANGEGEN_CACHE_DIR=str(work / "cache"))
    executable = shutil.which("lagrangegen") or str(Path(sysconfig.get_path("scripts")) / "lagrangegen")
    arm = str(SPECS / "two_link_planar.yaml")
    subprocess.run([executable, "derive", arm], capture_output=True, env=environment, check=False)  # fills the cache
    runs = 3 if quick else 7
    interpreter = fastest_start([sys.executable, "-c", "pass"], environment, runs)
    kane, _ = _measured([sys.executable, __file__, "--reference", "kane", "planar2r"], 60)
    print("\n   start-up, the planar 2R arm (fastest of", runs, "runs, a new process each)       [s]  above Python's own")
    for what, command in (("python -c pass", [sys.executable, "-c", "pass"]),
                          ("lagrangegen --version", [executable, "--version"]),
                          ("lagrangegen --help", [executable, "--help"]),
                          ("derive 2R, cached", [executable, "derive", arm]),
                          ("derive 2R, --no-cache", [executable, "derive", arm, "--no-cache"])):
        wall = interpreter if what.startswith("python") else fastest_start(command, environment, runs)
        print(f"   {what:62} {wall:6.3f} {wall - interpreter:7.3f}")
    print(f"   {'sympy.physics.mechanics KanesMethod, 2R (one run)':62} {kane or float('nan'):6.3f}"
          f" {(kane or float('nan')) - interpreter:7.3f}")


# -- generated and Pinocchio code per call -----------------------------------------------------

# The start of every C harness: the generated header, a clock, the states read from a file
# (count, nq, nv, then q and v of each: v is q' but for a free-flyer), zero inputs and the default
# parameters.
HARNESS_START = """
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "{name}.h"
static double now(void) {{ struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }}
int main(int argc, char **argv) {{
    enum {{ MAX = 1024 }};
    static double q[MAX][{NAME}_NQ], qd[MAX][{NAME}_NV], u[{NAME}_NU + 1];
    double sink = 0.0;
    int count, nq, nv, repeat = argc > 2 ? atoi(argv[2]) : 0;
    FILE *f = fopen(argv[1], "r");
    if (!f || fscanf(f, "%d %d %d", &count, &nq, &nv) != 3 || nq != {NAME}_NQ || nv != {NAME}_NV || count > MAX)
        return 2;
    for (int s = 0; s < count; ++s) {{
        for (int i = 0; i < nq; ++i) if (fscanf(f, "%lf", &q[s][i]) != 1) return 2;
        for (int i = 0; i < nv; ++i) if (fscanf(f, "%lf", &qd[s][i]) != 1) return 2; }}
    fclose(f);
    for (int i = 0; i <= {NAME}_NU; ++i) u[i] = 0.0;
    {name}_params p;
    {name}_default_params(&p);
"""

# Section 3: D + C + G as three calls, forward dynamics, and DCG, per call.
HARNESS = HARNESS_START + """
    double D[{NAME}_NQ * {NAME}_NQ], C[{NAME}_NQ * {NAME}_NQ], G[{NAME}_NQ], qdd[{NAME}_NQ];
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_D(q[s], &p, D); {name}_C(q[s], qd[s], &p, C); {name}_G(q[s], &p, G);
        sink += D[0] + C[1] + G[0]; }}
    double t1 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_forward_dynamics(q[s], qd[s], u, &p, qdd); sink += qdd[0]; }}
    double t2 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_DCG(q[s], qd[s], &p, D, C, G); sink += D[0] + C[1] + G[0]; }}
    double t3 = now(), calls = (double)repeat * count;
    printf("%.6e %.6e %.6e %g\\n", (t1 - t0) / calls, (t2 - t1) / calls, (t3 - t2) / calls, sink);
    return 0;
}}
"""

# Section 7: the constrained accelerations and multipliers, per call (zero inputs, t = 0).
CONSTRAINED_HARNESS = HARNESS_START + """
    static double qdd[{NAME}_NQ], lambda[{NAME}_NC];
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        sink += {name}_constrained_dynamics(q[s], qd[s], u, 0.0, &p, qdd, lambda) + qdd[0] + lambda[0]; }}
    double t1 = now(), calls = (double)repeat * count;
    printf("%.6e %g\\n", (t1 - t0) / calls, sink);
    return 0;
}}
"""
CONSTRAINED = ("four_bar", "slider_crank", "five_bar", "delta")  # section 7's, from specs/

# Section 8: a robot on a free-flyer: D + nonlinear effects, forward dynamics, the centroidal map.
FLOATING_HARNESS = HARNESS_START + """
    static double D[{NAME}_NV * {NAME}_NV], h[{NAME}_NV], qdd[{NAME}_NV], AG[6 * {NAME}_NV];
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_D(q[s], &p, D); {name}_nonlinear_effects(q[s], qd[s], &p, h); sink += D[0] + h[0]; }}
    double t1 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        sink += {name}_forward_dynamics(q[s], qd[s], u, &p, qdd) + qdd[0]; }}
    double t2 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_centroidal_map(q[s], &p, AG); sink += AG[0]; }}
    double t3 = now(), calls = (double)repeat * count;
    printf("%.6e %.6e %.6e %g\\n", (t1 - t0) / calls, (t2 - t1) / calls, (t3 - t2) / calls, sink);
    return 0;
}}
"""
# Section 8's robots of example-robot-data: three quadrupeds and a humanoid of 32 joints.
FLOATING = [("solo12", "solo_description/robots/solo12.urdf"),
            ("anymal", "anymal_b_simple_description/robots/anymal.urdf"),
            ("hyq", "hyq_description/robots/hyq_no_sensors.urdf"), ("talos", "talos_data/robots/talos_reduced.urdf")]

# Section 10: inverse dynamics, D and forward dynamics per call, as Pinocchio's generated code
# computes rnea, crba and aba (a = the next state's v; u = 0).
CODEGEN_HARNESS = HARNESS_START + """
    static double tau[{NAME}_NV], D[{NAME}_NV * {NAME}_NV], qdd[{NAME}_NV];
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_inverse_dynamics(q[s], qd[s], qd[(s + 1) % count], &p, tau); sink += tau[0]; }}
    double t1 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_D(q[s], &p, D); sink += D[0]; }}
    double t2 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_forward_dynamics(q[s], qd[s], u, &p, qdd); sink += qdd[0]; }}
    double t3 = now(), calls = (double)repeat * count;
    printf("%.6e %.6e %.6e %g\\n", (t1 - t0) / calls, (t2 - t1) / calls, (t3 - t2) / calls, sink);
    return 0;
}}
"""
# Section 10's robots: URDFs without <dynamics> (rnea computes no friction) nor <mimic> (its
# generated code would take the mimicked joints as joints of their own, and so do we here).
CODEGEN_ROBOTS = [("ur5", "ur_description/urdf/ur5_robot.urdf"), ("panda", "panda_description/urdf/panda.urdf"),
                  ("xarm7", "xarm_description/urdf/xarm7.urdf")]

# Section 6: inverse dynamics, the regressor and linearize, per call (qdd of a state: the next
# state's qd, as the Pinocchio timing takes it).
IDENTIFICATION_HARNESS = HARNESS_START + """
    static double tau[{NAME}_NQ], Y[{NAME}_NQ * {NAME}_NPI], A[4 * {NAME}_NQ * {NAME}_NQ];
    static double B[2 * {NAME}_NQ * ({NAME}_NU + 1)];
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_inverse_dynamics(q[s], qd[s], qd[(s + 1) % count], &p, tau); sink += tau[0]; }}
    double t1 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_regressor(q[s], qd[s], qd[(s + 1) % count], &p, Y); sink += Y[0]; }}
    double t2 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        sink += {name}_linearize(q[s], qd[s], u, &p, A, B) + A[0]; }}
    double t3 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {name}_inverse_dynamics_derivatives(q[s], qd[s], qd[(s + 1) % count], &p, A, A + {NAME}_NQ * {NAME}_NQ);
        sink += A[1]; }}
    double t4 = now(), calls = (double)repeat * count;
    printf("%.6e %.6e %.6e %.6e %g\\n", (t1 - t0) / calls, (t2 - t1) / calls, (t3 - t2) / calls, (t4 - t3) / calls, sink);
    return 0;
}}
"""


def harness_times(harness: str, name: str, folder: Path, states: Path, repeat: int, timeout: float,
                  native: bool = False):
    """(the times per call the harness printed, the seconds gcc took); None if gcc takes over
    `timeout`. `native`: compiled for this machine's processor (-march=native)."""
    source = folder / "harness.c"
    source.write_text(harness.format(name=name, NAME=name.upper()))
    binary = folder / ("harness_native" if native else "harness")
    start = time.perf_counter()
    try:
        subprocess.run(["gcc", "-std=c99", "-O2", *(["-march=native"] if native else []), "-D_POSIX_C_SOURCE=199309L",
                        "-I", str(folder), str(source),
                        str(folder / f"{name}.c"), "-o", str(binary), "-lm"], check=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    compiled = time.perf_counter() - start
    out = subprocess.run([str(binary), str(states), str(repeat)], capture_output=True, text=True, check=True)
    return [float(x) for x in out.stdout.split()[:-1]], compiled


def identification_times(name: str, folder: Path, states: Path, repeat: int, native: bool = False) -> tuple[float, ...]:
    """Seconds per call of the generated C inverse dynamics, regressor, linearize and inverse
    dynamics derivatives."""
    return tuple(harness_times(IDENTIFICATION_HARNESS, name, folder, states, repeat, 600, native)[0])


def write_states(path: Path, nq: int, count: int = 64, nv: int | None = None) -> None:
    """`count` random states (q, v) in the harnesses' format; with nv = nq - 1 a free-flyer's
    (q[3:7] a unit quaternion)."""
    rng = np.random.default_rng(0)
    nv = nq if nv is None else nv
    lines = [f"{count} {nq} {nv}"]
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, nq)
        if nv != nq:
            q[3:7] /= np.linalg.norm(q[3:7])
        lines.append(" ".join(f"{x:.17g}" for x in np.concatenate([q, rng.uniform(-2, 2, nv)])))
    path.write_text("\n".join(lines) + "\n")


def c_call_times(name: str, folder: Path, states: Path, repeat: int, timeout: float):
    """Seconds per call of D + C + G (three calls), of forward dynamics and of DCG (D, C, G in one
    call), and the seconds gcc took; None if gcc takes over `timeout`."""
    measured = harness_times(HARNESS, name, folder, states, repeat, timeout)
    return None if measured is None else (*measured[0], measured[1])


PINOCCHIO_DEFINES = ["-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
                     "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12", "-DNDEBUG"]


def built_pinocchio_timing(cpp: tuple[subprocess.Popen, Path] | None) -> Path | None:
    """The binary of build_pinocchio_timing once g++ has finished, or None (not started, or it
    failed: then said so)."""
    if cpp is None:
        return None
    process, binary = cpp
    _, error = process.communicate()
    if process.returncode == 0:
        return binary
    print("(Pinocchio C++ did not build: " + error.strip().splitlines()[-1] + ")" if error else "")
    return None


def build_pinocchio_timing(folder: Path, native: bool = False) -> tuple[subprocess.Popen, Path] | None:
    """Start g++ -O2 on benchmarks/pinocchio_timing.cpp (header-only Pinocchio takes minutes);
    `native`: with -march=native, as section 6 compiles our C a second time."""
    binary = folder / ("pinocchio_timing_native" if native else "pinocchio_timing")
    build = _pinocchio_build("pinocchio_timing.cpp", binary, native)
    return None if build is None else (build, binary)


def _pinocchio_build(source: str, binary: Path, native: bool, flags=()) -> subprocess.Popen | None:
    """g++ -O2 of benchmarks/SOURCE against the `pin` wheel's headers, started (None: no headers).
    Eigen from the wheels' prefix (cmeel-eigen), else the system's (libeigen3-dev): recent
    eigenpy wheels no longer bring cmeel-eigen."""
    prefix = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "include"
    eigen = next((folder for folder in (prefix / "eigen3", Path("/usr/include/eigen3")) if folder.is_dir()), None)
    if not (prefix / "pinocchio").is_dir() or eigen is None:
        print(f"(Pinocchio C++ not built: {'Eigen' if eigen is None else 'the pin wheel'}'s headers are missing)")
        return None
    command = ["g++", "-O2", *(["-march=native"] if native else []), "-std=c++17", *PINOCCHIO_DEFINES, *flags,
               "-I", str(prefix), "-I", str(eigen), str(ROOT / "benchmarks" / source), "-o", str(binary)]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def write_pinocchio_model(model, path: Path) -> None:
    """A Pinocchio model of revolute and prismatic joints (the DH chains of lagrangegen.examples,
    or a URDF as pin.buildModelFromUrdf reads it) in pinocchio_timing's format."""
    lines = []
    for i in range(1, model.njoints):
        placement, inertia, joint = model.jointPlacements[i], model.inertias[i], model.joints[i]
        kind, axis = _kind_and_axis(joint)
        numbers = [*axis, *placement.rotation.ravel(), *placement.translation, inertia.mass, *inertia.lever,
                   *inertia.inertia.ravel(), model.armature[joint.idx_v]]
        lines.append(f"{kind} {model.parents[i]} " + " ".join(f"{x:.17g}" for x in numbers))
    path.write_text("\n".join(lines) + "\n")


def _kind_and_axis(joint) -> tuple[str, list[float]]:
    """("R" or "P", the axis in joint axes) of a one-degree-of-freedom Pinocchio joint (a
    continuous joint, RUBX..Z in Pinocchio, turns as a revolute one)."""
    name = joint.shortname()
    if name == "JointModelFreeFlyer":
        return "F", [0.0, 0.0, 0.0]
    if name in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        return name[10], list(joint.extract().axis)
    letter = name[-1]
    kind = "P" if name.startswith("JointModelP") else "R"
    if letter not in "XYZ" or not (name.startswith(("JointModelR", "JointModelP"))):
        raise ValueError(f"pinocchio_timing has no joint like {name}")
    return kind, [float(letter == c) for c in "XYZ"]


def right_angles_written_out(urdf: str) -> str:
    """The URDF with each rpy angle lagrangegen reads as a right angle written as the nearest
    double, so that Pinocchio's C++ model is the same robot."""
    from lagrangegen.spec.urdf import right_angle

    def rewritten(match):
        angles = [right_angle(a) for a in match.group(1).split()]
        return 'rpy="' + " ".join(repr(int(a.split("*")[0]) * np.pi / 2) if "pi" in a else a for a in angles) + '"'
    return re.sub(r'rpy="([^"]*)"', rewritten, urdf)


def pinocchio_reference(path: Path):
    """Pinocchio's model of a benchmark system: its own URDF parser for a URDF, else built from
    the DH table (symbolic parameters at their defaults)."""
    import pinocchio as pin
    if path.suffix == ".urdf":
        return pin.buildModelFromUrdf(str(path))
    return pinocchio_model(path)


def per_call(function, repeat: int) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        function()
    return (time.perf_counter() - start) / repeat


def operation_counts(spec: Path) -> dict[str, tuple[int, int]]:
    """(arithmetic operations, function calls) of each generated function, as `derive` makes it."""
    from lagrangegen.derivation import derive_for_code
    from lagrangegen.emit.code import CodeNames, routines
    from lagrangegen.spec import load_spec
    equations = derive_for_code(load_spec(spec, right_angles=Path(spec).suffix == ".urdf"))
    return {r.name: r.operation_counts() for r in routines(equations, CodeNames(equations))}


# -- the report --------------------------------------------------------------------------------

def ratio(ours, reference) -> str:
    return f"{ours / reference:6.2f}" if ours and reference else "   n/a"


def seconds(value, limit) -> str:
    return f"  >{limit:5.0f}" if value is None else "  failed" if math.isnan(value) else f"{value:8.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller arms, fewer repetitions, no Pinocchio C++")
    parser.add_argument("--no-pinocchio-cpp", action="store_true", help="skip Pinocchio's C++ (minutes to build)")
    parser.add_argument("--people", action="store_true", help="only section 5 (text, LaTeX, check, start-up)")
    parser.add_argument("--identification", action="store_true",
                        help="only section 6 (inverse dynamics, regressor, linearize; builds Pinocchio's C++)")
    parser.add_argument("--constraints", action="store_true",
                        help="only section 7 (constrained mechanisms; builds Pinocchio's C++ constraintDynamics)")
    parser.add_argument("--floating", action="store_true",
                        help="only section 8 (robots on a free-flyer; builds Pinocchio's C++ crba, aba, centroidal map)")
    parser.add_argument("--general", action="store_true",
                        help="only section 9 (general chains of 12 and 30 joints; builds Pinocchio's C++ crba, aba)")
    parser.add_argument("--codegen", action="store_true",
                        help="only section 10 (against Pinocchio's generated code; minutes and gigabytes of g++)")
    parser.add_argument("--targets", action="store_true",
                        help="only section 11 (C++ against our C; CasADi against adam-robotics)")
    parser.add_argument("--hostile", action="store_true",
                        help="only section 12 (derive in every format of small hostile descriptions)")
    parser.add_argument("--reference", nargs=2, metavar=("METHOD", "SYSTEM"), help=argparse.SUPPRESS)
    options = parser.parse_args()
    if options.reference:
        return reference_derivation(*options.reference)
    work = Path(tempfile.mkdtemp(prefix="lagrangegen-bench-"))
    if options.general:
        return general_chains(work, options.quick)
    if options.hostile:
        return hostile(work, options.quick)
    if options.codegen:
        return against_generated_code(work, options.quick)
    if options.targets:
        return other_targets(work, options.quick)
    if options.constraints:
        return constrained(work, options.quick)
    if options.floating:
        return floating(work, options.quick)
    limit = 30 if options.quick else 120  # seconds for each reference derivation
    cpp = None if options.quick or options.no_pinocchio_cpp or options.people else build_pinocchio_timing(work)
    cpp_native = None if cpp is None else build_pinocchio_timing(work, native=True)  # (section 6)

    systems = []  # (label, description)
    for n in range(2, 5 if options.quick else 9):
        path = work / f"planar{n}r.yaml"
        path.write_text(planar_arm(n))
        systems.append((f"planar{n}r", path))
    symbolic = work / "puma560_symbolic.yaml"
    symbolic.write_text(symbolic_puma(SPECS / "puma560.yaml"))
    systems += [("puma560", SPECS / "puma560.yaml"), ("puma560_symbolic", symbolic), ("panda", SPECS / "panda.yaml")]
    if options.identification:  # the RX-90 in its 78 symbolic standard parameters: SYMORO's benchmark
        systems.append(("rx90", SPECS / "rx90.yaml"))
        frictionless_puma = work / "puma560_frictionless.yaml"  # rnea computes no friction
        frictionless_puma.write_text(frictionless(SPECS / "puma560.yaml"))
        systems.append(("puma560_nofric", frictionless_puma))
    robots = robots_folder()
    for label, robot in ([] if robots is None else URDF_ROBOTS):
        path = work / f"{label}.urdf"  # mimic joints as joints of their own: Pinocchio's C++ model reads no mimic
        path.write_text(right_angles_written_out(re.sub(r"<mimic[^>]*/>", "", (robots / robot).read_text())))
        systems.append((label, path))
    for n in (12,) if options.quick else (12, 20, 30):
        path = work / f"chain{n}.yaml"
        path.write_text(random_chain_description(n, "dh", links=n).replace("name: random_chain", f"name: chain{n}"))
        systems.append((f"chain{n}", path))

    if options.people:
        return for_people([(label, path) for label, path in systems if label in PEOPLE], work, options.quick)
    if options.identification:
        return identification([(label, path) for label, path in systems if label in IDENTIFICATION], work,
                               (cpp, cpp_native), options.quick)
    print("== 1. Derivation + C code, end to end, each in a new process (2 cores) ==")
    print(f"{'system':17} {'ours [s]':>8} {'[MiB]':>6} {'Lagrange [s]':>12} {'[MiB]':>6} {'ratio':>6}"
          f" {'Kane [s]':>9} {'[MiB]':>6} {'ratio':>6}")
    for label, path in systems:
        folder = work / label
        folder.mkdir(exist_ok=True)
        ours, peak = our_derivation(path, folder, 600)
        reference = path.stem if label.startswith("planar") else str(path)
        row = f"{label:17} {seconds(ours, 600)} {peak or float('nan'):6.0f}"
        for method in ("lagrange", "kane") if label in REFERENCE_DERIVATIONS or label.startswith("planar") else ():
            wall, memory = _measured([sys.executable, __file__, "--reference", method, reference], limit)
            shown = ratio(ours, wall) if wall or not ours else f"<{ours / limit:5.2f}"
            row += f" {seconds(wall, limit):>12} {memory or float('nan'):6.0f} {shown:>6}"
        print(row, flush=True)
    print(f"(all wall times of a new process, Python start-up and imports included; references past {limit} s"
          " are stopped: the ratio is then below ours / limit)")

    print("\n== 2. Generated code after CSE: arithmetic operations + function calls ==")
    print(f"{'system':17} {'D':>12} {'C':>12} {'G':>12} {'D+C+G':>12} {'DCG':>12} {'forward':>12}")
    for label, path in systems:
        counts = operation_counts(path)
        total = tuple(sum(counts[k][i] for k in "DCG") for i in (0, 1))
        cells = [counts["D"], counts["C"], counts["G"], total, counts["DCG"], counts["forward_dynamics"]]
        print(f"{label:17} " + " ".join(f"{f'{a} + {c}':>12}" for a, c in cells))

    print("\n== 3. Generated C per call (gcc -O2) vs Pinocchio C++ (g++ -O2), same models and states ==")
    import pinocchio as pin
    from lagrangegen.spec import load_spec
    print(f"{'system':17} {'D+C+G [us]':>10} {'DCG [us]':>9} {'fwd [us]':>9} {'pin D+C+G':>10} {'pin aba':>8}"
          f" {'D+C+G/pin':>9} {'DCG/pin':>8} {'fwd/aba':>8} {'gcc [s]':>8}")
    built = built_pinocchio_timing(cpp)
    repeat = 200 if options.quick else 2000
    for label, path in systems:
        folder = work / label
        name = next(folder.glob("*.h")).stem  # the system's name (a URDF's robot name)
        states = folder / "states.txt"
        nq = len(load_spec(path).coordinates)
        write_states(states, nq)
        times = c_call_times(name, folder, states, max(repeat // nq, 20), 600)
        if times is None:
            print(f"{label:17} gcc -O2 took more than 600 s")
            continue
        pin_times = (None, None)
        if built is not None and not label.startswith("planar"):
            write_pinocchio_model(pinocchio_reference(path), folder / "model.txt")
            pin_times = _pinocchio_times(built, folder / "model.txt", states, max(repeat // nq, 20))[:2]
        print(f"{label:17} {times[0] * 1e6:10.3f} {times[2] * 1e6:9.3f} {times[1] * 1e6:9.3f} "
              f"{(pin_times[0] or float('nan')) * 1e6:10.3f} {(pin_times[1] or float('nan')) * 1e6:8.3f} "
              f"{ratio(times[0], pin_times[0]):>9} {ratio(times[2], pin_times[0]):>8} {ratio(times[1], pin_times[1]):>8}"
              f" {times[3]:8.1f}", flush=True)
    if built is None:
        print("(Pinocchio C++ not timed: --quick, --no-pinocchio-cpp, or no headers; `pip install pin cmeel-eigen`)")

    print("\n== 4. Generated Python per call vs Pinocchio's Python bindings (crba + Coriolis + gravity) ==")
    print(f"{'system':17} {'one state [us]':>14} {'DCG one':>8} {'batch [us/state]':>16} {'DCG batch':>9}"
          f" {'pin [us]':>9} {'one/pin':>8} {'batch/pin':>9}")
    for label, path in systems:
        if label not in ("planar2r", "puma560", "panda"):
            continue
        module_path = work / label / f"{path.stem}.py"
        subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(path), "--format", "python",
                        "--output", str(module_path), *_angles(path)], check=True)
        spec = importlib.util.spec_from_file_location(path.stem, module_path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        nq = len(module.COORDINATES)
        q, v = np.random.default_rng(0).uniform(-1, 1, (2, nq))
        one = per_call(lambda: (module.D(q), module.C(q, v), module.G(q)), 200 if options.quick else 2000)
        one_dcg = per_call(lambda: module.DCG(q, v), 200 if options.quick else 2000)
        Q, V = np.random.default_rng(1).uniform(-1, 1, (2, 10000, nq))
        batch = per_call(lambda: (module.D(Q), module.C(Q, V), module.G(Q)), 2 if options.quick else 5) / 10000
        batch_dcg = per_call(lambda: module.DCG(Q, V), 2 if options.quick else 5) / 10000
        pin_call = None
        if not label.startswith("planar"):
            model = pinocchio_reference(path)
            data = model.createData()
            pin_call = per_call(lambda: (pin.crba(model, data, q), pin.computeCoriolisMatrix(model, data, q, v),
                                         pin.computeGeneralizedGravity(model, data, q)), 20000)
        print(f"{label:17} {one * 1e6:14.1f} {one_dcg * 1e6:8.1f} {batch * 1e6:16.2f} {batch_dcg * 1e6:9.2f}"
              f" {(pin_call or float('nan')) * 1e6:9.1f} {ratio(one, pin_call):>8} {ratio(batch, pin_call):>9}")
    print("(one/pin and batch/pin: the three calls D, C, G; DCG computes the three in one call)")
    for_people([(label, path) for label, path in systems if label in PEOPLE], work, options.quick)
    identification([(label, path) for label, path in systems if label in IDENTIFICATION], work, (cpp, cpp_native),
                   options.quick)


def constrained(work: Path, quick: bool) -> None:
    """Section 7: the constrained mechanisms of specs/, derived, then their C per call next to
    Pinocchio's C++ constraintDynamics and a numpy KKT solve, at states on the constraints."""
    import importlib.util

    from lagrangegen.examples import pinocchio_mechanism
    print("== 7. Constrained mechanisms: derive --format c, and constrained_dynamics per call ==")
    print(f"{'system':13} {'n':>3} {'c':>3} {'derive C [s]':>12} {'C [us]':>8} {'pin C++ [us]':>12} {'C/pin':>6}"
          f" {'numpy KKT [us]':>14} {'C/KKT':>7}")
    binary = work / "pinocchio_constrained"
    build = _pinocchio_build("pinocchio_constrained.cpp", binary, False, ["-Wno-deprecated-declarations"])
    for label in CONSTRAINED:
        path, folder = SPECS / f"{label}.yaml", work / label
        folder.mkdir()
        seconds_taken, _ = our_derivation(path, folder, 600)
        module_path = folder / f"{label}.py"
        subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(path), "--format", "python", "--output",
                        str(module_path), "--no-cache"], check=True)
        spec = importlib.util.spec_from_file_location(label, module_path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        states = _states_on_the_constraints(module, label, 64)
        lines = [f"{len(states)} {len(module.COORDINATES)} {len(module.COORDINATES)}"] + [" ".join(f"{x:.17g}" for x in (*q, *qd))
                                                                 for q, qd in states]
        (folder / "states.txt").write_text("\n".join(lines) + "\n")
        repeat = 200 if quick else 5000
        ours = harness_times(CONSTRAINED_HARNESS, label, folder, folder / "states.txt", repeat, 600)[0][0]
        kkt = _numpy_kkt_time(module, states, 20 if quick else 200)
        if label != "slider_crank":  # (absolute coordinates: no joints for Pinocchio)
            model, loops, order = pinocchio_mechanism(path)
            write_pinocchio_model(model, folder / "model.txt")
            (folder / "loops.txt").write_text("".join(
                f"{loop.joint1_id} {' '.join(map(repr, loop.joint1_placement.translation))} {loop.joint2_id} "
                f"{' '.join(map(repr, loop.joint2_placement.translation))}\n" for loop in loops))
            inverse = np.argsort(order)  # Pinocchio's order
            (folder / "pin_states.txt").write_text("\n".join(
                [lines[0]] + [" ".join(f"{x:.17g}" for x in (*np.asarray(q)[inverse], *np.asarray(qd)[inverse]))
                              for q, qd in states]) + "\n")
        print(f"{label:13} {len(module.COORDINATES):3} {len(module.CONSTRAINTS):3} {seconds(seconds_taken, 600):>12}"
              f" {ours * 1e6:8.3f}", end="", flush=True)
        pinocchio = _pinocchio_constrained_time(build, binary, folder, repeat) if label != "slider_crank" else None
        print(f" {(pinocchio or float('nan')) * 1e6:12.3f} {ratio(ours, pinocchio):>6} {kkt * 1e6:14.1f}"
              f" {ratio(ours, kkt):>7}", flush=True)
    print("(states: 64 on the constraints, assembled from random guesses, rates projected; Pinocchio with proximal "
          "settings 1e-12, mu 1e-12: a planar loop's z row is redundant in its 3-D point constraint)")


def floating(work: Path, quick: bool) -> None:
    """Section 8: legged robots and a humanoid on a free-flyer (URDFs of example-robot-data):
    derive --format c end to end and gcc's time, then the C per call next to Pinocchio's C++."""
    import pinocchio as pin
    print("== 8. Floating base: derive --format c, gcc -O2, and the C per call vs Pinocchio C++ ==")
    print(f"{'robot':8} {'nv':>3} {'derive C [s]':>12} {'gcc [s]':>8} {'D+nle [us]':>10} {'fwd [us]':>9}"
          f" {'A_G [us]':>9} {'pin crba+nle':>12} {'pin aba':>8} {'pin A_G':>8} {'D+nle/pin':>9} {'fwd/aba':>8}"
          f" {'A_G/pin':>8}")
    robots = robots_folder()
    if robots is None:
        return print("(example-robot-data is not installed)")
    cpp, built, waited = build_pinocchio_timing(work), None, False  # (g++ runs while we derive)
    for label, robot in FLOATING[:1] if quick else FLOATING:
        folder = work / label
        folder.mkdir()
        urdf = folder / f"{label}.urdf"  # right angles as the nearest doubles, which Pinocchio's C++ reads
        urdf.write_text(right_angles_written_out((robots / robot).read_text()))
        description = folder / f"{label}_floating.yaml"
        description.write_text(f"urdf: {urdf.name}\nbase: floating\nright_angles: true\n")
        wall, _ = our_derivation(description, folder, 600)
        name = next(folder.glob("*.h")).stem
        model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        write_states(folder / "states.txt", model.nq, 64, model.nv)
        repeat = 20 if quick else 500
        if not waited:  # (g++ of Pinocchio done before anything is timed: it would slow both)
            built, waited = built_pinocchio_timing(cpp), True
        measured = harness_times(FLOATING_HARNESS, name, folder, folder / "states.txt", repeat, 600)
        if measured is None:
            print(f"{label:8} gcc -O2 took more than 600 s")
            continue
        (ours_dnle, ours_fwd, ours_ag), compiled = measured
        if built is not None:
            write_pinocchio_model(model, folder / "model.txt")
        times = _pinocchio_times(built, folder / "model.txt", folder / "states.txt", repeat)
        reference = (times[6], times[1], times[7])  # crba + nonLinearEffects, aba, computeCentroidalMap
        us = lambda x: (x or float("nan")) * 1e6
        print(f"{label:8} {model.nv:3} {seconds(wall, 600):>12} {compiled:8.1f} {us(ours_dnle):10.3f} {us(ours_fwd):9.3f}"
              f" {us(ours_ag):9.3f} {us(reference[0]):12.3f} {us(reference[1]):8.3f} {us(reference[2]):8.3f}"
              + "".join(f" {ratio(a, b):>{w}}" for a, b, w in zip((ours_dnle, ours_fwd, ours_ag), reference, (9, 8, 8))),
              flush=True)
    print("(64 random states, unit quaternions; derive C: a new process, --no-cache; gcc: -O2 of NAME.c and the "
          "harness; Pinocchio's C++ g++ -O2, its model from its own URDF parser with a JointModelFreeFlyer)")


def hostile(work: Path, quick: bool) -> None:
    """Section 12: `derive` of small hostile descriptions in every format, each in a new process."""
    print("== 12. Small hostile inputs: derive, a new process, --no-cache: wall s (peak MiB) ==")
    formats = ("text", "latex", "python", "c")
    print(f"{'input':24}" + "".join(f"{f:>16}" for f in formats))
    inputs = [("relative10", planar_arm(10)), ("absolute16", planar_arm(16, absolute=True)),
              ("turned300", turned_body(300))]
    if not quick:
        # (in relative angles the com of link 64 is 4,025 characters: past the limit of one
        # expression, refused; 32 links stay within it)
        inputs[1:1] = [("relative32", planar_arm(32))]
        inputs[3:3] = [("absolute64", planar_arm(64, absolute=True))]
    limit = 120 if quick else 600
    for label, description in inputs:
        path = work / f"{label}.yaml"
        path.write_text(description)
        cells = []
        for kind in formats:
            wall, peak = our_command(["derive", str(path), "--format", kind, "--no-cache", "--output",
                                      str(work / f"{label}_{kind}") + "/"], limit)
            cells.append(f"{seconds(wall, limit).strip()} ({peak or float('nan'):.0f})")
        print(f"{label:24}" + "".join(f"{c:>16}" for c in cells), flush=True)
    print(f"(the issue's target: under 10 s each; a time limit of {limit} s)")


def general_chains(work: Path, quick: bool) -> None:
    """Section 9: general serial chains (twists of any angle, revolute and prismatic joints, full
    inertias, motors; examples.random_chain_description(general=True)): derive --format c end to
    end with all functions and with --functions D,C,G,DCG,forward_dynamics, gcc -O2's time of the
    latter, and its C per call (D + C + G, forward dynamics: by the articulated-body algorithm
    where it counts fewer operations) next to Pinocchio's C++ crba + Coriolis + gravity and aba."""
    print("== 9. General chains: derive --format c (all / selected functions), gcc -O2, C per call vs "
          "Pinocchio C++ ==")
    print(f"{'chain':8} {'all [s]':>8} {'[MiB]':>6} {'selected [s]':>12} {'gcc [s]':>8} {'fwd by':>11}"
          f" {'D+C+G [us]':>10} {'fwd [us]':>9} {'pin D+C+G':>10} {'pin aba':>8} {'D+C+G/pin':>9} {'fwd/aba':>8}")
    from lagrangegen.derivation import derive_for_code
    from lagrangegen.emit.code import CodeNames, articulated, routines
    from lagrangegen.spec import load_spec
    from lagrangegen.spec.schema import Name
    cpp, built = build_pinocchio_timing(work), None
    for joints in (12,) if quick else (12, 30):
        folder = work / f"general{joints}"
        folder.mkdir()
        path = folder / f"general{joints}.yaml"
        path.write_text(random_chain_description(joints, "dh", links=joints, general=True)
                        .replace("name: random_chain", f"name: general{joints}"))
        everything, peak = our_derivation(path, work / f"general{joints}_all", 600)
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "from lagrangegen.launch import main; main()", "derive", str(path),
                        "--format", "c", "--output", str(folder) + "/", "--no-cache", "--functions",
                        "D,C,G,DCG,forward_dynamics"], check=True)
        selected = time.perf_counter() - start
        equations = derive_for_code(load_spec(path), functions=(Name("forward_dynamics", None),))
        method = "recursion" if any(articulated(r) for r in routines(equations, CodeNames(equations))) else "factored D"
        write_states(folder / "states.txt", joints)
        repeat = 20 if quick else 200
        times = c_call_times(path.stem, folder, folder / "states.txt", repeat, 600)
        if built is None:
            built = built_pinocchio_timing(cpp)
        pin_times = (None, None)
        if built is not None:
            write_pinocchio_model(pinocchio_reference(path), folder / "model.txt")
            pin_times = _pinocchio_times(built, folder / "model.txt", folder / "states.txt", repeat)[:2]
        us = lambda x: (x or float("nan")) * 1e6
        print(f"{joints:8} {seconds(everything, 600):>8} {peak or float('nan'):6.0f} {selected:12.1f} {times[3]:8.1f}"
              f" {method:>11} {us(times[0]):10.3f} {us(times[1]):9.3f} {us(pin_times[0]):10.3f} {us(pin_times[1]):8.3f}"
              f" {ratio(times[0], pin_times[0]):>9} {ratio(times[1], pin_times[1]):>8}", flush=True)
    print("(64 random states; derive: a new process, --no-cache; Pinocchio's model built from the DH table)")


def _codegen_urdf(source: Path, folder: Path, label: str) -> Path:
    """A section 10 or 11 robot's URDF, written in a new `folder` without <dynamics> (rnea
    computes no friction) nor <mimic> (its generated code takes mimicked joints as joints)."""
    folder.mkdir()
    urdf = folder / f"{label}.urdf"
    text = re.sub(r"<mimic[^>]*/>", "", source.read_text())
    urdf.write_text(right_angles_written_out(re.sub(r"<dynamics[^>]*/>", "", text)))
    return urdf


def against_generated_code(work: Path, quick: bool) -> None:
    """Section 10: our C's inverse dynamics, D and forward dynamics next to Pinocchio's own code
    generation (CppADCodeGen: CodeGenRNEA, CodeGenCRBA, CodeGenABA; `pip install cmeel-cppad
    cmeel-cppadcodegen`), its libraries compiled gcc -O2 as ours, on the same models and states."""
    import pinocchio as pin
    print("== 10. Against Pinocchio's generated code (CppADCodeGen), both gcc -O2 ==")
    print(f"{'robot':6} {'nv':>3} {'ID [us]':>8} {'D [us]':>7} {'fwd [us]':>8} {'cg rnea':>8} {'cg crba':>8}"
          f" {'cg aba':>7} {'ID/rnea':>8} {'D/crba':>7} {'fwd/aba':>8} {'cg build [s]':>12}")
    robots = robots_folder()
    if robots is None:
        return print("(example-robot-data is not installed)")
    binary = work / "pinocchio_codegen"
    build = _pinocchio_build("pinocchio_codegen.cpp", binary, False)
    built = built_pinocchio_timing(None if build is None else (build, binary))
    if built is None:
        return print("(Pinocchio's code generation did not build: pip install pin cmeel-eigen cmeel-cppad "
                     "cmeel-cppadcodegen)")
    for label, robot in CODEGEN_ROBOTS[:1] if quick else CODEGEN_ROBOTS:
        folder = work / f"{label}_codegen"
        urdf = _codegen_urdf(robots / robot, folder, label)
        our_derivation(urdf, folder, 600)
        name = next(folder.glob("*.h")).stem
        model = pin.buildModelFromUrdf(str(urdf))
        write_states(folder / "states.txt", model.nq)
        repeat = 20 if quick else 300  # (19,200 calls: fewer, the clock and the caches weigh)
        (ours_id, ours_d, ours_fwd), _ = harness_times(CODEGEN_HARNESS, name, folder, folder / "states.txt", repeat, 600)
        write_pinocchio_model(model, folder / "model.txt")
        out = subprocess.run([str(built), str(folder / "model.txt"), str(folder / "states.txt"), str(repeat)],
                             capture_output=True, text=True, check=True, cwd=folder).stdout.split()
        rnea, crba, aba, build_seconds = (float(x) for x in out[:4])
        us = lambda x: x * 1e6
        print(f"{label:6} {model.nv:3} {us(ours_id):8.3f} {us(ours_d):7.3f} {us(ours_fwd):8.3f} {us(rnea):8.3f}"
              f" {us(crba):8.3f} {us(aba):7.3f} {ratio(ours_id, rnea):>8} {ratio(ours_d, crba):>7}"
              f" {ratio(ours_fwd, aba):>8} {build_seconds:12.1f}", flush=True)
    print("(64 random states, 300 times each; Pinocchio's side through its evalFunction, which copies the "
          "arguments into one vector; the model from its own URDF parser, as our model file writes it)")


# Section 11: the C++ per call, as CODEGEN_HARNESS times the C.
CPP_HARNESS = """
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include "{name}.hpp"
int main(int argc, char **argv) {{
    namespace model = {name};
    int count, nq, nv, repeat = argc > 2 ? std::atoi(argv[2]) : 0;
    std::FILE *f = std::fopen(argv[1], "r");
    if (!f || std::fscanf(f, "%d %d %d", &count, &nq, &nv) != 3 || nq != model::NQ || nv != model::NV) return 2;
    std::vector<Eigen::Matrix<double, model::NQ, 1>> q(count);
    std::vector<Eigen::Matrix<double, model::NV, 1>> qd(count);
    for (int s = 0; s < count; ++s) {{
        for (int i = 0; i < nq; ++i) if (std::fscanf(f, "%lf", &q[s](i)) != 1) return 2;
        for (int i = 0; i < nv; ++i) if (std::fscanf(f, "%lf", &qd[s](i)) != 1) return 2; }}
    std::fclose(f);
    const model::Params p;
    const Eigen::Matrix<double, model::NU, 1> u = Eigen::Matrix<double, model::NU, 1>::Zero();
    Eigen::Matrix<double, model::NV, 1> qdd;
    double sink = 0.0;
    auto now = [] {{ return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }};
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) sink += model::inverse_dynamics(q[s], qd[s], qd[(s + 1) % count], p)(0);
    double t1 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) sink += model::D(q[s], p)(0, 0);
    double t2 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{ model::forward_dynamics(q[s], qd[s], u, p, qdd); sink += qdd(0); }}
    double t3 = now(), calls = (double)repeat * count;
    std::printf("%.6e %.6e %.6e %g\\n", (t1 - t0) / calls, (t2 - t1) / calls, (t3 - t2) / calls, sink);
    return 0;
}}
"""

# Section 11: a function of CasADi's generated C per call; `arguments` fills its inputs from the
# state s (q[s], qd[s]) and the constants (zeros, the parameters, an identity).
CASADI_HARNESS = """
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "{function}.h"
static double now(void) {{ struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }}
int main(int argc, char **argv) {{
    enum {{ MAX = 1024, N = 64 }};
    static double q[MAX][N], qd[MAX][N], zeros[N], identity[16] = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}};
    static double parameters[] = {{ {parameters} }}, out[N];
    double sink = 0.0;
    int count, nq, nv, repeat = argc > 2 ? atoi(argv[2]) : 0;
    FILE *f = fopen(argv[1], "r");
    if (!f || fscanf(f, "%d %d %d", &count, &nq, &nv) != 3 || count > MAX || nq > N) return 2;
    for (int s = 0; s < count; ++s) {{
        for (int i = 0; i < nq; ++i) if (fscanf(f, "%lf", &q[s][i]) != 1) return 2;
        for (int i = 0; i < nv; ++i) if (fscanf(f, "%lf", &qd[s][i]) != 1) return 2; }}
    fclose(f);
    casadi_int sizes[4];
    {function}_work(&sizes[0], &sizes[1], &sizes[2], &sizes[3]);
    const double **arg = malloc(sizeof(double *) * (size_t)sizes[0]);
    double **res = malloc(sizeof(double *) * (size_t)sizes[1]);
    casadi_int *iw = malloc(sizeof(casadi_int) * (size_t)(sizes[2] + 1));
    double *w = malloc(sizeof(double) * (size_t)(sizes[3] + 1));
    (void)parameters; (void)identity; (void)zeros;
    res[0] = out;
    double t0 = now();
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        {arguments}
        {function}(arg, res, iw, w, 0); sink += out[0]; }}
    double t1 = now();
    printf("%.6e %g\\n", (t1 - t0) / ((double)repeat * count), sink);
    return 0;
}}
"""


def other_targets(work: Path, quick: bool) -> None:
    """Section 11: the C++ next to our C; the CasADi forward dynamics next to our C's operations
    and, compiled from CasADi's generated C, next to adam-robotics' aba."""
    import casadi as ca
    import pinocchio as pin
    from lagrangegen.derivation import derive_for_code
    from lagrangegen.emit.code import CodeNames, coordinate_parents, factorization_operations, routines
    from lagrangegen.spec import load_spec
    print("== 11. The other targets: C++ (g++ -O2) next to our C (gcc -O2); CasADi next to adam-robotics ==")
    print(f"{'robot':6} {'nv':>3} {'C++ ID/C':>8} {'D/C':>6} {'fwd/C':>6} {'cas ops/C':>9} {'cas fwd [us]':>12}"
          f" {'adam aba [us]':>13} {'cas/adam':>8}")
    robots = robots_folder()
    if robots is None:
        return print("(example-robot-data is not installed)")
    try:
        from adam.casadi import KinDynComputations
    except ImportError:
        KinDynComputations = None
    eigen = next((str(Path(e) / "casadi" / "include" / "eigen3") for e in sys.path
                  if (Path(e) / "casadi" / "include" / "eigen3").is_dir()), "/usr/include/eigen3")
    repeat = 20 if quick else 300
    for label, robot in CODEGEN_ROBOTS[:1] if quick else CODEGEN_ROBOTS:
        folder = work / f"{label}_targets"
        urdf = _codegen_urdf(robots / robot, folder, label)
        for target in ("c", "cpp", "casadi"):
            subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(urdf), "--format", target,
                            "--functions", "D,inverse_dynamics,forward_dynamics", "-o", f"{folder}/"], check=True)
        name = next(folder.glob("*.hpp")).stem
        model = pin.buildModelFromUrdf(str(urdf))
        states = folder / "states.txt"
        write_states(states, model.nq)
        harness_times(CODEGEN_HARNESS, name, folder, states, repeat, 600)
        (folder / "harness.cpp").write_text(CPP_HARNESS.format(name=name))
        subprocess.run(["g++", "-std=c++17", "-O2", f"-I{eigen}", "-I", str(folder), str(folder / "harness.cpp"),
                        "-o", str(folder / "harness_cpp")], check=True)
        c_times = _fastest_of(folder / "harness", states, repeat)
        cpp_times = _fastest_of(folder / "harness_cpp", states, repeat)
        # CasADi: our forward dynamics' graph, and its generated C per call
        sys.path.insert(0, str(folder))
        module = importlib.import_module(f"{name}_casadi")
        sys.path.pop(0)
        equations = derive_for_code(load_spec(urdf), functions=None)
        routine = next(r for r in routines(equations, CodeNames(equations)) if r.name == "forward_dynamics")
        ours_ops = sum(routine.operation_counts()) + (
            0 if "pivots" in routine.shapes else factorization_operations(coordinate_parents(equations)))
        graph_ratio = module.forward_dynamics.n_instructions() / ours_ops
        defaults = ", ".join(repr(float(x)) for x in np.array(module.default_parameters()).ravel()) or "0"
        ours_fwd = _casadi_time(module.forward_dynamics, folder / "casadi_ours", defaults,
                                "arg[0] = q[s]; arg[1] = qd[s]; arg[2] = zeros; arg[3] = parameters;", states, repeat)
        adam_fwd = None
        if KinDynComputations is not None:
            joints = [model.names[j] for j in range(1, model.njoints)]
            kd = KinDynComputations(urdf.read_text(), joints)
            # (adam 0.5's aba_fun fails on its own SX symbols; its aba on ours builds the same graph)
            H, s, vb, sd, tau = (ca.SX.sym(n, *shape) for n, shape in
                                 [("H", (4, 4)), ("s", (model.nv, 1)), ("vb", (6, 1)), ("sd", (model.nv, 1)),
                                  ("tau", (model.nv, 1))])
            try:
                aba = ca.Function("adam_aba", [H, s, vb, sd, tau], [kd.aba(H, s, vb, sd, tau)])
            except ValueError as exc:  # (adam 0.5 on the Panda's prismatic fingers: a shape mismatch)
                print(f"({label}: adam's aba fails: {exc})")
            else:
                adam_fwd = _casadi_time(aba, folder / "casadi_adam", "0", "arg[0] = identity; arg[1] = q[s]; "
                                        "arg[2] = zeros; arg[3] = qd[s]; arg[4] = zeros;", states, repeat)
        print(f"{label:6} {model.nv:3} {ratio(cpp_times[0], c_times[0]):>8} {ratio(cpp_times[1], c_times[1]):>6}"
              f" {ratio(cpp_times[2], c_times[2]):>6} {graph_ratio:9.2f} {ours_fwd * 1e6:12.3f}"
              f" {(adam_fwd or float('nan')) * 1e6:13.3f} {ratio(ours_fwd, adam_fwd):>8}", flush=True)
    print("(64 random states, each 300 times, the fastest of 7 runs; CasADi's generated C of each Function compiled gcc -O2 and called "
          "through its own API; adam: pip install adam-robotics liecasadi)")


def _casadi_time(function, folder: Path, parameters: str, arguments: str, states: Path, repeat: int) -> float:
    """Seconds per call of `function` from CasADi's generated C, gcc -O2."""
    import casadi as ca
    folder.mkdir()
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": True})
    generator.add(function)
    generator.generate(f"{folder}/")
    (folder / "harness.c").write_text(CASADI_HARNESS.format(function=function.name(), parameters=parameters,
                                                            arguments=arguments))
    subprocess.run(["gcc", "-std=c99", "-O2", "-D_POSIX_C_SOURCE=199309L", "-I", str(folder), str(folder / "harness.c"),
                    str(folder / f"{function.name()}.c"), "-o", str(folder / "harness"), "-lm"], check=True)
    return _fastest_of(folder / "harness", states, repeat)[0]


def _fastest_of(binary: Path, states: Path, repeat: int, runs: int = 7) -> list[float]:
    """The fastest of `runs` runs of a harness, per timed column (sub-microsecond calls: one run
    is at the mercy of the machine's other work)."""
    found = []
    for _ in range(runs):
        out = subprocess.run([str(binary), str(states), str(repeat)], capture_output=True, text=True, check=True)
        found.append([float(x) for x in out.stdout.split()[:-1]])
    return [min(column) for column in zip(*found)]


def _states_on_the_constraints(module, label: str, count: int) -> list:
    rng = np.random.default_rng(0)
    n, states = len(module.COORDINATES), []
    while len(states) < count:
        guess = rng.uniform(-1, 1, n)
        if label == "delta":  # the platform below the base, arms and forearms down
            guess[:9], guess[9:] = rng.uniform(-0.3, 0.3, 9) + [0.5, 0, 0.6] * 3, [*rng.uniform(-0.05, 0.05, 2), -0.45]
        try:
            states.append(module.project(module.assemble(guess), rng.uniform(-1, 1, n)))
        except ValueError:
            continue
    return states


def _numpy_kkt_time(module, states, repeat: int) -> float:
    """Seconds per state of solving [[D, -A^T], [A, 0]] [q'', lambda] = [-(C q' + G + F), -bias]
    with numpy from the generated Python's D, C, G, F, A and bias, one state at a time."""
    def solve(q, qd):
        D, A = module.D(q), module.constraint_jacobian(q)
        h = module.C(q, qd) @ qd + module.G(q) + module.F(q, qd)
        c = A.shape[0]
        kkt = np.block([[D, -A.T], [A, np.zeros((c, c))]])
        return np.linalg.solve(kkt, np.concatenate([-h, -module.constraint_bias(q, qd)]))
    start = time.perf_counter()
    for _ in range(repeat):
        for q, qd in states[:8]:
            solve(q, qd)
    return (time.perf_counter() - start) / (repeat * 8)


def _pinocchio_constrained_time(build, binary: Path, folder: Path, repeat: int) -> float | None:
    if build is None or build.wait() != 0:
        return None
    out = subprocess.run([str(binary), str(folder / "model.txt"), str(folder / "loops.txt"),
                          str(folder / "pin_states.txt"), str(repeat)], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[0])


def identification(systems: list[tuple[str, Path]], work: Path, builds, quick: bool) -> None:
    """Section 6: derive + C end to end; the operations of inverse dynamics, the regressor and
    the derivatives; the C per call next to Pinocchio's rnea, computeJointTorqueRegressor,
    computeABADerivatives and computeRNEADerivatives, both compiled with -O2 and then both with
    -O2 -march=native (`builds`: the two Pinocchio builds started)."""
    from lagrangegen.spec import load_spec
    print("\n== 6. Inverse dynamics, regressor, linearize: operations, and C per call vs Pinocchio C++ ==")
    print(f"{'system':17} {'derive C [s]':>12} {'ID ops':>7} {'Y ops':>7} {'dID ops':>8} {'ID [us]':>8} {'Y [us]':>7}"
          f" {'lin [us]':>8} {'dID [us]':>8} {'ID/rnea':>8} {'Y/pinY':>7} {'lin/abaD':>8} {'dID/rneaD':>9}"
          f" {'lin [us]*':>9} {'ID/rnea*':>8} {'lin/abaD*':>9} {'dID/rneaD*':>10}")
    built, built_native = (built_pinocchio_timing(cpp) for cpp in builds)
    for label, path in systems:
        folder = work / f"{label}_identification"
        folder.mkdir(exist_ok=True)
        wall, _ = our_derivation(path, folder, 600)
        counts = operation_counts(path)
        name = next(folder.glob("*.h")).stem
        states = folder / "states.txt"
        nq = len(load_spec(path).coordinates)
        write_states(states, nq)
        repeat = max((100 if quick else 1000) // nq, 10)
        ours, ours_native = (identification_times(name, folder, states, repeat, native) for native in (False, True))
        if built is not None or built_native is not None:
            write_pinocchio_model(pinocchio_reference(path), folder / "model.txt")
        # rnea, the regressor, the ABA and RNEA derivatives
        reference, reference_native = (_pinocchio_times(binary, folder / "model.txt", states, repeat)[2:6]
                                       for binary in (built, built_native))
        ops = lambda function: sum(counts[function])
        print(f"{label:17} {seconds(wall, 600):>12} {ops('inverse_dynamics'):7} {ops('regressor'):7}"
              f" {ops('inverse_dynamics_derivatives'):8} {ours[0] * 1e6:8.3f} {ours[1] * 1e6:7.3f} {ours[2] * 1e6:8.3f}"
              f" {ours[3] * 1e6:8.3f}" + "".join(f" {ratio(a, b):>{w}}" for a, b, w in zip(ours, reference, (8, 7, 8, 9)))
              + f" {ours_native[2] * 1e6:9.3f}" + "".join(
                  f" {ratio(ours_native[k], reference_native[k]):>{w}}" for k, w in ((0, 8), (2, 9), (3, 10))),
              flush=True)
    print("(ops: arithmetic operations + function calls after CSE; puma560_nofric: the PUMA without its joints'"
          " friction, which rnea does not compute; puma560_symbolic: all ten inertial parameters of"
          " every link symbolic; ID/rnea etc. ours / Pinocchio's; lin = forward dynamics + derivatives + solves;"
          " dID: inverse dynamics derivatives alone, vs computeRNEADerivatives; *: ours and Pinocchio both compiled"
          " with -O2 -march=native)")


def _pinocchio_times(binary: Path | None, model: Path, states: Path, repeat: int) -> tuple:
    """Seconds per call of Pinocchio's crba + Coriolis + gravity, aba, rnea, regressor, ABA and
    RNEA derivatives, crba + nonLinearEffects and computeCentroidalMap, as
    benchmarks/pinocchio_timing.cpp prints them (None each if not built)."""
    if binary is None:
        return (None,) * 8
    out = subprocess.run([str(binary), str(model), str(states), str(repeat)], capture_output=True, text=True,
                         check=True).stdout.split()
    return tuple(float(x) for x in out[:8])


if __name__ == "__main__":
    main()
