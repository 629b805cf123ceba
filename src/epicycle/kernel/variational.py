"""RK4 of the gear model's state together with its variational equations, generated from the
description (kernel/equations.py, kernel/codegen.py).

The state y = [q, q'] advances exactly as in kernel/integrate.py (the same generated ``rhs``,
slots and stage formulas), and m variational columns V (array (2n, m), columns innermost and
contiguous) advance by the derivative of every stage:

    K_i = f(Y_i, s_i),  KV_i = A(Y_i, s_i) VY_i,   Y_i / VY_i the stage states and columns,
    y+ = y + h/6 (K_1 + 2 K_2 + 2 K_3 + K_4),  V+ = V + h/6 (KV_1 + 2 KV_2 + 2 KV_3 + KV_4),

with A = d f / d y the Jacobian of the right-hand side at the stage state:

    A = [[0, I], [M^-1 (L_q - sum_j W_j^T dF_j/dd W_j), M^-1 (L_v - sum_j W_j^T dF_j/dd' W_j)]]

L = [L_q, L_v] the linear blocks (supports, gyroscopic and centripetal terms) and dF/dd, dF/dd'
each element kind's ``slopes``: for a mesh k_j g'(delta_j) and c_j a_j, g'(delta) = 1 outside the
dead zone (|delta| > b) and 0 inside, a_j = 1 except with gate = 1 (mesh_damping = "contact")
where a_j = g'(delta_j). So V+ is the exact derivative of the discrete RK4 map at y (chain rule
through every stage), away from the states where a stage meets a kink delta_j = +-b exactly (a set
of measure zero; there g' is taken from the strict inequality, the one-sided derivative from the
dead zone).

mesh_damping = "contact": there the vector field itself jumps by c_j delta_j' when a contact
opens or closes, so the discrete map jumps too (by about h c delta' / m whenever a stage state
moves across delta = +-b), and the exact flow's derivative across a crossing carries a saltation
impulse -+ M^-1 c_j r_j r_j^T on the velocities. The columns here are the derivative of the
discrete map on each piece and contain no saltation term: they are exact where the contact
pattern of every stage is fixed (an orbit in permanent contact) and not otherwise. The orbit
code refuses such orbits (analysis.orbits.gear) rather than report wrong multipliers.
"""

from __future__ import annotations

import numpy as np

from .compiled import kernels


def rk4_variational(y: np.ndarray, v: np.ndarray, slot0: int, n_steps: int, h: float, limit: np.ndarray,
                    *model: object) -> tuple[int, int]:
    """Advance y (2n,) and the columns v (2n, m) in place by n_steps RK4 steps of h [s] from slot0.

    Each step advances the state exactly as kernel.rk4 and the columns with the Jacobian at the
    same four stage states; model: KernelArrays.args() followed by the k, e, e' tables. Returns
    (-1, -1), or (step, index) of the first state component outside ``limit`` (or NaN), tested
    every 64 steps and at the end as kernel.rk4 does.
    """
    step, index = kernels().rk4_variational(y, v, slot0, n_steps, h, limit, *model)
    return int(step), int(index)
