"""A branch of periodic orbits of a gear set in one parameter, as a result (``continue_branch``).

The branch is continued by analysis.orbits.continuation (pseudo-arclength, bifurcation points
located by the test functions of analysis.orbits.floquet) through the gear model's map
(analysis.orbits.gear: the parameter is the speed [r/min], ``damping_scale`` (every damping
ratio times s), ``floating.MEMBER`` (w) or any ``--set`` key). With ``switch`` the period-2k
branch born at every period doubling is continued too (to the same end value).

For the bifurcation diagram each orbit carries its stroboscopic mesh deflections at t = 0, T,
..., (k - 1) T (k points for a period-k orbit), the quantity the brute-force diagram
(analysis.bifurcation) plots at t = kT: plots.orbits draws the branch over it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from ...errors import OptionsError
from ...limits import MAX_PERIOD
from ...model import GearSet
from ...simulation import SolverOptions
from ..conventions import describe, key_units
from ..results import Result
from .base import OrbitError
from .continuation import BifurcationPoint, Branch, ContinuationOptions, continue_orbit, switch_period_doubling
from .gear import (
    DEFAULT_SHOOTING,
    DEFAULT_SOLVER,
    GEAR_CONTINUATION,
    GearMap,
    gear_parameter,
    mesh_hz_per_rpm,
    orbit_of,
    speed_coordinates,
)
from .shooting import ShootingOptions

if TYPE_CHECKING:  # pragma: no cover
    from ..bifurcation import BifurcationResult

LEADING = 4  # multipliers kept per point in the dataset


@dataclass(frozen=True)
class BranchOptions:
    """Settings of a branch of periodic orbits of a gear set.

    Parameters
    ----------
    periods : int
        k of the first orbit, in excitation periods.
    switch : bool
        Also continue the period-2k branch born at every period doubling (to the same end).
    settle_periods : int or None
        Excitation periods simulated before the first orbit (None: the rule of simulate).
    continuation : ContinuationOptions
        The continuation's settings (default: the gear defaults, analysis.orbits.gear).
    solver : SolverOptions
        The time grid.
    shooting : ShootingOptions
        Newton's settings for the first orbit.
    """

    periods: int = 1
    switch: bool = False
    settle_periods: int | None = None
    continuation: ContinuationOptions = GEAR_CONTINUATION
    solver: SolverOptions = DEFAULT_SOLVER
    shooting: ShootingOptions = DEFAULT_SHOOTING

    def __post_init__(self) -> None:
        if not isinstance(self.periods, int) or isinstance(self.periods, bool) or not 1 <= self.periods <= MAX_PERIOD:
            raise OptionsError(f"branch.periods = {self.periods!r}: a whole number from 1 to {MAX_PERIOD}")


@dataclass(frozen=True)
class GearBranch(Result):
    """A continued branch of periodic orbits of a gear set.

    Parameters
    ----------
    gear_set : str
        The set's name.
    parameter : str
        The parameter's name ("speed_rpm", "damping_scale", "floating.MEMBER" or a --set key).
    unit : str
        Its unit ("r/min", "1", or "" for a --set key).
    branch : Branch
        The generic branch: points in arclength order (state, parameter, multipliers),
        bifurcation points, and why it stopped ("end", "points", "step", "state").
    meshes : tuple of str
        The mesh names, in the order of the deflections.
    deflections : numpy.ndarray
        (points, k, meshes) stroboscopic mesh deflections [m] at t = 0, T, ..., (k - 1) T.
    bifurcation_deflections : tuple of numpy.ndarray
        (k, meshes) likewise for every bifurcation point.
    mesh_hz_per_rpm : float
        The mesh frequency [Hz] per r/min of input speed.
    paper_rpm_per_unit : float or None
        r/min per unit of the seed paper's non-dimensional mesh frequency (its preset only).
    children : tuple of GearBranch
        The period-2k branches switched to at period doublings (BranchOptions.switch).
    notes : tuple of str
        Why a switch found no branch.
    """

    gear_set: str
    parameter: str
    unit: str
    branch: Branch
    meshes: tuple[str, ...]
    deflections: np.ndarray = field(repr=False)
    bifurcation_deflections: tuple[np.ndarray, ...] = field(repr=False)
    mesh_hz_per_rpm: float
    paper_rpm_per_unit: float | None = None
    children: tuple[GearBranch, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def periods(self) -> int:
        return self.branch.periods

    @property
    def values(self) -> np.ndarray:
        """The parameter at every point, in arclength order."""
        return self.branch.parameter

    @property
    def stable(self) -> np.ndarray:
        return self.branch.stable

    @property
    def max_abs_multiplier(self) -> np.ndarray:
        return self.branch.max_abs_multiplier

    def all_bifurcations(self) -> list[BifurcationPoint]:
        """This branch's bifurcation points, then its children's."""
        out = list(self.branch.bifurcations)
        for c in self.children:
            out += c.all_bifurcations()
        return out

    def mesh_index(self, mesh: str | None) -> int:
        if mesh is None:
            return 0
        if mesh not in self.meshes:
            raise OptionsError(f"mesh {mesh!r}: not a mesh of {self.gear_set} ({', '.join(self.meshes)})")
        return self.meshes.index(mesh)

    def segments(self, mesh: str | None = None, strobe: int = 0,
                 quantity: str = "deflection") -> list[tuple[np.ndarray, np.ndarray, bool]]:
        """The branch as runs of equal stability: [(values, y, stable), ...] in arclength order,
        y the deflection [m] of ``mesh`` at t = strobe T (quantity "deflection") or max abs(mu)
        ("max_abs_multiplier"). Neighbouring runs share their junction: the bifurcation point
        located between them where there is one, else the first point of the next run, so that
        the drawn curve is continuous."""
        j = self.mesh_index(mesh)
        x, st = self.values, self.stable
        if quantity == "deflection":
            y = self.deflections[:, strobe, j]
            at = {b.index: (b.parameter, float(self.bifurcation_deflections[k][strobe, j]))
                  for k, b in enumerate(self.branch.bifurcations)}
        elif quantity == "max_abs_multiplier":
            y = self.max_abs_multiplier
            at = {b.index: (b.parameter, b.floquet.max_abs) for b in self.branch.bifurcations}
        else:
            raise OptionsError(f"quantity = {quantity!r}: 'deflection' or 'max_abs_multiplier'")
        out: list[tuple[np.ndarray, np.ndarray, bool]] = []
        start = 0
        head: list[tuple[float, float]] = []  # the junction carried into the next run
        for i in range(1, x.size + 1):
            if i < x.size and st[i] == st[start]:
                continue
            xs = [h[0] for h in head] + [float(v) for v in x[start:i]]
            ys = [h[1] for h in head] + [float(v) for v in y[start:i]]
            head = []
            if i < x.size:
                junction = at.get(i, (float(x[i]), float(y[i])))
                xs.append(junction[0])
                ys.append(junction[1])
                if i in at:
                    head = [junction]
            out.append((np.array(xs), np.array(ys), bool(st[start])))
            start = i
        return out

    def to_dict(self) -> dict[str, Any]:
        """What ``continue --json`` prints: {"parameter": name, "bifurcations": [{"value", "type",
        "multiplier": [re, im]}, ...]} (this branch's points, then those of the switched branches)."""
        return {"parameter": self.parameter,
                "bifurcations": [{"value": b.parameter, "type": b.type,
                                  "multiplier": [_num(b.multiplier.real), _num(b.multiplier.imag)]}
                                 for b in self.all_bifurcations()]}

    def summary(self) -> dict[str, Any]:
        """Points, stop reason, range and stability of this branch and its children."""
        return {"periods": self.periods, "points": len(self.branch.points), "stop": self.branch.stop,
                "from": float(self.values[0]), "to": float(self.values[-1]),
                "stable_points": int(np.sum(self.stable)), "max_abs_multiplier": float(np.max(self.max_abs_multiplier)),
                "bifurcations": [b.to_dict() for b in self.branch.bifurcations],
                "children": [c.summary() for c in self.children]}

    def to_dataset(self) -> xr.Dataset:
        """Dims (point): value (the parameter), branch (0 this one, 1... the switched ones in
        order), periods, max_abs_multiplier, stable, iterations; multiplier_real / _imag (point,
        leading): the LEADING largest abs(mu); deflection (point, strobe, mesh) [m] (nan past a
        point's k); dims (bifurcation): bifurcation_value, _type, _multiplier_real / _imag,
        _smooth, _branch, _index (the point it lies before); for the speed, the speed axis's
        coordinates."""
        flat = self._flatten()
        pts = [(b, i, p) for b, br in enumerate(flat) for i, p in enumerate(br.branch.points)]
        kmax = max(br.periods for br in flat)
        nm = len(self.meshes)
        n = len(pts)
        mult = np.full((n, LEADING), np.nan, dtype=complex)
        defl = np.full((n, kmax, nm), np.nan)
        for r, (b, i, p) in enumerate(pts):
            mu = p.floquet.multipliers[:LEADING]
            mult[r, : mu.size] = mu
            d = flat[b].deflections[i]
            defl[r, : d.shape[0]] = d
        bifs = [(b, bp) for b, br in enumerate(flat) for bp in br.branch.bifurcations]
        values = np.array([p.parameter for _, _, p in pts])
        data: dict[str, Any] = {
            "value": ("point", values, {"long_name": f"continuation parameter {self.parameter}",
                                        "units": key_units(self.parameter)}),
            "branch": ("point", np.array([b for b, _, _ in pts], dtype=np.int64),
                       {"long_name": "index of the continued branch (0 this one, 1... the switched ones)", "units": "1"}),
            "periods": ("point", np.array([flat[b].periods for b, _, _ in pts], dtype=np.int64)),
            "max_abs_multiplier": ("point", np.array([p.floquet.max_abs for _, _, p in pts])),
            "stable": ("point", np.array([p.floquet.stable for _, _, p in pts])),
            "iterations": ("point", np.array([p.iterations for _, _, p in pts], dtype=np.int64)),
            "multiplier_real": (("point", "leading"), mult.real),
            "multiplier_imag": (("point", "leading"), mult.imag),
            "deflection": (("point", "strobe", "mesh"), defl, {"units": "m", "long_name": "mesh deflection at t = kT"}),
            "bifurcation_value": ("bifurcation", np.array([bp.parameter for _, bp in bifs]),
                                  {"units": key_units(self.parameter)}),
            "bifurcation_type": ("bifurcation", np.array([bp.type for _, bp in bifs], dtype=str)),
            "bifurcation_multiplier_real": ("bifurcation", np.array([bp.multiplier.real for _, bp in bifs])),
            "bifurcation_multiplier_imag": ("bifurcation", np.array([bp.multiplier.imag for _, bp in bifs])),
            "bifurcation_smooth": ("bifurcation", np.array([bp.smooth for _, bp in bifs], dtype=bool)),
            "bifurcation_branch": ("bifurcation", np.array([b for b, _ in bifs], dtype=np.int64)),
            "bifurcation_index": ("bifurcation", np.array([bp.index for _, bp in bifs], dtype=np.int64)),
        }
        coords: dict[str, Any] = {"mesh": list(self.meshes), "strobe": np.arange(kmax), "leading": np.arange(LEADING)}
        if self.parameter == "speed_rpm":
            coords.update(speed_coordinates(values, self.mesh_hz_per_rpm, self.paper_rpm_per_unit, dim="point"))
        return describe(xr.Dataset(data, coords=coords, attrs={
            "gear_set": self.gear_set, "parameter": self.parameter, "parameter_units": key_units(self.parameter),
            "stop": ",".join(br.branch.stop for br in flat)}), f"continued orbit branch of {self.gear_set} in {self.parameter}")

    def _flatten(self) -> list[GearBranch]:
        out = [self]
        for c in self.children:
            out += c._flatten()
        return out

    def plot(self, mesh: str | None = None):
        """max abs(mu) and the stroboscopic deflection of ``mesh`` along the branch, stable solid,
        unstable dashed, bifurcation points marked (plots.orbits.plot_branch)."""
        from ...plots.orbits import plot_branch

        return plot_branch(self, mesh)

    def plot_over(self, diagram: BifurcationResult):
        """This branch (and its children) drawn over a brute-force bifurcation diagram of the same
        set and mesh (plots.orbits.plot_bifurcation_branches)."""
        from ...plots.orbits import plot_bifurcation_branches

        return plot_bifurcation_branches(diagram, self)


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _result(gs: GearSet, gmap: GearMap, branch: Branch, children: tuple[GearBranch, ...] = (),
            notes: tuple[str, ...] = ()) -> GearBranch:
    k = branch.periods
    defl = np.array([gmap.strobe_deflections(p.state, p.parameter, k) for p in branch.points])
    bdefl = tuple(gmap.strobe_deflections(b.state, b.parameter, k) for b in branch.bifurcations)
    meshes = tuple(m.name for m in gs.meshes)
    return GearBranch(gs.name, gmap.parameter.name, gmap.parameter.unit, branch, meshes, defl, bdefl,
                      mesh_hz_per_rpm(gs), gs.options.nondim_speed_rpm, children, notes)


def check_ends(start: float, end: float) -> tuple[float, float]:
    """The ends of a branch as floats; OptionsError unless both are finite numbers and differ."""
    for key, v in (("start", start), ("end", end)):
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
            raise OptionsError(f"branch {key} = {v!r}: a finite number")
    if start == end:
        raise OptionsError(f"branch end = {end!r}: must differ from start")
    return float(start), float(end)


def continue_branch(gs: GearSet, parameter: str, start: float, end: float,
                    options: BranchOptions = BranchOptions()) -> GearBranch:
    """The branch of period-k orbits of a gear set in one parameter (module docstring).

    Parameters
    ----------
    gs : GearSet
        The set (at its speed when the parameter is not the speed).
    parameter : str
        "speed" [r/min], "damping_scale" (every damping ratio times s), "floating.MEMBER" (w of
        a member or group) or any --set key.
    start, end : float
        The parameter's first and last value, in its unit; the first orbit is shot at start
        after a settled run.
    options : BranchOptions
        k, branch switching, the settle and the machinery's settings.

    Returns
    -------
    GearBranch
        The branch with its bifurcation points and (with switch) the period-2k branches.
    """
    start, end = check_ends(start, end)
    gmap = GearMap(gs, gear_parameter(parameter), float(start), options.solver)
    first = orbit_of(gmap, float(start), options.periods, settle_periods=options.settle_periods,
                     options=options.shooting)
    branch = continue_orbit(gmap, first.orbit, float(end), options.continuation)
    return _with_children(gs, gmap, branch, float(end), options)


def _with_children(gs: GearSet, gmap: GearMap, branch: Branch, end: float, options: BranchOptions) -> GearBranch:
    children, notes = [], []
    if options.switch:
        for b in branch.bifurcations:
            if b.type != "period-doubling" or 2 * b.periods > MAX_PERIOD:
                continue
            try:
                child = switch_period_doubling(gmap, b, end, options.continuation)
            except OrbitError as exc:  # e.g. the period-2k branch leaves the other way
                notes.append(f"period doubling at {b.parameter:.6g}: {exc}")
                continue
            children.append(_with_children(gs, gmap, child, end, options))
    return _result(gs, gmap, branch, tuple(children), tuple(notes))
