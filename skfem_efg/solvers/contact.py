"""Frictionless contact of crack faces in explicit dynamics: a penalty on
the normal gap at points along the faces, sized by the time step.

A contact point k along a crack face has a gap g_k = b_k · u (the normal
opening, > 0 open: b_k the row of the gap operator B, (n, N), built from
each side's shape functions, :mod:`skfem_efg.fracture.contact`) and a
weight w_k (m: its share of the face length; per unit thickness, as
K and m are). The
penalty energy is Π = ½ Σ_k κ w_k ⟨−g_k⟩², the force f_c = −Bᵀ(κ w ⟨g⟩⁻)
(⟨g⟩⁻ = min(g, 0)), κ the penalty (Pa/m) and it is evaluated at every
step from the predicted u, so the scheme stays explicit.

**κ from the step.** With all points closed the stiffness is
K + Bᵀ diag(κw) B; by Weyl's inequality ω_max² ≤ ω_K² + λ_max(diag(√(κw))
B M⁻¹ Bᵀ diag(√(κw))), and Gershgorin bounds the last term by the largest
row sum r of that (n, n) matrix. κ is the largest value with
r ≤ η ω_K² (η = ``budget``), so ω_max ≤ ω_K √(1 + η) whatever closes: the
step limit is Ω/(ω_K √(1 + η)) from the start, and a contact set rebuilt
after a crack grows keeps it (κ only ever decreases).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix, diags


@dataclass
class Contact:
    """Contact points of crack faces.

    B : (n, N) gap operator (normal opening at each point, m per m of u).
    w : (n,) weights (m: face length per point, per unit thickness).
    budget : η > 0, the largest relative rise of ω_max² contact may cause.
    points : (n, 2) positions (m), for output.
    """

    B: csr_matrix
    w: ndarray
    budget: float = 0.1
    points: ndarray | None = None

    def __post_init__(self):
        self.B = csr_matrix(self.B, dtype=float)
        self.B.sort_indices()
        self.w = np.asarray(self.w, dtype=float)
        if self.w.shape != (self.B.shape[0],) or not np.all(np.isfinite(self.w) & (self.w > 0)):
            raise ValueError(f"contact weights must be positive, one per point "
                             f"({self.B.shape[0]}), got shape {self.w.shape}")
        if not np.all(np.isfinite(self.B.data)):
            raise ValueError("the contact gap operator has non-finite entries")
        if not (np.isfinite(self.budget) and 0 < self.budget <= 10):
            raise ValueError(f"contact budget η must lie in (0, 10], got {self.budget}")

    @property
    def n(self) -> int:
        return self.B.shape[0]

    def dofs(self) -> ndarray:
        """DOFs any gap depends on (sorted)."""
        return np.unique(self.B.indices).astype(np.int64)

    def gaps(self, u: ndarray) -> ndarray:
        """(n,) normal openings (m); < 0 is penetration."""
        return self.B @ u

    def largest(self, minv: ndarray) -> float:
        """λ_max of diag(√w) B M⁻¹ Bᵀ diag(√w) (κ = 1; 1/m ``minv``, 0
        where a DOF does not move): dense below 3000 points, else Lanczos
        with its tolerance added."""
        s = diags(np.sqrt(self.w))
        G = s @ (self.B @ diags(minv) @ self.B.T) @ s
        if self.n <= 3000:
            return float(np.linalg.eigvalsh(G.toarray())[-1])
        from scipy.sparse.linalg import eigsh

        lam = float(eigsh(G, k=1, which="LA", tol=1e-6, return_eigenvectors=False)[0])
        return lam * (1 + 1e-5)

    def penalty_for(self, omega_K: float, minv: ndarray) -> float:
        """The largest κ (Pa/m) that keeps ω_max² ≤ (1 + η) ω_K²."""
        if self.n == 0:
            return np.inf
        lam = self.largest(minv)
        return float(self.budget * omega_K ** 2 / lam) if lam > 0 else np.inf

    def energy(self, u: ndarray, kappa: float) -> float:
        """Penalty energy ½ Σ κ w ⟨g⟩⁻² (J)."""
        g = np.minimum(self.gaps(u), 0.0)
        return 0.5 * kappa * float(np.dot(self.w * g, g))

    def force(self, u: ndarray, kappa: float) -> ndarray:
        """(N,) contact force −Bᵀ(κ w ⟨g⟩⁻) (N)."""
        return -(self.B.T @ (kappa * self.w * np.minimum(self.gaps(u), 0.0)))


def no_contact(N: int) -> tuple:
    """The kernel's contact arrays of a run without contact."""
    return (np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0),
            np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(N))


def kernel_arrays(contact: Contact, kappa: float, N: int) -> tuple:
    """(indptr, indices, data of B, κw, the DOFs B touches, an (N,) force
    buffer) for the step kernel."""
    B = contact.B
    return (B.indptr.astype(np.int64), B.indices.astype(np.int64), B.data,
            kappa * contact.w, contact.dofs(), np.zeros(N))
