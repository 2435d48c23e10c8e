"""Support search: keep the candidate nodes that some point of a group sees."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray

from ..threads import nparts, run_parts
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


@njit(cache=True, nogil=True)
def _filter_part(p, n, xq, nodes, supp, cand_ptr, cand_idx, wkind, keep, nnb, nbr, fill):
    """Groups p·chunk … : mark the kept candidates in ``keep`` and count them
    into nnb (``fill`` False), or write them sorted into the rows of nbr."""
    ng, nq = xq.shape[0], xq.shape[1]
    chunk = (ng + n - 1) // n
    for g in range(p * chunk, min(ng, (p + 1) * chunk)):
        if fill:
            k = 0
            for t in range(cand_ptr[g], cand_ptr[g + 1]):
                if keep[t]:
                    nbr[g, k] = cand_idx[t]
                    k += 1
            sort_inplace(nbr[g, :k])
            continue
        cnt = 0
        for t in range(cand_ptr[g], cand_ptr[g + 1]):
            i = cand_idx[t]
            for q in range(nq):
                if covers(xq[g, q, 0] - nodes[i, 0], xq[g, q, 1] - nodes[i, 1],
                          supp[i, 0], supp[i, 1], wkind):
                    keep[t] = True
                    cnt += 1
                    break
        nnb[g] = cnt


def filter_candidates(xq: ndarray, nodes: ndarray, supp: ndarray, cand_ptr: ndarray,
                      cand_idx: ndarray, wkind: int) -> tuple[ndarray, ndarray]:
    """Per group, the sorted candidate nodes whose support contains at
    least one of the group's points.

    xq (ng, nq, 2) points; nodes (nn, 2); supp (nn, 2) half-widths; the
    candidates of group g are cand_idx[cand_ptr[g]:cand_ptr[g + 1]] (CSR).
    Returns (nbr (ng, nmax) -1 padded, nnb (ng,))."""
    ng = xq.shape[0]
    keep = np.zeros(cand_idx.size, dtype=np.bool_)
    nnb = np.zeros(ng, dtype=np.int64)
    nbr = -np.ones((ng, 1), dtype=np.int64)
    n = nparts()
    run_parts(n, _filter_part, xq, nodes, supp, cand_ptr, cand_idx, wkind, keep, nnb, nbr, False)
    nbr = -np.ones((ng, max(int(nnb.max(initial=0)), 1)), dtype=np.int64)
    run_parts(n, _filter_part, xq, nodes, supp, cand_ptr, cand_idx, wkind, keep, nnb, nbr, True)
    return nbr, nnb
