"""Time the heavy jobs one trajectory at a time (lanes = 1, the path before issue 12 phase 2) against
the batched kernel (lanes > 1), old and new in the same run, on the paper's set:

* the bifurcation diagram: 300 speeds over 500-6000 r/min, up and down with continuation, 100
  Poincare points per speed after settling (issue 12 target: <= 20 s on 2 cores);
* the sweep of 40 speeds x 4 floating values (target: >= 4x);
* with --reproduce, the full ``reproduce paper`` (target: <= 2 minutes);
* with --lyapunov, one Lyapunov exponent (300 renormalisations) at 2401 r/min.

    python benchmarks/bench_bifurcation.py [--speeds 300] [--record 100] [--lanes 4 8 16] [--workers 2]
        [--segments 16] [--sweep] [--reproduce] [--lyapunov] [--repeats 1] [--rest 0]

The machine is shared: every row gives the wall time and the CPU time of the process and its
worker processes (user + system), the best of the repeats of each. CPU time is the figure that
does not depend on the other users' load; wall time on a quiet machine is about CPU time over the
workers.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import resource
import shutil
import tempfile
import time
from collections.abc import Callable

import numpy as np

from epicycle import PointOptions, bifurcation, preset
from epicycle.analysis.motion import lyapunov_estimate
from epicycle.analysis.response import simulate
from epicycle.analysis.sweep import Axis, SweepSpec, sweep
from epicycle.simulation import SolverOptions


def cpu() -> float:
    """CPU seconds of this process and of its finished children."""
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


LOADS: list[float] = []  # the 1-minute load average at the end of each timed run
REST = [0.0]  # seconds of idle before every timed run (--rest)


def timed(fn: Callable[[], object], repeats: int) -> tuple[float, float, object]:
    """(best wall [s], best CPU [s], last result) over the repeats; the load average at the end of
    the last one is kept for the table (other users' processes: wall time depends on it)."""
    walls, cpus, out = [], [], None
    for _ in range(repeats):
        time.sleep(REST[0])
        w, c = time.perf_counter(), cpu()
        out = fn()
        walls.append(time.perf_counter() - w)
        cpus.append(cpu() - c)
    LOADS.append(os.getloadavg()[0])
    return min(walls), min(cpus), out


def table(title: str, rows: list[tuple[str, float, float]]) -> None:
    base_w, base_c = rows[0][1], rows[0][2]
    loads = LOADS[-len(rows):]
    print(f"\n| {title} | wall [s] | CPU [s] | speed-up (wall / CPU) | load average after |")
    print("|---|---|---|---|---|")
    for (name, w, c), load in zip(rows, loads, strict=True):
        print(f"| {name} | {w:.1f} | {c:.1f} | {base_w / w:.2f}x / {base_c / c:.2f}x | {load:.1f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--speeds", type=int, default=300)
    ap.add_argument("--record", type=int, default=100)
    ap.add_argument("--lanes", type=int, nargs="+", default=[4])
    ap.add_argument("--segments", type=int, nargs="+", default=[16], help="speeds per continued segment (lanes > 1)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--rest", type=float, default=0.0,
                    help="seconds idle before every timed run: this virtual machine's cores slow down under "
                         "sustained load (the same diagram took 30.7 s, then 36.5 s run right after), so the "
                         "run timed second would pay for the first")
    ap.add_argument("--no-bifurcation", action="store_true")
    ap.add_argument("--sweep", action="store_true", help="also the sweep of 40 speeds x 4 floating values")
    ap.add_argument("--reproduce", action="store_true", help="also the full reproduce paper (long)")
    ap.add_argument("--lyapunov", action="store_true", help="also one Lyapunov exponent, scalar against two lanes")
    a = ap.parse_args()
    REST[0] = a.rest
    gs = preset("ravigneaux-paper")
    for lanes in sorted(set([1, *a.lanes])):  # compile / load every kernel first
        bifurcation(gs, [3000.0, 3100.0], direction="up", options=PointOptions(record=8, lyapunov=False, lanes=lanes))
    if not a.no_bifurcation:
        speeds = np.linspace(500.0, 6000.0, a.speeds)
        rows = []
        w, c, res = timed(lambda: bifurcation(gs, speeds, options=PointOptions(record=a.record, lyapunov=False, lanes=1),
                                              workers=a.workers), a.repeats)
        rows.append(("lanes 1 (one trajectory at a time)", w, c))
        old = res.dataset
        for lanes in a.lanes:
            for seg in a.segments:
                w, c, res = timed(lambda lanes=lanes, seg=seg: bifurcation(
                    gs, speeds, options=PointOptions(record=a.record, lyapunov=False, lanes=lanes, segment=seg),
                    workers=a.workers), a.repeats)
                rows.append((f"lanes {lanes}, segments of {seg} speeds", w, c))
                new = res.dataset
                same = int((new.motion_class.values == old.motion_class.values).sum())
                dev = float(np.max(np.abs(new.delta.values - old.delta.values)) / np.ptp(old.delta.values))
                print(f"lanes {lanes}, segment {seg}: {same} of {old.motion_class.size} motion classes as lanes 1; "
                      f"largest strobe-point difference {dev:.2e} of the deflection range")
        table(f"bifurcation, {a.speeds} speeds 500-6000 r/min, up + down, {a.record} points each, "
              f"{a.workers} workers", rows)
    if a.sweep:
        axes = (Axis("speed_rpm", tuple(np.linspace(1000, 5000, 40))), Axis("floating.all", (1.0, 0.8, 0.6, 0.4)))
        rows = []
        for lanes in [1, *a.lanes]:
            spec = SweepSpec(axes=axes, point=PointOptions(record=a.record, lyapunov=False, lanes=lanes), chunk=10)

            def run(spec: SweepSpec = spec) -> None:
                d = tempfile.mkdtemp()
                try:
                    sweep(gs, spec, d + "/s", workers=a.workers)
                finally:
                    shutil.rmtree(d)

            w, c, _ = timed(run, a.repeats)
            rows.append((f"lanes {lanes}" + (" (one trajectory at a time)" if lanes == 1 else
                                            f", {len(spec.groups())} groups of chunks"), w, c))
        table(f"sweep, 40 speeds x 4 w, 16 chunks of 10 speeds, {a.workers} workers", rows)
    if a.lyapunov:
        resp = simulate(gs.with_speed(2401.0), options=SolverOptions(record_periods=8, samples_per_mesh_period=8))
        rows = []
        for lanes in (1, 2):
            lyapunov_estimate(resp, resp.run.solver, 20, lanes)  # compile
            w, c, est = timed(lambda lanes=lanes: lyapunov_estimate(resp, resp.run.solver, 300, lanes), a.repeats)
            rows.append((f"lanes {lanes}" + (" (the two trajectories one after the other)" if lanes == 1 else
                                            " (reference and copy as two lanes)") +
                         f", lambda = {est.exponent_per_s:.3f} 1/s", w, c))
        table("Lyapunov exponent, 300 renormalisations, 2401 r/min", rows)
    if a.reproduce:
        from epicycle.reproduce import ReproConfig, run_studies

        rows = []
        for lanes in [1, *a.lanes]:
            cfg = dataclasses.replace(ReproConfig.full(), workers=a.workers, lanes=lanes)
            w, c, st = timed(lambda cfg=cfg: run_studies(cfg=cfg), a.repeats)
            rows.append((f"lanes {lanes}", w, c))
            print(f"lanes {lanes}: " + ", ".join(f"{k} {v:.0f} s" for k, v in st.work.items()))
        table(f"reproduce paper (full), the runs, {a.workers} workers", rows)


if __name__ == "__main__":
    main()
