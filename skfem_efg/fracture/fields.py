"""Williams near-tip fields of a stationary crack (REFERENCES §6, checked).

Crack-tip frame: x₁ along the crack (ahead positive), θ from x₁
counter-clockwise, r the distance to the tip. κ = 3 − 4ν (plane strain),
(3 − ν)/(1 + ν) (plane stress). Every field is linear in (K_I, K_II); u
has the form √r f(θ), so its gradient follows from f and f' exactly:
∂u/∂x₁ = (cos θ f − 2 sin θ f') / (2√r), ∂u/∂x₂ = (sin θ f + 2 cos θ f') / (2√r).
"""

from __future__ import annotations

import numpy as np


def _f(theta, KI, KII, mu, kappa):
    """f(θ) and f'(θ) of u = √r f(θ): arrays (2, ...) each."""
    c = 1.0 / (2.0 * mu * np.sqrt(2.0 * np.pi))
    s, co = np.sin(theta / 2), np.cos(theta / 2)
    f1 = KI * co * (kappa - 1 + 2 * s**2) + KII * s * (kappa + 1 + 2 * co**2)
    f2 = KI * s * (kappa + 1 - 2 * co**2) - KII * co * (kappa - 1 - 2 * s**2)
    d1 = (KI * (-(s / 2) * (kappa - 1 + 2 * s**2) + 2 * s * co**2)
          + KII * ((co / 2) * (kappa + 1 + 2 * co**2) - 2 * s**2 * co))
    d2 = (KI * ((co / 2) * (kappa + 1 - 2 * co**2) + 2 * s**2 * co)
          + KII * ((s / 2) * (kappa - 1 - 2 * s**2) + 2 * s * co**2))
    return c * np.array([f1, f2]), c * np.array([d1, d2])


def williams_displacement(r, theta, KI, KII, mu, kappa):
    """(u₁, u₂) in the crack-tip frame, (2, ...)."""
    f, _ = _f(theta, KI, KII, mu, kappa)
    return np.sqrt(r) * f


def williams_gradient(r, theta, KI, KII, mu, kappa):
    """∂u_i/∂x_j in the crack-tip frame, (2, 2, ...) with [i, j]."""
    f, d = _f(theta, KI, KII, mu, kappa)
    sr = 2.0 * np.sqrt(r)
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[(c * f[i] - 2 * s * d[i]) / sr, (s * f[i] + 2 * c * d[i]) / sr]
                     for i in range(2)])


def williams_stress(r, theta, KI, KII):
    """(σ₁₁, σ₂₂, σ₁₂) in the crack-tip frame, (3, ...)."""
    a = 1.0 / np.sqrt(2 * np.pi * r)
    s, co = np.sin(theta / 2), np.cos(theta / 2)
    s3, c3 = np.sin(1.5 * theta), np.cos(1.5 * theta)
    s11 = a * (KI * co * (1 - s * s3) - KII * s * (2 + co * c3))
    s22 = a * (KI * co * (1 + s * s3) + KII * s * co * c3)
    s12 = a * (KI * s * co * c3 + KII * co * (1 - s * s3))
    return np.array([s11, s22, s12])
