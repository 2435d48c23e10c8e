"""Fracture mechanics on top of the models: near-tip fields, interaction
integrals (K_I, K_II) and the maximum hoop-stress criterion.

This package drives the EFG part of a model; the model and the solvers
know nothing about it.
"""

from .criterion import equivalent_k, kink_angle
from .fields import williams_displacement, williams_gradient, williams_stress
from .interaction import stress_intensity

__all__ = ["equivalent_k", "kink_angle", "stress_intensity", "williams_displacement",
           "williams_gradient", "williams_stress"]
