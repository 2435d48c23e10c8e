"""One model for every FE / EFG / interface partition of a quad mesh.

``Model(mesh, material, efg=region)`` splits the cells (see
:mod:`skfem_efg.partition`), builds a scikit-fem vector Q4 basis on the FE
cells, an :class:`~skfem_efg.EFGBasis` on the EFG cells and an
:class:`~skfem_efg.InterfaceBasis` on the interface cells, all on the
global DOF numbering of ``Basis(mesh, ElementVector(ElementQuad1()))``, and
assembles over all of them. A pure-FE model builds no MLS data and never
imports the numba kernels.

Matrices and loads include each cell's thickness (``Elastic.thickness``,
1 by default): K = Σ t ∫BᵀDB, M = Σ t ∫ρ NᵀN, tractions t ∫ N·t̄ ds.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy import ndarray
from scipy.sparse import coo_matrix, csr_matrix

from .materials import Elastic
from .partition import (
    EFG,
    FE,
    INTERFACE,
    as_points,
    check_mesh,
    facets_of,
    find_cells,
    gauss_quadrature,
    partition,
    region_mask,
)

Field = float | Sequence[float] | ndarray | Callable


def _field_at(value, x: ndarray, name: str) -> ndarray:
    """A vector field (2, ...) at points x (2, ...): constant or callable."""
    if callable(value):
        v = np.asarray(value(x), dtype=float)
        v = np.broadcast_to(v, x.shape) if v.shape != x.shape else v
    else:
        a = np.asarray(value, dtype=float)
        if a.shape != (2,):
            raise ValueError(f"{name} must be a pair (x, y) or a callable, got shape {a.shape}")
        v = np.broadcast_to(a.reshape((2,) + (1,) * (x.ndim - 1)), x.shape)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} has non-finite values")
    return v


def _sample(crack, spacing: float, keep: ndarray | None = None) -> ndarray:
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


def _distance_to(crack, x: ndarray) -> ndarray:
    """Distance of points x (2, n) to a crack polyline."""
    best = np.full(x.shape[1], np.inf)
    for a, b in crack.segments:
        e = b - a
        t = np.clip(((x - a[:, None]) * e[:, None]).sum(axis=0) / (e @ e), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(x - a[:, None] - e[:, None] * t)))
    return best


def _crack_difference(old, new, spacing: float) -> list:
    """Points (≤ spacing apart) of each crack polyline that the other set
    of cracks does not contain, and the tips of the cracks that differ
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
                out.extend(_sample(c, spacing).T)
                continue
            # segments the twin has too are left out, but for the neighbours
            # of those that differ (a grown crack: its last one or two)
            shared = {seg.tobytes() for seg in twin.segments}
            differs = np.array([seg.tobytes() not in shared for seg in c.segments])
            keep = _with_neighbours(differs)
            if not keep.any():
                continue
            pts = _sample(c, spacing, keep)
            far = _distance_to(twin, pts) > tol
            # one spacing either side of a differing stretch
            out.extend(pts[:, _with_neighbours(far)].T)
    return out


def _with_neighbours(flags: ndarray) -> ndarray:
    """(n,) bool: flagged or next to a flagged entry (along a polyline, not
    round it: the first and the last are no neighbours)."""
    out = flags.copy()
    out[1:] |= flags[:-1]
    out[:-1] |= flags[1:]
    return out


def _unique_points(points: list) -> ndarray:
    """(2, n) the distinct points (rounded to 1e-14), sorted by x, then y."""
    if not points:
        return np.zeros((2, 0))
    a = np.round(np.array(points, dtype=float), 14)
    a = a[np.lexsort((a[:, 1], a[:, 0]))]
    first = np.ones(len(a), dtype=bool)
    first[1:] = (a[1:] != a[:-1]).any(axis=1)
    return a[first].T


def _same_cell(a, i: int, b, j: int) -> bool:
    """Cell row i of basis a and row j of b carry the same points, weights
    and functions (padding aside)."""
    m = np.count_nonzero(a.dx[i])
    k = int(a.nnb[i])
    if m != np.count_nonzero(b.dx[j]) or k != int(b.nnb[j]):
        return False
    return (np.array_equal(a.dx[i, :m], b.dx[j, :m]) and np.array_equal(a.xq[i, :m], b.xq[j, :m])
            and np.array_equal(a.nbr[i, :k], b.nbr[j, :k])
            and np.array_equal(a.phi[i, :k, :m], b.phi[j, :k, :m])
            and np.array_equal(a.dphi[:, i, :k, :m], b.dphi[:, j, :k, :m]))


def _changed_cells(old, new) -> tuple[ndarray, ndarray]:
    """Positions in ``old`` and ``new`` (bases over some cells, or None) of
    the cells that are not in both with the same quadrature and functions."""
    if old is None or new is None:
        return (np.zeros(0, np.int64) if old is None else np.arange(old.nelems),
                np.zeros(0, np.int64) if new is None else np.arange(new.nelems))
    _, io, jn = np.intersect1d(old.tind, new.tind, return_indices=True)
    same = np.array([_same_cell(old, i, new, j) for i, j in zip(io, jn)], dtype=bool)
    keep_o = np.ones(old.nelems, dtype=bool)
    keep_n = np.ones(new.nelems, dtype=bool)
    keep_o[io[same]] = False
    keep_n[jn[same]] = False
    return np.nonzero(keep_o)[0], np.nonzero(keep_n)[0]


def _changed(mls, pos: ndarray, w: int, new) -> ndarray:
    """(len(pos),) True for the cells at ``pos`` of ``mls`` (MLSData) whose
    shape functions differ in ``new`` (over its first ``w`` neighbours)."""
    return ((new.dphi != mls.dphi[:, pos, :w]).any(axis=(0, 2, 3))
            | (new.phi != mls.phi[pos, :w]).any(axis=(1, 2)))


def _put_back(basis, pos: ndarray, saved, live: ndarray | None = None) -> None:
    """Undo an in-place change of the cells at ``pos`` of ``basis`` from
    ``saved`` (their :func:`subset` copy taken before it)."""
    basis.dx[pos] = saved.dx
    w = saved.mls.phi.shape[1]
    basis.mls.phi[pos, :w] = saved.mls.phi
    basis.mls.dphi[:, pos, :w] = saved.mls.dphi
    if live is not None:
        live[pos] = True


def _comparable(old, new) -> bool:
    """Whether :func:`weights_change` can tell which cells keep their
    functions (no enrichment: enriched functions see the tips directly)."""
    return (old.enrich is None and new.enrich is None and old.criterion == new.criterion
            and old.power == new.power)


def _unchanged_cut_cells(cut_part, pos: ndarray, cut: ndarray, old, new) -> ndarray:
    """Positions (of ``pos`` in the cut part) of cells that stay cut with the
    same rule (the same crack segments meet the cell) and the same weights
    at those points for the ``old`` and ``new`` discontinuities: their
    functions stay, so they are not rebuilt."""
    from .bases.change import weights_change
    from .bases.cutcells import near_rows

    if not pos.size or not _comparable(old, new):
        return np.zeros(0, dtype=np.int64)
    mesh = cut_part.mesh
    bounds = [(d.table, np.minimum(d.table[:, 0:2], d.table[:, 2:4]),
               np.maximum(d.table[:, 0:2], d.table[:, 2:4])) for d in (old, new)]
    keep = []
    for k in pos[np.isin(cut_part.tind[pos], cut)]:
        poly = mesh.p[:, mesh.t[:, cut_part.tind[k]]].T
        a, b = (near_rows(poly, *tb) for tb in bounds)
        if a.shape == b.shape and np.array_equal(a, b):
            keep.append(k)
    if not keep:
        return np.zeros(0, dtype=np.int64)
    keep = np.array(keep)
    moved = weights_change(cut_part.cloud, mesh.p.T, cut_part.xq[keep], cut_part.mls.nbr[keep],
                           old, new)
    return keep[~moved]


def _sum(parts: list, N: int) -> csr_matrix:
    """Sum of sparse (N, N) matrices without adding to an empty one."""
    if not parts:
        return csr_matrix((N, N))
    out = parts[0].tocsr()
    for p in parts[1:]:
        out = out + p
    return out


class Model:
    """FE, EFG and interface cells of a ``skfem.MeshQuad`` as one model.

    Parameters
    ----------
    mesh : ``skfem.MeshQuad``.
    material : an :class:`Elastic`, or a list of ``(Elastic, region)`` pairs
        that must cover every cell exactly once (regions as in
        :func:`skfem_efg.partition.region_mask`).
    efg : region of EFG cells; None for a pure-FE model.
    interface : "auto" (one layer of cells around the EFG region), None or a
        region.
    fe_edges : boundary facets of the EFG region (names, indices, callable)
        along which a row of interface cells makes the boundary vertices FE
        nodes, for nodal conditions and prescribed motion (seed §4.2.2).
    ramp : "linear" or "cubic" interface ramp.
    dmax, weight, support : EFG supports (see :class:`EFGBasis`).
    fe_gauss, efg_gauss : Gauss points per direction in FE cells (2; 1 warns:
        one point needs hourglass control) and in EFG/interface cells (4).
    lumping : lumped mass in EFG and interface cells: "rowsum" (S2.35) or
        "hrz" (cell-wise diagonal scaling: positive with enriched bases).
    fe_integration : "full" (every term with fe_gauss², the default) or
        "selective": the λ (volumetric) term of FE cells at one Gauss point,
        the μ term at fe_gauss² (no volumetric locking as ν → 0.5; see
        :mod:`skfem_efg.selective`). EFG and interface cells are unchanged.
    """

    def __init__(self, mesh, material: Elastic | list, efg: Any = None,
                 interface: Any = "auto", fe_edges: Any = None, ramp: str = "linear",
                 dmax: float = 3.5, weight: str = "cubic-tensor",
                 support: ndarray | None = None, fe_gauss: int = 2, efg_gauss: int = 4,
                 cond_max: float = 1e12, cracks=(), cavities=(), enrich: str | None = None,
                 enrich_radius: tuple | None = None, enrich_ramp: str = "quintic",
                 criterion: str = "diffraction", cavity_criterion: str = "auto",
                 lumping: str = "rowsum", fe_integration: str = "full"):
        from .selective import check_fe_integration

        check_mesh(mesh)
        self.fe_integration = check_fe_integration(fe_integration, fe_gauss)
        if lumping not in ("rowsum", "hrz"):
            raise ValueError(f"lumping must be 'rowsum' or 'hrz', got {lumping!r}")
        self.lumping = lumping
        self.mesh = mesh
        self.partition = partition(mesh, efg, interface, fe_edges)
        self._set_materials(material)
        self._check_material_jumps()
        if fe_gauss == 1:
            warnings.warn("1×1 Gauss points in FE cells give zero-energy hourglass modes; "
                          "the model has no hourglass control", stacklevel=2)
        self.fe_quadrature = gauss_quadrature(fe_gauss)
        self.efg_quadrature = gauss_quadrature(efg_gauss)
        self.N = 2 * mesh.nvertices
        kind = self.partition.kind
        self.fe = self.efg = self.efg_cut = self.interface = self.cloud = None
        if np.any(kind == FE):
            import skfem

            cells = self.partition.cells(FE)
            self.fe = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementQuad1()),
                                  elements=None if cells.size == mesh.nelements else cells,
                                  quadrature=self.fe_quadrature)
        self._disc_options = dict(enrich=enrich, enrich_radius=enrich_radius, ramp=enrich_ramp,
                                  criterion=criterion, cavity_criterion=cavity_criterion)
        self.cond_max = cond_max
        self.discontinuities = None
        if cracks or cavities:
            from .bases.discontinuity import Discontinuities

            self.discontinuities = Discontinuities(cracks, cavities, enrich=enrich,
                                                   enrich_radius=enrich_radius,
                                                   ramp=enrich_ramp, criterion=criterion,
                                                   cavity_criterion=cavity_criterion)
            self._check_discontinuities()
        elif enrich is not None:
            raise ValueError("enrichment needs cracks (their tips)")
        if np.any(kind != FE):
            from .bases.efg import EFGBasis
            from .bases.nodes import NodeCloud

            nodes = np.nonzero(self.partition.efg_node)[0]
            if self.discontinuities is not None and self.discontinuities.cavities:
                nodes = nodes[~self.discontinuities.inside_cavity(mesh.p[:, nodes])]
            self.cloud = NodeCloud(mesh, nodes, dmax=dmax, weight=weight, support=support)
            if np.any(kind == EFG):
                cells = self.partition.cells(EFG)
                cut = np.zeros(0, dtype=np.int64)
                disc = self.discontinuities
                if disc is not None and disc.cracks:
                    from .bases.cutcells import cells_cut, cut_cell_quadrature

                    cut = cells_cut(mesh, cells, disc.table)
                uncut = np.setdiff1d(cells, cut)
                if uncut.size:
                    self.efg = EFGBasis(mesh, elements=uncut, cloud=self.cloud,
                                        quadrature=self.efg_quadrature, cond_max=cond_max,
                                        discontinuities=disc)
                    self.cloud = self.efg.cloud  # cavities may have removed unseen nodes
                if cut.size:  # cells a crack cuts: triangles on each side
                    self.efg_cut = EFGBasis(mesh, elements=cut, cloud=self.cloud,
                                            quadrature=cut_cell_quadrature(
                                                mesh, cut, disc.table, efg_gauss),
                                            cond_max=cond_max, discontinuities=disc)
            if np.any(kind == INTERFACE):
                from .bases.interface import InterfaceBasis

                disc = self.discontinuities
                self.interface = InterfaceBasis(mesh, self.partition.cells(INTERFACE),
                                                self.partition.fe_node, self.cloud, ramp=ramp,
                                                quadrature=self.efg_quadrature,
                                                cond_max=cond_max,
                                                discontinuities=disc if disc is not None
                                                and disc.cracks else None)
        self.ramp = ramp
        self._fe_sub = {}
        self._v2c = None
        self._pattern = None
        self._fe_arrays = None
        self._efg_live = None  # slots of ``efg`` still in use after crack updates

    @property
    def cracks(self) -> list:
        """The model's current cracks."""
        return [] if self.discontinuities is None else list(self.discontinuities.cracks)

    def affected_cells(self, old, new) -> ndarray:
        """EFG and interface cells whose shape functions can differ between the crack sets
        ``old`` and ``new`` (:class:`Discontinuities`): cells within the
        supports (and the enrichment radius r₂) of where the cracks differ,
        tips included. A weight w_I(x) sees a crack only through the ray
        x → x_I crossing it, or through the path round a tip (diffraction),
        and x_I − x lies in the support box (tensor weights) or disc; the
        enrichment acts within r₂ of a tip. Memory: (2, ncells, npoints)."""
        mesh = self.mesh
        # the smallest nodal spacing sets the sampling (any spacing is safe: the
        # boxes are padded by it)
        h = float(self.cloud.supp.min()) / self.cloud.dmax
        changed = _unique_points(_crack_difference(old.cracks, new.cracks, 0.25 * h))
        if not changed.size:
            return np.zeros(0, dtype=np.int64)
        cloud = self.cloud
        cells = np.nonzero(self.partition.kind != FE)[0]  # EFG and interface cells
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

        def box_gap(pts):  # per-axis gap (2, ncells, npts) from cell boxes to points
            return np.maximum(np.maximum(lo[:, :, None] - pts[:, None], pts[:, None]
                                         - hi[:, :, None]), 0.0)

        gap = box_gap(changed)
        if cloud.wkind <= 1:  # tensor weights: the support is a rectangle
            s = cloud.supp.max(axis=0) * (1 + 1e-9) + pad
            near = ((gap[0] <= s[0]) & (gap[1] <= s[1])).any(axis=1)
        else:
            near = (np.hypot(gap[0], gap[1]) <= cloud.reach * (1 + 1e-9) + pad).any(axis=1)
        if tips:
            gt = box_gap(np.concatenate(tips, axis=1))
            near |= (np.hypot(gt[0], gt[1]) <= r2 * (1 + 1e-9)).any(axis=1)
        return cells[near]

    def update_cracks(self, cracks, K=None, m: ndarray | None = None, inplace: bool = False):
        """Replace the cracks, rebuilding only the EFG cells whose shape
        functions change (:meth:`affected_cells`), and patch K and the
        lumped mass m if given: K − Σ_old K_c + Σ_new K_c over those cells.

        Returns (K, m, cells rebuilt). With ``inplace`` K's data (when it has
        the model's pattern) and m are changed in place (no copies of K). The
        new cracks must lie in EFG cells; the cavities and the options stay."""
        from .bases.discontinuity import Discontinuities
        from .threads import threads_for

        old = self.discontinuities
        if old is None:
            raise ValueError("update_cracks needs a model built with cracks")
        new = Discontinuities(cracks, old.cavities, power=old.power, **self._disc_options)
        cells = self.affected_cells(old, new)
        with threads_for(cells.size):
            return self._update_cracks(old, new, cells, K, m, inplace)

    def _update_cracks(self, old, new, cells, K, m, inplace):
        from .bases.efg import EFGBasis
        from .bases.subsets import concatenate, overwrite, subset, with_functions

        saved = self.discontinuities
        self.discontinuities = new
        try:
            self._check_discontinuities(old)
        except ValueError:
            self.discontinuities = saved
            raise
        affected = cells
        mesh = self.mesh
        efg, cutb = self.efg, self.efg_cut
        # live uncut cells keep their slot in ``efg`` (same Gauss points, so
        # the same neighbours: phi, dphi are overwritten in place); a slot
        # whose cell gets cut is emptied (zero weights) and the cell moves to
        # ``efg_cut``, a small part that is rebuilt by copying
        if efg is not None:
            if self._efg_live is None:
                self._efg_live = np.ones(efg.nelems, dtype=bool)
            pos = np.nonzero(np.isin(efg.tind, cells) & self._efg_live)[0]
        else:
            pos = np.zeros(0, dtype=np.int64)
        old_parts = []  # cells taken out, cells put in, and (before, after) of
        new_parts = []  # cells that keep their points and neighbours
        pairs = []
        keep_cut = old_cut = None
        from .bases.cutcells import cells_cut, cut_cell_quadrature

        cut = (cells_cut(mesh, cells, new.table) if new.cracks and cells.size
               else np.zeros(0, np.int64))
        n_cut = int(round(np.sqrt(self.efg_quadrature[0].shape[1])))  # Gauss points a piece
        if cutb is not None:
            hit = np.isin(cutb.tind, cells)
            if hit.any():  # cut cells that keep their rule and weights: not rebuilt
                same = _unchanged_cut_cells(cutb, np.nonzero(hit)[0], cut, old, new)
                hit[same] = False
                cells = cells[~np.isin(cells, cutb.tind[same])]
            if not hit.any():
                keep_cut = cutb
            else:  # the cells that stay go in place, or the part is joined anew
                old_cut = subset(cutb, np.nonzero(hit)[0])
        # evaluate before anything is patched; the in-place writes on the way
        # are undone if an evaluation fails (e.g. a singular moment matrix), so
        # that the model stays as it was and the caller may go on without it
        undo = []
        try:
            if pos.size:
                stays = ~np.isin(efg.tind[pos], cut)
                p_in = pos[stays]
                efg.disc = new
                undo.append(lambda: setattr(efg, "disc", old))
                sieved = bool(p_in.size) and _comparable(old, new)
                if sieved:  # only cells with new weights
                    from .bases.change import weights_change

                    w = int(efg.mls.nnb[p_in].max())
                    p_in = p_in[weights_change(efg.cloud, mesh.p.T, efg.xq[p_in],
                                               efg.mls.nbr[p_in, :w], old, new)]
                if p_in.size:
                    X = efg.X if efg.X.ndim == 2 else efg.X[:, p_in]
                    w = int(efg.mls.nnb[p_in].max())
                    d = efg.shape_functions(efg.xq[p_in], efg.tind[p_in], X, where="cell",
                                   known=efg.mls.nbr[p_in, :w])
                    if not np.array_equal(d.nbr, efg.mls.nbr[p_in, :w]):
                        raise RuntimeError("neighbour lists changed with the cracks")
                    # only cells whose functions really changed enter the patch (the
                    # affected set and the sieve are bounds: the sieve keeps cells
                    # where a factor changes but the weight is zero either way)
                    diff = _changed(efg.mls, p_in, w, d)
                    p_ch = p_in[diff]
                    if p_ch.size:
                        phi, dphi = ((d.phi, d.dphi) if diff.all()
                                     else (d.phi[diff], d.dphi[:, diff]))
                        before = subset(efg, p_ch)  # copies, before the overwrite
                        undo.append(lambda b=before, p=p_ch: _put_back(efg, p, b))
                        efg.mls.phi[p_ch, :w] = phi
                        efg.mls.dphi[:, p_ch, :w] = dphi
                        pairs.append((before, with_functions(before, phi, dphi)))
                gone = pos[~stays]
                if gone.size:
                    old_parts.append(subset(efg, gone))
                    undo.append(lambda b=old_parts[-1], p=gone:
                                _put_back(efg, p, b, live=self._efg_live))
                    efg.dx[gone] = 0.0
                    efg.mls.phi[gone] = 0.0
                    efg.mls.dphi[:, gone] = 0.0
                    self._efg_live[gone] = False
                efg.refresh()
            itf = self.interface
            if itf is not None and itf.disc is not None:
                undo.append(lambda d0=itf.disc: setattr(itf, "disc", d0))
                pi = np.nonzero(np.isin(itf.tind, cells))[0]
                if pi.size:  # interface cells: never cut, same neighbours, rebuilt in place
                    before = subset(itf, pi)
                    undo.append(lambda b=before, p=pi: _put_back(itf, p, b))
                    itf.disc = new
                    X = itf.X if itf.X.ndim == 2 else itf.X[:, pi]
                    d = itf.shape_functions(itf.xq[pi], itf.tind[pi], X, where="cell")
                    w = d.nbr.shape[1]
                    if not np.array_equal(d.nbr, itf.mls.nbr[pi, :w]):
                        raise RuntimeError("interface neighbour lists changed with the cracks")
                    diff = _changed(before.mls, np.arange(pi.size), w, d)
                    itf.mls.phi[pi, :w] = d.phi
                    itf.mls.dphi[:, pi, :w] = d.dphi
                    itf.refresh()
                    if diff.any():
                        pairs.append((subset(before, np.nonzero(diff)[0]), subset(itf, pi[diff])))
                itf.disc = new
            cells = cells[self.partition.kind[cells] == EFG]
            # cells for the cut part: affected cells that are cut, and affected
            # cells not (or no longer) in a live slot of ``efg``
            live = np.zeros(mesh.nelements, dtype=bool)
            if efg is not None:
                live[efg.tind[self._efg_live]] = True
            rest = cells[~live[cells]]
            pieces = []
            rest_cut = rest[np.isin(rest, cut)]
            rest_whole = rest[~np.isin(rest, cut)]  # in the cut part, with the Gauss rule
            template = cutb if cutb is not None else efg  # same nodes and options

            def part(elements, quadrature):
                if template is None:
                    return EFGBasis(mesh, elements=elements, cloud=self.cloud,
                                    quadrature=quadrature, cond_max=self.cond_max,
                                    discontinuities=new)
                return template.on_cells(elements, quadrature, new, cloud=self.cloud)

            if rest_cut.size:
                pieces.append(part(rest_cut, cut_cell_quadrature(mesh, rest_cut, new.table, n_cut)))
            if rest_whole.size:
                X, W = self.efg_quadrature
                ng = rest_whole.size
                pieces.append(part(rest_whole, (
                    np.ascontiguousarray(np.broadcast_to(X[:, None], (2, ng, X.shape[1]))),
                    np.ascontiguousarray(np.broadcast_to(W, (ng, W.shape[0]))))))
            new_cut = concatenate(pieces) if pieces else None
            new_cut_parts = []
            if old_cut is not None or new_cut is not None:  # patch only cells that changed
                o_ch, n_ch = _changed_cells(old_cut, new_cut)
                if o_ch.size:
                    old_parts.append(subset(old_cut, o_ch))
                if n_ch.size:
                    new_cut_parts.append(subset(new_cut, n_ch))
        except BaseException:
            for fn in reversed(undo):
                fn()
            for b in (efg, self.interface):
                if b is not None:
                    b.refresh()
            self.discontinuities = saved
            raise
        new_parts += new_cut_parts
        pattern = self._pattern  # still valid while it holds the new node pairs
        # live uncut and interface cells keep their neighbours: only the cut
        # part can bring node pairs the pattern lacks
        keep_pattern = pattern is not None and all(pattern.contains(b.nbr) for b in new_cut_parts)
        if K is not None and (old_parts or new_parts or pairs):
            K = self._patch_stiffness(K, pairs, old_parts, new_parts, keep_pattern, inplace)
        old_parts += [b for b, _ in pairs]
        new_parts += [b for _, b in pairs]
        if m is not None:
            from .assembly import node_masses

            m = m if inplace else np.array(m, dtype=float)
            change = np.zeros(mesh.nvertices)
            for sign, parts in ((-1.0, old_parts), (1.0, new_parts)):
                for b in parts:
                    change += sign * node_masses(b, self._cell_factor(b.tind, "rho"),
                                                 self.lumping)
            m[0::2] += change
            m[1::2] += change
        if old_cut is None:
            self.efg_cut = concatenate([keep_cut, new_cut])
        elif new_cut is not None and overwrite(cutb, np.nonzero(hit)[0], new_cut):
            self.efg_cut = cutb  # the same cells, re-cut in place
        else:  # cells came or went: join the rest and the new ones
            rest_pos = np.nonzero(~hit)[0]
            self.efg_cut = concatenate([subset(cutb, rest_pos) if rest_pos.size else None,
                                        new_cut])
        for b in (self.efg, self.efg_cut):
            if b is not None:
                b.disc = new
        if not keep_pattern:
            self._pattern = None
        self._v2c = None
        return K, m, affected

    def _patch_stiffness(self, K, pairs: list, old_parts: list, new_parts: list,
                         keep_pattern: bool, inplace: bool):
        """K − Σ_old K_c + Σ_new K_c: ``pairs`` (before, after) of cells that
        keep their points and neighbours go in as one difference; cells only
        taken out or only put in on their own (:meth:`Pattern.add_change`)."""
        from .assembly import Pattern

        K = K.tocsr()
        pattern = self._pattern
        in_place = keep_pattern and pattern.fits(K)
        everything = old_parts + new_parts + [b for pair in pairs for b in pair]
        if in_place:
            data = K.data if inplace else K.data.copy()  # same pattern: add in place
            target = pattern
        else:
            target = Pattern([b.nbr for b in everything], self.mesh.nvertices)
            data = np.zeros(target.dcols.size)
        for before, after in pairs:
            target.add_change(data, after.nbr, after.nnb, self._cell_D(after.tind),
                              new=(after.dphi, after.dx), old=(before.dphi, before.dx))
        for b in old_parts:
            target.add_change(data, b.nbr, b.nnb, self._cell_D(b.tind), old=(b.dphi, b.dx))
        for b in new_parts:
            target.add_change(data, b.nbr, b.nnb, self._cell_D(b.tind), new=(b.dphi, b.dx))
        if in_place:
            return K if inplace else target.matrix(data)
        K = (K + target.matrix(data)).tocsr()
        K.sort_indices()
        return K

    def _check_discontinuities(self, old=None) -> None:
        """Cracks and cavities must lie in EFG cells (and inside the body);
        segments of ``old`` (earlier discontinuities, already checked) are
        not checked again."""
        from .partition import find_cells

        disc = self.discontinuities
        known = set() if old is None else {seg.tobytes() for c in old.cracks
                                          for seg in c.segments}
        for c in disc.cracks:
            seg = np.linspace(0.0, 1.0, 33)
            new = np.array([s.tobytes() not in known for s in c.segments])
            if not new.any():
                continue
            p = c.points.T
            a, b = p[:, :-1][:, new], p[:, 1:][:, new]
            pts = (a[:, :, None] + (b[:, :, None] - a[:, :, None]) * seg).reshape(2, -1)
            cells = find_cells(self.mesh, pts)
            if np.any(cells < 0):
                j = np.nonzero(cells < 0)[0][0]
                # a crack from a free edge may touch the boundary at its mouth
                inner = find_cells(self.mesh, pts[:, cells < 0] * (1 - 1e-9)
                                   + 1e-9 * pts.mean(axis=1, keepdims=True))
                if np.any(inner < 0):
                    raise ValueError(f"crack {c.name!r} leaves the body near "
                                     f"({pts[0, j]:.6g}, {pts[1, j]:.6g})")
            kinds = self.partition.kind[cells[cells >= 0]]
            if np.any(kinds != EFG):
                raise ValueError(f"crack {c.name!r} runs through FE or interface cells: "
                                 f"cracks must lie in the EFG region")
        for cav in disc.cavities if old is None else ():  # updates keep the cavities
            c = self.mesh.p[:, self.mesh.t].mean(axis=1)
            inside = cav.contains(c) | cav.contains(self.mesh.p[:, self.mesh.t]).any(axis=0)
            if np.any(inside & (self.partition.kind != EFG)):
                raise ValueError("a cavity reaches FE or interface cells: cavities must lie "
                                 "in the EFG region")

    # ------------------------------------------------------------------
    # materials
    # ------------------------------------------------------------------
    def _set_materials(self, material) -> None:
        n = self.mesh.nelements
        if isinstance(material, Elastic):
            self.materials = [material]
            self.cell_material = np.zeros(n, dtype=np.int64)
            return
        if not isinstance(material, (list, tuple)) or not material:
            raise ValueError("material must be an Elastic or a list of (Elastic, region) pairs")
        self.materials = []
        cm = np.full(n, -1, dtype=np.int64)
        for k, pair in enumerate(material):
            if not (isinstance(pair, (list, tuple)) and len(pair) == 2
                    and isinstance(pair[0], Elastic)):
                raise ValueError(f"material[{k}] must be an (Elastic, region) pair")
            mask = region_mask(self.mesh, pair[1], f"material[{k}] region")
            twice = np.nonzero(mask & (cm >= 0))[0]
            if twice.size:
                raise ValueError(f"material[{k}] overlaps material[{cm[twice[0]]}] at cells "
                                 f"{twice[:10].tolist()}")
            cm[mask] = k
            self.materials.append(pair[0])
        missing = np.nonzero(cm < 0)[0]
        if missing.size:
            raise ValueError(f"no material covers cells {missing[:10].tolist()} "
                             f"({missing.size} in all)")
        self.cell_material = cm

    def _check_material_jumps(self) -> None:
        """Warn where two materials meet between EFG or interface cells: the
        MLS functions are smooth there and cannot follow the strain jump
        (a 10⁴ contrast in series errs by 24 % at 12 × 8 cells, O(h)); a jump
        on an FE–FE or FE–interface edge is represented exactly."""
        if len(self.materials) < 2:
            return
        a, b = self.mesh.f2t
        inner = b >= 0
        a, b = a[inner], b[inner]
        kind, cm = self.partition.kind, self.cell_material
        jump = (kind[a] != FE) & (kind[b] != FE) & (cm[a] != cm[b])
        if np.any(jump):
            E = np.array([m.E for m in self.materials])
            ratio = np.maximum(E[cm[a[jump]]], E[cm[b[jump]]]) / np.minimum(
                E[cm[a[jump]]], E[cm[b[jump]]])
            f = np.nonzero(inner)[0][jump]
            x = self.mesh.p[:, self.mesh.facets[:, f[0]]].mean(axis=1)
            warnings.warn(f"materials meet inside the EFG/interface region on {jump.sum()} "
                          f"facet(s), e.g. near ({x[0]:.6g}, {x[1]:.6g}), Young's modulus ratio up "
                          f"to {ratio.max():.3g}: MLS shape functions are smooth across a "
                          f"material interface and smear its strain jump (O(h) error); put "
                          f"material interfaces in FE cells or on the FE–interface edge",
                          stacklevel=3)

    def _cell_D(self, cells: ndarray) -> ndarray:
        """Thickness-weighted Voigt D of cells, (n, 3, 3)."""
        Ds = np.array([m.D * m.thickness for m in self.materials])
        return np.ascontiguousarray(Ds[self.cell_material[cells]])

    def _cell_factor(self, cells: ndarray, attr: str) -> ndarray:
        vals = np.array([getattr(m, attr) * (m.thickness if attr != "thickness" else 1.0)
                         for m in self.materials])
        return vals[self.cell_material[cells]]

    # ------------------------------------------------------------------
    @property
    def bases(self) -> list:
        """The bases of the non-empty parts, FE first."""
        return [b for b in (self.fe, self.efg, self.efg_cut, self.interface) if b is not None]

    def __repr__(self) -> str:
        return (f"<skfem_efg Model: {self.partition.summary()}, {self.N} DOFs, "
                f"{len(self.materials)} material(s)>")

    def _fe_subbases(self):
        """(material, FE basis on that material's FE cells) pairs."""
        if self.fe is None:
            return []
        cells = self.partition.cells(FE)
        mats = np.unique(self.cell_material[cells])
        if mats.size == 1:
            return [(self.materials[mats[0]], self.fe)]
        import skfem

        out = []
        for k in mats:
            if k not in self._fe_sub:
                sel = cells[self.cell_material[cells] == k]
                self._fe_sub[k] = skfem.Basis(self.mesh, self.fe.elem, elements=sel,
                                              quadrature=self.fe_quadrature)
            out.append((self.materials[k], self._fe_sub[k]))
        return out

    # ------------------------------------------------------------------
    # assembly
    # ------------------------------------------------------------------
    def stiffness(self) -> csr_matrix:
        """Global stiffness (N, N): scikit-fem's ``linear_elasticity`` on the
        FE cells, the numba kernel on EFG and interface cells."""
        import skfem
        from skfem.models.elasticity import linear_elasticity

        selective = self.fe_integration == "selective"
        if self.cloud is None:  # pure FE: scikit-fem's own assembly
            if selective:
                from .selective import selective_elasticity

                parts = [mat.thickness * selective_elasticity(basis, mat.lam, mat.mu)
                         for mat, basis in self._fe_subbases()]
            else:
                parts = [mat.thickness * skfem.asm(linear_elasticity(mat.lam, mat.mu), basis)
                         for mat, basis in self._fe_subbases()]
            return _sum(parts, self.N)
        from .threads import threads_for

        with threads_for(self.mesh.nelements):
            pattern = self.pattern
            data = np.zeros(pattern.dcols.size)
            for k, (nbr, nnb, _, dphi, dx, cells) in enumerate(self._parts()):
                D = self._cell_D(cells)
                if selective and k == 0 and self.fe is not None:  # FE cells: split D
                    from .selective import split_D

                    vol, D = split_D(D)
                    _, _, _, dphi1, dx1, _ = self._fe_one_point()
                    pattern.add_stiffness(data, dphi1, dx1, nbr, nnb, np.ascontiguousarray(vol))
                pattern.add_stiffness(data, dphi, dx, nbr, nnb, np.ascontiguousarray(D))
        return pattern.matrix(data)

    def _fe_one_point(self):
        """(nbr, nnb, phi, dphi, dx, cells) of the FE cells at their centres."""
        import skfem

        from .selective import one_point_basis

        cells = self.partition.cells(FE)
        b = one_point_basis(self.fe)
        e = skfem.ElementQuad1()
        vals = [e.gbasis(b.mapping, b.X, i, tind=cells)[0] for i in range(4)]
        phi = np.stack([np.asarray(v) for v in vals], axis=1)
        dphi = np.stack([np.asarray(v.grad) for v in vals], axis=2)
        nbr = np.ascontiguousarray(self.mesh.t[:, cells].T, dtype=np.int64)
        return nbr, np.full(cells.size, 4, dtype=np.int64), phi, dphi, b.dx, cells

    @property
    def pattern(self):
        """The CSR pattern shared by all parts (built once, on first use)."""
        if self._pattern is None:
            from .assembly import Pattern

            self._pattern = Pattern([p[0] for p in self._parts()], self.mesh.nvertices)
        return self._pattern

    def _parts(self):
        """(nbr, nnb, phi, dphi, dx, cells) of the FE, EFG and interface parts;
        the FE part from scalar Q1 functions at the FE quadrature points."""
        out = []
        if self.fe is not None:
            if self._fe_arrays is None:
                import skfem

                cells = self.partition.cells(FE)
                e = skfem.ElementQuad1()
                X = self.fe.X
                vals = [e.gbasis(self.fe.mapping, X, i, tind=cells)[0] for i in range(4)]
                phi = np.stack([np.asarray(v) for v in vals], axis=1)
                dphi = np.stack([np.asarray(v.grad) for v in vals], axis=2)
                nbr = np.ascontiguousarray(self.mesh.t[:, cells].T, dtype=np.int64)
                self._fe_arrays = (nbr, np.full(cells.size, 4, dtype=np.int64), phi, dphi,
                                   self.fe.dx, cells)
            out.append(self._fe_arrays)
        for b in (self.efg, self.efg_cut, self.interface):
            if b is not None:
                out.append((b.nbr, b.nnb, b.phi, b.dphi, b.dx, b.tind))
        return out

    def mass(self, lumped: bool = True):
        """Mass: lumped (N,) vector (``lumping``: row sums, or "hrz" in EFG
        and interface cells), or the consistent (N, N) matrix."""
        import skfem
        from skfem.helpers import dot

        if lumped:
            m = np.zeros(self.N)
            for mat, basis in self._fe_subbases():
                rho = mat.rho * mat.thickness
                m += skfem.asm(skfem.LinearForm(lambda v, w, r=rho: r * (v[0] + v[1])), basis)
            for basis in (self.efg, self.efg_cut, self.interface):
                if basis is not None:
                    from .assembly import lumped_mass

                    m += lumped_mass(basis, self._cell_factor(basis.tind, "rho"), check=False,
                                     scheme=self.lumping)
            used = np.zeros(self.N, dtype=bool)
            for basis in self.bases:
                used[basis.element_dofs.ravel()] = True
            bad = np.nonzero(used & ~(m > 0))[0]
            if bad.size:
                raise ValueError(f"lumped mass is not positive at DOFs {bad[:10].tolist()}")
            return m
        if self.cloud is None:
            parts = []
            for mat, basis in self._fe_subbases():
                rho = mat.rho * mat.thickness
                parts.append(skfem.asm(skfem.BilinearForm(
                    lambda u, v, w, r=rho: r * dot(u, v)), basis))
            return _sum(parts, self.N)
        pattern = self.pattern
        data = np.zeros(pattern.dcols.size)
        for nbr, nnb, phi, _, dx, cells in self._parts():
            pattern.add_mass(data, phi, dx, nbr, nnb, self._cell_factor(cells, "rho"))
        return pattern.matrix(data)

    def body_force(self, b: Field) -> ndarray:
        """Load vector of a body force b (force per volume), constant (2,) or
        callable x (2, ...) -> (2, ...)."""
        import skfem
        from skfem.helpers import dot

        f = np.zeros(self.N)
        for basis in self.bases:
            x = np.asarray(basis.global_coordinates())
            bx = _field_at(b, x, "body force")
            t = self._cell_factor(basis.tind if basis.tind is not None
                                  else np.arange(self.mesh.nelements), "thickness")
            bt = bx * t[None, :, None]
            f += skfem.asm(skfem.LinearForm(lambda v, w: dot(w.bt, v)), basis,
                           bt=skfem.element.DiscreteField(bt))
        return f

    def traction(self, facets: Any, t: Field, intorder: int = 7) -> ndarray:
        """Load vector of a line traction t (force per area) on mesh facets of
        any part (boundary or interior lines): constant (2,) or callable."""
        fac = facets_of(self.mesh, facets, "traction facets")
        x, w, cells = self._facet_points(fac, intorder)
        tx = _field_at(t, x, "traction")  # (2, nf, nq)
        thick = self._cell_factor(cells, "thickness")[:, None]
        P = self.probes_at(x.reshape(2, -1), np.repeat(cells, x.shape[2]))
        load = (tx * (w * thick)[None]).reshape(2, -1)
        return P.T @ load.ravel()

    def pressure(self, facets: Any, p: float | Callable, intorder: int = 7) -> ndarray:
        """Load vector of a pressure p on boundary facets (t = −p n)."""
        fac = facets_of(self.mesh, facets, "pressure facets")
        inner = fac[self.mesh.f2t[1, fac] >= 0]
        if inner.size:
            raise ValueError(f"pressure acts on boundary facets only; facets "
                             f"{inner[:10].tolist()} ({inner.size} in all) are interior")
        n = self._facet_normals(fac)

        def traction(x):
            pv = p(x) if callable(p) else p
            return -np.asarray(pv, dtype=float) * n[:, :, None]

        return self.traction(fac, traction, intorder)

    def point_load(self, x: ndarray, F: ndarray) -> ndarray:
        """Load vector of forces F (2, n) at points x (2, n) of any part (at an
        FE node it is the nodal force)."""
        x = self._check_points(x)
        F = np.asarray(F, dtype=float)
        if F.shape != x.shape and F.size == x.size and x.shape[1] == 1:
            F = F.reshape(2, 1)  # one point: F as (2,)
        if F.shape != x.shape:
            raise ValueError(f"point_load: forces have shape {F.shape}, points {x.shape}: "
                             f"expected both (2, n)")
        if not np.all(np.isfinite(F)):
            raise ValueError("point_load: forces have non-finite values")
        return self.probes(x).T @ F.ravel()

    # ------------------------------------------------------------------
    # boundary conditions
    # ------------------------------------------------------------------
    def dofs(self, facets: Any = None, nodes: Any = None, components: str = "xy") -> ndarray:
        """DOFs for nodal essential conditions (scikit-fem ``condense`` /
        ``enforce``) on facets or vertices. They must be FE nodes (where the
        approximation interpolates); EFG edges need ``fe_edges`` rows or an
        EFG :class:`Dirichlet`."""
        if (facets is None) == (nodes is None):
            raise ValueError("give facets or nodes")
        if facets is not None:
            verts = np.unique(self.mesh.facets[:, facets_of(self.mesh, facets)])
        elif callable(nodes):
            verts = np.nonzero(nodes(self.mesh.p))[0]
        else:
            verts = np.unique(np.asarray(nodes, dtype=np.int64))
        if verts.size == 0:
            raise ValueError("no nodes selected")
        if verts.min() < 0 or verts.max() >= self.mesh.nvertices:
            raise ValueError(f"node indices out of range [0, {self.mesh.nvertices})")
        bad = verts[~self.partition.fe_node[verts]]
        if bad.size:
            raise ValueError(
                f"nodes {bad[:10].tolist()} are EFG nodes, where a nodal condition is wrong (EFG "
                f"shape functions do not interpolate): add a row of interface cells there with "
                f"fe_edges=..., or use a Dirichlet condition on model.efg_boundary(...)")
        comps = {"x": (0,), "y": (1,), "xy": (0, 1)}.get(components)
        if comps is None:
            raise ValueError(f"components must be 'x', 'y' or 'xy', got {components!r}")
        return np.sort(np.concatenate([2 * verts + c for c in comps]))

    def efg_boundary(self, facets: Any):
        """:class:`EFGFacetBasis` on facets of EFG cells (for Dirichlet)."""
        efg = self.efg if self.efg is not None else self.efg_cut
        if efg is None:
            raise ValueError("the model has no EFG cells")
        from .bases.efg import EFGFacetBasis

        return EFGFacetBasis(efg, facets=facets_of(self.mesh, facets),
                             cells=self.partition.cells(EFG))

    def solve(self, K, f: ndarray, D: ndarray | None = None, x: ndarray | None = None,
              bcs=(), **kw) -> ndarray:
        """Static solve (see :func:`skfem_efg.solve`; ``method="cg"`` for
        the iterative solver)."""
        from .solvers.static import solve

        return solve(K, f, bcs=bcs, D=D, x=x, **kw)

    # ------------------------------------------------------------------
    # evaluation at points
    # ------------------------------------------------------------------
    def find_cells(self, x: ndarray) -> ndarray:
        """Cell of each point (2, n); ValueError naming points outside."""
        x = as_points(x)
        cells = find_cells(self.mesh, x)
        out = np.nonzero(cells < 0)[0]
        if out.size:
            raise ValueError(f"{out.size} point(s) lie outside the mesh, e.g. "
                             f"({x[0, out[0]]:.6g}, {x[1, out[0]]:.6g}) at column {out[0]}")
        return cells

    @staticmethod
    def _check_points(x) -> ndarray:
        return as_points(x)

    def _values(self, x: ndarray, cells: ndarray, grad: bool):
        """Per point: (point index, node, value or (dx, dy)) triplets."""
        import skfem

        kinds = self.partition.kind[cells]
        pts, nodes, vals = [], [], []
        sel = np.nonzero(kinds == FE)[0]
        if sel.size:
            mapping = self.mesh._mapping()
            X = mapping.invF(x[:, sel, None], tind=cells[sel])
            e = skfem.ElementQuad1()
            for i in range(4):
                (fld,) = e.gbasis(mapping, X, i, tind=cells[sel])
                pts.append(sel)
                nodes.append(self.mesh.t[i, cells[sel]])
                vals.append(np.asarray(fld.grad)[:, :, 0] if grad else np.asarray(fld)[None, :, 0])
        efg = self.efg if self.efg is not None else self.efg_cut
        for kind, basis in ((EFG, efg), (INTERFACE, self.interface)):
            sel = np.nonzero(kinds == kind)[0]
            if sel.size:
                d = basis.mls_at(x[:, sel], cells[sel])
                valid = d.nbr >= 0
                p, k = np.nonzero(valid)
                pts.append(sel[p])
                nodes.append(d.nbr[p, k])
                vals.append(d.dphi[:, p, k, 0] if grad else d.phi[None, p, k, 0])
        return (np.concatenate(pts), np.concatenate(nodes), np.concatenate(vals, axis=1))

    def _matrix(self, p, node, v, n):
        rows = np.concatenate([p, n + p])
        cols = np.concatenate([2 * node, 2 * node + 1])
        return coo_matrix((np.concatenate([v, v]), (rows, cols)), shape=(2 * n, self.N)).tocsr()

    def probes_at(self, x: ndarray, cells: ndarray):
        """:meth:`probes` with known cells (e.g. points on facets)."""
        p, node, v = self._values(x, np.asarray(cells), grad=False)
        return self._matrix(p, node, v[0], x.shape[1])

    def probes(self, x: ndarray):
        """Sparse (2n, N) P with (P @ u)[c·n + i] = u_c(x_i), any part;
        ordered like scikit-fem's ``CellBasis.probes``."""
        x = self._check_points(x)
        return self.probes_at(x, self.find_cells(x))

    def gradient_probes(self, x: ndarray, cells: ndarray | None = None):
        """(Px, Py): (2n, N) matrices of ∂u_c/∂x and ∂u_c/∂y at x."""
        x = self._check_points(x)
        cells = self.find_cells(x) if cells is None else np.asarray(cells)
        p, node, v = self._values(x, cells, grad=True)
        n = x.shape[1]
        return self._matrix(p, node, v[0], n), self._matrix(p, node, v[1], n)

    def _check_u(self, u) -> ndarray:
        """A DOF vector (N,) with finite entries, or ValueError."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.N,):
            raise ValueError(f"the DOF vector must have shape ({self.N},), got {u.shape}")
        bad = np.nonzero(~np.isfinite(u))[0]
        if bad.size:
            raise ValueError(f"the DOF vector has non-finite entries at DOFs "
                             f"{bad[:10].tolist()} ({bad.size} in all)")
        return u

    def displacement(self, u: ndarray, x: ndarray) -> ndarray:
        """u^h at points (2, n) → (2, n)."""
        u = self._check_u(u)
        return (self.probes(x) @ u).reshape(2, -1)

    def strain(self, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
        """Voigt strain [ε_xx, ε_yy, γ_xy] at points (2, n) → (3, n)."""
        u = self._check_u(u)
        Px, Py = self.gradient_probes(x, cells)
        n = Px.shape[0] // 2
        gx, gy = (Px @ u).reshape(2, n), (Py @ u).reshape(2, n)
        return np.array([gx[0], gy[1], gy[0] + gx[1]])

    def stress(self, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
        """Voigt stress at points (2, n) → (3, n), with each point's material."""
        x = self._check_points(x)
        cells = self.find_cells(x) if cells is None else np.asarray(cells)
        eps = self.strain(u, x, cells)
        D = np.array([m.D for m in self.materials])[self.cell_material[cells]]
        return np.einsum("nij,jn->in", D, eps)

    def nodal_values(self, u: ndarray) -> ndarray:
        """u^h at every mesh vertex (2, nvertices): the DOFs at FE nodes, the
        evaluated approximation elsewhere (EFG DOFs are parameters)."""
        u = self._check_u(u)
        out = u.reshape(-1, 2).T.copy()
        other = np.nonzero(~self.partition.fe_node)[0]
        if other.size:
            cells = self._vertex_cells()[other]
            out[:, other] = (self.probes_at(self.mesh.p[:, other], cells) @ u).reshape(2, -1)
        return out

    def _vertex_cells(self) -> ndarray:
        """One cell for each vertex (a non-FE one where there is one)."""
        if self._v2c is None:
            t = self.mesh.t
            v2c = np.full(self.mesh.nvertices, -1, dtype=np.int64)
            order = np.argsort(self.partition.kind == FE, kind="stable")[::-1]
            for i in range(4):
                v2c[t[i, order]] = order
            self._v2c = v2c
        return self._v2c

    # ------------------------------------------------------------------
    def _facet_points(self, fac: ndarray, intorder: int):
        from skfem.quadrature import get_quadrature
        from skfem.refdom import RefLine

        X, W = get_quadrature(RefLine, intorder)
        p0 = self.mesh.p[:, self.mesh.facets[0, fac]]
        p1 = self.mesh.p[:, self.mesh.facets[1, fac]]
        s = X[0]
        x = p0[:, :, None] + (p1 - p0)[:, :, None] * s[None, None, :]
        length = np.hypot(*(p1 - p0))
        w = length[:, None] * W[None, :]
        cells = self.mesh.f2t[0, fac]
        return x, w, cells

    def _facet_normals(self, fac: ndarray) -> ndarray:
        p0 = self.mesh.p[:, self.mesh.facets[0, fac]]
        p1 = self.mesh.p[:, self.mesh.facets[1, fac]]
        t = p1 - p0
        n = np.array([t[1], -t[0]]) / np.hypot(*t)
        c = self.mesh.p[:, self.mesh.t[:, self.mesh.f2t[0, fac]]].mean(axis=1)
        flip = ((0.5 * (p0 + p1) - c) * n).sum(axis=0) < 0
        n[:, flip] *= -1
        return n
