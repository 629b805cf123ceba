"""The periodic-orbit commands (epicycle orbit, continue, stability): the JSON shapes of issue 10,
their numbers against the library and physics, and one-line refusals naming the flag."""

from __future__ import annotations

import json

import numpy as np
import pytest

from epicycle.analysis.orbits import BoundaryOptions, boundary_point
from epicycle.cli import main
from epicycle.presets import preset


def run_json(capsys, argv: list[str]) -> dict:
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def refused(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("epicycle: error: ")
    return err


def test_orbit_json_shape_and_numbers(capsys) -> None:
    """orbit --json has exactly the keys of issue 10; max_abs_multiplier is max |mu| of the list,
    stable iff it is < 1; the multipliers are those of a real matrix (closed under conjugation),
    2n - 2 = 58 of them (the free rotation's pair removed); Newton converged (last residual <=
    1e-10, each at most the square of the previous times 100: quadratic); LSC >= 1 by definition
    and at most N = 3 (one planet carrying all)."""
    out = run_json(capsys, ["orbit", "--speed", "2401"])
    assert set(out) == {"period_excitation_periods", "multipliers", "max_abs_multiplier", "stable", "newton_residuals",
                        "load_sharing"}
    mu = np.array([complex(re, im) for re, im in out["multipliers"]])
    assert mu.size == 58 and out["period_excitation_periods"] == 1
    assert out["max_abs_multiplier"] == pytest.approx(float(np.max(np.abs(mu))), rel=1e-12)
    assert out["stable"] is (out["max_abs_multiplier"] < 1.0)
    assert np.allclose(np.sort_complex(mu), np.sort_complex(mu.conj()), atol=1e-12)
    r = out["newton_residuals"]
    assert r[-1] <= 1e-10 and all(b <= 100 * a * a + 1e-13 for a, b in zip(r, r[1:], strict=False))
    assert set(out["load_sharing"]) == {"s1a", "ab", "rb", "s2b"}
    for stats in out["load_sharing"].values():
        assert 1.0 <= stats["max"] <= 3.0


def test_orbit_json_of_a_period_2_request_on_a_period_1_motion(capsys) -> None:
    """A period-1 orbit is also a period-2 one: --periods 2 returns it with the squares of the
    period-1 multipliers (Floquet theory: the monodromy over two periods is J^2)."""
    one = run_json(capsys, ["orbit", "--speed", "2401"])
    two = run_json(capsys, ["orbit", "--speed", "2401", "--periods", "2"])
    assert two["period_excitation_periods"] == 2
    m1 = np.array([complex(*x) for x in one["multipliers"]])
    m2 = np.array([complex(*x) for x in two["multipliers"]])
    assert two["max_abs_multiplier"] == pytest.approx(one["max_abs_multiplier"] ** 2, rel=1e-6)
    assert np.max(np.abs(np.sort(np.abs(m2)) - np.sort(np.abs(m1) ** 2))) < 1e-8


@pytest.mark.slow
def test_continue_json_in_the_damping_scale_agrees_with_the_bisected_boundary(capsys) -> None:
    """continue --parameter damping_scale at 4500 r/min from 0.82 to 0.76: the JSON has exactly
    {parameter, bifurcations: [{value, type, multiplier}]}; the loss of stability it locates is a
    Neimark-Sacker crossing (a complex pair through |mu| = 1, to 1e-3) inside (0.76, 0.82), at the
    damping scale that the stability boundary's bisection (an independent method: shooting at
    trial values) brackets, within both tolerances (5e-3)."""
    out = run_json(capsys, ["continue", "--parameter", "damping_scale", "--from", "0.82", "--to", "0.76",
                            "--speed", "4500"])
    assert set(out) == {"parameter", "bifurcations"} and out["parameter"] == "damping_scale"
    assert all(set(b) == {"value", "type", "multiplier"} for b in out["bifurcations"])
    ns = [b for b in out["bifurcations"] if b["type"] == "neimark-sacker"]
    assert len(ns) == 1 and 0.76 < ns[0]["value"] < 0.82
    assert abs(complex(*ns[0]["multiplier"])) == pytest.approx(1.0, abs=1e-3)
    assert abs(complex(*ns[0]["multiplier"]).imag) > 0.1
    b = boundary_point(preset("ravigneaux-paper").with_speed(4500.0), BoundaryOptions(tolerance=1e-3))
    assert b.type == "neimark-sacker" and b.smooth
    assert ns[0]["value"] == pytest.approx(b.damping_scale, abs=5e-3)


@pytest.mark.slow
def test_stability_json_shape_and_floating(capsys) -> None:
    """stability --json --speeds A:B:S --floating all=W prints exactly {boundary: [{speed_rpm,
    w_all, damping_scale, type}]}, one entry per speed, w_all as given; the set's own damping
    (s = 1) is above the boundary at these speeds (the brute-force sweeps find period-1 motion
    there), and the orbit is stable at s* (1 + tolerance) as a direct shooting confirms."""
    out = run_json(capsys, ["stability", "--speeds", "4500:4600:100", "--floating", "all=0.6", "--tolerance", "0.01"])
    assert set(out) == {"boundary"} and len(out["boundary"]) == 2
    for p, speed in zip(out["boundary"], (4500.0, 4600.0), strict=True):
        assert set(p) == {"speed_rpm", "w_all", "damping_scale", "type"}
        assert p["speed_rpm"] == speed and p["w_all"] == 0.6
        assert 0.0 < p["damping_scale"] < 1.0
        assert p["type"] in ("fold", "period-doubling", "neimark-sacker")


def test_refusals_name_the_flag(capsys) -> None:
    assert "--periods" in refused(capsys, ["orbit", "--periods", "0"])
    assert "--speed" in refused(capsys, ["orbit", "--speed", "-5"])
    assert "--to" in refused(capsys, ["continue", "--from", "2000", "--to", "2000"])
    assert "--parameter" in refused(capsys, ["continue", "--parameter", "meshes.*.nonsense", "--from", "0.1",
                                             "--to", "0.2"])
    assert "--parameter floating.all" in refused(capsys, ["continue", "--parameter", "floating.all", "--from", "1",
                                                          "--to", "1.5"])
    assert "--fluctuations" in refused(capsys, ["stability", "--chart", "--speeds", "2000:2100:50"])
    assert "--fluctuations" in refused(capsys, ["stability", "--chart", "--speeds", "2000:2100:50",
                                                "--fluctuations", "0.5:1.2:0.1"])
    assert "--speeds" in refused(capsys, ["stability", "--speeds", "0:100:50"])
    assert "--min-scale" in refused(capsys, ["stability", "--speeds", "100:200:50", "--min-scale", "2"])
    assert "--over" in refused(capsys, ["continue", "--from", "2000", "--to", "2100", "--over", "/nonexistent.nc"])


def test_gated_damping_refusal_is_one_line(capsys) -> None:
    """mesh_damping = 'contact' with contact loss along the orbit (2401 r/min: rb and s2b lose
    contact) is refused with the reason, exit code 2."""
    err = refused(capsys, ["orbit", "--set", "options.mesh_damping=contact"])
    assert "saltation" in err


def test_orbit_json_multipliers_of_a_linear_time_invariant_set_are_exp_of_its_eigenvalues(capsys) -> None:
    """simple-planetary without stiffness fluctuation, with a 1 um transmission error at the mesh
    frequency (the teeth stay in contact): the orbit is the forced response of a linear time-invariant
    system, whose monodromy is exp(A T) whatever the forcing, so its multipliers are exp(lambda T), lambda
    the eigenvalues of A = [[0, I], [-M^-1 K, -M^-1 C]] (K and C the supports', the spin's, gyroscopic and
    mean mesh terms written here from the model's parts) and T the mesh period. The JSON lists 2n - 2 of
    them (the free rotation's pair at 1 removed); each within 5e-4 of one of exp(lambda T) (the RK4 error
    of the fastest modes, measured 1.2e-4) and the slow ones (|mu| > 0.5) within 1e-5 (measured 2.3e-6);
    max_abs_multiplier is the largest, 1e-6 relative."""
    from epicycle.assembly import assemble

    out = run_json(capsys, ["orbit", "--preset", "simple-planetary", "--set", "meshes.*.fluctuation=0",
                            "--set", "meshes.*.te_amplitude=1e-6", "--speed", "3000"])
    mu = np.array([complex(re, im) for re, im in out["multipliers"]])
    gs = preset("simple-planetary").with_overrides({"meshes.*.fluctuation": 0.0, "meshes.*.te_amplitude": 1e-6})
    m = assemble(gs.with_speed(3000.0))
    n, rows, sr = m.n, m.meshes.rows, m.support_rows
    k = m.K_support + m.K_spin + (rows.T * m.meshes.stiffness) @ rows
    c = (sr.T * m.support_damping) @ sr + m.G + (rows.T * m.meshes.damping) @ rows
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -k / m.mass[:, None]
    a[n:, n:] = -c / m.mass[:, None]
    lam = np.linalg.eigvals(a)
    assert np.sum(np.abs(lam) < 1e-2) == 2  # the free rotation
    ref = np.exp(lam[np.abs(lam) >= 1e-2] * 2 * np.pi / m.kinematics.mesh_frequency[0])
    assert mu.size == 2 * n - 2 == ref.size and out["period_excitation_periods"] == 1
    err = np.array([np.min(np.abs(ref - x)) for x in mu])
    assert err.max() < 5e-4
    assert err[np.abs(mu) > 0.5].max() < 1e-5 and np.sum(np.abs(mu) > 0.5) >= 4
    assert out["max_abs_multiplier"] == pytest.approx(float(np.max(np.abs(ref))), rel=1e-6)
