"""A newcomer's habits (issue 22): records that draw smooth curves, misspelt options, single speeds,
labels a person reads."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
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
    err = _one_line(cli("simulate", *SHORT, "--steps", "96", "--samples", "128", "--out", tmp_path / "bad"))
    assert err == "epicycle: error: --samples 128: at most --steps 96 (saved states per mesh period)\n"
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


# -- item 7: habits ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("argv", "line"), [
    (["simulate", "--sped", "3000"], "unrecognized arguments: --sped; did you mean --speed?"),
    (["simulate", "--recrd=3"], "unrecognized arguments: --recrd; did you mean --record?"),
    (["new", "simple", "--sun", "28", "--face-widht", "20"],
     "unrecognized arguments: --face-widht; did you mean --face-width?"),
    (["static", "--xyzzy"], "unrecognized arguments: --xyzzy (the options: epicycle static --help)"),
])
def test_a_misspelt_option_gets_the_closest_option_of_its_command(cli, argv, line):
    assert _one_line(cli(*argv)) == f"epicycle: error: {line}\n"


def _design_set():
    return ep.GearSet.from_design(ep.SimpleDesign(sun=28, planet=26, ring=80, module=2e-3, planets=4, face_width=0.02))


def test_set_replaces_a_model_by_a_number_adds_model_parameters_and_one_backlash_source():
    """--set meshes.*.stiffness=5e8 turns a geometry model into the harmonic model of that mean;
    stiffness.first_harmonic_only (a parameter the file does not carry) can be added, and the wave
    is then a cosine about the model's mean (its extremes symmetric about it); setting backlash
    replaces the builder's circumferential play instead of clashing with it."""
    from epicycle.assembly import assemble, stiffness_terms

    gs = _design_set()
    harmonic = assemble(gs.with_overrides({"meshes.*.stiffness": 5e8, "meshes.*.fluctuation": 0.2}))
    np.testing.assert_allclose(harmonic.meshes.stiffness, 5e8, rtol=1e-12)
    assert {m.kind for m in harmonic.meshes.models} == {"harmonic"}
    cosine = assemble(gs.with_overrides({"meshes.*.stiffness.first_harmonic_only": True}))
    t = np.linspace(0.0, 2 * math.pi / cosine.kinematics.mesh_frequency[0], 2001)
    k = stiffness_terms(cosine, t)[:, 0]
    mean = assemble(gs).meshes.stiffness[0]
    assert 0.5 * (k.max() + k.min()) == pytest.approx(mean, rel=1e-4) and np.ptp(k) > 0.1 * mean
    b = assemble(gs.with_overrides({"meshes.sp1.backlash": 1e-5})).meshes.backlash
    assert b[0] == pytest.approx(1e-5, rel=1e-12) and b[1] != pytest.approx(1e-5)


def test_the_chart_takes_a_stiffness_model_at_its_mean():
    """A set with iso6336 meshes charts as the harmonic set of their mean stiffnesses, point for point."""
    from epicycle.assembly import assemble

    gs = _design_set()
    means = assemble(gs).meshes.stiffness
    numbers = gs.with_overrides({f"meshes.{m.name}.stiffness": float(k) for m, k in zip(gs.meshes, means, strict=True)})
    speeds, vs = [1500.0, 3000.0], [0.1, 0.3]
    a, b = (ep.parametric_chart(x, speeds, vs).max_abs for x in (gs, numbers))
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_continue_stops_at_max_points(cli):
    r = cli("continue", "--preset", "simple-planetary", "--from", "2000", "--to", "3000", "--max-points", "5")
    assert r.rc == 0 and "5 orbits" in r.out and "stopped at points" in r.out, r.out
    assert _one_line(cli("continue", "--from", "2000", "--to", "3000", "--max-points", "1")) == \
        "epicycle: error: --max-points 1: a whole number >= 2\n"


def test_a_single_speed_where_a_range_is_asked(cli, tmp_path):
    from epicycle.cli.common import parse_speeds

    np.testing.assert_array_equal(parse_speeds("4500:4500:1", positive=True), [4500.0])
    r = cli("stability", "--chart", "--preset", "simple-planetary", "--speeds", "2500:2500:1", "--fluctuations",
            "0.1:0.2:0.1", "--json")
    assert r.rc == 0 and json.loads(r.out)["speeds"] == 1, r.err
    err = _one_line(cli("campbell", "--speeds", "2500:2500:1", "--out", tmp_path / "c"))
    assert "a Campbell diagram needs at least two speeds" in err


def test_labels_a_person_reads(cli):
    """A held member's speed ratio is 0, not the solve's round-off; the readable axis names; the paper's
    ring-mesh note in its own names, once for the three rb meshes."""
    from epicycle.plots.style import quantity_label

    for held in ("r", "c", "s"):
        inp = "c" if held != "c" else "s"
        gs = ep.GearSet.from_design(ep.SimpleDesign(sun=28, planet=26, ring=80, module=2e-3, planets=4,
                                                    face_width=0.02, input=inp, held=held))
        info = ep.describe(gs)
        assert info["speed_ratios"][held] == 0.0
        assert (info["carrier_speed_rpm"] == 0.0) == (held == "c")
    assert quantity_label("speed_rpm", "r/min") == "input speed [r/min]"
    assert quantity_label("floating.s1", "1") == "floating w of s1 [-]"
    out = cli("show", "--preset", "ravigneaux-paper").out
    (note,) = [line for line in out.splitlines() if line.startswith("no contact ratio")]
    assert note.startswith("no contact ratio for rb1, rb2, rb3: involute interference: the tip of ring r ")
    assert "its mate, planet gear bNA; ring r needs a tip radius >= 164.37 mm" in note


def test_the_load_sharing_table_has_the_rated_torque(cli, tmp_path):
    r = cli("load-sharing", "--preset", "simple-planetary", "--pin-error", "p1=20e-6", "--out", tmp_path / "ls", "--json")
    torques = json.loads(r.out)["torque_Nm"]
    rated = ep.preset("simple-planetary").operating.torques["s"]
    assert any(abs(t - rated) <= 1e-9 * rated for t in torques)
    text = cli("load-sharing", "--preset", "simple-planetary", "--pin-error", "p1=20e-6", "--out", tmp_path / "ls2").out
    assert f"{rated:.4g}*" in text.splitlines()[1] and "* the model's rated torque (operating.torques.s)" in text
