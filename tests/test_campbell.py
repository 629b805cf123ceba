"""Campbell diagram (epicycle.analysis.campbell): branches against speed, mesh harmonics, resonances.

The frequencies at each speed are those of the undamped gyroscopic model (Cooley & Parker,
J. Sound Vib. 331 (2012) 3352-3371); at zero speed they must be the stationary ones of Lin &
Parker, J. Vib. Acoust. 121 (1999) 316-321. A resonance is where a mesh harmonic h f_mesh
meets a natural frequency, so recomputing the modes at the reported speed must show it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

from epicycle.analysis.campbell import campbell, find_resonances
from epicycle.analysis.modal import modal
from epicycle.assembly import assemble
from epicycle.cli.modal_cmds import parse_speeds
from epicycle.errors import OptionsError
from epicycle.presets import preset

SPEEDS = np.arange(0.0, 6001.0, 250.0)


@pytest.fixture(scope="module")
def gs():
    return preset("ravigneaux-paper")


@pytest.fixture(scope="module")
def camp(gs):
    return campbell(gs, SPEEDS)


def test_speed_zero_equals_modal(gs, camp) -> None:
    """At 0 r/min the gyroscopic branches start at the stationary natural frequencies."""
    np.testing.assert_allclose(camp.frequencies_Hz[0], modal(gs).frequencies_Hz, rtol=1e-9, atol=1e-6)
    assert camp.rigid == 1 and np.all(camp.frequencies_Hz[:, 0] == 0.0)
    assert camp.mesh_frequency_Hz[0] == 0.0


def test_branches_follow_modal_at_speed(gs, camp) -> None:
    """Every row is modal(gs, speed) at that speed, and the mesh frequency is the model's."""
    k = int(np.flatnonzero(SPEEDS == 2500.0)[0])
    np.testing.assert_allclose(camp.frequencies_Hz[k], modal(gs, 2500.0).frequencies_Hz, rtol=1e-9, atol=1e-6)
    fm = assemble(gs.with_speed(2500.0)).kinematics.mesh_frequency[0] / (2 * math.pi)
    assert camp.mesh_frequency_Hz[k] == pytest.approx(fm, rel=1e-12)
    np.testing.assert_allclose(camp.mesh_frequency_Hz, fm * SPEEDS / 2500.0, rtol=1e-9)
    assert np.max(camp.max_real_part) < 1e-9 * 2 * math.pi * camp.frequencies_Hz.max()


def test_resonances_are_crossings(gs, camp) -> None:
    """At a reported resonance speed s*, h f_mesh(s*) equals the reported branch frequency at s*
    within the linear-interpolation error (checked by recomputing the modes there)."""
    res = camp.resonances
    assert len(res) > 20
    assert all(SPEEDS[0] < r["speed_rpm"] <= SPEEDS[-1] for r in res)
    assert {r["harmonic"] for r in res} == {1, 2, 3}
    assert [r["speed_rpm"] for r in res] == sorted(r["speed_rpm"] for r in res)
    for r in res[:: max(len(res) // 12, 1)]:
        s = r["speed_rpm"]
        f = modal(gs, s).frequencies_Hz[r["mode"]]
        fm = assemble(gs.with_speed(s)).kinematics.mesh_frequency[0] / (2 * math.pi)
        assert r["harmonic"] * fm == pytest.approx(f, rel=1e-4)
        assert r["frequency_Hz"] == pytest.approx(f, rel=1e-4)
        assert r["mode"] >= camp.rigid


def test_resonances_do_not_depend_on_the_grid(gs, camp) -> None:
    """Halving the speed step finds the same crossings (none missed, none spurious)."""
    fine = campbell(gs, np.arange(0.0, 6001.0, 125.0), harmonics=3)
    assert len(fine.resonances) == len(camp.resonances)
    for a, b in zip(camp.resonances, fine.resonances):
        assert (a["harmonic"], a["mode"]) == (b["harmonic"], b["mode"])
        assert a["speed_rpm"] == pytest.approx(b["speed_rpm"], abs=0.05)


def test_find_resonances_synthetic() -> None:
    """Linear interpolation is exact on straight lines; a zero on a grid point counts once;
    degenerate branches give one resonance of multiplicity 2."""
    s = np.array([0.0, 100.0, 200.0, 300.0])
    fm = s / 10.0  # 0, 10, 20, 30 Hz
    f = np.array([[0.0, 15.0, 15.0, 20.0]] * 4)
    res = find_resonances(s, f, fm, harmonics=[1, 2], skip=1)
    one = [r for r in res if r["harmonic"] == 1]
    assert [(r["speed_rpm"], r["mode"], r["multiplicity"]) for r in one] == [(150.0, 1, 2), (200.0, 3, 1)]
    two = [r for r in res if r["harmonic"] == 2]
    assert [(r["speed_rpm"], r["multiplicity"]) for r in two] == [(75.0, 2), (100.0, 1)]
    assert all(r["frequency_Hz"] == pytest.approx(r["harmonic"] * r["speed_rpm"] / 10) for r in res)


def test_netcdf_roundtrip_and_plot(camp, tmp_path) -> None:
    path = tmp_path / "c.nc"
    camp.to_netcdf(path)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds.natural_frequency.values, camp.frequencies_Hz)
        np.testing.assert_allclose(ds.speed_rpm.values, SPEEDS)
        np.testing.assert_allclose(ds.excitation.sel(harmonic=2).values, 2 * camp.mesh_frequency_Hz)
        np.testing.assert_allclose(ds.resonance_speed_rpm.values, [r["speed_rpm"] for r in camp.resonances])
        assert json.loads(ds.attrs["resonances_json"]) == camp.resonances
    assert [p.name for p in tmp_path.iterdir()] == ["c.nc"]  # no temporary file left
    fig = camp.plot()
    assert isinstance(fig, Figure)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_campbell_rejects_bad_input(gs) -> None:
    for bad in ([0.0], [0.0, 0.0], [100.0, 50.0], [0.0, float("nan")]):
        with pytest.raises(OptionsError, match="speeds_rpm"):
            campbell(gs, bad)
    with pytest.raises(OptionsError, match="harmonics"):
        campbell(gs, [0.0, 100.0], harmonics=0)


def test_parse_speeds() -> None:
    s = parse_speeds("0:6000:50")
    assert s.size == 121 and s[0] == 0.0 and s[-1] == 6000.0
    np.testing.assert_allclose(parse_speeds("0:1000:300"), [0, 300, 600, 900, 1000])
    np.testing.assert_allclose(parse_speeds("100:200:25"), [100, 125, 150, 175, 200])


# -- CLI -------------------------------------------------------------------------------------------
def test_cli_campbell_writes_both_files(cli, tmp_path) -> None:
    out = tmp_path / "tmp"
    r = cli("campbell", "--speeds", "0:3000:500", "--out", out)
    assert r.rc == 0, r.err
    assert sorted(p.name for p in out.iterdir()) == ["campbell.nc", "campbell.png"]
    assert "resonances" in r.out
    with xr.open_dataset(out / "campbell.nc", engine="h5netcdf") as ds:
        assert ds.sizes["speed_rpm"] == 7 and ds.sizes["harmonic"] == 3
    r = cli("campbell", "--speeds", "0:3000:500", "--harmonics", "2", "--out", out, "--force", "--json")
    assert r.rc == 0, r.err
    data = json.loads(r.out)
    assert data["harmonics"] == [1, 2] and len(data["speeds_rpm"]) == 7
    api = campbell(preset("ravigneaux-paper"), np.arange(0.0, 3001.0, 500.0), harmonics=2)
    assert data["resonances"] == api.resonances


@pytest.mark.parametrize("spec", ["0:3000", "3000:0:500", "0:3000:0", "0:3000:-5", "a:b:c", "-100:3000:10", ""])
def test_cli_campbell_bad_speeds(cli, tmp_path, spec: str) -> None:
    out = tmp_path / "never"
    r = cli("campbell", f"--speeds={spec}", "--out", out)
    assert r.rc == 2 and r.out == ""
    assert r.err.count("\n") == 1 and "--speeds" in r.err and "FROM:TO:STEP" in r.err
    assert not out.exists()
