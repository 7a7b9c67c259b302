"""The generated energy(q, qd) -> (T, V) (issue 15): against Pinocchio's computeKineticEnergy and
computePotentialEnergy for chains in both DH conventions, and G = dV/dq for every spec, in
Python and C."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import generated_and_pinocchio, pinocchio_chains, ALL_SPECS, code_equations_of
from generated import import_python

pin = pytest.importorskip("pinocchio")



@pytest.mark.parametrize("name, source", pinocchio_chains((3, 4)), ids=lambda x: x if isinstance(x, str) else "")
def test_energies_equal_pinocchios(name, source, tmp_path):
    python, c, model, data = generated_and_pinocchio(name, source, tmp_path)
    params = c.params()
    rng = np.random.default_rng(15)
    for _ in range(10):
        q, v = rng.uniform(-np.pi, np.pi, model.nq), rng.uniform(-2, 2, model.nq)
        T, V = pin.computeKineticEnergy(model, data, q, v), pin.computePotentialEnergy(model, data, q)
        ours = python.energy(q, v)
        assert ours == pytest.approx((T, V), rel=1e-9, abs=1e-9)
        _, (T_c, V_c) = c.outputs("energy", [q, v], (1, 1), params)
        assert (T_c[0], V_c[0]) == pytest.approx((T, V), rel=1e-9, abs=1e-9)
    batch = rng.uniform(-1, 1, (4, model.nq))
    T_batch, V_batch = python.energy(batch, batch)
    assert T_batch.shape == V_batch.shape == (4,)
    assert T_batch[2] == pytest.approx(python.energy(batch[2], batch[2])[0], rel=1e-12)


@pytest.mark.parametrize("path", ALL_SPECS, ids=lambda p: p.stem)
def test_the_potential_energy_is_the_one_G_comes_from(path, tmp_path):
    """G = dV/dq by central differences of the generated V; T = q'^T D q' / 2."""
    equations = code_equations_of(path)
    module = import_python(equations, tmp_path)
    n = len(equations.model.coordinates)
    missing = {p.symbol.name: 1.3 for p in equations.model.parameters if p.default is None}
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, v = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        T, V = module.energy(q, v, missing)
        assert T == pytest.approx(v @ module.D(q, missing) @ v / 2, rel=1e-12, abs=1e-12)
        h = 1e-6
        gradient = [(module.energy(q + e, v, missing)[1] - module.energy(q - e, v, missing)[1]) / (2 * h)
                    for e in h * np.eye(n)]
        assert np.allclose(gradient, module.G(q, missing), rtol=1e-6, atol=1e-6)
