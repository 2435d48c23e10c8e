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


def _row_abs_sums(K: csr_matrix, on: ndarray, block: int = 1 << 16) -> ndarray:
    """(N,) Σ_j |K_ij| on[j] for the CSR K, a block of rows at a time (no
    copy of K: one block of |data| at most)."""
    out = np.empty(K.shape[0])
    for r0 in range(0, K.shape[0], block):
        out[r0:r0 + block] = abs(K[r0:r0 + block]) @ on
    return out


def estimate_omega_max(K: spmatrix | ndarray, m: ndarray, free: ndarray | None = None,
                       bound: bool = False, tol: float = 1e-6) -> float:
    """Largest circular frequency (rad/s) of M⁻¹K on the free DOFs.

    K : (N, N) stiffness; m : (N,) lumped mass; free : DOF indices (all by
    default). Lanczos (``eigsh``) on S K S with S = diag(1/√m) on the free
    DOFs and 0 elsewhere (the free block's M^-½ K M^-½ without copying K:
    its other eigenvalues are 0), or with ``bound`` the Gershgorin bound
    max_i Σ_j |K_ij| / m_i over free i, j (never below the true value)."""
    K = csr_matrix(K)
    N = K.shape[0]
    on = np.zeros(N, dtype=bool)
    on[np.arange(N) if free is None else free] = True
    if bound:
        sums = _row_abs_sums(K, on.astype(float))
        return float(np.sqrt((sums[on] / m[on]).max()))
    s = np.zeros(N)
    s[on] = 1.0 / np.sqrt(m[on])
    A = LinearOperator(K.shape, matvec=lambda x: s * (K @ (s * x)), dtype=float)
    nf = int(on.sum())
    v0 = np.zeros(N)
    v0[on] = np.ones(nf) + np.arange(nf) % 7 / 7.0  # the free block's start vector
    try:
        lam = eigsh(A, k=1, which="LA", tol=tol, return_eigenvectors=False, v0=v0)[0]
    except Exception:  # no convergence: fall back on the proven bound
        return estimate_omega_max(K, m, free, bound=True)
    return float(np.sqrt(lam) * (1.0 + 10 * tol))


def courant_dt(model: Model, factor: float = 1.0) -> float:
    """The seed's Courant rule Δt = f · h_min / c_d (s; S2.44, §4.2.4) with
    the shortest mesh edge and the fastest material of ``model``."""
    p = model.mesh.p
    e = model.mesh.facets
    h = np.hypot(*(p[:, e[1]] - p[:, e[0]])).min()
    c = max(mat.c_d for mat in model.materials)
    return float(factor * h / c)
