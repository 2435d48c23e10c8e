"""Which nodes a point sees across cracks: visibility and diffraction
weight factors (S2.57–S2.58), numba kernels.

The MLS weight of node I at point x is taken at f·(x − x_I) with a factor
f (x) per (point, node) pair: f = 1 where the segment x_I → x crosses no
crack, f = 0 where it is blocked (visibility), or f = ((s₁ + s₂)/s₀)^λ
where it passes round a single crack tip (diffraction, Organ, Fleming,
Terry & Belytschko 1996). Cracks come as the segment table of
:func:`skfem_efg.geometry.crack_segment_table`; the same rules decide
degenerate cases as there (a point on a crack line lies on its left side,
a segment through a tip is not blocked, through an interior vertex it is
blocked once). :func:`blocked` answers the same question for straight
segments against cracks and cavities.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy import ndarray

from ..geometry import Cavity, Crack, crack_segment_table
from ..threads import nparts, run_parts


@njit(cache=True)
def _side(ax, ay, bx, by, px, py):
    """+1 left of a→b or on the line, −1 right."""
    o = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return 1 if o >= 0.0 else -1


@njit(cache=True)
def _crosses(px, py, qx, qy, s):
    """Segment p→q crosses crack segment s (row of the table)."""
    if _side(s[0], s[1], s[2], s[3], px, py) == _side(s[0], s[1], s[2], s[3], qx, qy):
        return False
    return segment_meets(px, py, qx, qy, s)


@njit(cache=True)
def segment_sides(nodes_x: ndarray, xq: ndarray, nbr: ndarray, table: ndarray, ids: ndarray,
                  ns: int, g: int, sn: ndarray, sp: ndarray) -> int:
    """Sides (:func:`_side`) of group g's nodes, sn (nmax, ns), and points, sp
    (nq, ns), of its listed segments; returns the node count."""
    nk = 0
    for k in range(nbr.shape[1]):
        i = nbr[g, k]
        if i < 0:
            break
        nk += 1
        for t in range(ns):
            r = table[ids[t]]
            sn[k, t] = _side(r[0], r[1], r[2], r[3], nodes_x[i, 0], nodes_x[i, 1])
    for q in range(xq.shape[1]):
        for t in range(ns):
            r = table[ids[t]]
            sp[q, t] = _side(r[0], r[1], r[2], r[3], xq[g, q, 0], xq[g, q, 1])
    return nk


@njit(cache=True)
def segment_meets(px: float, py: float, qx: float, qy: float, s: ndarray) -> bool:
    """With p and q on opposite sides of the line of crack segment s: the
    line p→q meets the segment (within its open/closed ends)."""
    ax, ay, bx, by, lo_open, hi_closed = s[0], s[1], s[2], s[3], s[4], s[5]
    # parameter along a→b where the line p→q crosses
    ex = bx - ax
    ey = by - ay
    dx = qx - px
    dy = qy - py
    den = ex * dy - ey * dx
    if den == 0.0:
        return False
    u = ((px - ax) * dy - (py - ay) * dx) / den
    lo_ok = u > 0.0 if lo_open > 0 else u >= 0.0
    hi_ok = u <= 1.0 if hi_closed > 0 else u < 1.0
    return lo_ok and hi_ok


@njit(cache=True)
def listed_segments(over: ndarray, g: int, ids: ndarray) -> int:
    """The segments flagged for group g in ``over`` into ``ids``; their count."""
    k = 0
    for s in range(over.shape[1]):
        if over[g, s]:
            ids[k] = s
            k += 1
    return k


@njit(cache=True)
def _blocked_by_any(px, py, qx, qy, table, ids, ns, skip):
    """Segment p→q crosses a listed crack segment other than ``skip``."""
    for t in range(ns):
        s = ids[t]
        if s != skip and _crosses(px, py, qx, qy, table[s]):
            return True
    return False


@njit(cache=True)
def _diffracted(ix, iy, x, y, table, ids, ns, nblock, sb, lam):
    """(f, ∂f/∂x, ∂f/∂y) of node (ix, iy) at point (x, y) whose segment
    crosses ``nblock`` ≥ 1 of the listed crack segments, the last being sb
    (see :func:`crack_factors`)."""
    if nblock > 1 or (table[sb, 6] == 0.0 and table[sb, 7] == 0.0):
        return 0.0, 0.0, 0.0
    best = np.inf
    cx = 0.0
    cy = 0.0
    s1 = 0.0
    s2 = 0.0
    for end in range(2):
        if table[sb, 6 + end] == 0.0:
            continue
        tx = table[sb, 2 * end]
        ty = table[sb, 2 * end + 1]
        a1 = np.hypot(ix - tx, iy - ty)
        a2 = np.hypot(x - tx, y - ty)
        if a1 + a2 < best:
            best = a1 + a2
            cx = tx
            cy = ty
            s1 = a1
            s2 = a2
    # the paths end at the tip of segment sb, which they can meet only
    # there: leave sb out, or round-off in the crossing parameter at the
    # tip (u = 1) decides between f and 0
    if _blocked_by_any(ix, iy, cx, cy, table, ids, ns, sb) or _blocked_by_any(
            cx, cy, x, y, table, ids, ns, sb):
        return 0.0, 0.0, 0.0
    s0 = np.hypot(x - ix, y - iy)
    if s0 <= 0.0 or s2 <= 0.0:
        return 0.0, 0.0, 0.0
    ratio = (s1 + s2) / s0
    if lam == 2.0:  # the default: no pow
        f = ratio * ratio
        c = 2.0 * ratio / (s0 * s0)
    else:
        f = ratio**lam
        c = lam * ratio ** (lam - 1.0) / (s0 * s0)
    return (f, c * ((x - cx) / s2 * s0 - (s1 + s2) * (x - ix) / s0),
            c * ((y - cy) / s2 * s0 - (s1 + s2) * (y - iy) / s0))


@njit(cache=True)
def node_segments(ix: float, iy: float, box: ndarray, table: ndarray, ids: ndarray, ns: int,
                  sn: ndarray, k: int, split: ndarray, out: ndarray) -> int:
    """The listed segments (positions t in ``ids[:ns]``) that can block a
    segment from node k at (ix, iy) to one of a group's points, into
    ``out``; their count. A segment can only where its box meets the box
    of the node and the points (``box``: x0, y0, x1, y1), padded by 1e-9 of
    the two boxes' size against round-off, and where the points are not
    all on the node's side of its line (``split[t]``: 0 points on both
    sides, else the side all are on)."""
    n = 0
    x0 = min(box[0], ix)
    y0 = min(box[1], iy)
    x1 = max(box[2], ix)
    y1 = max(box[3], iy)
    for t in range(ns):
        if split[t] != 0 and split[t] == sn[k, t]:
            continue
        r = table[ids[t]]
        pad = 1e-9 * (x1 - x0 + y1 - y0 + abs(r[2] - r[0]) + abs(r[3] - r[1]))
        if (min(r[0], r[2]) > x1 + pad or max(r[0], r[2]) < x0 - pad
                or min(r[1], r[3]) > y1 + pad or max(r[1], r[3]) < y0 - pad):
            continue
        out[n] = t
        n += 1
    return n


@njit(cache=True)
def pair_factor(ix: float, iy: float, x: float, y: float, table: ndarray, ids: ndarray, ns: int,
                sn: ndarray, sp: ndarray, k: int, q: int, near: ndarray, nnear: int,
                diffraction: bool, lam: float) -> tuple[float, float, float]:
    """(f, ∂f/∂x, ∂f/∂y) of node k, at (ix, iy), at point q, at (x, y), for
    the listed segments ``ids[:ns]`` of the table, given the nodes' and the
    points' sides of them, sn (nmax, ns) and sp (nq, ns) (see
    :func:`crack_factors`). The pair's own crossing is tested against the
    positions ``near[:nnear]`` in ``ids`` only (all of them, or those
    :func:`node_segments` keeps: the others cannot meet it); the diffracted
    paths test every listed segment."""
    nblock = 0
    sb = -1
    for j in range(nnear):
        t = near[j]
        if sn[k, t] != sp[q, t] and segment_meets(ix, iy, x, y, table[ids[t]]):
            nblock += 1
            sb = ids[t]
            if not diffraction:
                break
    if nblock == 0:
        return 1.0, 0.0, 0.0
    if not diffraction:
        return 0.0, 0.0, 0.0
    return _diffracted(ix, iy, x, y, table, ids, ns, nblock, sb, lam)


@njit(cache=True)
def _group_box(xq, g, sp, ns, box, split):
    """The box of group g's points (x0, y0, x1, y1) and, per listed
    segment, the side all its points are on (0 when on both)."""
    nq = xq.shape[1]
    box[0] = box[2] = xq[g, 0, 0]
    box[1] = box[3] = xq[g, 0, 1]
    for q in range(1, nq):
        box[0] = min(box[0], xq[g, q, 0])
        box[1] = min(box[1], xq[g, q, 1])
        box[2] = max(box[2], xq[g, q, 0])
        box[3] = max(box[3], xq[g, q, 1])
    for t in range(ns):
        side = sp[0, t]
        for q in range(1, nq):
            if sp[q, t] != side:
                side = 0
                break
        split[t] = side


@njit(cache=True, nogil=True)
def _factors_part(p, parts, nodes_x, xq, nbr, table, over, lam, diffraction, out):
    """Groups p, p + parts, … (part p of parts: the groups near a tip cost
    most and lie together) of :func:`crack_factors` into out (set to f = 1,
    ∂f = 0 before)."""
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    box = np.empty(4)
    for g in range(p, ng, parts):
        ids = np.empty(table.shape[0], dtype=np.int64)
        ns = listed_segments(over, g, ids)
        if ns == 0:
            continue
        sn = np.empty((nmax, ns), dtype=np.int8)
        sp = np.empty((nq, ns), dtype=np.int8)
        split = np.empty(ns, dtype=np.int8)
        near = np.empty(ns, dtype=np.int64)
        nk = segment_sides(nodes_x, xq, nbr, table, ids, ns, g, sn, sp)
        _group_box(xq, g, sp, ns, box, split)
        for k in range(nk):
            i = nbr[g, k]
            ix = nodes_x[i, 0]
            iy = nodes_x[i, 1]
            nnear = node_segments(ix, iy, box, table, ids, ns, sn, k, split, near)
            if nnear == 0:
                continue
            for q in range(nq):
                f, fx, fy = pair_factor(ix, iy, xq[g, q, 0], xq[g, q, 1], table, ids, ns, sn,
                                        sp, k, q, near, nnear, diffraction, lam)
                if f != 1.0 or fx != 0.0 or fy != 0.0:
                    out[0, g, k, q] = f
                    out[1, g, k, q] = fx
                    out[2, g, k, q] = fy


def crack_factors(nodes_x: ndarray, xq: ndarray, nbr: ndarray, table: ndarray, over: ndarray,
                  lam: float, diffraction: bool) -> ndarray:
    """Weight factors (f, ∂f/∂x, ∂f/∂y), one (3, ng, nmax, nq) array, of
    node nbr[g, k] at point xq[g, q] for the crack segments of ``table``.

    Visibility (``diffraction`` False): f = 0 where the segment node → point
    crosses a crack segment, else 1. Diffraction (Organ, Fleming, Terry &
    Belytschko 1996): where it crosses only the segment of a crack tip x_c
    and the path node → x_c → point is clear, the weight is taken at the
    distance s₀ f with f = ((s₁ + s₂)/s₀)^λ, s₀ = |x − x_I|, s₁ = |x_I − x_c|,
    s₂ = |x − x_c|: continuous around the tip, unlike visibility; other
    blocked pairs get f = 0. ``over`` (ng, nsegments) flags the segments
    that can lie between group g's points and their nodes: the box of the
    points padded by the support reach meets the segment's box (a tip
    outside that box is farther than the reach, and its pairs get no weight
    either way, since λ ≥ 1); the others are not tested."""
    out = np.zeros((3, xq.shape[0], nbr.shape[1], xq.shape[1]))
    out[0] = 1.0
    run_parts(nparts(), _factors_part, nodes_x, xq, nbr, table, over, lam, diffraction, out)
    return out


def crack_diffraction(nodes_x: ndarray, xq: ndarray, nbr: ndarray, table: ndarray,
                      over: ndarray, lam: float) -> ndarray:
    """Diffraction factors (3, ng, nmax, nq) (see :func:`crack_factors`)."""
    return crack_factors(nodes_x, xq, nbr, table, over, float(lam), True)


def crack_visibility(nodes_x: ndarray, xq: ndarray, nbr: ndarray, table: ndarray,
                     over: ndarray) -> ndarray:
    """(ng, nmax, nq) True where node nbr[g, k] sees point xq[g, q] (no crack
    segment between; see :func:`crack_factors`)."""
    return crack_factors(nodes_x, xq, nbr, table, over, 1.0, False)[0] != 0.0


def blocked(p: ndarray, q: ndarray, cracks: Sequence[Crack] = (),
            cavities: Sequence[Cavity] = ()) -> ndarray:
    """(n,) bool: whether the segments p → q (both (2, n)) cross a crack or
    meet a cavity."""
    p = np.asarray(p, dtype=float).reshape(2, -1)
    q = np.asarray(q, dtype=float).reshape(2, -1)
    out = np.zeros(p.shape[1], dtype=bool)
    if cracks:
        table = crack_segment_table(cracks)
        vis = crack_visibility(np.ascontiguousarray(p.T), np.ascontiguousarray(q.T[:, None, :]),
                               np.arange(p.shape[1], dtype=np.int64)[:, None], table,
                               np.ones((p.shape[1], table.shape[0]), dtype=np.bool_))
        out |= ~vis[:, 0, 0]
    for cav in cavities:
        out |= cav.blocks(p, q)
    return out
