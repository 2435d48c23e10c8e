"""Essential boundary conditions on EFG boundaries.

EFG shape functions do not interpolate (φ_I(x_J) ≠ δ_IJ), so ``condense``
on nodal DOFs is wrong on a pure-EFG edge. Three ways are offered, all on
an :class:`~skfem_efg.EFGFacetBasis`:

- ``"lagrange"`` (Dolbow & Belytschko 1998): multipliers λ interpolated
  linearly between the facet vertices, split at corners; constraint rows
  G_Kc,I = ∫_Γ N_K φ_I dΓ, q_Kc = ∫_Γ N_K g_c dΓ, saddle system
  [[K, Gᵀ], [G, 0]];
- ``"nitsche"`` (symmetric): K += −∫(Pσ(u)n)·v − ∫(Pσ(v)n)·u + β∫Pu·v,
  f += −∫(Pσ(v)n)·g + β∫Pg·v, β = factor·D₁₁/h (default factor 100);
- ``"penalty"``: K += α∫Pu·v, f += α∫Pg·v, α = factor·D₁₁/h (default
  factor 1e3: too small leaves the condition loose, too large over-constrains
  the EFG trial space on Γ (Timoshenko 48×12: 3.2e-3 energy error at 1e3,
  2.3e-2 at 1e6); Nitsche and Lagrange have no such trade-off).

P selects the constrained components. Matrices are per unit thickness.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Union

import numpy as np
from numpy import ndarray
from scipy.sparse import coo_matrix, csr_matrix

from .checks import positive_number

METHODS = ("lagrange", "nitsche", "penalty")
DEFAULT_FACTOR = {"nitsche": 100.0, "penalty": 1e3}

Value = Union[float, Sequence[float], ndarray, Callable]


def _components(components) -> tuple[int, ...]:
    if isinstance(components, str):
        table = {"x": (0,), "y": (1,), "xy": (0, 1), "both": (0, 1)}
        if components not in table:
            raise ValueError(f"components must be 'x', 'y' or 'xy', got {components!r}")
        return table[components]
    given = np.atleast_1d(components)
    if given.dtype.kind not in "iu":  # bools, floats (0.7 -> 0) and strings are no indices
        raise ValueError(f"components must be 'x', 'y', 'xy' or indices in (0, 1), got "
                         f"{components!r}")
    comps = tuple(sorted(set(int(c) for c in given)))
    if not comps or any(c not in (0, 1) for c in comps):
        raise ValueError(f"components must be a subset of (0, 1), got {components!r}")
    return comps


class Dirichlet:
    """Prescribed displacement u_c = g_c on EFG facets.

    Parameters
    ----------
    facets : :class:`~skfem_efg.EFGFacetBasis` of the constrained facets.
    value : g: a number, a pair (g_x, g_y), or a callable ``g(x)`` taking
        points (2, ...) and returning (2, ...) values.
    components : which components are prescribed: "x", "y", "xy" or indices.
    method : "lagrange", "nitsche" or "penalty".
    material : :class:`~skfem_efg.Elastic` or (3, 3) D; needed by Nitsche
        and used to scale the penalty.
    factor : dimensionless β or α factor (see module doc).
    """

    def __init__(self, facets: Any, value: Value = 0.0, components: Any = "xy",
                 method: str = "lagrange", material: Any = None, factor: float | None = None):
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r}; choose one of {METHODS}")
        if not hasattr(facets, "normals") or not hasattr(facets, "mls"):
            raise ValueError("Dirichlet needs an EFGFacetBasis (efg.boundary(facets))")
        self.fb = facets
        self.method = method
        self.components = _components(components)
        self.value = value
        if method == "nitsche" and material is None:
            raise ValueError("Nitsche's method needs the material (its stress enters the form)")
        self.D = None if material is None else np.asarray(getattr(material, "D", material), float)
        self.factor = (DEFAULT_FACTOR.get(method) if factor is None
                       else positive_number(factor, "factor"))

    # --------------------------------------------------------------
    def _g(self) -> ndarray:
        """Prescribed values at the facet points, (2, nf, nq)."""
        fb = self.fb
        shape = (2,) + fb.dx.shape
        v = self.value
        if callable(v):
            g = np.asarray(v(fb.xq.transpose(2, 0, 1)), dtype=float)
            if g.shape != shape:
                g = np.broadcast_to(g, shape)
        else:
            a = np.asarray(v, dtype=float)
            if a.ndim == 0:
                a = np.array([a, a])
            if a.shape != (2,):
                raise ValueError(f"value must be a number, a pair or a callable, "
                                 f"got shape {a.shape}")
            g = np.broadcast_to(a[:, None, None], shape)
        if not np.all(np.isfinite(g)):
            raise ValueError("prescribed displacement has non-finite values")
        return g

    def _scale(self) -> ndarray:
        """D₁₁/h per facet."""
        d11 = 1.0 if self.D is None else float(self.D[0, 0])
        return d11 / self.fb.h

    def _element_arrays(self):
        """V (nf, nb, 2, nq): vector value of each local DOF (2k + c) at the
        facet points (component c carries φ_k, the other is zero)."""
        fb = self.fb
        phi = fb.phi
        nf, nmax, nq = phi.shape
        V = np.zeros((nf, 2 * nmax, 2, nq))
        V[:, 0::2, 0] = phi
        V[:, 1::2, 1] = phi
        return V

    def _tractions(self):
        fb = self.fb
        D = self.D
        dx_, dy_ = fb.dphi  # (nf, nmax, nq)
        nf, nmax, nq = dx_.shape
        n = fb.normals  # (2, nf, nq)
        z = np.zeros_like(dx_)
        T = np.zeros((nf, 2 * nmax, 2, nq))
        for c, eps in ((0, (dx_, z, dy_)), (1, (z, dy_, dx_))):
            s = [sum(D[i, j] * eps[j] for j in range(3)) for i in range(3)]
            T[:, c::2, 0] = s[0] * n[0][:, None, :] + s[2] * n[1][:, None, :]
            T[:, c::2, 1] = s[2] * n[0][:, None, :] + s[1] * n[1][:, None, :]
        return T

    def _assemble_local(self, Ke: ndarray, fe: ndarray):
        fb = self.fb
        ed = fb.element_dofs  # (nb, nf)
        nb = ed.shape[0]
        rows = np.broadcast_to(ed.T[:, :, None], (fb.nelems, nb, nb)).ravel()
        cols = np.broadcast_to(ed.T[:, None, :], (fb.nelems, nb, nb)).ravel()
        K = coo_matrix((Ke.ravel(), (rows, cols)), shape=(fb.N, fb.N)).tocsr()
        f = np.bincount(ed.T.ravel(), weights=fe.ravel(), minlength=fb.N)
        return K, f

    def terms(self) -> tuple[csr_matrix, ndarray]:
        """(K_add, f_add) of the Nitsche or penalty method."""
        if self.method == "lagrange":
            raise ValueError("the Lagrange method adds constraints, use constraint()")
        fb = self.fb
        P = np.zeros(2)
        P[list(self.components)] = 1.0
        V = self._element_arrays()
        g = self._g()  # (2, nf, nq)
        dx = fb.dx
        coef = self.factor * self._scale()[:, None] * dx  # (nf, nq)
        PV = V * P[None, None, :, None]
        Ke = np.einsum("faiq,fbiq,fq->fab", PV, V, coef)
        fe = np.einsum("faiq,ifq,fq->fa", PV, g, coef)
        if self.method == "nitsche":
            T = self._tractions()
            PT = T * P[None, None, :, None]
            C = np.einsum("faiq,fbiq,fq->fab", PT, V, dx)
            Ke -= C + C.transpose(0, 2, 1)
            fe -= np.einsum("faiq,ifq,fq->fa", PT, g, dx)
        return self._assemble_local(Ke, fe)

    def multiplier_nodes(self) -> ndarray:
        """Mesh vertices carrying the multipliers, one entry per multiplier
        node (a corner vertex appears once per side)."""
        return self._multipliers()[0]

    def _multipliers(self, corner_angle: float = 30.0) -> tuple[ndarray, ndarray]:
        """(vertex of each multiplier node, (2, nf) multiplier index of each
        facet end). Multipliers are continuous along a side and split where
        the normals of the two facets at a vertex differ by more than
        ``corner_angle`` degrees, so a traction jump at a corner is
        representable (the patch test needs it)."""
        fb = self.fb
        ends = fb.mesh.facets[:, fb.find]  # (2, nf)
        nf = ends.shape[1]
        normal = np.asarray(fb.normals)[:, :, 0]  # (2, nf)
        v = ends.ravel()
        f = np.tile(np.arange(nf), 2)
        order = np.argsort(v, kind="stable")
        vs = v[order]
        key = v.astype(np.int64).copy()
        same = np.nonzero(vs[1:] == vs[:-1])[0]  # pairs of facet ends at one vertex
        if same.size:
            o1, o2 = order[same], order[same + 1]
            cosang = (normal[:, f[o1]] * normal[:, f[o2]]).sum(axis=0)
            corner = cosang < np.cos(np.radians(corner_angle))
            base = fb.mesh.nvertices
            key[o1[corner]] = base + o1[corner]
            key[o2[corner]] = base + o2[corner]
        uniq, inv = np.unique(key, return_inverse=True)
        vert = np.where(uniq < fb.mesh.nvertices, uniq, v[np.clip(uniq - fb.mesh.nvertices, 0,
                                                                   v.size - 1)])
        return vert, inv.reshape(2, nf)

    def constraint(self) -> tuple[csr_matrix, ndarray]:
        """(G, q) with G u = q: G (n_λ, N), rows ordered (vertex, component)."""
        if self.method != "lagrange":
            raise ValueError(f"the {self.method} method adds terms, use terms()")
        fb = self.fb
        verts, local = self._multipliers()  # local: (2, nf) multiplier of each facet end
        hats = np.stack([1.0 - fb.s, fb.s])  # (2, nf, nq)
        g = self._g()
        ncomp = len(self.components)
        rows, cols, vals = [], [], []
        q = np.zeros(verts.size * ncomp)
        nbr = fb.nbr
        f_idx, k_idx = np.nonzero(nbr >= 0)
        for ci, c in enumerate(self.components):
            for end in range(2):
                # ∫ N_end φ_k dΓ per (facet, k)
                w = np.einsum("fq,fkq,fq->fk", hats[end], fb.phi, fb.dx)
                rows.append(local[end, f_idx] * ncomp + ci)
                cols.append(2 * nbr[f_idx, k_idx] + c)
                vals.append(w[f_idx, k_idx])
                np.add.at(q, local[end] * ncomp + ci, (hats[end] * g[c] * fb.dx).sum(axis=1))
        G = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(verts.size * ncomp, fb.N)).tocsr()
        return G, q
