"""Shooting, Floquet multipliers, continuation and branch switching on textbook systems
(epicycle.testing_orbits) with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from epicycle import testing as ts
from epicycle import testing_orbits as to
from epicycle.analysis.classify import period_of
from epicycle.analysis.orbits import (
    ContinuationOptions,
    OrbitError,
    continue_orbit,
    shoot,
    switch_period_doubling,
)
from epicycle.analysis.orbits.chart import KINDS, linear_chart

LINEAR_TYPES = ("fold", "period-doubling")  # undamped Mathieu: multipliers on the unit circle


def transitions(eps: float, zeta: float, windows: list[tuple[float, float]], steps: int = 400,
                detect: tuple[str, ...] = LINEAR_TYPES) -> list[tuple[str, float]]:
    """(type, delta) of every crossing found by continuing x = 0 of Mathieu in delta."""
    out = []
    for lo, hi in windows:
        m = to.mathieu(lo, eps, zeta, steps=steps)
        orbit = shoot(m, np.zeros(2), lo)
        opts = ContinuationOptions(step=1e-3, max_step=2e-3, max_points=2000, parameter_scale=1.0, detect=detect)
        branch = continue_orbit(m, orbit, hi, opts)
        assert branch.stop == "end"
        out += [(b.type, b.parameter) for b in branch.bifurcations]
    return out


def series(eps: float) -> dict[str, tuple[float, float]]:
    """Transition curves of x'' + (delta + eps cos t) x = 0 from Abramowitz & Stegun 20.2.25
    (a = 4 delta, q = -2 eps): value and the size of the first omitted term."""
    q = -2.0 * eps
    return {
        "a0": ((-q**2 / 2 + 7 * q**4 / 128 - 29 * q**6 / 2304) / 4, 68687 * q**8 / 18874368 / 4),
        "b1": ((1 - q - q**2 / 8 + q**3 / 64 - q**4 / 1536 - 11 * q**5 / 36864) / 4, 49 * q**6 / 589824 / 4),
        "a1": ((1 + q - q**2 / 8 - q**3 / 64 - q**4 / 1536 + 11 * q**5 / 36864) / 4, 49 * q**6 / 589824 / 4),
        "b2": ((4 - q**2 / 12 + 5 * q**4 / 13824) / 4, 289 * q**6 / 79626240 / 4),
        "a2": ((4 + 5 * q**2 / 12 - 763 * q**4 / 13824) / 4, 1002401 * q**6 / 79626240 / 4),
    }


@pytest.mark.slow
@pytest.mark.parametrize("eps", [0.1, 0.4])
def test_mathieu_transition_curves_follow_their_series(eps: float) -> None:
    """delta = n^2 / 4 at eps = 0 opens into tongues: a multiplier +1 at delta ~ -eps^2 / 2 and
    at the second tongue's edges 1 - eps^2/12, 1 + 5 eps^2/12, -1 at the first tongue's edges
    1/4 -+ eps/2 - eps^2/8 ... Each located point agrees with its series to twice the first
    omitted term plus 3e-8 (the RK4 error of a transition at 400 steps per period, measured
    1.3e-8 and 16 times smaller at 800)."""
    found = transitions(eps, 0.0, [(-0.12, 0.45), (0.95, 1.10)])
    ref = series(eps)
    kinds = {"a0": "fold", "a1": "period-doubling", "b1": "period-doubling", "b2": "fold", "a2": "fold"}
    expect = sorted(ref, key=lambda key: ref[key][0])
    assert [t for t, _ in found] == [kinds[key] for key in expect]
    for (_, delta), key in zip(found, expect, strict=True):
        value, omitted = ref[key]
        assert abs(delta - value) <= 2.0 * abs(omitted) + 3e-8, (key, delta, value)


def undamped_trace(delta: float, eps: float) -> float:
    """tr of the monodromy of x'' + (delta + eps cos t) x = 0 over 2 pi, by solve_ivp (DOP853)."""
    def f(t, y):
        k = delta + eps * math.cos(t)
        return [y[1], -k * y[0], y[3], -k * y[2]]

    sol = solve_ivp(f, (0.0, 2 * math.pi), [1.0, 0.0, 0.0, 1.0], method="DOP853", rtol=1e-12, atol=1e-14)
    y = sol.y[:, -1]
    return y[0] + y[3]


@pytest.mark.physics
def test_damped_mathieu_first_tongue() -> None:
    """x'' + 2 zeta x' + (delta + eps cos t) x = 0 is x = exp(-zeta t) u with u undamped at
    delta - zeta^2, so its edges are where the undamped trace is -2 cosh(2 pi zeta) (solved
    independently with solve_ivp and brentq: agreement to 1e-7); to first order
    (delta - 1/4)^2 = eps^2 / 4 - zeta^2 (harmonic balance, Nayfeh & Mook 1979 Sec. 5.4),
    within 0.2 eps^2; and for eps below the tip eps = 2 zeta the tongue has lifted off."""
    zeta = 0.05
    every = ("fold", "period-doubling", "neimark-sacker")
    assert transitions(0.08, zeta, [(0.1, 0.4)], detect=every) == []
    eps = 0.2
    found = transitions(eps, zeta, [(0.1, 0.4)], detect=every)
    assert [t for t, _ in found] == ["period-doubling", "period-doubling"]
    target = -2.0 * math.cosh(2 * math.pi * zeta)
    half = math.sqrt(eps**2 / 4 - zeta**2)
    for (_, delta), guess in zip(found, (0.25 - half, 0.25 + half), strict=True):
        exact = brentq(lambda d: undamped_trace(d - zeta**2, eps) - target, guess - 0.03, guess + 0.03, xtol=1e-12)
        assert abs(delta - exact) < 1e-7
        assert abs(delta - guess) < 0.2 * eps**2


def brute_force_period(gamma: float) -> int | None:
    """The period of the Duffing attractor reached from (1, 0), as test_classify finds it."""
    system = ts.duffing(gamma)
    y = system.flow(np.array([1.0, 0.0]), 3000)
    points = np.array([y := system.flow(y, 1) for _ in range(64)])
    return period_of(points)


@pytest.mark.slow
@pytest.mark.physics  # 2 s: the only test of branch switching in the subset
def test_duffing_period_doubling_and_the_period_two_branch() -> None:
    """Two-well Duffing (Jordan & Smith 2007, Ch. 13; period 1 at gamma = 0.20, 2 at 0.28): the
    period doubling found by continuing the period-1 orbit from 0.20 lies where the brute-force
    period changes from 1 to 2 (grid 0.001, 3000 settling periods); the period-2 branch after
    switching, continued to 0.28, is the attractor the simulation settles on there (1e-8); the
    next doubling on it lies between 0.28 (period 2) and 0.29 (period 4)."""
    m = to.duffing(0.20)
    y = ts.duffing(0.20).flow(np.array([1.0, 0.0]), 400)
    orbit = shoot(m, y, 0.20)
    assert orbit.residuals[-1] <= 1e-10 and orbit.stable
    branch = continue_orbit(m, orbit, 0.28)
    pds = [b for b in branch.bifurcations if b.type == "period-doubling"]
    assert len(pds) == 1 and pds[0].smooth
    gamma_pd = pds[0].parameter
    assert abs(pds[0].multiplier + 1.0) < 1e-6
    near = shoot(m, pds[0].state, gamma_pd - 1e-3)
    assert near.stable and near.floquet.critical_type == "period-doubling" and near.floquet.max_abs > 0.95
    grid = np.round(np.arange(0.255, 0.2751, 0.001), 6)
    periods = [brute_force_period(g) for g in grid]
    i = periods.index(2)
    assert set(periods[:i]) == {1} and grid[i - 1] < gamma_pd <= grid[i]
    two = switch_period_doubling(m, pds[0], 0.29)
    assert two.periods == 2
    pd2 = [b for b in two.bifurcations if b.type == "period-doubling"]
    assert len(pd2) == 1 and 0.28 < pd2[0].parameter < 0.29
    at = switch_period_doubling(m, pds[0], 0.28).points[-1]
    assert at.parameter == pytest.approx(0.28, abs=1e-12) and at.floquet.stable
    sim = ts.duffing(0.28).flow(np.array([1.0, 0.0]), 2000)
    cycle = [at.state, m.evaluate(at.state, 0.28, 1, jacobian=False).image]
    assert min(np.max(np.abs(sim - c)) for c in cycle) < 1e-8


@pytest.mark.physics
def test_linear_time_periodic_multipliers_against_solve_ivp() -> None:
    """y' = (A0 + A1 cos t) y, a damped 2-freedom system with a periodic coupling stiffness and
    a gyroscopic term: the multipliers from the discrete map's monodromy against the eigenvalues
    of the monodromy from solve_ivp (DOP853, rtol 1e-12, column by column). The difference is
    the RK4 error: fourth order (ratio 16 +- 25 % between 100 and 200 steps per period), 2e-7
    at 200 steps."""
    k0 = np.array([[2.0, -0.5], [-0.5, 1.2]])
    k1 = np.array([[0.6, -0.6], [-0.6, 0.6]])
    c = np.array([[0.05, 0.0], [0.0, 0.08]]) + np.array([[0.0, 0.3], [-0.3, 0.0]])
    a0 = np.block([[np.zeros((2, 2)), np.eye(2)], [-k0, -c]])
    a1 = np.block([[np.zeros((2, 2)), np.zeros((2, 2))], [-k1, np.zeros((2, 2))]])
    cols = []
    for j in range(4):
        sol = solve_ivp(lambda t, y: (a0 + a1 * math.cos(t)) @ y, (0.0, 2 * math.pi), np.eye(4)[j],
                        method="DOP853", rtol=1e-12, atol=1e-14)
        cols.append(sol.y[:, -1])
    ref = np.sort_complex(np.linalg.eigvals(np.array(cols).T))
    errors = []
    for steps in (100, 200):
        mu = shoot(to.linear_periodic(a0, a1, steps=steps), np.zeros(4), 1.0).floquet.multipliers
        errors.append(float(np.max(np.abs(np.sort_complex(mu) - ref))))
    assert 12.0 < errors[0] / errors[1] < 20.0
    assert errors[1] < 2e-7


@pytest.mark.physics
def test_neutral_pair_is_removed_exactly() -> None:
    """Two masses with an internal spring and force, in skewed coordinates y = T w: the shift of
    both masses is a symmetry and the momentum an invariant (a neutral pair of multipliers at 1).
    Shooting finds a truly periodic orbit (no drift: zero total momentum), and its two transverse
    multipliers are those of the relative motion u = x1 - x2 shot as its own Duffing oscillator."""
    tr = np.array([[1.0, 0.3, 0.0, 0.2], [0.1, 1.0, 0.4, 0.0], [0.0, 0.2, 1.0, 0.3], [0.5, 0.0, 0.1, 1.0]])
    m = to.two_mass(transform=tr)
    rel = to.two_mass_relative()
    x0 = np.array([0.4, 0.0, 0.3, 0.1])  # some state with momentum and an offset
    w = np.linalg.solve(tr, x0)
    w = m.evaluate(w, 0.5, 200, jacobian=False).image
    orbit = shoot(m, w, 0.5)
    x = tr @ orbit.state
    assert abs(1.0 * x[2] + 2.0 * x[3]) < 1e-10  # m1 v1 + m2 v2 = 0
    assert np.max(np.abs(m.evaluate(orbit.state, 0.5, 1, jacobian=False).image - orbit.state)) < 1e-9
    u = shoot(rel, np.array([x[0] - x[1], x[2] - x[3]]), rel.params[3])
    assert orbit.floquet.neutral == 2
    assert np.max(np.abs(np.sort_complex(orbit.floquet.multipliers) - np.sort_complex(u.floquet.multipliers))) < 1e-9
    with pytest.raises(OrbitError, match="one invariant per symmetry"):
        shoot(to.TextbookMap(to.TWO_MASS, m.params, to.TWO_MASS_PARAMETERS, "force", 200,
                             symmetries=np.array([1.0, 1.0, 0.0, 0.0])), x, 0.5)


def mathieu_chart(zeta: float):
    deltas, epss = np.linspace(-0.2, 1.2, 57), np.linspace(0.05, 0.4, 8)
    return linear_chart(lambda d, e: (to.mathieu(d, e, zeta, steps=400), d), deltas, epss, ("delta", "eps"))


@pytest.mark.physics
def test_mathieu_stability_chart() -> None:
    """The Floquet chart of x'' + 2 zeta x' + (delta + eps cos t) x = 0 on a 57 x 8 grid
    (delta -0.2..1.2, eps 0.05..0.4). Undamped: a point is unstable exactly where the series of
    A&S 20.2.25 puts it (below a0: real multiplier > 1; between the first tongue's edges: < -1;
    between b2 and a2: > 1), for every point farther from a curve than twice the series' omitted
    term plus 1e-3. Damped (zeta = 0.05): the unstable set shrinks, the first tongue has lifted
    off below its tip eps = 2 zeta, and its points follow
    (delta - 1/4)^2 < eps^2 / 4 - zeta^2 outside a band of 0.2 eps^2 (first order)."""
    chart = mathieu_chart(0.0)
    checked = 0
    for i, eps in enumerate(chart.ys):
        ref = series(eps)
        lo1, hi1 = sorted((ref["a1"][0], ref["b1"][0]))
        for j, delta in enumerate(chart.xs):
            margin = min(abs(delta - v) - 2 * abs(o) for v, o in ref.values())
            if margin < 1e-3:
                continue
            expect = ("real+" if delta < ref["a0"][0] or ref["b2"][0] < delta < ref["a2"][0]
                      else "real-" if lo1 < delta < hi1 else "stable")
            assert KINDS[chart.kind[i, j]] == expect, (delta, eps)
            checked += 1
    assert checked > 400
    damped = mathieu_chart(0.05)
    assert damped.unstable().sum() < chart.unstable().sum()
    first = (chart.xs > 0.1) & (chart.xs < 0.45)
    for i, eps in enumerate(damped.ys):
        if eps < 0.08:
            assert not damped.unstable()[i, first].any()
        for j in np.flatnonzero(first):
            gap = (chart.xs[j] - 0.25) ** 2 - (eps**2 / 4 - 0.05**2)
            if abs(gap) > 0.2 * eps**2 * (abs(chart.xs[j] - 0.25) + 0.05):
                assert damped.unstable()[i, j] == (gap < 0), (chart.xs[j], eps)


@pytest.mark.physics
def test_hardening_duffing_folds_lie_in_the_jumps_of_the_sweeps() -> None:
    """x'' + 0.1 x' + x + 0.05 x^3 = 0.3 cos(omega t): the resonance bends to the right and the
    branch continued in omega from 0.6 to 2 turns back twice (folds, a multiplier through +1)
    and reaches 2. Each fold lies in the interval of omega (grid 0.01) where a brute-force sweep
    jumps to the other branch: the upper fold in the up sweep's jump, the lower in the down's.
    With max_state = 2 the branch stops where the orbit's RMS first exceeds 2, before the fold."""
    m = to.duffing(0.3, delta=0.1, alpha=1.0, beta=0.05, omega=0.6, parameter="omega")
    orbit = shoot(m, m.evaluate(np.zeros(2), 0.6, 300, jacobian=False).image, 0.6)
    branch = continue_orbit(m, orbit, 2.0, ContinuationOptions(step=0.02, max_step=0.05))
    assert branch.stop == "end"
    folds = sorted(b.parameter for b in branch.bifurcations if b.type == "fold")
    assert len(folds) == 2 and len(branch.bifurcations) == 2
    capped = continue_orbit(m, orbit, 2.0, ContinuationOptions(step=0.02, max_step=0.05, max_state=2.0))
    assert capped.stop == "state" and capped.parameter[-1] < folds[1]
    assert np.sqrt(np.mean(capped.points[-1].state ** 2)) > 2.0 > np.sqrt(np.mean(capped.points[-2].state ** 2))
    direction = np.sign(np.diff(branch.parameter))
    assert np.count_nonzero(direction[1:] != direction[:-1]) == 2  # up to the upper fold, back, on to 2
    grid = np.round(np.arange(0.6, 2.0001, 0.01), 4)

    def jump(order: np.ndarray) -> tuple[float, float]:
        """The grid interval of the largest change of the settled state along a sweep (the
        same discrete map as epicycle.testing.duffing, 100 periods from the previous state)."""
        y, prev, best = np.zeros(2), None, (0.0, 0.0, 0.0)
        for w in order:
            y = ts.duffing(0.3, delta=0.1, alpha=1.0, beta=0.05, omega=float(w)).flow(y, 100)
            if prev is not None and np.linalg.norm(y - prev[1]) > best[0]:
                best = (float(np.linalg.norm(y - prev[1])), prev[0], float(w))
            prev = (float(w), y)
        return tuple(sorted(best[1:]))

    lo, hi = jump(grid)
    assert lo < folds[1] < hi
    lo, hi = jump(grid[::-1])
    assert lo < folds[0] < hi
