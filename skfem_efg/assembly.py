"""Fast assembly of the elasticity stiffness and the mass for EFG bases.

scikit-fem's ``asm`` calls a form Nbfun² times and builds Nbfun²·ncells
COO entries: correct, and kept for custom forms and cross-checks, but slow
and memory-hungry for EFG cells with ~100 local DOFs. Here the stiffness
goes straight into CSR with a precomputed node-pair pattern; numba kernels
compute each cell's node-pair integrals G_ab = ∫ φ_I,a φ_J,b dΩ and
each thread adds only the rows it owns, so there are no races.

The numba kernels themselves are in :mod:`skfem_efg.kernels`. All matrices
are per unit thickness, like scikit-fem's forms.
"""

from __future__ import annotations

import weakref
from typing import Union

import numpy as np
from numba import get_num_threads
from numpy import ndarray
from scipy.sparse import csr_matrix
from skfem import BilinearForm, LinearForm, asm
from skfem.helpers import dot
from skfem.models.elasticity import linear_elasticity

from .kernels import (
    fill_dof_cols,
    mass_kernel,
    node_graph,
    pairs_in_graph,
    scatter_pairs,
    stiffness_kernel,
)
from .materials import Elastic


def _is_efg(basis) -> bool:
    """A compact (EFG, interface, EFG facet) vector basis; a scalar view is
    refused here (the kernels add 2×2 blocks): its forms go through
    :func:`skfem_efg.asm`."""
    if not (hasattr(basis, "mls") and hasattr(basis, "nbr")):
        return False
    if getattr(basis, "ncomp", 2) != 2:
        raise ValueError(f"{type(basis).__name__} is scalar: the elasticity and mass kernels "
                         f"take vector bases; assemble scalar forms with skfem_efg.asm")
    return True


def _D_per_cell(material, ncells: int) -> ndarray:
    if isinstance(material, Elastic):
        D = material.D
    else:
        D = np.asarray(material, dtype=float)
    if D.shape == (3, 3):
        D = np.broadcast_to(D, (ncells, 3, 3))
    if D.shape != (ncells, 3, 3):
        raise ValueError(f"constitutive matrix must be (3, 3) or ({ncells}, 3, 3), got {D.shape}")
    if not np.all(np.isfinite(D)):
        raise ValueError("constitutive matrix has non-finite entries")
    return np.ascontiguousarray(D)


def node_pattern(nbr: ndarray, nvertices: int) -> tuple[ndarray, ndarray]:
    """CSR pattern (indptr, indices) of the node graph: I ~ J when they
    share a group (cell). nbr : (ng, nmax) -1 padded."""
    nbr = np.ascontiguousarray(nbr, dtype=np.int64)
    g, k = np.nonzero(nbr >= 0)
    nodes = nbr[g, k]
    order = np.argsort(nodes, kind="stable")
    cptr = np.zeros(nvertices + 1, dtype=np.int64)
    np.cumsum(np.bincount(nodes, minlength=nvertices), out=cptr[1:])
    return node_graph(nbr, cptr, g[order].astype(np.int64), nvertices, get_num_threads())


#: basis → (id of its nbr, CSR pattern), dropped with the basis
_PATTERNS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def csr_pattern(basis) -> tuple[ndarray, ndarray, ndarray, ndarray]:
    """(node indptr, node indices, DOF indptr, DOF indices) of an EFG
    basis, cached while the basis lives (it depends on its neighbour lists
    only: a new ``nbr`` array makes a new pattern)."""
    key = id(basis.nbr)
    cached = _PATTERNS.get(basis)
    if cached is None or cached[0] != key:
        nptr, nidx = node_pattern(basis.nbr, basis.mesh.nvertices)
        cached = (key, (nptr, nidx) + dof_pattern(nptr, nidx))
        _PATTERNS[basis] = cached
    return cached[1]


def dof_pattern(nptr: ndarray, nidx: ndarray) -> tuple[ndarray, ndarray]:
    """Interleaved 2-DOF CSR pattern from the node pattern: DOF row 2I+a
    holds 2J, 2J+1 for every J in node row I; entry (2I+a, 2J+b) sits at
    4·nptr[I] + 2a·len(I) + 2k + b, k the position of J in row I."""
    nn = nptr.size - 1
    lens = np.diff(nptr)
    dptr = np.zeros(2 * nn + 1, dtype=np.int64)
    dptr[1:] = np.cumsum(np.repeat(2 * lens, 2))
    cols = np.empty(2 * nidx.size, dtype=np.int32 if 4 * nidx.size < 2**31 else np.int64)
    cols[0::2] = 2 * nidx
    cols[1::2] = 2 * nidx + 1
    out = np.empty(4 * nidx.size, dtype=np.int32 if 4 * nidx.size < 2**31 else np.int64)
    fill_dof_cols(nptr, cols, out)  # each node row's columns, twice
    if out.dtype == np.int32:
        dptr = dptr.astype(np.int32)
    return dptr, out


_SMALL_GEMM = 1 << 18  # m·n·k up to which OpenBLAS multiplies on one thread


def pair_integrals(dphi: ndarray, dx: ndarray, out: ndarray | None = None) -> ndarray:
    """G[c, 2i+a, 2j+b] = Σ_q dx[c, q] ∂_a φ_i ∂_b φ_j of each cell, (ng, 2nmax,
    2nmax), by batched BLAS products (dphi (2, ng, nmax, nq), dx (ng, nq)).
    Each product is split by rows to stay below OpenBLAS's threading
    threshold: threads on products this small only wait for each other (and
    for a core, on a busy machine)."""
    ng, nmax, nq = dphi.shape[1], dphi.shape[2], dphi.shape[3]
    n = 2 * nmax
    B = np.ascontiguousarray(dphi.transpose(1, 2, 0, 3)).reshape(ng, n, nq)
    split = 1
    while n % (2 * split) == 0 and (n // split) * n * nq > _SMALL_GEMM:
        split *= 2
    left = (B * dx[:, None, :]).reshape(ng, split, n // split, nq)
    if out is None:
        out = np.empty((ng, n, n))
    np.matmul(left, B.transpose(0, 2, 1)[:, None], out=out.reshape(ng, split, n // split, n))
    return out


def consistent_mass(basis, rho: float | ndarray) -> csr_matrix:
    """Consistent mass ∫ρ u·v of an EFG or interface basis (N, N) CSR, by
    the numba kernel (equal to scikit-fem's vector mass form to round-off).
    rho: scalar or one value per cell."""
    rho_c = np.broadcast_to(np.asarray(rho, dtype=float), (basis.nelems,))
    nptr, nidx, dptr, dcols = csr_pattern(basis)
    data = np.zeros(dcols.size)
    mass_kernel(np.ascontiguousarray(basis.phi), np.ascontiguousarray(basis.dx * rho_c[:, None]),
                 basis.nbr, basis.nnb, nptr, nidx, basis.mesh.nvertices, get_num_threads(), data)
    return csr_matrix((data, dcols, dptr), shape=(basis.N, basis.N))


def stiffness(basis, material: Union[Elastic, ndarray], fast: bool | None = None) -> csr_matrix:
    """Elasticity stiffness ∫ B_Iᵀ D B_J dΩ (per unit thickness), (N, N) CSR.

    material : an :class:`~skfem_efg.Elastic`, a (3, 3) Voigt matrix or one
    per cell (ncells, 3, 3). EFG bases use the numba kernel unless
    ``fast=False``; other bases (scikit-fem FE) go through scikit-fem's
    ``asm(linear_elasticity)`` (isotropic material) or a Voigt form.
    """
    if _is_efg(basis) and fast is not False:
        D = _D_per_cell(material, basis.nelems)
        nptr, nidx, dptr, dcols = csr_pattern(basis)
        data = np.zeros(dcols.size)
        stiffness_kernel(np.ascontiguousarray(basis.dphi), np.ascontiguousarray(basis.dx),
                          basis.nbr, basis.nnb, D, nptr, nidx, basis.mesh.nvertices,
                          get_num_threads(), data)
        return csr_matrix((data, dcols, dptr), shape=(basis.N, basis.N))
    return asm(voigt_elasticity(material), basis)


class Pattern:
    """One CSR pattern for several parts (groups of cells with node lists),
    so that each part's kernel adds into the same data array.

    nbrs : the parts' (ng, nmax) -1 padded node lists.
    """

    def __init__(self, nbrs: list, nvertices: int):
        width = max(n.shape[1] for n in nbrs)
        allnbr = np.concatenate([np.pad(n, ((0, 0), (0, width - n.shape[1])),
                                        constant_values=-1) for n in nbrs])
        self.nvertices = nvertices
        self.nptr, self.nidx = node_pattern(allnbr, nvertices)
        self.dptr, self.dcols = dof_pattern(self.nptr, self.nidx)

    @property
    def N(self) -> int:
        return 2 * self.nvertices

    def matrix(self, data: ndarray) -> csr_matrix:
        K = csr_matrix((data, self.dcols, self.dptr), shape=(self.N, self.N))
        self._remember(K)
        return K

    def _remember(self, K) -> None:
        """Keep (the last two) index arrays known to have this pattern."""
        self._fitted = (getattr(self, "_fitted", ()) + ((K.indptr, K.indices),))[-2:]

    def contains(self, nbr: ndarray) -> bool:
        """Whether every node pair of every group of ``nbr`` (ng, nmax) is in
        the pattern (so that its integrals can be added in place)."""
        return bool(pairs_in_graph(np.ascontiguousarray(nbr, dtype=np.int64), self.nptr,
                                    self.nidx, self.nvertices))

    def fits(self, K: csr_matrix) -> bool:
        """Whether the CSR matrix K has exactly this pattern."""
        if K.shape != (self.N, self.N):
            return False
        seen = getattr(self, "_fitted", ())
        same_size = K.indices.size == self.dcols.size and K.indptr[-1] == self.dptr[-1]
        if same_size and any(K.indptr is a and K.indices is b
                             for a, b in seen + ((self.dptr, self.dcols),)):
            return True  # these very index arrays were found equal before
        ok = (K.indptr.size == self.dptr.size and np.array_equal(K.indptr, self.dptr)
              and np.array_equal(K.indices, self.dcols))
        if ok:  # for the next update of the same K
            self._remember(K)
        return ok

    def add_stiffness(self, data: ndarray, dphi: ndarray, dx: ndarray, nbr: ndarray,
                      nnb: ndarray, D: ndarray) -> None:
        """Add ∫BᵀDB of one part: dphi (2, ng, nmax, nq), dx (ng, nq),
        nbr (ng, nmax), nnb (ng,), D (ng, 3, 3)."""
        stiffness_kernel(np.ascontiguousarray(dphi), np.ascontiguousarray(dx),
                          np.ascontiguousarray(nbr, dtype=np.int64),
                          np.ascontiguousarray(nnb, dtype=np.int64), np.ascontiguousarray(D),
                          self.nptr, self.nidx, self.nvertices, get_num_threads(), data)

    def add_change(self, data: ndarray, nbr: ndarray, nnb: ndarray, D: ndarray,
                   new: tuple | None = None, old: tuple | None = None, chunk: int = 16) -> None:
        """data += Σ_c K_c(new) − K_c(old) over cells with node lists nbr
        (ng, nmax), counts nnb (ng,) and D (ng, 3, 3); ``new``, ``old``: the
        cells' (dphi (2, ng, nmax, nq), dx (ng, nq)) after and before a change
        (either may be None; nq may differ). The pair integrals go through
        BLAS a few cells at a time, and one pass adds the difference: for a
        crack update this costs about one assembly of the changed cells
        instead of two (serial; for small parts)."""
        nbr = np.ascontiguousarray(nbr, dtype=np.int64)
        nnb = np.ascontiguousarray(nnb, dtype=np.int64)
        D = np.ascontiguousarray(D, dtype=float)
        mypos = np.zeros(self.nvertices, dtype=np.int64)
        ng, nmax = nbr.shape
        if new is None and old is None:
            return
        sign = 1.0
        if new is None:  # only the old cells: take them out
            new, old, sign = old, None, -1.0
        D = sign * D
        bufs = [np.empty((min(chunk, ng), 2 * nmax, 2 * nmax)) for _ in range(2)]
        for c0 in range(0, ng, chunk):
            c1 = min(ng, c0 + chunk)
            part = [None if f is None else
                    pair_integrals(f[0][:, c0:c1, :nmax], f[1][c0:c1], out=buf[:c1 - c0])
                    for f, buf in zip((new, old), bufs)]
            scatter_pairs(part[0], part[0] if part[1] is None else part[1], part[1] is not None,
                           D, nbr, nnb, c0, self.nptr, self.nidx, data, mypos)

    def add_mass(self, data: ndarray, phi: ndarray, dx: ndarray, nbr: ndarray, nnb: ndarray,
                 rho: ndarray) -> None:
        """Add ∫ρ u·v of one part (rho per cell)."""
        mass_kernel(np.ascontiguousarray(phi), np.ascontiguousarray(dx * rho[:, None]),
                     np.ascontiguousarray(nbr, dtype=np.int64),
                     np.ascontiguousarray(nnb, dtype=np.int64), self.nptr, self.nidx,
                     self.nvertices, get_num_threads(), data)


def voigt_elasticity(material: Elastic | ndarray) -> BilinearForm:
    """scikit-fem bilinear form ∫ ε(v)ᵀ D ε(u) with Voigt D (isotropic
    materials use scikit-fem's own ``linear_elasticity``)."""
    if isinstance(material, Elastic):
        return linear_elasticity(material.lam, material.mu)
    D = np.asarray(material, dtype=float)
    if D.shape != (3, 3):
        raise ValueError("the scikit-fem path takes one (3, 3) matrix")

    @BilinearForm
    def form(u, v, w):
        eu = [u.grad[0][0], u.grad[1][1], u.grad[0][1] + u.grad[1][0]]
        ev = [v.grad[0][0], v.grad[1][1], v.grad[0][1] + v.grad[1][0]]
        return sum(D[i, j] * eu[j] * ev[i] for i in range(3) for j in range(3))

    return form


def node_masses(basis, rho: Union[float, ndarray], scheme: str = "rowsum") -> ndarray:
    """Lumped mass per mesh vertex (nvertices,) of an EFG or interface basis
    (the same for both components; see :func:`lumped_mass`)."""
    rho_c = np.broadcast_to(np.asarray(rho, dtype=float), (basis.nelems,))
    wq = basis.dx * rho_c[:, None]
    if scheme == "hrz":
        diag = np.einsum("gkq,gq->gk", basis.phi**2, wq)
        total = diag.sum(axis=1)
        scale = np.where(total > 0, wq.sum(axis=1) / np.where(total > 0, total, 1.0), 0.0)
        integ = diag * scale[:, None]
    else:
        integ = np.einsum("gkq,gq->gk", basis.phi, wq)
    valid = basis.nbr >= 0
    return np.bincount(basis.nbr[valid], weights=integ[valid], minlength=basis.mesh.nvertices)


def lumped_mass(basis, rho: Union[float, ndarray], check: bool = True,
                scheme: str = "rowsum") -> ndarray:
    """Lumped mass as an (N,) vector, per unit thickness.

    "rowsum" (S2.35): for EFG bases Σ_J ∫ρ φ_I φ_J = ∫ρ φ_I exactly, since
    the shape functions sum to one; enriched (Fleming, √r) functions can make
    a row sum negative. "hrz" (Hinton, Rock & Zienkiewicz, cell by cell):
    the diagonal ∫ρ φ_I² of each cell scaled to the cell's mass ∫ρ: always
    positive, local (so crack updates can patch it). rho: scalar or one
    value per cell. With ``check``, raises ValueError if any diagonal entry
    of a DOF that has a shape function is not positive (a part of a model
    may have negative entries that the other parts make up: the model
    checks the sum).
    """
    if scheme not in ("rowsum", "hrz"):
        raise ValueError(f"lumping scheme must be 'rowsum' or 'hrz', got {scheme!r}")
    if _is_efg(basis):
        m = np.repeat(node_masses(basis, rho, scheme), 2)
        valid = basis.nbr >= 0
        used = np.zeros(basis.mesh.nvertices, dtype=bool)
        used[basis.nbr[valid]] = True
        used = np.repeat(used, 2)
    else:
        # Σ_J ∫ρ N_I N_J = ∫ρ N_I for each component (the N_J sum to one)
        rho_q = np.broadcast_to(np.asarray(rho, float).reshape(-1, 1), basis.dx.shape).copy()
        m = asm(LinearForm(lambda v, w: w.rho * (v[0] + v[1])), basis, rho=rho_q)
        used = np.zeros(basis.N, dtype=bool)
        used[basis.element_dofs.ravel()] = True
    bad = np.nonzero(used & ~(m > 0))[0]
    if check and bad.size:
        raise ValueError(f"lumped mass is not positive at DOFs {bad[:10].tolist()} "
                         f"(values {m[bad[:5]].tolist()})")
    return m


def mass(basis, rho: Union[float, ndarray] = 1.0, lumped: bool = False,
         fast: bool | None = None) -> ndarray | csr_matrix:
    """Mass matrix ∫ρ u·v: lumped (N,) vector or consistent (N, N) CSR
    (numba kernel for EFG bases unless ``fast=False``)."""
    if lumped:
        return lumped_mass(basis, rho)
    if _is_efg(basis) and fast is not False:
        return consistent_mass(basis, rho)
    rho_q = np.broadcast_to(np.asarray(rho, float).reshape(-1, 1), basis.dx.shape).copy()
    return asm(BilinearForm(lambda u, v, w: w.rho * dot(u, v)), basis, rho=rho_q)
