"""Cracks and cavities: plane geometry with no FE or EFG knowledge.

- :class:`Crack`: a polyline with a tip at its start, its end, both or
  neither (a crack from a free edge has one tip).
- :class:`Rectangle`, :class:`Circle` and :class:`Union` cavities.
- :func:`crack_segment_table`: the segments of cracks as one array, the
  input of the visibility kernels (:mod:`skfem_efg.bases.visibility`).
- :func:`segments_cross`, :func:`cracks_overlap`: validation.

Degenerate cases are decided by fixed rules, so results never depend on
round-off: a point exactly on a crack line belongs to the side its left
normal points to; a segment through an interior vertex of a polyline is
blocked once; a segment through a crack tip, or along the crack line, is
not blocked.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy import ndarray

from .checks import real_number

TIPS = ("start", "end", "both", "none")


@dataclass(frozen=True)
class Crack:
    """A crack polyline.

    points : (k, 2) vertices, k ≥ 2; tips : which ends are crack tips:
    "both" (an interior crack), "end" (a crack from a free edge at the
    first vertex), "start", or "none". A model refuses a tip on the
    body's boundary: an edge crack's mouth is not a tip. Cracks of one
    model need names of their own.
    """

    points: ndarray
    tips: str = "both"
    name: str = "crack"

    def __post_init__(self) -> None:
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
        cross = seg[:-1, 0] * seg[1:, 1] - seg[:-1, 1] * seg[1:, 0]
        dot = np.sum(seg[:-1] * seg[1:], axis=1)
        square = np.maximum(length[:-1], length[1:]) ** 2
        fold = np.nonzero((np.abs(cross) <= 1e-12 * square) & (dot < 0))[0]
        if fold.size:
            i = int(fold[0])
            raise ValueError(f"crack {self.name!r} folds back on itself at vertex {i + 1} "
                             f"{tuple(float(v) for v in p[i + 1])}: segments {i} and {i + 1} "
                             f"overlap")
        hit = _first_crossing(p)  # each segment against the ones after its neighbour
        if hit is not None:
            raise ValueError(f"crack {self.name!r} intersects itself (segments {hit[0]} "
                             f"and {hit[1]})")

    @property
    def segments(self) -> ndarray:
        """(k, 2, 2): segment i from points[i] to points[i + 1]."""
        return np.stack([self.points[:-1], self.points[1:]], axis=1)

    @property
    def tip_points(self) -> list[tuple[ndarray, ndarray]]:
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
        """Total length of the polyline."""
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum())


def segments_cross(a: ndarray, b: ndarray, c: ndarray, d: ndarray) -> bool:
    """Closed segments ab and cd (end points (2,)) share a point: a
    proper crossing, an end on the other segment (a T or a shared end) or a
    collinear overlap; orientations within 1e-12 of the squared length
    scale count as zero."""
    c, d = (np.asarray(v, dtype=float).reshape(1, 2) for v in (c, d))
    return bool(segments_cross_many(a, b, c, d)[0])


def segments_cross_many(a: ndarray, b: ndarray, c: ndarray, d: ndarray) -> ndarray:
    """:func:`segments_cross` of segments ab and cd whose end points (…, 2)
    broadcast against each other: one ab (2,) against each c[j]d[j]
    ((n, 2)) gives (n,), a[:, None] against c[None] every pair; bool."""
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - \
            (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    tol = 1e-12 * np.maximum(np.sum((b - a) ** 2, axis=-1), np.sum((d - c) ** 2, axis=-1))
    o = [orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)]
    o = [np.where(np.abs(v) <= tol, 0.0, v) for v in o]
    eps = np.sqrt(tol)[..., None]

    def within(p, q, r):  # r, collinear with pq, lies on the closed segment
        lo, hi = np.minimum(p, q) - eps, np.maximum(p, q) + eps
        return np.all((lo <= r) & (r <= hi), axis=-1)

    return (((o[0] * o[1] < 0) & (o[2] * o[3] < 0))
            | ((o[0] == 0) & within(a, b, c)) | ((o[1] == 0) & within(a, b, d))
            | ((o[2] == 0) & within(c, d, a)) | ((o[3] == 0) & within(c, d, b)))


def _first_crossing(p: ndarray, rows: int = 256) -> tuple[int, int] | None:
    """The first pair (i, j), j ≥ i + 2, of crossing segments of the
    polyline p (k + 1, 2) in row order, or None; ``rows`` segments against
    all at a time (memory O(rows · k))."""
    a, b = p[:-1], p[1:]
    k = a.shape[0]
    for i0 in range(0, max(k - 2, 0), rows):
        i1 = min(i0 + rows, k - 2)
        hit = segments_cross_many(a[i0:i1, None], b[i0:i1, None], a[None], b[None])
        hit &= np.arange(k)[None, :] >= np.arange(i0, i1)[:, None] + 2
        if hit.any():
            i, j = np.argwhere(hit)[0]
            return i0 + int(i), int(j)
    return None


def cracks_overlap(c1: Crack, c2: Crack) -> bool:
    """Whether two cracks share a point."""
    p, q = c1.points, c2.points
    return bool(segments_cross_many(p[:-1, None], p[1:, None], q[None, :-1], q[None, 1:]).any())


# --------------------------------------------------------------------------
# cavities
# --------------------------------------------------------------------------


class Cavity:
    """Base class: ``contains(x)`` for points (2, ...) and ``blocks(p, q)``
    for segments (both (2, ...)), True where the segment meets the interior."""

    def contains(self, x: ndarray) -> ndarray:
        """(...) bool: True at points x (2, ...) inside the (open) cavity."""
        raise NotImplementedError

    def blocks(self, p: ndarray, q: ndarray) -> ndarray:
        """(...) bool: True where the segment p → q (both (2, ...)) meets
        the interior."""
        raise NotImplementedError

    def parts(self) -> list:
        """The convex pieces (a :class:`Union` has several)."""
        return [self]

    def box(self) -> ndarray:
        """(xmin, ymin, xmax, ymax) of the cavity (of all its parts)."""
        parts = self.parts()
        if parts == [self]:
            raise NotImplementedError(f"{type(self).__name__} has no box()")
        b = np.array([p.box() for p in parts])
        return np.array([b[:, 0].min(), b[:, 1].min(), b[:, 2].max(), b[:, 3].max()])

    def inner_point(self) -> ndarray:
        """(2,) a point inside a convex cavity (its centre)."""
        raise NotImplementedError


@dataclass(frozen=True)
class Rectangle(Cavity):
    """Open rectangle (x0, x1) × (y0, y1)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def __post_init__(self) -> None:
        for key in ("x0", "y0", "x1", "y1"):
            real_number(getattr(self, key), f"rectangle cavity: {key}")
        if not (self.x0 < self.x1 and self.y0 < self.y1):
            raise ValueError(f"rectangle cavity needs x0 < x1 and y0 < y1, got {self}")

    def inner_point(self) -> ndarray:
        return np.array([0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1)], dtype=float)

    def box(self) -> ndarray:
        return np.array([self.x0, self.y0, self.x1, self.y1], dtype=float)

    def contains(self, x: ndarray) -> ndarray:
        return (x[0] > self.x0) & (x[0] < self.x1) & (x[1] > self.y0) & (x[1] < self.y1)

    def blocks(self, p: ndarray, q: ndarray) -> ndarray:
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

    def __post_init__(self) -> None:
        for key in ("cx", "cy", "r"):
            real_number(getattr(self, key), f"circle cavity: {key}")
        if not self.r > 0:
            raise ValueError(f"circle cavity needs a positive radius, got {self.r}")

    def inner_point(self) -> ndarray:
        return np.array([self.cx, self.cy], dtype=float)

    def box(self) -> ndarray:
        return np.array([self.cx - self.r, self.cy - self.r, self.cx + self.r,
                         self.cy + self.r], dtype=float)

    def contains(self, x: ndarray) -> ndarray:
        return (x[0] - self.cx) ** 2 + (x[1] - self.cy) ** 2 < self.r**2

    def blocks(self, p: ndarray, q: ndarray) -> ndarray:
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

    def __post_init__(self) -> None:
        if not self.members or not all(isinstance(m, Cavity) for m in self.members):
            raise ValueError("a cavity union needs one or more cavities")

    def contains(self, x: ndarray) -> ndarray:
        out = self.members[0].contains(x)
        for m in self.members[1:]:
            out = out | m.contains(x)
        return out

    def blocks(self, p: ndarray, q: ndarray) -> ndarray:
        out = self.members[0].blocks(p, q)
        for m in self.members[1:]:
            out = out | m.blocks(p, q)
        return out

    def parts(self) -> list:
        return [q for m in self.members for q in m.parts()]


# --------------------------------------------------------------------------
# crack segments as one table
# --------------------------------------------------------------------------


def crack_segment_table(cracks: Sequence[Crack]) -> ndarray:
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
