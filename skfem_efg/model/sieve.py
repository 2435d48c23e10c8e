"""Which cells a crack update really changes: the comparisons that keep
cells out of a patch (their functions, weights or cut rule stay).

Imports the numba weight sieve (:mod:`skfem_efg.bases.change`): EFG side
only, loaded through :mod:`skfem_efg.model.crack_update`.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray

from ..bases.change import weights_change
from ..bases.cutcells import near_rows


def same_cell(a, i: int, b, j: int) -> bool:
    """Cell row i of basis a and row j of b carry the same points, weights
    and functions (padding aside)."""
    m = np.count_nonzero(a.dx[i])
    k = int(a.nnb[i])
    if m != np.count_nonzero(b.dx[j]) or k != int(b.nnb[j]):
        return False
    return (np.array_equal(a.dx[i, :m], b.dx[j, :m]) and np.array_equal(a.xq[i, :m], b.xq[j, :m])
            and np.array_equal(a.nbr[i, :k], b.nbr[j, :k])
            and np.array_equal(a.phi[i, :k, :m], b.phi[j, :k, :m])
            and np.array_equal(a.dphi[:, i, :k, :m], b.dphi[:, j, :k, :m]))


def changed_cells(old, new) -> tuple[ndarray, ndarray]:
    """Positions in ``old`` and ``new`` (bases over some cells, or None) of
    the cells that are not in both with the same quadrature and functions."""
    if old is None or new is None:
        return (np.zeros(0, np.int64) if old is None else np.arange(old.nelems),
                np.zeros(0, np.int64) if new is None else np.arange(new.nelems))
    _, io, jn = np.intersect1d(old.tind, new.tind, return_indices=True)
    same = np.array([same_cell(old, i, new, j) for i, j in zip(io, jn)], dtype=bool)
    keep_o = np.ones(old.nelems, dtype=bool)
    keep_n = np.ones(new.nelems, dtype=bool)
    keep_o[io[same]] = False
    keep_n[jn[same]] = False
    return np.nonzero(keep_o)[0], np.nonzero(keep_n)[0]


def changed_functions(mls, pos: ndarray, w: int, new) -> ndarray:
    """(len(pos),) True for the cells at ``pos`` of ``mls`` (MLSData) whose
    shape functions differ in ``new`` (over its first ``w`` neighbours)."""
    return ((new.dphi != mls.dphi[:, pos, :w]).any(axis=(0, 2, 3))
            | (new.phi != mls.phi[pos, :w]).any(axis=(1, 2)))


def comparable(old, new) -> bool:
    """Whether :func:`weights_change` can tell which cells keep their
    functions (no enrichment: enriched functions see the tips directly)."""
    return (old.enrich is None and new.enrich is None and old.criterion == new.criterion
            and old.power == new.power)


def sieve(basis, pos: ndarray, old, new) -> ndarray:
    """The positions ``pos`` of ``basis`` whose weights change from the
    discontinuities ``old`` to ``new`` (all of them unless :func:`comparable`)."""
    if not pos.size or not comparable(old, new):
        return pos
    w = int(basis.mls.nnb[pos].max())
    return pos[weights_change(basis.cloud, basis.mesh.p.T, basis.xq[pos],
                              basis.mls.nbr[pos, :w], old, new)]


def unchanged_cut_cells(cut_part, pos: ndarray, cut: ndarray, old, new) -> ndarray:
    """Positions (of ``pos`` in the cut part) of cells that stay cut with the
    same rule (the same crack segments meet the cell) and the same weights
    at those points for the ``old`` and ``new`` discontinuities: their
    functions stay, so they are not rebuilt."""
    if not pos.size or not comparable(old, new):
        return np.zeros(0, dtype=np.int64)
    mesh = cut_part.mesh
    bounds = [(d.table, np.minimum(d.table[:, 0:2], d.table[:, 2:4]),
               np.maximum(d.table[:, 0:2], d.table[:, 2:4])) for d in (old, new)]
    keep = []
    for k in pos[np.isin(cut_part.tind[pos], cut)]:
        poly = mesh.p[:, mesh.t[:, cut_part.tind[k]]].T
        a, b = (near_rows(poly, *tb) for tb in bounds)
        if a.shape == b.shape and np.array_equal(a, b):
            keep.append(k)
    if not keep:
        return np.zeros(0, dtype=np.int64)
    keep = np.array(keep)
    moved = weights_change(cut_part.cloud, mesh.p.T, cut_part.xq[keep], cut_part.mls.nbr[keep],
                           old, new)
    return keep[~moved]
