"""Interface (hybrid FE–EFG) cells, Belytschko, Organ & Krongauz (1995).

In an interface cell (S2.47–S2.54, REFERENCES §3)

    u^h = (1 − R) Σ_{cell nodes} N_I^FE u_I + R Σ_{EFG nodes} φ_I u_I,

R(x) = Σ_J N_J^FE(x) over the cell's vertices J that are *not* FE nodes, so
R = 1 on Γ_EFG (the approximation is the EFG one there) and R = 0 on Γ_FE
(the bilinear one). The cubic ramp 3R² − 2R³ makes the gradient continuous
across both. The shape functions of a cell node are
(1 − R) N_I^FE + R φ_I, those of other EFG nodes R φ_I, with gradients
−∇R N_I^FE + (1 − R) ∇N_I^FE + ∇R φ_I + R ∇φ_I.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy import ndarray
from skfem import MeshQuad
from skfem.assembly.basis import AbstractBasis

from .compact import refuse_dofs
from .discontinuity import Discontinuities
from .efg import EFGBasis
from .nodes import MLSData, NodeCloud
from .q1 import q1_functions

INTERFACE_RAMPS = ("linear", "cubic")  # R, or 3R² − 2R³ (C¹ across the interfaces)


def merge_lists(a: ndarray, b: ndarray, big: int) -> tuple[ndarray, ndarray, ndarray]:
    """Row-wise sorted union of two -1-padded index arrays (ng, na), (ng, nb).

    Returns (merged (ng, n) -1 padded, position of each a-entry, position of
    each b-entry; -1 where the entry is padding)."""
    ng = a.shape[0]
    both = np.concatenate([a, b], axis=1)
    key = np.where(both < 0, big, both)
    srt = np.sort(key, axis=1)
    dup = np.zeros_like(srt, dtype=bool)
    dup[:, 1:] = srt[:, 1:] == srt[:, :-1]
    srt[dup] = big
    srt = np.sort(srt, axis=1)
    n = int((srt < big).sum(axis=1).max())
    merged = srt[:, :n]
    flat = (np.arange(ng)[:, None] * (big + 1) + merged).ravel()

    def positions(x):
        q = np.arange(ng)[:, None] * (big + 1) + np.where(x < 0, big, x)
        pos = np.searchsorted(flat, q.ravel()).reshape(x.shape) - np.arange(ng)[:, None] * n
        return np.where(x < 0, -1, pos)

    pa, pb = positions(a), positions(b)
    merged = np.where(merged == big, -1, merged)
    return merged, pa, pb


class InterfaceBasis(EFGBasis):
    """Hybrid FE–EFG basis over interface cells of a ``skfem.MeshQuad``.

    Parameters
    ----------
    mesh : the quad mesh.
    elements : the interface cells.
    fe_node : (nvertices,) boolean, True at FE nodes (R = 0 there).
    cloud : the EFG :class:`NodeCloud` shared with the EFG cells, so the
        approximation on Γ_EFG is exactly the EFG one.
    ramp : "linear" (S2.48) or "cubic" (S2.53, C¹ across the interfaces).
    intorder, quadrature, cond_max : as for :class:`EFGBasis`.

    The compact arrays (``nbr``, ``phi``, ``dphi``) hold the hybrid
    functions on the union of the cell's vertices and its EFG neighbours;
    everything :class:`EFGBasis` offers (scikit-fem forms, fast stiffness,
    lumped mass, probes) works unchanged.
    """

    def __init__(self, mesh: MeshQuad, elements: Any, fe_node: ndarray, cloud: NodeCloud,
                 ramp: str = "linear", intorder: int | None = None,
                 quadrature: tuple[ndarray, ndarray] | None = None, cond_max: float = 1e12,
                 discontinuities: Discontinuities | None = None) -> None:
        if ramp not in INTERFACE_RAMPS:
            raise ValueError(f"ramp must be one of {INTERFACE_RAMPS}, got {ramp!r}")
        fe_node = np.asarray(fe_node, dtype=bool)
        if fe_node.shape != (mesh.nvertices,):
            raise ValueError(f"fe_node must have shape ({mesh.nvertices},), got {fe_node.shape}")
        self.ramp = ramp
        self.fe_node = fe_node
        super().__init__(mesh, elements=elements, intorder=intorder, quadrature=quadrature,
                         cond_max=cond_max, cloud=cloud, discontinuities=discontinuities)
        nfe = fe_node[mesh.t[:, self.tind]].sum(axis=0)
        if np.any(nfe == 0):
            bad = self.tind[nfe == 0]
            raise ValueError(f"interface cells {bad[:10].tolist()} have no FE node")

    def get_dofs(self, facets: Any = None, elements: Any = None, nodes: Any = None,
                 skip: Any = None):
        """scikit-fem's ``get_dofs`` on facets or nodes whose vertices are all
        FE nodes (R = 0 there: the approximation is the bilinear one and
        interpolates); anything touching an EFG node is refused."""
        if elements is not None or (facets is None and nodes is None):
            refuse_dofs(self, facets, elements, nodes)
        dofs = AbstractBasis.get_dofs(self, facets=facets, nodes=nodes, skip=skip)
        flat = dofs.all() if hasattr(dofs, "all") else np.concatenate([d.all() for d in dofs])
        verts = np.unique(flat // 2)
        efg_nodes = verts[~self.fe_node[verts]]
        if efg_nodes.size:
            try:
                refuse_dofs(self, facets, elements, nodes)
            except ValueError as err:
                raise ValueError(f"nodes {efg_nodes[:10].tolist()} are EFG nodes: {err}") from None
        return dofs

    def ramp_at(self, cells: ndarray, X: ndarray) -> tuple[ndarray, ndarray, ndarray, ndarray]:
        """FE functions and ramp at reference points X of ``cells``:
        (N (ng, 4, nq), ∇N (2, ng, 4, nq), R (ng, nq), ∇R (2, ng, nq))."""
        N, dN = q1_functions(self.mapping, X, cells)
        nonfe = ~self.fe_node[self.mesh.t[:, cells]].T  # (ng, 4)
        R = np.einsum("gk,gkq->gq", nonfe, N)
        dR = np.einsum("gk,dgkq->dgq", nonfe, dN)
        if self.ramp == "cubic":
            dR = 6.0 * (R - R * R)[None] * dR
            R = 3.0 * R * R - 2.0 * R**3
        return N, dN, R, dR

    def shape_functions(self, xq: ndarray, cells: ndarray, X: ndarray, where: str,
                        known: ndarray | None = None) -> MLSData:
        """The hybrid functions (1 − R) N^FE + R φ at points xq (ng, nq, 2) of
        ``cells``, on the union of each cell's vertices and EFG neighbours
        (arguments as :meth:`EFGBasis.shape_functions`; ``known`` is the
        merged list here, not used)."""
        e = super().shape_functions(xq, cells, X, where)
        N, dN, R, dR = self.ramp_at(cells, X)
        fe = self.mesh.t[:, cells].T.astype(np.int64)  # (ng, 4)
        nbr, pe, pf = merge_lists(e.nbr, fe, self.mesh.nvertices)
        ng, nq = xq.shape[:2]
        n = nbr.shape[1]
        phi = np.zeros((ng, n, nq))
        dphi = np.zeros((2, ng, n, nq))
        g = np.arange(ng)[:, None]
        ve = e.nbr >= 0
        ge, ke = np.broadcast_to(g, ve.shape)[ve], pe[ve]
        phi[ge, ke] += (R[:, None, :] * e.phi)[ve]
        for d in range(2):
            dphi[d][ge, ke] += (dR[d][:, None, :] * e.phi + R[:, None, :] * e.dphi[d])[ve]
        gf = np.broadcast_to(g, fe.shape).ravel()
        kf = pf.ravel()
        phi[gf, kf] += ((1.0 - R)[:, None, :] * N).reshape(-1, nq)
        for d in range(2):
            dphi[d][gf, kf] += (-dR[d][:, None, :] * N + (1.0 - R)[:, None, :] * dN[d]
                                ).reshape(-1, nq)
        nnb = (nbr >= 0).sum(axis=1)
        return MLSData(nbr, nnb, phi, dphi)

    def __repr__(self):
        return (f"<skfem_efg InterfaceBasis: {self.nelems} cells, {self.ramp} ramp, "
                f"{self.N} DOFs, Nbfun {self.Nbfun}, {self.X.shape[1]} points/cell>")
