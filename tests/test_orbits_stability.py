"""Loss-of-stability boundary (analysis.orbits.boundary) and the parametric-instability chart of
the linear model (analysis.orbits.parametric) of the seed paper's set."""

from __future__ import annotations

import numpy as np
import pytest

from epicycle.analysis.orbits import (
    BoundaryOptions,
    ChartOptions,
    ParametricChart,
    StabilityBoundary,
    boundary_point,
    parametric_chart,
    shoot,
)
from epicycle.analysis.orbits.boundary import boundary_of
from epicycle.analysis.orbits.gear import GearMap, gear_parameter, group_scale, settle
from epicycle.presets import preset

PAPER = preset("ravigneaux-paper")


@pytest.mark.slow
def test_bisection_brackets_the_flip_from_stable_to_unstable(tmp_path) -> None:
    """At 4500 r/min (w = 1) the boundary s* found by bisection brackets the damping scale where
    shooting flips: an independent march in s (steps of 5 %, each orbit shot from the previous
    one) finds the orbit stable at every s down to s* (1 + 2 tol) and unstable at s* (1 - 2 tol),
    with max |mu| on either side within 0.05 of 1 (a smooth crossing); the result survives a
    NetCDF round trip."""
    tol = 2e-3
    b = boundary_point(PAPER.with_speed(4500.0), BoundaryOptions(tolerance=tol))
    assert b.damping_scale is not None and b.stable_scale is not None and b.unstable_scale is not None
    assert b.unstable_scale < b.damping_scale < b.stable_scale
    assert b.stable_scale / b.unstable_scale - 1.0 <= tol
    gmap = GearMap(PAPER.with_speed(4500.0), gear_parameter("damping_scale"), 1.0)
    y = settle(gmap, 1.0)
    gmap.set_scale(group_scale(gmap.record(y, 1.0)))
    target = b.damping_scale * (1 + 2 * tol)
    scales = np.geomspace(1.0, target, int(np.ceil(np.log(target) / np.log(0.95))) + 1)
    for s in scales:
        orbit = shoot(gmap, y, float(s))
        assert orbit.floquet.stable, s
        y = orbit.state
    above = orbit.floquet.max_abs
    below = shoot(gmap, y, b.damping_scale * (1 - 2 * tol)).floquet.max_abs
    assert above < 1.0 < below
    assert abs(above - 1) < 0.05 and abs(below - 1) < 0.05
    res = boundary_of(PAPER, [b])
    res.to_netcdf(tmp_path / "b.nc")
    again = StabilityBoundary.from_netcdf(tmp_path / "b.nc")
    assert again.to_dict() == res.to_dict()
    assert again.to_dict()["boundary"][0] == {"speed_rpm": 4500.0, "w_all": 1.0, "damping_scale": b.damping_scale,
                                              "type": "neimark-sacker"}


def test_boundary_options_are_checked() -> None:
    from epicycle.errors import OptionsError

    with pytest.raises(OptionsError, match="boundary.factor"):
        BoundaryOptions(factor=1.5)
    with pytest.raises(OptionsError, match="min_scale"):
        BoundaryOptions(min_scale=1.2)


@pytest.mark.slow
def test_first_tongue_sits_where_twice_its_natural_frequency_is_the_mesh_frequency(tmp_path) -> None:
    """Undamped linear model (backlash 0, no errors), v = 0.05 and 0.1, 2230-2330 r/min in steps
    of 2: the first instability region is the principal one of mode 1 (1198 Hz, rotational), k = 1
    (a real multiplier through -1), at the speed where 1 x f_mesh = 2 f_1: 2282.6 r/min (f_1 with
    its gyroscopic shift at that speed). The tolerance is the grid: the predicted speed lies within
    one step (2 r/min) of the unstable interval at the onset v, and the interval's centre is within
    one step plus the O(v^2) shift of the tongue's centre (Mathieu: delta = 1/4 - eps^2/8 ..., here
    below 1 r/min). The tongue widens with v, about linearly for k = 1 (Mathieu: edges
    1/4 +- eps/2): twice as many unstable grid points at v = 0.1 as at 0.05, to 3 (each count is
    uncertain by one point at either edge; measured 8 and 4). With the
    set's damping (zeta = 0.07) the same grid is stable: damping lifts the tongue off the axis
    (v > 4 zeta / (modal share) is needed). The chart's grid survives a NetCDF round trip."""
    speeds = np.arange(2230.0, 2330.1, 2.0)
    ch = parametric_chart(PAPER, speeds, [0.05, 0.1], ChartOptions(damping_scale=0.0))
    assert ch.tongues, "no instability region"
    first = ch.tongues[0]
    assert first.kind == "principal" and first.order == 1 and first.modes == (1,)
    assert first.families == ("rotational",) and first.frequencies_Hz[0] == pytest.approx(1198.4, abs=0.5)
    assert first.multiplier.real < -1.0 and first.multiplier.imag == 0.0
    assert first.share > 0.9
    c = ch.mesh_hz_per_rpm
    assert first.predicted_speed_rpm == pytest.approx(2 * first.frequencies_Hz[0] / c, rel=2e-3)
    lo, hi = first.onset_speeds_rpm
    assert first.onset_fluctuation == 0.05
    assert lo - 2.0 <= first.predicted_speed_rpm <= hi + 2.0
    assert abs(0.5 * (lo + hi) - first.predicted_speed_rpm) <= 2.0 + 1.0
    rows = [ch.region[i] == ch.tongues.index(first) + 1 for i in range(2)]
    widths = [float(np.count_nonzero(r)) for r in rows]
    assert widths[0] >= 2 and abs(widths[1] - 2 * widths[0]) <= 3
    ch.to_netcdf(tmp_path / "chart.nc")
    again = ParametricChart.from_netcdf(tmp_path / "chart.nc")
    assert np.array_equal(again.max_abs, ch.max_abs) and np.array_equal(again.region, ch.region)
    damped = parametric_chart(PAPER, speeds[::5], [0.1], ChartOptions(damping_scale=1.0))
    assert not damped.kind.any() and damped.max_abs.max() < 1.0


def test_chart_refuses_bad_fluctuations() -> None:
    """(A stiffness model is charted at its mean since issue 22: tests/test_habits.py.)"""
    from epicycle.errors import OptionsError

    with pytest.raises(OptionsError, match="fluctuations"):
        parametric_chart(PAPER, [2000.0, 2100.0], [0.5, 1.2])
