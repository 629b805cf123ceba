"""Figures of the nonlinear-dynamics analyses (bifurcation diagrams, sweep maps). Return Figures."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from .style import CLASS_CMAP, cell_bounds, class_band, class_legend, lsc_axis, lsc_colorbar, lsc_norm, quantity_label

if TYPE_CHECKING:  # pragma: no cover
    from ..analysis.bifurcation import BifurcationResult


def speed_axis_top(ax, ds) -> None:
    """A second x axis over an input-speed axis: the mesh frequency in Hz for every set (when the
    dataset carries it); for the seed paper's preset its ticks are at the paper's non-dimensional
    mesh frequency, each labelled with both values (w_mesh over Hz)."""
    speeds = ds.speed_rpm.values
    if "mesh_frequency_Hz" not in ds.coords or speeds[-1] <= 0:
        return
    hz = float(ds.mesh_frequency_Hz.values[-1] / speeds[-1])
    if "mesh_frequency_nondim" in ds.coords:
        c = float(ds.mesh_frequency_nondim.values[-1] / speeds[-1])
        top = ax.secondary_xaxis("top", functions=(lambda n, c=c: n * c, lambda w, c=c: w / c))
        top.xaxis.set_major_formatter(FuncFormatter(lambda w, _, r=hz / c: f"{w:g}\n{w * r:.0f}"))
        top.set_xlabel(f"paper's non-dimensional mesh frequency w_mesh = n / {1 / c:.1f} (above), mesh frequency [Hz] "
                       "(below)", fontsize=8)
    else:
        top = ax.secondary_xaxis("top", functions=(lambda n, k=hz: n * k, lambda f, k=hz: f / k))
        top.set_xlabel("mesh frequency [Hz]", fontsize=8)
    top.tick_params(labelsize=7)


def plot_bifurcation(result: BifurcationResult) -> Figure:
    """Stroboscopic points of the mesh deflection against speed (up and down sweeps), the motion
    class as a band under the diagram, the maximum LSC of each mesh type beside it, and the mesh
    frequency (or, for the seed paper's preset, its non-dimensional one) as a second axis."""
    ds = result.dataset
    speeds = ds.speed_rpm.values
    fig = plt.figure(figsize=(11, 6.5))
    gsp = fig.add_gridspec(2, 2, height_ratios=[5, 1], width_ratios=[3, 1.4], hspace=0.08, wspace=0.28)
    ax = fig.add_subplot(gsp[0, 0])
    band = fig.add_subplot(gsp[1, 0], sharex=ax)
    side = fig.add_subplot(gsp[:, 1])
    styles: dict[str, dict[str, Any]] = {"up": dict(color="C0", marker=".", s=2),
                                         "down": dict(color="C3", marker="x", s=4, linewidths=0.5)}
    for br in ds.branch.values:
        d = ds.delta.sel(branch=br).values * 1e6
        ax.scatter(np.repeat(speeds, d.shape[1]), d.ravel(), label=f"sweep {br}", **styles[str(br)])
    ax.set_ylabel(f"delta_{ds.attrs['mesh']} at t = kT [um]")
    ax.legend(loc="upper left", fontsize=8, markerscale=3)
    ax.grid(alpha=0.3)
    plt.setp(ax.get_xticklabels(), visible=False)
    speed_axis_top(ax, ds)
    class_band(band, speeds, ds.motion_class.values, [str(b) for b in ds.branch.values])
    band.set_xlabel("input speed [r/min]")
    band.legend(handles=class_legend(), ncol=4, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.9))
    for k, kind in enumerate(ds.kind.values):
        for br, ls in zip(ds.branch.values, ("-", "--"), strict=False):
            side.plot(ds.lsc_max.sel(branch=br, kind=kind).values, speeds, ls, color=f"C{k}",
                      label=f"{kind} ({br})", lw=1)
    side.set_xlabel("max LSC [-]")
    side.set_ylabel("input speed [r/min]")
    side.legend(fontsize=7)
    side.grid(alpha=0.3)
    lsc_axis(side, ds.lsc_max.values, axis="x")
    fig.suptitle("Bifurcation diagram (stroboscopic at the excitation period)")
    fig.subplots_adjust(bottom=0.17)
    return fig


def axis_label(ds, axis: str) -> str:
    """A sweep axis with its unit: the CF ``units`` of its coordinate ("1" reads [-]; the floating
    coefficients are non-dimensional)."""
    unit = str(ds[axis].attrs.get("units", "1" if axis.startswith("floating") else ""))
    return quantity_label(axis, unit)


def plot_sweep_maps(ds, axis: str) -> Figure:
    """Maps over (speed, one parameter) of the motion class and the maximum LSC of each mesh type."""
    kinds = [str(k) for k in ds.kind.values]
    fig, axes = plt.subplots(1, 1 + len(kinds), figsize=(3.6 * (1 + len(kinds)), 3.8), squeeze=False)
    speeds = ds.speed_rpm.values
    vals = ds[axis].values
    labels = [f"{v:g}" if isinstance(v, (int, float, np.floating)) else str(v) for v in vals]
    codes = ds.motion_class.transpose(axis, "speed_rpm").values.astype(float)
    ax = axes[0, 0]
    class_band(ax, speeds, codes, labels)
    ax.set_ylabel(axis_label(ds, axis))
    ax.set_xlabel("input speed [r/min]")
    ax.set_title("motion class")
    ax.legend(handles=class_legend(), fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    left, right = cell_bounds(speeds)
    rows = np.arange(vals.size + 1) - 0.5
    for k, kind in enumerate(kinds):
        a = axes[0, 1 + k]
        z = ds.lsc_max.sel(kind=kind).transpose(axis, "speed_rpm").values
        norm = lsc_norm(z)
        for i in range(speeds.size):  # one cell per speed (style.cell_bounds): no colour where no speed was run
            a.pcolormesh([left[i], right[i]], rows, z[:, i : i + 1], cmap="viridis", norm=norm)
        a.set_xlim(left[0], right[-1])
        a.set_ylim(rows[0], rows[-1])
        a.set_yticks(np.arange(vals.size), labels)
        a.set_ylabel(axis_label(ds, axis))
        a.set_title(f"max LSC {kind}")
        a.set_xlabel("input speed [r/min]")
        lsc_colorbar(fig, ScalarMappable(norm=norm, cmap="viridis"), a)
    fig.tight_layout()
    return fig


__all__ = ["CLASS_CMAP", "axis_label", "plot_bifurcation", "plot_sweep_maps", "speed_axis_top"]
