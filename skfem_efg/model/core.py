"""The :class:`Model` façade: construction, parts, stiffness, mass, DOFs
and solve; loads, evaluation, materials by cell and the crack update live
in their own modules of :mod:`skfem_efg.model` and are called from here.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np
import skfem
from numpy import ndarray
from scipy.sparse import csr_matrix
from skfem.helpers import dot
from skfem.models.elasticity import linear_elasticity

from ..materials import Elastic
from ..partition import (
    EFG,
    FE,
    Partition,
    as_points,
    check_duplicate_vertices,
    check_mesh,
    facets_of,
    gauss_quadrature,
    partition,
)
from ..selective import selective_elasticity, split_D
from ..solvers.static import solve as static_solve
from ..threads import threads_for
from . import evaluation, loads
from .cracks import affected_cells, check_discontinuities
from .loads import Field
from .materials import CellMaterials
from .options import CrackOptions, EFGOptions, FEOptions, gather_options
from .parts import Part, basis_part, fe_one_point_part, fe_part
from .resources import ResourceError, estimate, too_big


def _efg_side() -> ModuleType:
    """:mod:`skfem_efg.model.efg_side` (EFG bases, numba kernels, crack update).

    The package's one lazy import, the numba boundary: a pure-FE model never
    calls this, so it never loads numba or :mod:`skfem_efg.mls`.
    """
    from . import efg_side  # lazy: loads numba

    return efg_side


@dataclass
class ModelCache:
    """Data a model derives on first use (a crack update resets or keeps it).

    pattern : the CSR :class:`~skfem_efg.assembly.Pattern` of all parts.
    v2c : (nvertices,) a cell of each vertex (:meth:`Model.vertex_cells`).
    fe_part : the FE cells as a :class:`Part`.
    fe_sub : material index -> FE basis on that material's FE cells.
    efg_live : (efg.nelems,) bool, slots of ``model.efg`` in use (False
        where the cut part holds the cell; None: all).
    """

    pattern: Any = None
    v2c: ndarray | None = None
    fe_part: Part | None = None
    fe_sub: dict = field(default_factory=dict)
    efg_live: ndarray | None = None


def _sum(parts: list, N: int) -> csr_matrix:
    """Sum of sparse (N, N) matrices without adding to an empty one."""
    if not parts:
        return csr_matrix((N, N))
    out = parts[0].tocsr()
    for p in parts[1:]:
        out = out + p
    return out


def _fe_basis(mesh, part: Partition, quadrature) -> skfem.Basis | None:
    """Vector Q4 basis on the FE cells, or None."""
    cells = part.cells(FE)
    if not cells.size:
        return None
    return skfem.Basis(mesh, skfem.ElementVector(skfem.ElementQuad1()),
                       elements=None if cells.size == mesh.nelements else cells,
                       quadrature=quadrature)


def _node_indices(nodes: ndarray, n: int) -> ndarray:
    """Sorted vertex indices from indices or a boolean mask of shape (n,)."""
    if nodes.dtype == bool:
        if nodes.shape != (n,):
            raise ValueError(f"a boolean node mask must have shape ({n},), got {nodes.shape}")
        return np.nonzero(nodes)[0]
    if nodes.size and nodes.dtype.kind not in "iu":
        raise ValueError(f"nodes must be vertex indices or a boolean mask, got {nodes.dtype} "
                         f"values")
    idx, count = np.unique(nodes.astype(np.int64), return_counts=True)
    if np.any(count > 1):
        raise ValueError(f"nodes {idx[count > 1][:10].tolist()} are listed more than once: an "
                         f"integer array is read as vertex indices (a 0/1 selection must be a "
                         f"boolean mask)")
    return idx


def _check_memory(mesh, part: Partition, options) -> None:
    """ResourceError before any basis is built when the estimate of
    :mod:`.resources` exceeds the available memory."""
    n_fe = part.cells(FE).size
    try:
        if not options.efg.dmax > 0:
            return  # a bad dmax: the EFG side names it
        est = estimate(mesh.nvertices, n_fe, mesh.nelements - n_fe, options.efg.gauss,
                       options.efg.dmax, options.efg.weight, solve=False)
    except (TypeError, ValueError):  # a bad option (e.g. dmax = "3.5"): named when it is used
        return
    why = too_big(est) if np.isfinite(est.bytes) else None
    if why:
        raise ResourceError(f"Model: {why}; pass check_memory=False to build it anyway")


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
    cracks, cavities : :class:`~skfem_efg.geometry.Crack` and cavity shapes
        (in EFG cells).
    fe_options, efg_options, crack_options : :class:`FEOptions`,
        :class:`EFGOptions`, :class:`CrackOptions` (defaults where None).
    check_memory : refuse (:class:`~skfem_efg.model.resources.ResourceError`)
        before building when the memory estimate of
        :func:`~skfem_efg.model.resources.estimate` exceeds the available memory.
    **keywords : any option field under its flat name, overriding the
        groups: ``fe_gauss``, ``fe_integration``; ``dmax``, ``weight``,
        ``support``, ``efg_gauss``, ``cond_max``, ``lumping``, ``ramp``;
        ``enrich``, ``enrich_radius``, ``enrich_ramp``, ``criterion``,
        ``diffraction_power``, ``cavity_criterion`` (see
        :mod:`skfem_efg.model.options`).
        ``lumping`` (the lumped mass of EFG and interface cells): "auto"
        (the default) is "hrz" when the cracks are enriched and "rowsum"
        when not; "rowsum" and "hrz" choose one. Row sums of enriched
        functions can be negative or tiny near the enrichment ramp (a
        failed or tiny-step explicit run); HRZ keeps every mass positive.

    Examples
    --------
    >>> import skfem
    >>> from skfem_efg import Elastic, Model
    >>> Model(skfem.MeshQuad.init_tensor([0.0, 1.0, 2.0], [0.0, 1.0]), Elastic(E=1.0, nu=0.3))
    <skfem_efg Model: 2 FE, 0 EFG, 0 interface cells, 12 DOFs, 1 material(s)>
    """

    def __init__(self, mesh, material: Elastic | list, efg: Any = None,
                 interface: Any = "auto", fe_edges: Any = None, cracks=(), cavities=(), *,
                 fe_options: FEOptions | None = None, efg_options: EFGOptions | None = None,
                 crack_options: CrackOptions | None = None, check_memory: bool = True,
                 **keywords: Any):
        check_mesh(mesh)
        self.options = options = gather_options(keywords, fe_options, efg_options,
                                                crack_options)
        self.mesh = mesh
        self.partition = partition(mesh, efg, interface, fe_edges)
        check_duplicate_vertices(mesh, self.partition.efg_node)
        if check_memory:
            _check_memory(mesh, self.partition, options)
        self.cell_materials = CellMaterials.of(mesh, material)
        self.cell_materials.check_jumps(mesh, self.partition.kind)
        if options.fe.gauss == 1:
            warnings.warn("1×1 Gauss points in FE cells give zero-energy hourglass modes; "
                          "the model has no hourglass control", stacklevel=2)
        self.fe_quadrature = gauss_quadrature(options.fe.gauss)
        self.efg_quadrature = gauss_quadrature(options.efg.gauss)
        self.N = 2 * mesh.nvertices
        self.cache = ModelCache()
        self.fe = _fe_basis(mesh, self.partition, self.fe_quadrature)
        self.discontinuities = None
        if cracks or cavities:
            self.discontinuities = _efg_side().discontinuities(cracks, cavities, options.crack)
            check_discontinuities(mesh, self.partition.kind, self.discontinuities)
        elif options.crack.enrich is not None:
            raise ValueError("enrichment needs cracks (their tips)")
        self.cloud = self.efg = self.efg_cut = self.interface = None
        if not self.partition.is_pure_fe:
            parts = _efg_side().build_efg_parts(mesh, self.partition, self.discontinuities,
                                                options.efg, self.efg_quadrature)
            self.cloud, self.efg, self.efg_cut, self.interface = parts[:4]
            self.cache.efg_live = parts.efg_live

    # ------------------------------------------------------------------
    @property
    def materials(self) -> list:
        """The distinct materials (:class:`Elastic`)."""
        return self.cell_materials.materials

    @property
    def cell_material(self) -> ndarray:
        """(ncells,) index of each cell's material in :attr:`materials`."""
        return self.cell_materials.cell

    @property
    def bases(self) -> list:
        """The bases of the non-empty parts, FE first."""
        return [b for b in (self.fe, self.efg, self.efg_cut, self.interface) if b is not None]

    def __repr__(self) -> str:
        return (f"<skfem_efg Model: {self.partition.summary()}, {self.N} DOFs, "
                f"{len(self.materials)} material(s)>")

    # ------------------------------------------------------------------
    # cracks
    # ------------------------------------------------------------------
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
        return affected_cells(self.mesh, self.partition.kind, self.cloud, old, new)

    def update_cracks(self, cracks, K=None, m: ndarray | None = None, inplace: bool = False):
        """Replace the cracks, rebuilding only the EFG cells whose shape
        functions change (:meth:`affected_cells`), and patch K and the
        lumped mass m if given: K − Σ_old K_c + Σ_new K_c over those cells.

        Returns (K, m, cells rebuilt). With ``inplace`` K's data (when it has
        the model's pattern) and m are changed in place (no copies of K). The
        new cracks must lie in EFG cells; the cavities and the options stay.
        See :class:`~skfem_efg.model.crack_update.CrackUpdate`."""
        if self.discontinuities is None:
            raise ValueError("update_cracks needs a model built with cracks")
        return _efg_side().CrackUpdate.of(self, cracks).run(K, m, inplace)

    # ------------------------------------------------------------------
    # assembly
    # ------------------------------------------------------------------
    def _fe_subbases(self) -> list:
        """(material, FE basis on that material's FE cells) pairs."""
        if self.fe is None:
            return []
        cells = self.partition.cells(FE)
        mats = np.unique(self.cell_material[cells])
        if mats.size == 1:
            return [(self.materials[mats[0]], self.fe)]
        out = []
        sub = self.cache.fe_sub
        for k in mats:
            if k not in sub:
                sel = cells[self.cell_material[cells] == k]
                sub[k] = skfem.Basis(self.mesh, self.fe.elem, elements=sel,
                                     quadrature=self.fe_quadrature)
            out.append((self.materials[k], sub[k]))
        return out

    def parts(self) -> list[Part]:
        """The FE, EFG and interface parts (:class:`Part`); the FE part from
        scalar Q1 functions at the FE quadrature points."""
        out = []
        if self.fe is not None:
            if self.cache.fe_part is None:
                self.cache.fe_part = fe_part(self.fe, self.partition.cells(FE))
            out.append(self.cache.fe_part)
        for b in (self.efg, self.efg_cut, self.interface):
            if b is not None:
                out.append(basis_part(b))
        return out

    @property
    def pattern(self):
        """The CSR pattern shared by all parts (built once, on first use)."""
        if self.cache.pattern is None:
            self.cache.pattern = _efg_side().Pattern([p.nbr for p in self.parts()],
                                                     self.mesh.nvertices)
        return self.cache.pattern

    def stiffness(self) -> csr_matrix:
        """Global stiffness (N, N): scikit-fem's ``linear_elasticity`` on the
        FE cells, the numba kernel on EFG and interface cells."""
        selective = self.options.fe.integration == "selective"
        if self.cloud is None:  # pure FE: scikit-fem's own assembly
            if selective:
                parts = [mat.thickness * selective_elasticity(basis, mat.lam, mat.mu)
                         for mat, basis in self._fe_subbases()]
            else:
                parts = [mat.thickness * skfem.asm(linear_elasticity(mat.lam, mat.mu), basis)
                         for mat, basis in self._fe_subbases()]
            return _sum(parts, self.N)
        with threads_for(self.mesh.nelements):
            pattern = self.pattern
            data = np.zeros(pattern.dcols.size)
            for k, p in enumerate(self.parts()):
                D = self.cell_materials.D(p.cells)
                if selective and k == 0 and self.fe is not None:  # FE cells: split D
                    vol, D = split_D(D)
                    one = fe_one_point_part(self.fe, p.cells)
                    pattern.add_stiffness(data, one.dphi, one.dx, p.nbr, p.nnb,
                                          np.ascontiguousarray(vol))
                pattern.add_stiffness(data, p.dphi, p.dx, p.nbr, p.nnb, np.ascontiguousarray(D))
        return pattern.matrix(data)

    def _lumped_mass(self) -> ndarray:
        m = np.zeros(self.N)
        for mat, basis in self._fe_subbases():
            rho = mat.rho * mat.thickness
            m += skfem.asm(skfem.LinearForm(lambda v, w, r=rho: r * (v[0] + v[1])), basis)
        for basis in (self.efg, self.efg_cut, self.interface):
            if basis is not None:
                m += _efg_side().lumped_mass(basis, self.cell_materials.factor(basis.tind, "rho"),
                                             check=False, scheme=self.options.lumping)
        used = np.zeros(self.N, dtype=bool)
        for basis in self.bases:
            used[basis.element_dofs.ravel()] = True
        bad = np.nonzero(used & ~(m > 0))[0]
        if bad.size:
            raise ValueError(f"lumped mass is not positive at DOFs {bad[:10].tolist()}")
        return m

    def mass(self, lumped: bool = True) -> ndarray | csr_matrix:
        """Mass: lumped (N,) vector (row sums, or "hrz" in EFG and interface
        cells: ``options.lumping``), or the consistent (N, N) matrix."""
        if not isinstance(lumped, (bool, np.bool_)):
            raise ValueError(f"lumped must be True or False, got {lumped!r}")
        if lumped:
            return self._lumped_mass()
        if self.cloud is None:
            parts = []
            for mat, basis in self._fe_subbases():
                rho = mat.rho * mat.thickness
                parts.append(skfem.asm(skfem.BilinearForm(
                    lambda u, v, w, r=rho: r * dot(u, v)), basis))
            return _sum(parts, self.N)
        pattern = self.pattern
        data = np.zeros(pattern.dcols.size)
        for p in self.parts():
            pattern.add_mass(data, p.phi, p.dx, p.nbr, p.nnb,
                             self.cell_materials.factor(p.cells, "rho"))
        return pattern.matrix(data)

    # ------------------------------------------------------------------
    # loads
    # ------------------------------------------------------------------
    def body_force(self, b: Field) -> ndarray:
        """Load vector of a body force b (force per volume), constant (2,) or
        callable x (2, ...) -> (2, ...)."""
        return loads.body_force(self, b)

    def traction(self, facets: Any, t: Field, intorder: int = 7) -> ndarray:
        """Load vector of a line traction t (force per area) on mesh facets of
        any part (boundary or interior lines): constant (2,) or callable."""
        return loads.traction(self, facets, t, intorder)

    def pressure(self, facets: Any, p: float | Callable, intorder: int = 7) -> ndarray:
        """Load vector of a pressure p on boundary facets (t = −p n)."""
        return loads.pressure(self, facets, p, intorder)

    def point_load(self, x: ndarray, F: ndarray) -> ndarray:
        """Load vector of forces F (2, n) at points x (2, n) of any part (at an
        FE node it is the nodal force)."""
        return loads.point_load(self, x, F)

    # ------------------------------------------------------------------
    # boundary conditions and solve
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
            sel = np.asarray(nodes(self.mesh.p))
            if sel.dtype != bool or sel.shape != (self.mesh.nvertices,):
                raise ValueError(f"nodes: the callable must return a boolean array of shape "
                                 f"({self.mesh.nvertices},) for vertices of shape (2, "
                                 f"{self.mesh.nvertices}), got {sel.dtype} {sel.shape}")
            verts = np.nonzero(sel)[0]
        else:
            verts = _node_indices(np.asarray(nodes), self.mesh.nvertices)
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
        return _efg_side().EFGFacetBasis(efg, facets=facets_of(self.mesh, facets),
                                         cells=self.partition.cells(EFG))

    def solve(self, K, f: ndarray, D: ndarray | None = None, x: ndarray | None = None,
              bcs=(), **kw) -> ndarray:
        """Static solve (see :func:`skfem_efg.solve`; ``method="cg"`` for
        the iterative solver)."""
        return static_solve(K, f, bcs=bcs, D=D, x=x, **kw)

    # ------------------------------------------------------------------
    # evaluation at points
    # ------------------------------------------------------------------
    def find_cells(self, x: ndarray) -> ndarray:
        """Cell of each point (2, n); ValueError naming points outside."""
        return evaluation.cells_of(self.mesh, x)

    def probes_at(self, x: ndarray, cells: ndarray) -> csr_matrix:
        """:meth:`probes` with known cells (e.g. points on facets)."""
        return evaluation.probes_at(self, x, cells)

    def probes(self, x: ndarray) -> csr_matrix:
        """Sparse (2n, N) P with (P @ u)[c·n + i] = u_c(x_i), any part;
        ordered like scikit-fem's ``CellBasis.probes``."""
        x = as_points(x)
        return evaluation.probes_at(self, x, self.find_cells(x))

    def gradient_probes(self, x: ndarray,
                        cells: ndarray | None = None) -> tuple[csr_matrix, csr_matrix]:
        """(Px, Py): (2n, N) matrices of ∂u_c/∂x and ∂u_c/∂y at x."""
        return evaluation.gradient_probes(self, x, cells)

    def refinterp(self, u: ndarray, nrefs: int = 1):
        """(refined mesh, |u^h| at its vertices) over all parts, for plots
        (see :func:`~skfem_efg.model.evaluation.refinterp`)."""
        return evaluation.refinterp(self, u, nrefs)

    def plot(self, u: ndarray, nrefs: int = 1, **kwargs):
        """|u^h| of the whole model with ``skfem.visuals.matplotlib.plot``
        (its keywords: ``ax``, ``shading``, ``colorbar``…); returns the axes."""
        from skfem.visuals.matplotlib import plot  # optional: matplotlib

        return plot(*self.refinterp(u, nrefs), **kwargs)

    def displacement(self, u: ndarray, x: ndarray) -> ndarray:
        """u^h at points (2, n) → (2, n)."""
        u = evaluation.check_u(u, self.N)
        return (self.probes(x) @ u).reshape(2, -1)

    def strain(self, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
        """Voigt strain [ε_xx, ε_yy, γ_xy] at points (2, n) → (3, n)."""
        return evaluation.strain(self, u, x, cells)

    def stress(self, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
        """Voigt stress at points (2, n) → (3, n), with each point's material."""
        return evaluation.stress(self, u, x, cells)

    def nodal_values(self, u: ndarray) -> ndarray:
        """u^h at every mesh vertex (2, nvertices): the DOFs at FE nodes, the
        evaluated approximation elsewhere (EFG DOFs are parameters)."""
        return evaluation.nodal_values(self, u)

    def vertex_cells(self) -> ndarray:
        """(nvertices,) one cell for each vertex (a non-FE one where there is one)."""
        if self.cache.v2c is None:
            self.cache.v2c = evaluation.vertex_cells(self.mesh, self.partition.kind)
        return self.cache.v2c

