"""Time-step estimates for the explicit integrator: the stability limit
from the largest frequency of M⁻¹K, and the seed's Courant rule."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix, spmatrix
from scipy.sparse.linalg import LinearOperator, eigsh

if TYPE_CHECKING:
    from ..model import Model


def stable_limit(omega_max: float, beta1: float) -> float:
    """Undamped stability limit Ω/ω_max (s), Ω = √(2/β₁); ω_max in rad/s."""
    return float(np.sqrt(2.0 / beta1) / omega_max)


def estimate_omega_max(K: spmatrix | ndarray, m: ndarray, free: ndarray | None = None,
                       bound: bool = False, tol: float = 1e-6) -> float:
    """Largest circular frequency (rad/s) of M⁻¹K on the free DOFs.

    K : (N, N) stiffness; m : (N,) lumped mass; free : DOF indices (all by
    default). Lanczos (``eigsh``) on M^-½ K M^-½, or with ``bound`` the
    Gershgorin bound max_i Σ_j |K_ij| / m_i (never below the true value)."""
    K = csr_matrix(K)
    if free is not None:
        K = K[free][:, free]
        m = m[free]
    if bound:
        return float(np.sqrt((abs(K) @ np.ones(K.shape[0]) / m).max()))
    s = 1.0 / np.sqrt(m)
    A = LinearOperator(K.shape, matvec=lambda x: s * (K @ (s * x)), dtype=float)
    try:
        lam = eigsh(A, k=1, which="LA", tol=tol, return_eigenvectors=False,
                    v0=np.ones(K.shape[0]) + np.arange(K.shape[0]) % 7 / 7.0)[0]
    except Exception:  # no convergence: fall back on the proven bound
        return estimate_omega_max(K, m, bound=True)
    return float(np.sqrt(lam) * (1.0 + 10 * tol))


def courant_dt(model: Model, factor: float = 1.0) -> float:
    """The seed's Courant rule Δt = f · h_min / c_d (s; S2.44, §4.2.4) with
    the shortest mesh edge and the fastest material of ``model``."""
    p = model.mesh.p
    e = model.mesh.facets
    h = np.hypot(*(p[:, e[1]] - p[:, e[0]])).min()
    c = max(mat.c_d for mat in model.materials)
    return float(factor * h / c)
