"""EFG (meshfree MLS) approximation as scikit-fem-compatible bases.

:class:`EFGBasis` integrates over background cells of a ``skfem.MeshQuad``
(n×n Gauss, default 4×4 as in the seed); :class:`EFGFacetBasis` over
boundary facets of those cells. Global DOFs are scikit-fem's numbering for
``ElementVector(ElementQuad1())`` on the whole mesh (DOFs 2i, 2i+1 of mesh
vertex i), so FE and EFG matrices add up.

Both keep their shape functions in compact arrays per group (cell or
facet), with scikit-fem's view built lazily
(:class:`~skfem_efg.bases.compact.CompactBasis`); the cut-cell surgery of
a crack update lives in :mod:`skfem_efg.bases.subsets`.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix
from skfem import ElementQuad1, ElementVector, MeshQuad
from skfem.assembly import CellBasis
from skfem.assembly.basis import AbstractBasis
from skfem.element import DiscreteField
from skfem.quadrature import get_quadrature
from skfem.refdom import RefLine

from ..checks import positive_integer, positive_number
from ..materials import Elastic
from ..partition import as_points, check_duplicate_vertices, check_mesh, facet_normals, find_cells
from .compact import CompactBasis
from .discontinuity import Discontinuities
from .nodes import MLSData, NodeCloud
from .q1 import probe_matrix
from .toolbox import CellMethods

DEFAULT_INTORDER = 7  # 4×4 Gauss points per cell, as in the seed


def _normalize_elements(mesh, elements: Any) -> ndarray:
    """Sorted cell indices (int64) of ``elements`` (None: all cells; a
    boolean mask, indices, a callable on centroids or a subdomain name)."""
    if elements is None:
        return np.arange(mesh.nelements, dtype=np.int64)
    if isinstance(elements, ndarray) and elements.dtype == bool:
        if elements.shape != (mesh.nelements,):
            raise ValueError(f"element mask must have shape ({mesh.nelements},), "
                             f"got {elements.shape}")
        return np.nonzero(elements)[0].astype(np.int64)
    if isinstance(elements, (ndarray, list, tuple, range)):
        idx = np.asarray(elements)
        if idx.size == 0:
            raise ValueError("no elements given for the EFG basis")
        if not np.issubdtype(idx.dtype, np.integer):
            raise ValueError(f"element indices must be integers, got dtype {idx.dtype}")
        out = idx[(idx < 0) | (idx >= mesh.nelements)]
        if out.size:
            raise ValueError(f"element indices out of range [0, {mesh.nelements}): "
                             f"{out[:10].tolist()}")
        return np.unique(idx).astype(np.int64)
    idx = mesh.normalize_elements(elements)  # callable, subdomain name
    if len(idx) == 0:
        raise ValueError(f"no elements selected by {elements!r}")
    return np.asarray(idx, dtype=np.int64)


class EFGBasis(CellMethods, CompactBasis, CellBasis):
    """EFG basis over all or some cells of a ``skfem.MeshQuad``.

    Parameters
    ----------
    mesh : ``skfem.MeshQuad``; its vertices are the EFG nodes, its cells the
        background integration cells.
    elements : cells to integrate over (indices, boolean mask, callable on
        centroids or a subdomain name); all cells by default.
    dmax : support scale: node I's support half-widths are d_max·(c_xI, c_yI)
        with c the nodal spacing (S2.8).
    intorder : Gauss order per cell (default 7: 4×4 points); or give
        ``quadrature=(X, W)`` on the reference square [0, 1]².
    weight : "cubic-tensor" (seed), "quartic-tensor", "cubic-circle",
        "quartic-circle".
    basis : MLS basis, "linear" for now (enriched kinds need crack tips).
    nodes : mesh vertices carrying EFG functions (default: the vertices of
        ``elements``).
    support : optional (2, nvertices) nodal spacings c_I.
    cond_max : largest accepted condition estimate of the moment matrix.
    discontinuities : a :class:`~skfem_efg.bases.discontinuity.Discontinuities`,
        or give ``cracks``, ``cavities`` and ``enrich`` to build one. This
        basis keeps its one rule: points inside a cavity drop out, so a
        cell the cavity's boundary crosses is integrated as a staircase;
        :class:`~skfem_efg.Model` gives such cells a rule of their own
        (:mod:`~skfem_efg.bases.cavitycells`, and cut cells at cracks).
        A crack given here that meets none of ``elements`` is refused.
    cloud : a :class:`~skfem_efg.bases.nodes.NodeCloud` to share (its nodes
        and supports replace ``nodes``, ``dmax``, ``weight``, ``support``).

    Examples
    --------
    >>> import numpy as np, skfem, skfem_efg
    >>> b = skfem_efg.EFGBasis(skfem.MeshQuad.init_tensor(*2 * [np.linspace(0, 1, 5)]))
    >>> print(np.unique(np.round(b.phi.sum(axis=1), 12)))  # partition of unity
    [1.]
    """

    def __init__(self, mesh: MeshQuad, elements: Any = None, dmax: float = 3.5,
                 intorder: int | None = None,
                 quadrature: tuple[ndarray, ndarray] | None = None,
                 weight: str = "cubic-tensor", basis: str = "linear",
                 nodes: ndarray | None = None, support: ndarray | None = None,
                 cond_max: float = 1e12, discontinuities: Discontinuities | None = None,
                 cracks: Sequence = (), cavities: Sequence = (),
                 enrich: str | None = None, cloud: NodeCloud | None = None):
        check_mesh(mesh)
        if intorder is not None:
            intorder = positive_integer(intorder, "intorder (the Gauss order per cell)")
            if intorder < 2:
                raise ValueError("intorder = 1 puts one Gauss point in a cell, too few to "
                                 "integrate the products of MLS gradients (a near-singular "
                                 "stiffness); use at least 2 (the default 7 gives 4 × 4)")
        cond_max = positive_number(cond_max, "cond_max")
        elem = ElementVector(ElementQuad1())
        # scikit-fem's CellBasis set-up would build FE functions: only the common part
        AbstractBasis.__init__(self, mesh, elem,
                               intorder=DEFAULT_INTORDER if intorder is None else intorder,
                               quadrature=quadrature, refdom=mesh.refdom)
        self.tind = _normalize_elements(mesh, elements)
        self.nelems = len(self.tind)
        if discontinuities is None and (cracks or cavities or enrich):
            discontinuities = Discontinuities(cracks, cavities, enrich=enrich)
            discontinuities.check_meets(mesh, self.tind)  # the user's own cracks
            discontinuities.check_tips(mesh)
        self.disc = discontinuities
        if cloud is None:
            if nodes is None:
                nodes = np.unique(mesh.t[:, self.tind])
            else:
                nodes = np.unique(np.asarray(nodes, dtype=np.int64))
                if nodes.size == 0 or nodes.min() < 0 or nodes.max() >= mesh.nvertices:
                    raise ValueError(f"EFG node indices must lie in [0, {mesh.nvertices})")
            if self.disc is not None and self.disc.cavities:
                nodes = nodes[~self.disc.inside_cavity(mesh.p[:, nodes])]
                if nodes.size == 0:
                    raise ValueError("the cavities hold every node of the basis: no EFG node "
                                     "is left")
            check_duplicate_vertices(mesh, nodes)
            cloud = NodeCloud(mesh, nodes, dmax=dmax, weight=weight, support=support)
        self.cloud = cloud
        self.dmax = cloud.dmax
        self.weight = cloud.weight
        self.mls_basis = basis
        self.cond_max = cond_max
        self._place()

    def _place(self) -> None:
        """Points, weights and shape functions on ``tind`` with the rule X, W."""
        detDF = self.mapping.detDF(self.X, tind=self.tind)
        sign = np.sign(detDF)
        broken = (detDF == 0).any(axis=1) | (sign != sign[:, :1]).any(axis=1)
        if broken.any():
            bad = self.tind[np.nonzero(broken)[0]]
            raise ValueError(f"cells {bad[:10].tolist()} are inverted or degenerate")
        self.dx = np.abs(detDF) * np.broadcast_to(self.W, (self.nelems, self.W.shape[-1]))
        self.xq = np.ascontiguousarray(self.mapping.F(self.X, tind=self.tind).transpose(1, 2, 0))
        self.h = np.sqrt(self.dx.sum(axis=1))
        if self.disc is not None and self.disc.cavities:
            self.dx = self.dx * self.disc.active(self.xq)  # points in cavities drop out
        self.mls = self.shape_functions(self.xq, self.tind, self.X, where="cell")
        if self.disc is not None and self.disc.cavities:
            self._drop_unseen_nodes()
        self.setup_dofs()

    def on_cells(self, elements: ndarray, quadrature: tuple[ndarray, ndarray],
                 discontinuities: Discontinuities | None = None,
                 cloud: NodeCloud | None = None) -> EFGBasis:
        """This basis (same mesh and options; its nodes or ``cloud``) on other
        cells with a per-cell rule (X (2, ng, nq), W (ng, nq)) and the given
        discontinuities: what a crack update builds for newly cut cells,
        without scikit-fem's set-up of a new basis."""
        out = copy.copy(self)
        if cloud is not None:
            out.cloud = cloud
        out.tind = _normalize_elements(self.mesh, elements)
        out.nelems = len(out.tind)
        out.X, out.W = quadrature
        out.disc = discontinuities
        out._place()
        return out

    def _drop_unseen_nodes(self) -> None:
        """Remove nodes whose functions vanish at every remaining quadrature
        point (cut off by cavities): they would give empty rows."""
        valid = self.mls.nbr >= 0
        seen = np.zeros(self.mesh.nvertices, dtype=bool)
        alive = (np.abs(self.mls.phi) * (self.dx[:, None, :] > 0)).max(axis=2) > 0
        seen[self.mls.nbr[valid & alive]] = True
        keep = seen[self.cloud.index]
        if not keep.all():
            c = self.cloud
            support = np.zeros((2, self.mesh.nvertices))
            support[:, c.index] = c.supp.T / c.dmax
            self.cloud = NodeCloud(self.mesh, c.index[keep], dmax=c.dmax, weight=c.weight,
                                   support=support)
            self.mls = self.shape_functions(self.xq, self.tind, self.X, where="cell")

    def shape_functions(self, xq: ndarray, cells: ndarray, X: ndarray, where: str,
                        known: ndarray | None = None) -> MLSData:
        """Shape functions at points xq (ng, nq, 2) of ``cells`` (ng,).

        X : the points' reference coordinates, (2, nq) or (2, ng, nq).
        where : what the groups are ("cell", "facet", "probe point"), for
        error messages. known : neighbour lists (ng, nmax) from an earlier
        evaluation at the same points (skips the search). Returns the
        linear MLS functions, cut by cracks and cavities and blended with
        the enriched basis near tips (the interface basis blends FE
        functions in as well)."""
        disc = self.disc
        if disc is None:
            return self.cloud.evaluate(xq, basis=self.mls_basis, cond_max=self.cond_max,
                                       where=where, known=known)
        coords = np.ascontiguousarray(self.mesh.p.T)
        mask_fn = disc.mask_fn(coords, self.cloud.reach, self.cloud)
        active = disc.active(xq)
        lin = self.cloud.evaluate(xq, basis=self.mls_basis, mask_fn=mask_fn,
                                  cond_max=self.cond_max, where=where, active=active,
                                  known=known)
        if disc.enrich is None or not disc.tips.size:
            return lin
        r1, r2 = disc.radius(float(self.cloud.supp.max()))
        # the crack's path as far as the nodes of enriched points reach
        r, gr, tipd = disc.nearest_tip(xq, reach=r2 + 2.0 * self.cloud.reach)
        near = np.nonzero((r < r2).any(axis=1))[0]
        if not near.size:
            return lin
        e = self.cloud.evaluate(xq[near], basis=disc.enrich, tips=tipd[near], mask_fn=mask_fn,
                                cond_max=self.cond_max, where=where, active=active[near],
                                allow_tip=True,
                                known=None if known is None else lin.nbr[near])
        R, dR = disc.ramp_of(r[near], r1, r2)
        at_tip = r[near] <= 1e-10 * r2  # √r has no gradient there: linear basis
        R = np.where(at_tip, 0.0, R)
        dR = np.where(at_tip, 0.0, dR)
        ne = e.nbr.shape[1]
        assert np.array_equal(e.nbr, lin.nbr[near, :ne])
        pl = lin.phi[near, :ne]
        dl = lin.dphi[:, near, :ne]
        gR = dR[None] * gr[:, near]  # (2, ng, nq)
        lin.phi[near, :ne] = R[:, None] * e.phi + (1 - R[:, None]) * pl
        lin.dphi[:, near, :ne] = (R[None, :, None] * e.dphi + (1 - R[None, :, None]) * dl
                                  + gR[:, :, None, :] * (e.phi - pl)[None])
        return lin

    def __repr__(self):
        return (f"<skfem_efg EFGBasis: {self.nelems} cells, {self.cloud.index.size} nodes, "
                f"{self.N} DOFs, Nbfun {self.Nbfun}, {self.X.shape[1]} points/cell, "
                f"dmax {self.dmax:g}, {self.weight}, {self.mls_basis}>")

    # ------------------------------------------------------------------
    # evaluation at arbitrary points
    # ------------------------------------------------------------------
    def _points(self, x: ndarray) -> tuple[ndarray, ndarray]:
        x = as_points(x, "probe points")
        cells = self.find_cells(x)
        inside = np.isin(cells, self.tind)
        if not inside.all():
            j = np.nonzero(~inside)[0]
            raise ValueError(
                f"{j.size} probe point(s) lie outside the EFG cells, e.g. "
                f"({x[0, j[0]]:.6g}, {x[1, j[0]]:.6g}) at column {j[0]}")
        return x, cells

    def find_cells(self, x: ndarray) -> ndarray:
        """Mesh cell containing each point (2, n); -1 outside the mesh."""
        return find_cells(self.mesh, x)

    def mls_at(self, x: ndarray, cells: ndarray | None = None) -> MLSData:
        """Shape functions at single points x (2, n) (in ``cells`` (n,), found
        when not given): an MLSData of n groups of one point."""
        pts = np.ascontiguousarray(x.T[:, None, :])
        if cells is None:
            cells = self.find_cells(x)
        X = self.mapping.invF(x[:, :, None], tind=cells)
        return self.shape_functions(pts, cells, X, where="probe point")

    def _probe_matrix(self, d: MLSData, vals: ndarray, n: int) -> csr_matrix:
        p, k = np.nonzero(d.nbr >= 0)
        return probe_matrix(p, d.nbr[p, k], vals[p, k, 0], n, self.N)

    def probes(self, x: ndarray) -> csr_matrix:
        """Sparse (2n, N) matrix P with (P @ u)[c·n + i] = u_c(x[:, i]),
        ordered like scikit-fem's ``CellBasis.probes`` for vector elements."""
        x, cells = self._points(x)
        d = self.mls_at(x, cells)
        return self._probe_matrix(d, d.phi, x.shape[1])

    def gradient_probes(self, x: ndarray) -> tuple[csr_matrix, csr_matrix]:
        """(Px, Py): sparse (2n, N) matrices giving ∂u_c/∂x and ∂u_c/∂y at x."""
        x, cells = self._points(x)
        d = self.mls_at(x, cells)
        n = x.shape[1]
        return self._probe_matrix(d, d.dphi[0], n), self._probe_matrix(d, d.dphi[1], n)

    def displacement(self, u: ndarray, x: ndarray) -> ndarray:
        """u^h at points x (2, n) → (2, n)."""
        return (self.probes(x) @ u).reshape(2, -1)

    def gradient(self, u: ndarray, x: ndarray) -> ndarray:
        """∇u^h at points x (2, n) → (2, 2, n), [i, j] = ∂u_i/∂x_j."""
        Px, Py = self.gradient_probes(x)
        n = np.asarray(x).reshape(2, -1).shape[1]
        return np.stack([(Px @ u).reshape(2, n), (Py @ u).reshape(2, n)], axis=1)

    def strain(self, u: ndarray, x: ndarray) -> ndarray:
        """Voigt strain [ε_xx, ε_yy, γ_xy] at points x (2, n) → (3, n)."""
        g = self.gradient(u, x)
        return np.array([g[0, 0], g[1, 1], g[0, 1] + g[1, 0]])

    def stress(self, u: ndarray, x: ndarray, material: Elastic) -> ndarray:
        """Voigt stress [σ_xx, σ_yy, σ_xy] at points x (2, n) → (3, n)."""
        return material.D @ self.strain(u, x)

    def nodal_values(self, u: ndarray) -> ndarray:
        """u^h evaluated at the EFG nodes (2, nnodes): the displacements to
        output, not the nodal parameters u_I."""
        return self.displacement(u, self.mesh.p[:, self.cloud.index])

    def boundary(self, facets: Any = None, intorder: int | None = None) -> EFGFacetBasis:
        """The :class:`EFGFacetBasis` on ``facets`` of this basis."""
        return EFGFacetBasis(self, facets=facets, intorder=intorder)


class EFGFacetBasis(CompactBasis):
    """EFG shape functions on boundary facets of an :class:`EFGBasis`'s cells,
    for tractions and boundary conditions.

    Parameters
    ----------
    efg : the cell basis whose nodes and supports are used.
    cells : the cells the facets must border (default: those of ``efg``;
        a model passes all its EFG cells, cut or not).
    facets : facet indices, a boundary name, a callable on facet midpoints,
        or None for every facet on the boundary of the EFG cells.
    intorder : Gauss order along a facet (default: that of the cell basis).

    Attributes beyond scikit-fem's: ``normals`` (DiscreteField (2, nf, nq),
    outward from the EFG cells), ``s`` (nf, nq) position along each facet in
    [0, 1] from vertex ``mesh.facets[0, f]`` to ``mesh.facets[1, f]``.
    """

    def __init__(self, efg: EFGBasis, facets: Any = None, intorder: int | None = None,
                 cells: ndarray | None = None) -> None:
        mesh = efg.mesh
        self.efg = efg
        self.cloud = efg.cloud
        order = intorder if intorder is not None else self._cell_order(efg)
        self.X, self.W = get_quadrature(RefLine, order)
        self.mesh = mesh
        self.elem = efg.elem
        self.mapping = efg.mapping
        self.dofs = efg.dofs
        incell = np.zeros(mesh.nelements, dtype=bool)
        incell[efg.tind if cells is None else cells] = True
        f2t = mesh.f2t
        left = np.where(f2t[0] >= 0, incell[np.maximum(f2t[0], 0)], False)
        right = np.where(f2t[1] >= 0, incell[np.maximum(f2t[1], 0)], False)
        on_boundary = left ^ right
        if facets is None:
            find = np.nonzero(on_boundary)[0]
        else:
            if isinstance(facets, str):
                if mesh.boundaries is None or facets not in mesh.boundaries:
                    raise ValueError(f"mesh has no boundary named {facets!r}")
                find = np.asarray(mesh.boundaries[facets])
            elif callable(facets):
                find = mesh.facets_satisfying(facets)
            else:
                find = np.asarray(facets)
            find = np.asarray(find, dtype=np.int64)
            if find.size == 0:
                raise ValueError(f"no facets selected by {facets!r}")
            if find.min() < 0 or find.max() >= mesh.nfacets:
                raise ValueError(f"facet indices out of range [0, {mesh.nfacets})")
            off = find[~(left[find] | right[find])]
            if off.size:
                raise ValueError(f"facets {off[:10].tolist()} do not touch the EFG cells")
        self.find = find.astype(np.int64)
        self.tind = np.where(left[self.find], f2t[0, self.find], f2t[1, self.find])
        self.nelems = self.find.size
        p0 = mesh.p[:, mesh.facets[0, self.find]]
        p1 = mesh.p[:, mesh.facets[1, self.find]]
        t = p1 - p0
        length = np.hypot(t[0], t[1])
        s = np.broadcast_to(self.X[0], (self.nelems, self.X.shape[1]))
        self.s = np.ascontiguousarray(s)
        self.xq = np.ascontiguousarray(p0.T[:, None, :] + s[..., None] * t.T[:, None, :])
        self.dx = length[:, None] * np.broadcast_to(self.W, s.shape)
        self.h = length
        n = facet_normals(mesh, self.find, self.tind)
        self.normals = DiscreteField(np.ascontiguousarray(
            np.broadcast_to(n[:, :, None], (2, self.nelems, s.shape[1]))))
        Xref = self.mapping.invF(self.xq.transpose(2, 0, 1), tind=self.tind)
        self.mls = efg.shape_functions(self.xq, self.tind, Xref, where="facet")
        self.setup_dofs()

    @staticmethod
    def _cell_order(efg: EFGBasis) -> int:
        if efg.X.ndim != 2:  # per-cell (cut-cell) quadrature
            return DEFAULT_INTORDER
        npts = int(round(np.sqrt(efg.X.shape[1])))
        return 2 * npts - 1

    def default_parameters(self) -> dict:
        """scikit-fem's form parameters ``x``, ``h`` and the normals ``n``."""
        return {"x": self.global_coordinates(), "h": self.mesh_parameters(),
                "n": self.normals}

    def __repr__(self):
        return (f"<skfem_efg EFGFacetBasis: {self.nelems} facets, {self.N} DOFs, "
                f"Nbfun {self.Nbfun}, {self.X.shape[1]} points/facet>")
