"""The compiled mesh histories of recorded lanes (simulation/histories.py) equal the NumPy ones of a
scalar run (analysis.response) on the same saved states, in contact, in the backlash and on the back
flank, with the damping gate on and off: deflections and rates to round-off (1e-14 of their range:
the six products of a mesh row are added in another order), the contact state exactly, forces to
1e-12 of their largest value (F = k (delta - b) loses digits where delta is close to b)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from epicycle import preset
from epicycle.analysis.response import RunInfo, _dataset
from epicycle.analysis.static import static_equilibrium
from epicycle.assembly import assemble
from epicycle.simulation import SolverOptions, plan, tables

pytestmark = pytest.mark.physics


def random_saves(model, rng: np.random.Generator, count: int) -> np.ndarray:
    """(count, 2n) states around the static equilibrium: mesh deflections of a few backlashes."""
    n = model.n
    q0 = static_equilibrium(model, with_errors=True).q
    rot = np.arange(n) % 3 == 2
    dq, dv = np.where(rot, 4e-3, 2e-4), np.where(rot, 2.0, 0.05)
    return np.stack([np.concatenate([q0 + dq * rng.standard_normal(n), dv * rng.standard_normal(n)])
                     for _ in range(count)])


@pytest.mark.parametrize("mesh_damping", ["always", "contact"])
def test_compiled_histories_equal_the_numpy_ones(mesh_damping: str) -> None:
    gs = preset("ravigneaux-paper").with_speed(4000.0)
    model = assemble(gs.replace(options=dataclasses.replace(gs.options, mesh_damping=mesh_damping)))
    opts = SolverOptions(record_periods=1, settle_periods=0, samples_per_mesh_period=4)
    pl = plan(model, opts)
    tabs = tables(model, pl, True)
    n_saves = pl.steps_per_period // pl.save_every
    saves = random_saves(model, np.random.default_rng(7), n_saves)
    info = RunInfo.from_plan(model.gearset, model, pl, opts)
    ref = _dataset(model, pl, saves, tabs, info, compiled=False)
    new = _dataset(model, pl, saves, tabs, info, compiled=True)
    assert set(np.unique(ref.contact.values)) == {-1, 0, 1}  # every region exercised
    assert np.array_equal(new.contact.values, ref.contact.values)
    for name, tol in (("mesh_deflection", 1e-14), ("mesh_deflection_rate", 1e-14), ("mesh_force", 1e-12),
                      ("mesh_damping_force", 1e-12)):
        a, b = ref[name].values, new[name].values
        assert np.max(np.abs(a - b)) <= tol * np.max(np.abs(a)), name
    gated = (ref.contact.values == 0) & (ref.mesh_damping_force.values == 0.0)
    assert gated.any() == (mesh_damping == "contact")  # the gate switched damping off while apart
    assert np.array_equal(new.mesh_damping_force.values == 0.0, ref.mesh_damping_force.values == 0.0)
    for name in ("displacement", "velocity", "time"):
        assert np.array_equal(new[name].values, ref[name].values)
