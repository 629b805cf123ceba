"""A newcomer's habits (issue 22): records that draw smooth curves, misspelt options, single speeds,
labels a person reads."""

from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

import epicycle as ep
import epicycle.limits as limits

SHORT = ["--preset", "simple-planetary", "--settle", "1", "--record", "2", "--no-figures"]


def _one_line(r) -> str:
    assert r.rc == 2 and r.out == "" and r.err.count("\n") == 1, (r.rc, r.err)
    return r.err


# -- item 3: records that draw smooth curves -----------------------------------------------------------------
def test_simulate_saves_64_states_per_mesh_period_unless_told(cli, tmp_path):
    """By default 64 saved states per mesh period (a polygon through them departs from a harmonic k of
    the mesh frequency by 1 - cos(pi k / 64) of its amplitude: 0.12 % at k = 1), the time step of the
    record T_mesh / 64; --samples 16 gives the former grid; with --steps 96 the default is 48, the
    largest divisor up to 64; a --samples that does not divide --steps is refused in one line."""
    for extra, want in (([], 64), (["--samples", "16"], 16), (["--steps", "288"], 48)):
        out = tmp_path / f"run{want}"
        r = cli("simulate", *SHORT, *extra, "--out", out)
        assert r.rc == 0, r.err
        with xr.open_dataset(out / "response.nc") as ds:
            assert ds.attrs["samples_per_mesh_period"] == want
            dt = np.diff(ds.time.values)
            np.testing.assert_allclose(dt, 1.0 / ds.attrs["mesh_frequency_Hz"] / want, rtol=1e-9)
    assert 1 - math.cos(math.pi / 64) < 1.3e-3 < 1 - math.cos(math.pi / 16)
    err = _one_line(cli("simulate", *SHORT, "--steps", "96", "--samples", "5", "--out", tmp_path / "bad"))
    assert err == "epicycle: error: --samples 5: must divide --steps 96\n"
    assert not (tmp_path / "bad").exists()


def test_the_memory_check_counts_the_denser_record(cli, tmp_path, monkeypatch):
    """With room for the record of 16 states per mesh period but not for 4 times as many, the default
    run is refused by its estimate before anything is written, and --samples 16 runs."""
    gs = ep.preset("simple-planetary")
    need = {s: ep.estimate_simulation(gs, options=ep.SolverOptions(settle_periods=1, record_periods=400,
                                                                   samples_per_mesh_period=s)).memory_bytes
            for s in (16, 64)}
    assert need[64] > 3 * need[16]
    room = math.sqrt(need[16] * need[64]) / limits.MEMORY_FRACTION
    monkeypatch.setattr(limits, "available_memory", lambda: int(room))
    argv = ["simulate", "--preset", "simple-planetary", "--settle", "1", "--record", "400", "--no-figures"]
    err = _one_line(cli(*argv, "--out", tmp_path / "dense"))
    assert "of memory, more than the" in err and not (tmp_path / "dense").exists()
    r = cli(*argv, "--samples", "16", "--out", tmp_path / "sparse")
    assert r.rc == 0, r.err


def test_orbit_records_64_states_per_mesh_period(cli, tmp_path):
    """orbit.nc holds 64 states per mesh period, the RK4 steps per mesh period a multiple of them (320
    against 272 with --samples 16: both within omega h <= 0.5); the orbit is the same to the RK4
    error of the two grids: the multipliers agree to 1e-4."""
    argv = ["orbit", "--preset", "simple-planetary", "--speed", "2000", "--settle", "3"]
    r = cli(*argv, "--out", tmp_path / "o", "--json")
    assert r.rc == 0, r.err
    with xr.open_dataset(tmp_path / "o" / "orbit.nc") as ds:
        assert ds.attrs["samples_per_mesh_period"] == 64 and ds.attrs["steps_per_mesh_period"] == 320
        np.testing.assert_allclose(np.diff(ds.time.values), 1.0 / ds.attrs["mesh_frequency_Hz"] / 64, rtol=1e-9)
    r16 = cli(*argv, "--samples", "16", "--json")
    assert r16.rc == 0, r16.err
    mu = [np.array([complex(*m) if isinstance(m, list) else complex(m["re"], m["im"]) for m in json.loads(x.out)
                    ["multipliers"]]) for x in (r, r16)]
    np.testing.assert_allclose(mu[0], mu[1], rtol=0, atol=1e-4)
