"""scikit-fem's ``CellBasis`` methods on the EFG cell bases.

:class:`~skfem_efg.EFGBasis` is a ``skfem.CellBasis`` to scikit-fem (so
``skfem.visuals`` draws and plots it), but none of ``CellBasis``'s own
code runs on it: every method there evaluates FE functions, so each is
replaced here by its meshfree counterpart or refused with what to use
instead (tests/test_skfem_toolbox.py checks that none is inherited).
docs/skfem.md has the table.

EFG DOFs are node parameters, not nodal values (φ_I(x_J) ≠ δ_IJ), so
``get_dofs`` refuses them: ``condense`` or ``enforce`` on them would solve
another problem without a warning.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import spsolve
from skfem import ElementQuad1, MeshQuad
from skfem.assembly import CellBasis
from skfem.assembly.dofs import Dofs
from skfem.element import DiscreteField, Element

from .compact import CompactBasis


class CellMethods:
    """scikit-fem's ``CellBasis`` methods for a compact cell basis (mixed
    into :class:`~skfem_efg.EFGBasis` and :class:`ScalarEFGBasis`)."""

    ncomp: int

    def default_parameters(self) -> dict:
        """scikit-fem's form parameters ``x`` and ``h``."""
        return {"x": self.global_coordinates(), "h": self.mesh_parameters()}

    # -- DOFs (get_dofs: CompactBasis refuses) -----------------------------
    def split_indices(self) -> list[ndarray]:
        """DOFs of each component: [0, 2, 4, …] and [1, 3, 5, …] (vector),
        all DOFs (scalar)."""
        return [np.arange(c, self.N, self.ncomp, dtype=np.int32) for c in range(self.ncomp)]

    def split_bases(self) -> list:
        """One :class:`ScalarEFGBasis` per component (the same scalar
        functions serve both), or ``[self]`` for a scalar basis."""
        if self.ncomp == 1:
            return [self]
        s = ScalarEFGBasis(self)
        return [s] * self.ncomp

    def zero_w(self, dtype: type | None = None) -> ndarray:
        """A zero array (ng, nq) for ``w`` (the weights' shape)."""
        return np.zeros(self.dx.shape, dtype=dtype)

    @property
    def _base_tensor_order(self) -> tuple[int, ...]:
        return (2,) if self.ncomp == 2 else ()

    # -- evaluation ---------------------------------------------------------
    def _values(self, y: ndarray, x: ndarray, cells: ndarray) -> ndarray:
        """The field with parameters y at points x (2, n) of ``cells``:
        (ncomp, n); a vector basis reads y of one value per mesh vertex as
        scalar parameters (what ``skfem.visuals.draw`` passes)."""
        d = self.mls_at(x, cells)
        nbr = np.maximum(d.nbr, 0)
        phi = np.where(d.nbr >= 0, d.phi[:, :, 0], 0.0)
        y = np.asarray(y)
        nc = self.ncomp
        if y.shape == (self.mesh.nvertices,):
            nc = 1
        elif y.shape != (self.N,):
            raise ValueError(f"DOF vector has shape {y.shape}, expected ({self.N},)")
        return np.stack([(phi * y[nc * nbr + c]).sum(axis=1) for c in range(nc)])

    def refinterp(self, y: ndarray, nrefs: int = 1, Nrefs: int | None = None
                  ) -> tuple[MeshQuad, ndarray]:
        """The field at the vertices of each cell refined ``nrefs`` times
        (for plotting): (mesh of the refined cells, unconnected, one value
        per vertex). A vector field gives its magnitude |u| (scikit-fem's
        vector bases give both components, which its plots cannot draw);
        ``split`` gives the components."""
        nrefs = nrefs if Nrefs is None else Nrefs
        ref = MeshQuad.init_refdom().refined(nrefs)
        nx = ref.p.shape[1]
        x = self.mapping.F(ref.p, tind=self.tind)  # (2, nt, nx)
        vals = self._values(y, x.reshape(2, -1), np.repeat(self.tind, nx))
        w = vals[0] if vals.shape[0] == 1 else np.hypot(vals[0], vals[1])
        t = ref.t[:, None, :] + nx * np.arange(self.nelems)[None, :, None]
        return MeshQuad(x.reshape(2, -1), t.reshape(4, -1)), w

    def interpolator(self, y: ndarray) -> Callable[[ndarray], ndarray]:
        """A function x (2, ...) → the field with parameters y at x: (2, ...)
        for a vector basis, (...) for a scalar one."""

        def interpfun(x: ndarray) -> ndarray:
            x = np.asarray(x, dtype=float)
            flat = x.reshape(2, -1)
            out = (self.probes(flat) @ y).reshape((self.ncomp, flat.shape[1]))
            out = out.reshape((self.ncomp,) + x.shape[1:])
            return out if self.ncomp > 1 else out[0]

        return interpfun

    def point_source(self, x: ndarray) -> ndarray:
        """Load vector (N,) of a unit point source at x (2,) in the first
        component, as scikit-fem's (its row 0 of ``probes``)."""
        return np.asarray(self.probes(np.asarray(x, dtype=float)[:, None]).toarray()[0])

    # -- projection ---------------------------------------------------------
    def _used_dofs(self, cells: ndarray | None = None) -> ndarray:
        nbr = self.nbr if cells is None else self.nbr[np.isin(self.tind, cells)]
        nodes = np.unique(nbr[nbr >= 0])
        return np.sort((self.ncomp * nodes[:, None] + np.arange(self.ncomp)).ravel())

    def project(self, interp: Any, elements: Any = None, dtype: type | None = None) -> ndarray:
        """L² projection onto the basis: the parameters u (N,) with
        ∫ u^h·v = ∫ f·v for every v, f given as a callable on the global
        points, an array (…, ng, nq), a ``DiscreteField`` or a number. With
        ``elements``, only the DOFs of nodes seen by those cells are solved
        for (the others are zero), as scikit-fem's."""
        from skfem import BilinearForm, LinearForm
        from skfem.helpers import dot

        from ..forms import asm

        f = interp(self.global_coordinates()) if callable(interp) else interp
        if isinstance(f, (int, float)):
            f = f + self.zero_w()
        f = np.asarray(f)
        want = self.dx.shape if self.ncomp == 1 else (self.ncomp,) + self.dx.shape
        if f.shape != want:
            raise ValueError(f"the projected field has shape {f.shape}, expected {want}")
        kw = {} if dtype is None else {"dtype": dtype}
        M = asm(BilinearForm(lambda u, v, _: dot(u, v) if self.ncomp > 1 else u * v, **kw),
                self)
        b = asm(LinearForm(lambda v, w: dot(w.f, v) if self.ncomp > 1 else w.f * v, **kw),
                self, f=DiscreteField(f))
        cells = None if elements is None else self.mesh.normalize_elements(elements)
        I = self._used_dofs(cells)
        out = np.zeros(self.N, dtype=np.result_type(M.dtype, b.dtype))
        out[I] = spsolve(csr_matrix(M)[I][:, I].tocsc(), b[I])
        return out

    # -- related bases ------------------------------------------------------
    def with_element(self, elem: Element) -> CellBasis:
        """A scikit-fem ``CellBasis`` of ``elem`` on this basis's cells,
        points and weights (points in cavities weigh zero here, so there
        too): a pressure or a coefficient field to assemble with this basis,
        e.g. ``efg.with_element(ElementQuad1())``."""
        out = CellBasis(self.mesh, elem, quadrature=(self.X, self.W), elements=self.tind)
        out.dx = self.dx.copy()
        return out

    def with_elements(self, elements: Any = None):
        """This basis (same nodes, supports and discontinuities) on other
        cells of the mesh (all when None)."""
        cells = (np.arange(self.mesh.nelements) if elements is None
                 else np.asarray(self.mesh.normalize_elements(elements)))
        X, W = self.X, self.W
        if X.ndim == 3:  # a rule per cell (cut cells): only cells it has
            pos = np.searchsorted(self.tind, cells)
            bad = cells[(pos >= self.tind.size) | (self.tind[np.minimum(pos, self.tind.size - 1)]
                                                   != cells)]
            if bad.size:
                raise ValueError(f"cells {bad[:10].tolist()} have no rule in this basis (its "
                                 f"points are per cell): build a new basis there")
            X, W = X[:, pos], W[pos]
        return self.on_cells(cells, (X, W), discontinuities=self.disc)


class ScalarEFGBasis(CellMethods, CompactBasis, CellBasis):
    """The scalar functions φ_I of an EFG (or interface) basis: one DOF per
    mesh vertex, for scalar forms (heat, a potential) and for a component
    of a vector solution (``efg.split(u)``). Shares the arrays of its
    parent; assembled with :func:`skfem_efg.asm`."""

    ncomp = 1

    def __init__(self, parent) -> None:
        self.__dict__.update(copy.copy(parent.__dict__))
        self.parent = parent
        self.elem = ElementQuad1()
        self.dofs = Dofs(self.mesh, self.elem)
        self.setup_dofs()

    def probes(self, x: ndarray) -> csr_matrix:
        """Sparse (n, N) matrix P with (P @ y)[i] = the field at x[:, i]."""
        P = self.parent.probes(x)
        n = P.shape[0] // 2
        P = P[:n].tocoo()
        return csr_matrix((P.data, (P.row, P.col // 2)), shape=(n, self.N))

    def mls_at(self, x: ndarray, cells: ndarray | None = None):
        return self.parent.mls_at(x, cells)

    def on_cells(self, *args, **kwargs):
        return ScalarEFGBasis(self.parent.on_cells(*args, **kwargs))

    def boundary(self, *args, **kwargs):
        raise ValueError("a scalar EFG facet basis is not offered: take the vector one "
                         "(parent.boundary(...)) and one component of its functions")

    def __repr__(self):
        return f"<skfem_efg scalar view of {self.parent!r}>"
