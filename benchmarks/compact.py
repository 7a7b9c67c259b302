"""Straight-line C against compact C (loops over the links, emit/compact.py), per call, in the
same run on this machine: the measurements the cost model of emit/compact.py is set from.

    python benchmarks/compact.py [--joints 6,12,20,30] [--robots] [--native] [--repeat R]

For random general chains (examples.random_chain_description: arbitrary twists, prismatic
joints, full inertias, motors) of the given sizes, and with --robots the Panda, UR5, xArm7, Allegro
hand and Baxter (mimic joints as their own) of example-robot-data, derives the C of D, C, G,
DCG, inverse and forward dynamics with --compact never and --compact always, compiles each with
gcc -O2 (--native: and -O2 -march=native), and prints per function the time per call of each
(and their ratio, compact / straight-line), the straight-line code's operations and bytes of
machine code, and gcc's seconds for each file.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import HARNESS_START, write_states  # noqa: E402

from lagrangegen import examples  # noqa: E402

FUNCTIONS = ("D", "C", "G", "DCG", "inverse_dynamics", "forward_dynamics")

# Each function called on every state `repeat` times; "cold" (a third argument): 32 MB of other
# memory written before each call, as a program's other work between two control steps evicts
# the caches, and only the call itself timed.
HARNESS = """
#include <stddef.h>
static char junk[32 << 20];
static double evict(void) {{ double x = 0.0; for (size_t i = 0; i < sizeof junk; i += 64) {{ junk[i]++; x += junk[i]; }} return x; }}
""" + HARNESS_START + """
    static double D[{NAME}_NV * {NAME}_NV], C[{NAME}_NV * {NAME}_NV], G[{NAME}_NV], tau[{NAME}_NV], qdd[{NAME}_NV];
    double spent[6] = {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
    const int cold = argc > 3;
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) for (int k = 0; k < 6; ++k) {{
        double start;
        if (cold) sink += evict();
        start = now();
        switch (k) {{
        case 0: {name}_D(q[s], &p, D); sink += D[1]; break;
        case 1: {name}_C(q[s], qd[s], &p, C); sink += C[1]; break;
        case 2: {name}_G(q[s], &p, G); sink += G[0]; break;
        case 3: {name}_DCG(q[s], qd[s], &p, D, C, G); sink += D[1] + C[1] + G[0]; break;
        case 4: {name}_inverse_dynamics(q[s], qd[s], qd[(s + 1) % count], &p, tau); sink += tau[0]; break;
        default: {name}_forward_dynamics(q[s], qd[s], u, &p, qdd); sink += qdd[0]; break;
        }}
        spent[k] += now() - start;
    }}
    for (int k = 0; k < 6; ++k) printf("%.6e ", spent[k] / ((double)repeat * count));
    printf("%g\\n", sink);
    return 0;
}}
"""


# --solve: linearize's two ways of solving D X = Y for its 2 n + m columns, timed piece by piece
# in the generated source itself (#included, its static functions called): D, its LDL^T factor
# and the substitutions (--compact never), against the links' placements and articulated
# inertias and tree_solve (--compact always); then the whole linearize of each.
SOLVE_HARNESS = """
#include "{name}.c"
""" + HARNESS_START.replace('#include "{name}.h"', "") + """
    enum {{ n = {NAME}_NV, k = 2 * {NAME}_NV + {NAME}_NU }};
    static double X[n * k], A[4 * n * n], B[2 * n * ({NAME}_NU + 1)], qd0[n];
    double spent[3] = {{0.0, 0.0, 0.0}};
    for (int r = 0; r < repeat; ++r) for (int s = 0; s < count; ++s) {{
        double t0, t1, t2;
        for (int i = 0; i < n * k; ++i) X[i] = q[s][i % n] + 0.1 * i;
        t0 = now();
#ifdef BY_LINKS
        double R[n][9], P[n][3], inertia[n][36], along[n][6], inverse[n];
        {name}_place_links(q[s], {name}_links, R, P);
        sink += {name}_tree_articulated({name}_links, R, P, inertia, along, inverse);
        t1 = now();
        {name}_tree_solve({name}_links, R, P, along, inverse, X, k);
#else
        double L[n * n] = {{0.0}};
        {name}_D(q[s], &p, L);
        sink += {name}_ldlt_factor(L);
        t1 = now();
        {name}_ldlt_substitute(L, X, k);
#endif
        t2 = now();
        sink += X[1] + {name}_linearize(q[s], qd[s], u, &p, A, B) + A[2 * n * n + 1];
        spent[0] += t1 - t0;
        spent[1] += t2 - t1;
        spent[2] += now() - t2;
    }}
    (void)qd0;
    for (int i = 0; i < 3; ++i) printf("%.6e ", spent[i] / ((double)repeat * count));
    printf("%g\\n", sink);
    return 0;
}}
"""


def derived(spec: Path, compact: str, folder: Path, functions=FUNCTIONS) -> None:
    subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(spec), "--format", "c", "--no-cache",
                    "--functions", ",".join(functions), "--compact", compact, "-o", str(folder)],
                   check=True, capture_output=True)


def compare_solves(label: str, spec: Path, work: Path, repeat: int) -> None:
    """Linearize's solve by D's factor against the links' (per call: its set-up, the 2 n + m
    columns, the whole linearize), and the cost model's constants it gives."""
    times = {}
    for kind in ("never", "always"):
        folder = work / f"{label}_solve_{kind}"
        folder.mkdir(parents=True, exist_ok=True)
        derived(spec, kind, folder, ("linearize",))
        name = next(folder.glob("*.c")).stem
        header = (folder / f"{name}.h").read_text()
        nq = int(re.search(rf"#define {name.upper()}_NQ (\d+)", header).group(1))
        nu = int(re.search(rf"#define {name.upper()}_NU (\d+)", header).group(1))
        states = work / f"{label}_states.txt"
        write_states(states, nq)
        (folder / "harness.c").write_text(SOLVE_HARNESS.format(name=name, NAME=name.upper()))
        subprocess.run(["gcc", "-std=c99", "-O2", "-D_POSIX_C_SOURCE=199309L", *(["-DBY_LINKS"] if kind == "always" else []),
                        "-I", str(folder), str(folder / "harness.c"), "-o", str(folder / "harness"), "-lm"], check=True)
        out = subprocess.run([str(folder / "harness"), str(states), str(repeat)], capture_output=True, text=True,
                             check=True)
        times[kind] = [float(x) for x in out.stdout.split()[:3]]
    columns = 2 * nq + nu
    (factor, substitute, ldlt), (placed, solve, links) = times["never"], times["always"]
    print(f"{label} ({nq} joints, {columns} columns, -O2): D and its factor {factor * 1e6:8.2f} us, substitutions "
          f"{substitute * 1e6:8.2f} us; links' articulated inertias {placed * 1e6:8.2f} us, tree_solve "
          f"{solve * 1e6:8.2f} us; linearize {ldlt * 1e6:8.2f} us by the factor, {links * 1e6:8.2f} us by the links")
    print(f"  per link: articulated {placed * 1e9 / nq:6.1f} ns, solve {solve * 1e9 / (nq * columns):6.1f} ns per column")
    sys.stdout.flush()


def timed(name: str, folder: Path, states: Path, repeat: int, native: bool, cold: bool = False
          ) -> tuple[list[float], float, dict]:
    """(seconds per call of each function, gcc's seconds, bytes of machine code per function);
    `cold`: each call after 32 MB of other memory traffic."""
    flags = ["-O2", *(["-march=native"] if native else [])]
    suffix = "_native" if native else ""
    model, harness = folder / f"model{suffix}.o", folder / f"harness{suffix}"
    if not harness.exists():  # (compiled once for both the hot and the cold run)
        (folder / "harness.c").write_text(HARNESS.format(name=name, NAME=name.upper()))
        start = time.perf_counter()
        subprocess.run(["gcc", "-std=c99", *flags, "-c", str(folder / f"{name}.c"), "-o", str(model)], check=True)
        (folder / f"gcc{suffix}.txt").write_text(str(time.perf_counter() - start))
        subprocess.run(["gcc", "-std=c99", *flags, "-D_POSIX_C_SOURCE=199309L", "-I", str(folder),
                        str(folder / "harness.c"), str(model), "-o", str(harness), "-lm"], check=True)
    compiled = float((folder / f"gcc{suffix}.txt").read_text())
    out = subprocess.run([str(harness), str(states), str(repeat), *(["cold"] if cold else [])],
                         capture_output=True, text=True, check=True)
    symbols = subprocess.run(["nm", "--size-sort", "-S", str(model)], capture_output=True, text=True,
                             check=True).stdout
    sizes: dict[str, int] = {}
    for line in symbols.splitlines():
        size, kind, symbol = line.split()[1:4]
        if kind.lower() == "t":
            sizes[symbol] = int(size, 16)
    return [float(x) for x in out.stdout.split()[:6]], compiled, sizes


def code_bytes(sizes: dict, name: str, function: str) -> int:
    """The machine code of a function, its parts (static functions it calls) included."""
    own = re.compile(rf"{re.escape(name)}_{function}(_part\d+)?(\..*)?$")  # (gcc: .constprop.0, ...)
    return sum(size for symbol, size in sizes.items() if own.match(symbol))


def compare(label: str, spec: Path, work: Path, repeat: int, native: bool) -> None:
    folders = {kind: work / f"{label}_{kind}" for kind in ("never", "always")}
    for kind, folder in folders.items():
        folder.mkdir(parents=True, exist_ok=True)
        derived(spec, kind, folder)
    name = next(folders["never"].glob("*.c")).stem
    header = (folders["never"] / f"{name}.h").read_text()
    nq = int(re.search(rf"#define {name.upper()}_NQ (\d+)", header).group(1))
    states = work / f"{label}_states.txt"
    write_states(states, nq)
    from lagrangegen.derivation import derive_for_code
    from lagrangegen.emit.code import CodeNames, routines
    from lagrangegen.spec import load_spec
    from lagrangegen.spec.schema import Name

    equations = derive_for_code(load_spec(spec), functions=tuple(Name(f, None) for f in FUNCTIONS))
    operations = {r.name: sum(r.operation_counts()) for r in routines(equations, CodeNames(equations))}
    for flags_native in ([False, True] if native else [False]):
        flags = "-O2 -march=native" if flags_native else "-O2"
        for cold in (False, True):
            straight, gcc_straight, sizes = timed(name, folders["never"], states, repeat if not cold else 1,
                                                  flags_native, cold)
            loops, gcc_loops, _ = timed(name, folders["always"], states, repeat if not cold else 1, flags_native, cold)
            print(f"{label} ({nq} joints, {flags}, {'cold' if cold else 'hot'} caches; gcc {gcc_straight:.1f} s "
                  f"straight-line, {gcc_loops:.1f} s compact)")
            for function, a, b in zip(FUNCTIONS, straight, loops):
                print(f"  {function:18s} straight {a * 1e6:9.2f} us  compact {b * 1e6:9.2f} us  ratio {b / a:5.2f}"
                      f"  straight ops {operations.get(function, 0):8d}  bytes {code_bytes(sizes, name, function):8d}")
            sys.stdout.flush()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--joints", default="6,12,20,30", help="sizes of the random general chains")
    parser.add_argument("--robots", action="store_true", help="also the example-robot-data robots")
    parser.add_argument("--native", action="store_true", help="also compiled with -march=native")
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--solve", action="store_true",
                        help="linearize's solve (D's factor or the links') instead of the six functions")
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        for joints in [int(j) for j in arguments.joints.split(",") if j]:
            spec = work / f"general{joints}.yaml"
            spec.write_text(examples.random_chain_description(1, "dh", links=joints, general=True))
            if arguments.solve:
                compare_solves(f"general{joints}", spec, work, arguments.repeat)
            else:
                compare(f"general{joints}", spec, work, arguments.repeat, arguments.native)
        if arguments.solve:
            return
        if arguments.robots:
            robots = examples.robots_folder()
            for label, path in [("panda", "panda_description/urdf/panda.urdf"),
                                ("ur5", "ur_description/urdf/ur5_robot.urdf"),
                                ("xarm7", "xarm_description/urdf/xarm7.urdf"),
                                ("allegro", "allegro_hand_description/urdf/allegro_right_hand.urdf"),
                                ("baxter", "baxter_description/urdf/baxter.urdf")]:
                if robots is not None and (robots / path).is_file():
                    compare(label, robots / path, work, arguments.repeat, arguments.native)


if __name__ == "__main__":
    main()
