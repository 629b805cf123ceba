"""The potential energy method (stiffness/energy.py): beam integrals against closed forms, the tooth
profile, invariances, and the mesh stiffness against ISO 6336-1 and another implementation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from epicycle.errors import EpicycleError
from epicycle.gears.involute import GearGeometry, mesh_geometry
from epicycle.stiffness.energy import (
    STEEL,
    Material,
    beam_compliance,
    energy_wave,
    tooth_compliance,
    tooth_profile,
)
from epicycle.stiffness.iso6336 import iso6336_wave, theoretical_single_stiffness

pytestmark = pytest.mark.physics  # fast: part of the subset tools/mutants.py runs

DEG20 = math.radians(20.0)


def test_uniform_cantilever_matches_euler_bernoulli_and_timoshenko():
    """h = h0 on [0, l]: 1/k_b = [cos^2 w^3/3 - cos sin x w^2 + sin^2 x^2 w] / (E I), I = (2 h0)^3 L / 12
    (a tip load F cos(a) at lever w and F sin(a) at offset x; for a = 0 the textbook w^3 / (3 E I));
    1/k_s = 1.2 cos^2 w / (G A), 1/k_a = sin^2 w / (E A), A = 2 h0 L; trapezoid error O(dw^2)."""
    w = np.linspace(0.0, 0.01, 4001)
    h = np.full_like(w, 1.5e-3)
    wc, xc, a1, face = (
        np.array([0.004, 0.0073113, 0.01]),  # 0.0073113: between two nodes (spacing 2.5 um)
        np.array([1.5e-3, 1e-3, 0.0]),
        np.array([0.3, -0.1, 0.0]),
        0.02,
    )
    bend, shear, axial = beam_compliance(w, h, wc, xc, a1, face)
    e, g = STEEL.young, STEEL.shear
    inertia, area = (2 * 1.5e-3) ** 3 * face / 12, 2 * 1.5e-3 * face
    c, s = np.cos(a1), np.sin(a1)
    exact = (c**2 * wc**3 / 3 - c * s * xc * wc**2 + s**2 * xc**2 * wc) / (e * inertia)
    assert bend == pytest.approx(exact, rel=1e-6, abs=0)
    assert bend[2] == pytest.approx(0.01**3 / (3 * e * inertia), rel=1e-6, abs=0)
    assert shear == pytest.approx(1.2 * c**2 * wc / (g * area), rel=1e-12, abs=0)
    assert axial == pytest.approx(s**2 * wc / (e * area), rel=1e-12, abs=0)


@pytest.mark.parametrize(("z", "r_contact_over_rb"), [(30, [1.02, 1.05, 1.09]), (19, [1.03, 1.08, 1.12])])
def test_involute_tooth_from_the_base_circle_matches_tians_integrals(z, r_contact_over_rb):
    """Tian (2004, MSc thesis, U. Alberta; also Chaari et al. 2009, Liang et al. 2014): for
    an involute tooth clamped at its base circle, with alpha_2 = pi / (2 z) + inv(alpha_0) and the load
    angle alpha_1 at the contact, 1/k_b = int_{-a1}^{a2} 3 {1 + cos a1 [(a2 - a) sin a - cos a]}^2 (a2 - a)
    cos a / (2 E L [sin a + (a2 - a) cos a]^3) da, 1/k_s = int 1.2 (1 + nu) (a2 - a) cos a cos^2 a1 / (E L
    [..]) da, 1/k_a = int (a2 - a) cos a sin^2 a1 / (2 E L [..]) da. The beam integrator on the same tooth's
    sections (w from the base-circle chord, h the half thickness) gives the same to 1e-6."""
    gear = GearGeometry(z, 3e-3)
    rb = gear.base_radius
    t = np.linspace(0.0, math.sqrt((gear.tip_radius / rb) ** 2 - 1.0), 6001)  # roll angle
    r = rb * np.sqrt(1.0 + t * t)
    psi = gear.half_tooth_angle(r)
    a2 = float(gear.half_tooth_angle(rb))
    assert a2 == pytest.approx(math.pi / (2 * z) + math.tan(DEG20) - DEG20, rel=1e-12)
    w, h = r * np.cos(psi) - rb * math.cos(a2), r * np.sin(psi)
    rc = rb * np.asarray(r_contact_over_rb)
    psi_c = gear.half_tooth_angle(rc)
    a1 = np.arccos(rb / rc) - psi_c
    bend, shear, axial = beam_compliance(w, h, rc * np.cos(psi_c) - rb * math.cos(a2), rc * np.sin(psi_c), a1, 0.01)
    e, nu, face = STEEL.young, STEEL.poisson, 0.01

    def hx(a: float) -> float:
        return math.sin(a) + (a2 - a) * math.cos(a)

    for i, al in enumerate(a1):
        kb = quad(
            lambda a, al=al: (
                3
                * (1 + math.cos(al) * ((a2 - a) * math.sin(a) - math.cos(a))) ** 2
                * (a2 - a)
                * math.cos(a)
                / (2 * e * face * hx(a) ** 3)
            ),
            -al,
            a2,
            epsabs=0,
            epsrel=1e-12,
        )[0]
        ks = quad(
            lambda a, al=al: 1.2 * (1 + nu) * (a2 - a) * math.cos(a) * math.cos(al) ** 2 / (e * face * hx(a)),
            -al,
            a2,
            epsabs=0,
            epsrel=1e-12,
        )[0]
        ka = quad(
            lambda a, al=al: (a2 - a) * math.cos(a) * math.sin(al) ** 2 / (2 * e * face * hx(a)),
            -al,
            a2,
            epsabs=0,
            epsrel=1e-12,
        )[0]
        assert bend[i] == pytest.approx(kb, rel=1e-6, abs=0)
        assert shear[i] == pytest.approx(ks, rel=1e-6, abs=0)
        assert axial[i] == pytest.approx(ka, rel=1e-6, abs=0)


@pytest.mark.parametrize(("z", "x"), [(18, 0.0), (36, 0.0), (62, 0.0), (25, 0.4), (40, -0.2), (100, -0.9)])
def test_rack_generated_tooth_profile(z, x):
    """The fillet meets the root circle at theta_f = xi_c / r, xi_c = pi m/4 + (h_fP m - rho) tan(alpha) +
    rho / cos(alpha) (= 3.013 m / (m z) for ISO 53), the root chord is 2 r_f sin(theta_f) wide, the fillet
    lies between the root and form circles and joins the involute, which ends at the tip."""
    gear = GearGeometry(z, 2e-3, profile_shift=x)
    prof = tooth_profile(gear)
    m, rho = 2e-3, 0.38 * 2e-3
    xi_c = math.pi * m / 4 + (1.25 * m - rho) * math.tan(DEG20) + rho / math.cos(DEG20)
    assert prof.root_half_angle == pytest.approx(xi_c / gear.reference_radius, rel=1e-12)
    assert prof.h[0] == pytest.approx(gear.root_radius * math.sin(prof.root_half_angle), rel=1e-12)
    rad = np.hypot(prof.h, prof.w + prof.root_chord_height)
    fil = rad[: prof.form_index + 1]
    assert fil.min() >= gear.root_radius * (1 - 1e-12) and fil.max() <= gear.form_radius * (1 + 1e-12)
    assert rad[prof.form_index] == pytest.approx(gear.form_radius, rel=1e-9)  # the first node of the involute
    assert rad[-1] == pytest.approx(gear.tip_radius, rel=1e-12)
    assert prof.h[-1] == pytest.approx(gear.tip_radius * math.sin(gear.half_tooth_angle(gear.tip_radius)), rel=1e-12)


def test_internal_tooth_profile_runs_from_the_root_through_the_form_circle_to_the_tip():
    """The 84-tooth ring (m = 4 mm, addendum 0.9 m): distance from the centre of the profile nodes,
    hypot(h, y0 - w) for a tooth pointing inwards: the fillet starts on the root circle (1e-5) and stays
    between the form and root circles; the node form_index, the first of the involute, is on the form
    circle (1e-9) and the last on the tip circle (1e-12)."""
    gear = GearGeometry(84, 4e-3, internal=True, addendum=0.9)
    prof = tooth_profile(gear)
    rad = np.hypot(prof.h, prof.root_chord_height - prof.w)
    fil = rad[: prof.form_index + 1]
    assert rad[0] == pytest.approx(gear.root_radius, rel=1e-5)
    assert fil.min() >= gear.form_radius * (1 - 1e-9) and fil.max() <= gear.root_radius * (1 + 1e-9)
    assert rad[prof.form_index] == pytest.approx(gear.form_radius, rel=1e-9)
    assert rad[-1] == pytest.approx(gear.tip_radius, rel=1e-12)
    assert np.all(np.diff(rad[prof.form_index:]) < 0)  # the involute runs inwards to the tip


def test_default_body_radius_is_the_documented_one():
    """tooth_compliance without body_radius holds the body at r_f / 2 for an external gear and at the rim
    r_f + 3 m for an internal one (its docstring): the same compliances as with those radii given."""
    for gear in (GearGeometry(21, 4e-3), GearGeometry(84, 4e-3, internal=True, addendum=0.9)):
        prof = tooth_profile(gear)
        r = np.linspace(gear.form_radius, gear.tip_radius, 7)[1:-1]
        held = gear.root_radius + 3 * 4e-3 if gear.internal else gear.root_radius / 2
        a, b = tooth_compliance(prof, r, 0.02), tooth_compliance(prof, r, 0.02, body_radius=held)
        np.testing.assert_array_equal(a.foundation, b.foundation)
        np.testing.assert_array_equal(a.total, b.total)


def test_rack_rounding_centre_above_the_reference_circle_is_refused():
    """The rack's tip-rounding centre lies h_fP m - rho_fP m = 0.87 m below the datum (ISO 53): a shift x >=
    0.87 puts it outside the reference circle and is refused; x = 0.86 and x = -0.9 (z = 100: no undercut)
    are generated."""
    from epicycle.stiffness.energy import StiffnessError

    with pytest.raises(StiffnessError, match=r"needs x < 0\.870"):
        tooth_profile(GearGeometry(100, 2e-3, profile_shift=0.9))
    for x in (0.86, -0.9):
        assert tooth_profile(GearGeometry(100, 2e-3, profile_shift=x)).h[-1] > 0.0


def test_profile_and_beam_integrals_are_converged():
    """Halving the node spacing changes no compliance by more than 3e-6 (external and internal teeth; measured
    1.4e-6; abs=0: compliances are ~1e-10 m/N, below pytest's default absolute tolerance of 1e-12)."""
    for gear, mate in (
        (GearGeometry(21, 4e-3), GearGeometry(36, 4e-3)),
        (GearGeometry(84, 4e-3, internal=True, addendum=0.9), GearGeometry(18, 4e-3)),
    ):
        mesh = mesh_geometry(mate, gear) if gear.internal else mesh_geometry(gear, mate)
        which = "b" if gear.internal else "a"
        r = mesh.contact_radius(np.linspace(mesh.cycle.start, mesh.cycle.end, 9), which)
        fine = tooth_compliance(tooth_profile(gear, 1200, 4800), r, 0.02)
        base = tooth_compliance(tooth_profile(gear), r, 0.02)
        for part in ("bending", "shear", "axial", "foundation"):
            assert getattr(base, part) == pytest.approx(getattr(fine, part), rel=3e-6, abs=0)


def test_stiffness_scales_with_modulus_and_face_width_and_not_with_module():
    """Every compliance term is (dimensionless geometry) / (E L) at fixed nu, so K is proportional to E and
    L, and geometrically similar gears (module scaled, bore r_f / 2) have the same stiffness."""

    def mean(m, face, mat):
        mesh = mesh_geometry(GearGeometry(21, m), GearGeometry(36, m))
        return energy_wave(mesh, face, mat, mat).mean

    base = mean(4e-3, 0.02, STEEL)
    assert mean(4e-3, 0.02, Material(2 * STEEL.young)) == pytest.approx(2 * base, rel=1e-12)
    assert mean(4e-3, 0.05, STEEL) == pytest.approx(2.5 * base, rel=1e-12)
    assert mean(1.5e-3, 0.02, STEEL) == pytest.approx(base, rel=1e-9)


def test_equal_gears_give_a_pair_stiffness_symmetric_about_the_pitch_point():
    """With z_a = z_b the contact at s on the driver and at -s on the driven is the same tooth position, so
    k_pair(s) = k_pair(-s)."""
    mesh = mesh_geometry(GearGeometry(62, 2e-3), GearGeometry(62, 2e-3))
    wave = energy_wave(mesh, 0.02)
    np.testing.assert_allclose(-wave.s[::-1], wave.s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(wave.k_pair[::-1], wave.k_pair, rtol=1e-10)


@pytest.mark.parametrize("internal", [False, True])
def test_swapping_the_driver_reads_the_wave_backwards(internal):
    """The driver fixes the direction of contact travel: with b driving, position s is a-driving's -s."""
    a = GearGeometry(18, 4e-3)
    b = GearGeometry(84, 4e-3, internal=True, addendum=0.9) if internal else GearGeometry(48, 4e-3)
    wa = energy_wave(mesh_geometry(a, b, driver="a"), 0.048)
    wb = energy_wave(mesh_geometry(a, b, driver="b"), 0.048)
    s = np.linspace(-2.0, 2.0, 1001)
    np.testing.assert_allclose(wb(s), wa(-s), rtol=1e-9)
    assert wb.mean == pytest.approx(wa.mean, rel=1e-9)


@pytest.mark.parametrize(
    ("za", "zb", "internal", "addendum_b"),
    [
        (62, 62, False, 1.0),
        (21, 36, False, 1.0),
        (18, 48, False, 1.0),
        (18, 84, True, 0.9),
    ],
)
def test_mesh_wave_period_pairs_and_mean(za, zb, internal, addendum_b):
    """K(s) repeats every mesh cycle, equals k_pair(s) where one pair is in contact and k_pair(s) + k_pair(s
    + 1) (the neighbour in parallel) over the eps - 1 of the cycle with two; its sampled mean and first
    harmonic match the pair integrals (stiffness/wave.py)."""
    mesh = mesh_geometry(
        GearGeometry(za, 4e-3),
        GearGeometry(zb, 4e-3, internal=internal, addendum=addendum_b),
    )
    wave = energy_wave(mesh, 0.048)
    n = 200_000
    s = (np.arange(n) + 0.5) / n
    k = wave(s)
    assert float(wave(0.3)) == float(wave(np.array([0.3]))[0])  # a scalar position gives the scalar value
    np.testing.assert_allclose(wave(s + 1.0), k, rtol=1e-12)
    np.testing.assert_allclose(wave(s - 3.0), k, rtol=1e-12)
    pairs = mesh.cycle.pairs(s)
    assert np.mean(pairs == 2) == pytest.approx(mesh.contact_ratio - 1.0, abs=1e-5)

    def kp(u: np.ndarray) -> np.ndarray:
        return np.interp(u, wave.s, wave.k_pair, left=0.0, right=0.0)

    pos, inside = mesh.cycle.contacts(s)
    np.testing.assert_allclose(np.where(inside, kp(pos), 0.0).sum(axis=-1), k, rtol=1e-12)
    assert k[pairs == 2].min() > k[pairs == 1].max()
    h = wave.harmonic()
    assert k.mean() == pytest.approx(h.mean, rel=1e-5)
    assert 2 * abs(np.mean(k * np.exp(-2j * np.pi * s))) / k.mean() == pytest.approx(h.fluctuation, abs=1e-4)


@pytest.mark.parametrize(
    ("za", "zb", "m", "internal", "addendum_b"),
    [
        (62, 62, 2e-3, False, 1.0),
        (21, 36, 4e-3, False, 1.0),
        (30, 30, 3e-3, False, 1.0),
        (25, 70, 2e-3, False, 1.0),
        (18, 84, 4e-3, True, 0.9),
        (21, 96, 3e-3, True, 0.85),
    ],
)
def test_energy_method_against_iso_6336(za, zb, m, internal, addendum_b):
    """ISO 6336-1 method B as the published reference. (1) The single-pair stiffness at its maximum (in the
    single-contact zone) lies between ISO's c' b (measured, C_M = 0.8) and c'_th b (theoretical), the two
    ends of the standard's own range for solid steel gears. (2) The mean mesh stiffness is within 20 % of
    c_gamma_alpha b (the two methods are known to differ by 10-20 %; measured here: +2.8 to +12.9 %)."""
    mesh = mesh_geometry(GearGeometry(za, m), GearGeometry(zb, m, internal=internal, addendum=addendum_b))
    face = 0.02
    wave, iso = energy_wave(mesh, face), iso6336_wave(mesh, face)
    single = (wave.s > mesh.cycle.end - 1.0) & (wave.s < mesh.cycle.start + 1.0)
    peak = wave.k_pair[single].max()
    c_th = theoretical_single_stiffness(za, zb, internal=internal)
    assert iso.single * face < peak < c_th * face
    assert wave.mean == pytest.approx(iso.mean, rel=0.20)


def test_internal_teeth_are_stiffer_than_external_teeth_of_as_many_teeth():
    """A ring's tooth thickens towards its root (concave flanks), an external one thins: at the same contact
    position the internal tooth is the stiffer, and both tend to the rack's as z grows. Sainsot's foundation
    fit is refused for rack-like teeth (about 200 teeth and more)."""
    pinion = GearGeometry(18, 4e-3)
    s = np.linspace(-0.3, 0.3, 5)
    gaps = []
    for z in (84, 120, 200):
        k = []
        for internal in (True, False):
            gear = GearGeometry(z, 4e-3, internal=internal, addendum=0.9)
            mesh = mesh_geometry(pinion, gear)
            k.append(1.0 / tooth_compliance(tooth_profile(gear), mesh.contact_radius(s, "b"), 0.05).total)
        assert np.all(k[0] > k[1])
        gaps.append(np.max(k[0] / k[1]) - 1.0)
    assert gaps[0] > gaps[1] > gaps[2] > 0.0
    with pytest.raises(EpicycleError, match="Sainsot"):
        gear = GearGeometry(400, 4e-3)
        tooth_compliance(tooth_profile(gear), gear.reference_radius, 0.05)


def test_cross_check_with_ross():
    """petrobras/ross (ross/gear_element.py, class Mesh, docstring example; PR #1184) implements the same
    method (Ma et al. 2014 beam, Sainsot 2004 foundation, Yang & Sun Hertz) and prints a maximum mesh
    stiffness of 429 787 128 N/m for z = 62 / 62, m = 2 mm, 20 deg, b = 20 mm, bore 35 mm, its steel (E = 211
    GPa, G = 81.2 GPa). Here: 4.454e8 N/m, 3.6 % stiffer; ross takes the foundation lever as the radial
    height of the contact and a root angle with the addendum for the cutter's 1.25 m dedendum. Band: 5 %."""
    steel = Material(211e9, 211e9 / (2 * 81.2e9) - 1.0)
    gear = GearGeometry(62, 2e-3)
    wave = energy_wave(
        mesh_geometry(gear, gear),
        0.02,
        steel,
        steel,
        body_radius_a=0.0175,
        body_radius_b=0.0175,
    )
    peak = wave.peak
    assert peak == pytest.approx(429_787_128.0, rel=0.05)
