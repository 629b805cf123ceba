"""Periodic orbits, their Floquet multipliers and bifurcations: shooting, continuation (issue 10).

Generic machinery (any ``PeriodicMap``: a stroboscopic map with its derivative): base (the
interface, OrbitError), shooting (Newton with a bordered phase condition), floquet (transverse
multipliers, test functions), continuation (pseudo-arclength, bifurcation points, period-doubling
branch switching), chart (Floquet stability charts of linear systems). The gear model is one user
of it (gear: the map, periodic_orbit); its analyses with options and results: branch
(continue_branch), boundary (stability_boundary in speed x damping scale), parametric (the chart
of the linear model, parametric_chart); entry: those four public entry points, each estimated and
refused in one line before it allocates. Textbook users are in epicycle.testing_orbits.
"""

from .base import MapEvaluation, OrbitError, PeriodicMap
from .boundary import BoundaryOptions, BoundaryPoint, StabilityBoundary, boundary_point
from .branch import BranchOptions, GearBranch
from .chart import StabilityChart, linear_chart
from .continuation import (
    BifurcationPoint,
    Branch,
    BranchPoint,
    ContinuationOptions,
    continue_orbit,
    switch_period_doubling,
)
from .entry import continue_branch, parametric_chart, periodic_orbit, stability_boundary  # estimated first
from .estimates import estimate_boundary, estimate_branch, estimate_chart, estimate_orbit
from .floquet import Floquet, test_functions
from .gear import GearOrbit, OrbitOptions
from .parametric import ChartOptions, ParametricChart, Tongue, linear_model
from .shooting import PeriodicOrbit, ShootingOptions, shoot

__all__ = [
    "BifurcationPoint",
    "BoundaryOptions",
    "BoundaryPoint",
    "Branch",
    "BranchOptions",
    "BranchPoint",
    "ChartOptions",
    "ContinuationOptions",
    "Floquet",
    "GearBranch",
    "GearOrbit",
    "MapEvaluation",
    "OrbitError",
    "OrbitOptions",
    "ParametricChart",
    "PeriodicMap",
    "PeriodicOrbit",
    "ShootingOptions",
    "StabilityBoundary",
    "StabilityChart",
    "Tongue",
    "boundary_point",
    "continue_branch",
    "continue_orbit",
    "estimate_boundary",
    "estimate_branch",
    "estimate_chart",
    "estimate_orbit",
    "linear_chart",
    "linear_model",
    "parametric_chart",
    "periodic_orbit",
    "shoot",
    "stability_boundary",
    "switch_period_doubling",
    "test_functions",
]
