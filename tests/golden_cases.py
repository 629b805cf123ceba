"""Golden values of a handful of runs: the results a refactoring must leave unchanged.

``python tests/golden_cases.py --write`` records them in tests/data/golden.npz; test_golden.py
recomputes them and compares each variable with the tolerance of its case (``RTOL`` below),
because floats are not bit for bit across machines: the compiled kernels are built for the CPU
they run on (numba, fastmath with FMA contraction and reassociation) and the eigen-solves use the
BLAS/LAPACK kernels of that CPU. The tolerances were measured (docs/architecture.md, "Golden
values"): the same cases computed with the kernels built for another target (NUMBA_CPU_NAME=generic:
no AVX, no FMA) and another OpenBLAS kernel set (OPENBLAS_CORETYPE=Sandybridge) differ from the
native build by at most 2.1e-10 (simulate: the mesh deflection rate of a settled response, a
quantity near zero), 6.9e-12 (sweep), 4.6e-14 (bifurcation), 4.5e-13 (static) and 3.0e-12
(modal energy shares), each relative to the variable's scale; every discrete result (motion
classes, periods, contact states, mode families and multiplicities) was identical. Bit for bit
holds only within one machine: test_golden.py checks that by computing the cases twice.

The cases: simulate at three speeds of two presets, static and modal (carrier at rest and at 3000
r/min) of both, a short bifurcation and a short sweep. The bifurcation and the sweep run with
lanes=1, the one-trajectory path these values were first recorded with (the batched path equals it
to the RK4 error: tests/test_lanes.py), and with lyapunov=False (pinned: the default changed in
issue 15). They were recorded on an AMD EPYC (znver3, AVX2) and checked against the sha256
fingerprints they replace (tests/data/golden.json, recorded on another machine of the kind before
the restructuring of issue 9): every discrete variable identical, and the sums and maxima of the
float variables within 1.6e-10 (simulate), 4.4e-12 (sweep) and 6e-15 (bifurcation) relative, the
same size as the differences between builds above (the reason the fingerprints failed there).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

GOLDEN = Path(__file__).parent / "data" / "golden.npz"

# Comparison of a float variable: max |now - recorded| <= RTOL[kind] * scale, scale the largest
# |recorded| value of the variable (or the floor of FLOORS where the variable is zero by physics).
# Each is about 50 times the largest difference measured between builds (module docstring).
RTOL = {"simulate": 1e-8, "sweep": 1e-9, "bifurcation": 1e-10, "static": 1e-10, "modal": 1e-10}
SEP = "|"  # case SEP variable: the keys of the .npz archive


def _dataset_values(ds) -> dict[str, np.ndarray]:
    return {str(name): np.asarray(ds[name].values) for name in sorted(list(ds.data_vars) + list(ds.coords))}


def _named(prefix: str, mapping: dict, out: dict) -> None:
    """A dict of numbers as two variables: its keys and its values (in the dict's order)."""
    out[f"{prefix}.keys"] = np.array([str(k) for k in mapping], dtype=str)
    out[f"{prefix}.values"] = np.array([float(v) for v in mapping.values()], dtype=float)


def _static_values(result) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for key, mapping in result.to_dict().items():
        _named(key, mapping, out)
    return out


def _modal_values(result) -> dict[str, np.ndarray]:
    """Frequencies, and per frequency group its family, multiplicity, growth rate and energy
    shares (groups x bodies; a body missing from a group's shares is 0). The shares of a group are
    those of its whole eigenspace (modal.py sums them over the group), so they do not depend on
    the basis that LAPACK returns for a repeated frequency."""
    d = result.to_dict()
    modes = d["modes"]
    bodies = list(dict.fromkeys(b for m in modes for e in ("strain_energy", "kinetic_energy") for b in m[e]))
    out = {
        "natural_frequencies_Hz": np.array(d["natural_frequencies_Hz"], dtype=float),
        "modes.frequency_Hz": np.array([m["frequency_Hz"] for m in modes], dtype=float),
        "modes.family": np.array([m["family"] for m in modes], dtype=str),
        "modes.multiplicity": np.array([m["multiplicity"] for m in modes], dtype=np.int64),
        "modes.growth_rate_per_s": np.array([m["growth_rate_per_s"] for m in modes], dtype=float),
        "modes.bodies": np.array(bodies, dtype=str),
    }
    for e in ("strain_energy", "kinetic_energy"):
        out[f"modes.{e}"] = np.array([[m[e].get(b, 0.0) for b in bodies] for m in modes], dtype=float)
    return out


def compute() -> dict[str, dict[str, np.ndarray]]:
    import epicycle as ep

    short = ep.SolverOptions(settle_periods=2, record_periods=1, samples_per_mesh_period=2)
    out: dict[str, dict[str, np.ndarray]] = {}
    for name in ("ravigneaux-paper", "simple-planetary"):
        for speed in (1067.0, 2401.0, 5069.0):
            gs = ep.preset(name).with_floating({"all": 0.8})
            r = ep.simulate(gs, speed_rpm=speed, options=short)
            out[f"simulate {name} {speed:g}"] = _dataset_values(r.dataset)
        out[f"static {name}"] = _static_values(ep.static_equilibrium(ep.preset(name), with_errors=True))
        out[f"modal {name}"] = _modal_values(ep.modal(ep.preset(name)))
        out[f"modal {name} 3000"] = _modal_values(ep.modal(ep.preset(name), 3000.0))
    gs = ep.preset("ravigneaux-paper").with_floating({"all": 0.6})
    bif = ep.bifurcation(gs, [2000.0, 3201.0, 4500.0], options=ep.PointOptions(record=8, settle=3, lyapunov=False, lanes=1))
    out["bifurcation ravigneaux-paper"] = _dataset_values(bif.dataset)
    spec = ep.SweepSpec(axes=(ep.Axis("speed_rpm", (2401.0, 5069.0)), ep.Axis("floating.all", (1.0, 0.7))),
                        point=ep.PointOptions(record=8, settle=3, lyapunov=False, lanes=1), chunk=2)
    with tempfile.TemporaryDirectory() as tmp:
        out["sweep simple-planetary"] = _dataset_values(ep.sweep(ep.preset("simple-planetary"), spec, tmp, workers=1).dataset)
    return out


def scale(case: str, var: str, recorded: np.ndarray, values: dict[str, np.ndarray]) -> float:
    """The scale a float variable's differences are measured against (see RTOL)."""
    if case.startswith("modal"):
        if var.endswith("_energy"):
            return 1.0  # shares of a group's energy: fractions that sum to 1 over the bodies
        if var == "modes.growth_rate_per_s":  # zero without the gyroscopic terms: against the frequencies
            return 2.0 * np.pi * float(np.max(values["natural_frequencies_Hz"]))
    finite = recorded[np.isfinite(recorded)]
    return float(np.max(np.abs(finite))) if finite.size else 0.0


def differences(recorded: dict[str, dict[str, np.ndarray]], now: dict[str, dict[str, np.ndarray]]) -> list[str]:
    """Every variable of ``now`` that differs from ``recorded`` beyond its tolerance, one line each.

    Float variables: shape, the positions of NaN and max |now - recorded| <= RTOL * scale. Every
    other variable (integers, strings: classes, periods, contact states, names): identical."""
    diffs = []
    if set(now) != set(recorded):
        diffs.append(f"cases: recorded {sorted(recorded)}, now {sorted(now)}")
    for case in sorted(set(now) & set(recorded)):
        rtol = RTOL[case.split()[0]]
        rec, got = recorded[case], now[case]
        missing = sorted(set(rec) - set(got))  # variables added to a result since the recording are allowed
        if missing:
            diffs.append(f"{case}: variables missing now: {missing}")
        for var in sorted(set(rec) & set(got)):
            a, b = np.asarray(got[var]), np.asarray(rec[var])
            if a.shape != b.shape:
                diffs.append(f"{case} / {var}: shape {a.shape}, recorded {b.shape}")
            elif b.dtype.kind == "f":
                if not np.array_equal(np.isnan(a), np.isnan(b)):
                    diffs.append(f"{case} / {var}: NaN at other positions")
                    continue
                ok = ~np.isnan(b)
                err = float(np.max(np.abs(a[ok] - b[ok]))) if ok.any() else 0.0
                s = scale(case, var, b, rec)
                if not err <= rtol * s:
                    diffs.append(f"{case} / {var}: max difference {err:.3e} > {rtol:g} x scale {s:.3e}")
            elif not np.array_equal(a, b):
                diffs.append(f"{case} / {var}: {a.ravel()[:8]} ..., recorded {b.ravel()[:8]} ...")
    return diffs


def save(values: dict[str, dict[str, np.ndarray]], path: Path = GOLDEN) -> None:
    flat = {f"{case}{SEP}{var}": v for case, vs in values.items() for var, v in vs.items()}
    np.savez_compressed(path, **flat)


def load(path: Path = GOLDEN) -> dict[str, dict[str, np.ndarray]]:
    out: dict[str, dict[str, np.ndarray]] = {}
    with np.load(path, allow_pickle=False) as archive:
        for key in archive.files:
            case, var = key.split(SEP, 1)
            out.setdefault(case, {})[var] = archive[key]
    return out


if __name__ == "__main__":
    res = compute()
    if "--write" in sys.argv:
        save(res)
        print(f"wrote {GOLDEN}")
    else:
        diffs = differences(load(), res)
        print("\n".join(diffs) if diffs else "every golden value within its tolerance")
