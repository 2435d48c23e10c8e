"""Fracture mechanics on top of the models: near-tip fields, interaction
integrals (K_I, K_II, static and dynamic), the maximum hoop-stress
criterion, SIF histories and the crack-growth driver.

This package drives the EFG part of a model; the model and the solvers
know nothing about it.
"""

from .criterion import equivalent_k, kink_angle
from .fields import (
    energy_release_rate,
    moving_crack_fields,
    williams_displacement,
    williams_gradient,
    williams_stress,
)
from .growth import CrackGrowth
from .history import SIFHistory
from .interaction import default_domain, stress_intensity

__all__ = ["CrackGrowth", "SIFHistory", "default_domain", "energy_release_rate", "equivalent_k",
           "kink_angle",
           "moving_crack_fields", "stress_intensity", "williams_displacement",
           "williams_gradient", "williams_stress"]
