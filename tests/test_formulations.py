"""The two formulations give the same equations: the expanded one (what people read, and the code
of small systems) and the recursive one (nested body-frame products, C q' by Newton-Euler and C
as half its Jacobian in q', the code of dense arms). Symbolically here, entry by entry; numerically against Pinocchio for the
arms in test_chains, and in the random systems of test_fuzz_systems."""

from __future__ import annotations

import pytest

from conftest import LONG, SPECS, EXPANDABLE_SPECS, equations_of
from lagrangegen.algebra import E, to_engine
from lagrangegen.derivation import derive, derive_for_code
from lagrangegen.model import build_model
from lagrangegen.spec import load_spec
from lagrangegen.trig import canonical

# The PUMA's recursive C expands to thousands of terms: it is compared numerically (test_chains).
SMALL = [p for p in EXPANDABLE_SPECS if p.stem != "puma560"]


@pytest.mark.parametrize("path", SMALL, ids=lambda p: p.stem)
def test_recursive_formulation_gives_the_expanded_equations(path):
    expanded = equations_of(path)
    recursive = derive(build_model(load_spec(path), expanded=False))
    assert not recursive.model.expanded
    for name, reference_name in [*zip("DCGFB", "DCGFB"), ("D_with_C", "D")]:
        ours, reference = getattr(recursive.engine, name), getattr(expanded.engine, reference_name)
        assert ours.shape == reference.shape
        for index, (a, b) in enumerate(zip(ours, reference)):
            assert canonical(a - b) == 0, (name, index, a, b)
    velocities = E.Matrix([to_engine(v) for v in expanded.model.velocities])
    for index, (a, b) in enumerate(zip(recursive.engine.bias_forces, expanded.engine.C * velocities + expanded.engine.G)):
        assert canonical(a - b) == 0, ("C q' + G", index)


def test_recursive_formulation_differs_in_form():
    """Not a copy of the expanded one: its entries are nested products, left unexpanded."""
    path = SPECS / "arm3_symbolic.yaml"
    recursive = derive(build_model(load_spec(path), expanded=False))
    expanded = equations_of(path)
    assert any(a != b for a, b in zip(recursive.engine.C, expanded.engine.C))


def cheapest_per_function(equations):
    """For each generated function: (operations of the one code made, of each formulation's; a
    solving function's with D's factorization counted, and by the articulated-body recursion)."""
    from lagrangegen.emit.code import (CodeNames, _plan, _routine, _tape, articulated, coordinate_parents,
                                       factorization_operations, has_identification, routines)
    names = CodeNames(equations)
    solving = factorization_operations(coordinate_parents(equations))
    made = {r.name: sum(r.operation_counts()) + (solving if r.function.solves and not articulated(r) else 0)
            for r in routines(equations, names)}
    each: dict = {}
    for candidate in [equations, equations.alternative]:
        if candidate is not None:
            _, plan, derived = _plan(candidate, names, has_identification(equations))
            for function, outputs in plan:
                if outputs is not None:  # (the regressor and derivatives: the recursive formulation's)
                    routine = _routine(function, outputs, candidate, names,
                                       _tape(candidate, derived if candidate is equations else ()))
                    each.setdefault(function.name, []).append(sum(routine.operation_counts())
                                                              + (solving if function.solves else 0))
                    if function.solves and candidate is equations and equations.engine.articulated is not None:
                        qdd, pivots = equations.engine.articulated
                        by_recursion = _routine(function, {"qdd": qdd, "pivots": pivots}, equations, names)
                        each[function.name].append(sum(by_recursion.operation_counts()))
    return {name: (made[name], each[name]) for name in made}


@pytest.mark.parametrize("path", [*EXPANDABLE_SPECS, "random5"], ids=lambda p: getattr(p, "stem", p))
def test_code_takes_the_cheaper_formulation_function_by_function(path, write_spec):
    """Both formulations are derived where expanding is affordable, and each function's code is
    the cheaper one's: the CSE skipped for a formulation that cannot win never skips the winner."""
    if path == "random5":
        from lagrangegen.examples import random_chain_description
        path = write_spec(random_chain_description(3, "dh"))
    equations = derive_for_code(load_spec(path))
    assert equations.formulation == "recursive"
    for name, (made, each) in cheapest_per_function(equations).items():
        assert made == min(each), (name, made, each)


def test_the_expanded_formulation_is_tried_only_where_expanding_is_affordable(write_spec):
    assert derive_for_code(load_spec(SPECS / "puma560.yaml")).alternative.formulation == "expanded"
    assert derive_for_code(load_spec(SPECS / "two_link_planar.yaml")).alternative is not None
    from lagrangegen.examples import planar_arm  # relative angles: the expansion of a 6R arm's D is 120,000 terms
    assert derive_for_code(load_spec(write_spec(planar_arm(6)))).alternative is None
    assert derive_for_code(load_spec(SPECS / "panda.yaml")).alternative is None


# Found by test_fuzz_systems: SymEngine's derivative left a sum nested inside a sum here, and its
# CSE then dropped terms of C (fixed by algebra.rebuilt before every CSE).
NESTED_SUM = """
name: random_chain
parameters: {g: 9.81}
chain:
  convention: dh
  links:
    - {joint: revolute, coordinate: q1, alpha: pi/2, mass: 1, com: [0.1, 0, 0], inertia: [0.02, 0.03, 0.04]}
    - {joint: revolute, coordinate: q2, alpha: pi/2, mass: 1, com: [0.1, 0, 0], inertia: [0.02, 0.03, 0.04]}
    - {joint: prismatic, coordinate: q3, alpha: -pi/2, theta: 0.2, mass: 1, com: [0.1, 0, 0], inertia: [0.02, 0.03, 0.04]}
"""


def test_generated_code_of_the_recursive_formulation_keeps_every_term(write_spec, tmp_path):
    import numpy as np

    from generated import close, import_python
    path = write_spec(NESTED_SUM)
    recursive = derive(build_model(load_spec(path), expanded=False))
    module = import_python(recursive, tmp_path)
    q, qd = np.array([0.27392337, -0.46042657, -0.91805295]), np.array([-0.96694473, 0.62654048, 0.82551115])
    state = dict(zip(recursive.model.coordinates + recursive.model.velocities, np.concatenate([q, qd])))
    reference = np.array(equations_of(path).C.xreplace(state).evalf(), dtype=float)
    assert close(module.C(q, qd), reference)


def test_no_temporary_of_the_generated_code_is_a_number_or_a_name():
    """SymEngine's CSE leaves some temporaries equal to 0 (the SCARA's recursive code had four):
    they are substituted away, since a C compiler cannot fold 0 * x (x might be infinite)."""
    from lagrangegen.emit.code import Assignment, CodeNames, routines
    recursive = derive(build_model(load_spec(SPECS / "scara.yaml"), expanded=False))
    for routine in routines(recursive, CodeNames(recursive)):
        constant = [s.name for s in routine.steps if isinstance(s, Assignment) and (s.value.is_Number or s.value.is_Symbol)]
        assert not constant, (routine.name, constant)


def test_a_number_times_a_sum_is_multiplied_out_where_that_saves_an_operation():
    from lagrangegen.emit.code import numbers_distributed
    a, b = E.Symbol("a"), E.Symbol("b")
    assert numbers_distributed(2 * (3 * a + 5 * b)) == 6 * a + 10 * b
    assert numbers_distributed(a + 2 * (3 * a + 5 * b) * b) == a + 2 * (3 * a + 5 * b) * b  # not a plain product
    assert numbers_distributed(2 * (a + b)) == 2 * (a + b)  # would cost one more


@pytest.mark.parametrize("seed", [6, 7] if LONG else [6])
def test_the_same_arm_in_four_forms_gives_the_same_equations_and_code_cost(seed, tmp_path):
    """A random arm as a standard-DH chain, a modified-DH chain, bodies on joints and a URDF:
    the same D, C, G at random states (against Pinocchio's model of the DH table too), and code
    of the same cost within 5 % (one tree model inside: each link in the frame at its joint). The
    URDF writes the twists as doubles (1.5707963267948966): read with --right-angles, as pi/2."""
    import numpy as np

    import pinocchio as pin
    from generated import import_python
    from lagrangegen.emit.code import CodeNames, routines
    from lagrangegen.examples import pinocchio_model, same_arm_four_ways
    from lagrangegen.spec.schema import Name
    costs, modules = {}, {}
    compared = ("D", "C", "G", "DCG", "forward_dynamics", "inverse_dynamics")  # (only these derived)
    for form, (name, text) in same_arm_four_ways(seed).items():
        path = tmp_path / name
        path.write_text(text)
        equations = derive_for_code(load_spec(path, right_angles=form == "urdf"),
                                    functions=tuple(Name(f, None) for f in compared))
        costs[form] = {r.name: sum(r.operation_counts()) for r in routines(equations, CodeNames(equations))}
        (tmp_path / form).mkdir()
        modules[form] = import_python(equations, tmp_path / form)
    reference = pinocchio_model(tmp_path / "arm_dh.yaml")
    data = reference.createData()
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, qd = rng.uniform(-1.5, 1.5, (2, 6))
        D = pin.crba(reference, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        for form, module in modules.items():
            assert np.allclose(module.D(q), D, atol=1e-10), form
            assert np.allclose(module.C(q, qd), pin.computeCoriolisMatrix(reference, data, q, qd), atol=1e-10), form
            assert np.allclose(module.G(q), pin.computeGeneralizedGravity(reference, data, q), atol=1e-10), form
    for function in ("DCG", "forward_dynamics", "inverse_dynamics"):
        counts = [cost[function] for cost in costs.values()]
        assert max(counts) <= 1.05 * min(counts), (function, costs)


def test_explicit_bodies_name_their_shared_subexpressions_once(write_spec):
    """A body turned by 12 rotations: D, C and G of the recursive formulation come in terms of
    intermediates named once (each generated function's CSE then reads small expressions, not the
    12-rotation product again), and they keep their values."""
    from lagrangegen.examples import turned_body
    path = write_spec(turned_body(12))
    for_code = derive_for_code(load_spec(path))
    assert for_code.formulation != "expanded" and for_code.engine.intermediates
    assert max(E.count_ops(e) for e in (*for_code.engine.D, *for_code.engine.C)) < 100
    plain = derive(build_model(load_spec(path), expanded=False))  # no tape: nested as built
    symbols = sorted(plain.engine.D.free_symbols | plain.engine.C.free_symbols, key=str)
    values = {s: 0.1 * k + 0.3 for k, s in enumerate(symbols)}
    written = dict(for_code.engine.intermediates)
    for ours, reference in zip((*for_code.engine.D, *for_code.engine.C), (*plain.engine.D, *plain.engine.C)):
        while ours.free_symbols & written.keys():
            ours = ours.xreplace({s: written[s] for s in ours.free_symbols & written.keys()})
        assert abs(float(ours.xreplace(values)) - float(reference.xreplace(values))) < 1e-9


def test_the_regressor_of_explicit_bodies_shares_the_intermediates_of_their_equations(write_spec):
    """A body turned by 20 rotations: its regressor Y is built from the same rates as C (each
    body's accelerations differentiated once, model.bodies) and named in D's CSE, so Y needs few
    intermediates that D, C and G do not (two CSEs of equal copies: about as many again)."""
    from lagrangegen.algebra import needed_intermediates
    from lagrangegen.examples import turned_body
    engine = derive_for_code(load_spec(write_spec(turned_body(20)))).engine
    needed = lambda matrices: {s for s, _ in needed_intermediates([e for m in matrices for e in m], engine.intermediates)[0]}
    equations, regressor = needed((engine.D, engine.C, engine.G)), needed((engine.regressor.Y,))
    assert len(regressor - equations) < 0.2 * len(equations), (len(regressor - equations), len(equations))


def test_bodies_with_the_same_jacobian_columns_add_their_masses_first(write_spec):
    """An arm in absolute angles: link j's Jacobian column is the same for every body beyond it.
    The recursive D, C and C q' + G take (m_a + m_b + ...) L_j . R_k once (weighted_products),
    so they grow like n^2 in the links, not n^3 (a product per body), and they are still the
    expanded equations."""
    from lagrangegen.emit.code import unshared_operations
    from lagrangegen.examples import planar_arm
    sizes = []
    for n in (6, 12):
        equations = derive(build_model(load_spec(write_spec(planar_arm(n, absolute=True))), expanded=False))
        sizes.append(unshared_operations({"D": equations.engine.D, "C": equations.engine.C,
                                          "bias": equations.engine.bias_forces}))
    assert sizes[1] < 5 * sizes[0], sizes  # twice the links: n^2 four times the terms, n^3 eight
    path = write_spec(planar_arm(4, absolute=True))
    recursive, expanded = derive(build_model(load_spec(path), expanded=False)), equations_of(path)
    velocities = E.Matrix([to_engine(v) for v in expanded.model.velocities])
    for ours, reference in [(recursive.engine.D, expanded.engine.D), (recursive.engine.C, expanded.engine.C),
                            (recursive.engine.bias_forces, expanded.engine.C * velocities + expanded.engine.G)]:
        for index, (a, b) in enumerate(zip(ours, reference)):
            assert canonical(a - b) == 0, index


def test_large_functions_cut_from_one_shared_cse_compute_what_their_own_would(tmp_path, monkeypatch):
    """Above emit.code.CUT_ABOVE, the functions of the recursive formulation are cut from one CSE
    of all their outputs (the tape eliminated once). With the bound at 0 every function of the
    PUMA is: each gives the values of its own CSE's code, at no more than 2 % more operations,
    and those that share temporaries write each one the same."""
    import numpy as np
    from generated import import_python, load_module
    import lagrangegen.emit.code as code
    from lagrangegen.emit.python import render_python

    equations = derive_for_code(load_spec(SPECS / "puma560.yaml"))
    names = code.CodeNames(equations)
    own = {r.name: r for r in code.routines(equations, names)}
    own_module = import_python(equations, tmp_path)
    monkeypatch.setattr(code, "CUT_ABOVE", 0)
    names = code.CodeNames(equations)
    cut = {r.name: r for r in code.routines(equations, names)}
    recursive = [name for name, r in cut.items() if r.formulation == "recursive" and r.steps]
    assert len(recursive) >= 8 and "inverse_dynamics_derivatives" in recursive
    assignments = {}
    for name in recursive:
        assert sum(cut[name].operation_counts()) <= 1.02 * sum(own[name].operation_counts()), name
        for step in cut[name].steps:
            if isinstance(step, code.Assignment):
                assert assignments.setdefault(step.name, step.value) == step.value, (name, step.name)
    assert len(assignments) < sum(sum(isinstance(s, code.Assignment) for s in cut[n].steps) for n in recursive)
    folder = tmp_path / "cut"
    folder.mkdir()
    path = folder / "cut_puma.py"
    path.write_text(render_python(equations))
    cut_module = load_module(path, "generated_cut_puma")
    rng = np.random.default_rng(3)
    n, m = len(equations.model.velocities), len(equations.model.inputs)
    arguments = {"q": rng.uniform(-1, 1, n), "qd": rng.uniform(-1, 1, n), "qdd": rng.uniform(-1, 1, n),
                 "u": rng.uniform(-1, 1, m)}
    for name in recursive:
        inputs = [arguments[a] for a in cut[name].arguments]
        ours, theirs = getattr(cut_module, name)(*inputs), getattr(own_module, name)(*inputs)
        for a, b in zip(ours if isinstance(ours, tuple) else (ours,), theirs if isinstance(theirs, tuple) else (theirs,)):
            assert np.allclose(a, b, rtol=1e-11, atol=1e-11), name
