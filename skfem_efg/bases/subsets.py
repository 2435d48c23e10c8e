"""Cut-cell surgery on EFG bases: parts of a basis over subsets of its cells.

A crack update rebuilds the shape functions of the cells near the changed
cracks only. These functions cut a basis into the cells to keep and the
cells to rebuild (:func:`subset`), give a part other functions at the same
points (:func:`with_functions`), write rebuilt cells back in place
(:func:`overwrite`) or join parts into one basis (:func:`concatenate`).
Per-cell quadrature rules of different lengths are padded with zero-weight
copies of a cell's first point, neighbour lists with −1.
"""

from __future__ import annotations

import copy

import numpy as np
from numpy import ndarray

from .efg import EFGBasis
from .nodes import MLSData


def _pad_to(a: ndarray, axis: int, n: int, fill) -> ndarray:
    if a.shape[axis] == n:
        return a
    width = [(0, 0)] * a.ndim
    width[axis] = (0, n - a.shape[axis])
    return np.pad(a, width, constant_values=fill)


def _pad_points(a: ndarray, axis: int, nq: int) -> ndarray:
    """``a`` padded along its point axis to nq points with copies of the
    first point (zero-weight padding of per-cell rules)."""
    m = a.shape[axis]
    if m == nq:
        return a
    idx = np.arange(nq)
    idx[m:] = 0
    return np.take(a, idx, axis=axis)


def subset(basis: EFGBasis, pos: ndarray) -> EFGBasis:
    """The cells at positions ``pos`` of ``basis.tind`` as a basis of their
    own (arrays copied; same nodes, quadrature and discontinuities)."""
    pos = np.asarray(pos, dtype=np.int64)
    out = copy.copy(basis)
    out.tind = basis.tind[pos]
    out.nelems = pos.size
    out.dx = basis.dx[pos]
    out.xq = basis.xq[pos]
    out.h = basis.h[pos]
    if basis.X.ndim == 3:  # per-cell quadrature
        out.X = basis.X[:, pos]
        out.W = basis.W[pos]
    m = basis.mls
    out.mls = MLSData(m.nbr[pos], m.nnb[pos], m.phi[pos], m.dphi[:, pos])
    out.setup_dofs()
    return out


def with_functions(basis: EFGBasis, phi: ndarray, dphi: ndarray) -> EFGBasis:
    """``basis`` with other shape functions at the same points and nodes:
    phi (ng, w, nq), dphi (2, ng, w, nq) for its first w neighbour slots
    (any further slots must be empty, −1); arrays not copied."""
    w = phi.shape[1]
    if phi.shape != (basis.nelems, w, basis.dx.shape[1]) or dphi.shape != (2,) + phi.shape:
        raise ValueError(f"functions of shape {phi.shape}, {dphi.shape} do not fit "
                         f"{basis.nelems} cells of {basis.dx.shape[1]} points")
    if w < basis.nbr.shape[1] and np.any(basis.nbr[:, w:] >= 0):
        raise ValueError(f"the cells have more than {w} neighbours")
    out = copy.copy(basis)
    out.mls = MLSData(basis.nbr[:, :w], basis.nnb, phi, dphi)
    out.setup_dofs()
    return out


def overwrite(basis: EFGBasis, pos: ndarray, source: EFGBasis) -> bool:
    """Put the cells of ``source`` (per-cell rules) in place of those at
    positions ``pos`` of ``basis`` (the same cells, in order), padded as
    :func:`concatenate` pads (zero-weight copies of the first point, −1
    nodes); False, and ``basis`` untouched, when they do not fit its point
    and node counts. A crack update that only re-cuts cells so costs the
    changed cells, not a copy of the whole cut part."""
    nq, nmax = basis.dx.shape[1], basis.nbr.shape[1]
    m, k = source.dx.shape[1], source.nbr.shape[1]
    if (basis.X.ndim != 3 or source.X.ndim != 3 or m > nq or k > nmax
            or not np.array_equal(basis.tind[pos], source.tind)):
        return False

    def q(a, axis):
        return _pad_points(a, axis, nq)

    basis.dx[pos] = _pad_to(source.dx, 1, nq, 0.0)
    basis.xq[pos] = q(source.xq, 1)
    basis.h[pos] = source.h
    basis.X[:, pos] = q(source.X, 2)
    basis.W[pos] = _pad_to(source.W, 1, nq, 0.0)
    mls = basis.mls
    mls.nbr[pos] = _pad_to(source.nbr, 1, nmax, -1)
    mls.nnb[pos] = source.nnb
    mls.phi[pos] = _pad_to(q(source.phi, 2), 1, nmax, 0.0)
    mls.dphi[:, pos] = _pad_to(q(source.dphi, 3), 2, nmax, 0.0)
    basis.setup_dofs()
    return True


def concatenate(bases: list) -> EFGBasis:
    """One basis over the cells of several (same nodes and discontinuities;
    all with the same Gauss rule, or all with per-cell rules, which are
    padded with zero-weight copies of a point); cells sorted by index."""
    bases = [b for b in bases if b is not None and b.nelems]
    if not bases:
        return None
    if len(bases) == 1:
        return bases[0]
    per_cell = bases[0].X.ndim == 3
    if any((b.X.ndim == 3) != per_cell for b in bases):
        raise ValueError("cannot join bases with shared and per-cell quadrature")
    nq = max(b.dx.shape[1] for b in bases)
    nmax = max(b.nbr.shape[1] for b in bases)

    def qpad(a, axis):
        return _pad_points(a, axis, nq)

    tind = np.concatenate([b.tind for b in bases])
    order = np.argsort(tind, kind="stable")
    out = copy.copy(bases[0])
    out.tind = tind[order]
    out.nelems = tind.size
    out.dx = np.concatenate([_pad_to(b.dx, 1, nq, 0.0) for b in bases])[order]
    out.xq = np.concatenate([qpad(b.xq, 1) for b in bases])[order]
    out.h = np.concatenate([b.h for b in bases])[order]
    if per_cell:
        out.X = np.concatenate([qpad(b.X, 2) for b in bases], axis=1)[:, order]
        out.W = np.concatenate([_pad_to(b.W, 1, nq, 0.0) for b in bases])[order]
    nbr = np.concatenate([_pad_to(b.nbr, 1, nmax, -1) for b in bases])[order]
    nnb = np.concatenate([b.nnb for b in bases])[order]
    phi = np.concatenate([_pad_to(qpad(b.phi, 2), 1, nmax, 0.0) for b in bases])[order]
    dphi = np.concatenate([_pad_to(qpad(b.dphi, 3), 2, nmax, 0.0) for b in bases],
                          axis=1)[:, order]
    out.mls = MLSData(np.ascontiguousarray(nbr), nnb, np.ascontiguousarray(phi),
                      np.ascontiguousarray(dphi))
    out.setup_dofs()
    return out
