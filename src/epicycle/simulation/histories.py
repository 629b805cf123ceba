"""Mesh histories of saved states in one compiled pass (the recorded lanes of a batch).

For saved states y_i = [q_i, q_i'] (every ``save_every`` RK4 steps from slot 0) and the k, e, e'
tables of the run, every mesh j at every sample i:

    delta_ij  = r_j . q_i  + e_j(t_i)        mesh deflection [m]
    delta'_ij = r_j . q_i' + e'_j(t_i)       its rate [m/s]
    g_ij      = delta_ij - clip(delta_ij, -b_j, b_j)     dead zone (seed Eq. 1) [m]
    F_ij      = k_j(t_i) g_ij                 elastic mesh force [N]
    D_ij      = c_j delta'_ij                 damping force [N] (0 while apart with the contact gate)
    contact   = sign(g_ij)                    1 loaded flank, 0 apart, -1 back flank

with t_i on slot (2 save_every i) mod n_slots. The same quantities analysis.response builds with
NumPy (dense row products and gathers of the tables, six passes over the record) for a scalar
run; here each mesh row's six nonzero entries are used directly and nothing is gathered. The two
differ by the order of the additions in r_j . q (round-off, ~1e-16 of the deflection; the lanes of
a batch differ from the scalar run by more than that already). Not part of the kernel: it runs
once per recorded lane, after the integration.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def _histories(saves: np.ndarray, n: int, slot_step: int, k_tab: np.ndarray, e_tab: np.ndarray,
               ed_tab: np.ndarray, idx: np.ndarray, w: np.ndarray, backlash: np.ndarray, damping: np.ndarray,
               gate: int, delta: np.ndarray, rate: np.ndarray, force: np.ndarray, dforce: np.ndarray,
               contact: np.ndarray) -> None:
    n_samples, m = delta.shape
    n_slots = k_tab.shape[0]
    for i in range(n_samples):
        s = (slot_step * i) % n_slots
        for j in range(m):
            d = 0.0
            v = 0.0
            for p in range(6):
                d += w[j, p] * saves[i, idx[j, p]]
                v += w[j, p] * saves[i, n + idx[j, p]]
            d += e_tab[s, j]
            v += ed_tab[s, j]
            b = backlash[j]
            g = d - min(max(d, -b), b) + 0.0
            delta[i, j] = d
            rate[i, j] = v
            force[i, j] = k_tab[s, j] * g
            c = 1 if g > 0.0 else (-1 if g < 0.0 else 0)
            contact[i, j] = c
            dforce[i, j] = damping[j] * v if (gate == 0 or c != 0) else 0.0


def mesh_histories(saves: np.ndarray, save_every: int, tables: tuple[np.ndarray, np.ndarray, np.ndarray],
                   rows: np.ndarray, bodies: np.ndarray, backlash: np.ndarray, damping: np.ndarray,
                   contact_gate: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(delta, delta', F, damping force, contact) of every saved sample and mesh, each (samples, M).

    Parameters
    ----------
    saves : numpy.ndarray
        (samples, 2n) saved states [m, rad, m/s, rad/s], every ``save_every`` steps from slot 0.
    save_every : int
        RK4 steps between two saves.
    tables : tuple of numpy.ndarray
        k [N/m], e [m], e' [m/s] on the slot grid, each (slots, M).
    rows : numpy.ndarray
        (M, n) mesh rows d delta / d q (nonzero only on the two bodies of each mesh).
    bodies : numpy.ndarray
        (M, 2) the two bodies of each mesh.
    backlash, damping : numpy.ndarray
        (M,) half-backlash b [m] and damping coefficient c [N s/m].
    contact_gate : bool
        The damping force acts only in contact (mesh_damping = "contact").
    """
    n = rows.shape[1]
    idx = np.concatenate([3 * bodies[:, :1] + np.arange(3), 3 * bodies[:, 1:] + np.arange(3)], axis=1).astype(np.int64)
    w = np.take_along_axis(rows, idx, axis=1)
    saves = np.ascontiguousarray(saves)
    k, e, ed = (np.ascontiguousarray(t) for t in tables)
    shape = (saves.shape[0], rows.shape[0])
    delta, rate, force, dforce = (np.empty(shape) for _ in range(4))
    contact = np.empty(shape, dtype=np.int8)
    _histories(saves, n, 2 * save_every, k, e, ed, idx, np.ascontiguousarray(w), np.asarray(backlash, dtype=float),
               np.asarray(damping, dtype=float), int(contact_gate), delta, rate, force, dforce, contact)
    return delta, rate, force, dforce, contact
