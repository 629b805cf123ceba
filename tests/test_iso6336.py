"""ISO 6336-1:2019 method B mesh stiffness (stiffness/iso6336.py) against hand computation, and its wave."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epicycle.errors import EpicycleError
from epicycle.gears.involute import GearGeometry, mesh_geometry
from epicycle.stiffness.iso6336 import (
    basic_rack_factor,
    blank_factor,
    iso6336_wave,
    mesh_stiffness,
    single_stiffness,
    theoretical_single_stiffness,
    virtual_teeth,
)

pytestmark = pytest.mark.physics  # fast: part of the subset tools/mutants.py runs

N_PER_MM_UM = 1e9  # N/(mm um) in N/m^2
# ISO 6336-1:2019, clause 9 (tooth stiffness parameters), method B: the constants C1 .. C9 of q' for the
# theoretical single stiffness c'_th = 1 / q' of a solid spur pair on the ISO 53 basic rack [mm um / N],
# typed here from the standard (not imported from the module under test)
C1, C2, C3, C4, C5, C6, C7, C8, C9 = 0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182


def test_theoretical_single_stiffness_of_the_62_62_pair_by_hand():
    """z = 62 / 62, x = 0: q' = C1 + C2/62 + C3/62 = 0.04723 + 0.0025082 + 0.0041598 = 0.0538981 mm um/N,
    c'_th = 1 / q' = 18.5535 N/(mm um): the issue's 18.55 holds."""
    q = 0.04723 + 0.15551 / 62 + 0.25791 / 62
    assert q == pytest.approx(0.0538981, abs=5e-8)
    c_th = theoretical_single_stiffness(62, 62)
    assert c_th / N_PER_MM_UM == pytest.approx(18.5535, abs=5e-5)
    assert c_th == pytest.approx(N_PER_MM_UM / q, rel=1e-12)


def test_single_and_mesh_stiffness_of_the_62_62_pair_by_hand():
    """m = 2 mm, b = 20 mm, standard racks, solid discs: c' = 18.5535 x 0.8 x 0.975 = 14.4718 N/(mm um).
    eps_alpha of the standard pair at a = 124 mm: (2 sqrt(64^2 - 58.2601^2) - 124 sin 20 deg) / (2 pi cos 20
    deg) = (2 x 26.49474 - 42.41044) / 5.90426 = 1.789780; c_gamma_alpha = c' (0.75 eps + 0.25) = 23.0439
    N/(mm um), i.e. 4.6088e8 N/m over 20 mm."""
    mesh = mesh_geometry(GearGeometry(62, 2e-3), GearGeometry(62, 2e-3))
    rb = 62 * math.cos(math.radians(20))
    eps = (2 * math.sqrt(64**2 - rb**2) - 124 * math.sin(math.radians(20))) / (2 * math.pi * math.cos(math.radians(20)))
    assert eps == pytest.approx(1.789780, abs=5e-7)
    assert mesh.contact_ratio == pytest.approx(eps, rel=1e-12)
    wave = iso6336_wave(mesh, 0.020)
    assert wave.single / N_PER_MM_UM == pytest.approx(14.4718, abs=5e-5)
    c_ga = mesh_stiffness(wave.single, mesh.contact_ratio)
    assert c_ga / N_PER_MM_UM == pytest.approx(14.4718 * (0.75 * 1.789780 + 0.25), abs=2e-4)
    assert c_ga / N_PER_MM_UM == pytest.approx(23.0439, abs=2e-4)
    assert wave.mean == pytest.approx(4.6088e8, rel=1e-4)


def test_internal_mesh_takes_the_ring_as_a_rack():
    """ISO 6336-1 method B: z_n2 = infinity for an internal gear, so c'_th = 1 / (C1 + C2 / z_n1) for x = 0:
    1 / (0.04723 + 0.15551 / 18) = 1 / 0.0558694 = 17.8989 N/(mm um) for the 18-tooth planet in the ring."""
    c_th = theoretical_single_stiffness(18, 84, internal=True)
    assert c_th / N_PER_MM_UM == pytest.approx(17.8989, abs=5e-5)
    mesh = mesh_geometry(GearGeometry(18, 4e-3), GearGeometry(84, 4e-3, internal=True, addendum=0.9))
    assert iso6336_wave(mesh, 0.048).single == pytest.approx(c_th * 0.8 * 0.975, rel=1e-12)
    # The internal gear is stiffer than any external wheel, and an external wheel tends to it as z grows.
    assert theoretical_single_stiffness(18, 84) < c_th
    assert theoretical_single_stiffness(18, 10**7) == pytest.approx(c_th, rel=1e-6)


def test_correction_factors():
    """C_B = [1 + 0.5 (1.2 - h_fP/m)] [1 - 0.02 (20 - alpha_P)]: 0.975 for ISO 53 (1.25, 20 deg),
    0.9 x 1.1 = 0.99 for (1.4, 25 deg). C_R = 1 + ln(b_s/b) / (5 exp(s_R / 5 m)): 1 for a solid
    disc; b_s/b = 0.5, s_R = 3 m: 1 + ln 0.5 / (5 e^0.6) = 0.923919; b_s/b below 0.2 counts as 0.2."""
    assert basic_rack_factor() == pytest.approx(0.975, rel=1e-12)
    assert basic_rack_factor(1.4, math.radians(25.0)) == pytest.approx(0.99, rel=1e-12)
    assert blank_factor(0.02) == 1.0
    assert blank_factor(0.02, 0.01, 6e-3, 2e-3) == pytest.approx(1 + math.log(0.5) / (5 * math.exp(0.6)), rel=1e-12)
    assert blank_factor(0.02, 0.01, 6e-3, 2e-3) == pytest.approx(0.923919, abs=5e-7)
    assert blank_factor(0.02, 0.001, 6e-3, 2e-3) == blank_factor(0.02, 0.004, 6e-3, 2e-3)


def test_light_load_and_helix_corrections():
    """c' scales with [(F_t K_A / b) / 100 N/mm]^0.25 below 100 N/mm and with cos(beta); z_n = z / (cos^2
    beta_b cos beta) (beta = 15 deg: sin beta_b = sin 15 cos 20 = 0.243210, z_n = 20 / (0.940850 x 0.965926) =
    22.0073)."""
    c_th = theoretical_single_stiffness(20, 40)
    full = single_stiffness(c_th)
    assert single_stiffness(c_th, line_load=2e5) == full
    assert single_stiffness(c_th, line_load=5e4) == pytest.approx(full * 0.5**0.25, rel=1e-12)
    beta = math.radians(15.0)
    assert virtual_teeth(20, beta) == pytest.approx(22.0073, abs=5e-4)
    assert single_stiffness(c_th, helix_angle=beta) == pytest.approx(full * math.cos(beta), rel=1e-12)
    assert theoretical_single_stiffness(20, 40, helix_angle=beta) > c_th  # more virtual teeth, stiffer


def test_validity_range_of_the_q_prime_formula_is_enforced():
    with pytest.raises(EpicycleError, match="x1 >= x2"):
        theoretical_single_stiffness(20, 40, 0.0, 0.2)
    with pytest.raises(EpicycleError, match="x1 >= x2"):
        theoretical_single_stiffness(20, 40, 1.5, 0.7)
    with pytest.raises(EpicycleError):
        mesh_stiffness(1e10, 0.95)
    mesh = mesh_geometry(GearGeometry(20, 2e-3), GearGeometry(40, 2e-3))
    for width in (0.0, -0.01, math.inf):
        with pytest.raises(EpicycleError, match="face_width"):
            iso6336_wave(mesh, width)


@pytest.mark.parametrize(
    ("za", "zb", "internal", "addendum"),
    [(62, 62, False, 1.0), (21, 36, False, 1.0), (18, 84, True, 0.9), (60, 90, False, 1.3)],
)
def test_wave_period_levels_double_pair_share_and_mean(za, zb, internal, addendum):
    """The wave repeats every mesh cycle; it is c' b with one pair, 1.75 c' b with two (2.5 c' b with three);
    the share of the cycle with floor(eps) + 1 pairs is eps - floor(eps) (eps - 1 of double contact); its
    mean is c_gamma_alpha b; its exact first harmonic matches the discrete Fourier transform of samples."""
    a = GearGeometry(za, 2e-3, addendum=1.0 if internal else addendum, dedendum=1.25 if internal else addendum + 0.25)
    b = GearGeometry(zb, 2e-3, internal=internal, addendum=addendum, dedendum=1.25 if internal else addendum + 0.25)
    mesh = mesh_geometry(a, b)
    wave = iso6336_wave(mesh, 0.03)
    eps, cb = mesh.contact_ratio, wave.single * 0.03
    n = 400_000
    s = (np.arange(n) + 0.5) / n
    k = wave(s)
    assert np.array_equal(k, wave(s + 1.0)) and np.array_equal(k, wave(s - 2.0))
    lo = math.floor(eps)
    levels = {lo: cb * (0.75 * lo + 0.25), lo + 1: cb * (0.75 * (lo + 1) + 0.25)}
    assert np.allclose(np.unique(k), sorted(levels.values()), rtol=1e-12)
    assert np.mean(np.isclose(k, levels[lo + 1], rtol=1e-12)) == pytest.approx(eps - lo, abs=1e-5)
    assert k.mean() == pytest.approx(mesh_stiffness(wave.single, eps) * 0.03, rel=1e-5)
    assert wave.peak == pytest.approx(levels[lo + 1], rel=1e-12)
    h = wave.harmonic()
    c1 = np.mean(k * np.exp(-2j * np.pi * s))
    assert h.mean == pytest.approx(k.mean(), rel=1e-5)
    assert h.fluctuation == pytest.approx(2 * abs(c1) / k.mean(), abs=1e-5)
    assert h.fluctuation == pytest.approx(
        1.5 * abs(math.sin(math.pi * eps)) / (math.pi * (0.75 * eps + 0.25)), rel=1e-12
    )
    # The harmonic reconstructs the wave's projection: mean (1 + v cos(2 pi s + phi)).
    fit = h.mean * (1 + h.fluctuation * np.cos(2 * np.pi * s + h.phase))
    assert np.mean((k - fit) * np.cos(2 * np.pi * s)) == pytest.approx(0.0, abs=1e-5 * cb)
    assert np.mean((k - fit) * np.sin(2 * np.pi * s)) == pytest.approx(0.0, abs=1e-5 * cb)


def _q_prime(zn1: float, zn2: float, x1: float, x2: float) -> float:
    """ISO 6336-1:2019 clause 9, method B: q' = C1 + C2 / z_n1 + C3 / z_n2 + C4 x1 + C5 x1 / z_n1 + C6 x2
    + C7 x2 / z_n2 + C8 x1^2 + C9 x2^2 [mm um / N] (1 the pinion, z_n2 = inf for an internal gear)."""
    return C1 + C2 / zn1 + C3 / zn2 + C4 * x1 + C5 * x1 / zn1 + C6 * x2 + C7 * x2 / zn2 + C8 * x1**2 + C9 * x2**2


def test_profile_shifted_pair_against_the_standards_q_prime():
    """z = 21 (pinion, x1 = 0.4) with z = 36 (x2 = 0.1), m = 2 mm, ISO 53 racks, given wheel first (gear_a):
    q' = 0.04723 + 0.0074052 + 0.0071642 - 0.00254 - 0.0022198 - 0.000193 - 0.0006719 + 0.0008464 +
    0.0000182 = 0.0570393 mm um/N, c'_th = 17.5318 N/(mm um) (16.1814 without the shifts: every shift term
    counts), c' = 0.8 x 0.975 c'_th = 13.6748 N/(mm um); c_gamma_alpha b = c' (0.75 eps + 0.25) b. The
    pinion is the gear with fewer teeth whichever is given first: swapping x1 and x2 is outside the
    standard's x1 >= x2 and raises."""
    q = _q_prime(21, 36, 0.4, 0.1)
    assert q == pytest.approx(0.0570393, abs=5e-8)
    assert theoretical_single_stiffness(21, 36, 0.4, 0.1) == pytest.approx(N_PER_MM_UM / q, rel=1e-12)
    assert N_PER_MM_UM / q / N_PER_MM_UM == pytest.approx(17.5318, abs=5e-5)
    assert 1.0 / _q_prime(21, 36, 0.0, 0.0) == pytest.approx(16.1814, abs=5e-5)
    mesh = mesh_geometry(GearGeometry(36, 2e-3, profile_shift=0.1), GearGeometry(21, 2e-3, profile_shift=0.4))
    wave = iso6336_wave(mesh, 0.02)
    assert wave.single / N_PER_MM_UM == pytest.approx(0.8 * 0.975 / q, rel=1e-12)
    assert wave.single / N_PER_MM_UM == pytest.approx(13.6748, abs=5e-5)
    assert wave.mean == pytest.approx(0.8 * 0.975 / q * N_PER_MM_UM * (0.75 * mesh.contact_ratio + 0.25) * 0.02,
                                      rel=1e-12)
    # each profile-shift term on its own, against the formula (signs and the 1 / z_n factors)
    for x1, x2 in [(0.5, 0.0), (0.0, -0.3), (0.8, 0.6), (0.3, -0.6)]:
        assert theoretical_single_stiffness(20, 40, x1, x2) == pytest.approx(N_PER_MM_UM / _q_prime(20, 40, x1, x2),
                                                                               rel=1e-12), (x1, x2)
    # internal: z_n2 = infinity, the C3 and C7 terms vanish, C9 x2^2 stays
    assert theoretical_single_stiffness(18, 84, 0.3, -0.2, internal=True) == pytest.approx(
        N_PER_MM_UM / (C1 + C2 / 18 + C4 * 0.3 + C5 * 0.3 / 18 + C6 * -0.2 + C8 * 0.09 + C9 * 0.04), rel=1e-12)
    with pytest.raises(EpicycleError, match="x1 >= x2"):
        theoretical_single_stiffness(21, 36, 0.1, 0.4)


@pytest.mark.parametrize(("alpha_deg", "c_b"), [(20.0, 0.9375), (25.0, 1.03125)])
def test_pair_with_different_basic_racks_takes_the_mean_basic_rack_factor(alpha_deg, c_b):
    """ISO 6336-1:2019 clause 9, method B: C_B = [1 + 0.5 (1.2 - h_fP / m_n)] [1 - 0.02 (20 deg - alpha_Pn)],
    the mean of pinion's and wheel's when their basic racks differ. Pinion z = 30 cut by a rack of
    h_fP = 1.4 m (C_B1 = 0.9 at 20 deg, 0.9 x 1.1 = 0.99 at 25 deg), wheel z = 45 by h_fP = 1.25 m
    (0.975, 1.0725): C_B = 0.9375 and 1.03125, so c' = 0.8 C_B / q' (q' = C1 + C2 / 30 + C3 / 45), 1e-12;
    the same with the two gears given the other way round (gear_a the wheel)."""
    alpha = math.radians(alpha_deg)
    cb1 = (1 + 0.5 * (1.2 - 1.4)) * (1 - 0.02 * (20.0 - alpha_deg))
    cb2 = (1 + 0.5 * (1.2 - 1.25)) * (1 - 0.02 * (20.0 - alpha_deg))
    assert 0.5 * (cb1 + cb2) == pytest.approx(c_b, rel=1e-12)
    q = _q_prime(30, 45, 0.0, 0.0)
    pinion = GearGeometry(30, 2e-3, pressure_angle=alpha, dedendum=1.4)
    wheel = GearGeometry(45, 2e-3, pressure_angle=alpha)
    for mesh in (mesh_geometry(pinion, wheel), mesh_geometry(wheel, pinion)):
        wave = iso6336_wave(mesh, 0.02)
        assert wave.single / N_PER_MM_UM == pytest.approx(0.8 * c_b / q, rel=1e-12)
        assert wave.mean == pytest.approx(0.8 * c_b / q * N_PER_MM_UM * (0.75 * mesh.contact_ratio + 0.25) * 0.02,
                                          rel=1e-12)
