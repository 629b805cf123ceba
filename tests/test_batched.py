"""The batched kernels (kernel/batched.py, kernel/generated.py) against the scalar kernel.

A lane of a batch must follow the scalar kernel's trajectory of its own model. It does so to
rounding, not bit for bit: both kernels are compiled with the same fastmath set (contraction into
fused multiply-adds, reassociation), and LLVM contracts and orders the sums of the vector code
differently from the scalar code. One RK4 step differs by at most a few units in the last place
(measured: <= 2e-15 of the largest value of each group of freedoms), which the tests bound by
1e-14; over an excitation period (2304 steps) these differences accumulate to a few 1e-14
(bounded by 1e-12). Lanes never mix: a lane's result does not depend on the other lanes, bit for
bit.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from epicycle.simulation import SolverOptions, plan, run, tables
from epicycle.analysis.static import static_equilibrium
from epicycle.assembly import assemble
from epicycle.kernel import rk4
from epicycle.simulation.batch import (
    BatchMemoryError,
    LaneDivergence,
    batch_memory,
    batch_plan,
    batch_tables,
    prepare_batch,
    run_batch,
    static_states,
)
from epicycle.kernel.batch_pack import batch_arrays
from epicycle.kernel.batched import rk4_batch
from epicycle.kernel.generated import GeneratedKernel, from_chunks, to_chunks
from epicycle.kernel.pack import kernel_arrays
from epicycle.model import ModelError
from epicycle.presets import preset

KERNELS = ["generic", pytest.param("generated", marks=pytest.mark.slow)]  # generated: ~30 s compile on first use
STEP_TOL = 1e-14  # one RK4 step, relative to each group's largest value
RUN_TOL = 1e-12  # one excitation period


def group_error(a: np.ndarray, b: np.ndarray, n: int) -> float:
    """max |a - b| over each group of freedoms (translations, rotations, their rates) divided by
    the group's largest |b|, the worst group; a, b (..., 2n)."""
    rot = np.tile(np.arange(n) % 3 == 2, 2)
    vel = np.arange(2 * n) >= n
    return max(float(np.max(np.abs(a[..., g] - b[..., g])) / np.max(np.abs(b[..., g])))
               for g in ((~rot) & (~vel), rot & (~vel), (~rot) & vel, rot & vel))


def paper(speed: float = 2401.0, **options):
    gs = preset("ravigneaux-paper").with_speed(speed)
    if options:
        gs = gs.replace(options=dataclasses.replace(gs.options, **options))
    return gs


def random_states(model, rng: np.random.Generator, lanes: int) -> np.ndarray:
    """(2n, lanes) states around the static equilibrium: mesh deflections of a few backlashes."""
    n = model.n
    q0 = static_equilibrium(model, with_errors=True).q
    rot = np.arange(n) % 3 == 2
    dq, dv = np.where(rot, 4e-3, 2e-4), np.where(rot, 2.0, 0.05)
    return np.stack([np.concatenate([q0 + dq * rng.standard_normal(n), dv * rng.standard_normal(n)])
                     for _ in range(lanes)], axis=-1)


def batch_step(kernel: str, models, y: np.ndarray, slot: int, h: np.ndarray, tabs) -> np.ndarray:
    """One RK4 step of the batched kernel (called directly) from y (2n, L) at grid slot ``slot``."""
    ba = batch_arrays(models)
    lanes = y.shape[1]
    limit = np.full(y.shape[0], np.inf)
    fail, value = -np.ones((lanes, 2), dtype=np.int64), np.zeros(lanes)
    saves = np.empty((lanes, 0, y.shape[0]))
    k, e, ed = (np.ascontiguousarray(np.stack([t[i] for t in tabs], axis=-1)) for i in range(3))
    if kernel == "generic":
        y = y.copy()
        rk4_batch(y, slot, 1, h, 0, saves, limit, 64, fail, value, *ba.args(), k, e, ed)
        return y
    gk = GeneratedKernel(ba)
    yc = to_chunks(y)
    gk.rk4(yc, slot, 1, to_chunks(h[None, :]), 0, saves, limit, 64, fail, value, gk.params(ba), ba.gate,
           gk.tables(k, e, ed))
    return from_chunks(yc, y.shape[0], lanes)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("mesh_damping", ["always", "contact"])
def test_one_step_of_every_lane_equals_the_scalar_kernel(kernel: str, mesh_damping: str) -> None:
    """Five lanes (three speeds, random states in contact, in the backlash and on the back flank),
    one RK4 step at random grid slots: each lane equals kernel.rk4 on its own model to 1e-14."""
    rng = np.random.default_rng(7)
    speeds = [2401.0, 3000.0, 6000.0, 2401.0, 4500.0]
    models = [assemble(paper(s, mesh_damping=mesh_damping)) for s in speeds]
    bp = batch_plan(models)
    tabs = [tables(m, p, True) for m, p in zip(models, bp.plans, strict=True)]
    n = models[0].n
    regions = set()
    for _ in range(4):
        y = random_states(models[0], rng, len(models))
        slot = int(rng.integers(bp.n_slots))
        for lane, m in enumerate(models):
            delta = m.meshes.rows @ y[:n, lane] + tabs[lane][1][slot]
            regions |= set(np.sign(np.where(np.abs(delta) <= m.meshes.backlash, 0.0, delta)).astype(int))
        got = batch_step(kernel, models, y, slot, bp.h, tabs)
        for lane, m in enumerate(models):
            ref = y[:, lane].copy()
            rk4(ref, slot, 1, bp.h[lane], 0, np.empty((0, 2 * n)), np.full(2 * n, np.inf), 64,
                *kernel_arrays(m).args(), *tabs[lane])
            assert group_error(got[:, lane], ref, n) <= STEP_TOL, (lane, slot)
    assert regions == {-1, 0, 1}  # back flank, backlash and contact were all exercised


@pytest.mark.parametrize("kernel", KERNELS)
def test_lanes_at_different_speeds_and_floating_follow_their_own_runs(kernel: str) -> None:
    """Speeds 2401, 6000 and 3000 r/min with the central members half floating, in one batch: each
    lane's saved states and final state equal response.run of its own model on the shared grid
    over one excitation period (to 1e-12: per-step rounding differences accumulate)."""
    gs = paper()
    models = [assemble(gs), assemble(gs.with_speed(6000.0)), assemble(gs.with_speed(3000.0).with_floating(central=0.5))]
    bp = batch_plan(models)
    y0 = static_states(models)
    n_steps = bp.steps_per_period
    y, saves = run_batch(prepare_batch(models, kernel), bp, y0, n_steps, 0, batch_tables(models, bp, True, kernel),
                         save_every=bp.save_every)
    for lane, m in enumerate(models):
        y_ref, saves_ref = run(m, bp.plans[lane], y0[:, lane], n_steps, 0, tables(m, bp.plans[lane], True), save=True)
        assert saves[lane].shape == saves_ref.shape
        assert group_error(saves[lane], saves_ref, m.n) <= RUN_TOL
        assert group_error(y[:, lane], y_ref, m.n) <= RUN_TOL


@pytest.mark.parametrize("kernel", KERNELS)
def test_one_lane_batch_equals_the_scalar_run(kernel: str) -> None:
    """A batch of one lane is response.run (settle then record, as simulate runs them), and leaves
    its start state alone."""
    m = assemble(paper(2401.0))
    bp = batch_plan([m], SolverOptions(settle_periods=1, record_periods=1))
    p = bp.plans[0]
    assert p == plan(m, SolverOptions(settle_periods=1, record_periods=1))  # one lane: its own grid
    y0 = static_states([m])
    y0_kept = y0.copy()
    b, tabs = prepare_batch([m], kernel), batch_tables([m], bp, True, kernel)
    y1, _ = run_batch(b, bp, y0, bp.steps_per_period, 0, tabs)
    assert np.array_equal(y0, y0_kept)  # the start is not written to
    y2, saves = run_batch(b, bp, y1, bp.steps_per_period, 0, tabs, save_every=bp.save_every)
    r1, _ = run(m, p, y0[:, 0], p.steps_per_period, 0, tables(m, p, True), save=False)
    r2, saves_ref = run(m, p, r1, p.steps_per_period, 0, tables(m, p, True), save=True)
    assert group_error(saves[0], saves_ref, m.n) <= RUN_TOL
    assert group_error(y2[:, 0], r2, m.n) <= RUN_TOL


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_lane_does_not_depend_on_the_others(kernel: str) -> None:
    """The same model and state give the same result in any lane of any batch: bit for bit on an
    AVX2 build (every lane in the vector body of the loops), to round-off on a target whose vector
    width splits the lanes between a vector body and a scalar remainder that round differently
    (NUMBA_CPU_NAME=generic: 2 doubles per vector); lanes that mixed would differ by far more."""
    models = [assemble(paper(s)) for s in (2401.0, 2500.0, 2600.0, 2700.0, 2800.0)]
    y = {}
    for order in ([0, 1, 2, 3, 4], [4, 3, 2, 1, 0], [2], [3, 2]):
        ms = [models[i] for i in order]
        bp = batch_plan(ms)
        out, _ = run_batch(prepare_batch(ms, kernel), bp, static_states(ms), 300, 0, batch_tables(ms, bp, True, kernel))
        for k, i in enumerate(order):
            y.setdefault(i, []).append(out[:, k])
    for runs in y.values():
        scale = np.abs(runs[0]).max()
        assert all(np.abs(runs[0] - r).max() <= 1e-12 * scale for r in runs[1:])


@pytest.mark.parametrize("kernel", KERNELS)
def test_divergence_names_the_lane_and_spares_the_others(kernel: str) -> None:
    """Lane 1 starts 5 cm off (beyond the 1 cm limit), lane 3 with a NaN velocity: both are reported
    at the first check (step 64) with their first bad freedom (for lane 3 freedom 0: a NaN reaches
    every coupled freedom within one step), and lanes 0 and 2 end exactly where they end in a batch
    without the bad lanes."""
    models = [assemble(paper(s)) for s in (2401.0, 3000.0, 6000.0, 4000.0)]
    bp = batch_plan(models)
    good = static_states(models)
    bad = good.copy()
    bad[3, 1] += 0.05  # lane 1: x of body 1 (s2)
    bad[models[0].n + 7, 3] = np.nan  # lane 3: y velocity of body 2 (c)
    b, tabs = prepare_batch(models, kernel), batch_tables(models, bp, True, kernel)
    with pytest.raises(LaneDivergence, match=r"^batch lane 1 \(3000 r/min\) diverged .*displacement of s2\.x") as exc:
        run_batch(b, bp, bad, 500, 0, tabs, stop_on_divergence=False)
    assert exc.value.failures == ((1, 64, 3), (3, 64, 0))
    assert "1 more of the 4 lanes diverged" in str(exc.value)
    back = pickle.loads(pickle.dumps(exc.value))  # a worker process can send it back whole
    assert (str(back), back.failures) == (str(exc.value), exc.value.failures)
    assert np.array_equal(back.y, exc.value.y, equal_nan=True)
    good_kept = good.copy()
    y_good, _ = run_batch(b, bp, good, 500, 0, tabs)
    assert np.array_equal(good, good_kept)  # four lanes fill one chunk of the generated kernel: still a copy
    for lane in (0, 2):
        assert np.array_equal(exc.value.y[:, lane], y_good[:, lane])
    with pytest.raises(LaneDivergence):  # stopping at the chunk of the failure: the same report
        run_batch(b, bp, bad, 500, 0, tabs)


def test_models_of_other_topologies_are_refused() -> None:
    with pytest.raises(ModelError, match=r"^batch lane 1 .*: its bodies .* differ from lane 0's"):
        batch_arrays([assemble(paper()), assemble(preset("simple-planetary"))])
    with pytest.raises(ModelError, match="mesh_damping gate"):
        batch_arrays([assemble(paper()), assemble(paper(mesh_damping="contact"))])


def test_stated_memory_is_what_is_allocated_and_too_large_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    """batch_memory's table, parameter and saves figures are the arrays' sizes; a batch beyond the
    available memory is refused before its tables or saves exist."""
    models = [assemble(paper(s)) for s in (2401.0, 3000.0)]
    bp = batch_plan(models)
    tabs = batch_tables(models, bp, True, "generic")
    ba = batch_arrays(models)
    mem = batch_memory(models[0].n, 12, bp.n_slots, 2, n_saves=100, kernel="generic", n_blocks=ba.blk_col.size)
    assert mem["tables"] == tabs.k.nbytes + tabs.e.nbytes + tabs.ed.nbytes
    assert mem["parameters"] == sum(getattr(ba, k).nbytes for k in ("minv", "f0", "blk_val", "mesh_row", "damp",
                                                                    "backlash"))
    assert mem["saves"] == np.empty((2, 100, 2 * models[0].n)).nbytes
    import epicycle.simulation.batch as drv

    monkeypatch.setattr(drv, "available_memory", lambda: 10**6)
    need = batch_memory(models[0].n, 12, bp.n_slots, 2)["tables"]
    with pytest.raises(BatchMemoryError, match=rf"^the k, e, e' tables of 2 lanes .* needs {need / 1e6:.3g} MB, "
                                               r"more than the 1 MB"):
        batch_tables(models, bp, True)
    with pytest.raises(BatchMemoryError, match="saving 40000 states each needs"):
        run_batch(prepare_batch(models, "generic"), bp, static_states(models), 40_000, 0, tabs, save_every=1)


def test_shared_grid_lands_every_lane_on_its_own_excitation_period() -> None:
    """Every lane takes the same N steps per excitation period T_l (h_l N = T_l), N the largest
    any lane needs on its own."""
    models = [assemble(paper(s)) for s in (600.0, 2401.0, 6000.0)]
    bp = batch_plan(models)
    own = [plan(m, SolverOptions()) for m in models]
    assert bp.steps_per_period == max(p.steps_per_period for p in own)
    for p, o in zip(bp.plans, own, strict=True):
        assert p.h * p.steps_per_period == pytest.approx(o.period.period, rel=1e-14)
        assert p.settle_periods == max(q.settle_periods for q in own)


@pytest.mark.slow
def test_a_speed_sweep_shares_one_generated_kernel() -> None:
    """The generated code depends on the pattern, not on values: other speeds and floating values
    (not zero) reuse the compiled module."""
    gs = paper()
    first = GeneratedKernel(batch_arrays([assemble(gs)])).module
    for g in (gs.with_speed(600.0), gs.with_speed(6000.0), gs.with_floating(central=0.5)):
        assert GeneratedKernel(batch_arrays([assemble(g)])).module is first
