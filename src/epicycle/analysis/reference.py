"""A reference integrator: adaptive DOP853 (scipy) with every contact change located as an event.

The right-hand side is the kernel's (kernel/equations.py, its law on arrays) written with NumPy and the analytic excitation
(excitation.py). The gap function g of seed Eq. 1 has kinks at delta_j = +-b_j; integrating
across them costs an adaptive method its order, so each run stops at every crossing (located by
scipy's event root finder) and restarts there, so that every segment is smooth. Slow (Python
callbacks), meant for checking the fixed-step kernel on short spans.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..assembly import Model
from ..assembly.excitation import error_terms, stiffness_terms
from ..kernel.equations import mesh_forces


class _System:
    def __init__(self, model: Model, with_errors: bool):
        mf = model.meshes
        self.n = model.n
        self.model = model
        self.with_errors = with_errors
        self.minv = 1.0 / model.mass
        self.L = -np.hstack([model.K_support + model.K_spin, model.C_support + model.G])
        self.R = mf.rows
        self.b = mf.backlash
        self.c = mf.damping
        self.gate = model.gearset.options.mesh_damping == "contact"

    def deflection(self, t: float, q: np.ndarray) -> np.ndarray:
        e, _ = error_terms(self.model, np.array([t]), self.with_errors)
        return self.R @ q + e[0]

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        n = self.n
        q, v = y[:n], y[n:]
        e, ed = error_terms(self.model, np.array([t]), self.with_errors)
        k = stiffness_terms(self.model, np.array([t]))[0]
        d = self.R @ q + e[0]
        dd = self.R @ v + ed[0]
        f = mesh_forces(d, dd, k, self.c, self.b, self.gate)["f"]
        acc = self.minv * (self.model.force + self.L @ y - self.R.T @ f)
        return np.concatenate([v, acc])


def reference_run(
    model: Model,
    y0: np.ndarray,
    t_eval: np.ndarray,
    with_errors: bool = True,
    rtol: float = 1e-10,
    atol_scale: float = 1e-12,
) -> np.ndarray:
    """States (len(t_eval), 2n) from y0 at t = 0, integrated by DOP853 between contact events.

    atol is atol_scale times the magnitude of each freedom of y0 (floored at 1e-12 of the
    largest), so that displacements and velocities in their own units are resolved alike.
    """
    sys = _System(model, with_errors)
    n = sys.n
    t_eval = np.asarray(t_eval, dtype=float)
    scale = np.maximum(np.abs(y0), 1e-12 * max(np.abs(y0).max(), 1e-300))
    v_scale = np.full(n, max(float(np.abs(y0[n:]).max()), 1e-3))
    atol = atol_scale * np.concatenate([np.maximum(scale[:n], 1e-9), v_scale])

    def crossing(j: int, sign: float) -> Callable[[float, np.ndarray], float]:
        def ev(t: float, y: np.ndarray) -> float:
            return float(sys.deflection(t, y[:n])[j] - sign * sys.b[j])

        ev.terminal = True  # type: ignore[attr-defined]
        return ev

    events = [crossing(j, s) for j in range(len(sys.b)) for s in (1.0, -1.0) if sys.b[j] > 0 or s > 0]
    out = np.empty((t_eval.size, 2 * n))
    t0, y = 0.0, np.array(y0, dtype=float)
    done = 0
    t_end = float(t_eval[-1])
    while t0 < t_end:
        sol = solve_ivp(sys, (t0, t_end), y, method="DOP853", rtol=rtol, atol=atol, events=events,
                        dense_output=True)
        if not sol.success:  # pragma: no cover - DOP853 on a smooth segment
            raise RuntimeError(f"reference integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        t_stop = float(sol.t[-1])
        upto = int(np.searchsorted(t_eval, t_stop, side="right"))
        if upto > done:
            out[done:upto] = sol.sol(t_eval[done:upto]).T
            done = upto
        if t_stop <= t0:  # an event at the start point: step just past it
            t_stop = t0 + 1e-12 * max(t_end, 1.0)
            y = sol.sol(t_stop)
        else:
            y = sol.y[:, -1]
        t0 = t_stop
    return out
