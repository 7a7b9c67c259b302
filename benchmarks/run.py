"""Speed of lagrangegen, measured next to references in the same run on this machine.

    python benchmarks/run.py [--quick]

prints, for each system:
  - `lagrangegen derive --format c` end to end (a fresh process: start-up included) and its peak
    memory, next to sympy.physics.mechanics' LagrangesMethod deriving the same planar arms;
  - evaluation per call of the generated C (D + C + G, and forward dynamics; gcc -O2), next to
    Pinocchio's Python bindings (crba + computeCoriolisMatrix + computeGeneralizedGravity, aba);
  - the generated Python per call (one state, and per state in a batch of 10,000);
  - operation and sin/cos counts of the generated D, C, G after CSE.
Ratios are ours / reference: below 1 is faster than the reference.
"""

from __future__ import annotations

import argparse
import importlib.util
import multiprocessing
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"


def planar_arm(n: int) -> str:
    """A planar nR arm with symbolic parameters, as explicit bodies (relative joint angles)."""
    lines = [f"name: planar{n}r", f"coordinates: [{', '.join(f'q{i}' for i in range(1, n + 1))}]", "parameters:"]
    for i in range(1, n + 1):
        lines += [f"  m{i}: 1.0", f"  l{i}: 1.0", f"  lc{i}: 0.5", f"  I{i}: 0.1"]
    lines += ["  g: 9.81", "gravity: [0, -g]", "inputs:"]
    lines += [f"  tau{i}: q{i}" for i in range(1, n + 1)]
    lines += ["bodies:"]
    x, y, angle = "0", "0", ""
    for i in range(1, n + 1):
        angle = f"q{i}" if i == 1 else f"{angle} + q{i}"
        lines += [f"  link{i}:", f"    mass: m{i}", f"    com: [{x} + lc{i}*cos({angle}), {y} + lc{i}*sin({angle})]",
                  f"    angle: {angle}", f"    inertia: I{i}"]
        x, y = f"{x} + l{i}*cos({angle})", f"{y} + l{i}*sin({angle})"
    return "\n".join(lines) + "\n"


def timed_derivation(spec: Path, folder: Path, timeout: float) -> tuple[float | None, float | None]:
    """Wall time and peak memory (MiB) of `lagrangegen derive SPEC --format c` in a new process."""
    command = [sys.executable, "-c", "import sys, resource, time; t = time.perf_counter();"
               "from lagrangegen.cli import main; sys.argv = ['lagrangegen'] + sys.argv[1:];"
               "\ntry:\n main()\nexcept SystemExit: pass\n"
               "print('PEAK', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)",
               "derive", str(spec), "--format", "c", "--output", str(folder) + "/"]
    start = time.perf_counter()
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, None
    wall = time.perf_counter() - start
    peak = re.search(r"PEAK ([0-9.]+)", result.stdout)
    return (wall, float(peak.group(1))) if result.returncode == 0 and peak else (None, None)


def _mechanics_worker(n: int, queue) -> None:
    import sympy as sp
    from sympy.physics import mechanics as me
    start = time.perf_counter()
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"q1:{n + 1}", 1)
    m = sp.symbols(f"m1:{n + 1}")
    l = sp.symbols(f"l1:{n + 1}")
    lc = sp.symbols(f"lc1:{n + 1}")
    inertia = sp.symbols(f"I1:{n + 1}")
    g = sp.Symbol("g")
    N = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(N, 0)
    frame, joint, bodies = N, origin, []
    for i in range(n):
        link = frame.orientnew(f"L{i}", "Axis", [q[i], frame.z])
        link.set_ang_vel(N, sum(u[: i + 1]) * N.z)
        centre = joint.locatenew(f"C{i}", lc[i] * link.x)
        centre.v2pt_theory(joint, N, link)
        body = me.RigidBody(f"B{i}", centre, link, m[i], (me.inertia(link, 0, 0, inertia[i]), centre))
        body.potential_energy = m[i] * g * centre.pos_from(origin).dot(N.y)
        bodies.append(body)
        nxt = joint.locatenew(f"P{i}", l[i] * link.x)
        nxt.v2pt_theory(joint, N, link)
        frame, joint = link, nxt
    L = me.Lagrangian(N, *bodies)
    method = me.LagrangesMethod(L, q)
    method.form_lagranges_equations()
    method.mass_matrix, method.forcing
    queue.put(time.perf_counter() - start)


def mechanics_time(n: int, timeout: float) -> float | None:
    """sympy.physics.mechanics LagrangesMethod: equations, mass matrix and forcing of the nR arm."""
    queue = multiprocessing.Queue()
    worker = multiprocessing.Process(target=_mechanics_worker, args=(n, queue))
    worker.start()
    worker.join(timeout)
    if worker.is_alive():
        worker.terminate()
        return None
    return queue.get() if not queue.empty() else None


HARNESS = """
#include <stdio.h>
#include <time.h>
#include "{name}.h"
static double now(void) {{ struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }}
int main(void) {{
    enum {{ N = 64, REPEAT = {repeat} }};
    static double q[N][{NAME}_NQ], qd[N][{NAME}_NQ], u[N][{NAME}_NU + 1];
    double D[{NAME}_NQ * {NAME}_NQ], C[{NAME}_NQ * {NAME}_NQ], G[{NAME}_NQ], qdd[{NAME}_NQ], sink = 0.0;
    {name}_params p;
    {name}_default_params(&p);
    for (int s = 0; s < N; ++s) for (int i = 0; i < {NAME}_NQ; ++i) {{
        q[s][i] = 0.3 * ((s * 7 + i * 13) % 17) - 2.0; qd[s][i] = 0.1 * ((s * 5 + i * 3) % 11) - 0.5; }}
    for (int s = 0; s < N; ++s) for (int i = 0; i <= {NAME}_NU; ++i) u[s][i] = 0.01 * i;
    double t0 = now();
    for (int r = 0; r < REPEAT; ++r) for (int s = 0; s < N; ++s) {{
        {name}_D(q[s], &p, D); {name}_C(q[s], qd[s], &p, C); {name}_G(q[s], &p, G);
        sink += D[0] + C[1] + G[0]; }}
    double t1 = now();
    for (int r = 0; r < REPEAT; ++r) for (int s = 0; s < N; ++s) {{
        {name}_forward_dynamics(q[s], qd[s], u[s], &p, qdd); sink += qdd[0]; }}
    double t2 = now();
    printf("%.6e %.6e %g\\n", (t1 - t0) / (REPEAT * N), (t2 - t1) / (REPEAT * N), sink);
    return 0;
}}
"""


def c_call_times(name: str, folder: Path, repeat: int, timeout: float) -> tuple[float, float] | None:
    """Seconds per call of D + C + G and of forward dynamics; None if gcc takes over `timeout`."""
    source = folder / "bench.c"
    source.write_text(HARNESS.format(name=name, NAME=name.upper(), repeat=repeat))
    binary = folder / "bench"
    try:
        subprocess.run(["gcc", "-std=c99", "-O2", "-D_POSIX_C_SOURCE=199309L", "-I", str(folder), str(source),
                        str(folder / f"{name}.c"), "-o", str(binary), "-lm"], check=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    out = subprocess.run([str(binary)], capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1])


def per_call(function, repeat: int) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        function()
    return (time.perf_counter() - start) / repeat


def operation_counts(spec: Path) -> tuple[int, int]:
    """Operations (sympy's count_ops) and sin/cos calls of the generated D, C and G after CSE."""
    import sympy as sp
    from lagrangegen.derive import derive
    from lagrangegen.emit.code import CodeNames, routines
    from lagrangegen.model import build_model
    from lagrangegen.spec import load_spec
    equations = derive(build_model(load_spec(spec)))
    ops = trig = 0
    for routine in routines(equations, CodeNames(equations)):
        if routine.name not in ("D", "C", "G"):
            continue
        values = [t.value for t in routine.temporaries] + [e for entries in routine.outputs.values() for _, e in entries]
        ops += sum(sp.count_ops(v) for v in values)
        trig += sum(1 for v in values if isinstance(v, (sp.sin, sp.cos)))
    return ops, trig


def pinocchio_model(spec: Path):
    sys.path.insert(0, str(ROOT / "tests"))
    from test_chains import pinocchio_model as build
    return build(spec)


def ratio(ours, reference) -> str:
    return f"{ours / reference:6.2f}" if ours and reference else "   n/a"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller arms and fewer repetitions")
    options = parser.parse_args()
    timeout = 120 if options.quick else 600
    work = Path(tempfile.mkdtemp(prefix="lagrangegen-bench-"))
    arms = range(2, 5 if options.quick else 9)
    systems = []
    for n in arms:
        path = work / f"planar{n}r.yaml"
        path.write_text(planar_arm(n))
        systems.append((f"planar{n}r", path, n))
    systems += [("puma560", SPECS / "puma560.yaml", None)]
    if not options.quick:
        systems += [("panda", SPECS / "panda.yaml", None)]

    print("== Derivation + C code, end to end (a new process) ==")
    print(f"{'system':12} {'ours [s]':>9} {'peak [MiB]':>10} {'LagrangesMethod [s]':>20} {'ratio':>6}")
    for label, path, n in systems:
        folder = work / label
        folder.mkdir(exist_ok=True)
        wall, peak = timed_derivation(path, folder, timeout)
        reference = mechanics_time(n, timeout) if n is not None and n <= (4 if options.quick else 6) else None
        print(f"{label:12} {wall or float('nan'):9.2f} {peak or float('nan'):10.0f} "
              f"{reference if reference is not None else float('nan'):20.2f} {ratio(wall, reference)}")

    print("\n== Generated C per call (gcc -O2) vs Pinocchio's Python bindings ==")
    try:
        import pinocchio as pin
    except ImportError:
        pin = None
    print(f"{'system':12} {'D+C+G [us]':>11} {'fwd [us]':>9} {'pin D+C+G [us]':>15} {'pin aba [us]':>13}"
          f" {'ratio':>6} {'ratio':>6} {'ops':>7} {'sin/cos':>8}")
    for label, path, n in systems:
        folder = work / label
        if not (folder / f"{path.stem if label in ('puma560', 'panda') else label}.c").exists():
            continue
        name = path.stem if label in ("puma560", "panda") else label
        repeat = 200 if options.quick else 2000
        times = c_call_times(name, folder, repeat, timeout)
        if times is None:
            print(f"{label:12} gcc -O2 took more than {timeout} s")
            continue
        dcg, fd = times
        ops, trig = operation_counts(path)
        pin_dcg = pin_aba = None
        if pin is not None and label in ("puma560", "panda"):
            model = pinocchio_model(path)
            data = model.createData()
            q, v = np.random.default_rng(0).uniform(-1, 1, (2, model.nq))
            tau = np.zeros(model.nq)
            pin_dcg = per_call(lambda: (pin.crba(model, data, q), pin.computeCoriolisMatrix(model, data, q, v),
                                        pin.computeGeneralizedGravity(model, data, q)), 20000)
            pin_aba = per_call(lambda: pin.aba(model, data, q, v, tau), 20000)
        print(f"{label:12} {dcg * 1e6:11.3f} {fd * 1e6:9.3f} {(pin_dcg or float('nan')) * 1e6:15.3f} "
              f"{(pin_aba or float('nan')) * 1e6:13.3f} {ratio(dcg, pin_dcg)} {ratio(fd, pin_aba)} {ops:7d} {trig:8d}")
    print("(Pinocchio is timed through its Python bindings here, so its per-call figures include the binding"
          " overhead; its C++ is not timed by this script.)")

    print("\n== Generated Python: one state, and per state in a batch of 10,000 ==")
    for label, path, n in systems:
        if label not in ("puma560", "planar2r"):
            continue
        name = path.stem if label == "puma560" else label
        module_path = work / label / f"{name}.py"
        subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(path), "--format", "python",
                        "--output", str(module_path)], check=True)
        spec = importlib.util.spec_from_file_location(name, module_path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        nq = len(module.COORDINATES)
        q, v = np.random.default_rng(0).uniform(-1, 1, (2, nq))
        single = per_call(lambda: (module.D(q), module.C(q, v), module.G(q)), 2000)
        Q, V = np.random.default_rng(1).uniform(-1, 1, (2, 10000, nq))
        batch = per_call(lambda: (module.D(Q), module.C(Q, V), module.G(Q)), 5) / 10000
        line = f"{label:12} single {single * 1e6:9.1f} us   batched {batch * 1e6:7.2f} us/state"
        if pin is not None and label == "puma560":
            model = pinocchio_model(path)
            data = model.createData()
            pin_call = per_call(lambda: (pin.crba(model, data, q), pin.computeCoriolisMatrix(model, data, q, v),
                                         pin.computeGeneralizedGravity(model, data, q)), 20000)
            line += (f"   pin {pin_call * 1e6:.1f} us   single/pin {single / pin_call:.1f}   "
                     f"batched/pin {batch / pin_call:.2f}")
        print(line)


if __name__ == "__main__":
    main()
