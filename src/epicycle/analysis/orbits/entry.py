"""The public entry points of the orbit analyses: each estimates its run first (analysis.orbits.estimates)
and refuses one that cannot fit in memory or would take more than limits.MAX_RUN_STEPS in one line
(OptionsError with the size and what to change) before anything is allocated, as the command-line
tool does; then runs the analysis of its module (gear.periodic_orbit, branch.continue_branch,
boundary.stability_boundary, parametric.parametric_chart), whose docstrings and signatures these
carry. Internal callers with runs of known size (the reproduction's boundary points, the frequency
response) call the modules' functions directly.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import numpy as np

from ...limits import check_speeds_rpm
from ...model import GearSet
from . import boundary, branch, gear, parametric
from .boundary import BoundaryOptions
from .branch import BranchOptions
from .estimates import estimate_boundary, estimate_branch, estimate_chart, estimate_orbit
from .gear import OrbitOptions
from .parametric import ChartOptions

# the defaults of the wrapped functions (frozen options)
_ORBIT, _BRANCH, _BOUNDARY, _CHART = OrbitOptions(), BranchOptions(), BoundaryOptions(), ChartOptions()


@functools.wraps(gear.periodic_orbit)
def periodic_orbit(gs: GearSet, options: OrbitOptions = _ORBIT,
                   state: np.ndarray | None = None) -> gear.GearOrbit:
    estimate_orbit(gs, options).check(f"the period-{options.periods} orbit at {gs.operating.speed_rpm:g} r/min",
                                      "a higher speed, a shorter settle_periods or fewer periods")
    return gear.periodic_orbit(gs, options, state)


@functools.wraps(branch.continue_branch)
def continue_branch(gs: GearSet, parameter: str, start: float, end: float,
                    options: BranchOptions = _BRANCH) -> branch.GearBranch:
    a, b = branch.check_ends(start, end)
    estimate_branch(gs, parameter, a, b, options).check(f"the branch in {parameter} from {a:g} to {b:g}",
                                                        "a higher speed, a shorter settle_periods or fewer periods")
    return branch.continue_branch(gs, parameter, start, end, options)


@functools.wraps(boundary.stability_boundary)
def stability_boundary(gs: GearSet, speeds_rpm: Sequence[float] | np.ndarray, w_all: Sequence[float] | None = None,
                       options: BoundaryOptions = _BOUNDARY,
                       progress: Callable[[int, int], None] | None = None) -> boundary.StabilityBoundary:
    speeds = check_speeds_rpm(speeds_rpm, "speeds", positive=True)
    estimate_boundary(gs, speeds, options, 1 if w_all is None else len(w_all)).check(
        f"the stability boundary at {speeds.size} speeds", "higher speeds, fewer speeds or a larger tolerance")
    return boundary.stability_boundary(gs, speeds_rpm, w_all, options, progress)


@functools.wraps(parametric.parametric_chart)
def parametric_chart(gs: GearSet, speeds_rpm: Sequence[float] | np.ndarray, fluctuations: Sequence[float] | np.ndarray,
                     options: ChartOptions = _CHART) -> parametric.ParametricChart:
    speeds = check_speeds_rpm(speeds_rpm, "speeds", positive=True, increasing=True)
    vs = parametric.check_fluctuations(fluctuations)
    estimate_chart(gs, speeds, vs, options).check(f"the chart of {speeds.size} x {vs.size} points",
                                                  "higher speeds or fewer points")
    return parametric.parametric_chart(gs, speeds_rpm, fluctuations, options)
