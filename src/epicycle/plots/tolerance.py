"""Figures of a tolerance study (analysis.tolerance): the K_gamma distribution of every mesh type
as a histogram and as a cumulative distribution, with its P95 (and confidence interval) and the
K_gamma of rating practice for the set's number of planets marked. Each returns a Figure."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .style import plain_ticks

if TYPE_CHECKING:  # pragma: no cover
    from ..analysis.tolerance import ToleranceResult

RATING_STYLES = ((0, (4, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)))


def _panels(result: ToleranceResult) -> tuple[Figure, list]:
    kinds = result.kinds
    cols = min(len(kinds), 4)
    rows = -(-len(kinds) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols + 0.6, 3.3 * rows + 0.9), squeeze=False)
    for ax in axes.flat[len(kinds):]:
        ax.set_visible(False)
    return fig, list(axes.flat[: len(kinds)])


def _marks(ax, result: ToleranceResult, stats: dict, legend: bool) -> None:
    """The sample's P95 with its interval, and the rating values, as vertical lines."""
    lo, hi = stats["p95_ci"]
    ax.axvspan(lo, hi, color="C3", alpha=0.15, lw=0)
    ax.axvline(stats["p95"], color="C3", lw=1.4, label=f"P95 {stats['p95']:.3f} [{lo:.3f}, {hi:.3f}]")
    for k, (src, v) in enumerate(result.rating().items()):
        ax.axvline(v, color="0.25", lw=1.0, ls=RATING_STYLES[k % len(RATING_STYLES)],
                   label=f"{v:.2f}: {src.split(' (')[0]}")
    ax.legend(fontsize=5.5, loc="lower right" if legend else "upper right")


def _title(result: ToleranceResult) -> str:
    ds = result.dataset
    how = (f"dynamic at {float(ds.attrs['speed_rpm']):g} r/min (largest LSC of the record)" if result.dynamic
           else "static, mean mesh stiffness")
    return (f"K_gamma of {ds.attrs['gear_set']} built to tolerances: {result.samples} samples, {how}, "
            f"N = {result.planets} planets")


def plot_histogram(result: ToleranceResult) -> Figure:
    """A histogram of K_gamma [-] per mesh type (probability density), its P95 with the 95 %
    bootstrap interval shaded, and the K_gamma of rating practice for the set's number of planets."""
    fig, axes = _panels(result)
    stats = result.statistics()
    for ax, kind in zip(axes, result.kinds, strict=True):
        x = result.dataset.k_gamma.sel(kind=kind).values
        x = x[np.isfinite(x)]
        if x.size:
            span = float(x.max() - x.min())
            ax.hist(x, bins=40 if span > 1e-9 else 1, density=span > 1e-9, color="C0", alpha=0.75)
        _marks(ax, result, stats[kind], legend=False)
        ax.set_xlabel(f"K_gamma of {kind} = N max F / sum F [-]")
        ax.set_ylabel("probability density [-]")
        ax.set_title(f"{kind}: mean {stats[kind]['mean']:.3f}, P99 {stats[kind]['p99']:.3f}", fontsize=9)
        ax.grid(alpha=0.3)
        plain_ticks(ax)
    fig.suptitle(_title(result), fontsize=9)
    fig.tight_layout()
    return fig


def plot_cumulative(result: ToleranceResult) -> Figure:
    """The empirical cumulative distribution of K_gamma [-] per mesh type (the share of gear boxes
    at or below each value), the 95 % level, the P95 with its interval and the rating values."""
    fig, axes = _panels(result)
    stats = result.statistics()
    for ax, kind in zip(axes, result.kinds, strict=True):
        x = np.sort(result.dataset.k_gamma.sel(kind=kind).values)
        x = x[np.isfinite(x)]
        ax.step(x, np.arange(1, x.size + 1) / max(x.size, 1), where="post", color="C0", lw=1.3)
        ax.axhline(0.95, color="0.5", lw=0.8, ls=":")
        _marks(ax, result, stats[kind], legend=True)
        ax.set_xlabel(f"K_gamma of {kind} [-]")
        ax.set_ylabel("share of samples at or below [-]")
        ax.set_ylim(0.0, 1.02)
        ax.grid(alpha=0.3)
        plain_ticks(ax)
    fig.suptitle(_title(result), fontsize=9)
    fig.tight_layout()
    return fig
