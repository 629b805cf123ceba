"""Figures of the periodic-orbit analyses (analysis.orbits): an orbit's multipliers and load
sharing, a continued branch, a branch over the brute-force bifurcation diagram, the
loss-of-stability boundary in (speed, damping scale) and the parametric-instability chart.
Every function returns a Figure; along a speed axis the mesh frequency in Hz is the second axis
(and the seed paper's non-dimensional one for its preset, plots.dynamics.speed_axis_top).
Branches: stable solid, unstable dashed, bifurcation points marked and labelled."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .dynamics import plot_bifurcation, speed_axis_top
from .style import lsc_axis, quantity_label

if TYPE_CHECKING:  # pragma: no cover
    from ..analysis.bifurcation import BifurcationResult
    from ..analysis.orbits.boundary import StabilityBoundary
    from ..analysis.orbits.branch import GearBranch
    from ..analysis.orbits.gear import GearOrbit
    from ..analysis.orbits.parametric import ParametricChart

MARKERS = {"fold": "o", "period-doubling": "s", "neimark-sacker": "^"}
SHORT = {"fold": "LP", "period-doubling": "PD", "neimark-sacker": "NS"}
BRANCH_COLOURS = ("k", "C2", "C4", "C5")


def _speed_axis(ax, speeds: np.ndarray, hz_per_rpm: float, paper_rpm_per_unit: float | None) -> None:
    """plots.dynamics.speed_axis_top from the mesh frequency per r/min (and the paper's scale)."""
    speeds = np.asarray(speeds, dtype=float)
    coords = {"speed_rpm": speeds, "mesh_frequency_Hz": ("speed_rpm", speeds * hz_per_rpm)}
    if paper_rpm_per_unit is not None:
        coords["mesh_frequency_nondim"] = ("speed_rpm", speeds / paper_rpm_per_unit)
    speed_axis_top(ax, xr.Dataset(coords=coords))


def plot_orbit(orbit: GearOrbit) -> Figure:
    """Left: the transverse Floquet multipliers in the complex plane with the unit circle;
    right: LSC of every mesh type along the orbit's k excitation periods."""
    fl = orbit.floquet
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1, 1.6]})
    t = np.linspace(0, 2 * np.pi, 361)
    a.plot(np.cos(t), np.sin(t), color="0.6", lw=0.8)
    mu = fl.multipliers
    a.scatter(mu.real, mu.imag, s=14, color="C3" if not fl.stable else "C0", zorder=3)
    lim = max(1.1, 1.05 * fl.max_abs)
    a.set_xlim(-lim, lim)
    a.set_ylim(-lim, lim)
    a.set_aspect("equal")
    a.axhline(0, color="0.85", lw=0.5)
    a.axvline(0, color="0.85", lw=0.5)
    a.set_xlabel("Re mu [-]")
    a.set_ylabel("Im mu [-]")
    a.set_title(f"{mu.size} multipliers, max |mu| = {fl.max_abs:.4g} ({'stable' if fl.stable else 'unstable'})",
                fontsize=9)
    hist = orbit.response.load_sharing().history
    per = orbit.response.dataset.time.values / (fl.period_s / orbit.orbit.periods)
    for kind in hist.kind.values:
        b.plot(per, hist.sel(kind=kind).values, lw=1, label=str(kind))
    b.set_xlabel("time [excitation periods]")
    b.set_ylabel("LSC = N max F / sum F [-]")
    lsc_axis(b, hist.values)
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    gs = orbit.gearset
    b.set_title(f"load sharing along the period-{orbit.orbit.periods} orbit", fontsize=9)
    fig.suptitle(f"{gs.name}: periodic orbit at {orbit.parameter} = {orbit.orbit.parameter:g} {orbit.unit}")
    fig.tight_layout()
    return fig


def _draw_segments(ax, branch: GearBranch, mesh: str | None, scale: float, colour: str, label: str) -> None:
    """Runs of equal stability of the deflection, solid stable, dashed unstable; every strobe
    point of a period-k branch."""
    for strobe in range(branch.periods):
        for n, (x, y, stable) in enumerate(branch.segments(mesh, strobe)):
            ax.plot(x, y * scale, "-" if stable else "--", color=colour, lw=1.3,
                    label=label if (strobe == 0 and n == 0) else None)


def _mark_bifurcations(ax, branch: GearBranch, mesh: str | None, scale: float, unit: str, y_of=None) -> None:
    j = branch.mesh_index(mesh)
    for k, b in enumerate(branch.branch.bifurcations):
        y = branch.bifurcation_deflections[k][0, j] * scale if y_of is None else y_of(b)
        ax.plot([b.parameter], [y], MARKERS[b.type], mfc="none" if not b.smooth else "C1", mec="C1", ms=8, mew=1.5)
        ax.annotate(f"{SHORT[b.type]} {b.parameter:.5g}{unit}", (b.parameter, y), textcoords="offset points",
                    xytext=(4, 6 + 9 * (k % 3)), fontsize=7, color="C1")
    for c in branch.children:
        _mark_bifurcations(ax, c, mesh, scale, unit, y_of)


def _legend_handles(branch: GearBranch) -> list[Line2D]:
    h = [Line2D([], [], color="k", ls="-", label="stable orbit"), Line2D([], [], color="k", ls="--", label="unstable")]
    kinds = {b.type for b in branch.all_bifurcations()}
    h += [Line2D([], [], ls="none", marker=MARKERS[t], mec="C1", mfc="C1", label=f"{SHORT[t]}: {t}") for t in sorted(kinds)]
    if any(not b.smooth for b in branch.all_bifurcations()):
        h.append(Line2D([], [], ls="none", marker="o", mec="C1", mfc="none", label="open: non-smooth (multiplier jumps)"))
    return h


def _flat(branch: GearBranch) -> list[GearBranch]:
    out = [branch]
    for c in branch.children:
        out += _flat(c)
    return out


def plot_branch(branch: GearBranch, mesh: str | None = None) -> Figure:
    """Top: max |mu| along the branch against the parameter (1 = the unit circle); bottom: the
    stroboscopic deflection of ``mesh`` (default the first) at t = kT; stable solid, unstable
    dashed, bifurcation points marked (filled: smooth crossing, open: a jump)."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 7), sharex=True, gridspec_kw={"height_ratios": [1, 1.3]})
    unit = f" {branch.unit}" if branch.unit and branch.unit != "1" else ""
    for n, br in enumerate(_flat(branch)):
        colour = BRANCH_COLOURS[n % len(BRANCH_COLOURS)]
        for x, y, stable in br.segments(mesh, quantity="max_abs_multiplier"):
            a.plot(x, y, "-" if stable else "--", color=colour, lw=1.3)
        _draw_segments(b, br, mesh, 1e6, colour, f"period-{br.periods}")
    _mark_bifurcations(a, branch, mesh, 1.0, unit, y_of=lambda bp: bp.floquet.max_abs)
    _mark_bifurcations(b, branch, mesh, 1e6, unit)
    a.axhline(1.0, color="C3", lw=0.8, ls=":")
    a.set_yscale("log")
    a.set_ylabel("max |mu| [-]")
    a.grid(alpha=0.3, which="both")
    a.legend(handles=_legend_handles(branch), fontsize=7, loc="best")
    name = branch.meshes[branch.mesh_index(mesh)]
    b.set_ylabel(f"delta_{name} at t = kT [um]")
    b.set_xlabel(quantity_label(branch.parameter, branch.unit or ""))
    b.grid(alpha=0.3)
    b.legend(fontsize=7)
    if branch.parameter == "speed_rpm":
        _speed_axis(a, np.sort(branch.values), branch.mesh_hz_per_rpm, branch.paper_rpm_per_unit)
    fig.suptitle(f"{branch.gear_set}: branch of periodic orbits in {branch.parameter}", y=0.995)
    fig.tight_layout()
    return fig


def plot_bifurcation_branches(diagram: BifurcationResult, branch: GearBranch) -> Figure:
    """The brute-force diagram (plots.dynamics.plot_bifurcation: up and down sweeps, class band,
    LSC) with the continued branch and its switched branches over it, in the diagram's mesh:
    stable solid, unstable dashed, bifurcation points marked and labelled."""
    if branch.parameter != "speed_rpm":
        from ..errors import OptionsError

        raise OptionsError(f"branch parameter {branch.parameter!r}: a bifurcation diagram is against the speed")
    fig = plot_bifurcation(diagram)
    ax = fig.axes[0]
    mesh = str(diagram.dataset.attrs["mesh"])
    for n, br in enumerate(_flat(branch)):
        _draw_segments(ax, br, mesh, 1e6, BRANCH_COLOURS[n % len(BRANCH_COLOURS)], f"continued, period-{br.periods}")
    _mark_bifurcations(ax, branch, mesh, 1e6, "")
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _legend_handles(branch), fontsize=7, loc="upper left", markerscale=1)
    ax.set_xlim(diagram.speeds_rpm[0], diagram.speeds_rpm[-1])
    return fig


def plot_boundary(boundary: StabilityBoundary) -> Figure:
    """s*(speed) for every floating value: the period-1 orbit is unstable below its curve;
    the marker gives the type of the loss (filled: smooth crossing, open: a jump or the orbit
    lost); the paper's 3201-5069 r/min band shaded for its preset."""
    fig, ax = plt.subplots(figsize=(10, 5.2))
    for n, w in enumerate(boundary.w_values):
        pts = boundary.curve(w)
        sp = np.array([p.speed_rpm for p in pts])
        s = np.array([np.nan if p.damping_scale is None else p.damping_scale for p in pts])
        colour = f"C{n}"
        ax.plot(sp, s, "-", color=colour, lw=1.2, label=f"w_all = {w:g}" if w is not None else "set's floating")
        for p in pts:
            if p.damping_scale is None or p.type is None:
                continue
            ax.plot([p.speed_rpm], [p.damping_scale], MARKERS[p.type], color=colour, ms=5,
                    mfc=colour if p.smooth else "none")
        low = [p for p in pts if p.damping_scale is None and p.stable_scale is not None]
        if low:
            ax.plot([p.speed_rpm for p in low], [float(p.stable_scale or 0.0) for p in low], "v", color=colour, ms=5,
                    mfc="none")
    if boundary.paper_rpm_per_unit is not None:
        ax.axvspan(3201, 5069, color="0.92", zorder=0, label="paper: avoid 3201-5069 r/min under floating")
    ax.axhline(1.0, color="0.4", lw=0.8, ls=":", label="the set's damping (s = 1)")
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="none", marker=MARKERS[t], color="0.3", label=t) for t in MARKERS]
    handles.append(Line2D([], [], ls="none", marker="o", mfc="none", color="0.3",
                          label="open: the multiplier jumps (a contact change) or the orbit ends"))
    handles.append(Line2D([], [], ls="none", marker="v", mfc="none", color="0.3", label="stable down to the lowest s tried"))
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.set_xlabel("input speed [r/min]")
    ax.set_ylabel("damping scale s* [-] (every damping ratio x s)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    sp_all = np.array(sorted({p.speed_rpm for p in boundary.points}))
    pad = max(0.02 * (sp_all[-1] - sp_all[0]), 50.0)
    ax.set_xlim(sp_all[0] - pad, sp_all[-1] + pad)
    _speed_axis(ax, sp_all, boundary.mesh_hz_per_rpm, boundary.paper_rpm_per_unit)
    ax.set_title(f"{boundary.gear_set}: the period-1 orbit is unstable below each curve", fontsize=10)
    fig.tight_layout()
    return fig


def plot_parametric_chart(chart: ParametricChart, labels: int = 12) -> Figure:
    """max |mu| over speed x fluctuation (unstable points coloured by log10(max |mu| - 1), stable
    ones white); the ``labels`` largest regions named above their onset (lowest v, where a region
    is narrowest), with their predicted speed marked at the bottom."""
    fig, ax = plt.subplots(figsize=(12, 6.2))
    sp, vs = chart.speeds_rpm, chart.fluctuations
    grow = np.where(chart.kind != 0, np.log10(np.maximum(chart.max_abs - 1.0, 1e-12)), np.nan)
    m = ax.pcolormesh(sp, vs, grow, shading="nearest", cmap="magma_r", vmin=np.log10(chart.tolerance), vmax=-1)
    fig.colorbar(m, ax=ax, label="log10(max |mu| - 1) [-], per mesh period")
    for n, t in enumerate(chart.major(labels)):
        colour = f"C{n % 10}"
        at = 0.5 * (t.onset_speeds_rpm[0] + t.onset_speeds_rpm[1])
        ax.annotate(t.label, (at, t.onset_fluctuation), fontsize=6.5, rotation=90, ha="center", va="bottom",
                    color=colour, xytext=(0, 4), textcoords="offset points",
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.75))
        ax.plot([t.predicted_speed_rpm], [vs[0]], "^", color=colour, ms=7, clip_on=False)
    ax.set_xlabel("input speed [r/min]")
    ax.set_ylabel("mesh stiffness fluctuation v [-]")
    ax.set_xlim(sp[0], sp[-1])
    ax.grid(alpha=0.2)
    _speed_axis(ax, sp, chart.mesh_hz_per_rpm, chart.paper_rpm_per_unit)
    ax.set_title(f"{chart.gear_set}: linear model (backlash 0, no errors), damping x {chart.damping_scale:g}, "
                 f"{len(chart.tongues)} instability regions\nthe {min(labels, len(chart.tongues))} largest labelled; "
                 "triangles: predicted speed (k f_mesh = 2 f_i or f_i +- f_j)", fontsize=9)
    fig.tight_layout()
    return fig


__all__ = ["plot_bifurcation_branches", "plot_boundary", "plot_branch", "plot_orbit", "plot_parametric_chart"]
