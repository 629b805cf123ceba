"""The gear engineer's outputs (issue 13): dynamic factor and transmission error, spectra, mode
shapes, Campbell excitability by planet phasing, static load sharing with contact against torque.

Each test asserts a physical property or a published rule with its tolerance:

* K_v = 1 and DTE = 0 for a set without fluctuation or errors (its run stays on the static
  equilibrium the reference uses, at 100 and 3000 r/min); with fluctuation K_v -> 1 as the speed
  falls (in-phase planets share a quasi-static load exactly, so only dynamics moves K_v);
* the DTE spectrum of the paper's set has its lines at the eccentricity frequency, the mesh
  harmonics and their sidebands h f_mesh +- f_ecc, at the frequencies the kinematics give, and no
  line off the grid of the excitation period;
* a mode drawn from its shape vector moves the bodies as its kinetic-energy shares say;
* Parker (2000)'s phasing rules hold on simple sets with N = 3, 4, 5 planets (numerical test
  against the closed form), and in-phase planets of the compound set excite only rotational modes;
* the static solution with contact equals the linear one when every contact stays closed; with a
  tangential pin error the static LSC falls with rising torque towards 1, is exactly N / (N - 1)
  while the erring planet is out of contact, and is 1 with a floating sun or without the error;
  a radial error leaves a simple set's sharing equal (the planet turns to absorb it).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import epicycle as ep
from epicycle.analysis.dense import dense_mesh
from epicycle.analysis.excitability import PHASING_TOL, simple_set
from epicycle.analysis.modal import stationary
from epicycle.gears.geometry import base_radius, centre_distance
from epicycle.model import Body, Gear, GearSet, Mesh, Operating, Support
from epicycle.plots.modes import mode_geometry


def planetary(zs: int, zp: int, planets: int, speed: float = 3000.0) -> GearSet:
    """A simple planetary set (sun input, ring held, carrier output) with the given teeth: the
    simple-planetary preset's materials and stiffnesses, equally spaced planets."""
    m, alpha, xi = 2e-3, 20.0, 0.05
    zr = zs + 2 * zp
    rb = lambda z: base_radius(m, z, math.radians(alpha))  # noqa: E731
    rho, width = 7850.0, 0.03

    def disk(z: int) -> tuple[float, float]:
        r = m * z / 2
        mass = rho * math.pi * r * r * width
        return mass, 0.5 * mass * r * r

    ms, js = disk(zs)
    mp, jp = disk(zp)
    r_in, r_out = m * zr / 2, m * zr / 2 + 0.012
    mr = rho * math.pi * (r_out**2 - r_in**2) * width
    bodies = [Body("s", "central", ms, js), Body("c", "carrier", 2.5, 0.012),
              Body("r", "central", mr, 0.5 * mr * (r_out**2 + r_in**2))]
    gears = [Gear("s", "s", rb(zs), zs, m, alpha), Gear("r", "r", rb(zr), zr, m, alpha, internal=True)]
    meshes = []
    for n in range(planets):
        p = f"p{n + 1}"
        bodies.append(Body(p, "planet", mp, jp, centre_distance(m, zs, zp), 360.0 * n / planets))
        gears.append(Gear(p, p, rb(zp), zp, m, alpha))
        meshes += [Mesh(f"sp{n + 1}", "sp", "s", p, 5e8, 0.2, None, 50e-6, xi),
                   Mesh(f"rp{n + 1}", "rp", p, "r", 5e8, 0.2, None, 50e-6, xi)]
    supports = [Support(b.name, "translational", 1e8, 1.0, xi) for b in bodies]
    supports.append(Support("r", "torsional", 1e9 * rb(zr) ** 2, 1.0, xi))
    return GearSet(name="test-planetary", bodies=tuple(bodies), gears=tuple(gears), meshes=tuple(meshes),
                   supports=tuple(supports), operating=Operating("s", speed, "r", {"s": 200.0}, balance="c"))


# -- dynamic factor and DTE ------------------------------------------------------------------------
@pytest.mark.physics
@pytest.mark.parametrize("speed", [100.0, 3000.0])
def test_dynamic_factor_is_one_without_fluctuation_and_errors(speed):
    gs = ep.preset("simple-planetary").with_overrides({"meshes.*.fluctuation": 0.0})
    m = ep.simulate(gs, speed, options=ep.SolverOptions(record_periods=4)).metrics()
    assert np.all(np.abs(m.dynamic_factor - 1.0) < 1e-9)
    assert np.all(m.dte_p2p < 1e-12 * m.static_deflection)  # the run stays on the static equilibrium


@pytest.mark.physics
def test_dynamic_factor_tends_to_one_at_low_speed():
    gs = ep.preset("simple-planetary")  # v = 0.2, planets in phase (30 / 3, 78 / 3 whole)
    excess = [float(np.max(ep.simulate(gs, s, options=ep.SolverOptions(record_periods=8)).metrics().dynamic_factor) - 1)
              for s in (100.0, 300.0, 1000.0)]
    assert 0 < excess[0] < excess[1] < excess[2]
    assert excess[0] < 2e-4  # measured 1.0e-4 at 100 r/min, 1.2e-3 at 1000


@pytest.mark.physics
def test_frequency_response_json_and_sweeps():
    gs = ep.preset("simple-planetary")
    opts = ep.FrequencyResponseOptions(record=16, samples_per_mesh_period=16, resonances=False)
    res = ep.frequency_response(gs, [2000.0, 2500.0], options=opts)
    d = res.to_dict()
    assert set(d) == {"speed_rpm", "dynamic_factor", "dte_rms_m", "contact_loss"}
    assert set(d["dynamic_factor"]) == {"sp", "rp"} and set(d["dynamic_factor"]["sp"]) == {"up", "down"}
    # the first point of the up sweep starts from static equilibrium, as a plain simulate does
    solver = opts.solver(ep.SolverOptions(), 1)
    ref = ep.simulate(gs, 2000.0, options=solver).metrics()
    sp = np.array(ref.kinds) == "sp"
    assert d["dynamic_factor"]["sp"]["up"][0] == pytest.approx(float(np.mean(ref.dynamic_factor[sp])), rel=1e-12)
    assert d["dte_rms_m"]["rp"]["up"][0] == pytest.approx(float(np.mean(ref.dte_rms[~sp])), rel=1e-12)


# -- spectra ---------------------------------------------------------------------------------------
@pytest.mark.physics
def test_dte_spectrum_lines_of_the_paper_set():
    r = ep.simulate(ep.preset("ravigneaux-paper"), 2401.0, options=ep.SolverOptions(record_periods=8))
    sp = r.dte_spectrum("s1a1")
    f_mesh, f_ecc = sp.labels["1x mesh"], sp.labels["s1 ecc"]
    assert f_mesh == pytest.approx(1.05 * 2401.0, rel=1e-12)  # 36 teeth x 1.75 w_s1 (docs/model.md 6)
    assert f_ecc == pytest.approx(f_mesh / 36.0, rel=1e-12)  # s1 turns once per 36 mesh cycles
    bin_hz = sp.frequency_Hz[1]
    expected = {"s1 ecc", "1x mesh", "1x mesh - 1 s1", "1x mesh + 1 s1", "2x mesh", "2x mesh - 1 s1", "2x mesh + 1 s1"}
    top = sp.peaks(7)
    assert {p.label for p in top} == expected
    assert all(abs(p.frequency_Hz - p.label_Hz) <= 0.5 * bin_hz for p in top)
    a = sp.amplitude
    i = int(round(f_mesh / bin_hz))
    assert min(a[i - 8], a[i + 8]) > 0.1 * a[i]  # the sidebands: 32 % and 38 % of the mesh line
    k = np.arange(a.size)  # 8 excitation periods: lines only every 8 bins (Hann leakage +-1 bin)
    off = np.minimum(k % 8, 8 - k % 8) >= 2
    assert a[off].max() < 1e-3 * a.max()


def test_dense_output_matches_a_finer_record():
    gs = ep.preset("ravigneaux-paper").with_speed(2401.0)
    coarse = ep.simulate(gs, options=ep.SolverOptions(settle_periods=2, record_periods=1, samples_per_mesh_period=16,
                                                      steps_per_mesh_period=64))
    fine = ep.simulate(gs, options=ep.SolverOptions(settle_periods=2, record_periods=1, samples_per_mesh_period=64,
                                                    steps_per_mesh_period=64))
    t, d, v = dense_mesh(coarse, "s1a1", 4)
    dh = fine.dataset.mesh_deflection.sel(mesh="s1a1").values[: t.size]
    vh = fine.dataset.mesh_deflection_rate.sel(mesh="s1a1").values[: t.size]
    assert np.allclose(t, fine.dataset.time.values[: t.size], rtol=0, atol=1e-12)
    assert np.max(np.abs(d - dh)) < 2e-4 * np.ptp(dh)  # measured 7e-5 (linear interpolation: 2e-2)
    assert np.max(np.abs(v - vh)) < 1e-3 * np.ptp(vh)  # measured 3e-4


# -- mode shapes -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["ravigneaux-paper", "simple-planetary"])
def test_drawn_mode_moves_the_bodies_its_energy_shares_say(name):
    gs = ep.preset(name, planets=4)
    res = ep.modal(gs)
    checked = 0
    for mode in res.elastic_modes:
        shapes, scale = mode_geometry(res, gs, mode)
        energy = {s.name: gs.body(s.name).mass * (s.x**2 + s.y**2) + gs.body(s.name).inertia * s.theta**2 for s in shapes}
        total = sum(energy.values())
        outer = max(math.hypot(*s.centre) + s.radius for s in shapes)
        if mode.multiplicity == 1:
            for body, share in mode.kinetic_energy.items():
                assert energy[body] / total == pytest.approx(share, abs=1e-9)
            checked += 1
        for s in shapes:  # a family's resting members are drawn at rest
            central = gs.body(s.name).kind != "planet"
            if central and mode.family == "rotational":
                assert scale * math.hypot(s.x, s.y) < 1e-6 * outer
            if central and mode.family == "translational":
                assert scale * s.radius * abs(s.theta) < 1e-6 * outer
            if central and mode.family == "planet":
                assert scale * (math.hypot(s.x, s.y) + s.radius * abs(s.theta)) < 1e-6 * outer
    assert checked >= 5


# -- Campbell excitability -------------------------------------------------------------------------
@pytest.mark.parametrize(("zs", "zp", "n"), [(31, 23, 3), (30, 24, 3), (31, 23, 4), (31, 24, 5)])
def test_planet_phasing_rules_of_parker_2000(zs, zp, n):
    gs = planetary(zs, zp, n)
    assert simple_set(gs) == (zs, n)
    res = ep.modal(gs)
    model = ep.assemble(stationary(gs))
    seen = set()
    for mode in res.elastic_modes:
        for h in range(1, 2 * n + 1):
            rho = ep.excitation_ratio(model, res.shapes[:, list(mode.indices)], h)
            rule = ep.parker_rule(mode.family, h, zs, n)
            assert (rho > PHASING_TOL) == rule, (mode.family, mode.frequency_Hz, h, rho)
            assert rho < 1e-9 or rho > 1e-3  # a clear verdict either way
            seen.add((mode.family, rule))
    assert ("rotational", True) in seen and ("translational", False if zs % n == 0 else True) in seen
    if n >= 4:
        assert ("planet", True) in seen and ("planet", False) in seen


def test_phasing_at_speed_splits_translational_pairs_by_whirl():
    """At speed each translational pair splits into two whirls; of the harmonics with
    (l z_s +- 1) / N whole, each excites only one of them (residue +1 or -1)."""
    zs, n = 31, 4
    gs = planetary(zs, 23, n)
    res = ep.modal(gs, 3000.0)
    model = ep.assemble(gs)
    for mode in (m for m in res.elastic_modes if m.family == "translational"):
        residues = {(h * zs) % n for h in range(1, 2 * n + 1)
                    if ep.excitation_ratio(model, res.shapes[:, list(mode.indices)], h) > PHASING_TOL}
        assert residues in ({1}, {n - 1})


def test_campbell_verdicts_of_the_compound_set_with_planets_in_phase():
    res = ep.campbell(ep.preset("ravigneaux-paper"), np.arange(0.0, 3001.0, 250.0), harmonics=2)
    assert res.resonances
    for r in res.resonances:
        if r["family"] == "rotational":
            assert r["excitable"] and r["excitation"] == pytest.approx(1.0, abs=1e-9)  # every mesh of a type in phase
        else:
            assert not r["excitable"]
    data = json.loads(json.dumps(res.to_dict()))
    assert {"family", "excitable", "excitation"} <= set(data["resonances"][0])


def test_campbell_verdicts_agree_with_parker_on_a_simple_set():
    zs, n = 31, 4
    res = ep.campbell(planetary(zs, 23, n), np.arange(0.0, 6001.0, 250.0), harmonics=4)
    for r in res.resonances:
        if r["family"] in ("rotational", "planet"):
            assert r["excitable"] == r["parker"]
        elif r["excitable"]:
            assert r["parker"]  # translational: one whirl of a pair only


# -- static load sharing with contact ----------------------------------------------------------------
def test_contact_solution_equals_the_linear_one_when_every_contact_stays_closed():
    gs = ep.preset("ravigneaux-paper")
    lin = ep.static_equilibrium(gs, with_errors=True)
    con = ep.static_contact(gs, with_errors=True)
    assert not lin.open_meshes and np.all(con.contact == 1)
    assert np.allclose(con.q, lin.q, rtol=0, atol=1e-12 * np.max(np.abs(lin.q)))
    assert np.allclose(con.mesh_forces, lin.mesh_forces, rtol=1e-10)


def test_contact_solution_opens_the_mesh_the_linear_one_puts_in_tension():
    gs = ep.preset("simple-planetary")
    p1 = gs.body("p1")
    gs = gs.replace(errors=(ep.CentreOffset("p1", 20e-6, p1.pin_angle_deg + 90.0, False),))
    gs = gs.replace(operating=ep.Operating("s", 3000.0, "r", {"s": 5.0}, balance="c"))
    lin = ep.static_equilibrium(gs, with_errors=True)
    con = ep.static_contact(gs, with_errors=True)
    assert set(lin.open_meshes) == {"sp1", "rp1"}
    assert con.open_meshes == ("sp1", "rp1") and np.all(con.mesh_forces[:2] == 0.0)
    torque = lambda st: sum(f * abs(st.model.meshes.arms[j, 0]) for j, f in enumerate(st.mesh_forces)  # noqa: E731
                            if st.model.meshes.kinds[j] == "sp")
    assert torque(con) == pytest.approx(5.0, rel=1e-9)  # the two planets in contact carry the sun torque


def test_static_lsc_with_a_tangential_pin_error_falls_with_torque():
    gs = ep.preset("simple-planetary")
    torques = np.geomspace(2.0, 2000.0, 25)
    res = ep.load_sharing_vs_torque(gs, torques, pin=("p1", 20e-6), floating={"s": 0.0})
    lsc = res.dataset.lsc
    for kind in ("sp", "rp"):
        rigid = lsc.sel(case="tangential pin error, rigid", kind=kind).values
        assert np.all(np.diff(rigid) <= 1e-12) and rigid[-1] < rigid[0]
        lost = res.dataset.contact.sel(case="tangential pin error, rigid", mesh="sp1").values == 0
        assert lost[0] and not lost[-1]
        assert np.allclose(rigid[lost], 1.5, rtol=0, atol=1e-12)  # N / (N - 1): two planets share
        assert 1.0 < rigid[-1] < 1.02  # approaches 1 as the mesh deflection outgrows the error
        assert np.allclose(lsc.sel(case="tangential pin error, floating s=0", kind=kind).values, 1.0, atol=1e-9)
        assert np.allclose(lsc.sel(case="radial pin error, rigid", kind=kind).values, 1.0, atol=1e-9)
    none = ep.load_sharing_vs_torque(gs, torques[::6])
    assert np.allclose(none.dataset.lsc.values, 1.0, atol=1e-12)
    assert res.to_dict()["k_gamma"]  # rating practice's K_gamma for 3 planets, with its source


def test_static_summary_is_consistent():
    st = ep.static_equilibrium(ep.preset("ravigneaux-paper"), with_errors=True)
    info = json.loads(json.dumps(st.summary()))
    assert info["mesh_forces_N"] == st.to_dict()["mesh_forces_N"]
    f = info["mesh_forces_N"]
    lsc = 3 * max(f[f"s1a{i}"] for i in (1, 2, 3)) / sum(f[f"s1a{i}"] for i in (1, 2, 3))
    assert info["load_sharing"]["s1a"] == pytest.approx(lsc, rel=1e-12)
    sup = info["support_forces"]
    # the held ring's torsional support carries the torque the suns leave: T_r = -(T_s1 + T_s2) with the carrier free
    t_s2 = st.model.torques["s2"]
    assert abs(sup["r_t"]["torque_Nm"]) == pytest.approx(abs(2000.0 + t_s2), rel=1e-6)
    assert set(info["displacements"]) == set(st.model.bodies)
