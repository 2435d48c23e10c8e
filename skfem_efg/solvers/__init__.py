"""Solvers: static (and, later, explicit dynamics)."""

from .static import solve

__all__ = ["solve"]
