"""Partition of a quad mesh into FE, EFG and interface cells.

Pure index bookkeeping (no shape functions): which cells are FE, EFG or
interface (hybrid), which vertices are FE nodes (the ramp R is 0 there)
and which carry EFG shape functions. Regions are given as

- a boolean mask over the cells, (ncells,);
- a callable on cell centroids, ``f(x) -> bool`` with x of shape (2, ncells);
- a box ``(x0, x1, y0, y1)`` (a cell belongs if its centroid is inside;
  ``None`` for an open side);
- a list of any of these (their union).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy import ndarray
from scipy.spatial import cKDTree
from skfem import MeshQuad1, MeshQuad2

from .checks import positive_integer, real_number

FE, EFG, INTERFACE = 0, 1, 2
KIND_NAMES = {FE: "FE", EFG: "EFG", INTERFACE: "interface"}


def check_mesh(mesh) -> None:
    """Raise ValueError unless ``mesh`` is a bilinear quad mesh with finite
    coordinates."""
    if not isinstance(mesh, MeshQuad1) or isinstance(mesh, MeshQuad2):
        raise ValueError(f"EFG bases and models need a skfem.MeshQuad (bilinear quads), got "
                         f"{type(mesh).__name__}")
    bad = np.nonzero(~np.isfinite(mesh.p).all(axis=0))[0]
    if bad.size:
        raise ValueError(f"mesh has non-finite coordinates at nodes {bad[:10].tolist()}")
    x, y = mesh.p[0, mesh.t], mesh.p[1, mesh.t]  # (4, ncells)
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=0) - np.roll(x, -1, axis=0) * y, axis=0))
    tiny = np.nonzero(area <= 1e-10 * area.max())[0]
    if tiny.size:
        raise ValueError(f"mesh cells {tiny[:10].tolist()} are degenerate (area "
                         f"{area[tiny[0]]:.3g} against {area.max():.3g}): duplicate or "
                         f"nearly coincident coordinates?")
    # corner cross products: one sign in a convex cell; a reflex corner folds
    # the bilinear map (det DF < 0 near it), a mixed cell is self-crossing
    ex, ey = np.roll(x, -1, axis=0) - x, np.roll(y, -1, axis=0) - y  # edges i → i+1
    turn = ex * np.roll(ey, 1, axis=0) - ey * np.roll(ex, 1, axis=0)  # at corner i
    scale = (ex**2 + ey**2).max(axis=0)
    bad = np.nonzero(~((turn > 1e-12 * scale).all(axis=0) | (turn < -1e-12 * scale).all(axis=0)))[0]
    if bad.size:
        raise ValueError(f"mesh cells {bad[:10].tolist()} ({bad.size} in all) are not convex "
                         f"(a corner angle of 180° or more, e.g. cell {bad[0]} at "
                         f"{np.round(mesh.p[:, mesh.t[:, bad[0]]].T, 6).tolist()}): the bilinear "
                         f"map folds there (negative Jacobian)")


def check_duplicate_vertices(mesh, nodes: ndarray) -> None:
    """Raise ValueError if a vertex of ``nodes`` (boolean mask or indices:
    the vertices that carry EFG functions) coincides with another vertex,
    within 1e-8 of the shortest mesh edge: unmerged duplicates along a seam.
    MLS functions ignore the cells' connectivity, so EFG nodes there would
    join what the mesh splits. Duplicates among FE vertices only are kept
    (a seam between FE cells is a crack the mesh models)."""
    mask = np.zeros(mesh.nvertices, dtype=bool)
    mask[nodes] = True
    if not mask.any():
        return
    p = mesh.p
    f = mesh.facets
    edge = np.hypot(*(p[:, f[1]] - p[:, f[0]]))
    tol = 1e-8 * float(edge.min())
    pairs = np.array(sorted(cKDTree(p.T).query_pairs(tol)), dtype=np.int64).reshape(-1, 2)
    pairs = pairs[mask[pairs].any(axis=1)]
    if pairs.size:
        shown = [tuple(int(v) for v in q) for q in pairs[:5]]
        raise ValueError(f"mesh vertices {shown} ({len(pairs)} pair(s) in all) coincide (within "
                         f"{tol:.3g}, 1e-8 of the shortest edge) where EFG functions live: "
                         f"unmerged duplicates along a seam, which EFG would join; merge them "
                         f"(mesh.remove_duplicate_nodes()) or keep the seam in FE cells")


def gauss_quadrature(n: int) -> tuple[ndarray, ndarray]:
    """n×n Gauss–Legendre points (2, n²) and weights (n²,) on [0, 1]²."""
    n = positive_integer(n, "the number of Gauss points per direction")
    g, w = np.polynomial.legendre.leggauss(n)
    g = 0.5 * (g + 1.0)
    w = 0.5 * w
    X = np.array([np.tile(g, n), np.repeat(g, n)])
    return X, np.outer(w, w).ravel()


def as_points(x: Any, what: str = "points") -> ndarray:
    """Points as a float (2, n) array; ValueError for other shapes or
    non-finite coordinates (naming the columns)."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1 and x.shape[0] == 2:
        x = x[:, None]
    if x.ndim != 2 or x.shape[0] != 2:
        raise ValueError(f"{what} must have shape (2, n), got {x.shape}")
    bad = np.nonzero(~np.isfinite(x).all(axis=0))[0]
    if bad.size:
        raise ValueError(f"non-finite {what} at columns {bad[:10].tolist()}")
    return x


_FINDERS: dict = {}  # id(mesh) -> (weak reference, finder): building one costs ~0.1 s


def _finder(mesh):
    hit = _FINDERS.get(id(mesh))
    if hit is not None and hit[0]() is mesh:
        return hit[1]
    finder = mesh.element_finder(mapping=mesh._mapping())
    key = id(mesh)
    _FINDERS[key] = (weakref.ref(mesh, lambda _: _FINDERS.pop(key, None)), finder)
    return finder


def find_cells(mesh, x: ndarray) -> ndarray:
    """Cell of ``mesh`` containing each point (2, n); -1 outside."""
    finder = _finder(mesh)
    try:
        return np.asarray(finder(x[0], x[1]))
    except ValueError:  # some point is outside: locate one by one
        out = np.full(x.shape[1], -1, dtype=np.int64)
        for i in range(x.shape[1]):
            try:
                out[i] = int(finder(x[0, i:i + 1], x[1, i:i + 1])[0])
            except ValueError:
                pass
        return out


def on_boundary(mesh, x: ndarray, rel: float = 1e-6) -> ndarray:
    """Boolean (n,): the points x (2, n) that lie outside ``mesh`` or on
    its boundary (a ring of 8 points at ``rel`` times the size of the
    point's cell round it leaves the mesh)."""
    cells = find_cells(mesh, x)
    out = cells < 0
    k = np.nonzero(~out)[0]
    if k.size:
        p = mesh.p[:, mesh.t[:, cells[k]]]  # (2, 4, k)
        size = (p.max(axis=1) - p.min(axis=1)).max(axis=0)
        ang = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)
        step = rel * size[None, :, None] * np.array([np.cos(ang), np.sin(ang)])[:, None]
        ring = x[:, k, None] + step
        out[k] = (find_cells(mesh, ring.reshape(2, -1)).reshape(k.size, 8) < 0).any(axis=1)
    return out


def region_mask(mesh, spec: Any, name: str = "region") -> ndarray:
    """Boolean (ncells,) mask of the cells a region spec selects."""
    n = mesh.nelements
    if spec is None:
        return np.zeros(n, dtype=bool)
    if isinstance(spec, ndarray) and spec.dtype == bool:
        if spec.shape != (n,):
            raise ValueError(f"{name}: mask must have shape ({n},), got {spec.shape}")
        return spec.copy()
    if callable(spec):
        c = mesh.p[:, mesh.t].mean(axis=1)
        out = np.asarray(spec(c))
        if out.shape != (n,) or out.dtype != bool:
            raise ValueError(f"{name}: the callable must return a boolean array of shape ({n},) "
                             f"for centroids of shape (2, {n}), got {out.dtype} {out.shape}")
        return out
    if isinstance(spec, (tuple, list)) and len(spec) == 4 and all(
            v is None or np.isscalar(v) for v in spec):
        x0, x1, y0, y1 = (-np.inf if v is None and i % 2 == 0 else np.inf if v is None else
                          real_number(v, f"{name}: box {spec}") for i, v in enumerate(spec))
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f"{name}: box {spec} is empty (need x0 < x1 and y0 < y1)")
        c = mesh.p[:, mesh.t].mean(axis=1)
        return (c[0] > x0) & (c[0] < x1) & (c[1] > y0) & (c[1] < y1)
    if isinstance(spec, (list, tuple)):
        out = np.zeros(n, dtype=bool)
        for k, s in enumerate(spec):
            out |= region_mask(mesh, s, f"{name}[{k}]")
        return out
    if isinstance(spec, ndarray) and np.issubdtype(spec.dtype, np.integer):
        bad = spec[(spec < 0) | (spec >= n)]
        if bad.size:
            raise ValueError(f"{name}: cell indices out of range [0, {n}): {bad[:10].tolist()}")
        u, count = np.unique(spec, return_counts=True)
        if np.any(count > 1):
            raise ValueError(f"{name}: cells {u[count > 1][:10].tolist()} are listed more than "
                             f"once: an integer array is read as cell indices (a 0/1 selection "
                             f"must be a boolean mask)")
        out = np.zeros(n, dtype=bool)
        out[spec] = True
        return out
    raise ValueError(f"{name}: cannot read a region from {type(spec).__name__}; give a boolean "
                     f"mask, cell indices, a callable on centroids or a box (x0, x1, y0, y1)")


def _shown(spec: Any) -> str:
    """A region spec for a message: boxes and names as they are, others by type."""
    if isinstance(spec, str) or (isinstance(spec, tuple) and len(spec) == 4):
        return repr(spec)
    return getattr(spec, "__name__", type(spec).__name__)


def facets_of(mesh, spec: Any, name: str = "facets", boundary_only: bool = False) -> ndarray:
    """Facet indices from a boundary name, a callable on facet midpoints
    (restricted to boundary facets with ``boundary_only``), an index array
    or a list of those."""
    if isinstance(spec, str):
        if mesh.boundaries is None or spec not in mesh.boundaries:
            raise ValueError(f"{name}: the mesh has no boundary named {spec!r}")
        return np.asarray(mesh.boundaries[spec], dtype=np.int64)
    if callable(spec):
        return np.asarray(mesh.facets_satisfying(spec, boundaries_only=boundary_only),
                          dtype=np.int64)
    if isinstance(spec, (list, tuple)) and spec and all(isinstance(s, str) or callable(s)
                                                        for s in spec):
        return np.unique(np.concatenate([facets_of(mesh, s, name, boundary_only)
                                         for s in spec]))
    arr = np.asarray(spec)
    if arr.dtype == bool:
        if arr.shape != (mesh.nfacets,):
            raise ValueError(f"{name}: a boolean facet mask must have shape ({mesh.nfacets},), "
                             f"got {arr.shape}")
        return np.nonzero(arr)[0]
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name}: facet indices must be integers, got {arr.dtype} values")
    idx = arr.astype(np.int64).ravel()
    bad = idx[(idx < 0) | (idx >= mesh.nfacets)]
    if bad.size:
        raise ValueError(f"{name}: facet indices out of range [0, {mesh.nfacets}): "
                         f"{bad[:10].tolist()}")
    u, count = np.unique(idx, return_counts=True)
    if np.any(count > 1):
        raise ValueError(f"{name}: facets {u[count > 1][:10].tolist()} are listed more than "
                         f"once (each facet once: a load would count them twice)")
    return idx


@dataclass
class Partition:
    """Cell kinds and node roles.

    kind : (ncells,) FE = 0, EFG = 1, INTERFACE = 2.
    fe_node : (nvertices,) True where the ramp R is 0 (nodes of FE cells and
        of the FE edges of interface rows).
    efg_node : (nvertices,) True for vertices that carry EFG functions (the
        vertices of EFG and interface cells).
    """

    kind: ndarray
    fe_node: ndarray
    efg_node: ndarray

    def cells(self, kind: int) -> ndarray:
        return np.nonzero(self.kind == kind)[0]

    @property
    def is_pure_fe(self) -> bool:
        return not np.any(self.kind != FE)

    def summary(self) -> str:
        counts = [f"{np.sum(self.kind == k)} {KIND_NAMES[k]}" for k in (FE, EFG, INTERFACE)]
        return ", ".join(counts) + " cells"


def facet_normals(mesh, fac: ndarray, cells: ndarray | None = None) -> ndarray:
    """(2, nf) unit normals of facets ``fac`` pointing out of ``cells``
    (one per facet; default: each facet's first cell ``mesh.f2t[0]``)."""
    p0 = mesh.p[:, mesh.facets[0, fac]]
    p1 = mesh.p[:, mesh.facets[1, fac]]
    t = p1 - p0
    n = np.array([t[1], -t[0]]) / np.hypot(t[0], t[1])
    c = mesh.p[:, mesh.t[:, mesh.f2t[0, fac] if cells is None else cells]].mean(axis=1)
    flip = ((0.5 * (p0 + p1) - c) * n).sum(axis=0) < 0
    n[:, flip] *= -1
    return n


def partition(mesh, efg: Any = None, interface: Any = "auto",
              fe_edges: Any = None) -> Partition:
    """Classify the cells of ``mesh``.

    efg : region of EFG cells (None: pure FE).
    interface : "auto" (one layer of non-EFG cells around the EFG region),
        None (no interface: only valid for pure FE or pure EFG) or a region.
    fe_edges : boundary facets of the EFG region whose vertices become FE
        nodes; the EFG cells along them become interface cells, so nodal
        conditions and prescribed motions act there (seed §4.2.2). Names,
        indices, a callable on facet midpoints (boundary facets only) or
        "boundary" for the whole mesh boundary of the EFG region.
    """
    t = mesh.t
    ncell = mesh.nelements
    efg_mask = region_mask(mesh, efg, "efg")
    if efg is not None and not efg_mask.any():
        raise ValueError(f"efg: the region {_shown(efg)} selects no cells (no centroid inside): "
                         f"the model would be pure FE; give efg=None for that")
    kind = np.full(ncell, FE, dtype=np.int8)
    kind[efg_mask] = EFG
    vert_efg = np.zeros(mesh.nvertices, dtype=bool)
    vert_efg[t[:, efg_mask].ravel()] = True
    if isinstance(interface, str):
        if interface != "auto":
            raise ValueError(f"interface must be 'auto', None or a region, got {interface!r}")
        int_mask = ~efg_mask & vert_efg[t].any(axis=0)
    elif interface is None:
        int_mask = np.zeros(ncell, dtype=bool)
    else:
        int_mask = region_mask(mesh, interface, "interface")
        if not int_mask.any():
            raise ValueError(f"interface: the region {_shown(interface)} selects no cells; "
                             f"give interface=None for no interface layer")
        both = np.nonzero(int_mask & efg_mask)[0]
        if both.size:
            raise ValueError(f"cells {both[:10].tolist()} are both EFG and interface cells")
    kind[int_mask] = INTERFACE
    # an FE cell must not share a vertex with an EFG cell (no interface between)
    clash = np.nonzero((kind == FE) & vert_efg[t].any(axis=0))[0]
    if clash.size:
        raise ValueError(f"FE cells {clash[:10].tolist()} touch EFG cells with no interface "
                         f"layer between them (use interface='auto' or widen the interface)")
    fe_node = np.zeros(mesh.nvertices, dtype=bool)
    fe_node[t[:, kind == FE].ravel()] = True
    if isinstance(fe_edges, str) and fe_edges == "boundary":
        bf = mesh.boundary_facets()
        fe_edges = bf[kind[mesh.f2t[0, bf]] == EFG]
        if fe_edges.size == 0:
            fe_edges = None
    if fe_edges is not None:
        fac = facets_of(mesh, fe_edges, "fe_edges", boundary_only=True)
        if not fac.size:
            raise ValueError(f"fe_edges: {_shown(fe_edges)} selects no boundary facet; give "
                             f"fe_edges=None for none")
        f2t = mesh.f2t[:, fac]
        if np.any(f2t[1] >= 0):
            inner = fac[f2t[1] >= 0]
            raise ValueError(f"fe_edges: facets {inner[:10].tolist()} are not on the boundary")
        cells = f2t[0]
        not_efg = fac[kind[cells] == FE]
        if not_efg.size:
            raise ValueError(f"fe_edges: facets {not_efg[:10].tolist()} border FE cells, not the "
                             f"EFG region")
        fe_node[mesh.facets[:, fac].ravel()] = True
        # every EFG cell that now has an FE node (the row along the edge, and
        # the cells at its ends) becomes an interface cell
        kind[(kind == EFG) & fe_node[t].any(axis=0)] = INTERFACE
    icells = np.nonzero(kind == INTERFACE)[0]
    if icells.size:
        nfe = fe_node[t[:, icells]].sum(axis=0)
        lonely = icells[nfe == 0]
        if lonely.size:
            raise ValueError(f"interface cells {lonely[:10].tolist()} have no FE node (the ramp "
                             f"would be 1 everywhere): make them EFG cells or add FE cells "
                             f"beside them")
    efg_node = np.zeros(mesh.nvertices, dtype=bool)
    efg_node[t[:, kind != FE].ravel()] = True
    return Partition(kind, fe_node, efg_node)
