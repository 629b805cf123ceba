"""epicycle tolerance (issue 25): the JSON of the issue and the files against the library, the flags
that spread a tolerance over planets, members and meshes, refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

import epicycle as ep
from epicycle.analysis.tolerance import runout_members
from epicycle.plots.save import figure_bytes


def parse(r) -> dict:
    assert r.rc == 0, r.err
    return json.loads(r.out)


def test_json_is_the_issue_form_and_matches_the_file_and_the_library(cli, tmp_path):
    out = tmp_path / "tol"
    d = parse(cli("tolerance", "--pin-tolerance", "20e-6", "--runout-tolerance", "15e-6", "--backlash-tolerance",
                  "rb=10e-6", "--distribution", "runout=uniform", "--samples", "300", "--seed", "4", "--torque", "1500",
                  "--json", "--out", out))
    assert set(d) == {"samples", "k_gamma", "table"} and d["samples"] == 300
    assert set(d["k_gamma"]) == {"s1a", "ab", "rb", "s2b"}
    assert all(set(v) == {"mean", "p50", "p95", "p99", "max", "p95_ci"} for v in d["k_gamma"].values())
    res = ep.ToleranceResult.from_netcdf(out / "tolerance.nc")
    assert res.to_dict() == d
    gs = ep.preset("ravigneaux-paper")
    tol = ep.Tolerances(pin_tangential={p: ep.Tolerance(20e-6) for p in gs.planets},
                        pin_radial={p: ep.Tolerance(20e-6) for p in gs.planets},
                        runout={b: ep.Tolerance(15e-6, "uniform") for b in runout_members(gs)},
                        backlash={m.name: ep.Tolerance(10e-6) for m in gs.meshes_of_kind("rb")})
    lib = ep.tolerance_study(gs, tol, samples=300, seed=4, torque=1500.0)
    assert np.array_equal(lib.dataset.k_gamma.values, res.dataset.k_gamma.values)
    assert res.dataset.attrs["input_torque_Nm"] == 1500.0
    assert np.all(res.dataset.backlash_change.sel(mesh=["s1a1", "a1b1", "s2b1"]).values == 0)
    assert np.any(res.dataset.backlash_change.sel(mesh="rb1").values != 0)
    assert {p.name for p in out.iterdir()} == {"tolerance.nc", "k_gamma_histogram.png", "k_gamma_cumulative.png"}


def test_targets_groups_globs_and_overrides(cli, tmp_path):
    """--pin-tolerance a*=... reaches the a planets only; a later --pin-radial-tolerance overrides the
    radial one of b2; --runout-tolerance central= the central members only."""
    d = tmp_path / "t"
    r = cli("tolerance", "--pin-tolerance", "a*=10e-6", "--pin-radial-tolerance", "b2=5e-6", "--runout-tolerance",
            "central=8e-6", "--samples", "50", "--out", d)
    assert r.rc == 0, r.err
    ds = ep.ToleranceResult.from_netcdf(d / "tolerance.nc").dataset
    tol = json.loads(ds.attrs["tolerances"])
    assert set(tol["pin_tangential"]) == {"a1", "a2", "a3"}
    assert set(tol["pin_radial"]) == {"a1", "a2", "a3", "b2"} and tol["pin_radial"]["b2"]["tolerance_m"] == 5e-6
    assert set(tol["runout"]) == {"s1", "s2", "r"}
    assert np.all(ds.pin_tangential_error.sel(planet="b1").values == 0)
    assert "K_gamma 1.10 for 3 planets" in r.out and "P95" in r.out


@pytest.mark.parametrize("argv, message", [
    (["--pin-tolerance", "p1=x"], "--pin-tolerance 'p1=x': expected [TARGET=]T"),
    (["--backlash-tolerance", "zz*=1e-6"], "--backlash-tolerance 'zz*=1e-6': 'zz*' matches none"),
    (["--torque", "-3"], "--torque -3.0: a finite input torque > 0 [N m]"),
    (["--speed", "0"], "--speed 0.0: an input speed > 0 [r/min]"),
])
def test_refusals_are_one_line_and_write_nothing(cli, tmp_path, argv, message):
    r = cli("tolerance", *argv, "--out", tmp_path / "t")
    assert r.rc == 2 and r.out == "" and r.err == f"epicycle: error: {message}" + r.err.split(message, 1)[1]
    assert r.err.count("\n") == 1 and not (tmp_path / "t").exists()


def test_the_estimate_covers_what_is_written(tmp_path):
    """estimate_tolerance's output size is at least the file and figures written, and grows with the
    samples; a static study takes no RK4 steps, a dynamic one those of every sample's run."""
    gs = ep.preset("simple-planetary")
    tol = ep.Tolerances(pin_tangential={p: ep.Tolerance(20e-6) for p in gs.planets})
    for n in (300, 30000):
        est = ep.estimate_tolerance(gs, tol, n)
        res = ep.tolerance_study(gs, tol, samples=n)
        res.to_netcdf(tmp_path / "t.nc")
        written = (tmp_path / "t.nc").stat().st_size + sum(len(f) for f in (
            figure_bytes(res.plot()), figure_bytes(res.plot_cumulative())))
        assert est.steps == 0 and written < est.output_bytes < 3 * written + 500_000, (n, written, est)
    dyn = ep.estimate_tolerance(gs, tol, 10, speed_rpm=2000.0)
    one = ep.estimate_simulation(gs.with_speed(2000.0), options=ep.SolverOptions(record_periods=1))
    assert dyn.steps == 10 * one.steps
