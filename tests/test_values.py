"""Values, not just directions (issue 16, item 5): load sharing against the static solution,
decay rates against closed-form modal damping, the Lyapunov exponent against the slowest decay
rate, and randomised simulations checked against the torque balance of the mean mesh forces.

Closed forms used here:

* LSC = N max F / sum F (seed Eq. 13) is exactly 1 when the planets see identical excitations
  (rotational symmetry and meshes of a kind in phase): the response is symmetric and the only
  departure is round-off (measured below 1e-13).
* Stiffness-proportional (Rayleigh) damping C = beta K: the undamped modes decouple the damped
  equations, and mode i decays at sigma_i = xi_i omega_i = beta omega_i^2 / 2 exactly (e.g.
  Meirovitch, Fundamentals of Vibrations, 2001, Sec. 7.16). Every element gives it when its
  damping ratio is xi = beta sqrt(k / m) / 2, with m the mass, inertia, or for a mesh the
  equivalent inertia m_e = 1 / (r_bA^2 / J_A + r_bB^2 / J_B) (docs/model.md section 2): so the
  test pins the mesh damping magnitude c = 2 xi sqrt(k m_e), computed here from the TOML.
* The largest Lyapunov exponent of a stable periodic orbit of a linear time-invariant system
  under periodic forcing is the slowest decay rate of its homogeneous part; Benettin's estimate
  over n periods carries a bias of about log(c) / (n T) (c the projection of the first
  separation on the slowest mode).
* Mean-torque balance over whole periods of a periodic response: a body without torsional
  support has zero mean angular acceleration, so sum_j mean(F_j) arm_j = applied torque. For a
  simple planetary set: sum_n mean(F_sp,n) r_b,s = T_s and, planet by planet (both meshes act
  on the same base radius), mean(F_sp,n) = mean(F_rp,n).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from epicycle.analysis.motion import motion
from epicycle.analysis.response import simulate
from epicycle.analysis.static import static_equilibrium
from epicycle.assembly import assemble
from epicycle.assembly.excitation import excitation_period
from epicycle.kernel import rhs
from epicycle.kernel.pack import kernel_arrays
from epicycle.model import CentreOffset, from_dict, to_dict
from epicycle.presets import preset
from epicycle.simulation import SolverOptions, plan, run, slowest_decay_time, tables

pytestmark = pytest.mark.physics


def lsc(forces: np.ndarray) -> float:
    """Seed Eq. 13 for one instant: N max F / sum F."""
    return forces.size * forces.max() / forces.sum()


def by_kind(model, values: np.ndarray) -> dict[str, np.ndarray]:
    kinds = np.array(model.meshes.kinds)
    return {k: values[..., kinds == k] for k in dict.fromkeys(model.meshes.kinds)}


# -- load sharing -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name, options", [("ravigneaux-paper", SolverOptions(record_periods=2, with_errors=False)),
                                           ("simple-planetary", SolverOptions(record_periods=4))])
def test_lsc_of_a_symmetric_error_free_set_is_one(name, options):
    """Both presets have their planets in phase at every central gear (z / N whole), so without
    errors every planet sees the same excitation: LSC = 1 to round-off at every sample, while
    the forces themselves fluctuate (the check is not of a constant)."""
    resp = simulate(preset(name), options=options)
    stats = resp.load_sharing().statistics()
    f = resp.dataset.mesh_force.values
    for kind, s in stats.items():
        assert abs(s["max"] - 1.0) < 1e-9 and abs(s["mean"] - 1.0) < 1e-9, (kind, s)
        assert s["undefined_fraction"] == 0.0
    assert np.ptp(f, axis=0).min() > 1e-3 * np.abs(f).max()


def test_lsc_settles_to_the_static_lsc_of_a_pin_error():
    """A 20 um tangential position error of planet a1's pin, applied at t = 0 to the error-free
    static state (at rest): after 25 slowest decay times the dynamic LSC of every mesh type
    equals the static solution's with the error, computed here from static_equilibrium's mesh
    forces (mean stiffness: fluctuation off; 300 r/min). Tolerance 1e-9 of LSC - 1 (measured
    1e-12; the remaining transient is e^-25)."""
    base = preset("ravigneaux-paper").with_overrides({"meshes.*.fluctuation": 0.0}).with_speed(300.0)
    err = base.replace(errors=(CentreOffset("a1", 20e-6, 90.0, rotating=False),))
    model = assemble(err)
    static = by_kind(model, static_equilibrium(model, with_errors=True).mesh_forces)
    start = static_equilibrium(assemble(base)).q
    settle = math.ceil(25 * slowest_decay_time(model) / excitation_period(model).period)
    resp = simulate(err, options=SolverOptions(settle_periods=settle, record_periods=1),
                    initial_state=np.concatenate([start, np.zeros(model.n)]))
    stats = resp.load_sharing().statistics()
    for kind, f in static.items():
        want = lsc(f)
        assert want > 1.04, kind  # the error matters
        assert stats[kind]["max"] == pytest.approx(want, abs=1e-9 * (want - 1)), kind
        assert stats[kind]["mean"] == pytest.approx(want, abs=1e-9 * (want - 1)), kind


@pytest.mark.parametrize("w", [1.0, 0.6])
def test_lsc_follows_the_static_lsc_of_the_turning_s1_eccentricity_at_low_speed(w):
    """The seed's 60 um s1 eccentricity at 100 r/min turns at 18 rad/s, far below the lowest
    natural frequency, so the response is quasi-static: at every recorded instant t the LSC of
    each mesh type equals the static one with the errors at t (static_equilibrium(time=t)), to
    1e-3 of LSC - 1 (quasi-static error (w / w_1)^2 and damping lag 2 xi w / w_1; measured 1.1e-4
    rigid, 1.9e-4 floating at w = 0.6). Fluctuation off: the static solution has mean stiffness."""
    gs = preset("ravigneaux-paper").with_overrides({"meshes.*.fluctuation": 0.0}).with_speed(100.0)
    gs = gs.with_floating({"all": w})
    resp = simulate(gs, options=SolverOptions(settle_periods=1, record_periods=1))
    ds = resp.dataset
    model = resp.model
    start = ds.attrs["settle_periods"] * ds.attrs["excitation_period_s"]  # record time 0 in run time
    for i in range(0, ds.sizes["time"], 37):
        static = by_kind(model, static_equilibrium(model, with_errors=True, time=start + ds.time.values[i]).mesh_forces)
        dynamic = by_kind(model, ds.mesh_force.values[i])
        for kind in static:
            want = lsc(static[kind])
            assert want > 1.01
            assert lsc(dynamic[kind]) == pytest.approx(want, abs=1e-3 * (want - 1)), (kind, i)


@pytest.mark.parametrize("name", ["simple-planetary", "ravigneaux-paper"])
def test_static_mesh_forces_are_proportional_to_the_torque(name):
    """Linear statics without errors: from 1e-3 to 1e4 N m of input torque every mesh force
    scales with it and stays on the same loaded flank: the flank follows the direction of the
    torque path, not the size of the load. 1e-9 relative, plus the round-off of F = k (delta - b)
    with delta within a hair of b (1000 eps b k)."""
    gs = preset(name)
    key = f"operating.torques.{gs.operating.input}"
    t0 = gs.operating.torques[gs.operating.input]
    ref = static_equilibrium(gs)
    mf = ref.model.meshes
    atol = 1e3 * np.finfo(float).eps * mf.backlash.max() * mf.stiffness.max()
    for t in (1e-3, 1.0, 1e4):
        st_ = static_equilibrium(gs.with_overrides({key: t}))
        np.testing.assert_array_equal(st_.model.meshes.flank, mf.flank)
        np.testing.assert_allclose(st_.mesh_forces, ref.mesh_forces * t / t0, rtol=1e-9, atol=atol)


def test_centrifugal_load_moves_each_planet_outwards_and_leaves_the_mesh_forces():
    """options.centrifugal_load: the load m W^2 R on each pin of the simple set (W the carrier
    speed) moves each planet outwards by m W^2 R / (k - m W^2) (its bearing k, softened by the
    centripetal stiffness) and changes no mesh force: the radial shift opens the sun mesh and
    closes the ring mesh by sin(a) d each, which the planet turning by sin(a) d / r_b,p takes up
    (the same arm on both). Values from the TOML and Willis; 1e-9 relative."""
    d = to_dict(preset("simple-planetary"))
    d["options"]["centrifugal_load"] = True
    gs = from_dict(d)
    zs, zr = d["gears"]["s"]["teeth"], d["gears"]["r"]["teeth"]
    w_c = d["operating"]["speed_rpm"] * 2 * math.pi / 60 * zs / (zs + zr)
    off, on = static_equilibrium(preset("simple-planetary")), static_equilibrium(gs)
    np.testing.assert_allclose(on.mesh_forces, off.mesh_forces, rtol=1e-9)
    model = on.model
    for name in gs.planets:
        b = d["bodies"][name]
        k = d["supports"][name]["stiffness"] * d["supports"][name]["floating"]
        i = model.index(name, "x")
        psi = math.radians(b["pin_angle_deg"])
        radial = (on.q[i : i + 2] - off.q[i : i + 2]) @ np.array([math.cos(psi), math.sin(psi)])
        want = b["mass"] * w_c**2 * b["pin_radius"] / (k - b["mass"] * w_c**2)
        assert radial == pytest.approx(want, rel=1e-9), name
        assert want > 1e-6


def equivalent_inertia(d: dict, mesh: dict) -> float:
    """m_e = 1 / (r_bA^2 / J_A + r_bB^2 / J_B) of a mesh of the TOML dict d [kg]."""
    ga, gb = d["gears"][mesh["gear_a"]], d["gears"][mesh["gear_b"]]
    ja, jb = d["bodies"][ga["body"]]["inertia"], d["bodies"][gb["body"]]["inertia"]
    return 1.0 / (ga["base_radius"] ** 2 / ja + gb["base_radius"] ** 2 / jb)


def rattling_set(mesh_damping: str) -> dict:
    """simple-planetary at a light load (20 N m: 0.5 um of static compression) with a 3 um
    transmission error at 5 x the mesh frequency on every mesh and 5 um of backlash: the teeth
    separate about 60 % of the time and hit the back flank (measured 11 % / 20 %); the phases are
    written into the TOML (their tooth-count values, sp 0 and rp 180 deg)."""
    d = to_dict(preset("simple-planetary"))
    d["operating"]["torques"]["s"] = 20.0
    d["options"]["mesh_damping"] = mesh_damping
    for m in d["meshes"].values():
        m.update(te_amplitude=3e-6, te_harmonic=5, backlash=5e-6, phase_deg=0.0 if m["kind"] == "sp" else 180.0)
    return d


@pytest.mark.parametrize("mesh_damping", ["always", "contact"])
def test_recorded_forces_contacts_and_statistics_by_hand(mesh_damping):
    """Through contact loss and back-flank impacts: the recorded elastic force is k(t) g(delta)
    (seed Eqs. 1, 3-4) with k(t) and g written here from the TOML, the contact state is the sign
    of g, the damping force is c delta' (c = 2 xi sqrt(k_m m_e)), switched off while apart when
    mesh_damping = "contact"; and the statistics of load_sharing are those of the record: contact
    loss and back-flank fractions, undefined samples (no net load on a mesh type), LSC where
    defined. 1e-9 relative."""
    d = rattling_set(mesh_damping)
    resp = simulate(from_dict(d), options=SolverOptions(record_periods=10))
    ds = resp.dataset
    zs, zr = d["gears"]["s"]["teeth"], d["gears"]["r"]["teeth"]
    w_s = d["operating"]["speed_rpm"] * 2 * math.pi / 60
    w_mesh = zs * w_s * zr / (zs + zr)  # z_s (w_s - w_c), w_c = w_s z_s / (z_s + z_r)
    t = ds.time.values  # whole excitation periods after t = 0
    stats = resp.load_sharing().statistics()
    for kind in ("sp", "rp"):
        names = [n for n, m in d["meshes"].items() if m["kind"] == kind]
        delta = ds.mesh_deflection.sel(mesh=names).values
        rate = ds.mesh_deflection_rate.sel(mesh=names).values
        m = [d["meshes"][n] for n in names]
        b = np.array([x["backlash"] for x in m])
        k = np.array([x["stiffness"] * (1 + x["fluctuation"] * np.cos(w_mesh * t + math.radians(x["phase_deg"])))
                      for x in m]).T
        gap = np.where(delta > b, delta - b, np.where(delta < -b, delta + b, 0.0))
        force = k * gap
        np.testing.assert_allclose(ds.mesh_force.sel(mesh=names).values, force, rtol=1e-9,
                                   atol=1e-9 * np.abs(force).max())
        contact = np.sign(gap)
        np.testing.assert_array_equal(ds.contact.sel(mesh=names).values, contact)
        c = 2 * m[0]["damping_ratio"] * math.sqrt(m[0]["stiffness"] * equivalent_inertia(d, m[0]))
        damping = c * rate * (contact != 0 if mesh_damping == "contact" else 1.0)
        np.testing.assert_allclose(ds.mesh_damping_force.sel(mesh=names).values, damping, rtol=1e-9,
                                   atol=1e-9 * np.abs(damping).max())
        # LSC on the flank that carries the type's net load (issue 20 item 9): a mesh on the other
        # flank or apart counts zero; no net load (a zero sum) is undefined
        carried = np.maximum(np.sign(force.sum(axis=1))[:, None] * force, 0.0)
        total = carried.sum(axis=1)
        ok = total > 0
        lsc_t = len(names) * carried[ok].max(axis=1) / total[ok]
        assert np.all((lsc_t >= 1 - 1e-12) & (lsc_t <= len(names) + 1e-12))
        s = stats[kind]
        assert s["contact_loss_fraction"] == pytest.approx(np.mean(contact == 0), abs=1e-15)
        assert s["back_contact_fraction"] == pytest.approx(np.mean(contact < 0), abs=1e-15)
        assert s["undefined_fraction"] == pytest.approx(np.mean(~ok), abs=1e-15)
        assert s["max"] == pytest.approx(lsc_t.max(), rel=1e-9) and s["mean"] == pytest.approx(lsc_t.mean(), rel=1e-9)
        # the case reaches every branch: apart, back flank, no net load on a type
        assert s["contact_loss_fraction"] > 0.1 and s["back_contact_fraction"] > 0.01 and s["undefined_fraction"] > 0.05


@pytest.mark.parametrize("mesh_damping", ["always", "contact"])
def test_compiled_rhs_equals_the_equations_of_motion(mesh_damping):
    """kernel.rhs at random states (meshes in contact, apart and on the back flank) and table slots
    against M q'' = f - (K_support + K_spin) q - (C_support + G) q' - sum_j F_j r_j,
    F_j = k_j g(delta_j) + c_j delta_j' (c_j gated off while apart with mesh_damping = "contact"),
    evaluated here in numpy from the model's matrices and the excitation: 1e-12 of the largest
    term."""
    d = rattling_set(mesh_damping)
    model = assemble(from_dict(d))
    pl = plan(model, SolverOptions(settle_periods=0, record_periods=1))
    k_tab, e_tab, ed_tab = tables(model, pl, True)
    ka = kernel_arrays(model)
    mf = model.meshes
    n = model.n
    s = model.support_rows
    stiff = model.K_support + model.K_spin
    damp = (s.T * model.support_damping) @ s + model.G
    q_eq = static_equilibrium(model).q
    rng = np.random.default_rng(7)
    regimes = set()
    for trial in range(40):
        slot = int(rng.integers(k_tab.shape[0]))
        q = q_eq + 3e-6 * rng.normal(size=n) * np.where(np.arange(n) % 3 == 2, 1 / 0.03, 1.0)
        v = 1e-3 * rng.normal(size=n) * np.where(np.arange(n) % 3 == 2, 1 / 0.03, 1.0)
        y = np.concatenate([q, v])
        out = np.empty(2 * n)
        rhs(y, slot, out, *ka.args(), k_tab, e_tab, ed_tab)
        delta = mf.rows @ q + e_tab[slot]
        rate = mf.rows @ v + ed_tab[slot]
        b = mf.backlash
        g = np.where(delta > b, delta - b, np.where(delta < -b, delta + b, 0.0))
        regimes.update(np.sign(g).astype(int).tolist())
        c = mf.damping * (g != 0 if mesh_damping == "contact" else 1.0)
        f_mesh = k_tab[slot] * g + c * rate
        terms = [model.force, -stiff @ q, -damp @ v, -mf.rows.T @ f_mesh]
        acc = sum(terms) / model.mass
        scale = max(np.abs(t / model.mass).max() for t in terms)
        np.testing.assert_array_equal(out[:n], v)
        np.testing.assert_allclose(out[n:], acc, rtol=0, atol=1e-12 * scale, err_msg=str(trial))
    assert regimes == {-1, 0, 1}


def test_centripetal_terms_with_the_centrifugal_load_are_the_exact_potential_expanded():
    """options.centrifugal_load, planets unequally spaced (p2 moved by two assembly steps, so the
    loads do not cancel on the carrier): the model's K_spin and centrifugal forces are the Hessian
    and minus the gradient at q = 0 of the exact potential of docs/model.md section 4,
    V = -W^2 / 2 sum m |p|^2 with p = c + R(theta_c)(P0 + d), d = q_p - c - theta_c z x P0 for a
    planet and p = its (x, y) for the other bodies, written here and differentiated numerically
    (central differences, step 1e-6: 1e-7 of the largest entry)."""
    d = to_dict(preset("simple-planetary"))
    d["bodies"]["p2"]["pin_angle_deg"] += 2 * STEP_DEG
    d["options"]["centrifugal_load"] = True
    model = assemble(from_dict(d))
    w = model.carrier_speed
    ic = model.index("c", "x")

    def potential(q: np.ndarray) -> float:
        c, th = q[ic : ic + 2], q[ic + 2]
        rot_c = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        total = 0.0
        for i, name in enumerate(model.bodies):
            b, x = d["bodies"][name], q[3 * i : 3 * i + 2]
            if b["kind"] == "planet":
                psi = math.radians(b["pin_angle_deg"])
                p0 = b["pin_radius"] * np.array([math.cos(psi), math.sin(psi)])
                p = c + rot_c @ (p0 + x - c - th * np.array([-p0[1], p0[0]]))
            else:
                p = x
            total -= 0.5 * b["mass"] * w**2 * (p @ p)
        return total

    n, h = model.n, 1e-6
    e = np.eye(n) * h
    hess = np.array([[(potential(e[i] + e[j]) - potential(e[i] - e[j]) - potential(e[j] - e[i])
                       + potential(-e[i] - e[j])) / (4 * h * h) for j in range(n)] for i in range(n)])
    grad = np.array([(potential(e[i]) - potential(-e[i])) / (2 * h) for i in range(n)])
    scale = np.abs(model.K_spin).max()
    coupling = model.K_spin[ic : ic + 2, ic + 2]
    assert np.abs(coupling).max() > 1e-4 * scale  # the carrier coupling of unequal spacing is there
    np.testing.assert_allclose(model.K_spin, hess, rtol=0, atol=1e-7 * scale)
    trans = np.arange(n) % 3 != 2
    np.testing.assert_allclose(model.force[trans], -grad[trans], rtol=0, atol=1e-7 * np.abs(grad).max())


# -- decay rates: Rayleigh damping --------------------------------------------------------------------
def rayleigh_set(beta: float) -> dict:
    """simple-planetary, linear (no fluctuation, no backlash, no rotating-frame terms), with every
    damping ratio set so that C = beta K: xi = beta sqrt(k / m) / 2 per element (TOML values)."""
    d = to_dict(preset("simple-planetary"))
    d["options"]["gyroscopic"] = False
    b = d["bodies"]
    for m in d["meshes"].values():
        m_e = equivalent_inertia(d, m)
        m.update(fluctuation=0.0, backlash=0.0, damping_ratio=beta * math.sqrt(m["stiffness"] / m_e) / 2)
    for s in d["supports"].values():
        body = b[s["body"]]
        inertia = body["inertia"] if s["kind"] == "torsional" else body["mass"]
        s["damping_ratio"] = beta * math.sqrt(s["stiffness"] * s["floating"] / inertia) / 2
    return d


BETA = 2.0e-6  # s: largest element damping ratio 0.37, modal xi from 0.0013 to 0.61


def undamped(model) -> tuple[np.ndarray, np.ndarray]:
    """Elastic natural frequencies [rad/s] and mass-normalised shapes of K phi = w^2 M phi."""
    s = 1.0 / np.sqrt(model.mass)
    w2, u = np.linalg.eigh(model.K * np.outer(s, s))
    keep = w2 > 1e-9 * w2.max()
    return np.sqrt(w2[keep]), u[:, keep] * s[:, None]


def test_modal_decay_rates_equal_xi_omega_under_rayleigh_damping():
    """Every eigenvalue of the assembled damped model (M, C, K) is -sigma_i +- i w_i sqrt(1 - xi_i^2)
    with sigma_i = beta w_i^2 / 2, w_i from the undamped model: to 1e-8 relative."""
    model = assemble(from_dict(rayleigh_set(BETA)))
    assert not model.G.any()
    w, _ = undamped(model)
    xi = BETA * w / 2
    assert xi.max() < 1.0 and xi.min() > 1e-3
    n = model.n
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -model.K / model.mass[:, None]
    a[n:, n:] = -model.C / model.mass[:, None]
    lam = np.linalg.eigvals(a)
    lam = lam[np.abs(lam) > 1e-6 * np.abs(lam).max()]
    lam = lam[lam.imag >= 0]
    lam = lam[np.argsort(np.abs(lam))]
    assert lam.size == w.size
    np.testing.assert_allclose(-lam.real, xi * w, rtol=1e-8)
    np.testing.assert_allclose(lam.imag, w * np.sqrt(1 - xi**2), rtol=1e-8)
    assert 1.0 / slowest_decay_time(model) == pytest.approx(xi[0] * w[0], rel=1e-8)


@pytest.mark.parametrize("mode", [0, 5, 12])
def test_kernel_decays_a_released_mode_at_xi_omega(mode):
    """Released from the static state plus a small shape of mode i, the compiled kernel keeps the
    motion in that mode (the modes decouple) and it decays at sigma_i = beta w_i^2 / 2: sigma
    and w_d measured from the recorded modal coordinate (least-squares fit of its 2 x 2 sampled
    transition matrix) to 1e-6 relative (RK4 at w_max h <= 0.5: phase and amplitude errors of
    order (w_i h)^4 / 120)."""
    gs = from_dict(rayleigh_set(BETA))
    model = assemble(gs)
    w, phi = undamped(model)
    wi, sigma = w[mode], BETA * w[mode] ** 2 / 2
    pl = plan(model, SolverOptions(settle_periods=0, record_periods=1, omega_h=0.05))
    q0 = static_equilibrium(model).q
    amp = 1e-6 / np.abs(phi[:, mode]).max()  # 1 um
    y0 = np.concatenate([q0 + amp * phi[:, mode], np.zeros(model.n)])
    n_steps = pl.save_every * math.ceil(3.0 / sigma / pl.h / pl.save_every)  # three decay times
    n_steps = min(n_steps, pl.save_every * math.ceil(400 * 2 * math.pi / wi / pl.h / pl.save_every))
    _, saves = run(model, pl, y0, n_steps, 0, tables(model, pl, False), save=True)
    dt = pl.save_every * pl.h
    q = saves[:, : model.n] - q0
    eta = q @ (model.mass * phi[:, mode])
    eta_d = saves[:, model.n :] @ (model.mass * phi[:, mode])
    # the other elastic modes stay unexcited (a damping matrix not proportional to K couples them)
    others = q @ (model.mass[:, None] * np.delete(phi, mode, axis=1))
    assert np.abs(others).max() < 1e-6 * amp
    x = np.vstack([eta, eta_d / wi])
    trans = np.linalg.lstsq(x[:, :-1].T, x[:, 1:].T, rcond=None)[0].T
    mu = np.linalg.eigvals(trans)  # exp((-sigma +- i w_d) dt); w_d dt may pass pi (sampled slower than w_d)
    assert -np.log(np.abs(mu)) / dt == pytest.approx([sigma, sigma], rel=1e-6)
    w_d = wi * math.sqrt(1 - (BETA * wi / 2) ** 2)
    turn = np.minimum(*(np.abs(np.angle(mu * np.exp(1j * sgn * w_d * dt))) for sgn in (1, -1)))
    assert turn.max() < 1e-6 * w_d * dt  # arg mu = +- w_d dt (mod 2 pi)


# -- the Lyapunov exponent ---------------------------------------------------------------------------
def forced_linear_set() -> dict:
    """simple-planetary with mean stiffness (no fluctuation) and a small harmonic transmission
    error of its own phase on every mesh: contacts never open (0.5 um against 4.7 um of static
    compression), so the system is linear time-invariant under periodic forcing."""
    d = to_dict(preset("simple-planetary"))
    for j, m in enumerate(d["meshes"].values()):
        m.update(fluctuation=0.0, te_amplitude=0.5e-6, te_phase_deg=37.0 * j)
    return d


def test_lyapunov_exponent_of_a_stable_orbit_is_the_slowest_decay_rate():
    """Benettin over the default 300 excitation periods against -1 / slowest_decay_time: within
    1 % (measured 0.57 %: the bias log(c) / (n T); 1.2 % at 100 periods, 0.19 % at 1000)."""
    gs = from_dict(forced_linear_set())
    resp = simulate(gs, options=SolverOptions(record_periods=4))
    assert resp.load_sharing().statistics()["sp"]["contact_loss_fraction"] == 0.0
    rate = 1.0 / slowest_decay_time(resp.model)
    mc = motion(resp)
    assert mc.cls == "period-1"
    assert mc.lyapunov_per_s == pytest.approx(-rate, rel=0.01)


def test_lyapunov_exponent_of_an_equilibrium_is_the_slowest_decay_rate():
    """No excitation at all (no fluctuation, no errors): the response is the static equilibrium,
    a fixed point of the stroboscopic map, whose exponent is the slowest decay rate (1 %). Its
    ranges are round-off (1e-19 m): before analysis.motion.state_scale floored a record at rest at
    1e-3 of its displacements, Benettin's separation was round-off noise and the exponent +248 1/s
    (an equilibrium called chaotic)."""
    gs = preset("simple-planetary").with_overrides({"meshes.*.fluctuation": 0.0})
    resp = simulate(gs, options=SolverOptions(record_periods=4))
    rate = 1.0 / slowest_decay_time(resp.model)
    mc = motion(resp)
    assert mc.cls == "period-1"
    assert mc.lyapunov_per_s == pytest.approx(-rate, rel=0.01)


# -- randomised simulations: torque balance and load sharing --------------------------------------------
SIMPLE = to_dict(preset("simple-planetary"))
Z_S, Z_R = SIMPLE["gears"]["s"]["teeth"], SIMPLE["gears"]["r"]["teeth"]
STEP_DEG = 360.0 / (Z_S + Z_R)  # planets assemble on this grid (docs/model.md section 5)


@st.composite
def excited_sets(draw) -> tuple[dict, bool]:
    """(TOML dict, symmetric): simple-planetary with 3 or 4 planets, each planet after the first
    moved by -2..2 assembly steps (unequal spacing), fluctuation 0 or 0.2, random position errors
    (at most one turning, to keep the excitation period short) and transmission errors.

    A fixed pin error of a planet is drawn with a tangential part (30 to 150 deg from its radial
    direction): a purely radial one is taken up by the planet turning (both of its meshes change
    by -+ sin(alpha) eps, which a rotation of the planet cancels), so it leaves LSC = 1, and
    such a set counts as symmetric for load sharing.
    symmetric: equal spacing, no errors, the same transmission error on every planet of a kind,
    and the meshes of a kind in phase (z_s / N and z_r / N whole) unless the fluctuation is off.
    """
    n = draw(st.sampled_from([3, 4]))
    d = to_dict(preset("simple-planetary", planets=n))
    d["operating"]["speed_rpm"] = draw(st.floats(1000.0, 4000.0))
    v = draw(st.sampled_from([0.0, 0.2]))
    steps = [0] + [draw(st.integers(-2, 2)) for _ in range(n - 1)]
    for k, s in enumerate(steps, start=1):
        d["bodies"][f"p{k}"]["pin_angle_deg"] += s * STEP_DEG
    te = {}
    for k in range(1, n + 1):
        for kind in ("sp", "rp"):
            m = d["meshes"][f"{kind}{k}"]
            m["fluctuation"] = v
            a = draw(st.sampled_from([0.0, 0.0, 1e-6, 4e-6]))
            if a:
                m.update(te_amplitude=a, te_harmonic=draw(st.integers(1, 2)),
                         te_phase_deg=draw(st.floats(-180.0, 180.0)))
            te.setdefault(kind, set()).add((m["te_amplitude"], m["te_harmonic"], m["te_phase_deg"]))
    bodies = draw(st.lists(st.sampled_from(["s", "r"] + [f"p{k}" for k in range(1, n + 1)]), unique=True, max_size=2))
    errors = {}
    for i, b in enumerate(bodies):
        rotating = i == 0 and draw(st.booleans())
        angle = draw(st.floats(-180.0, 180.0))
        if b.startswith("p") and not rotating:
            angle = d["bodies"][b]["pin_angle_deg"] + draw(st.floats(30.0, 150.0)) * draw(st.sampled_from([1, -1]))
        errors[b] = {"amplitude": draw(st.floats(1e-6, 15e-6)), "angle_deg": angle, "rotating": rotating}
    d["errors"] = errors
    in_phase = Z_S % n == 0 and Z_R % n == 0
    symmetric = not any(steps) and not errors and all(len(s) == 1 for s in te.values()) and (v == 0.0 or in_phase)
    return d, symmetric


N_EXCITED = int(12 * float(os.environ.get("EPICYCLE_PROPERTY_SCALE", "1")))  # as in test_properties.py


@settings(max_examples=N_EXCITED, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(excited_sets())
def test_mean_mesh_forces_balance_the_torques_and_lsc_is_one_only_for_symmetric_sets(case):
    """Over the recorded whole excitation periods (after the default settle of ten slowest decay
    times): sum_n mean(F_sp,n) r_b,s = T_s and mean(F_sp,n) = mean(F_rp,n) to 1e-5 of the planet
    load (F = elastic + damping force; r_b,s and T_s from the TOML; measured 5e-7 over 300 draws,
    the rest of the transient); LSC >= 1 for every sample, |LSC max - 1| < 1e-9 for a symmetric
    set and > 1e-5 for every mesh type of any other (measured: 1e-14, and at least 3e-3)."""
    d, symmetric = case
    gs = from_dict(d)
    resp = simulate(gs, options=SolverOptions(record_periods=2))
    ds = resp.dataset
    force = (ds.mesh_force + ds.mesh_damping_force).mean("time")
    n = sum(1 for b in d["bodies"].values() if b["kind"] == "planet")
    r_s, t_s = d["gears"]["s"]["base_radius"], d["operating"]["torques"]["s"]
    planet_load = t_s / (n * r_s)
    sun = sum(float(force.sel(mesh=f"sp{k}")) for k in range(1, n + 1))
    assert sun * r_s == pytest.approx(t_s, rel=1e-5)
    for k in range(1, n + 1):
        assert float(force.sel(mesh=f"sp{k}")) == pytest.approx(float(force.sel(mesh=f"rp{k}")), abs=1e-5 * planet_load)
    ls = resp.load_sharing()
    assert np.nanmin(ls.history.values) >= 1.0 - 1e-12
    for kind, s in ls.statistics().items():
        if symmetric:
            assert abs(s["max"] - 1.0) < 1e-9, (kind, s["max"])
        else:
            assert s["max"] > 1.0 + 1e-5, (kind, s["max"])
