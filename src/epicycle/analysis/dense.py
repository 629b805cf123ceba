"""Dense output of a recorded response: a mesh deflection and its rate between the saved samples.

The kernel saves the state s times per mesh period (SolverOptions.samples_per_mesh_period, 16 by
default): a phase portrait drawn through those points is a polygon. Between two saved samples
t_0, t_1 = t_0 + dt the motion is interpolated by cubic Hermite polynomials, the classical dense
output of a one-step method (Hairer, Norsett & Wanner, Solving ODEs I, II.6): the positions q
with their derivative v, the velocities v with their derivative a, the acceleration of the
equations of motion evaluated at the saved states (the kernel's right-hand side written with
NumPy, as analysis.reference does):

    M a = f - (K_support + K_spin) q - (C_support + G) v - sum_j (k_j(t) g(delta_j) + c_j delta_j') r_j

Then delta_j = r_j . q + e_j(t) and delta_j' = r_j . v + e_j'(t), the errors evaluated exactly at
the dense times. The interpolation error is O(dt^4) per interval (a mesh-frequency oscillation
sampled 16 times per period is drawn to about (2 pi / 16)^4 / 384 = 6e-5 of its amplitude); at a
contact change the acceleration has a kink and the error there is O(dt^2) locally. The record in
the dataset is never changed: dense output is for drawing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..assembly import error_terms, stiffness_terms
from ..errors import OptionsError
from ..kernel.equations import mesh_forces

if TYPE_CHECKING:  # pragma: no cover
    from .response import Response

MAX_DENSE = 64


def accelerations(resp: Response, index: np.ndarray) -> np.ndarray:
    """Accelerations (len(index), n) [m/s^2, rad/s^2] at the saved samples ``index`` of a record."""
    model = resp.model
    ds = resp.dataset
    t = ds.time.values[index]
    n = model.n
    q = ds.displacement.values[index].reshape(t.size, n)
    v = ds.velocity.values[index].reshape(t.size, n)
    mf = model.meshes
    e, ed = error_terms(model, t, resp.run.solver.with_errors)
    k = stiffness_terms(model, t)
    delta = q @ mf.rows.T + e
    rate = v @ mf.rows.T + ed
    f = mesh_forces(delta, rate, k, mf.damping, mf.backlash, model.gearset.options.mesh_damping == "contact")["f"]
    ks = model.K_support + model.K_spin
    cs = model.C_support + model.G
    force = model.force[None, :] - q @ ks.T - v @ cs.T - f @ mf.rows
    return force / model.mass[None, :]


def _hermite(y0, y1, d0, d1, dt, s):
    """Cubic Hermite between (y0, d0) at s = 0 and (y1, d1) at s = 1, s in [0, 1) (broadcast)."""
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * y0 + h10 * dt * d0 + h01 * y1 + h11 * dt * d1


def dense_mesh(resp: Response, mesh: str, factor: int = 8, start: int = 0,
               stop: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time [s], delta [m], delta' [m/s]) of one mesh, ``factor`` points per saved interval, over
    the saved samples start..stop (stop None: the end of the record); factor 1 returns the saved
    samples themselves."""
    if isinstance(factor, bool) or not isinstance(factor, int) or not 1 <= factor <= MAX_DENSE:
        raise OptionsError(f"dense = {factor!r}: a whole number from 1 to {MAX_DENSE} (points per saved interval)")
    ds = resp.dataset
    j = resp.meshes.index(resp.mesh_or_first(mesh))
    stop = ds.sizes["time"] if stop is None else stop
    idx = np.arange(start, stop)
    t = ds.time.values[idx]
    if factor == 1 or idx.size < 2:
        return t, ds.mesh_deflection.values[idx, j], ds.mesh_deflection_rate.values[idx, j]
    model = resp.model
    r = model.meshes.rows[j]
    n = model.n
    q = ds.displacement.values[idx].reshape(idx.size, n) @ r
    v = ds.velocity.values[idx].reshape(idx.size, n) @ r
    a = accelerations(resp, idx) @ r
    dt = float(t[1] - t[0])
    s = (np.arange(factor) / factor)[None, :]
    rq = _hermite(q[:-1, None], q[1:, None], v[:-1, None], v[1:, None], dt, s).ravel()
    rv = _hermite(v[:-1, None], v[1:, None], a[:-1, None], a[1:, None], dt, s).ravel()
    td = (t[:-1, None] + dt * s).ravel()
    td, rq, rv = np.append(td, t[-1]), np.append(rq, q[-1]), np.append(rv, v[-1])
    e, ed = error_terms(model, td, resp.run.solver.with_errors)
    return td, rq + e[:, j], rv + ed[:, j]
