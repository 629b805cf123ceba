"""What every figure shares: the motion-class and mode-family colours, their legends, the one
class band, plain tick labels (``plain_ticks``: no offset notation such as "1e-12 + 1"), and the
one rule of every load-sharing (LSC) axis and colour scale: at least LSC_MIN_SPAN = 0.02 wide
(``lsc_axis``, ``lsc_norm``, ``lsc_colorbar``), so that the flat LSC of a symmetric set reads
0.99 ... 1.01 with readable labels instead of 0.9999999999990 ... 1.0000000000010.

The band shows the motion class of each speed as a cell centred on that speed; a cell reaches
half-way to the nearest neighbouring speed, and never more than BAND_CAP of the speed span on
either side, so that a few scattered speeds give narrow stripes, not a painted axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.patches import Patch
from matplotlib.ticker import ScalarFormatter

from ..analysis.classify import MotionClass

CLASS_COLOURS: dict[MotionClass, str] = {
    MotionClass.PERIOD_1: "#4c9f4c",
    MotionClass.PERIOD_K: "#2f6fb3",
    MotionClass.QUASI_PERIODIC: "#e0a030",
    MotionClass.CHAOTIC: "#c0392b",
    MotionClass.UNDETERMINED: "#9a9a9a",
}
CLASS_CMAP = ListedColormap([CLASS_COLOURS[c] for c in MotionClass])
BAND_CAP = 0.05
FAMILY_COLOURS: dict[str, str] = {  # Lin & Parker's mode families (analysis.modal.FAMILIES); not C0-C3 (mesh types)
    "rigid": "#bcbd22", "rotational": "#9467bd", "translational": "#8c564b", "planet": "#e377c2", "mixed": "#7f7f7f",
}


READABLE = {"speed_rpm": "input speed", "damping_scale": "damping scale", "floating.all": "floating w of every member"}


def quantity_label(name: str, unit: str) -> str:
    """An axis label a person reads: "input speed [r/min]" for speed_rpm, "floating w of s [-]" for
    floating.s, any other key as it is; unit "1" or "" reads [-]."""
    text = READABLE.get(name) or (f"floating w of {name[9:]}" if name.startswith("floating.") else name)
    return f"{text} [{'-' if unit in ('1', '') else unit}]"


def plain_ticks(*axes) -> None:
    """No offset or scientific notation on linear axes: a flat curve at 1 reads 1.000, not 1e-12 + 1."""
    for ax in axes:
        for name in ("x", "y"):
            scale = ax.get_xscale() if name == "x" else ax.get_yscale()
            if scale == "linear":
                try:
                    ax.ticklabel_format(axis=name, useOffset=False, style="plain")
                except AttributeError:  # a categorical or formatter-less axis
                    pass


LSC_MIN_SPAN = 0.02  # the smallest range of an LSC axis or colour scale [-]


def span_limits(values: np.ndarray, minimum_span: float = LSC_MIN_SPAN) -> tuple[float, float] | None:
    """(lo, hi) of the finite ``values``, widened about their middle to ``minimum_span`` when
    narrower (a constant LSC of 1 gives 0.99 to 1.01); None without a finite value."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return None
    lo, hi = float(v.min()), float(v.max())
    if hi - lo < minimum_span:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * minimum_span, mid + 0.5 * minimum_span
    return lo, hi


def lsc_axis(ax, values: np.ndarray, axis: str = "y", minimum_span: float = LSC_MIN_SPAN) -> None:
    """The rule of every LSC axis: plain ticks, and a range of at least ``minimum_span`` around
    the finite ``values`` (a flat LSC of a symmetric set sits mid-axis and reads 0.990 ... 1.010,
    not 1e-12 + 1). A wider spread keeps matplotlib's own limits."""
    limits = span_limits(values, minimum_span)
    v = np.asarray(values, dtype=float)
    spread = float(np.ptp(v[np.isfinite(v)])) if np.isfinite(v).any() else 0.0
    if limits is not None and spread < minimum_span:
        (ax.set_xlim if axis == "x" else ax.set_ylim)(*limits)
    plain_ticks(ax)


def lsc_norm(values: np.ndarray, minimum_span: float = LSC_MIN_SPAN) -> Normalize:
    """The colour scale of an LSC map: the values' range, at least ``minimum_span`` wide (so that
    1e-15 of noise on a symmetric set is one flat colour, not full contrast)."""
    limits = span_limits(values, minimum_span) or (1.0 - 0.5 * minimum_span, 1.0 + 0.5 * minimum_span)
    return Normalize(*limits)


def lsc_colorbar(fig, mappable, ax, label: str = "max LSC [-]"):
    """A colour bar of an LSC map with plain tick labels (no offset text)."""
    bar = fig.colorbar(mappable, ax=ax, label=label)
    bar.formatter = ScalarFormatter(useOffset=False)
    bar.formatter.set_scientific(False)
    bar.update_ticks()
    return bar


def class_legend() -> list[Patch]:
    """Legend handles of the motion classes."""
    return [Patch(color=CLASS_COLOURS[c], label=c.value) for c in MotionClass]


def cell_bounds(speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) edge of the cell of every speed (see module docstring)."""
    s = np.asarray(speeds, dtype=float)
    if s.size == 1:
        half = np.array([max(abs(s[0]) * BAND_CAP, 1.0)])
    else:
        gaps = np.diff(s)
        near = np.minimum(np.concatenate([[gaps[0]], gaps]), np.concatenate([gaps, [gaps[-1]]]))
        half = np.minimum(0.5 * near, BAND_CAP * (s[-1] - s[0]))
    return s - half, s + half


def class_band(ax, speeds: Sequence[float] | np.ndarray, codes: np.ndarray, labels: Sequence[str]) -> None:
    """Rows of motion-class cells (codes (rows, speeds), MotionClass codes; missing cells blank) on ``ax``."""
    codes = np.atleast_2d(np.asarray(codes, dtype=float))
    left, right = cell_bounds(np.asarray(speeds, dtype=float))
    for row in range(codes.shape[0]):
        for lo, hi, c in zip(left, right, codes[row], strict=True):
            if np.isfinite(c) and c >= 0:  # a missing cell (NaN, or the fill code -1) stays blank
                ax.axvspan(lo, hi, ymin=row / codes.shape[0], ymax=(row + 1) / codes.shape[0],
                           color=CLASS_CMAP(int(c)), lw=0)
    ax.set_ylim(0, 1)
    ax.set_yticks((np.arange(codes.shape[0]) + 0.5) / codes.shape[0], list(labels), fontsize=7)
    ax.set_xlim(left[0], right[-1])


STAMP_COLOUR = "#c0392b"


def stamp(fig, text: str) -> None:
    """Write ``text`` across the middle of ``fig`` as a large translucent red watermark, above
    everything drawn and hiding none of it (a quick run marked as such on every figure it makes)."""
    fig.text(0.5, 0.5, text, ha="center", va="center", fontsize=26, fontweight="bold", color=STAMP_COLOUR,
             alpha=0.25, rotation=20, zorder=100)
