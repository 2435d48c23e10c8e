"""Isotropic linear-elastic materials in plane stress or plane strain.

Units are the caller's (SI: Pa, kg/m³, m/s); nothing is converted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .checks import real_number

PLANES = ("stress", "strain")


def _rayleigh_speed(c_d: float, c_s: float) -> float:
    """Exact Rayleigh wave speed: the root in (0, c_s) of
    (2 - c²/c_s²)² - 4 √(1 - c²/c_d²) √(1 - c²/c_s²) = 0."""
    from scipy.optimize import brentq  # lazy: ``import skfem_efg`` stays light; only c_R needs it

    k = (c_s / c_d) ** 2

    def f(x):  # x = c / c_s
        x2 = x * x
        return (2.0 - x2) ** 2 - 4.0 * np.sqrt(1.0 - x2 * k) * np.sqrt(1.0 - x2)

    # f(0) = 0 is a trivial root; f < 0 just above it and f(1) = 1 > 0.
    return c_s * brentq(f, 1e-6, 1.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)


@dataclass(frozen=True)
class Elastic:
    """Isotropic elastic material.

    Parameters
    ----------
    E : Young's modulus (> 0).
    nu : Poisson's ratio, in (-1, 0.5).
    rho : density (> 0).
    plane : "stress" or "strain".
    thickness : out-of-plane thickness (> 0); forms integrate per unit
        thickness, multiply by it where a force is wanted.

    Attributes ``lam`` (the plane-state λ), ``mu``, ``D`` (3×3 Voigt,
    ε = [ε_xx, ε_yy, γ_xy]), ``E_prime``, ``kappa`` and the wave speeds
    ``c_d``, ``c_s``, ``c_R`` are derived.
    """

    E: float
    nu: float
    rho: float = 1.0
    plane: str = "stress"
    thickness: float = 1.0
    name: str = field(default="", compare=False)

    def __post_init__(self):
        for key in ("E", "nu", "rho", "thickness"):
            value = getattr(self, key)
            value = real_number(value, f"Elastic: {key}")
            if not np.isfinite(value):
                raise ValueError(f"Elastic: {key} must be finite, got {value}")
            object.__setattr__(self, key, value)
        if self.E <= 0:
            raise ValueError(f"Elastic: Young's modulus E must be > 0, got {self.E}")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"Elastic: Poisson's ratio nu must lie in (-1, 0.5), got {self.nu}")
        if self.rho <= 0:
            raise ValueError(f"Elastic: density rho must be > 0, got {self.rho}")
        if self.thickness <= 0:
            raise ValueError(f"Elastic: thickness must be > 0, got {self.thickness}")
        if self.plane not in PLANES:
            raise ValueError(f"Elastic: plane must be 'stress' or 'strain', got {self.plane!r}")

    @property
    def mu(self) -> float:
        """Shear modulus μ = E / (2(1 + ν))."""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def lam(self) -> float:
        """Plane-state Lamé λ: Eν/((1+ν)(1−2ν)) in plane strain, Eν/(1−ν²) in plane stress."""
        E, nu = self.E, self.nu
        if self.plane == "strain":
            return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        return E * nu / (1.0 - nu * nu)

    @property
    def E_prime(self) -> float:
        """E' in G = K²/E': E (plane stress), E/(1 − ν²) (plane strain)."""
        return self.E if self.plane == "stress" else self.E / (1.0 - self.nu**2)

    @property
    def kappa(self) -> float:
        """Kolosov constant: 3 − 4ν (strain), (3 − ν)/(1 + ν) (stress)."""
        nu = self.nu
        return 3.0 - 4.0 * nu if self.plane == "strain" else (3.0 - nu) / (1.0 + nu)

    @property
    def D(self) -> np.ndarray:
        """3×3 Voigt constitutive matrix, σ = D ε with ε = [ε_xx, ε_yy, γ_xy]."""
        lam, mu = self.lam, self.mu
        return np.array(
            [[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, mu]]
        )

    @property
    def c_d(self) -> float:
        """Dilatational wave speed √((λ + 2μ)/ρ) with the plane-state λ."""
        return float(np.sqrt((self.lam + 2.0 * self.mu) / self.rho))

    @property
    def c_s(self) -> float:
        """Shear wave speed √(μ/ρ)."""
        return float(np.sqrt(self.mu / self.rho))

    @cached_property
    def c_R(self) -> float:
        """Rayleigh wave speed, exact root of the Rayleigh equation."""
        return float(_rayleigh_speed(self.c_d, self.c_s))
