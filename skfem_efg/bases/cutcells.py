"""Quadrature for cells that a crack cuts or whose tip lies near.

Gauss points of a whole cell integrate the discontinuous (and, at a tip,
singular) integrands of a cut cell poorly: a crack through the middle of a
cell row costs ~4 % per cell even for piecewise-linear fields. Here a cut
cell is split along the crack into triangles (a fan around a tip or kink
inside the cell, two convex pieces where the crack crosses it) and each
triangle gets an n×n Gauss rule collapsed onto its first vertex (Duffy),
which also cancels the 1/r of the tip fields.

The cells round a tip (the tip inside the cell's box grown by
``TIP_REACH`` of its size) get the same treatment even where no crack
cuts them: their pieces are fanned from the point of the piece nearest
the tip, so that the points crowd where the 1/r of the strain energy and
of the interaction integral peaks. Otherwise a tip just short of a cell
edge leaves the cell ahead under-integrated (K_I +1 … +3 % at 0.90 …
0.98 of a cell with 4 × 4 points).

Returns reference points and weights per cell for :class:`EFGBasis`
(``quadrature=(X (2, ng, nq), W (ng, nq))``, padded with zero weights).
"""

from __future__ import annotations

from collections import OrderedDict
from contextlib import contextmanager
from functools import lru_cache

import numpy as np
from numpy import ndarray
from skfem import Mesh

from .cavitycells import cells_cut_by, outside_rule, touches


def _clip_segment(poly: ndarray, a: ndarray, b: ndarray):
    """Cyrus–Beck: parameters (t0, t1) of segment a→b inside the convex
    counter-clockwise polygon, or None."""
    t0, t1 = 0.0, 1.0
    d = b - a
    k = poly.shape[0]
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        e = q - p
        n = np.array([e[1], -e[0]])  # outward for a counter-clockwise polygon
        num = np.dot(n, a - p)
        den = np.dot(n, d)
        if den == 0.0:
            if num > 0:
                return None
            continue
        t = -num / den
        if den < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return None
    return t0, t1


def _ccw(poly: ndarray) -> ndarray:
    """The polygon (k, 2) counter-clockwise (shoelace sign; a few vertices:
    plain floats are faster than array operations here)."""
    pts = poly.tolist()
    area = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        area += x0 * y1 - x1 * y0
    return poly if area > 0 else poly[::-1]


def _split_convex(poly: ndarray, a: ndarray, b: ndarray):
    """The two convex polygons the line through a, b cuts poly into."""
    e = b - a
    side = (poly[:, 0] - a[0]) * e[1] - (poly[:, 1] - a[1]) * e[0]
    left, right = [], []
    k = poly.shape[0]
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        sp, sq = side[i], side[(i + 1) % k]
        (left if sp <= 0 else right).append(p)
        if sp * sq < 0:
            x = p + (q - p) * (sp / (sp - sq))
            left.append(x)
            right.append(x)
    return [np.array(pl) for pl in (left, right) if len(pl) >= 3]


def _fan(poly: ndarray, centre: ndarray | None = None) -> list:
    """Triangles (centre, p_i, p_{i+1}) of a convex polygon (centre: the
    first vertex by default; a centre inside or on the boundary)."""
    if centre is None:
        return [np.array([poly[0], poly[i], poly[i + 1]]) for i in range(1, len(poly) - 1)]
    rel = poly - centre
    scale = np.abs(rel).max()
    far = np.hypot(rel[:, 0], rel[:, 1]) > 1e-12 * scale  # the centre itself is no vertex
    ang = np.arctan2(rel[far, 1], rel[far, 0])
    ring = poly[far]
    ang, first = np.unique(np.round(ang, 12), return_index=True)  # one vertex per direction
    ring = ring[first]
    if len(ring) < 2:
        return []
    out = []
    for i in range(len(ring)):
        j = (i + 1) % len(ring)
        gap = (ang[j] - ang[i]) % (2 * np.pi)
        if gap >= np.pi - 1e-9:  # a centre on the boundary: this wedge is outside
            continue
        out.append(np.array([centre, ring[i], ring[j]]))
    return out


@lru_cache(maxsize=16)
def _square_rule(n: int):
    """n×n Gauss points (s, t) on [0, 1]² and their weights, read-only."""
    g, w = np.polynomial.legendre.leggauss(n)
    g = 0.5 * (g + 1)
    w = 0.5 * w
    s, t = np.meshgrid(g, g, indexing="ij")
    ws = np.outer(w, w)
    for a in (s, t, ws):
        a.flags.writeable = False
    return s, t, ws


def _duffy_all(tris: ndarray, n: int):
    """n×n Gauss points on each triangle of tris (k, 3, 2), collapsed onto
    its first vertex: points (k·n², 2) and weights (k·n²,), in order."""
    s, t, ws = _square_rule(n)
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    jac = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    pts = (v0[:, None, None] + s[None, ..., None] * ((1 - t)[None, ..., None] * e1[:, None, None]
                                                     + t[None, ..., None] * e2[:, None, None]))
    return pts.reshape(-1, 2), (ws[None] * s[None] * jac[:, None, None]).ravel()


#: a tip within this many cell sizes of a cell's box gets its cell the tip rule
TIP_REACH = 1.0
#: Gauss points per direction on each triangle of a cut cell or a cell round
#: a tip, at least (on the Williams patch with the crack within 0.1 of a
#: spacing of a node row, K_II is 0.9 % off with 6, 0.3 % with 8:
#: docs/theory.md)
TIP_GAUSS = 8


@contextmanager
def tip_rule(reach: float, gauss: int):
    """Within: ``TIP_REACH = reach``, ``TIP_GAUSS = gauss`` (0 and 4 give
    the rule without the tip treatment: plain Gauss points in every uncut
    cell), the rule caches cleared on entry and on exit. For measurements
    (docs/theory.md's scan, benchmarks/tip_quadrature.py)."""
    global TIP_REACH, TIP_GAUSS
    saved = TIP_REACH, TIP_GAUSS
    for cache in (_RULES, _REFERENCE, _CUT):
        cache.clear()
    TIP_REACH, TIP_GAUSS = reach, gauss
    try:
        yield
    finally:
        TIP_REACH, TIP_GAUSS = saved
        for cache in (_RULES, _REFERENCE, _CUT):
            cache.clear()


def tip_points(table: ndarray) -> ndarray:
    """(k, 2) crack tips of the segment table (rows as
    :func:`skfem_efg.geometry.crack_segment_table`)."""
    if not table.size:
        return np.zeros((0, 2))
    return np.concatenate([table[table[:, 6] != 0, 0:2], table[table[:, 7] != 0, 2:4]])


def _nearest_on(poly: ndarray, x: ndarray) -> ndarray:
    """The point of the convex polygon's boundary nearest to x."""
    best, out = np.inf, poly[0]
    for i in range(poly.shape[0]):
        p, e = poly[i], poly[(i + 1) % poly.shape[0]] - poly[i]
        t = min(max(float(np.dot(x - p, e) / np.dot(e, e)), 0.0), 1.0)
        c = p + t * e
        dist = float(np.hypot(*(x - c)))
        if dist < best:
            best, out = dist, c
    return out


def _fan_towards(poly: ndarray, tips: ndarray, reach: float) -> list:
    """Triangles of a convex polygon, fanned from its point nearest the
    nearest of ``tips`` within ``reach``, or else from its first vertex."""
    if tips.size:
        dist = np.hypot(tips[:, 0] - poly[:, 0, None], tips[:, 1] - poly[:, 1, None]).min(axis=0)
        k = int(np.argmin(dist))
        if dist[k] <= reach + np.ptp(poly, axis=0).max():
            if _strictly_inside(poly, tips[k], 0.0):
                return _fan(poly, tips[k])
            c = _nearest_on(poly, tips[k])
            if float(np.hypot(*(tips[k] - c))) <= reach:
                tris = _fan(poly, c)
                if tris:
                    return tris
    return _fan(poly)


def cell_pieces(poly: ndarray, table: ndarray, tol: float) -> list:
    """Triangles covering the cell polygon without crossing a crack segment
    of ``table`` (rows as :func:`skfem_efg.geometry.crack_segment_table`),
    fanned from a tip inside, or else from the point nearest a tip within
    ``TIP_REACH`` cell sizes."""
    poly = _ccw(poly)
    inner, crossings = [], []
    for row in table:  # tips on the cell boundary: fan around them too
        for end in range(2):
            if row[6 + end] and _on_boundary(poly, row[2 * end:2 * end + 2], tol):
                inner.append(row[2 * end:2 * end + 2].copy())
    for row in table:
        a, b = row[0:2], row[2:4]
        hit = _clip_segment(poly, a, b)
        if hit is None or hit[1] - hit[0] <= tol:
            continue
        t0, t1 = hit
        for t, end in ((t0, a), (t1, b)):
            x = a + t * (b - a)
            on_boundary = (0.0 < t < 1.0) or not _strictly_inside(poly, end, tol)
            (crossings if on_boundary else inner).append(x)
    if inner:  # a tip or a kink inside: fan around it through the crossings
        centre = inner[0]
        ring = np.concatenate([poly] + ([np.array(crossings)] if crossings else []))
        return _fan(ring, centre)
    tips = tip_points(table)
    reach = TIP_REACH * np.ptp(poly, axis=0).max()
    if len(crossings) >= 2:
        pieces = _split_convex(poly, crossings[0], crossings[1])
        tris = [tri for pc in pieces for tri in _fan_towards(_ccw(pc), tips, reach)]
        if tris:
            return tris
    return _fan_towards(poly, tips, reach)


def _on_boundary(poly: ndarray, x: ndarray, tol: float) -> bool:
    """x lies on an edge of the convex polygon (within tol)."""
    k = poly.shape[0]
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        e = q - p
        L = np.hypot(*e)
        cross = (e[0] * (x[1] - p[1]) - e[1] * (x[0] - p[0])) / L
        t = np.dot(x - p, e) / (L * L)
        if abs(cross) <= tol and -1e-12 <= t <= 1 + 1e-12:
            return True
    return False


def _strictly_inside(poly: ndarray, x: ndarray, tol: float) -> bool:
    k = poly.shape[0]
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        if (q[0] - p[0]) * (x[1] - p[1]) - (q[1] - p[1]) * (x[0] - p[0]) <= tol:
            return False
    return True


def near_rows(poly: ndarray, table: ndarray, slo: ndarray, shi: ndarray) -> ndarray:
    """The crack segments (rows of the table) whose boxes meet the cell's,
    and those with a tip within ``TIP_REACH`` cell sizes of the cell's box:
    the rows that decide the cell's rule."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    size = (hi - lo).max()
    pad = 1e-9 * size
    meets = ((slo <= hi + pad) & (shi >= lo - pad)).all(axis=1)
    if table.size:
        grow = TIP_REACH * size + pad
        for end in range(2):
            x = table[:, 2 * end:2 * end + 2]
            meets |= (table[:, 6 + end] != 0) & ((x >= lo - grow) & (x <= hi + grow)).all(axis=1)
    return table[meets]


def _is_cut(poly: ndarray, rows: ndarray) -> bool:
    """Whether a crack segment of ``rows`` meets the cell polygon (4, 2) in
    mesh order over a positive length, through its interior or along an
    edge, or a tip lies on its boundary. A crack along an edge counts: the
    edge's nodes lie on the crack and belong to one face, and their
    diffracted weights rise from 0 at the node across the cell beside it
    over a fraction of a spacing, which 4 × 4 Gauss points miss (K_II 1.4 %
    off on the Williams patch with the crack along a node row)."""
    poly = _ccw(poly)
    h = np.ptp(poly, axis=0).max()
    if any(row[6 + e] and _on_boundary(poly, row[2 * e:2 * e + 2], 1e-12 * h)
           for row in rows for e in range(2)):
        return True  # a tip on its boundary: integrate around the singularity
    for row in rows:
        a, b = row[0:2], row[2:4]
        hit = _clip_segment(poly, a, b)
        if hit is not None and (hit[1] - hit[0]) * np.hypot(*(b - a)) > 1e-9 * h:
            return True
    return False


_CUT: OrderedDict = OrderedDict()  # (cell polygon, nearby segments) -> cut?


def cells_cut(mesh: Mesh, cells: ndarray, table: ndarray) -> ndarray:
    """The cells (of ``cells``) whose interior a crack segment meets
    (cached per cell and nearby segments: a growing crack asks again and
    again about the same cells)."""
    p = mesh.p
    cells = np.asarray(cells, dtype=np.int64)
    if not table.size or not cells.size:
        return np.zeros(0, dtype=np.int64)
    pc = p[:, mesh.t[:, cells]]  # (2, 4, n): only cells whose box meets a segment's box
    lo, hi = pc.min(axis=1), pc.max(axis=1)
    pad = 1e-9 * (hi - lo).max(axis=0)
    slo = np.minimum(table[:, 0:2], table[:, 2:4])
    shi = np.maximum(table[:, 0:2], table[:, 2:4])
    meets = ((lo[:, :, None] <= shi.T[:, None] + pad[None, :, None])  # (cells, rows)
             & (hi[:, :, None] >= slo.T[:, None] - pad[None, :, None])).all(axis=0)
    out = []
    for k in np.nonzero(meets.any(axis=1))[0]:
        c = cells[k]
        poly = p[:, mesh.t[:, c]].T
        rows = table[meets[k]]  # the segments whose boxes meet the cell's
        key = (poly.tobytes(), rows.tobytes())
        cut = _CUT.get(key)
        if cut is None:
            cut = _CUT[key] = _is_cut(poly, rows)
            if len(_CUT) > _RULES_MAX:
                _CUT.popitem(last=False)
        if cut:
            out.append(c)
    return np.array(out, dtype=np.int64)


def cells_near_tips(mesh: Mesh, cells: ndarray, table: ndarray) -> ndarray:
    """The cells (of ``cells``) with a crack tip inside their box grown by
    ``TIP_REACH`` of their size: the cells that get the tip rule."""
    cells = np.asarray(cells, dtype=np.int64)
    tips = tip_points(table)
    if not tips.size or not cells.size:
        return np.zeros(0, dtype=np.int64)
    pc = mesh.p[:, mesh.t[:, cells]]
    lo, hi = pc.min(axis=1), pc.max(axis=1)  # (2, n)
    grow = (TIP_REACH * (hi - lo).max(axis=0) * (1 + 1e-9))[None]
    t = tips[:, :, None]  # (k, 2, 1)
    near = ((t >= lo[None] - grow[:, None]) & (t <= hi[None] + grow[:, None])).all(axis=1)
    return cells[near.any(axis=0)]


def cells_refined(mesh: Mesh, cells: ndarray, table: ndarray, cavities=()) -> ndarray:
    """The cells (of ``cells``) that get a rule of their own
    (:func:`cut_cell_quadrature`): those a crack cuts, those round a tip
    and those a cavity's boundary crosses."""
    out = np.union1d(cells_cut(mesh, cells, table), cells_near_tips(mesh, cells, table))
    return np.union1d(out, cells_cut_by(mesh, cells, cavities)) if cavities else out


_RULES: OrderedDict = OrderedDict()  # (cell polygon, nearby segments, n) -> points, weights
_RULES_MAX = 4096


def _cell_rule(poly: ndarray, rows: ndarray, n: int, parts: tuple = ()):
    """Physical Duffy points (m, 2) and weights (m,) of one cut cell, its
    triangles' parts inside the cavity ``parts`` left out (cached: a
    growing crack re-asks for the same cells again and again)."""
    key = (poly.tobytes(), rows.tobytes(), n, repr(parts))
    hit = _RULES.get(key)
    if hit is not None:
        _RULES.move_to_end(key)
        return hit
    h = np.ptp(poly, axis=0).max()
    tris = cell_pieces(poly, rows, 1e-12 * h)
    cut = [outside_rule(t, list(parts), n) for t in tris] if parts else [None] * len(tris)
    plain = [t for t, c in zip(tris, cut) if c is None]
    got = [_duffy_all(np.array(plain), n)] if plain else []
    got += [c for c in cut if c is not None]
    if not any(len(w) for _, w in got):  # all in a cavity: one point, no weight
        got = [(poly[:1].copy(), np.zeros(1))]
    out = (np.concatenate([x for x, _ in got]), np.concatenate([w for _, w in got]))
    for a in out:
        a.flags.writeable = False
    _RULES[key] = out
    if len(_RULES) > _RULES_MAX:
        _RULES.popitem(last=False)
    return out


def _map_back(mesh, mapping, x: ndarray, cells: ndarray):
    """Reference points X (2, ng, m) of physical points x (2, ng, m) in
    ``cells`` and |det DF| there: closed form for parallelograms (the
    bilinear map is affine), scikit-fem's Newton iteration otherwise."""
    p = mesh.p[:, mesh.t[:, cells]]  # (2, 4, ng)
    e1, e3 = p[:, 1] - p[:, 0], p[:, 3] - p[:, 0]
    flat = np.all(np.abs(p[:, 2] - p[:, 0] - e1 - e3)
                  <= 1e-14 * np.abs(p).max(axis=(0, 1)), axis=0)
    X = np.empty_like(x)
    det = np.empty(x.shape[1:])
    if flat.any():
        d = (e1[0] * e3[1] - e1[1] * e3[0])[flat]  # x = p0 + e1 X + e3 Y
        r = x[:, flat] - p[:, 0, flat][:, :, None]
        X[0, flat] = (e3[1, flat, None] * r[0] - e3[0, flat, None] * r[1]) / d[:, None]
        X[1, flat] = (e1[0, flat, None] * r[1] - e1[1, flat, None] * r[0]) / d[:, None]
        det[flat] = np.abs(d)[:, None]
    if not flat.all():
        X[:, ~flat] = mapping.invF(x[:, ~flat], tind=cells[~flat])
        det[~flat] = np.abs(mapping.detDF(X[:, ~flat], tind=cells[~flat]))
    return X, det


_REFERENCE: OrderedDict = OrderedDict()  # (cell polygon, segments, n) -> X (2, m), W (m,)


def cut_cell_quadrature(mesh: Mesh, cells: ndarray, table: ndarray, n: int = 4,
                        cavities=()) -> tuple[ndarray, ndarray]:
    """Reference points X (2, ng, nq) and weights W (ng, nq) for cut cells
    and cells round a tip: physical Duffy points (max(n, ``TIP_GAUSS``)²
    per triangle) on the triangles of each cell, mapped back, with
    W = w_phys / |det DF| so that |det DF| W are the physical weights
    (cached per cell and nearby segments, mapped back once). The parts
    of cells inside ``cavities`` are left out (:mod:`.cavitycells`)."""
    mapping = mesh._mapping()  # scikit-fem's cached isoparametric mapping of the mesh
    n = max(int(n), TIP_GAUSS)
    parts = tuple(p for cav in cavities for p in cav.parts())
    slo = np.minimum(table[:, 0:2], table[:, 2:4])
    shi = np.maximum(table[:, 0:2], table[:, 2:4])
    cells = np.asarray(cells, dtype=np.int64)
    keys, rules, todo = [], [], []
    for g, c in enumerate(cells):
        poly = mesh.p[:, mesh.t[:, c]].T
        rows = near_rows(poly, table, slo, shi)
        near = tuple(p for p in parts if touches(poly, p))
        key = (poly.tobytes(), rows.tobytes(), n, repr(near))
        keys.append(key)
        hit = _REFERENCE.get(key)
        if hit is not None:
            _REFERENCE.move_to_end(key)
        else:
            todo.append((g, _cell_rule(poly, rows, n, near)))
        rules.append(hit)
    if todo:  # map the new cells' points back together
        m = max(len(w) for _, (_, w) in todo)
        xphys = np.zeros((2, len(todo), m))
        for k, (_, (x, w)) in enumerate(todo):
            xphys[:, k, :len(w)] = x.T
            xphys[:, k, len(w):] = x[:1].T  # padding: a real point
        tind = cells[[g for g, _ in todo]]
        X, det = _map_back(mesh, mapping, xphys, tind)
        for k, (g, (_, w)) in enumerate(todo):
            ref = (np.ascontiguousarray(X[:, k, :len(w)]), w / det[k, :len(w)])
            for a in ref:
                a.flags.writeable = False
            rules[g] = _REFERENCE[keys[g]] = ref
            if len(_REFERENCE) > _RULES_MAX:
                _REFERENCE.popitem(last=False)
    nq = max(len(w) for _, w in rules)
    ng = len(cells)
    X = np.zeros((2, ng, nq))
    W = np.zeros((ng, nq))
    for g, (x, w) in enumerate(rules):
        X[:, g, :len(w)] = x
        X[:, g, len(w):] = x[:, :1]  # padding: a real point, zero weight
        W[g, :len(w)] = w
    return X, W
