"""Williams near-tip fields of a stationary crack (REFERENCES §6, checked).

Crack-tip frame: x₁ along the crack (ahead positive), θ from x₁
counter-clockwise, r the distance to the tip. κ = 3 − 4ν (plane strain),
(3 − ν)/(1 + ν) (plane stress). Every field is linear in (K_I, K_II); u
has the form √r f(θ), so its gradient follows from f and f' exactly:
∂u/∂x₁ = (cos θ f − 2 sin θ f') / (2√r), ∂u/∂x₂ = (sin θ f + 2 cos θ f') / (2√r).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

if TYPE_CHECKING:
    from ..materials import Elastic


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


def williams_displacement(r: ndarray, theta: ndarray, KI: float, KII: float, mu: float,
                          kappa: float) -> ndarray:
    """(u₁, u₂) in the crack-tip frame, (2, ...)."""
    f, _ = _f(theta, KI, KII, mu, kappa)
    return np.sqrt(r) * f


def williams_gradient(r: ndarray, theta: ndarray, KI: float, KII: float, mu: float,
                      kappa: float) -> ndarray:
    """∂u_i/∂x_j in the crack-tip frame, (2, 2, ...) with [i, j]."""
    f, d = _f(theta, KI, KII, mu, kappa)
    sr = 2.0 * np.sqrt(r)
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[(c * f[i] - 2 * s * d[i]) / sr, (s * f[i] + 2 * c * d[i]) / sr]
                     for i in range(2)])


def williams_stress(r: ndarray, theta: ndarray, KI: float, KII: float) -> ndarray:
    """(σ₁₁, σ₂₂, σ₁₂) in the crack-tip frame, (3, ...)."""
    a = 1.0 / np.sqrt(2 * np.pi * r)
    s, co = np.sin(theta / 2), np.cos(theta / 2)
    s3, c3 = np.sin(1.5 * theta), np.cos(1.5 * theta)
    s11 = a * (KI * co * (1 - s * s3) - KII * s * (2 + co * c3))
    s22 = a * (KI * co * (1 + s * s3) + KII * s * co * c3)
    s12 = a * (KI * s * co * c3 + KII * co * (1 - s * s3))
    return np.array([s11, s22, s12])


def speed_factors(v: float, material: Elastic) -> tuple[float, float, float]:
    """α_d, α_s and D = 4α_dα_s − (1 + α_s²)² of a crack running at v."""
    cd, cs = material.c_d, material.c_s
    if not (0.0 < v < material.c_R):
        raise ValueError(f"crack speed must lie in (0, c_R = {material.c_R:.6g}), got {v}")
    ad = np.sqrt(1.0 - (v / cd) ** 2)
    as_ = np.sqrt(1.0 - (v / cs) ** 2)
    return ad, as_, 4.0 * ad * as_ - (1.0 + as_**2) ** 2


def moving_crack_fields(x1: ndarray, x2: ndarray, v: float,
                        material: Elastic) -> tuple[ndarray, ndarray, ndarray]:
    """Steady-state fields of a crack running at speed v (Freund; REFERENCES
    §6, checked there), per unit K_I (mode 0) and K_II (mode 1), at points
    (x₁, x₂) of the moving tip frame (arrays (n,)):

    u (2 modes, 2, n), ∇u (2, 2, 2, n) with [mode, i, j] = ∂u_i/∂x_j and
    ∇(u_,1) (2, 2, 2, n) with [mode, i, j] = ∂²u_i/∂x₁∂x_j; the stresses
    follow by Hooke's law and satisfy
    σ_ij,j = ρ v² u_i,11; u̇ = −v u_,1, ü = v² u_,11.

    With z = x₁ + iα x₂ = r e^{iθ}, √r cos θ/2 = Re √z and √r sin θ/2 =
    Im √z (principal branch: the cut is the crack line behind the tip), so
    derivatives are those of √z: ∂₁ = 1/(2√z), ∂₂ = iα/(2√z),
    ∂₁₁ = −1/(4 z^{3/2}), ∂₁₂ = iα ∂₁₁.
    """
    ad, as_, D = speed_factors(v, material)
    cu = np.sqrt(2.0 / np.pi) / (material.mu * D)
    x1 = np.asarray(x1, dtype=float)
    x2 = np.asarray(x2, dtype=float)
    zd = x1 + 1j * ad * x2
    zs = x1 + 1j * as_ * x2
    sd, ss = np.sqrt(zd), np.sqrt(zs)
    # value, ∂₁, ∂₂, ∂₁₁ of √z_d and √z_s
    fd11, fs11 = -0.25 / (zd * sd), -0.25 / (zs * ss)
    fd = (sd, 0.5 / sd, 0.5j * ad / sd, fd11, 1j * ad * fd11)
    fs = (ss, 0.5 / ss, 0.5j * as_ / ss, fs11, 1j * as_ * fs11)
    b = 1.0 + as_**2
    # u_i = c_u Σ (coefficient · Re or Im of √z): (coef_d, part_d, coef_s, part_s)
    terms = (((b, "re", -2 * ad * as_, "re"), (-ad * b, "im", 2 * ad, "im")),          # mode I
             ((2 * as_, "im", -as_ * b, "im"), (2 * ad * as_, "re", -b, "re")))        # mode II

    def part(z, kind):
        return z.real if kind == "re" else z.imag

    out = np.zeros((5, 2, 2) + x1.shape)  # [derivative, mode, component]
    for mode in range(2):
        for i in range(2):
            cd_, pd, cs_, ps = terms[mode][i]
            for k in range(5):
                out[k, mode, i] = cu * (cd_ * part(fd[k], pd) + cs_ * part(fs[k], ps))
    return out[0], np.stack([out[1], out[2]], axis=2), np.stack([out[3], out[4]], axis=2)


def moving_crack_stress(x1: ndarray, x2: ndarray, v: float, material: Elastic) -> ndarray:
    """(σ₁₁, σ₂₂, σ₁₂) per unit K_I and K_II, (2 modes, 3, n): REFERENCES
    §6's closed forms (used to check :func:`moving_crack_fields`)."""
    ad, as_, D = speed_factors(v, material)
    c = 1.0 / (D * np.sqrt(2.0 * np.pi))
    rd = np.hypot(x1, ad * x2)
    rs = np.hypot(x1, as_ * x2)
    td = np.arctan2(ad * x2, x1)
    ts = np.arctan2(as_ * x2, x1)
    b = 1.0 + as_**2
    cd_, sd_ = np.cos(td / 2) / np.sqrt(rd), np.sin(td / 2) / np.sqrt(rd)
    cs_, ss_ = np.cos(ts / 2) / np.sqrt(rs), np.sin(ts / 2) / np.sqrt(rs)
    m1 = np.array([b * (1 + 2 * ad**2 - as_**2) * cd_ - 4 * ad * as_ * cs_,
                   -b**2 * cd_ + 4 * ad * as_ * cs_,
                   2 * ad * b * (sd_ - ss_)])
    m2 = np.array([-2 * as_ * (1 + 2 * ad**2 - as_**2) * sd_ + 2 * as_ * b * ss_,
                   2 * as_ * b * (sd_ - ss_),
                   4 * ad * as_ * cd_ - b**2 * cs_])
    return c * np.array([m1, m2])


def energy_release_rate(KI: float | ndarray, KII: float | ndarray, v: float,
                        material: Elastic) -> float | ndarray:
    """G(v) = v²/(2μc_s²D)(α_d K_I² + α_s K_II²); (K_I² + K_II²)/E' at v = 0."""
    if v == 0:
        return (KI**2 + KII**2) / material.E_prime
    ad, as_, D = speed_factors(v, material)
    return v**2 / (2 * material.mu * material.c_s**2 * D) * (ad * KI**2 + as_ * KII**2)
