"""Lane throughput of the batched RK4 kernels against the scalar kernel (issue 12, item 3).

    python benchmarks/bench_batched.py [--quick] [--cpu K] [--lanes 1 4 8 16 32 64] [--repeats 7]
                                       [--rpm 2401] [--no-parts] [--asm]

On the seed paper's 30-DOF Ravigneaux set (preset "ravigneaux-paper", errors on) at --rpm:

1. Checks first that every lane of both batched kernels ends where the scalar kernel (kernel.rk4,
   called as analysis.response.run calls it) ends for the same model and start, over two
   excitation periods, to 1e-12 of each group's largest value per 5000 steps (the rounding
   differences grow with the span; an AssertionError stops the script).
2. Times, round-robin in every repeat so that background load hits all alike, the scalar kernel
   and the two batched kernels ("generic": kernel/batched.py; "generated": kernel/generated.py,
   per-topology code) for each lane count. The lanes run the same model from different states
   (random perturbations of the static equilibrium). Figures are RK4 lane-steps per second of
   CPU time of this process (time.process_time: on a shared machine, time spent waiting for the
   core is not counted), best and median of --repeats; the wall-clock best is also printed.
3. Says where the time goes (unless --no-parts): the generated kernel with its linear part only,
   its mesh part only, neither (stage updates, copies and calls), and with the tables reduced to
   two slots (held in the first-level cache instead of streamed from memory).
4. States the memory per lane: working set of a step and tables, and the bytes streamed per
   lane-step.
5. With --asm: counts packed (vector) and scalar double-precision instructions in the machine code
   of each kernel's right-hand side (compiled again without the on-disk cache, which numba does
   not let inspect), the direct evidence that the lane loops vectorise.

Target: >= 5 M lane-steps/s on one core. The script prints markdown.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numba as nb  # noqa: E402
import numpy as np  # noqa: E402

from epicycle.simulation import SolverOptions, elastic_state, plan, tables  # noqa: E402
from epicycle.simulation.driver import divergence_limits as _limits  # noqa: E402
from epicycle.analysis.static import static_equilibrium  # noqa: E402
from epicycle.assembly import assemble  # noqa: E402
from epicycle.kernel import rk4  # noqa: E402
from epicycle.simulation.batch import batch_memory  # noqa: E402
from epicycle.kernel.batch_pack import batch_arrays  # noqa: E402
from epicycle.kernel.batched import rk4_batch  # noqa: E402
from epicycle.kernel.compiled import kernels  # noqa: E402
from epicycle.kernel.generated import WIDTH, GeneratedKernel, Pattern, from_chunks, load, to_chunks  # noqa: E402
from epicycle.kernel.noalias import NoAliasCompiler  # noqa: E402
from epicycle.kernel.pack import kernel_arrays  # noqa: E402
from epicycle.kernel.equations import FASTMATH  # noqa: E402
from epicycle.presets import preset  # noqa: E402

TARGET = 5e6  # lane-steps per second on one core
CHECK_TOL = 1e-12  # per CHECK_STEPS steps: rounding differences grow with the span (a 500 r/min period is 9504 steps)
CHECK_STEPS = 5000


@dataclasses.dataclass
class Setup:
    model: object
    plan: object
    tabs: tuple
    ka: object
    y0: np.ndarray
    limit: np.ndarray


def make_setup(rpm: float) -> Setup:
    model = assemble(preset("ravigneaux-paper").with_speed(rpm))
    pl = plan(model, SolverOptions())
    st = static_equilibrium(model, with_errors=True, time=0.0)
    return Setup(model, pl, tables(model, pl, True), kernel_arrays(model), np.concatenate([st.q, np.zeros(model.n)]),
                 _limits(model))


def lane_states(s: Setup, lanes: int, seed: int = 3) -> np.ndarray:
    """(2n, L): the static equilibrium plus small random displacements and velocities (elastic)."""
    n = s.model.n
    rng = np.random.default_rng(seed)
    rot = np.arange(n) % 3 == 2
    y = np.repeat(s.y0[:, None], lanes, axis=1)
    y[:n] += np.where(rot, 1e-4, 1e-6)[:, None] * rng.standard_normal((n, lanes))
    y[n:] += np.where(rot, 0.1, 1e-3)[:, None] * rng.standard_normal((n, lanes))
    # without its part along the free rotation of the train, which would carry the planets past the 1 cm limit
    # in a long run (response.run drops it after every chunk of steps; the timed calls are one chunk)
    return np.stack([elastic_state(s.model, y[:, lane]) for lane in range(lanes)], axis=-1)


class Runner:
    """One kernel on one lane count, ready to time: call(n_steps) integrates all lanes."""

    def __init__(self, s: Setup, kernel: str, lanes: int, tabs: tuple | None = None,
                 gk: GeneratedKernel | None = None, check: bool = True):
        self.kernel, self.lanes, self.n, self.check = kernel, lanes, s.model.n, check
        tabs = tabs if tabs is not None else s.tabs
        self.y0 = lane_states(s, lanes)
        self.limit = s.limit
        self.h = s.plan.h
        m = 2 * self.n
        self.saves = np.empty((lanes, 0, m))
        if kernel == "scalar":
            self.args = (*s.ka.args(), *tabs)
            return
        ba = batch_arrays([s.model] * lanes)
        k, e, ed = (np.ascontiguousarray(np.repeat(t[:, :, None], lanes, axis=2)) for t in tabs)
        if kernel == "generic":
            self.args = (*ba.args(), k, e, ed)
            self.hl = np.full(lanes, self.h)
        else:
            self.gk = gk or GeneratedKernel(ba)
            self.args = (self.gk.params(ba), ba.gate, self.gk.tables(k, e, ed))
            self.hl = to_chunks(np.full((1, lanes), self.h), self.gk.width)

    def call(self, n_steps: int) -> np.ndarray:
        """Integrate every lane n_steps; returns the final states (2n, L)."""
        m = 2 * self.n
        if self.kernel == "scalar":
            out = np.empty((m, self.lanes))
            for lane in range(self.lanes):
                y = self.y0[:, lane].copy()
                rk4(y, 0, n_steps, self.h, 0, self.saves[0], self.limit, 64, *self.args)
                out[:, lane] = y
            return out
        fail, value = -np.ones((self.lanes, 2), dtype=np.int64), np.zeros(self.lanes)
        if self.kernel == "generic":
            y = self.y0.copy()
            rk4_batch(y, 0, n_steps, self.hl, 0, self.saves, self.limit, 64, fail, value, *self.args)
        else:
            yc = to_chunks(self.y0, self.gk.width)
            self.gk.rk4(yc, 0, n_steps, self.hl, 0, self.saves, self.limit, 64, fail, value, *self.args)
            y = from_chunks(yc, m, self.lanes)
        assert not self.check or np.all(fail[:, 0] < 0), "a lane diverged"
        return y


def group_error(a: np.ndarray, b: np.ndarray, n: int) -> float:
    rot = np.tile(np.arange(n) % 3 == 2, 2)
    vel = np.arange(2 * n) >= n
    return max(float(np.max(np.abs(a[g] - b[g])) / np.max(np.abs(b[g])))
               for g in ((~rot) & (~vel), rot & (~vel), (~rot) & vel, rot & vel))


def timed(fn: Callable[[], object]) -> tuple[float, float]:
    """(CPU seconds of this process, wall seconds) of one call."""
    c0, w0 = time.process_time(), time.perf_counter()
    fn()
    return time.process_time() - c0, time.perf_counter() - w0


def steps_for(lanes: int, quick: bool) -> int:
    lane_steps = 600_000 if quick else 2_000_000
    return max(2_000, lane_steps // max(lanes, 1))


# ---------------------------------------------------------------------------------------------
# Parts of the generated kernel: patterns with a part removed
# ---------------------------------------------------------------------------------------------
def part_runners(s: Setup, lanes: int) -> dict[str, Runner]:
    ba = batch_arrays([s.model] * lanes)
    full = GeneratedKernel(ba)
    pat = full.pattern
    no_rows = tuple(() for _ in pat.rows)
    variants = {
        "whole step": (full, s.tabs),
        "linear part only (no meshes)": (ReducedKernel(full, dataclasses.replace(pat, meshes=())), s.tabs),
        "mesh part only (L = 0)": (ReducedKernel(full, dataclasses.replace(pat, rows=no_rows)), s.tabs),
        "neither (stages, copies, calls)": (ReducedKernel(full, dataclasses.replace(pat, meshes=(), rows=no_rows)),
                                            s.tabs),
        "tables cut to 2 slots (cached)": (full, tuple(np.ascontiguousarray(t[:2]) for t in s.tabs)),
    }
    # the reduced patterns are not stable systems (no meshes: the train is free; no L: no supports): their lanes
    # may grow without bound, which costs the same per operation (no subnormal numbers on the way to inf)
    return {name: Runner(s, "generated", lanes, tabs=tabs, gk=gk, check=name == "whole step")
            for name, (gk, tabs) in variants.items()}


class ReducedKernel(GeneratedKernel):
    """The generated kernel of a pattern with parts removed (for timing only: not the model's dynamics)."""

    def __init__(self, full: GeneratedKernel, pattern: Pattern):
        self.pattern, self.width, self.module = pattern, full.width, load(pattern)
        self._sel = full._sel if pattern.n_entries else []

    def params(self, ba) -> np.ndarray:
        lanes, keep = ba.lanes, bool(self.pattern.n_meshes)
        parts = [ba.minv, ba.f0, np.array([ba.blk_val[p, e] for p, e in self._sel]).reshape(-1, lanes)]
        if keep:
            parts += [ba.mesh_row.reshape(-1, lanes), ba.damp, ba.backlash]
        return to_chunks(np.concatenate(parts), self.width)


# ---------------------------------------------------------------------------------------------
# Vector instructions in the machine code
# ---------------------------------------------------------------------------------------------
def count_fp(asm: str) -> dict[str, int]:
    """Double-precision arithmetic instructions: packed (vector) vs scalar ('sd' suffix)."""
    body = asm.split("_ZN7cpython")[0]  # the compiled function, not its Python wrapper
    ops = re.findall(r"^\s+(v(?:fn?m(?:add|sub)\d+|add|sub|mul|div)(pd|sd))\b", body, flags=re.M)
    packed = sum(1 for _, kind in ops if kind == "pd")
    return {"packed": packed, "scalar": len(ops) - packed, "zmm": body.count("zmm"), "ymm": body.count("ymm")}


def asm_report(s: Setup, lanes: int) -> list[str]:
    ba = batch_arrays([s.model] * lanes)
    k, e, ed = (np.ascontiguousarray(np.repeat(t[:, :, None], lanes, axis=2)) for t in s.tabs)
    rows = []
    fn = nb.njit(fastmath=FASTMATH)(kernels().rhs.py_func)
    fn(s.y0, 0, np.empty_like(s.y0), *s.ka.args(), *s.tabs)
    rows.append(("scalar rhs (generated, kernel/codegen.py)", count_fp(fn.inspect_asm(fn.signatures[0]))))
    fn = nb.njit(fastmath=FASTMATH, pipeline_class=NoAliasCompiler)(kernels().rhs_batch.py_func)
    y = lane_states(s, lanes)
    fn(y, 0, np.empty_like(y), *ba.args(), k, e, ed, np.empty(lanes))
    rows.append(("generic rhs_batch", count_fp(fn.inspect_asm(fn.signatures[0]))))
    gk = GeneratedKernel(ba)
    fn = nb.njit(fastmath=FASTMATH, pipeline_class=NoAliasCompiler)(gk.module.rhs_gen.py_func)
    yc = to_chunks(y, gk.width)
    tab = gk.tables(k, e, ed)
    fn(gk.width, yc[0], tab[0, 0], np.empty_like(yc[0]), gk.params(ba)[0], ba.gate)
    rows.append(("generated rhs_gen", count_fp(fn.inspect_asm(fn.signatures[0]))))
    out = ["| right-hand side | packed double ops | scalar double ops | ymm operands | zmm operands |",
           "|---|---|---|---|---|"]
    out += [f"| {name} | {c['packed']} | {c['scalar']} | {c['ymm']} | {c['zmm']} |" for name, c in rows]
    return out


# ---------------------------------------------------------------------------------------------
def fmt_rate(x: float) -> str:
    return f"{x / 1e6:.2f} M"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer lane-steps per repeat (600 k instead of 2 M)")
    ap.add_argument("--cpu", type=int, default=None, help="pin to this CPU (default: the first one allowed)")
    ap.add_argument("--lanes", type=int, nargs="+", default=[1, 4, 8, 16, 32, 64])
    ap.add_argument("--repeats", type=int, default=None, help="repeats per variant (7; 3 with --quick)")
    ap.add_argument("--rpm", type=float, default=2401.0, help="input speed [r/min]")
    ap.add_argument("--no-parts", action="store_true", help="skip the split of the generated kernel's time")
    ap.add_argument("--asm", action="store_true", help="count vector instructions (compiles the kernels again)")
    a = ap.parse_args(argv)
    cpu = a.cpu if a.cpu is not None else min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    repeats = a.repeats or (3 if a.quick else 7)
    s = make_setup(a.rpm)
    n, m_mesh = s.model.n, s.model.meshes.stiffness.size
    print("# epicycle batched kernel benchmark\n")
    print(f"python {platform.python_version()}, numpy {np.__version__}, numba {nb.__version__}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, pinned to CPU {cpu}, load average "
          f"{os.getloadavg()[0]:.2f}; preset ravigneaux-paper at {a.rpm:g} r/min, errors on, "
          f"{s.plan.steps_per_mesh_period} steps per mesh period, {2 * s.plan.steps_per_period} table slots; "
          f"generated kernel: {WIDTH} lanes per chunk\n")

    # --- build and compile every variant; check the lanes against the scalar kernel
    runners: dict[tuple[str, int], Runner] = {}
    t0 = time.perf_counter()
    for lanes in a.lanes:
        for kernel in ("scalar", "generic", "generated"):  # scalar: L trajectories one after the other, to check
            runners[(kernel, lanes)] = Runner(s, kernel, lanes)
    for r in runners.values():
        r.call(2)
    print(f"(setup and compilation or cache loading: {time.perf_counter() - t0:.1f} s)\n", file=sys.stderr)
    worst = 0.0
    n_steps = 2 * s.plan.steps_per_period  # longer spans let rounding differences grow (chaos aside, ~1e-12 at 1 M)
    for lanes in a.lanes:
        ref = runners[("scalar", lanes)].call(n_steps)
        for kernel in ("generic", "generated"):
            got = runners[(kernel, lanes)].call(n_steps)
            err = max(group_error(got[:, lane], ref[:, lane], n) for lane in range(lanes))
            tol = CHECK_TOL * max(1.0, n_steps / CHECK_STEPS)
            assert err <= tol, f"{kernel} kernel, {lanes} lanes: lanes differ from the scalar kernel by {err:.2e}"
            worst = max(worst, err)

    # --- timing, round-robin
    keys = [("scalar", 1)] + [(k, lanes) for lanes in a.lanes for k in ("generic", "generated")]
    cpu_rates: dict[tuple[str, int], list[float]] = {k: [] for k in keys}
    wall_rates: dict[tuple[str, int], list[float]] = {k: [] for k in keys}
    scalar = Runner(s, "scalar", 1)
    for _ in range(repeats):
        for key in keys:
            kernel, lanes = key
            r = scalar if kernel == "scalar" else runners[key]
            n_steps = steps_for(lanes, a.quick)
            c, w = timed(lambda r=r, n_steps=n_steps: r.call(n_steps))
            cpu_rates[key].append(n_steps * lanes / c)
            wall_rates[key].append(n_steps * lanes / w)

    def cell(key: tuple[str, int]) -> str:
        v = cpu_rates[key]
        return f"{fmt_rate(max(v))} / {fmt_rate(statistics.median(v))} ({fmt_rate(max(wall_rates[key]))})"

    sc = max(cpu_rates[("scalar", 1)])
    print("## Lane throughput (RK4 lane-steps per second of CPU time, one core)\n")
    print(f"Best / median of {repeats} repeats of {'600 k' if a.quick else '2 M'} lane-steps; in brackets the "
          "wall-clock best. Every lane was first checked against the scalar kernel: worst difference "
          f"{worst:.1e} of a group's largest value.\n")
    print(f"Scalar kernel (kernel.rk4, one trajectory at a time): {cell(('scalar', 1))} steps/s.\n")
    print("| lanes | generic batched | generated batched | generic / scalar | generated / scalar |")
    print("|---|---|---|---|---|")
    for lanes in a.lanes:
        g, gen = max(cpu_rates[("generic", lanes)]), max(cpu_rates[("generated", lanes)])
        print(f"| {lanes} | {cell(('generic', lanes))} | {cell(('generated', lanes))} | {g / sc:.1f}x "
              f"| {gen / sc:.1f}x |")
    best = max((max(cpu_rates[("generated", lanes)]), lanes) for lanes in a.lanes)
    print(f"\nTarget >= {TARGET / 1e6:.0f} M lane-steps/s on one core: best {best[0] / 1e6:.2f} M at {best[1]} lanes: "
          f"{'PASS' if best[0] >= TARGET else 'MISS'}\n")

    # --- where the time goes
    if not a.no_parts:
        lanes = 16 if 16 in a.lanes else a.lanes[-1]
        parts = part_runners(s, lanes)
        for r in parts.values():
            r.call(2)
        n_steps = steps_for(lanes, a.quick)
        res: dict[str, list[float]] = {k: [] for k in parts}
        for _ in range(repeats):
            for k, r in parts.items():
                c, _ = timed(lambda r=r: r.call(n_steps))
                res[k].append(c / (n_steps * lanes))
        whole = min(res["whole step"])
        print(f"## Where the time of the generated kernel goes ({lanes} lanes)\n")
        print("Each row times the whole RK4 step with a part of the right-hand side removed from the generated code "
              "(or the tables cut to two slots); per lane-step, best of the repeats.\n")
        print("| variant | ns per lane-step | share of the whole step |")
        print("|---|---|---|")
        for k, v in res.items():
            print(f"| {k} | {min(v) * 1e9:.1f} | {100 * min(v) / whole:.0f} % |")
        print()

    # --- memory
    mem = batch_memory(n, m_mesh, 2 * s.plan.steps_per_period, 1, n_saves=0, kernel="generic",
                       n_blocks=batch_arrays([s.model]).blk_col.size)
    entries = GeneratedKernel(batch_arrays([s.model])).pattern.offsets["end"]
    print("## Memory per lane\n")
    print(f"- state and RK4 stages: {mem['state and stages']} B; parameters: {entries * 8} B (generated, packed) / "
          f"{mem['parameters']} B (generic); one chunk of {WIDTH} lanes: "
          f"{WIDTH * (mem['state and stages'] + entries * 8) / 1024:.1f} kB (first-level cache: 48 kB on this CPU)")
    print(f"- k, e, e' tables: {mem['tables'] / 1e6:.2f} MB per lane ({2 * s.plan.steps_per_period} slots x {m_mesh} "
          f"meshes x 3 x 8 B), held twice by run_batch for the generated kernel; a step reads 2 new slots: "
          f"{2 * 3 * m_mesh * 8} B per lane-step, streamed")
    print(f"- saved states: {2 * n * 8} B per lane and sample\n")

    if a.asm:
        print("## Vector instructions in the right-hand sides (x86 AVX2 / AVX-512)\n")
        print("\n".join(asm_report(s, 16)))
        print()
    print(f"Load average at the end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
