"""A J-domain's quadrature points and how the fields reach them, kept while
the model and the tip stay the same.

The interaction integral of one tip reads the displacement (and velocity,
acceleration) at the Gauss points of the cells under its square. What
depends only on the model and the square (which cells, their points and
weights, the shape functions gathered there, the stiffness tensor at each
point, the auxiliary fields and q) is computed once by
:class:`DomainPoints` and :class:`IntegralGeometry`; each evaluation then
only combines DOF vectors with them, with the same operations in the same
order as a fresh evaluation (bit-identical). A crack run reads K every few
steps at tips that move only at its updates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

from .fields import moving_crack_fields, williams_gradient, williams_stress

if TYPE_CHECKING:
    from ..materials import Elastic
    from ..model import Model
    from .interaction import Domain

#: speeds below SLOW·c_s use the static auxiliary fields (error O(v²/c²) ≈ 1e-6)
SLOW = 1e-3


@dataclass
class Samples:
    """Quadrature samples of the actual fields, global axes: points x (2, n),
    weights w (n,) (per unit thickness), ∇u (2, 2, n) [i, j] = ∂u_i/∂x_j,
    Voigt σ (3, n), material index per point (n,); for dynamics also u̇
    (2, n), ∇u̇ (2, 2, n), ü (2, n) (None: a static state)."""

    x: ndarray
    w: ndarray
    grad: ndarray
    sigma: ndarray
    material: ndarray
    vel: ndarray | None = None
    vel_grad: ndarray | None = None
    acc: ndarray | None = None

    def take(self, sel: ndarray) -> Samples:
        def pick(a, axis):
            return None if a is None else np.take(a, sel, axis=axis)

        return Samples(self.x[:, sel], self.w[sel], self.grad[:, :, sel], self.sigma[:, sel],
                       self.material[sel], pick(self.vel, 1), pick(self.vel_grad, 2),
                       pick(self.acc, 1))


class _EFGCells:
    """Shape functions of an EFG or interface basis gathered on some cells."""

    def __init__(self, basis, pos: ndarray):
        nbr = basis.nbr[pos]
        self.valid = nbr >= 0
        self.idx = 2 * np.maximum(nbr, 0)
        self.phi, self.dphi = basis.phi[pos], basis.dphi[:, pos]
        self.x = np.asarray(basis.xq[pos]).transpose(2, 0, 1).reshape(2, -1)

    def fields(self, fields: list) -> list:
        out = []
        for w in fields:
            ui = np.where(self.valid[None], w[self.idx[None] + np.arange(2)[:, None, None]], 0.0)
            out.append((np.einsum("cgk,gkq->cgq", ui, self.phi),
                        np.einsum("cgk,dgkq->cdgq", ui, self.dphi)))
        return out


class _FECells:
    """A scikit-fem vector basis's functions on some cells (the sums of
    ``basis.interpolate``, in its order, on those cells only)."""

    def __init__(self, basis, pos: ndarray):
        self.dofs = basis.element_dofs[:, pos]
        self.values = [np.asarray(basis.basis[i][0].value)[:, pos] for i in range(basis.Nbfun)]
        self.grads = [np.asarray(basis.basis[i][0].grad)[:, :, pos] for i in range(basis.Nbfun)]
        self.x = np.asarray(basis.global_coordinates())[:, pos].reshape(2, -1)

    def fields(self, fields: list) -> list:
        out = []
        for w in fields:
            val = 0.0 * np.einsum("...,...j->...j", w[self.dofs[0]], self.values[0])
            grad = 0.0 * np.einsum("...,...j->...j", w[self.dofs[0]], self.grads[0])
            for i in range(len(self.values)):
                wi = w[self.dofs[i]]
                val += np.einsum("...,...j->...j", wi, self.values[i])
                grad += np.einsum("...,...j->...j", wi, self.grads[i])
            out.append((val, grad))
        return out


class DomainPoints:
    """The quadrature points of a model's cells that meet the box (xmin,
    ymin, xmax, ymax) (all cells when None), over all its parts, and the
    fields there (:meth:`samples`)."""

    def __init__(self, model: Model, box: ndarray | None = None):
        parts = [b for b in (model.efg, getattr(model, "efg_cut", None), model.interface)
                 if b is not None]
        if model.fe is not None:
            parts.append(model.fe)
        mesh = model.mesh
        Ds = np.array([m.D for m in model.materials])
        self.parts = []
        for basis in parts:
            tind = basis.tind if basis.tind is not None else np.arange(mesh.nelements)
            pos = np.arange(tind.size)
            if box is not None:
                pc = mesh.p[:, mesh.t[:, tind]]  # (2, 4, ncells)
                lo, hi = pc.min(axis=1), pc.max(axis=1)
                pos = np.nonzero((hi[0] >= box[0]) & (lo[0] <= box[2])
                                 & (hi[1] >= box[1]) & (lo[1] <= box[3]))[0]
                if not pos.size:
                    continue
            cells = _EFGCells(basis, pos) if hasattr(basis, "mls") else _FECells(basis, pos)
            mat = model.cell_material[tind[pos]]
            nq = cells.x.shape[1] // pos.size
            self.parts.append((cells, np.repeat(Ds[mat], nq, axis=0),
                               np.asarray(basis.dx)[pos].reshape(-1), np.repeat(mat, nq)))
        if not self.parts:
            raise ValueError("no quadrature points near the J-domain")
        self.x = np.concatenate([c.x for c, *_ in self.parts], axis=1)
        self.w = np.concatenate([w for *_, w, _ in self.parts])
        self.material = np.concatenate([m for *_, m in self.parts])

    def samples(self, u: ndarray, vel: ndarray | None = None,
                acc: ndarray | None = None) -> Samples:
        """The fields at the points (``vel``, ``acc``: a dynamic state)."""
        dynamic = acc is not None
        fields = [u] + ([vel, acc] if dynamic else [])
        grads, sigmas, vels, vgrads, accs = [], [], [], [], []
        for cells, D, _, _ in self.parts:
            vals = cells.fields(fields)
            grad = vals[0][1].reshape(2, 2, -1)
            eps = np.array([grad[0, 0], grad[1, 1], grad[0, 1] + grad[1, 0]])
            grads.append(grad)
            sigmas.append(np.einsum("nij,jn->in", D, eps))
            if dynamic:
                vels.append(vals[1][0].reshape(2, -1))
                vgrads.append(vals[1][1].reshape(2, 2, -1))
                accs.append(vals[2][0].reshape(2, -1))
        cat = np.concatenate
        return Samples(self.x, self.w, cat(grads, axis=2), cat(sigmas, axis=1), self.material,
                       cat(vels, axis=1) if dynamic else None,
                       cat(vgrads, axis=2) if dynamic else None,
                       cat(accs, axis=1) if dynamic else None)


class IntegralGeometry:
    """What the interaction integral of one square needs besides the fields:
    the points it counts (q ≠ 0, weight ≠ 0, not at the tip), their local
    coordinates, q and ∇q, and the auxiliary fields of unit K_I and K_II
    (Williams' for a stationary tip, the moving-crack fields at ``speed``)."""

    def __init__(self, dom: Domain, x: ndarray, w: ndarray, material: Elastic,
                 speed: float = 0.0):
        self.rotation = dom.rotation
        xl = dom.local(x)
        qv, dq = dom.q(xl)
        # zero-weight (padding) points and a point exactly at the tip (the
        # integrand's singularity is integrable; no rule used here puts weight there)
        sel = np.nonzero((qv != 0) & (w != 0) & (np.hypot(xl[0], xl[1]) > 1e-12 * dom.d))[0]
        if not sel.size:
            raise ValueError(f"the J-domain at tip ({dom.tip[0]:.6g}, {dom.tip[1]:.6g}) (d = "
                             f"{dom.d:.4g}) holds no integration point: use a larger d")
        self.sel, self.material, self.speed = sel, material, speed
        self.w = w[sel]
        xl, self.qv, self.dq = xl[:, sel], qv[sel], dq[:, sel]
        self.moving = moving = speed > SLOW * material.c_s
        self.aux = []
        if moving:
            _, Ga_all, H_all = moving_crack_fields(xl[0], xl[1], speed, material)
        else:
            r = np.hypot(xl[0], xl[1])
            th = np.arctan2(xl[1], xl[0])
        for mode, (KI, KII) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            if moving:
                Ga = Ga_all[mode]
                Ea = 0.5 * (Ga + Ga.transpose(1, 0, 2))
                sa = material.D @ np.array([Ea[0, 0], Ea[1, 1], 2 * Ea[0, 1]])
                U11 = H_all[:, :, 0][mode]
            else:
                Ga = williams_gradient(r, th, KI, KII, material.mu, material.kappa)
                Ea = 0.5 * (Ga + Ga.transpose(1, 0, 2))
                sa = williams_stress(r, th, KI, KII)
                U11 = None
            self.aux.append((Ga, Ea, np.array([[sa[0], sa[2]], [sa[2], sa[1]]]), U11))
        self.tip = dom.tip

    def integrals(self, smp: Samples) -> ndarray:
        """(I⁽¹⁾, I⁽²⁾) of the fields ``smp`` (at the points the geometry
        was made for; :func:`~.interaction.interaction_integrals`)."""
        Q, speed, rho = self.rotation, self.speed, self.material.rho
        smp = smp.take(self.sel)
        qv, dq, w = self.qv, self.dq, self.w
        G = np.einsum("ia,abn,jb->ijn", Q, smp.grad, Q)  # ∇u in the tip frame
        sg = smp.sigma
        S = np.einsum("ia,abn,jb->ijn", Q, np.array([[sg[0], sg[2]], [sg[2], sg[1]]]), Q)
        dynamic = smp.acc is not None
        if dynamic:
            V = Q @ smp.vel
            A = Q @ smp.acc
            GV = np.einsum("ia,abn,jb->ijn", Q, smp.vel_grad, Q)
        out = []
        for Ga, Ea, Sa, U11 in self.aux:
            W = np.einsum("kln,kln->n", S, Ea)  # σ : ε^a (= σ^a : ε)
            if dynamic and self.moving:
                va = -speed * Ga[:, 0]               # u̇^a
                W = W + rho * np.einsum("kn,kn->n", V, va)
            integrand = (np.einsum("ijn,in,jn->n", S, Ga[:, 0], dq)
                         + np.einsum("ijn,in,jn->n", Sa, G[:, 0], dq) - W * dq[0])
            if dynamic:
                body = np.einsum("in,in->n", A, Ga[:, 0])  # ü_i u^a_i,1
                if self.moving:
                    body = body + (speed**2 * np.einsum("in,in->n", U11, G[:, 0])  # ü^a_i u_i,1
                                   + speed * np.einsum("in,in->n", V, U11)      # −u̇_i u̇^a_i,1
                                   + speed * np.einsum("in,in->n", Ga[:, 0], GV[:, 0]))
                integrand = integrand + rho * body * qv
            out.append(float(np.sum(integrand * w)))
        out = np.array(out)
        if not np.all(np.isfinite(out)):
            raise ValueError(f"the interaction integral at tip ({self.tip[0]:.6g}, "
                             f"{self.tip[1]:.6g}) is not finite: the state has non-finite "
                             f"values")
        return out
