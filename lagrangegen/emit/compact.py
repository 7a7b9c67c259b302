"""Compact C: D, C, G, DCG, inverse and forward dynamics as loops over a table of the links'
constants (templates/c/compact.c.j2) instead of straight-line code: a few tens of kilobytes
whatever the robot, compiled in a second, where straight-line code grows to megabytes that gcc
takes minutes and gigabytes to compile, and that a call must fetch from memory when the
program's other work has evicted it from the caches.

The table is read off the joints of the recursions (model.chain.Joint) and checked: each joint
turns about or slides along a fixed unit axis of its link, its placement at q = 0 times that
motion, so that the loops (the recursions of derivation.spatial and derivation.articulated on
numbers) compute the same equations. What the links do not give (springs' and potential terms'
forces, F, B u) stays straight-line code, small beside them.

Which functions are compact is decided by `compact_functions`: by the straight-line routine's
operations and code size against the loops' measured cost (benchmarks/compact.py), or as the
user says (`--compact always|never`). Measured with the code in the caches, the straight-line
code is faster at every size tried (2-4x, up to the TIAGo dual's 101 joints); with the caches
evicted before each call, as a program's other work between two control steps does, the loops
are faster from about 10 joints. `auto` takes the loops where the straight-line code could not
stay cached even so (larger than the second-level cache) and they would win.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from lagrangegen.algebra import E, replaced, to_engine
from lagrangegen.derivation import Equations
from lagrangegen.derivation.articulated import applies
from lagrangegen.derivation.spatial import columns, tree_parents
from lagrangegen.emit.code import articulated, factorization_operations
from lagrangegen.emit.functions import GeneratedFunction
from lagrangegen.emit.printers import c_code

# The functions that have a compact form, and the straight-line parts each needs beside the loops.
COMPACT = ("D", "C", "G", "DCG", "inverse_dynamics", "forward_dynamics")
RESTS = {  # the part of a compact function the links do not give, an internal straight-line function
    "G": GeneratedFunction("tree_rest_G", ("q",), ("G",), "", "The springs' and potential terms' forces.",
                           internal=True),
    "inverse_dynamics": GeneratedFunction("tree_rest_tau", ("q", "qd"), ("tau",), "",
                                          "F and the springs' and potential terms' forces.", internal=True),
    "forward_dynamics": GeneratedFunction("tree_rest_rhs", ("q", "qd", "u"), ("rhs",), "",
                                          "B u - F - the springs' and potential terms' forces.", internal=True),
}
RESTS["DCG"] = RESTS["G"]


@dataclass(frozen=True)
class LinkTable:
    """What compact.c.j2 writes: the links' constants (numbers as C text, a parameter's entry 0
    there and set by `filled`), the parameters those read (local, field), gravity."""

    links: tuple[dict, ...]
    filled: tuple[tuple[str, str], ...]  # (C lvalue, C expression of the parameters' locals)
    parameters: tuple[tuple[str, str], ...]
    gravity: tuple[str, ...]  # in the base's axes: numbers, or C expressions of these parameters' locals
    gravity_parameters: tuple[tuple[str, str], ...]

    @property
    def count(self) -> int:
        return len(self.links)


def recursive_equations(equations: Equations) -> Equations | None:
    """The formulation whose model carries the joints of the recursions (not expanded)."""
    for candidate in (equations, equations.alternative):
        if candidate is not None and not candidate.model.expanded and candidate.model.joints is not None:
            return candidate
    return None


def link_table(equations: Equations, names) -> LinkTable | None:
    """The table of the system's links, or None where the loops do not give its equations: no
    tree of joints each moved by its own coordinate, a floating base, constraints, kinetic
    terms of the description's own, or a joint that does not turn or slide about a fixed axis."""
    recursive = recursive_equations(equations)
    if recursive is None:
        return None
    model = recursive.model
    joints = model.joints
    n = len(model.velocities)
    if (model.free_flyer is not None or model.constraints or model.extra_kinetic != 0
            or not applies(joints, n)):
        return None
    coordinates = [to_engine(q) for q in model.coordinates]
    parameters = [to_engine(p.symbol) for p in model.parameters]
    sample = _sample_values(model)
    parents = tree_parents(joints)
    in_code = {s: E.Symbol(name) for s, name in names.engine_of.items()}
    links, filled, used = [], [], set()

    def entry(value, target: str | None, read: set | None = None) -> str:
        """A number as C text; a parameter's entry "0.0", set by `filled` (or, without a
        target, its C expression)."""
        if not value.free_symbols:
            return repr(float(value))
        value = E.expand(value)
        if value.free_symbols - set(parameters):
            raise _NotCompact
        if not value.free_symbols:
            return repr(float(value))
        (used if read is None else read).update(value.free_symbols)
        if target is None:
            return c_code(replaced(value, in_code))
        filled.append((target, c_code(replaced(value, in_code))))
        return "0.0"

    try:
        rows = []  # the moving links, parents first, in engine numbers and expressions
        # per joint: (its row, or -1 for the base; rotation and origin of its table frame there):
        # a fixed joint's link is lumped into its parent's (its children placed there), so the
        # loops visit only moving links
        host = []
        turns = []  # per joint, Q: its table frame in its joint's (Q e_z = the joint's axis)
        for k, joint in enumerate(joints):
            motion = columns(joint)
            prismatic, axis, coordinate = 0, E.zeros(3, 1), None
            if motion:
                (index, (angular, linear)), = motion
                coordinate = coordinates[index]
                prismatic = int(all(a == 0 for a in angular))
                axis = linear if prismatic else angular
                if not prismatic and any(b != 0 for b in linear):
                    return None  # a screw, or a turn about an axis off the link's origin
                if any(a.free_symbols for a in axis):
                    return None  # (an axis set by a parameter: the table's frames are numbers)
            rotation0 = joint.rotation.subs({coordinate: 0}) if coordinate is not None else joint.rotation
            offset0 = joint.offset.subs({coordinate: 0}) if coordinate is not None else joint.offset
            if not _moves_as_table_says(joint, coordinate, prismatic, axis, rotation0, offset0, sample):
                return None
            turn = _turned_to_z([float(a) for a in axis]) if motion else E.eye(3)
            turns.append(turn)
            above, placed_rotation, placed_offset = (host[parents[k]] if parents[k] >= 0
                                                     else (-1, E.eye(3), E.zeros(3, 1)))
            # in the table frames: the parent's (turned to z, and where it is lumped), this joint's turned to z
            in_parent = placed_rotation * (turns[parents[k]].T if parents[k] >= 0 else E.eye(3))
            rotation0, offset0 = in_parent * rotation0 * turn, placed_offset + in_parent * offset0
            mass, moment, rotational = joint.inertia
            inertia = (mass, turn.T * moment, turn.T * rotational * turn)
            if not motion:  # (its inertia is its carrier's already: model.chain.fixed_links_carried)
                host.append((above, rotation0, offset0))
                continue
            host.append((len(rows), E.eye(3), E.zeros(3, 1)))
            rows.append({"parent": above, "index": motion[0][0], "axis": 5 if prismatic else 2, "R": rotation0,
                         "P": offset0, "inertia": inertia, "armature": to_engine(joint.armature)})
        for k, row in enumerate(rows):
            where = f"links[{k}]"
            mass, moment, rotational = row["inertia"]
            links.append({
                "parent": row["parent"], "index": row["index"], "axis": row["axis"],
                "R": [entry(row["R"][i, j], f"{where}.R[{3 * i + j}]") for i in range(3) for j in range(3)],
                "P": [entry(row["P"][i], f"{where}.P[{i}]") for i in range(3)],
                "m": entry(mass, f"{where}.m"),
                "h": [entry(moment[i], f"{where}.h[{i}]") for i in range(3)],
                "J": [entry(rotational[i, j], f"{where}.J[{3 * i + j}]") for i in range(3) for j in range(3)],
                "armature": entry(row["armature"], f"{where}.armature"),
            })
        gravity = model.joints_gravity if model.joints_gravity is not None else E.zeros(3, 1)
        gravity_read = set()
        gravity = [entry(gravity[i], None, gravity_read) for i in range(3)]
    except _NotCompact:
        return None
    reading = lambda symbols: tuple((names.engine_of[s], names.field_of[p.symbol])
                                    for s, p in zip(parameters, model.parameters) if s in symbols)
    return LinkTable(tuple(links), tuple(filled), reading(used), tuple(gravity), reading(gravity_read))


def _turned_to_z(axis: list[float]):
    """A rotation Q (3 x 3, engine numbers) with Q e_z = axis (unit): the table's frame of a link,
    in which its joint turns about z or slides along it (the loops then read one component where
    they would take a product with the axis). Exact for an axis along a coordinate axis."""
    for k in range(3):
        if abs(abs(axis[k]) - 1.0) < 1e-15:
            first = [0, 0, 0]
            first[(k + 1) % 3] = 1
            z = [0, 0, 0]
            z[k] = 1 if axis[k] > 0 else -1
            break
    else:
        z = axis
        helper = [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0]
        along = sum(h * a for h, a in zip(helper, axis))
        first = [h - along * a for h, a in zip(helper, axis)]
        size = sum(f * f for f in first) ** 0.5
        first = [f / size for f in first]
    second = [z[1] * first[2] - z[2] * first[1], z[2] * first[0] - z[0] * first[2], z[0] * first[1] - z[1] * first[0]]
    number = lambda x: E.Integer(x) if isinstance(x, int) else E.Float(x)
    return E.Matrix([[number(first[i]), number(second[i]), number(z[i])] for i in range(3)])


class _NotCompact(Exception):
    """A table entry depends on the coordinates: the joint is not one the loops model."""


def _sample_values(model) -> dict:
    """Numbers for the parameters (their defaults, else arbitrary but fixed ones) and coordinates."""
    draw = random.Random(0)
    values = {}
    for parameter in model.parameters:
        value = parameter.default if parameter.default is not None else draw.uniform(0.5, 1.5)
        values[to_engine(parameter.symbol)] = E.Float(float(value))
    for q in model.coordinates:
        values[to_engine(q)] = E.Float(draw.uniform(-2.0, 2.0))
    return values


def _moves_as_table_says(joint, coordinate, prismatic, axis, rotation0, offset0, sample) -> bool:
    """Whether the joint's placement at the sampled state is rotation0 times a turn of q about
    the unit `axis` (origin fixed), or rotation0 with the origin slid by rotation0 axis q."""
    number = lambda e: complex(e.subs(sample))
    if coordinate is None:
        return True
    axis_values = [number(a).real for a in axis]
    if abs(sum(a * a for a in axis_values) - 1.0) > 1e-9:
        return False
    q = number(coordinate).real
    s, c = E.sin(E.Float(q)), 1 - E.cos(E.Float(q))
    a = E.Matrix(axis)
    if prismatic:
        turn, offset = E.eye(3), offset0 + rotation0 * a * E.Float(q)
    else:
        skew = E.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        turn, offset = E.eye(3) + skew * s + skew * skew * c, offset0
    expected_rotation = rotation0 * turn
    scale = 1.0 + max(abs(number(e)) for e in list(offset0) + [E.Integer(1)])
    return (all(abs(number(x - y)) < 1e-9 for x, y in zip(joint.rotation, expected_rotation))
            and all(abs(number(x - y)) < 1e-9 * scale for x, y in zip(joint.offset, offset)))


def rest_outputs(equations: Equations, function: str) -> dict:
    """{key: engine matrix} of the straight-line part beside the loops of a compact function."""
    recursive = recursive_equations(equations)
    model = recursive.model
    engine = recursive.engine
    n = len(model.velocities)
    coordinates = [to_engine(q) for q in model.coordinates]
    potential = to_engine(model.potential)
    springs = E.Matrix([potential.diff(x) for x in coordinates]) if potential != 0 else E.zeros(n, 1)
    if RESTS[function].name == "tree_rest_G":
        return {"G": springs}
    if function == "inverse_dynamics":
        return {"tau": engine.F + springs}
    inputs = (engine.B * E.Matrix([to_engine(i.symbol) for i in model.inputs]) if model.inputs
              else E.zeros(n, 1))
    return {"rhs": inputs - engine.F - springs}


def compact_functions(made, table: LinkTable, choice: str) -> set[str]:
    """The names of the functions to write as loops: where they apply, those the cost model
    finds faster ("auto"), all ("always")."""
    candidates = {routine.name for routine in made if routine.name in COMPACT}
    if choice == "always":
        return candidates
    return {routine.name for routine in made if routine.name in candidates and cheaper(routine, table)}


# The cost model: nanoseconds per call of gcc -O2 code, measured by benchmarks/compact.py on this
# project's 2-core machine (random general chains of 6 to 30 joints, the TIAGo dual; only the
# ratios matter). Straight-line code: per operation after CSE, 0.34-0.48 whatever the size while
# its machine code stays in the caches (500 KB of it, streamed in order, cost no more per
# operation than 30 KB); about 10 bytes of machine code per operation. Code that does not stay
# in the core's second-level cache between calls (larger than it) is fetched from memory on
# every call: 0.30 ns per byte measured with the caches evicted before each call (2.6 us + 0.30
# ns per byte over the hot time, 6 to 101 joints).
NS_PER_OPERATION = 0.40
BYTES_PER_OPERATION = 10
CACHE_KEEPS_BYTES = 1 << 20
NS_PER_BYTE_FROM_MEMORY = 0.30
# The loops (their code and table stay cached): per link, and per (link, ancestor) pair walked
# by D's and C's columns.
NS_PER_LINK = {"forces": 170.0, "inertia": 135.0, "christoffel": 245.0, "accelerations": 490.0,
               # linearize's solve (benchmarks/compact.py --solve, 7-30 joints: 340-500 ns per link,
               # 60-78 per link and column): the links' placements and articulated inertias once,
               # then each column
               "articulated": 430.0, "solve": 72.0}
NS_PER_PAIR = {"inertia": 52.0, "christoffel": 160.0}
# the passes over the links each function makes (compact.c.j2: tree_inertia without and with C,
# tree_forces, tree_accelerations), and the arguments the loops read
PASSES = {"D": ("inertia",), "C": ("christoffel",), "G": ("forces",), "DCG": ("christoffel", "forces"),
          "inverse_dynamics": ("forces",), "forward_dynamics": ("accelerations",)}
LOOPS_READ = {"D": ("q",), "C": ("q", "qd"), "G": ("q",), "DCG": ("q", "qd"), "inverse_dynamics": ("q", "qd", "qdd"),
              "forward_dynamics": ("q", "qd")}


def template_facts(table: LinkTable, looped: set, solve: bool = False) -> dict:
    """What compact.c.j2 reads: the table, and which of its passes the looped functions and
    linearize (`solve`: by the links' articulated inertias) call (only those are written: an
    unused static function is a warning)."""
    passes = {kind for name in looped for kind in PASSES[name]}
    inertia, forces, accelerations = bool(passes & {"inertia", "christoffel"}), "forces" in passes, "accelerations" in passes
    return dict(vars(table), count=table.count, inertia=inertia, forces=forces, accelerations=accelerations,
                solve=solve, articulated=accelerations or solve, rigid=inertia or forces or accelerations)


def straight_line_nanoseconds(operations: int) -> float:
    """Straight-line code's time per call, by the cost model."""
    streamed = max(0, operations * BYTES_PER_OPERATION - CACHE_KEEPS_BYTES)
    return NS_PER_OPERATION * operations + NS_PER_BYTE_FROM_MEMORY * streamed


def loop_nanoseconds(function: str, table: LinkTable) -> float:
    """The loops' time per call of a function, by the cost model."""
    pairs = 0
    for link in table.links:
        above = link["parent"]
        while link["index"] >= 0 and above >= 0:
            pairs += 1
            above = table.links[above]["parent"]
    return sum(NS_PER_LINK[kind] * table.count + NS_PER_PAIR.get(kind, 0.0) * pairs for kind in PASSES[function])


def cheaper(routine, table: LinkTable) -> bool:
    """Whether the loops take less time per call than the routine's straight-line code."""
    return loop_nanoseconds(routine.name, table) < straight_line_nanoseconds(sum(routine.operation_counts()))


def solves_by_links(made, table: LinkTable, looped: set, parents: list[int], inputs: int, choice: str) -> bool:
    """Whether linearize solves D X = [d(B u)/dq - dtau/dq, -dtau/dq', B] (2 n + m columns) by
    the links' articulated inertias (tree_solve: O(links) per column) rather than by D's LDL^T
    factor (O(n^2) per column, and D and its factorization where forward dynamics does not leave
    them): by the cost model ("auto"), wherever the table applies ("always")."""
    if choice == "always":
        return True
    by_name = {routine.name: routine for routine in made}
    n = len(parents)
    columns = 2 * n + inputs
    substitutions = factorization_operations(parents, right_sides=columns) - factorization_operations(parents, 0)
    factoring = NS_PER_OPERATION * substitutions
    dynamics = by_name.get("forward_dynamics")
    if dynamics is None or dynamics.name in looped or articulated(dynamics):  # D is made and factored anew
        factoring += (loop_nanoseconds("D", table) if "D" in looped
                      else straight_line_nanoseconds(sum(by_name["D"].operation_counts())))
        factoring += NS_PER_OPERATION * factorization_operations(parents, 0)
    links = NS_PER_LINK["articulated"] * table.count + NS_PER_LINK["solve"] * table.count * columns
    return links < factoring
