"""Load vectors of a model: body forces, tractions and pressures on facets,
point loads; and the facet quadrature they use.

Every load includes each cell's thickness (``Elastic.thickness``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import skfem
from numpy import ndarray
from skfem.helpers import dot
from skfem.quadrature import get_quadrature
from skfem.refdom import RefLine

from ..partition import as_points, facet_normals, facets_of

if TYPE_CHECKING:
    from .core import Model

Field = float | Sequence[float] | ndarray | Callable


def field_at(value: Field, x: ndarray, name: str) -> ndarray:
    """A vector field (2, ...) at points x (2, ...): constant (2,) or callable."""
    if callable(value):
        v = np.asarray(value(x), dtype=float)
        if v.shape == (2,):  # a constant pair
            v = v.reshape((2,) + (1,) * (x.ndim - 1))
        if v.ndim != x.ndim or v.shape[0] != 2:
            raise ValueError(f"{name}: the callable must return both components, shape "
                             f"{x.shape} like its argument x (or a pair), got shape {v.shape}")
        v = np.broadcast_to(v, x.shape)
    else:
        a = np.asarray(value, dtype=float)
        if a.shape != (2,):
            raise ValueError(f"{name} must be a pair (x, y) or a callable, got shape {a.shape}")
        v = np.broadcast_to(a.reshape((2,) + (1,) * (x.ndim - 1)), x.shape)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} has non-finite values")
    return v


def facet_points(mesh, fac: ndarray, intorder: int) -> tuple[ndarray, ndarray, ndarray]:
    """Gauss points on facets: x (2, nf, nq), weights w (nf, nq) (length
    included) and the cell of each facet (nf,) (its first neighbour)."""
    X, W = get_quadrature(RefLine, intorder)
    p0 = mesh.p[:, mesh.facets[0, fac]]
    p1 = mesh.p[:, mesh.facets[1, fac]]
    s = X[0]
    x = p0[:, :, None] + (p1 - p0)[:, :, None] * s[None, None, :]
    length = np.hypot(*(p1 - p0))
    w = length[:, None] * W[None, :]
    cells = mesh.f2t[0, fac]
    return x, w, cells


def body_force(model: Model, b: Field) -> ndarray:
    """(N,) load vector of a body force b (force per volume)."""
    f = np.zeros(model.N)
    for basis in model.bases:
        x = np.asarray(basis.global_coordinates())
        bx = field_at(b, x, "body force")
        t = model.cell_materials.factor(basis.tind if basis.tind is not None
                                        else np.arange(model.mesh.nelements), "thickness")
        bt = bx * t[None, :, None]
        f += skfem.asm(skfem.LinearForm(lambda v, w: dot(w.bt, v)), basis,
                       bt=skfem.element.DiscreteField(bt))
    return f


def traction(model: Model, facets: Any, t: Field, intorder: int = 7) -> ndarray:
    """(N,) load vector of a line traction t (force per area) on facets."""
    fac = facets_of(model.mesh, facets, "traction facets")
    if not fac.size:
        raise ValueError(f"traction: the facets {facets!r} select none" if not callable(facets)
                         else "traction: the facet callable selects none")
    x, w, cells = facet_points(model.mesh, fac, intorder)
    tx = field_at(t, x, "traction")  # (2, nf, nq)
    thick = model.cell_materials.factor(cells, "thickness")[:, None]
    P = model.probes_at(x.reshape(2, -1), np.repeat(cells, x.shape[2]))
    load = (tx * (w * thick)[None]).reshape(2, -1)
    return P.T @ load.ravel()


def pressure(model: Model, facets: Any, p: float | Callable, intorder: int = 7) -> ndarray:
    """(N,) load vector of a pressure p on boundary facets (t = −p n)."""
    fac = facets_of(model.mesh, facets, "pressure facets")
    inner = fac[model.mesh.f2t[1, fac] >= 0]
    if inner.size:
        raise ValueError(f"pressure acts on boundary facets only; facets "
                         f"{inner[:10].tolist()} ({inner.size} in all) are interior")
    n = facet_normals(model.mesh, fac)

    def load(x):
        pv = np.asarray(p(x) if callable(p) else p, dtype=float)
        if pv.ndim and pv.shape != x.shape[1:]:
            raise ValueError(f"pressure: the callable must return one value per point, shape "
                             f"{x.shape[1:]} (like x[0]), got shape {pv.shape}")
        return -pv * n[:, :, None]

    return traction(model, fac, load, intorder)


def point_load(model: Model, x: ndarray, F: ndarray) -> ndarray:
    """(N,) load vector of forces F (2, n) at points x (2, n)."""
    x = as_points(x)
    F = np.asarray(F, dtype=float)
    if F.shape != x.shape and F.size == x.size and x.shape[1] == 1:
        F = F.reshape(2, 1)  # one point: F as (2,)
    if F.shape != x.shape:
        raise ValueError(f"point_load: forces have shape {F.shape}, points {x.shape}: "
                         f"expected both (2, n)")
    if not np.all(np.isfinite(F)):
        raise ValueError("point_load: forces have non-finite values")
    return model.probes(x).T @ F.ravel()
