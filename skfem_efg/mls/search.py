"""Support search: per group of points, the nodes whose support holds one of them."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy import ndarray

from ..threads import nparts, run_parts
from .codes import kernel_array
from .weights import covers

#: Ciura's gaps of a Shell sort (ending in 1, a plain insertion sort)
_GAPS = np.array([701, 301, 132, 57, 23, 10, 4, 1], dtype=np.int64)


@njit(cache=True, nogil=True)
def sort_inplace(a: ndarray) -> None:
    """Sort the 1D array a in place (Shell sort, for short rows of node
    numbers: a few lines to compile where ``np.sort`` compiles a
    quicksort; one argument, so one specialisation for every caller)."""
    for gap in _GAPS:
        for i in range(gap, a.size):
            v = a[i]
            j = i
            while j >= gap and a[j - gap] > v:
                a[j] = a[j - gap]
                j -= gap
            a[j] = v


class NodeBins(NamedTuple):
    """Nodes sorted into a uniform grid of square bins.

    origin (2,) lower-left corner; size: bin width; shape (nbx, nby);
    ptr (nbx·nby + 1,) and order: the nodes of bin b = by·nbx + bx are
    order[ptr[b]:ptr[b + 1]] (ascending); reach (2,) largest support
    half-width along x and y."""

    origin: ndarray
    size: float
    shape: tuple[int, int]
    ptr: ndarray
    order: ndarray
    reach: ndarray


def node_bins(nodes: ndarray, supp: ndarray) -> NodeBins:
    """Bin the nodes (nn, 2) with support half-widths supp (nn, 2): bins
    half as wide as the largest half-width, made wider while there would be
    more than four a node (a cloud spread far apart)."""
    if not nodes.shape[0]:
        return NodeBins(np.zeros(2), 1.0, (1, 1), np.zeros(2, dtype=np.int64),
                        np.zeros(0, dtype=np.int64), np.zeros(2))
    reach = supp.max(axis=0)
    lo = nodes.min(axis=0)
    extent = nodes.max(axis=0) - lo
    size = 0.5 * float(reach.max())
    while (extent[0] / size + 1) * (extent[1] / size + 1) > 4 * nodes.shape[0] + 16:
        size *= 2.0
    nbx, nby = (int(e // size) + 1 for e in extent)
    ij = np.minimum(((nodes - lo) // size).astype(np.int64), [nbx - 1, nby - 1])
    b = ij[:, 1] * nbx + ij[:, 0]
    order = np.argsort(b, kind="stable")
    ptr = np.zeros(nbx * nby + 1, dtype=np.int64)
    np.cumsum(np.bincount(b, minlength=nbx * nby), out=ptr[1:])
    return NodeBins(lo, size, (nbx, nby), ptr, order.astype(np.int64), reach)


@njit(cache=True, nogil=True)
def _search_part(p, n, xq, nodes, supp, wkind, origin, size, nbx, nby, ptr, order, reach, nnb,
                 nbr, fill):
    """Groups p·chunk … : count into nnb (``fill`` False), or write sorted
    into the rows of nbr, the nodes whose support holds a point of the
    group, visiting the bins within the largest reach of the group's box
    (and one more ring, against round-off at bin edges)."""
    ng, nq = xq.shape[0], xq.shape[1]
    chunk = (ng + n - 1) // n
    for g in range(p * chunk, min(ng, (p + 1) * chunk)):
        xmin = xmax = xq[g, 0, 0]
        ymin = ymax = xq[g, 0, 1]
        for q in range(1, nq):
            xmin = min(xmin, xq[g, q, 0])
            xmax = max(xmax, xq[g, q, 0])
            ymin = min(ymin, xq[g, q, 1])
            ymax = max(ymax, xq[g, q, 1])
        # clamped as floats: a far point (1e300) must not overflow the int
        bx0 = int(min(max(np.floor((xmin - reach[0] - origin[0]) / size) - 1, 0.0), nbx - 1.0))
        bx1 = int(min(max(np.floor((xmax + reach[0] - origin[0]) / size) + 1, -1.0), nbx - 1.0))
        by0 = int(min(max(np.floor((ymin - reach[1] - origin[1]) / size) - 1, 0.0), nby - 1.0))
        by1 = int(min(max(np.floor((ymax + reach[1] - origin[1]) / size) + 1, -1.0), nby - 1.0))
        cnt = 0
        for by in range(by0, by1 + 1):
            for bx in range(bx0, bx1 + 1):
                b = by * nbx + bx
                for t in range(ptr[b], ptr[b + 1]):
                    i = order[t]
                    x, y, sx, sy = nodes[i, 0], nodes[i, 1], supp[i, 0], supp[i, 1]
                    # no point of the box is held; the offsets are rounded as in
                    # covers(), so a point it holds by round-off is not skipped
                    if xmin - x >= sx or xmax - x <= -sx or ymin - y >= sy or ymax - y <= -sy:
                        continue
                    for q in range(nq):
                        if covers(xq[g, q, 0] - x, xq[g, q, 1] - y, sx, sy, wkind):
                            if fill:
                                nbr[g, cnt] = i
                            cnt += 1
                            break
        if fill:
            sort_inplace(nbr[g, :cnt])
        else:
            nnb[g] = cnt


def search_candidates(xq: ndarray, nodes: ndarray, supp: ndarray, wkind: int,
                      bins: NodeBins) -> tuple[ndarray, ndarray]:
    """Per group, the sorted nodes whose support contains at least one of
    the group's points.

    xq (ng, nq, 2) points; nodes (nn, 2); supp (nn, 2) half-widths;
    bins: :func:`node_bins` of these nodes. Returns (nbr (ng, nmax) -1
    padded, nnb (ng,))."""
    xq, nodes, supp = (kernel_array(a, np.float64) for a in (xq, nodes, supp))
    if bins.order.size != nodes.shape[0]:
        raise ValueError(f"the bins hold {bins.order.size} nodes, not the {nodes.shape[0]} "
                         f"given: bin these nodes (node_bins)")
    ng = xq.shape[0]
    nnb = np.zeros(ng, dtype=np.int64)
    if not (ng and nodes.shape[0]):
        return -np.ones((ng, 1), dtype=np.int64), nnb
    n = nparts()
    args = (xq, nodes, supp, wkind, bins.origin, bins.size, bins.shape[0], bins.shape[1],
            bins.ptr, bins.order, bins.reach, nnb)
    run_parts(n, _search_part, *args, np.empty((1, 1), dtype=np.int64), False)  # counts
    nbr = -np.ones((ng, max(int(nnb.max()), 1)), dtype=np.int64)
    run_parts(n, _search_part, *args, nbr, True)
    return nbr, nnb
