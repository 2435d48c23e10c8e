"""Solvers: static solve and explicit Newmark dynamics.

Submodules load on use: ``explicit`` (the integrator; its numba kernels,
``kernels``, load with the first integrator), ``loads``, ``state``,
``stepsize``, ``checkpoint``, ``errors`` (typed errors), ``protocols``
(``Recorder``, ``Driver``), ``recorders``, ``timefunctions``.
"""

from .static import solve

__all__ = ["solve"]
