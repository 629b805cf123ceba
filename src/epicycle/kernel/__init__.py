"""The compiled hot path, generated from one description of the equations of motion (equations.py)."""

from .integrate import rhs, rk4

__all__ = ["rhs", "rk4"]
