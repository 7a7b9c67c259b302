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


def derived(spec: Path, compact: str, folder: Path) -> None:
    subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(spec), "--format", "c", "--no-cache",
                    "--functions", ",".join(FUNCTIONS), "--compact", compact, "-o", str(folder)],
                   check=True, capture_output=True)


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
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        for joints in [int(j) for j in arguments.joints.split(",") if j]:
            spec = work / f"general{joints}.yaml"
            spec.write_text(examples.random_chain_description(1, "dh", links=joints, general=True))
            compare(f"general{joints}", spec, work, arguments.repeat, arguments.native)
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
