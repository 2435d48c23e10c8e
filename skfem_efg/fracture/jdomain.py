"""A J-domain's quadrature points and how the fields reach them, kept while
the model and the tip stay the same.

The interaction integral of one tip reads the displacement (and velocity,
acceleration) at the Gauss points of the cells under its square. What
depends only on the model and the square (which cells, their points and
weights, the shape functions gathered there, the stiffness tensor at each
point, the auxiliary fields and q) is computed once by
:class:`DomainPoints`, :class:`SelectedPoints` and :class:`IntegralGeometry`;
each evaluation is then one sparse product per field (values and gradients
at the points the integral counts) and the integral's sums. A crack run
reads K every few steps at tips that move only at its updates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray
from scipy.sparse import coo_matrix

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
        self.basis, self.pos = basis, pos
        self.x = np.asarray(basis.xq[pos]).transpose(2, 0, 1).reshape(2, -1)

    def entries(self, pts: ndarray) -> list:
        """The map DOFs → (u_x, u_y, ∂u_x/∂x, ∂u_x/∂y, ∂u_y/∂x, ∂u_y/∂y) at
        the points ``pts`` (cell-major indices): per field 0…5 the (point
        (position in pts), DOF, value) triples."""
        b = self.basis
        q = b.phi.shape[2]
        c, g = self.pos[pts // q], pts % q
        nbr = b.nbr[c]
        keep = nbr >= 0
        row = np.broadcast_to(np.arange(pts.size)[:, None], keep.shape)[keep]
        node = 2 * nbr[keep]
        grads = (b.dphi[0][c, :, g][keep], b.dphi[1][c, :, g][keep])
        value = b.phi[c, :, g][keep]
        return [(row, node, value), (row, node + 1, value),
                (row, node, grads[0]), (row, node, grads[1]),
                (row, node + 1, grads[0]), (row, node + 1, grads[1])]


class _FECells:
    """A scikit-fem vector basis's functions on some cells."""

    def __init__(self, basis, pos: ndarray):
        self.dofs = basis.element_dofs[:, pos]
        self.values = [np.asarray(basis.basis[i][0].value)[:, pos] for i in range(basis.Nbfun)]
        self.grads = [np.asarray(basis.basis[i][0].grad)[:, :, pos] for i in range(basis.Nbfun)]
        self.x = np.asarray(basis.global_coordinates())[:, pos].reshape(2, -1)

    def entries(self, pts: ndarray) -> list:
        """As :meth:`_EFGCells.entries`."""
        q = self.values[0].shape[2]
        c, g = pts // q, pts % q
        out = [([], [], []) for _ in range(6)]
        for i in range(len(self.values)):
            dof = self.dofs[i][c]
            for comp in range(2):
                for k, arr in enumerate((self.values[i][comp], self.grads[i][comp, 0],
                                         self.grads[i][comp, 1])):
                    v = arr[c, g]
                    nz = np.nonzero(v)[0]
                    field = comp if k == 0 else 2 + 2 * comp + (k - 1)
                    out[field][0].append(nz)
                    out[field][1].append(dof[nz])
                    out[field][2].append(v[nz])
        return [tuple(np.concatenate(x) for x in part) for part in out]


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
        self.N = model.N
        self.D = np.concatenate([D for _, D, *_ in self.parts])
        self.x = np.concatenate([c.x for c, *_ in self.parts], axis=1)
        self.w = np.concatenate([w for *_, w, _ in self.parts])
        self.material = np.concatenate([m for *_, m in self.parts])

    def operator(self, sel: ndarray) -> coo_matrix:
        """The map DOFs → (u_x, u_y, ∂u_x/∂x, ∂u_x/∂y, ∂u_y/∂x, ∂u_y/∂y) at
        the points ``sel`` (increasing indices into the points),
        (6·len(sel), N), rows field-major."""
        rows, cols, vals = [], [], []
        start = done = 0
        for cells, *_ in self.parts:
            n = cells.x.shape[1]
            mine = sel[(sel >= start) & (sel < start + n)] - start
            if mine.size:
                for field, (r, dof, val) in enumerate(cells.entries(mine)):
                    rows.append(field * sel.size + done + r)
                    cols.append(dof)
                    vals.append(val)
            start, done = start + n, done + mine.size
        return coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(6 * sel.size, self.N))


class SelectedPoints:
    """Some of a :class:`DomainPoints`' points and the fields there through
    one sparse map of the DOFs (values and gradients: a product per
    field)."""

    def __init__(self, points: DomainPoints, sel: ndarray):
        self.op = points.operator(sel)
        self.x, self.w = points.x[:, sel], points.w[sel]
        self.material, self.D = points.material[sel], points.D[sel]

    def samples(self, u: ndarray, vel: ndarray | None = None,
                acc: ndarray | None = None) -> Samples:
        """The fields at the points (``vel``, ``acc``: a dynamic state)."""
        n = self.w.size
        op = self.op.tocsr()
        g = (op @ u).reshape(6, n)
        grad = g[2:].reshape(2, 2, n)
        eps = np.array([g[2], g[5], g[3] + g[4]])
        smp = Samples(self.x, self.w, grad, np.einsum("nij,jn->in", self.D, eps), self.material)
        if acc is not None:
            gv = (op @ vel).reshape(6, n)
            smp.vel, smp.vel_grad = gv[:2], gv[2:].reshape(2, 2, n)
            smp.acc = (op @ acc).reshape(6, n)[:2]
        return smp


class TipFunctional:
    """(I⁽¹⁾, I⁽²⁾) of a tip as linear functionals of the DOF vectors u, u̇, ü:
    the coefficients on the DOFs that reach the points it counts, so that an
    evaluation is a few dot products (equal to :meth:`IntegralGeometry.integrals`
    of :meth:`SelectedPoints.samples` to round-off)."""

    def __init__(self, points: SelectedPoints, geometry: IntegralGeometry):
        g = np.asarray(points.op.T @ geometry.coefficients(points.D))  # (N, 8)
        self.dofs = np.nonzero(np.any(g != 0, axis=1))[0]
        self.C = np.ascontiguousarray(g[self.dofs])
        self.tip = geometry.tip

    def integrals(self, u: ndarray, vel: ndarray | None = None,
                  acc: ndarray | None = None) -> ndarray:
        """(I⁽¹⁾, I⁽²⁾) of a state (static without ``vel``, ``acc``)."""
        d, C = self.dofs, self.C
        if acc is None:
            out = u[d] @ C[:, 0:2]
        else:
            out = u[d] @ C[:, 2:4] + vel[d] @ C[:, 4:6] + acc[d] @ C[:, 6:8]
        if not np.all(np.isfinite(out)):
            raise ValueError(f"the interaction integral at tip ({self.tip[0]:.6g}, "
                             f"{self.tip[1]:.6g}) is not finite: the state has non-finite "
                             f"values")
        return out


def counted_points(dom: Domain, x: ndarray, w: ndarray, xl: ndarray | None = None,
                   qv: ndarray | None = None) -> ndarray:
    """Indices of the points (2, n) with weights w (n,) that the integral
    over ``dom`` counts: q ≠ 0, w ≠ 0 (not padding) and not exactly at the
    tip (the integrand's singularity is integrable; no rule used here puts
    weight there). ``xl``, ``qv``: the local coordinates and q, if known."""
    xl = dom.local(x) if xl is None else xl
    qv = dom.q(xl)[0] if qv is None else qv
    return np.nonzero((qv != 0) & (w != 0) & (np.hypot(xl[0], xl[1]) > 1e-12 * dom.d))[0]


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
        sel = counted_points(dom, x, w, xl, qv)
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

    def integrals(self, smp: Samples, selected: bool = False) -> ndarray:
        """(I⁽¹⁾, I⁽²⁾) of the fields ``smp`` at the points the geometry was
        made for, or (``selected``) at those it counts
        (:func:`~.interaction.interaction_integrals`)."""
        out = self.integrands(smp, selected) @ self.w
        if not np.all(np.isfinite(out)):
            raise ValueError(f"the interaction integral at tip ({self.tip[0]:.6g}, "
                             f"{self.tip[1]:.6g}) is not finite: the state has non-finite "
                             f"values")
        return out

    def coefficients(self, D: ndarray) -> ndarray:
        """∂(I⁽¹⁾, I⁽²⁾)/∂(the fields at the points it counts), (6n, 8):
        rows field-major as :meth:`DomainPoints.operator` (u_x, u_y and ∇u
        of a DOF vector at each point), column pairs: through u in a static
        state, through u, u̇ and ü in a dynamic one (the integrand is linear
        in each; a running tip's ρ ü^a·u_,1 makes the two u pairs differ).
        D (n, 3, 3): the stiffness at each point (σ of a unit ∇u)."""
        n = self.w.size
        z2, z22, z3 = np.zeros((2, n)), np.zeros((2, 2, n)), np.zeros((3, n))
        out = np.zeros((6, n, 8))
        for f in range(6):
            unit2, unit22 = z2.copy(), z22.copy()
            probes = []
            if f < 2:
                unit2[f] = 1.0
                probes += [(4, Samples(None, None, z22, z3, None, unit2, z22, z2)),
                           (6, Samples(None, None, z22, z3, None, z2, z22, unit2))]
            else:
                unit22[(f - 2) // 2, (f - 2) % 2] = 1.0
                eps = np.array([unit22[0, 0], unit22[1, 1], unit22[0, 1] + unit22[1, 0]])
                sig = np.einsum("nij,jn->in", D, eps)
                probes += [(0, Samples(None, None, unit22, sig, None)),
                           (2, Samples(None, None, unit22, sig, None, z2, z22, z2)),
                           (4, Samples(None, None, z22, z3, None, z2, unit22, z2))]
            for col, smp in probes:
                out[f, :, col:col + 2] = (self.integrands(smp, selected=True) * self.w).T
        return out.reshape(6 * n, 8)

    def integrands(self, smp: Samples, selected: bool = False) -> ndarray:
        """The integrands of (I⁽¹⁾, I⁽²⁾) at the points, (2, n)
        (:meth:`integrals` without the weights)."""
        Q, speed, rho = self.rotation, self.speed, self.material.rho
        if not selected:
            smp = smp.take(self.sel)
        qv, dq = self.qv, self.dq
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
            out.append(integrand)
        return np.array(out)
