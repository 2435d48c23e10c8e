"""Evaluation of a model at points: probe matrices, u, ε, σ and nodal values.

FE cells evaluate the scalar Q1 functions (:func:`~skfem_efg.bases.q1.q1_functions`),
EFG and interface cells their MLS functions (``basis.mls_at``); both go
into one sparse matrix (:func:`~skfem_efg.bases.q1.probe_matrix`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix

from ..bases.q1 import probe_matrix, q1_functions
from ..partition import EFG, FE, INTERFACE, as_points, find_cells

if TYPE_CHECKING:
    from .core import Model


class PointValues(NamedTuple):
    """Nonzero functions at points: (k,) point index, (k,) mesh vertex and
    (1 or 2, k) value or gradient (∂x, ∂y)."""

    point: ndarray
    node: ndarray
    value: ndarray


def cells_of(mesh, x: ndarray) -> ndarray:
    """Cell of each point (2, n); ValueError naming points outside."""
    x = as_points(x)
    cells = find_cells(mesh, x)
    out = np.nonzero(cells < 0)[0]
    if out.size:
        raise ValueError(f"{out.size} point(s) lie outside the mesh, e.g. "
                         f"({x[0, out[0]]:.6g}, {x[1, out[0]]:.6g}) at column {out[0]}")
    return cells


def point_values(model: Model, x: ndarray, cells: ndarray, grad: bool) -> PointValues:
    """The functions (or gradients, with ``grad``) of every part at points
    x (2, n) in known cells (n,)."""
    kinds = model.partition.kind[cells]
    pts, nodes, vals = [], [], []
    sel = np.nonzero(kinds == FE)[0]
    if sel.size:
        mapping = model.mesh._mapping()
        X = mapping.invF(x[:, sel, None], tind=cells[sel])
        phi, dphi = q1_functions(mapping, X, cells[sel])
        for i in range(4):
            pts.append(sel)
            nodes.append(model.mesh.t[i, cells[sel]])
            vals.append(dphi[:, :, i, 0] if grad else phi[None, :, i, 0])
    efg = model.efg if model.efg is not None else model.efg_cut
    for kind, basis in ((EFG, efg), (INTERFACE, model.interface)):
        sel = np.nonzero(kinds == kind)[0]
        if sel.size:
            d = basis.mls_at(x[:, sel], cells[sel])
            valid = d.nbr >= 0
            p, k = np.nonzero(valid)
            pts.append(sel[p])
            nodes.append(d.nbr[p, k])
            vals.append(d.dphi[:, p, k, 0] if grad else d.phi[None, p, k, 0])
    return PointValues(np.concatenate(pts), np.concatenate(nodes), np.concatenate(vals, axis=1))


def probes_at(model: Model, x: ndarray, cells: ndarray) -> csr_matrix:
    """(2n, N) probe matrix at points x (2, n) in known cells."""
    v = point_values(model, x, np.asarray(cells), grad=False)
    return probe_matrix(v.point, v.node, v.value[0], x.shape[1], model.N)


def gradient_probes(model: Model, x: ndarray,
                    cells: ndarray | None = None) -> tuple[csr_matrix, csr_matrix]:
    """(Px, Py): (2n, N) matrices of ∂u_c/∂x and ∂u_c/∂y at x (2, n)."""
    x = as_points(x)
    cells = cells_of(model.mesh, x) if cells is None else np.asarray(cells)
    v = point_values(model, x, cells, grad=True)
    n = x.shape[1]
    return (probe_matrix(v.point, v.node, v.value[0], n, model.N),
            probe_matrix(v.point, v.node, v.value[1], n, model.N))


def check_u(u: ndarray, N: int) -> ndarray:
    """A DOF vector (N,) with finite entries, or ValueError."""
    u = np.asarray(u, dtype=float)
    if u.shape != (N,):
        raise ValueError(f"the DOF vector must have shape ({N},), got {u.shape}")
    bad = np.nonzero(~np.isfinite(u))[0]
    if bad.size:
        raise ValueError(f"the DOF vector has non-finite entries at DOFs "
                         f"{bad[:10].tolist()} ({bad.size} in all)")
    return u


def strain(model: Model, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
    """Voigt strain [ε_xx, ε_yy, γ_xy] at points (2, n) → (3, n)."""
    u = check_u(u, model.N)
    Px, Py = gradient_probes(model, x, cells)
    n = Px.shape[0] // 2
    gx, gy = (Px @ u).reshape(2, n), (Py @ u).reshape(2, n)
    return np.array([gx[0], gy[1], gy[0] + gx[1]])


def stress(model: Model, u: ndarray, x: ndarray, cells: ndarray | None = None) -> ndarray:
    """Voigt stress at points (2, n) → (3, n), with each point's material."""
    x = as_points(x)
    cells = cells_of(model.mesh, x) if cells is None else np.asarray(cells)
    eps = strain(model, u, x, cells)
    D = np.array([m.D for m in model.materials])[model.cell_material[cells]]
    return np.einsum("nij,jn->in", D, eps)


def vertex_cells(mesh, kind: ndarray) -> ndarray:
    """(nvertices,) one cell of each vertex (a non-FE one where there is one)."""
    t = mesh.t
    v2c = np.full(mesh.nvertices, -1, dtype=np.int64)
    order = np.argsort(kind == FE, kind="stable")[::-1]
    for i in range(4):
        v2c[t[i, order]] = order
    return v2c


def nodal_values(model: Model, u: ndarray) -> ndarray:
    """u^h at every mesh vertex (2, nvertices)."""
    u = check_u(u, model.N)
    out = u.reshape(-1, 2).T.copy()
    other = np.nonzero(~model.partition.fe_node)[0]
    if other.size:
        cells = model.vertex_cells()[other]
        out[:, other] = (probes_at(model, model.mesh.p[:, other], cells) @ u).reshape(2, -1)
    return out


def refinterp(model: Model, u: ndarray, nrefs: int = 1):
    """|u^h| at the vertices of every cell refined ``nrefs`` times, whatever
    the cell's part: (``skfem.MeshQuad`` of the refined cells, unconnected,
    one value per vertex), for ``skfem.visuals`` plots of a whole hybrid
    solution (as :meth:`EFGBasis.refinterp` does for one basis)."""
    from skfem import MeshQuad

    u = check_u(u, model.N)
    if not (isinstance(nrefs, (int, np.integer)) and 0 <= nrefs <= 6):
        raise ValueError(f"nrefs must be an integer in 0…6, got {nrefs!r}")
    ref = MeshQuad.init_refdom().refined(int(nrefs))
    xi, eta = ref.p
    N = np.array([(1 - xi) * (1 - eta), xi * (1 - eta), xi * eta, (1 - xi) * eta])  # (4, nx)
    mesh = model.mesh
    x = np.einsum("kn,dkt->dtn", N, mesh.p[:, mesh.t])  # (2, nt, nx): the bilinear map
    nx = ref.p.shape[1]
    cells = np.repeat(np.arange(mesh.nelements), nx)
    vals = (probes_at(model, x.reshape(2, -1), cells) @ u).reshape(2, -1)
    t = ref.t[:, None, :] + nx * np.arange(mesh.nelements)[None, :, None]
    return MeshQuad(x.reshape(2, -1), t.reshape(4, -1)), np.hypot(vals[0], vals[1])
