"""EFG nodes with their supports, and MLS evaluation at groups of points.

This is the bridge between the array kernels of :mod:`skfem_efg.mls` and
the scikit-fem-compatible bases: it owns the node coordinates, the support
sizes d_max·c_I (S2.8), the neighbour search and the error reporting.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy import ndarray
from scipy.spatial import cKDTree
from skfem import Mesh

from .. import mls
from ..checks import positive_number
from ..threads import threads_for

DMAX_WARN = 4.5  # above this d_max a UserWarning states the neighbour count


def nodal_spacing(mesh: Mesh) -> ndarray:
    """(2, nvertices) spacings (c_x, c_y) of every mesh node: the largest
    x- and y-extent of the mesh edges meeting at the node (for a regular
    grid, the grid spacings; S2.8)."""
    p = mesh.p
    f = mesh.facets
    ext = np.abs(p[:, f[1]] - p[:, f[0]])
    c = np.zeros_like(p)
    for k in range(2):
        np.maximum.at(c[k], f[0], ext[k])
        np.maximum.at(c[k], f[1], ext[k])
    return c


@dataclass
class MLSData:
    """Shape functions at groups of points.

    nbr : (ng, nmax) global node indices, -1 padded; nnb : (ng,) counts;
    phi : (ng, nmax, nq) values; dphi : (2, ng, nmax, nq) gradients
    (padded entries exactly zero).
    """

    nbr: ndarray
    nnb: ndarray
    phi: ndarray
    dphi: ndarray


@dataclass
class GroupMask:
    """Weight cuts or factors for some groups of points (what a mask_fn may
    return when most groups see no crack or cavity): rows (ng,) the row of
    ``values`` for each group, −1 where weights are left as they are;
    values: bool (n, nmax, nq) visibility or float (3, n, nmax, nq) factors
    f, ∂f/∂x, ∂f/∂y."""

    rows: ndarray
    values: ndarray


class NodeCloud:
    """The nodes that carry EFG shape functions.

    Parameters
    ----------
    mesh : the scikit-fem mesh whose vertices are the candidate nodes.
    nodes : (n,) indices of the mesh vertices that carry EFG functions.
    dmax : support scale d_max (S2.8).
    weight : one of ``mls.WEIGHTS``.
    support : optional (2, nvertices) or (2, n) spacings c_I overriding
        :func:`nodal_spacing`.
    """

    def __init__(self, mesh, nodes: ndarray, dmax: float = 3.5,
                 weight: str = "cubic-tensor", support: ndarray | None = None):
        dmax = positive_number(dmax, "dmax")
        self.wkind = mls.weight_code(weight)
        self.weight = weight
        self.dmax = float(dmax)
        self.index = np.asarray(nodes, dtype=np.int64)
        if self.index.size == 0:
            raise ValueError("a node cloud needs at least one node, got none")
        self.x = np.ascontiguousarray(mesh.p[:, self.index].T, dtype=float)
        if support is None:
            c = nodal_spacing(mesh)[:, self.index]
        else:
            support = np.asarray(support, dtype=float)
            if support.shape == (2, mesh.nvertices):
                c = support[:, self.index]
            elif support.shape == (2, self.index.size):
                c = support
            else:
                raise ValueError(
                    f"support must have shape (2, {mesh.nvertices}) or (2, {self.index.size}),"
                    f" got {support.shape}")
        if not np.all(np.isfinite(c)) or np.any(c <= 0):
            bad = np.nonzero(~(np.isfinite(c) & (c > 0)).all(axis=0))[0][:5]
            raise ValueError(f"nodal spacing must be positive and finite; bad at nodes "
                             f"{self.index[bad].tolist()}")
        s = self.dmax * c.T
        if self.wkind >= 2:  # circular support: one radius
            s[:] = s.max(axis=1, keepdims=True)
        self.supp = np.ascontiguousarray(s)
        self._smax = self.supp.max(axis=1)  # largest half-width of each node
        self._reach = (float(np.max(np.hypot(self.supp[:, 0], self.supp[:, 1])))
                       if self.wkind <= 1 else float(np.max(self.supp[:, 0])))
        self._tree = None
        self._bins = None
        self.nvertices = mesh.nvertices
        if self.dmax > DMAX_WARN:
            warnings.warn(f"dmax = {self.dmax:g} is large: a point sees about "
                          f"{self.neighbours_per_point():.0f} nodes; MLS work grows with that "
                          f"count and assembly with its square, and the approximation gets "
                          f"smoother, not more accurate (2 to 4 is the usual range)",
                          stacklevel=3)

    def neighbours_per_point(self, sample: int = 64) -> float:
        """Mean number of nodes with nonzero weight at (up to ``sample``)
        node positions."""
        pick = np.linspace(0, self.x.shape[0] - 1, min(sample, self.x.shape[0])).astype(int)
        counts = []
        for i, cand in zip(pick, self.tree.query_ball_point(self.x[pick], self.reach)):
            cand = np.asarray(cand, dtype=np.int64)
            d = np.abs(self.x[cand] - self.x[i])
            if self.wkind <= 1:
                counts.append(np.count_nonzero((d < self.supp[cand]).all(axis=1)))
            else:
                counts.append(np.count_nonzero(np.hypot(d[:, 0], d[:, 1]) < self.supp[cand, 0]))
        return float(np.mean(counts))

    @property
    def tree(self) -> cKDTree:
        """KD-tree of the node coordinates (built on first use)."""
        if self._tree is None:
            self._tree = cKDTree(self.x)
        return self._tree

    @property
    def reach(self) -> float:
        """Largest distance from a node at which its weight is nonzero."""
        return self._reach

    def spans(self, box) -> ndarray:
        """(n,) bool per node: its support reaches across the box (xmin,
        ymin, xmax, ymax), covering its whole width while meeting its
        height, or its whole height while meeting its width."""
        half = self.supp if self.wkind <= 1 else self.supp[:, :1]
        lo, hi = self.x - half, self.x + half
        meet_x = (lo[:, 0] <= box[2]) & (hi[:, 0] >= box[0])
        meet_y = (lo[:, 1] <= box[3]) & (hi[:, 1] >= box[1])
        across_x = (lo[:, 0] < box[0]) & (hi[:, 0] > box[2]) & meet_y
        across_y = (lo[:, 1] < box[1]) & (hi[:, 1] > box[3]) & meet_x
        return across_x | across_y

    def neighbours(self, xq: ndarray) -> tuple[ndarray, ndarray]:
        """Local node indices seen by each group of points.

        xq : (ng, nq, 2). Returns (nbr (ng, nmax) local indices, -1 padded,
        sorted; nnb (ng,))."""
        if self._bins is None:
            self._bins = mls.node_bins(self.x, self.supp)
        return mls.search_candidates(xq, self.x, self.supp, self.wkind, self._bins)

    def evaluate(self, xq: ndarray, basis: str = "linear", tips: ndarray | None = None,
                 mask_fn: Callable | None = None, cond_max: float = 1e12,
                 where: str = "point group", require: bool = True, active: ndarray | None = None,
                 allow_tip: bool = False, known: ndarray | None = None) -> MLSData:
        """MLS shape functions at points xq (ng, nq, 2).

        ``mask_fn(nbr_global, xq)`` returns an (ng, nmax, nq) bool array that
        cuts weights (visibility) or weight factors (f, ∂f/∂x, ∂f/∂y)
        (diffraction), as a triple or stacked (3, ng, nmax, nq), or either
        for some groups only as a :class:`GroupMask`. With
        ``require`` a point where the moment matrix is singular or
        ill-conditioned raises ``ValueError``; points where ``active``
        (ng, nq) is False (inside cavities) get zero functions and
        are not checked; with ``allow_tip`` enriched points at a crack tip
        get zero functions instead of an error (the caller blends them out).
        ``known``: the groups' neighbour lists (ng, nmax) in mesh-vertex
        numbers from an earlier evaluation at the same points (they depend on
        the points and supports only), to skip the search.
        """
        xq = np.ascontiguousarray(xq, dtype=float)
        if xq.ndim != 3 or xq.shape[2] != 2:
            raise ValueError(f"points must have shape (ngroups, npoints, 2), got {xq.shape}")
        with threads_for(xq.shape[0] * xq.shape[1] // 16):  # in 4×4-point cells
            return self._evaluate(xq, basis, tips, mask_fn, cond_max, where, require, active,
                                  allow_tip, known)

    def _evaluate(self, xq, basis, tips, mask_fn, cond_max, where, require, active, allow_tip,
                  known) -> MLSData:
        if not np.all(np.isfinite(xq)):
            raise ValueError(f"non-finite coordinates among the {where} points")
        bkind, m = mls.basis_code(basis)
        if known is None:
            nbr, nnb = self.neighbours(xq)
        else:
            local = np.full(int(self.index.max()) + 1, -1, dtype=np.int64)
            local[self.index] = np.arange(self.index.size)
            nbr = np.where(known >= 0, local[np.maximum(known, 0)], -1)
            nnb = (known >= 0).sum(axis=1).astype(np.int64)
        valid = nbr >= 0
        smax = self._smax
        rho = np.where(valid, smax[np.maximum(nbr, 0)], 0.0).sum(axis=1) / np.maximum(nnb, 1)
        rho = np.where(nnb > 0, rho, 1.0)
        if bkind == 0:
            tips_arr = np.zeros((1, 1, 3))
        else:
            if tips is None:
                raise ValueError(f"the {basis!r} basis needs crack-tip data (x_t, y_t, angle)")
            tips = np.asarray(tips, dtype=float)  # (x_t, y_t, α[, the crack's path])
            tips_arr = np.ascontiguousarray(np.broadcast_to(tips, xq.shape[:2] + tips.shape[-1:]))
        gnbr = np.where(valid, self.index[np.maximum(nbr, 0)], -1)
        rows = np.arange(xq.shape[0])
        if mask_fn is not None:
            got = mask_fn(gnbr, xq)
            if isinstance(got, GroupMask):  # only some groups
                rows, got = got.rows, got.values
            if isinstance(got, tuple):  # (f, ∂f/∂x, ∂f/∂y): diffraction
                mask = np.ascontiguousarray(np.stack(got), dtype=float)
            elif got.dtype != bool and got.ndim == 4:  # the same, stacked (3, n, nmax, nq)
                mask = np.ascontiguousarray(got, dtype=float)
            else:  # visibility: hide or keep
                mask = np.zeros((3,) + got.shape)
                mask[0] = got
        else:
            mask = np.ones((3, 1, 1, 1))
            rows = np.full(xq.shape[0], -1)
        phi, dphi, cond, seen, status = mls.shape_functions(
            xq, self.x, self.supp, nbr, nnb, rho, self.wkind, bkind, m, tips_arr, mask,
            rows, float(cond_max))
        if active is not None:
            off = ~np.asarray(active, dtype=bool)
            phi[off.nonzero()[0], :, off.nonzero()[1]] = 0.0
            dphi[:, off.nonzero()[0], :, off.nonzero()[1]] = 0.0
            status = np.where(off, mls.OK, status)
        if allow_tip:
            status = np.where(status == mls.AT_TIP, mls.OK, status)
        if require and np.any(status != mls.OK):
            self._raise(xq, status, cond, seen, basis, m, cond_max, where)
        return MLSData(gnbr, nnb, phi, dphi)

    def _raise(self, xq, status, cond, seen, basis, m, cond_max, where):
        bad = np.argwhere(status != mls.OK)
        g, q = bad[0]
        x, y = xq[g, q]
        st = status[g, q]
        what = {mls.SINGULAR: "singular", mls.ILL_CONDITIONED: "ill-conditioned",
                mls.AT_TIP: "evaluated at a crack tip (the √r basis has no gradient there)"}[st]
        raise ValueError(
            f"MLS moment matrix is {what} at ({x:.6g}, {y:.6g}) ({where} {g}, point {q}):"
            f" it sees {seen[g, q]} node(s) with nonzero weight (the {basis!r} basis has"
            f" {m} terms and needs at least {m} nodes not on a line), condition estimate"
            f" {cond[g, q]:.3g} (limit {cond_max:.3g}); {len(bad)} point(s) fail."
            f" Increase dmax (now {self.dmax:g}) or refine the nodes there.")
