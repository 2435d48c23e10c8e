"""Solvers: static solve and explicit Newmark dynamics.

Submodules load on use (the explicit integrator imports numba).
"""

from .static import solve

__all__ = ["solve"]
