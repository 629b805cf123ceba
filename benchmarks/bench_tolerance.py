"""The static tolerance study (issue 25, item 4): 10,000 samples of the seed paper's set
(ravigneaux-paper) with every error kind on, the batched path (one factorisation, every sample a
right-hand side, the contact solver only for the samples that lose a contact) against the
per-sample path (each sample a gear set of its own, assembled and solved by static_contact), in
one run, on one core (BLAS on one thread). The per-sample path runs on the first --old samples and
is extrapolated to all of them; its forces are checked against the batched rows first.

    python benchmarks/bench_tolerance.py [--samples 10000] [--old 300] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from epicycle import Tolerance, Tolerances, assemble, preset, static_contact, tolerance_study
from epicycle.analysis.tolerance import Layout, draw, nominal_set, runout_members, sample_gearset, uniforms
from epicycle.linalg import single_thread


def tolerances(gs) -> Tolerances:
    """Pin 20 um (tangential and radial), runout 15 um, tooth thickness 10 um of backlash, normal."""
    return Tolerances(pin_tangential={p: Tolerance(20e-6) for p in gs.planets},
                      pin_radial={p: Tolerance(20e-6) for p in gs.planets},
                      runout={b: Tolerance(15e-6) for b in runout_members(gs)},
                      backlash={m.name: Tolerance(10e-6) for m in gs.meshes})


def per_sample(gs, tol: Tolerances, seed: int, n: int) -> np.ndarray:
    """The per-sample path: (n, M) mesh forces [N]."""
    base = nominal_set(gs)
    model = assemble(base)
    layout = Layout.of(base)
    err = draw(tol, layout, model.meshes.backlash, uniforms(seed, np.arange(n), layout.size))
    return np.array([static_contact(sample_gearset(base, model, err, k), with_errors=True).mesh_forces
                     for k in range(n)])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--old", type=int, default=300, help="samples of the per-sample path (extrapolated)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    gs = preset("ravigneaux-paper")
    tol = tolerances(gs)
    with single_thread():
        tolerance_study(gs, tol, samples=10, seed=a.seed)  # imports, first calls
        batched, old = [], []
        res = None
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            res = tolerance_study(gs, tol, samples=a.samples, seed=a.seed)
            batched.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            forces = per_sample(gs, tol, a.seed, a.old)
            old.append((time.perf_counter() - t0) / a.old)
    assert res is not None
    f = res.dataset.mesh_force.values[: a.old]
    rel = float(np.max(np.abs(forces - f)) / np.max(np.abs(f)))
    lost = int(np.sum(res.dataset.solution.values == 1))
    print(f"ravigneaux-paper, {a.samples} samples, every error kind (pin 20 um, runout 15 um, backlash 10 um, normal)")
    print(f"samples that lost a contact (contact solver): {lost}")
    print(f"per-sample path vs batched rows, first {a.old} samples: largest force difference {rel:.2e} of the largest")
    print(f"{'path':>34s} {'best [s]':>9s} {'median [s]':>11s}")
    print(f"{'batched (study, all samples)':>34s} {min(batched):9.3f} {np.median(batched):11.3f}")
    print(f"{'per sample (extrapolated)':>34s} {min(old) * a.samples:9.3f} {np.median(old) * a.samples:11.3f}")
    print(f"speed-up: {min(old) * a.samples / min(batched):.0f}x; target: {a.samples} samples in under 10 s: "
          f"{'met' if min(batched) < 10.0 else 'MISSED'}")


if __name__ == "__main__":
    main()
