"""Parametric instability of the linear time-periodic gear model: the Floquet chart over speed x v.

The linear model of a set (``linear_model``): backlash 0 on every mesh, so g(delta) = delta
(both flanks in contact at all times), no errors and no transmission error (they force the
motion but do not change its stability). Its equations are homogeneous and periodic,

    M q'' + (C + G) q' + (K_s + K_spin + sum_j k_j(t) r_j r_j^T) q = 0,
    k_j(t) = k_m,j (1 + v cos(w_m t + gamma_j))                  (seed Eq. 3, harmonic model),

a mesh with a stiffness model (iso6336, energy, table) entering with the model's mean k_m,j (its
waveform's shape and the phase of its first harmonic are not kept: the chart's v is the axis),

with one period, the mesh period T_m = 2 pi / w_m (every mesh of a planetary train, simple or
compound, has the same tooth-passing frequency). Its monodromy matrix does not depend on the
state, so one variational integration over T_m per grid point gives all its multipliers
(analysis.orbits.chart.linear_chart, transverse to the free rotation). The chart's axes are the
input speed [r/min] and the fluctuation v of every mesh (meshes.*.fluctuation); the damping may
be scaled (``damping_scale``: 0 is the undamped model of Lin & Parker 2002).

Where the instability regions are (Nayfeh & Mook, Nonlinear Oscillations, 1979, Sec. 5.4;
for planetary sets Lin & Parker, J. Sound Vib. 249 (2002) 129-145): with f_i the natural
frequencies of the mean system M q'' + G q' + K q = 0 at the speed (analysis.modal),

    principal regions     k f_mesh = 2 f_i           (a real multiplier through -1 for k odd, +1 for k even)
    combination regions   k f_mesh = f_i + f_j       (a complex pair leaves the unit circle)
                          k f_mesh = |f_i - f_j|     (in gyroscopic systems, modes of opposite Krein sign)

Their widths grow as v^k from v = 0 in the undamped model; damping lifts them off the v = 0 axis
(the first principal region of the damped Mathieu equation needs v > 4 zeta).

Labels. At every unstable grid point the eigenvector x of the dominant multiplier is expanded in
the eigenvectors u_r of the mean system (state space, undamped, gyroscopic; the free rotation
spanned by [phi; 0], [0; phi]): x = sum_r c_r u_r, and mode i's share is its energy
sum |c_r|^2 u_r^H diag(K, M) u_r over its pair (+- i w_i) divided by the total. Among the three
modes of largest share, a real dominant multiplier is labelled by the principal relations
k f_mesh = 2 f_i with k of its parity ((-1)^k = sign of mu), a complex one by the combination
relations k f_mesh = f_i +- f_j, that hold to ``match`` (5 %) of f_mesh; of those, the one whose
modes have the largest share (then the lowest k). A point no relation fits stays unlabelled.
Unstable points of one label within three speed steps of each other in adjacent v rows (two in
one row) form one ``Tongue`` (its centre moves with v); its predicted speed solves k c n = 2 f_i(n) (or
f_i(n) +- f_j(n)), c the mesh frequency per r/min, with f_i at that speed (gyroscopic terms
included), by fixed-point iteration.

State. The kernel's contact test needs delta_j != 0 (at delta = 0 exactly it takes the dead-zone
side); the integration starts from the static state, where every loaded mesh is compressed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.ndimage
import xarray as xr

from ...assembly import assemble
from ...errors import OptionsError
from ...limits import check_speeds_rpm
from ...linalg import single_thread, state_matrix
from ...model import GearSet
from ...simulation import SolverOptions
from ..conventions import describe, flag_attrs
from ..modal import modal, natural_frequencies
from ..results import Result, read_netcdf
from .base import OrbitError
from .chart import KINDS, StabilityChart, linear_chart
from .gear import GearMap, gear_parameter, mesh_hz_per_rpm, scaled_damping, speed_coordinates

TONGUE_KINDS = ("principal", "sum", "difference")
CANDIDATES = 3  # modes of largest share tried for a label
GROW = np.ones((1, 3), dtype=bool)  # a labelled point widened by one speed step either side before the regions
# are taken (8-connected): points of one label within three speed steps in adjacent v rows (or two in one row) join


@dataclass(frozen=True)
class ChartOptions:
    """Settings of the parametric-instability chart.

    Parameters
    ----------
    damping_scale : float
        Factor on every damping ratio (0: undamped, as Lin & Parker 2002).
    tolerance : float
        A point is unstable when max abs(mu) > 1 + tolerance per mesh period (1e-4: the undamped
        chart otherwise fills with hair-thin regions of high order that any damping removes).
    max_order : int
        The largest k tried for a label.
    match : float
        The relative mismatch abs(k f_mesh - (2 f_i or f_i +- f_j)) / f_mesh a label may have (the
        regions' centres move with v, by 2.4 % for k = 2 at v = 0.3 on the seed's set).
    solver : SolverOptions
        The grid (steps per mesh period); the errors are off.
    """

    damping_scale: float = 1.0
    tolerance: float = 1e-4
    max_order: int = 4
    match: float = 0.05
    solver: SolverOptions = SolverOptions(with_errors=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.damping_scale, (int, float)) and math.isfinite(self.damping_scale)
                and self.damping_scale >= 0):
            raise OptionsError(f"chart.damping_scale = {self.damping_scale!r}: a number >= 0")
        if not (isinstance(self.tolerance, (int, float)) and 0 < self.tolerance < 1):
            raise OptionsError(f"chart.tolerance = {self.tolerance!r}: a number between 0 and 1")
        if not isinstance(self.max_order, int) or isinstance(self.max_order, bool) or not 1 <= self.max_order <= 16:
            raise OptionsError(f"chart.max_order = {self.max_order!r}: a whole number from 1 to 16")
        if not (isinstance(self.match, (int, float)) and 0 < self.match < 0.5):
            raise OptionsError(f"chart.match = {self.match!r}: a number between 0 and 0.5")


@dataclass(frozen=True)
class Tongue:
    """One labelled instability region of the chart.

    kind: "principal", "sum" or "difference"; order: k; modes: indices into the natural
    frequencies (analysis.modal, 0 = the free rotation), one or two; frequencies_Hz and
    families of those modes at the representative point's speed; speed_rpm, fluctuation,
    max_abs_multiplier, multiplier: the region's point of largest |mu|; share: the energy share
    of the labelled modes in its eigenvector; onset_fluctuation: the lowest v at which the
    region is unstable on the grid, onset_speeds_rpm: its unstable speeds there (first, last);
    predicted_speed_rpm: where k f_mesh = 2 f_i (or f_i +- f_j) (module docstring); points:
    grid points in the region."""

    kind: str
    order: int
    modes: tuple[int, ...]
    frequencies_Hz: tuple[float, ...]
    families: tuple[str, ...]
    speed_rpm: float
    fluctuation: float
    max_abs_multiplier: float
    multiplier: complex
    share: float
    onset_fluctuation: float
    onset_speeds_rpm: tuple[float, float]
    predicted_speed_rpm: float
    points: int

    @property
    def label(self) -> str:
        """E.g. "2 f1 (1198 Hz, rotational)", "2 f17 / 2 (4644 Hz, rotational)", "(f1 + f6) (1198 + 1885 Hz)"."""
        f = [f"{x:.0f}" for x in self.frequencies_Hz]
        div = f" / {self.order}" if self.order > 1 else ""
        if self.kind == "principal":
            return f"2 f{self.modes[0]}{div} ({f[0]} Hz, {self.families[0]})"
        sign = "+" if self.kind == "sum" else "-"
        return f"(f{self.modes[0]} {sign} f{self.modes[1]}){div} ({f[0]} {sign} {f[1]} Hz)"

    def to_dict(self) -> dict[str, Any]:
        return {"label": self.label, "kind": self.kind, "order": self.order, "modes": list(self.modes),
                "frequencies_Hz": list(self.frequencies_Hz), "families": list(self.families),
                "onset_fluctuation": self.onset_fluctuation, "onset_speeds_rpm": list(self.onset_speeds_rpm),
                "predicted_speed_rpm": self.predicted_speed_rpm, "speed_rpm": self.speed_rpm,
                "fluctuation": self.fluctuation, "max_abs_multiplier": self.max_abs_multiplier,
                "multiplier": [self.multiplier.real, self.multiplier.imag], "share": self.share,
                "points": self.points}


@dataclass(frozen=True)
class ParametricChart(Result):
    """The Floquet chart of the linear model over speed x fluctuation v.

    Parameters
    ----------
    gear_set : str
        The set's name.
    speeds_rpm : numpy.ndarray
        (S,) input speeds [r/min].
    fluctuations : numpy.ndarray
        (V,) mesh stiffness fluctuations v.
    max_abs : numpy.ndarray
        (V, S) largest transverse abs(mu) over one mesh period.
    kind : numpy.ndarray
        (V, S) index into analysis.orbits.chart.KINDS of the dominant multiplier (0 stable).
    region : numpy.ndarray
        (V, S) the tongue index + 1 of every unstable point (0 stable, -1 unstable but no
        relation fits).
    tongues : tuple of Tongue
        The labelled regions, by onset speed.
    damping_scale : float
        The factor on every damping ratio the chart was computed with.
    tolerance : float
        max abs(mu) - 1 above which a point is unstable.
    mesh_hz_per_rpm : float
        The mesh frequency [Hz] per r/min.
    paper_rpm_per_unit : float or None
        r/min per unit of the seed paper's non-dimensional mesh frequency (its preset only).
    natural_frequencies_Hz : numpy.ndarray
        Natural frequencies [Hz] of the mean system at the first speed (0 for the free rotation).
    """

    gear_set: str
    speeds_rpm: np.ndarray
    fluctuations: np.ndarray
    max_abs: np.ndarray
    kind: np.ndarray
    region: np.ndarray
    tongues: tuple[Tongue, ...]
    damping_scale: float
    tolerance: float
    mesh_hz_per_rpm: float
    paper_rpm_per_unit: float | None = None
    natural_frequencies_Hz: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def major(self, count: int = 12) -> list[Tongue]:
        """The ``count`` largest regions (grid points, then max abs(mu)), by onset speed."""
        big = sorted(self.tongues, key=lambda t: (-t.points, -t.max_abs_multiplier))[:count]
        return sorted(big, key=lambda t: t.onset_speeds_rpm[0])

    def to_dict(self) -> dict[str, Any]:
        return {"damping_scale": self.damping_scale, "speeds": int(self.speeds_rpm.size),
                "fluctuations": [float(v) for v in self.fluctuations],
                "unstable_fraction": float(np.mean(self.kind != 0)),
                "tongues": [t.to_dict() for t in self.tongues]}

    def to_dataset(self) -> xr.Dataset:
        """max_abs_multiplier, kind (codes of KINDS), region (fluctuation, speed_rpm); per tongue:
        label, kind, order, modes ("i" or "i+j"), predicted_speed, onset_fluctuation, onset
        speeds, representative point; natural_frequency (mode) of the mean system at the
        first speed [Hz]."""
        t = self.tongues
        ds = xr.Dataset(
            {"max_abs_multiplier": (("fluctuation", "speed_rpm"), self.max_abs),
             "kind": (("fluctuation", "speed_rpm"), self.kind, {"codes": ",".join(KINDS), "units": "1",
                                                                "long_name": "kind of the largest multiplier",
                                                                **flag_attrs(KINDS, self.kind.dtype)}),
             "region": (("fluctuation", "speed_rpm"), self.region),
             "tongue_label": ("tongue", np.array([x.label for x in t], dtype=str)),
             "tongue_kind": ("tongue", np.array([x.kind for x in t], dtype=str)),
             "tongue_order": ("tongue", np.array([x.order for x in t], dtype=np.int64)),
             "tongue_modes": ("tongue", np.array(["+".join(str(m) for m in x.modes) for x in t], dtype=str)),
             "tongue_predicted_speed_rpm": ("tongue", np.array([x.predicted_speed_rpm for x in t])),
             "tongue_onset_fluctuation": ("tongue", np.array([x.onset_fluctuation for x in t])),
             "tongue_onset_speed_first_rpm": ("tongue", np.array([x.onset_speeds_rpm[0] for x in t])),
             "tongue_onset_speed_last_rpm": ("tongue", np.array([x.onset_speeds_rpm[1] for x in t])),
             "tongue_speed_rpm": ("tongue", np.array([x.speed_rpm for x in t])),
             "tongue_fluctuation": ("tongue", np.array([x.fluctuation for x in t])),
             "tongue_max_abs_multiplier": ("tongue", np.array([x.max_abs_multiplier for x in t])),
             "natural_frequency": ("mode", self.natural_frequencies_Hz)},
            coords={"fluctuation": self.fluctuations, "speed_rpm": self.speeds_rpm, "tongue": np.arange(len(t)),
                    **speed_coordinates(self.speeds_rpm, self.mesh_hz_per_rpm, self.paper_rpm_per_unit)},
            attrs={"gear_set": self.gear_set, "damping_scale": self.damping_scale, "tolerance": self.tolerance,
                   "model": "linear: backlash 0, no errors (analysis.orbits.parametric)"},
        )
        return describe(ds, f"parametric-instability chart of {self.gear_set}")

    @classmethod
    def from_netcdf(cls, path) -> ParametricChart:
        """The chart's grid and regions (tongue details beyond the dataset's are not kept)."""
        ds = read_netcdf(path, "parametric stability chart", ("fluctuation", "max_abs_multiplier", "region"),
                         ("gear_set", "damping_scale", "tolerance"))
        sp = ds.speed_rpm.values
        nd = ds.get("mesh_frequency_nondim")
        return cls(str(ds.attrs["gear_set"]), sp, ds.fluctuation.values, ds.max_abs_multiplier.values,
                   ds.kind.values, ds.region.values, (), float(ds.attrs["damping_scale"]),
                   float(ds.attrs["tolerance"]), float(ds.mesh_frequency_Hz.values[0] / sp[0]),
                   None if nd is None else float(sp[0] / nd.values[0]), ds.natural_frequency.values)

    def plot(self):
        """The chart with its regions labelled (plots.orbits.plot_parametric_chart)."""
        from ...plots.orbits import plot_parametric_chart

        return plot_parametric_chart(self)


def linear_model(gs: GearSet, fluctuation: float | None = None, damping_scale: float = 1.0) -> GearSet:
    """The set with backlash 0 and no errors (module docstring); ``fluctuation``: v of every
    mesh, a stiffness model replaced by the harmonic model of its mean; damping_scale: every
    damping ratio times it."""
    meshes = []
    means = None
    for j, m in enumerate(gs.meshes):
        changes: dict[str, Any] = {"backlash": 0.0, "circumferential_backlash": None, "te_amplitude": 0.0}
        if fluctuation is not None:
            if not isinstance(m.stiffness, (int, float)):
                if means is None:
                    means = assemble(gs).meshes.stiffness  # the mean of every mesh's model [N/m]
                changes["stiffness"] = float(means[j])
            changes["fluctuation"] = float(fluctuation)
        meshes.append(dataclasses.replace(m, **changes))
    return scaled_damping(gs.replace(meshes=tuple(meshes), errors=()), damping_scale)


def _modal_basis(model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvectors of the undamped gyroscopic mean system (2n, 2n) with the free rotation's
    pair replaced by [phi; 0], [0; phi]; their frequencies [Hz] (0 for those) and energies."""
    n = model.n
    a = state_matrix(model.K, model.G, model.mass)
    with single_thread():
        lam, u = np.linalg.eig(a)
    r = model.rigid_modes.shape[1]
    order = np.argsort(np.abs(lam), kind="stable")
    elastic = order[2 * r :]
    phi = model.rigid_modes
    basis = np.zeros((2 * n, 2 * n), dtype=complex)
    basis[:n, :r] = phi
    basis[n:, r : 2 * r] = phi
    basis[:, 2 * r :] = u[:, elastic]
    freqs = np.concatenate([np.zeros(2 * r), np.abs(lam[elastic].imag) / (2 * math.pi)])
    e = np.zeros((2 * n, 2 * n))
    e[:n, :n] = model.K
    e[n:, n:] = np.diag(model.mass)
    energy = np.real(np.einsum("ij,ik,kj->j", basis.conj(), e, basis))
    return basis, freqs, energy


def _shares(x: np.ndarray, basis: np.ndarray, freqs: np.ndarray, energy: np.ndarray,
            natural: np.ndarray) -> dict[int, float]:
    """Energy share of every elastic mode (index into ``natural``) in the state x."""
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    en = np.abs(c) ** 2 * energy
    out: dict[int, float] = {}
    for k in np.flatnonzero(freqs > 0):
        i = int(np.argmin(np.abs(natural - freqs[k])))
        out[i] = out.get(i, 0.0) + float(en[k])
    total = sum(out.values())
    return {i: v / total for i, v in out.items()} if total > 0 else out


def _label(mu: complex, shares: dict[int, float], natural: np.ndarray, f_mesh: float, max_order: int,
           match: float) -> tuple[str, int, tuple[int, ...], float] | None:
    """(kind, order, modes, share) of an unstable point, or None when no relation fits (module
    docstring): among the CANDIDATES modes of largest share, the relations k f_mesh = 2 f_i (a
    real multiplier, k of its parity) or f_i +- f_j (complex) that hold to ``match`` of f_mesh,
    the one of largest share."""
    top = sorted(shares, key=lambda i: -shares[i])[:CANDIDATES]
    found: list[tuple[float, str, int, tuple[int, ...]]] = []
    if mu.imag == 0.0:
        parity = 1 if mu.real < 0 else 0  # real-: k odd, real+: k even
        for i in top:
            for k in range(1, max_order + 1):
                if k % 2 == parity and abs(k * f_mesh - 2.0 * natural[i]) <= match * f_mesh:
                    found.append((shares[i], "principal", k, (i,)))
    else:
        for n, i in enumerate(top):
            for j in top[n + 1 :]:
                a, b = sorted((i, j))
                for kind, f in (("sum", natural[a] + natural[b]), ("difference", abs(natural[a] - natural[b]))):
                    for k in range(1, max_order + 1):
                        if abs(k * f_mesh - f) <= match * f_mesh:
                            found.append((shares[a] + shares[b], kind, k, (a, b)))
    if not found:
        return None
    share, kind, k, modes = max(found, key=lambda c: (c[0], -c[2]))
    return kind, k, modes, share


def _predicted(gs_lin: GearSet, kind: str, order: int, modes: tuple[int, ...], speed: float, c: float) -> float:
    """The speed n with order c n = 2 f_i(n) (or f_i(n) +- f_j(n)) by fixed-point iteration."""
    n = speed
    for _ in range(4):
        f = natural_frequencies(assemble(gs_lin.with_speed(n)))[0]
        target = 2.0 * f[modes[0]] if kind == "principal" else (
            f[modes[0]] + f[modes[1]] if kind == "sum" else abs(f[modes[0]] - f[modes[1]]))
        n_new = target / (order * c)
        if abs(n_new - n) < 1e-6 * n:
            return float(n_new)
        n = n_new
    return float(n)


def check_fluctuations(fluctuations: Sequence[float] | np.ndarray) -> np.ndarray:
    """The fluctuation axis of a chart as an array; OptionsError unless strictly increasing in [0, 1)."""
    vs = np.asarray(fluctuations, dtype=float).reshape(-1)
    if vs.size == 0 or not np.all(np.isfinite(vs)) or np.any(vs < 0) or np.any(vs >= 1) or np.any(np.diff(vs) <= 0):
        raise OptionsError("fluctuations: strictly increasing values v with 0 <= v < 1")
    return vs


def parametric_chart(gs: GearSet, speeds_rpm: Sequence[float] | np.ndarray, fluctuations: Sequence[float] | np.ndarray,
                     options: ChartOptions = ChartOptions()) -> ParametricChart:
    """The Floquet chart of the linear model over speed x fluctuation, with labelled regions.

    Parameters
    ----------
    gs : GearSet
        The set; its linear model (linear_model: backlash 0, no errors) is charted, every mesh
        with the harmonic stiffness: its number, or the mean of its stiffness model.
    speeds_rpm : sequence of float
        Strictly increasing input speeds [r/min], > 0.
    fluctuations : sequence of float
        Strictly increasing fluctuations v of every mesh, 0 <= v < 1.
    options : ChartOptions
        Damping scale, instability tolerance, the labels' order and match, the grid.

    Returns
    -------
    ParametricChart
        max abs(mu) and kind at every point, the regions and their labels (modes, k, predicted
        speed) (module docstring).
    """
    speeds = check_speeds_rpm(speeds_rpm, "speeds", positive=True, increasing=True)
    vs = check_fluctuations(fluctuations)
    maps: dict[float, GearMap] = {}

    def make_map(speed: float, v: float) -> tuple[GearMap, float]:
        if v not in maps:
            maps[v] = GearMap(linear_model(gs, v, options.damping_scale), gear_parameter("speed"), float(speeds[0]),
                              options.solver)
            if maps[v].mesh_periods != 1:
                raise OrbitError(f"{gs.name}: the linear model's excitation period is {maps[v].mesh_periods} mesh "
                                 "periods; the chart needs every mesh at one mesh frequency")
        return maps[v], speed

    first, _ = make_map(float(speeds[0]), float(vs[0]))
    state = first.static_state(float(speeds[0]))
    chart = linear_chart(make_map, speeds, vs, ("speed_rpm", "fluctuation"), state, 1, options.tolerance, vectors=True)
    return _labelled(gs, chart, maps, options)


def _labelled(gs: GearSet, chart: StabilityChart, maps: dict[float, GearMap], options: ChartOptions) -> ParametricChart:
    c = mesh_hz_per_rpm(gs)
    speeds, vs = chart.xs, chart.ys
    labels: dict[tuple[int, int], tuple[str, int, tuple[int, ...], float]] = {}  # unlabelled points left out
    bases: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    mu_dom: dict[tuple[int, int], complex] = {}
    for i, j in zip(*np.nonzero(chart.kind), strict=True):
        v, n = float(vs[i]), float(speeds[j])
        if n not in bases:
            model = maps[v].model(n)
            bases[n] = (*_modal_basis(model), natural_frequencies(model)[0])
        basis, freqs, energy, natural = bases[n]
        assert chart.vectors is not None
        x = chart.vectors[i, j]
        assert chart.dominant is not None
        mu = complex(chart.dominant[i, j])
        mu_dom[(i, j)] = mu
        lab = _label(mu, _shares(x, basis, freqs, energy, natural), natural, c * n, options.max_order, options.match)
        if lab is not None:
            labels[(i, j)] = lab
    region = np.where(chart.kind != 0, -1, 0).astype(np.int64)
    tongues: list[Tongue] = []
    keys = sorted({(lab[0], lab[1], lab[2]) for lab in labels.values()})
    lin0 = linear_model(gs, None, options.damping_scale)
    pieces = []
    for key in keys:
        mask = np.zeros(chart.kind.shape, dtype=bool)
        for (i, j), lab in labels.items():
            if (lab[0], lab[1], lab[2]) == key:
                mask[i, j] = True
        comp, count = scipy.ndimage.label(scipy.ndimage.binary_dilation(mask, structure=GROW),
                                          structure=np.ones((3, 3), dtype=bool))
        comp = np.where(mask, comp, 0)
        for c_id in range(1, count + 1):
            if np.any(comp == c_id):
                pieces.append((key, comp == c_id))
    for key, mask in pieces:
        idx = np.argwhere(mask)
        i_best, j_best = max(map(tuple, idx), key=lambda ij: chart.max_abs[ij])
        rows = sorted({int(i) for i, _ in idx})
        onset = [int(j) for i, j in idx if i == rows[0]]
        n_best = float(speeds[j_best])
        model_modes = modal(lin0, n_best)
        fam = {k: m.family for m in model_modes.modes for k in m.indices}
        kind, order, modes = key
        share = labels[(int(i_best), int(j_best))][3]
        tongues.append(Tongue(
            kind, order, modes, tuple(float(model_modes.frequencies_Hz[m]) for m in modes),
            tuple(fam.get(m, "") for m in modes), n_best, float(vs[i_best]), float(chart.max_abs[i_best, j_best]),
            mu_dom[(int(i_best), int(j_best))], float(share), float(vs[rows[0]]),
            (float(speeds[min(onset)]), float(speeds[max(onset)])),
            _predicted(lin0, kind, order, modes, n_best, c), int(mask.sum())))
    order_ = sorted(range(len(tongues)), key=lambda k: (tongues[k].onset_speeds_rpm[0], tongues[k].onset_fluctuation))
    tongues = [tongues[k] for k in order_]
    for new, k in enumerate(order_):
        region[pieces[k][1]] = new + 1
    natural0 = natural_frequencies(maps[float(vs[0])].model(float(speeds[0])))[0]
    return ParametricChart(gs.name, speeds, vs, chart.max_abs, chart.kind, region, tuple(tongues),
                           float(options.damping_scale), float(options.tolerance), c, gs.options.nondim_speed_rpm, natural0)
