"""Where the cracks of a model are and where two crack sets differ.

Pure geometry on NumPy arrays (no MLS): :func:`check_discontinuities`
(cracks and cavities lie in EFG cells) and :func:`affected_cells` (the
cells whose shape functions can change between two crack sets), with the
sampling of crack differences they use.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray

from ..partition import EFG, FE, find_cells


def sample(crack, spacing: float, keep: ndarray | None = None) -> ndarray:
    """Points (2, n) along a crack polyline (its segments where ``keep``),
    at most ``spacing`` apart."""
    out = []
    for i, (a, b) in enumerate(crack.segments):
        if keep is not None and not keep[i]:
            continue
        n = max(2, int(np.ceil(np.hypot(*(b - a)) / spacing)) + 1)
        s = np.linspace(0.0, 1.0, n)
        out.append(a[:, None] + (b - a)[:, None] * s)
    return np.concatenate(out, axis=1)


def distance_to(crack, x: ndarray) -> ndarray:
    """(n,) distance of points x (2, n) to a crack polyline."""
    best = np.full(x.shape[1], np.inf)
    for a, b in crack.segments:
        e = b - a
        t = np.clip(((x - a[:, None]) * e[:, None]).sum(axis=0) / (e @ e), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(x - a[:, None] - e[:, None] * t)))
    return best


def with_neighbours(flags: ndarray) -> ndarray:
    """(n,) bool: flagged or next to a flagged entry (along a polyline, not
    round it: the first and the last are no neighbours)."""
    out = flags.copy()
    out[1:] |= flags[:-1]
    out[:-1] |= flags[1:]
    return out


def crack_difference(old, new, spacing: float) -> list:
    """Points (2,) (≤ spacing apart) of each crack polyline that the other
    set of cracks does not contain, and the tips of the cracks that differ
    (cracks are matched by name)."""
    out = []
    tol = 1e-9 * spacing
    for group, other in ((new, old), (old, new)):
        names = {c.name: c for c in other}
        for c in group:
            twin = names.get(c.name)
            if twin is not None and twin.points.shape == c.points.shape \
                    and np.array_equal(twin.points, c.points) and twin.tips == c.tips:
                continue
            out.extend(p for p, _ in c.tip_points)
            if twin is None or twin.tips != c.tips:
                out.extend(sample(c, spacing).T)
                continue
            # segments the twin has too are left out, but for the neighbours
            # of those that differ (a grown crack: its last one or two)
            shared = {seg.tobytes() for seg in twin.segments}
            differs = np.array([seg.tobytes() not in shared for seg in c.segments])
            keep = with_neighbours(differs)
            if not keep.any():
                continue
            pts = sample(c, spacing, keep)
            far = distance_to(twin, pts) > tol
            # one spacing either side of a differing stretch
            out.extend(pts[:, with_neighbours(far)].T)
    return out


def unique_points(points: list) -> ndarray:
    """(2, n) the distinct points (rounded to 1e-14), sorted by x, then y."""
    if not points:
        return np.zeros((2, 0))
    a = np.round(np.array(points, dtype=float), 14)
    a = a[np.lexsort((a[:, 1], a[:, 0]))]
    first = np.ones(len(a), dtype=bool)
    first[1:] = (a[1:] != a[:-1]).any(axis=1)
    return a[first].T


def _box_gap(lo: ndarray, hi: ndarray, pts: ndarray) -> ndarray:
    """Per-axis gap (2, ncells, npts) from cell boxes (2, ncells) to points."""
    return np.maximum(np.maximum(lo[:, :, None] - pts[:, None], pts[:, None]
                                 - hi[:, :, None]), 0.0)


def affected_cells(mesh, kind: ndarray, cloud, old, new) -> ndarray:
    """EFG and interface cells (``kind`` per cell) whose shape functions
    can differ between the crack sets ``old`` and ``new``
    (:class:`Discontinuities`) on the node cloud ``cloud``: cells within the
    supports (and the enrichment radius r₂) of where the cracks differ,
    tips included. Memory: (2, ncells, npoints)."""
    # the smallest nodal spacing sets the sampling (any spacing is safe: the
    # boxes are padded by it)
    h = float(cloud.supp.min()) / cloud.dmax
    changed = unique_points(crack_difference(old.cracks, new.cracks, 0.25 * h))
    if not changed.size:
        return np.zeros(0, dtype=np.int64)
    cells = np.nonzero(kind != FE)[0]  # EFG and interface cells
    pc = mesh.p[:, mesh.t[:, cells]]
    lo, hi = pc.min(axis=1), pc.max(axis=1)  # (2, ncells) cell boxes
    pad = 0.25 * h * (1 + 1e-9)  # the sampling spacing of ``changed``
    enriched = new.enrich is not None or old.enrich is not None
    tips = [t[:, :2].T for t in (old.tips, new.tips) if t.size] if enriched else []
    r2 = max(d.radius(float(cloud.supp.max()))[1] for d in (old, new)) if tips else 0.0
    # first the cells near the box of all changed points (a cheap bound)
    every = np.concatenate([changed] + tips, axis=1)
    reach = 2.0 * max(float(cloud.supp.max()), cloud.reach, r2) + pad
    close = ((lo <= every.max(axis=1)[:, None] + reach)
             & (hi >= every.min(axis=1)[:, None] - reach)).all(axis=0)
    cells, lo, hi = cells[close], lo[:, close], hi[:, close]
    gap = _box_gap(lo, hi, changed)
    if cloud.wkind <= 1:  # tensor weights: the support is a rectangle
        s = cloud.supp.max(axis=0) * (1 + 1e-9) + pad
        near = ((gap[0] <= s[0]) & (gap[1] <= s[1])).any(axis=1)
    else:
        near = (np.hypot(gap[0], gap[1]) <= cloud.reach * (1 + 1e-9) + pad).any(axis=1)
    if tips:
        gt = _box_gap(lo, hi, np.concatenate(tips, axis=1))
        near |= (np.hypot(gt[0], gt[1]) <= r2 * (1 + 1e-9)).any(axis=1)
    return cells[near]


def _check_crack(mesh, kind: ndarray, crack, known: set) -> None:
    """The segments of ``crack`` not in ``known`` lie in EFG cells of the body."""
    seg = np.linspace(0.0, 1.0, 33)
    new = np.array([s.tobytes() not in known for s in crack.segments])
    if not new.any():
        return
    p = crack.points.T
    a, b = p[:, :-1][:, new], p[:, 1:][:, new]
    pts = (a[:, :, None] + (b[:, :, None] - a[:, :, None]) * seg).reshape(2, -1)
    cells = find_cells(mesh, pts)
    if np.any(cells < 0):
        j = np.nonzero(cells < 0)[0][0]
        # a crack from a free edge may touch the boundary at its mouth
        inner = find_cells(mesh, pts[:, cells < 0] * (1 - 1e-9)
                           + 1e-9 * pts.mean(axis=1, keepdims=True))
        if np.any(inner < 0):
            raise ValueError(f"crack {crack.name!r} leaves the body near "
                             f"({pts[0, j]:.6g}, {pts[1, j]:.6g})")
    kinds = kind[cells[cells >= 0]]
    if np.any(kinds != EFG):
        raise ValueError(f"crack {crack.name!r} runs through FE or interface cells: "
                         f"cracks must lie in the EFG region")


def check_discontinuities(mesh, kind: ndarray, disc, old=None) -> None:
    """Cracks and cavities of ``disc`` must lie in EFG cells (``kind`` per
    cell) and inside the body; segments of ``old`` (earlier
    discontinuities, already checked) are not checked again, nor are the
    cavities then (updates keep them)."""
    known = set() if old is None else {seg.tobytes() for c in old.cracks
                                      for seg in c.segments}
    for c in disc.cracks:
        _check_crack(mesh, kind, c, known)
    disc.check_tips(mesh)
    if old is None:
        disc.check_meets(mesh, np.nonzero(kind != FE)[0])
    for cav in disc.cavities if old is None else ():
        c = mesh.p[:, mesh.t].mean(axis=1)
        inside = cav.contains(c) | cav.contains(mesh.p[:, mesh.t]).any(axis=0)
        if np.any(inside & (kind != EFG)):
            raise ValueError("a cavity reaches FE or interface cells: cavities must lie "
                             "in the EFG region")
