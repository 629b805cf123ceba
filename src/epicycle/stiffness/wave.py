"""What every mesh-stiffness waveform shares: its first harmonic, and the sum over tooth pairs.

A mesh whose tooth pairs each have the stiffness k_pair(s) while in contact (start <= s <= end,
s in base pitches from the pitch point along the direction of contact travel) has the periodic
mesh stiffness K(s) = sum_k k_pair(s + k) over the pairs in contact (pairs in parallel). Its
Fourier coefficients over one mesh cycle are integrals over ONE pair's contact span,

    c_n = int_0^1 K(s) exp(-2 pi i n s) ds = int_start^end k_pair(s) exp(-2 pi i n s) ds,

so the mean is c_0 = int k_pair ds and the first harmonic K ~ c_0 (1 + v cos(2 pi s + phi)) has
the relative fluctuation v = 2 |c_1| / c_0 and the phase phi = arg(c_1). With the contact at
s_j + f t (gears/phasing.py) the harmonic model's k_m (1 + v cos(omega_mesh t + gamma_j)) follows
with k_m = c_0 and gamma_j = 2 pi s_j + phi.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import StiffnessError

__all__ = ["FirstHarmonic", "StiffnessError", "box_average", "pair_harmonic"]


@dataclass(frozen=True)
class FirstHarmonic:
    """The mean and first harmonic of a mesh-stiffness waveform:
    K(s) ~ mean (1 + fluctuation cos(2 pi s + phase)); mean [N/m], fluctuation [-], phase [rad]."""

    mean: float
    fluctuation: float
    phase: float


def pair_harmonic(s: ArrayLike, k_pair: ArrayLike) -> FirstHarmonic:
    """Mean and first harmonic of the mesh whose single-pair stiffness k_pair [N/m] is sampled at
    the sorted positions s [base pitches] spanning one pair's contact, by the trapezoidal rule on
    int k_pair(s) exp(-2 pi i n s) ds (module docstring)."""
    s = np.asarray(s, dtype=float)
    k = np.asarray(k_pair, dtype=float)
    c0 = float(np.trapezoid(k, s))
    c1 = complex(np.trapezoid(k * np.exp(-2j * np.pi * s), s))
    return FirstHarmonic(mean=c0, fluctuation=float(2.0 * abs(c1) / c0), phase=float(np.angle(c1)))


def box_average(integral: Callable[[np.ndarray], np.ndarray], start: float, end: float, s: ArrayLike,
                width: float) -> np.ndarray:
    """The moving average over a window of ``width`` [base pitches] of the periodic sum over tooth
    pairs sum_k p(s + k), given the antiderivative P = int_-inf^u p of ONE pair's stiffness p (zero
    outside [start, end]):

        K_w(s) = sum_k (P(s + k + width / 2) - P(s + k - width / 2)) / width.

    A step of p becomes a linear ramp of that width centred on the step; the mean over a cycle is
    unchanged and harmonic n is multiplied by sinc(n width) = sin(pi n width) / (pi n width)."""
    s = np.asarray(s, dtype=float)
    half = 0.5 * width
    k0 = np.ceil(start - half - s)  # the first pair whose window reaches the contact span
    n = math.floor(end - start + width) + 2
    u = s[..., None] + k0[..., None] + np.arange(n)
    return np.asarray(((integral(u + half) - integral(u - half)) / width).sum(axis=-1), dtype=np.float64)
