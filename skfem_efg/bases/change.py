"""Which cells' EFG functions a crack change leaves as they are.

A crack update rebuilds the cells near where the cracks changed
(:meth:`Model.affected_cells`), but near a growing tip only about half of
them get new functions: their rays to their nodes miss the new piece of
crack, or the diffraction path round the moved tip is longer than any
support. The MLS functions at a point depend on the cracks only through
the weights w(f·(x − x_I)) with the diffraction (or visibility) factors f,
so a cell keeps its functions when every (point, node) weight is the same
for the old and the new crack segments. A factor can differ only where the
segment point → node crosses a crack segment (a row of the segment table)
that is not in both tables, or a segment with a tip (whose diffraction
path may cross a new segment), and only matters inside the node's support
(outside it the weight is 0 for every factor f ≥ 1 and for f = 0); there
both factors are computed and compared, bit for bit, unless both put the
stretched offset f·(x − x_I) beyond the support (zero weight either way).
Without enrichment (the enriched functions
also depend on the tip positions directly); cavities stay as they were.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray

from ..threads import nparts, run_parts
from .discontinuity import Discontinuities
from .nodes import NodeCloud
from .visibility import listed_segments, pair_factor, segment_meets, segment_sides


@njit(cache=True)
def _inside(dx, dy, isx, isy, wkind):
    """The point lies in the node's support (a hair wider): outside it the
    weight and its gradient are 0 for every factor f ≥ 1 (and f = 0)."""
    if wkind <= 1:
        return abs(dx) * isx < 1.0 + 1e-12 and abs(dy) * isy < 1.0 + 1e-12
    return (dx * dx + dy * dy) * isx * isx < 1.0 + 1e-12


@njit(cache=True)
def _no_weight(f, dx, dy, isx, isy, wkind):
    """The weight with factor f is 0 with its gradient: f = 0 (blocked), or
    the stretched offset f·(x − x_I) clearly outside the support (the spline
    and its slope vanish there; a hair of 1e-12 keeps round-off in the
    kernel's own test from deciding)."""
    if f == 0.0:
        return True
    if wkind <= 1:
        return abs(f * dx) * isx > 1.0 + 1e-12 or abs(f * dy) * isy > 1.0 + 1e-12
    return (f * f) * (dx * dx + dy * dy) * isx * isx > 1.0 + 1e-12


@njit(cache=True)
def _watched_cross(ix, iy, x, y, table, ids, ns, sn, sp, k, q, watch):
    """Segment node k → point q crosses a listed segment flagged in
    ``watch`` (sn, sp: the nodes' and the points' sides of the listed
    segments)."""
    for t in range(ns):
        s = ids[t]
        if watch[s] and sn[k, t] != sp[q, t] and segment_meets(ix, iy, x, y, table[s]):
            return True
    return False


@njit(cache=True, nogil=True)
def _weights_change(p, parts, nodes_x, isupp, xq, nbr, t_old, over_old, watch_old, t_new,
                    over_new, watch_new, diffraction, lam, wkind, out):
    """Groups p, p + parts, … (part p of parts: the groups near a tip cost
    most and lie together) of :func:`weights_change` into out."""
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    for g in range(p, ng, parts):
        io = np.empty(t_old.shape[0], dtype=np.int64)
        jn = np.empty(t_new.shape[0], dtype=np.int64)
        no = listed_segments(over_old, g, io)
        nn = listed_segments(over_new, g, jn)
        if no + nn == 0:
            continue
        so = np.empty((nmax, no), dtype=np.int8)  # sides of the listed segments
        po = np.empty((nq, no), dtype=np.int8)
        sn = np.empty((nmax, nn), dtype=np.int8)
        pn = np.empty((nq, nn), dtype=np.int8)
        nk = segment_sides(nodes_x, xq, nbr, t_old, io, no, g, so, po)
        segment_sides(nodes_x, xq, nbr, t_new, jn, nn, g, sn, pn)
        every = np.arange(max(no, nn))  # each pair tested against every listed segment
        for k in range(nk):
            if out[g]:
                break
            i = nbr[g, k]
            ix = nodes_x[i, 0]
            iy = nodes_x[i, 1]
            for q in range(nq):
                x = xq[g, q, 0]
                y = xq[g, q, 1]
                if not _inside(x - ix, y - iy, isupp[i, 0], isupp[i, 1], wkind):
                    continue  # no weight whatever the factor
                if not (_watched_cross(ix, iy, x, y, t_old, io, no, so, po, k, q, watch_old)
                        or _watched_cross(ix, iy, x, y, t_new, jn, nn, sn, pn, k, q,
                                          watch_new)):
                    continue  # the same segments block it (or none): same factor
                fo = pair_factor(ix, iy, x, y, t_old, io, no, so, po, k, q, every, no,
                                 diffraction, lam)
                fn = pair_factor(ix, iy, x, y, t_new, jn, nn, sn, pn, k, q, every, nn,
                                 diffraction, lam)
                if fo[0] == fn[0] and fo[1] == fn[1] and fo[2] == fn[2]:
                    continue
                wo = _no_weight(fo[0], x - ix, y - iy, isupp[i, 0], isupp[i, 1], wkind)
                if not (wo and _no_weight(fn[0], x - ix, y - iy, isupp[i, 0], isupp[i, 1],
                                          wkind)):
                    out[g] = True
                    break


def _rows(table: ndarray) -> set:
    return {r.tobytes() for r in table}


def weights_change(cloud: NodeCloud, coords: ndarray, xq: ndarray, nbr: ndarray,
                   old: Discontinuities, new: Discontinuities) -> ndarray:
    """(ng,) bool: True where some weight of the groups of points xq
    (ng, nq, 2) to their nodes nbr (ng, nmax, mesh-vertex numbers, −1
    padded) differs between the Discontinuities ``old`` and ``new`` (same
    criterion and power; no enrichment). ``cloud``: the NodeCloud (supports,
    weight kind); coords (nvertices, 2): the mesh vertices."""
    if old.criterion != new.criterion or old.power != new.power:
        raise ValueError("weights_change compares discontinuities with one criterion and power")
    if old.enrich is not None or new.enrich is not None:
        raise ValueError("weights_change does not handle enriched bases")
    isupp = np.ones((coords.shape[0], 2))
    isupp[cloud.index] = 1.0 / cloud.supp
    reach = cloud.reach
    lo = xq.min(axis=1) - reach
    hi = xq.max(axis=1) + reach
    tables, overs, watches = [], [], []
    rows_old, rows_new = _rows(old.table), _rows(new.table)
    for d, other in ((old, rows_new), (new, rows_old)):
        t = np.ascontiguousarray(d.table, dtype=float).reshape(-1, 8)
        slo = np.minimum(t[:, 0:2], t[:, 2:4])
        shi = np.maximum(t[:, 0:2], t[:, 2:4])
        tables.append(t)
        overs.append(((lo[:, None, :] <= shi[None]) & (hi[:, None, :] >= slo[None])).all(axis=2))
        # rows only this table has, and rows with a tip (their paths may cross new rows)
        watches.append(np.array([r.tobytes() not in other or bool(r[6] or r[7]) for r in t],
                                dtype=bool))
    out = np.zeros(xq.shape[0], dtype=np.bool_)
    run_parts(nparts(), _weights_change, np.ascontiguousarray(coords, dtype=float), isupp,
              np.ascontiguousarray(xq, dtype=float), np.ascontiguousarray(nbr, dtype=np.int64),
              tables[0], overs[0], watches[0], tables[1], overs[1], watches[1],
              old.criterion == "diffraction", float(old.power), cloud.wkind, out)
    return out
