"""Cracks and cavities: plane geometry with no FE or EFG knowledge.

- :class:`Crack`: a polyline with a tip at its start, its end, both or
  neither (a crack from a free edge has one tip).
- :class:`Rectangle`, :class:`Circle` and :class:`Union` cavities.
- :func:`blocked`: vectorised visibility, whether the straight segments
  p → q cross any crack or cavity (S2.57).

Degenerate cases are decided by fixed rules, so results never depend on
round-off: a point exactly on a crack line belongs to the side its left
normal points to; a segment through an interior vertex of a polyline is
blocked once; a segment through a crack tip, or along the crack line, is
not blocked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from numpy import ndarray

TIPS = ("start", "end", "both", "none")


@dataclass(frozen=True)
class Crack:
    """A crack polyline.

    points : (k, 2) vertices, k ≥ 2; tips : which ends are crack tips:
    "both" (an interior crack), "end" (a crack from a free edge at the
    first vertex), "start", or "none".
    """

    points: ndarray
    tips: str = "both"
    name: str = "crack"

    def __post_init__(self):
        p = np.asarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
            raise ValueError(f"crack {self.name!r}: points must have shape (k >= 2, 2), "
                             f"got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError(f"crack {self.name!r}: non-finite coordinates")
        if self.tips not in TIPS:
            raise ValueError(f"crack {self.name!r}: tips must be one of {TIPS}, got {self.tips!r}")
        seg = np.diff(p, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        scale = max(np.ptp(p, axis=0).max(), 1e-300)
        short = np.nonzero(length <= 1e-12 * scale)[0]
        if short.size:
            raise ValueError(f"crack {self.name!r}: segment {short[0]} has zero length "
                             f"(vertices {short[0]} and {short[0] + 1} coincide)")
        object.__setattr__(self, "points", p)
        k = p.shape[0] - 1
        for i in range(k):
            for j in range(i + 2, k):
                if _segments_cross(p[i], p[i + 1], p[j], p[j + 1]):
                    raise ValueError(f"crack {self.name!r} intersects itself (segments {i} "
                                     f"and {j})")

    @property
    def segments(self) -> ndarray:
        """(k, 2, 2): segment i from points[i] to points[i + 1]."""
        return np.stack([self.points[:-1], self.points[1:]], axis=1)

    @property
    def tip_points(self) -> list:
        """[(tip position (2,), unit direction of growth (2,)), ...]."""
        out = []
        p = self.points
        if self.tips in ("start", "both"):
            d = p[0] - p[1]
            out.append((p[0].copy(), d / np.hypot(*d)))
        if self.tips in ("end", "both"):
            d = p[-1] - p[-2]
            out.append((p[-1].copy(), d / np.hypot(*d)))
        return out

    @property
    def length(self) -> float:
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum())


def _segments_cross(a, b, c, d) -> bool:
    """Closed segments ab and cd share a point (used for validation): a
    proper crossing, an end on the other segment (a T or a shared end) or a
    collinear overlap; orientations within 1e-12 of the squared length
    scale count as zero."""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))
    tol = 1e-12 * max(np.sum((b - a) ** 2), np.sum((d - c) ** 2))
    o = [orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)]
    o = [0.0 if abs(v) <= tol else v for v in o]
    if o[0] * o[1] < 0 and o[2] * o[3] < 0:
        return True

    eps = np.sqrt(tol)

    def within(p, q, r):  # r, collinear with pq, lies on the closed segment
        return (min(p[0], q[0]) - eps <= r[0] <= max(p[0], q[0]) + eps
                and min(p[1], q[1]) - eps <= r[1] <= max(p[1], q[1]) + eps)

    return ((o[0] == 0 and within(a, b, c)) or (o[1] == 0 and within(a, b, d))
            or (o[2] == 0 and within(c, d, a)) or (o[3] == 0 and within(c, d, b)))


def cracks_overlap(c1: Crack, c2: Crack) -> bool:
    """Whether two cracks share a point."""
    for a, b in c1.segments:
        for c, d in c2.segments:
            if _segments_cross(a, b, c, d):
                return True
    return False


# --------------------------------------------------------------------------
# cavities
# --------------------------------------------------------------------------


class Cavity:
    """Base class: ``contains(x)`` for points (2, ...) and ``blocks(p, q)``
    for segments (both (2, ...)), True where the segment meets the interior."""

    def contains(self, x: ndarray) -> ndarray:
        raise NotImplementedError

    def blocks(self, p: ndarray, q: ndarray) -> ndarray:
        raise NotImplementedError

    def parts(self) -> list:
        return [self]


@dataclass(frozen=True)
class Rectangle(Cavity):
    """Open rectangle (x0, x1) × (y0, y1)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def __post_init__(self):
        if not (self.x0 < self.x1 and self.y0 < self.y1):
            raise ValueError(f"rectangle cavity needs x0 < x1 and y0 < y1, got {self}")

    def contains(self, x):
        return (x[0] > self.x0) & (x[0] < self.x1) & (x[1] > self.y0) & (x[1] < self.y1)

    def blocks(self, p, q):
        # Liang–Barsky clipping of the segment against the open box
        d = q - p
        t0 = np.zeros(np.broadcast(p[0], q[0]).shape)
        t1 = np.ones_like(t0)
        for k, lo, hi in ((0, self.x0, self.x1), (1, self.y0, self.y1)):
            with np.errstate(divide="ignore", invalid="ignore"):
                ta = (lo - p[k]) / d[k]
                tb = (hi - p[k]) / d[k]
            tmin = np.where(d[k] != 0, np.minimum(ta, tb), -np.inf)
            tmax = np.where(d[k] != 0, np.maximum(ta, tb), np.inf)
            inside = (p[k] > lo) & (p[k] < hi)
            tmin = np.where((d[k] == 0) & ~inside, np.inf, tmin)
            t0 = np.maximum(t0, tmin)
            t1 = np.minimum(t1, tmax)
        return t1 - t0 > 1e-12


@dataclass(frozen=True)
class Circle(Cavity):
    """Open disc of centre (cx, cy) and radius r."""

    cx: float
    cy: float
    r: float

    def __post_init__(self):
        if not self.r > 0:
            raise ValueError(f"circle cavity needs a positive radius, got {self.r}")

    def contains(self, x):
        return (x[0] - self.cx) ** 2 + (x[1] - self.cy) ** 2 < self.r**2

    def blocks(self, p, q):
        d = q - p
        dd = d[0] ** 2 + d[1] ** 2
        fx, fy = p[0] - self.cx, p[1] - self.cy
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(-(fx * d[0] + fy * d[1]) / dd, 0.0, 1.0)
        t = np.where(dd > 0, t, 0.0)
        cx = fx + t * d[0]
        cy = fy + t * d[1]
        return cx * cx + cy * cy < self.r**2 * (1 - 1e-12)


@dataclass(frozen=True)
class Union(Cavity):
    """Union of cavities (the seed's tunnel: a rectangle and a circle)."""

    members: tuple

    def __post_init__(self):
        if not self.members or not all(isinstance(m, Cavity) for m in self.members):
            raise ValueError("a cavity union needs one or more cavities")

    def contains(self, x):
        out = self.members[0].contains(x)
        for m in self.members[1:]:
            out = out | m.contains(x)
        return out

    def blocks(self, p, q):
        out = self.members[0].blocks(p, q)
        for m in self.members[1:]:
            out = out | m.blocks(p, q)
        return out

    def parts(self):
        return [q for m in self.members for q in m.parts()]


# --------------------------------------------------------------------------
# visibility across cracks
# --------------------------------------------------------------------------


def crack_segment_table(cracks) -> ndarray:
    """(ns, 8) rows (ax, ay, bx, by, lo_open, hi_closed, start_tip, end_tip)
    of all crack segments; lo_open / hi_closed flag how the ends count (tips
    are open, interior joints belong to the next segment), start_tip /
    end_tip whether an end is a crack tip."""
    rows = []
    for c in cracks:
        seg = c.segments
        k = seg.shape[0]
        for i in range(k):
            start_tip = i == 0 and c.tips in ("start", "both")
            end_tip = i == k - 1 and c.tips in ("end", "both")
            last = i == k - 1
            rows.append([*seg[i, 0], *seg[i, 1], 1.0 if start_tip else 0.0,
                         1.0 if (last and not end_tip) else 0.0, 1.0 if start_tip else 0.0,
                         1.0 if end_tip else 0.0])
    return np.array(rows, dtype=float).reshape(-1, 8)


@njit(cache=True, inline="always")
def _side(ax, ay, bx, by, px, py):
    """+1 left of a→b or on the line, −1 right."""
    o = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return 1 if o >= 0.0 else -1


@njit(cache=True, inline="always")
def _crosses(px, py, qx, qy, s):
    """Segment p→q crosses crack segment s (row of the table)."""
    if _side(s[0], s[1], s[2], s[3], px, py) == _side(s[0], s[1], s[2], s[3], qx, qy):
        return False
    return _meets(px, py, qx, qy, s)


@njit(cache=True, inline="always")
def _sides(nodes_x, xq, nbr, table, ids, ns, g, sn, sp):
    """Sides (_side) of group g's nodes, sn (nmax, ns), and points, sp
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


@njit(cache=True, inline="always")
def _meets(px, py, qx, qy, s):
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


@njit(cache=True, inline="always")
def _listed(over, g, ids):
    """The segments flagged for group g in ``over`` into ``ids``; their count."""
    k = 0
    for s in range(over.shape[1]):
        if over[g, s]:
            ids[k] = s
            k += 1
    return k


@njit(cache=True, inline="always")
def _blocked_by_any(px, py, qx, qy, table, ids, ns, skip):
    """Segment p→q crosses a listed crack segment other than ``skip``."""
    for t in range(ns):
        s = ids[t]
        if s != skip and _crosses(px, py, qx, qy, table[s]):
            return True
    return False


@njit(cache=True, inline="always")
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


@njit(cache=True, parallel=True)
def crack_factors(nodes_x, xq, nbr, table, over, lam, diffraction):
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
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    out = np.zeros((3, ng, nmax, nq))
    out[0] = 1.0
    for g in prange(ng):
        ids = np.empty(table.shape[0], dtype=np.int64)
        ns = _listed(over, g, ids)
        if ns == 0:
            continue
        sn = np.empty((nmax, ns), dtype=np.int8)
        sp = np.empty((nq, ns), dtype=np.int8)
        nk = _sides(nodes_x, xq, nbr, table, ids, ns, g, sn, sp)
        for k in range(nk):
            i = nbr[g, k]
            ix = nodes_x[i, 0]
            iy = nodes_x[i, 1]
            for q in range(nq):
                f, fx, fy = _pair_factor(ix, iy, xq[g, q, 0], xq[g, q, 1], table, ids, ns,
                                         sn, sp, k, q, diffraction, lam)
                if f != 1.0 or fx != 0.0 or fy != 0.0:
                    out[0, g, k, q] = f
                    out[1, g, k, q] = fx
                    out[2, g, k, q] = fy
    return out


@njit(cache=True, inline="always")
def _pair_factor(ix, iy, x, y, table, ids, ns, sn, sp, k, q, diffraction, lam):
    """(f, ∂f/∂x, ∂f/∂y) of node k, at (ix, iy), at point q, at (x, y), for
    the listed segments ``ids[:ns]`` of the table, given the nodes' and the
    points' sides of them, sn (nmax, ns) and sp (nq, ns) (see
    :func:`crack_factors`)."""
    nblock = 0
    sb = -1
    for t in range(ns):
        if sn[k, t] != sp[q, t] and _meets(ix, iy, x, y, table[ids[t]]):
            nblock += 1
            sb = ids[t]
            if not diffraction:
                break
    if nblock == 0:
        return 1.0, 0.0, 0.0
    if not diffraction:
        return 0.0, 0.0, 0.0
    return _diffracted(ix, iy, x, y, table, ids, ns, nblock, sb, lam)


def crack_diffraction(nodes_x, xq, nbr, table, over, lam) -> ndarray:
    """Diffraction factors (3, ng, nmax, nq) (see :func:`crack_factors`)."""
    return crack_factors(nodes_x, xq, nbr, table, over, float(lam), True)


def crack_visibility(nodes_x, xq, nbr, table, over) -> ndarray:
    """(ng, nmax, nq) True where node nbr[g, k] sees point xq[g, q] (no crack
    segment between; see :func:`crack_factors`)."""
    return crack_factors(nodes_x, xq, nbr, table, over, 1.0, False)[0] != 0.0


def blocked(p: ndarray, q: ndarray, cracks=(), cavities=()) -> ndarray:
    """Whether segments p → q (both (2, n)) cross a crack or a cavity."""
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
