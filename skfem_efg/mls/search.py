"""Support search: keep the candidate nodes that some point of a group sees."""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy import ndarray

from .weights import covers


@njit(cache=True, parallel=True)
def filter_candidates(xq: ndarray, nodes: ndarray, supp: ndarray, cand_ptr: ndarray,
                      cand_idx: ndarray, wkind: int) -> tuple[ndarray, ndarray]:
    """Per group, the sorted candidate nodes whose support contains at
    least one of the group's points.

    xq (ng, nq, 2) points; nodes (nn, 2); supp (nn, 2) half-widths; the
    candidates of group g are cand_idx[cand_ptr[g]:cand_ptr[g + 1]] (CSR).
    Returns (nbr (ng, nmax) -1 padded, nnb (ng,))."""
    ng, nq = xq.shape[0], xq.shape[1]
    keep = np.zeros(cand_idx.size, dtype=np.bool_)
    nnb = np.zeros(ng, dtype=np.int64)
    for g in prange(ng):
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
    nmax = 0
    for g in range(ng):
        nmax = max(nmax, nnb[g])
    nbr = -np.ones((ng, max(nmax, 1)), dtype=np.int64)
    for g in prange(ng):
        k = 0
        for t in range(cand_ptr[g], cand_ptr[g + 1]):
            if keep[t]:
                nbr[g, k] = cand_idx[t]
                k += 1
        nbr[g, :k] = np.sort(nbr[g, :k])
    return nbr, nnb
