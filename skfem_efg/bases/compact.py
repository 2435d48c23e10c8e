"""The compact arrays of an EFG basis and scikit-fem's view of them.

Truth is kept in compact scalar arrays per group (cell or facet):
``nbr`` (ng, nmax) node indices, ``phi`` (ng, nmax, nq) and ``dphi``
(2, ng, nmax, nq) (an :class:`~skfem_efg.bases.nodes.MLSData`).
scikit-fem's ``basis`` sequence (one vector ``DiscreteField`` per local
DOF, local DOF 2k + c = component c of node ``nbr[:, k]``) is built lazily
on access; padded local DOFs point at a real DOF of the cell and are
exactly zero, so they add no sparsity.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy import ndarray
from skfem.assembly.basis import AbstractBasis
from skfem.element import DiscreteField

from .nodes import MLSData, NodeCloud

DIRICHLET_HINT = (
    "EFG DOFs are node parameters, not nodal values (EFG shape functions do not "
    "interpolate), so condense/enforce on them would impose the wrong condition: use "
    "skfem_efg.Dirichlet(basis.boundary(facets), value) (Lagrange, Nitsche or penalty), or "
    "a row of interface cells (Model(..., fe_edges=...)) whose FE nodes take nodal DOFs")


def refuse_dofs(basis, facets: Any = None, elements: Any = None, nodes: Any = None) -> None:
    """Raise the ValueError of ``get_dofs`` on EFG DOFs, naming the call."""
    given = ", ".join(f"{k}={v!r}" for k, v in (("facets", facets), ("elements", elements),
                                                 ("nodes", nodes)) if v is not None)
    raise ValueError(f"{type(basis).__name__}.get_dofs({given[:80]}): {DIRICHLET_HINT}")


class _LazyBasis(Sequence):
    """scikit-fem's ``basis``: item j is ``(DiscreteField,)`` of local DOF j,
    value (2, ng, nq), grad (2, 2, ng, nq); built on access."""

    def __init__(self, data: MLSData, ncomp: int = 2):
        self._data = data
        self._nc = ncomp
        self._n = ncomp * data.nbr.shape[1]
        # the last few items (a dict, not lru_cache on a bound method: that
        # would be a reference cycle keeping ``data`` until the cyclic GC ran)
        self._cache: OrderedDict = OrderedDict()

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, j):
        if isinstance(j, slice):
            return [self[i] for i in range(*j.indices(self._n))]
        if j < 0:
            j += self._n
        if not 0 <= j < self._n:
            raise IndexError(j)
        hit = self._cache.get(j)
        if hit is None:
            hit = self._cache[j] = self._build(j)
            if len(self._cache) > 4:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(j)
        return hit

    def _build(self, j: int):
        k, c = divmod(j, self._nc)
        phi, dphi = self._data.phi, self._data.dphi
        ng, _, nq = phi.shape
        if self._nc == 1:
            return (DiscreteField(phi[:, k, :].copy(), dphi[:, :, k, :].copy()),)
        value = np.zeros((2, ng, nq))
        grad = np.zeros((2, 2, ng, nq))
        value[c] = phi[:, k, :]
        grad[c, 0] = dphi[0, :, k, :]
        grad[c, 1] = dphi[1, :, k, :]
        return (DiscreteField(value, grad),)


class CompactBasis(AbstractBasis):
    """What the EFG cell and facet bases share: the compact arrays ``mls``,
    the node cloud, the points ``xq`` (ng, nq, 2), the weights ``dx`` (ng, nq)
    and the group sizes ``h`` (ng,) (√area of a cell, length of a facet),
    with scikit-fem's DOF layout and ``basis`` sequence built from them."""

    mls: MLSData
    cloud: NodeCloud
    ncomp: int = 2  # DOFs per node: components of the field
    xq: ndarray
    dx: ndarray
    h: ndarray

    def setup_dofs(self) -> None:
        """Rebuild ``Nbfun`` and the lazy ``basis`` after ``mls`` changed
        (element DOFs are rebuilt when next asked for)."""
        self.__dict__.pop("_element_dofs", None)  # built when first asked for
        self.Nbfun = self.ncomp * self.mls.nbr.shape[1]
        self.basis = _LazyBasis(self.mls, self.ncomp)

    @property
    def element_dofs(self) -> ndarray:
        """(Nbfun, ng) DOFs of each group's nodes (padding: the first node's,
        with zero functions), scikit-fem's layout."""
        ed = self.__dict__.get("_element_dofs")
        if ed is None:
            nbr = self.mls.nbr
            first = np.where(nbr[:, :1] >= 0, nbr[:, :1], 0)
            filled = np.where(nbr >= 0, nbr, first)
            nc = self.ncomp
            ed = np.empty((nc * nbr.shape[1], nbr.shape[0]), dtype=np.int64)
            for c in range(nc):
                ed[c::nc] = nc * filled.T + c
            self._element_dofs = ed
        return ed

    def refresh(self) -> None:
        """Forget ``basis`` items built from shape functions that were since
        overwritten in place (same neighbours, so the DOFs stay)."""
        self.basis = _LazyBasis(self.mls, self.ncomp)

    def get_dofs(self, facets: Any = None, elements: Any = None, nodes: Any = None,
                 skip: Any = None):
        """Refused: EFG DOFs are node parameters (see
        :data:`DIRICHLET_HINT`)."""
        refuse_dofs(self, facets, elements, nodes)

    def _cell_only(self, name: str):
        raise ValueError(f"{type(self).__name__}.{name} is offered on the cell basis (an "
                         f"EFGBasis): a facet basis only integrates boundary forms")

    def project(self, interp: Any, **kwargs):
        """Refused on facets (see :meth:`EFGBasis.project`)."""
        self._cell_only("project")

    def split_bases(self) -> list:
        """Refused on facets (see :meth:`EFGBasis.split_bases`)."""
        self._cell_only("split_bases")

    def with_element(self, elem: Any):
        """Refused on facets (see :meth:`EFGBasis.with_element`)."""
        self._cell_only("with_element")

    def __mul__(self, other):
        raise TypeError("scikit-fem's CompositeBasis does not take EFG bases: assemble the "
                        "blocks (skfem_efg.asm(form, efg, other)) and combine them with "
                        "scipy.sparse.bmat")

    __matmul__ = __mul__
    __rmul__ = __mul__
    __rmatmul__ = __mul__

    # compact arrays ------------------------------------------------------
    @property
    def nbr(self) -> ndarray:
        """(ng, nmax) mesh-vertex indices of each group's nodes, -1 padded."""
        return self.mls.nbr

    @property
    def nnb(self) -> ndarray:
        """(ng,) number of nodes of each group."""
        return self.mls.nnb

    @property
    def phi(self) -> ndarray:
        """(ng, nmax, nq) shape-function values."""
        return self.mls.phi

    @property
    def dphi(self) -> ndarray:
        """(2, ng, nmax, nq) shape-function gradients."""
        return self.mls.dphi

    @property
    def nodes(self) -> ndarray:
        """Mesh-vertex indices of the nodes carrying EFG functions."""
        return self.cloud.index

    def global_coordinates(self) -> DiscreteField:
        """The points as scikit-fem's ``x``, (2, ng, nq)."""
        return DiscreteField(np.ascontiguousarray(self.xq.transpose(2, 0, 1)))

    def mesh_parameters(self) -> DiscreteField:
        """The group sizes as scikit-fem's ``h``, (ng, nq)."""
        return DiscreteField(np.broadcast_to(self.h[:, None], self.dx.shape).copy())

    def interpolate(self, w: ndarray) -> DiscreteField:
        """Values (2, ng, nq) and gradients (2, 2, ng, nq) of the vector field
        with DOF vector w at the quadrature points ((ng, nq), (2, ng, nq) for
        a scalar basis)."""
        w = np.asarray(w)
        if w.shape[0] != self.N:
            raise ValueError(f"DOF vector has length {w.shape[0]}, expected {self.N}")
        nbr = self.mls.nbr
        valid = nbr >= 0
        nc = self.ncomp
        ui = np.where(valid[None], w[nc * np.maximum(nbr, 0)[None] + np.arange(nc)[:, None, None]],
                      0.0)  # (nc, ng, nmax)
        value = np.einsum("cgk,gkq->cgq", ui, self.mls.phi)
        grad = np.einsum("cgk,dgkq->cdgq", ui, self.mls.dphi)
        return DiscreteField(value, grad) if nc == 2 else DiscreteField(value[0], grad[0])

    def zeros(self, dtype: type | None = None) -> ndarray:
        """A zero DOF vector (N,)."""
        return np.zeros(self.N, dtype=dtype)
