"""Static interaction integral → K_I, K_II (REFERENCES §6; S3.49–S3.57).

Domain form on the seed's crack-aligned square of side 2d (S3.9.2),

    I = ∫_A [σ_ij u^a_i,1 + σ^a_ij u_i,1 − σ_kl ε^a_kl δ_1j] q_,j dA,

in the crack-tip frame, with q = 1 at the tip falling linearly to 0 on the
square's sides, evaluated at the same Gauss points as the stiffness. With
unit auxiliary Williams fields K_I = E' I⁽¹⁾/2, K_II = E' I⁽²⁾/2. For a
short last segment (a_s < d) the square is shifted back so that 95 % of
the segment lies inside.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy import ndarray

from .fields import williams_gradient, williams_stress


@dataclass
class Domain:
    """The square: tip (2,), crack direction angle (rad), half side d,
    centre offset c₁ along the crack (0 when centred on the tip)."""

    tip: ndarray
    angle: float
    d: float
    c1: float = 0.0

    @property
    def rotation(self) -> ndarray:
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.array([[c, s], [-s, c]])

    def local(self, x: ndarray) -> ndarray:
        """Crack-tip coordinates of points x (2, n)."""
        return self.rotation @ (x - self.tip[:, None])

    def corners(self) -> ndarray:
        """(2, 8) corners and edge midpoints of the square, global."""
        d, c1 = self.d, self.c1
        loc = np.array([[c1 - d, c1, c1 + d, c1 + d, c1 + d, c1, c1 - d, c1 - d],
                        [-d, -d, -d, 0, d, d, d, 0]])
        return self.tip[:, None] + self.rotation.T @ loc

    plateau: float = 0.0
    smooth: bool = True

    def q(self, xl: ndarray):
        """q and ∇q (local) at local points (2, n): q = q₁(x₁) q₂(x₂), 1 on
        an inner box around the tip (``plateau`` of the way to each side),
        falling to 0 on the sides by a C¹ smoothstep (``smooth``) or
        linearly. ∇q vanishes near the singular tip, and the smooth fall
        keeps the quadrature error small in cells the square's kinks cut."""
        d, c1, f = self.d, self.c1, self.plateau
        lo, hi = c1 - d, c1 + d  # tip at x₁ = 0, lo < 0 < hi
        x1, x2 = xl

        def fall(t, width):
            """(g, dg/dt) for t = distance past the plateau, g from 1 to 0."""
            s = np.clip(t / width, 0.0, 1.0)
            if self.smooth:
                return 1 - 3 * s**2 + 2 * s**3, np.where((s > 0) & (s < 1),
                                                        (-6 * s + 6 * s**2) / width, 0.0)
            return 1 - s, np.where((s > 0) & (s < 1), -1.0 / width, 0.0)

        il, ir = f * lo, f * hi
        gl, dgl = fall(il - x1, il - lo)
        gr, dgr = fall(x1 - ir, hi - ir)
        q1 = np.where(x1 < il, gl, gr)
        dq1 = np.where(x1 < il, -dgl, dgr)
        g2, dg2 = fall(np.abs(x2) - f * d, d - f * d)
        q2 = g2
        dq2 = np.sign(x2) * dg2
        inside = (x1 > lo) & (x1 < hi) & (np.abs(x2) < d)
        q1, q2 = np.where(inside, q1, 0.0), np.where(inside, q2, 0.0)
        dq = np.array([np.where(inside, dq1 * q2, 0.0), np.where(inside, q1 * dq2, 0.0)])
        return q1 * q2, dq


def domain_for(crack, which: str, d: float) -> Domain:
    """The seed's square for the tip at ``which`` end ("start" or "end")."""
    p = crack.points
    tip, prev = (p[-1], p[-2]) if which == "end" else (p[0], p[1])
    e = tip - prev
    a_s = float(np.hypot(*e))
    c1 = 0.0 if a_s >= d else d - 0.95 * a_s
    return Domain(np.array(tip, dtype=float), float(np.arctan2(e[1], e[0])), float(d), c1)


def interaction_integrals(dom: Domain, x: ndarray, w: ndarray, grad: ndarray, sigma: ndarray,
                          mu: ndarray, kappa: ndarray) -> ndarray:
    """(I⁽¹⁾, I⁽²⁾) for unit auxiliary K_I and K_II from quadrature samples:
    points x (2, n), weights w (n,), ∇u (2, 2, n) and Voigt σ (3, n) in
    global axes, μ and κ per point."""
    Q = dom.rotation
    xl = dom.local(x)
    qv, dq = dom.q(xl)
    sel = (dq[0] != 0) | (dq[1] != 0)
    if not sel.any():
        return np.zeros(2)
    xl, dq, w = xl[:, sel], dq[:, sel], w[sel]
    G = np.einsum("ia,abn,jb->ijn", Q, grad[:, :, sel], Q)  # ∇u in the tip frame
    S = np.array([[sigma[0, sel], sigma[2, sel]], [sigma[2, sel], sigma[1, sel]]])
    S = np.einsum("ia,abn,jb->ijn", Q, S, Q)
    r = np.hypot(xl[0], xl[1])
    th = np.arctan2(xl[1], xl[0])
    out = []
    for KI, KII in ((1.0, 0.0), (0.0, 1.0)):
        Ga = williams_gradient(r, th, KI, KII, mu[sel], kappa[sel])
        sa = williams_stress(r, th, KI, KII)
        Sa = np.array([[sa[0], sa[2]], [sa[2], sa[1]]])
        Ea = 0.5 * (Ga + Ga.transpose(1, 0, 2))
        W = np.einsum("kln,kln->n", S, Ea)  # σ : ε^a (= σ^a : ε)
        integrand = (np.einsum("ijn,in,jn->n", S, Ga[:, 0], dq)
                     + np.einsum("ijn,in,jn->n", Sa, G[:, 0], dq) - W * dq[0])
        out.append(float(np.sum(integrand * w)))
    return np.array(out)


def _samples(model, u: ndarray):
    """Quadrature points, weights, ∇u, σ, μ, κ over all parts of a model."""
    xs, ws, gs, ss, mus, ks = [], [], [], [], [], []
    parts = [b for b in (model.efg, getattr(model, "efg_cut", None), model.interface)
             if b is not None]
    if model.fe is not None:
        parts.append(model.fe)
    for basis in parts:
        cells = basis.tind if basis.tind is not None else np.arange(model.mesh.nelements)
        g = basis.interpolate(u).grad  # (2, 2, ng, nq)
        nq = g.shape[-1]
        x = np.asarray(basis.global_coordinates()).reshape(2, -1)
        grad = g.reshape(2, 2, -1)
        eps = np.array([grad[0, 0], grad[1, 1], grad[0, 1] + grad[1, 0]])
        D = np.array([m.D for m in model.materials])[model.cell_material[cells]]
        D = np.repeat(D, nq, axis=0)
        xs.append(x)
        ws.append(basis.dx.reshape(-1))  # per unit thickness, like J
        gs.append(grad)
        ss.append(np.einsum("nij,jn->in", D, eps))
        mat_idx = np.repeat(model.cell_material[cells], nq)
        mus.append(np.array([m.mu for m in model.materials])[mat_idx])
        ks.append(np.array([m.kappa for m in model.materials])[mat_idx])
    return (np.concatenate(xs, axis=1), np.concatenate(ws), np.concatenate(gs, axis=2),
            np.concatenate(ss, axis=1), np.concatenate(mus), np.concatenate(ks))


def stress_intensity(model, u: ndarray, crack, which: str = "end", d: float | None = None,
                     others=()) -> tuple[float, float]:
    """(K_I, K_II) at one tip of ``crack`` from the static interaction
    integral on the seed's square of half side d (default 1.5 × the nodal
    spacing at the tip). ValueError when the square leaves the body, enters
    a cavity or reaches another crack (``others``)."""
    if which not in ("start", "end"):
        raise ValueError(f"which must be 'start' or 'end', got {which!r}")
    if which == "end" and crack.tips not in ("end", "both") or \
            which == "start" and crack.tips not in ("start", "both"):
        raise ValueError(f"crack {crack.name!r} has no tip at its {which}")
    if d is None:
        tip = crack.points[-1] if which == "end" else crack.points[0]
        p = model.mesh.p
        k = np.argmin(np.hypot(p[0] - tip[0], p[1] - tip[1]))
        from ..bases.nodes import nodal_spacing

        d = 1.5 * float(nodal_spacing(model.mesh)[:, k].max())
    if not (np.isfinite(d) and d > 0):
        raise ValueError(f"domain half side d must be positive, got {d}")
    dom = domain_for(crack, which, d)
    from ..partition import find_cells

    corners = dom.corners()
    outside = find_cells(model.mesh, corners) < 0
    if outside.any():
        raise ValueError(f"the J-domain of crack {crack.name!r} (d = {d:.4g}) leaves the body "
                         f"near ({corners[0, outside][0]:.4g}, {corners[1, outside][0]:.4g}); "
                         f"use a smaller d")
    disc = getattr(model, "discontinuities", None)
    if disc is not None and disc.cavities and disc.inside_cavity(corners).any():
        raise ValueError(f"the J-domain of crack {crack.name!r} enters a cavity; use a "
                         f"smaller d")
    for other in others:
        if other is crack:
            continue
        xl = dom.local(other.points.T)
        seg = np.linspace(0, 1, 65)
        pts = (xl[:, :-1, None] + (xl[:, 1:, None] - xl[:, :-1, None]) * seg).reshape(2, -1)
        if ((pts[0] > dom.c1 - d) & (pts[0] < dom.c1 + d) & (np.abs(pts[1]) < d)).any():
            raise ValueError(f"the J-domain of crack {crack.name!r} reaches crack "
                             f"{other.name!r}; use a smaller d")
    x, w, g, s, mu, kappa = _samples(model, u)
    I1, I2 = interaction_integrals(dom, x, w, g, s, mu, kappa)
    mats = model.materials
    Ep = mats[model.cell_material[find_cells(model.mesh, dom.tip[:, None])[0]]].E_prime
    return 0.5 * Ep * I1, 0.5 * Ep * I2
