"""Frictionless contact of crack faces in explicit dynamics: a kinematic
constraint on the normal gap at points along the faces, applied at the end
of every step so that the next predictor closes what would overlap.

A contact point k has a gap g_k = b_k · u (the normal opening, > 0 open;
b_k a row of the gap operator B, (n, N), built from each side's shape
functions, :mod:`skfem_efg.fracture.contact`). After step n + 1 the next
predictor would be u* = u + Δt v + ½Δt² a; where some b_k u* < 0 the
contact forces λ ≥ 0 solve the complementarity problem

    g* + c A λ ≥ 0,   λ ≥ 0,   λ · (g* + c A λ) = 0,
    A = B M⁻¹ Bᵀ (free DOFs),  c = Δt² (β₁ + ½),

(projected Gauss–Seidel, :func:`~.kernels.contact_correct`) and a, v take
M⁻¹Bᵀλ (v with β₁Δt), which the next predictor carries into u with exactly
c. The scheme stays explicit and its step limit does not change (the
forces are found from the predicted positions, no stiffness is added);
what closes meets at the points like a perfectly plastic impact of the
face points, and while closed the faces carry the normal stress.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix, diags

#: default relative tolerance of the contact solve (× the worst overlap)
TOL = 1e-8
#: default largest number of Gauss–Seidel sweeps a step
SWEEPS = 500


@dataclass
class Contact:
    """Contact points of crack faces.

    B : (n, N) gap operator (normal opening at each point per unit u).
    points, normals : (n, 2) positions (m) and unit normals (the gap's
        direction), for output and the faces' term of the J-integral;
        elements : (m, 2) pairs of points that bound a face piece.
    tol : relative tolerance of the contact solve; sweeps : its limit.
    per_spacing : points per nodal spacing (how a crack update rebuilds it).
    cracks : names of the cracks whose faces these are (None: all), for
        the rebuild after a crack update.
    opening : (n,) the gaps at rest (m², weighted as B's rows: a notch's
        faces stand apart, a crack's touch), None for zeros; openings: what
        they were built from, {crack name: (width, length)} (for the rebuild).
    settle, settle_drop : (n,) an overlap the faces may keep on top of the
        gaps at rest (m², ≥ 0), and how much of it goes each step (the
        step kernel lowers ``settle`` in place): an overlap a crack update
        measured is so removed over many steps, not at once
        (:func:`skfem_efg.fracture.faces.settled`); None for zeros.
    """

    B: csr_matrix
    points: ndarray | None = None
    normals: ndarray | None = None
    tol: float = TOL
    sweeps: int = SWEEPS
    per_spacing: float = 1.0
    elements: ndarray | None = None
    cracks: tuple[str, ...] | None = None
    opening: ndarray | None = None
    openings: dict | None = None
    settle: ndarray | None = None
    settle_drop: ndarray | None = None

    def __post_init__(self):
        self.B = csr_matrix(self.B, dtype=float)
        self.B.sort_indices()
        if not np.all(np.isfinite(self.B.data)):
            raise ValueError("the contact gap operator has non-finite entries")
        g0 = np.zeros(self.n) if self.opening is None else np.asarray(self.opening, float)
        if g0.shape != (self.n,) or not np.all(np.isfinite(g0)) or np.any(g0 < 0):
            raise ValueError(f"contact opening must be ({self.n},) finite and ≥ 0")
        self.opening = g0
        for name in ("settle", "settle_drop"):
            v = getattr(self, name)
            v = np.zeros(self.n) if v is None else np.array(v, dtype=float)
            if v.shape != (self.n,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ValueError(f"contact {name} must be ({self.n},) finite and ≥ 0")
            setattr(self, name, v)
        if not (np.isfinite(self.tol) and 0 < self.tol < 1):
            raise ValueError(f"contact tol must lie in (0, 1), got {self.tol}")
        if int(self.sweeps) != self.sweeps or self.sweeps < 1:
            raise ValueError(f"contact sweeps must be a positive integer, got {self.sweeps}")

    @property
    def n(self) -> int:
        return self.B.shape[0]

    def dofs(self) -> ndarray:
        """DOFs any gap depends on (sorted)."""
        return np.unique(self.B.indices).astype(np.int64)

    def closed_pieces(self, forces: ndarray) -> tuple[ndarray, ndarray]:
        """(ends (k, 2, 2), unit normals (k, 2)) of the face pieces with a
        contact force at either end (``forces`` (n,), λ of a step)."""
        e = self.elements
        on = (forces[e[:, 0]] > 0) | (forces[e[:, 1]] > 0)
        e = e[on]
        d = self.points[e[:, 1]] - self.points[e[:, 0]]
        d = d / np.hypot(d[:, 0], d[:, 1])[:, None]
        return self.points[e], np.stack([-d[:, 1], d[:, 0]], axis=1)

    def gaps(self, u: ndarray) -> ndarray:
        """(n,) weighted normal openings (m², the opening at rest and the
        overlap still allowed included); < 0 is an overlap."""
        return self.opening + self.settle + self.B @ u

    def kernel_arrays(self, free_minv: ndarray) -> tuple:
        """The step kernel's contact arrays: B (indptr, indices, data),
        A = B M⁻¹Bᵀ (indptr, indices, data), the DOFs of B, their 1/m
        (0 where prescribed), buffers (N,), (n,), (n,), tol, sweeps and
        the openings at rest (n,), the overlap allowed (``settle``, the
        array itself: the kernel lowers it) and its drop a step (n,).
        ``free_minv`` (N,): 1/m on free DOFs, 0 elsewhere."""
        B = self.B
        A = (B @ diags(free_minv) @ B.T).tocsr()
        A.sort_indices()
        dofs = self.dofs()
        return (B.indptr.astype(np.int64), B.indices.astype(np.int64), B.data,
                A.indptr.astype(np.int64), A.indices.astype(np.int64), A.data,
                dofs, free_minv[dofs].copy(), np.zeros(B.shape[1]), np.zeros(self.n),
                np.zeros(self.n), float(self.tol), int(self.sweeps), self.opening.copy(),
                self.settle, self.settle_drop)


def no_contact(N: int) -> tuple:
    """The kernel's contact arrays of a run without contact."""
    i0, f0 = np.zeros(0, dtype=np.int64), np.zeros(0)
    return (np.zeros(1, dtype=np.int64), i0, f0, np.zeros(1, dtype=np.int64), i0, f0, i0, f0,
            np.zeros(N), f0, f0, TOL, 1, f0, f0, f0)
