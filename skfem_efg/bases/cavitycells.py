"""Quadrature for the part of a cell outside the cavities.

Gauss points of a whole cell with those inside a cavity dropped integrate
a staircase instead of the hole: on a graded pure-EFG grid round a
circular hole the edge stress then reads 5.6 % above Kirsch's (−0.02 %
with this rule, tests/test_cavity_cells.py), and more points per cell
move it by percents either way: the staircase decides, not the
functions. Here a triangle of a cell is cut by the cavity's own boundary:

- a rectangle (or the convex part of a union that is one) by clipping:
  triangle minus rectangle is at most four convex pieces, each fanned
  into triangles with Duffy points, exact;
- a circle by fanning the outside region from a point that sees all its
  boundary: straight edges and circular arcs (x = v + s(γ(t) − v), weight
  s·(γ − v) × γ′, exact geometry, no chords);
- a triangle that two parts cut, or whose region no vertex sees, is split
  in four (up to ``DEPTH`` times); beyond that its Gauss points inside a
  cavity are dropped, the staircase, on 1/256 of a cell's size or less.

Points come as physical (m, 2) points and weights (m,), like the crack
pieces of :mod:`.cutcells`, which calls :func:`outside_rule` on each of
its triangles. Other kinds of cavity keep the staircase.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray

from ..geometry import Circle, Rectangle

#: times a triangle is split in four before its cavity points are just dropped
DEPTH = 8


def _area(poly: ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _ccw(poly: ndarray) -> ndarray:
    return poly if _area(poly) > 0 else poly[::-1]


def _clip(poly: ndarray, n: ndarray, a: float) -> ndarray:
    """The part of convex polygon poly (k, 2) where n·x <= a."""
    if not len(poly):
        return poly
    s = poly @ n - a
    out = []
    k = len(poly)
    for i in range(k):
        p, q, sp, sq = poly[i], poly[(i + 1) % k], s[i], s[(i + 1) % k]
        if sp <= 0:
            out.append(p)
        if sp * sq < 0:
            out.append(p + sp / (sp - sq) * (q - p))
    return np.array(out).reshape(-1, 2)


def _rect_planes(r: Rectangle):
    return [(np.array([-1.0, 0.0]), -r.x0), (np.array([1.0, 0.0]), r.x1),
            (np.array([0.0, -1.0]), -r.y0), (np.array([0.0, 1.0]), r.y1)]


def _relation(tri: ndarray, part) -> int | None:
    """0: the part misses the triangle's interior, 1: contains it, 2: cuts
    it; None for a kind of cavity without an exact rule here (its cells
    keep their Gauss points, those inside dropped)."""
    area = abs(_area(tri))
    tol = 1e-12 * area
    if isinstance(part, Rectangle):
        inner = tri
        for n, a in _rect_planes(part):
            inner = _clip(inner, n, a)
        got = abs(_area(inner)) if len(inner) >= 3 else 0.0
        return 0 if got <= tol else 1 if got >= area - tol else 2
    if isinstance(part, Circle):
        c = np.array([part.cx, part.cy])
        far = np.hypot(*(tri - c).T).max()
        if far <= part.r:
            return 1
        return 2 if _distance(tri, c) < part.r else 0
    return None


def _distance(tri: ndarray, c: ndarray) -> float:
    """Distance from point c to the (closed) triangle."""
    e = np.roll(tri, -1, axis=0) - tri
    cross = e[:, 0] * (c[1] - tri[:, 1]) - e[:, 1] * (c[0] - tri[:, 0])
    if np.all(cross >= 0) or np.all(cross <= 0):
        return 0.0
    t = np.clip(np.einsum("ij,ij->i", c - tri, e) / np.einsum("ij,ij->i", e, e), 0, 1)
    return float(np.hypot(*(tri + t[:, None] * e - c).T).min())


def _gauss(n: int):
    g, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (g + 1), 0.5 * w


def _line(p: ndarray, q: ndarray):
    """The boundary piece p → q: t (m,) -> (γ (m, 2), γ′ (m, 2))."""
    return lambda t: (p + t[:, None] * (q - p), np.broadcast_to(q - p, (t.size, 2)))


def _arc(c: ndarray, r: float, th0: float, th1: float):
    """The circular arc from angle th0 to th1 round c."""
    def f(t):
        th = th0 + t * (th1 - th0)
        cs, sn = np.cos(th), np.sin(th)
        return (c + r * np.stack([cs, sn], axis=1),
                r * (th1 - th0) * np.stack([-sn, cs], axis=1))
    return f


def _sees(v: ndarray, pieces: list, scale: float) -> bool:
    """Whether v sees every boundary piece from inside (the fan's
    Jacobian (γ − v) × γ′ >= 0 along each): the region is star-shaped
    about v."""
    t = np.linspace(0.0, 1.0, 33)
    for f in pieces:
        g, dg = f(t)
        rel = g - v
        if np.any(rel[:, 0] * dg[:, 1] - rel[:, 1] * dg[:, 0] < -1e-12 * scale):
            return False
    return True


def _fan_rule(v: ndarray, pieces: list, n: int):
    """Points and weights of the region star-shaped about v, fanned over
    its boundary pieces (counter-clockwise): x = v + s(γ(t) − v),
    weight w_s w_t s (γ − v) × γ′, n × n Gauss points per piece."""
    s, ws = _gauss(n)
    pts, wts = [], []
    for f in pieces:
        g, dg = f(s)  # the t's: the same Gauss points
        rel = g - v
        jac = rel[:, 0] * dg[:, 1] - rel[:, 1] * dg[:, 0]  # (n,) per t
        if np.abs(jac).max() <= 1e-12 * np.abs(rel).max() * np.abs(dg).max():
            continue  # a piece through v: no area
        pts.append((v[None, None] + s[:, None, None] * rel[None]).reshape(-1, 2))
        wts.append((ws[:, None] * s[:, None] * (ws * jac)[None]).ravel())
    if not pts:  # every piece runs through v: the region has no area
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(pts), np.concatenate(wts)


def _circle_loop(tri: ndarray, c: ndarray, r: float):
    """The boundary of triangle minus disc as one loop, counter-clockwise:
    (points from where the triangle's boundary leaves the disc to where it
    enters it, (θ entry, θ exit) of the arc back, clockwise round c); None
    unless the circle crosses the boundary exactly twice."""
    walk = []  # (point, inside after it?) along the boundary
    for i in range(3):
        p, q = tri[i], tri[(i + 1) % 3]
        d, f = q - p, p - c
        A, B, C = d @ d, 2 * f @ d, f @ f - r * r
        walk.append((p, None))
        disc = B * B - 4 * A * C
        if disc > 0:
            sq = np.sqrt(disc)
            for t in sorted(((-B - sq) / (2 * A), (-B + sq) / (2 * A))):
                if 0 < t < 1:
                    walk.append((p + t * d, 2 * A * t + B < 0))
    cross = [k for k, (_, into) in enumerate(walk) if into is not None]
    if len(cross) != 2 or walk[cross[0]][1] == walk[cross[1]][1]:
        return None
    k = cross[0] if not walk[cross[0]][1] else cross[1]  # the exit
    ring = [walk[k][0]]
    while True:
        k = (k + 1) % len(walk)
        ring.append(walk[k][0])
        if walk[k][1] is not None:
            break
    th_in, th_out = (float(np.arctan2(*(x - c)[::-1])) for x in (ring[-1], ring[0]))
    while th_out > th_in:
        th_out -= 2 * np.pi
    return ring, (th_in, th_out)


def _circle_rule(tri: ndarray, part: Circle, n: int):
    """Exact points and weights of triangle minus disc, or None (not one
    loop, or no point of it sees the whole boundary)."""
    tri = _ccw(tri)
    c = np.array([part.cx, part.cy])
    got = _circle_loop(tri, c, part.r)
    if got is None:
        return None
    ring, (th0, th1) = got
    pieces = [_line(p, q) for p, q in zip(ring[:-1], ring[1:])] + [_arc(c, part.r, th0, th1)]
    scale = abs(_area(tri))
    for v in [*ring[1:-1], np.mean(ring, axis=0)]:
        if _sees(v, pieces, scale):
            return _fan_rule(v, pieces, n)
    return None


def _convex_rule(poly: ndarray, n: int):
    """A convex polygon (counter-clockwise) fanned from its first vertex."""
    return _fan_rule(poly[0], [_line(p, q) for p, q in zip(poly[1:-1], poly[2:])], n)


def _rect_rule(tri: ndarray, part: Rectangle, n: int):
    """Exact points and weights of triangle minus rectangle (convex pieces)."""
    rest = _ccw(tri)
    pts, wts = [], []
    for nrm, a in _rect_planes(part):
        piece = _clip(rest, -nrm, -a)  # outside this side
        if len(piece) >= 3 and _area(piece) > 1e-14 * abs(_area(tri)):
            x, w = _convex_rule(piece, n)
            pts.append(x)
            wts.append(w)
        rest = _clip(rest, nrm, a)
        if len(rest) < 3:
            break
    if not pts:
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(pts), np.concatenate(wts)


def _staircase(tri: ndarray, parts: list, n: int):
    x, w = _convex_rule(_ccw(tri), n)
    keep = np.ones(len(w), dtype=bool)
    for p in parts:
        keep &= ~p.contains(x.T)
    return x[keep], w[keep]


def outside_rule(tri: ndarray, parts: list, n: int, depth: int = 0):
    """Points (m, 2) and weights (m,) of triangle tri (3, 2) minus the
    convex cavity ``parts`` (rectangles and circles), n × n per piece."""
    cutting = []
    for p in parts:
        rel = _relation(tri, p)
        if rel == 1:
            return np.zeros((0, 2)), np.zeros(0)
        if rel == 2:
            cutting.append(p)
    if not cutting:
        return None  # untouched: the caller keeps its own rule
    if len(cutting) == 1:
        p = cutting[0]
        got = _rect_rule(tri, p, n) if isinstance(p, Rectangle) else _circle_rule(tri, p, n)
        if got is not None:
            return got
    if depth >= DEPTH:
        return _staircase(tri, cutting, n)
    a, b, c = tri
    ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
    out = []
    for t in (np.array(t) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))):
        got = outside_rule(t, cutting, n, depth + 1)
        out.append(got if got is not None else _convex_rule(_ccw(t), n))
    return np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out])


def cells_cut_by(mesh, cells: ndarray, cavities) -> ndarray:
    """The cells (of ``cells``) whose interior a cavity's boundary crosses."""
    cells = np.asarray(cells, dtype=np.int64)
    parts = [p for cav in cavities for p in cav.parts() if isinstance(p, (Circle, Rectangle))]
    if not parts or not cells.size:
        return np.zeros(0, dtype=np.int64)
    pc = mesh.p[:, mesh.t[:, cells]]  # (2, 4, n)
    lo, hi = pc.min(axis=1), pc.max(axis=1)
    out = np.zeros(cells.size, dtype=bool)
    for p in parts:
        box = p.box()
        near = np.nonzero(((lo < box[2:, None]) & (hi > box[:2, None])).all(axis=0) & ~out)[0]
        for k in near:
            out[k] = 2 in _quad_relations(pc[:, :, k].T, p)
    return cells[out]


def _quad_relations(quad: ndarray, part) -> tuple:
    """:func:`_relation` of the convex cell polygon quad (4, 2)'s two triangles."""
    return _relation(quad[[0, 1, 2]], part), _relation(quad[[0, 2, 3]], part)


def touches(quad: ndarray, part) -> bool:
    """Whether cavity part ``part`` holds some of the convex cell polygon
    quad (4, 2): its boundary crosses the cell, or the cell lies inside."""
    rel = _quad_relations(quad, part)
    return 1 in rel or 2 in rel
