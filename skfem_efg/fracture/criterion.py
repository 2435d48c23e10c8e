"""Maximum hoop-stress criterion (S3.58–S3.63, REFERENCES §6)."""

from __future__ import annotations

import numpy as np
from numpy import ndarray


def kink_angle(KI: float | ndarray, KII: float | ndarray) -> float | ndarray:
    """θ_c = −2 atan[2K_II / (K_I + √(K_I² + 8K_II²))] (rad), the direction
    of maximum hoop stress in the crack-tip frame; θ_c < 0 when K_II > 0,
    ±70.53° in pure mode II."""
    KI = np.asarray(KI, dtype=float)
    KII = np.asarray(KII, dtype=float)
    root = np.sqrt(KI**2 + 8 * KII**2)
    with np.errstate(divide="ignore", invalid="ignore"):
        th = -2 * np.arctan(2 * KII / (KI + root))
    th = np.where((KI + root) == 0, 0.0, th)
    return th if th.ndim else float(th)


def hoop_stress(KI: float | ndarray, KII: float | ndarray,
                theta: float | ndarray) -> ndarray:
    """σ_θθ √(2πr) = ¼K_I(3cos θ/2 + cos 3θ/2) − ¾K_II(sin θ/2 + sin 3θ/2)."""
    KI, KII, theta = (np.asarray(v, dtype=float) for v in (KI, KII, theta))
    return (0.25 * KI * (3 * np.cos(theta / 2) + np.cos(1.5 * theta))
            - 0.75 * KII * (np.sin(theta / 2) + np.sin(1.5 * theta)))


def equivalent_k(KI: float | ndarray, KII: float | ndarray) -> float | ndarray:
    """K_eq = σ_θθ(θ_c)√(2πr): grow when K_eq ≥ K_Ic."""
    KI = np.asarray(KI, dtype=float)
    KII = np.asarray(KII, dtype=float)
    out = hoop_stress(KI, KII, kink_angle(KI, KII))
    return out if np.ndim(out) else float(out)
