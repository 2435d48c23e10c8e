"""The MLS kernel for any basis kind: m×m moment matrices per point.

Used for the enriched bases ("sqrt-r", "fleming"; the linear basis has its
own kernel, :mod:`skfem_efg.mls.linear`). Per point: the weights and basis
rows p̂_I of the group's candidates, A = Σ w p̂ p̂ᵀ and A_,k, the
Gauss–Jordan inverse with a 1-norm condition estimate, then
φ_I = γᵀ p̂_I w_I, γ = A⁻¹ p̂(x), γ_,k = A⁻¹(p̂_,k − A_,k γ),
φ_I,k = γ_,kᵀ p̂_I w_I + γᵀ p̂_I w_I,k. Serial (``nogil``), run in parts
on Python threads (:func:`skfem_efg.threads.run_parts`) like the linear
kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray

from ..threads import nparts, run_parts
from .codes import AT_TIP, OK, PIVOT_TOL, SINGULAR
from .polynomials import basis_gradient, fill_basis, fill_linear
from .weights import scaled_weight, weight


@njit(cache=True)
def invert(A: ndarray, Ainv: ndarray, m: int, work: ndarray) -> float:
    """Gauss–Jordan inverse of A[:m, :m] with partial pivoting into Ainv
    (work: scratch of shape (m, 2m)).

    Returns the 1-norm condition estimate ‖A‖₁‖A⁻¹‖₁ (inf if singular)."""
    anorm = 0.0
    for j in range(m):
        s = 0.0
        for i in range(m):
            s += abs(A[i, j])
        anorm = max(anorm, s)
    for i in range(m):
        for j in range(m):
            work[i, j] = A[i, j]
            work[i, m + j] = 1.0 if i == j else 0.0
    for c in range(m):
        p = c
        best = abs(work[c, c])
        for i in range(c + 1, m):
            if abs(work[i, c]) > best:
                best = abs(work[i, c])
                p = i
        if best <= PIVOT_TOL * anorm or not np.isfinite(best):
            return np.inf
        if p != c:
            for j in range(2 * m):
                t = work[c, j]
                work[c, j] = work[p, j]
                work[p, j] = t
        piv = 1.0 / work[c, c]
        for j in range(2 * m):
            work[c, j] *= piv
        for i in range(m):
            if i != c:
                f = work[i, c]
                if f != 0.0:
                    for j in range(2 * m):
                        work[i, j] -= f * work[c, j]
    inorm = 0.0
    for j in range(m):
        s = 0.0
        for i in range(m):
            Ainv[i, j] = work[i, m + j]
            s += abs(Ainv[i, j])
        inorm = max(inorm, s)
    return anorm * inorm


@njit(cache=True, inline="always")
def _moments(px, py, rho, nodes, supp, nbr, ng_row, wkind, bkind, m, tip, mask, r, phi, dphx,
             dphy, c, q, P, A, Ax, Ay, p0, E, reuse):
    """Weights of the candidates at (px, py) into phi, dphx, dphy (slot k,
    point q of group c), their basis rows into P and the upper triangles of
    A, A_,x, A_,y; p0 = p̂(x). With ``reuse`` (the point has the tip the
    group's first point has) a candidate's enriched terms (columns 3…m − 1
    of its row, which depend on the node and the tip only) are read from
    row k of E (nmax, m) if an earlier point put them there (E[k, 0] = 1),
    else computed and put there. Returns the count of positive weights."""
    for a_ in range(m):
        for b_ in range(m):
            A[a_, b_] = 0.0
            Ax[a_, b_] = 0.0
            Ay[a_, b_] = 0.0
    fill_basis(px, py, px, py, rho, bkind, tip, p0)
    seen = 0
    for k in range(ng_row):
        i = nbr[k]
        w, wx, wy = weight(px - nodes[i, 0], py - nodes[i, 1], supp[i, 0], supp[i, 1], wkind)
        if r >= 0:
            f = mask[0, r, k, q]
            if f == 0.0:
                w = 0.0
                wx = 0.0
                wy = 0.0
            elif f != 1.0 or mask[1, r, k, q] != 0.0 or mask[2, r, k, q] != 0.0:
                w, wx, wy = scaled_weight(px - nodes[i, 0], py - nodes[i, 1], 1.0 / supp[i, 0],
                                          1.0 / supp[i, 1], wkind, f, mask[1, r, k, q],
                                          mask[2, r, k, q])
        phi[c, k, q] = w
        dphx[c, k, q] = wx
        dphy[c, k, q] = wy
        if w == 0.0 and wx == 0.0 and wy == 0.0:
            continue
        if w > 0.0:
            seen += 1
        if reuse and E[k, 0] == 1.0:  # the values fill_basis gives
            fill_linear(nodes[i, 0], nodes[i, 1], px, py, rho, P[k])
            for a_ in range(3, m):
                P[k, a_] = E[k, a_]
        else:
            fill_basis(nodes[i, 0], nodes[i, 1], px, py, rho, bkind, tip, P[k])
            if reuse:
                for a_ in range(3, m):
                    E[k, a_] = P[k, a_]
                E[k, 0] = 1.0
        for a_ in range(3, m):  # subtract the value at x̄: p̂(x̄) = e₀
            P[k, a_] -= p0[a_]
        for a_ in range(m):
            pa = P[k, a_]
            for b_ in range(a_, m):
                pp = pa * P[k, b_]
                A[a_, b_] += w * pp
                Ax[a_, b_] += wx * pp
                Ay[a_, b_] += wy * pp
    return seen


@njit(cache=True, inline="always")
def _gamma(m, Ainv, Ax, Ay, gx, gy, gam, gamx, gamy, p0, A):
    """γ = first column of A⁻¹ and γ_,k = A⁻¹(p̂_,k − A_,k γ) (p0 and the
    first row of A are scratch)."""
    for a_ in range(m):
        gam[a_] = Ainv[a_, 0]
    for a_ in range(m):
        rx = gx[a_]
        ry = gy[a_]
        for b_ in range(m):
            rx -= Ax[a_, b_] * gam[b_]
            ry -= Ay[a_, b_] * gam[b_]
        p0[a_] = rx  # reuse as scratch
        A[0, a_] = ry
    for a_ in range(m):
        sx = 0.0
        sy = 0.0
        for b_ in range(m):
            sx += Ainv[a_, b_] * p0[b_]
            sy += Ainv[a_, b_] * A[0, b_]
        gamx[a_] = sx
        gamy[a_] = sy


@njit(cache=True, inline="always")
def _functions(ng_row, m, P, gam, gamx, gamy, phi, dphx, dphy, c, q):
    """φ_I = γᵀp̂_I w_I and its gradient in place of the weights."""
    for k in range(ng_row):
        w = phi[c, k, q]
        wx = dphx[c, k, q]
        wy = dphy[c, k, q]
        if w == 0.0 and wx == 0.0 and wy == 0.0:
            continue
        gp = 0.0
        gpx = 0.0
        gpy = 0.0
        for a_ in range(m):
            gp += gam[a_] * P[k, a_]
            gpx += gamx[a_] * P[k, a_]
            gpy += gamy[a_] * P[k, a_]
        phi[c, k, q] = gp * w
        dphx[c, k, q] = gpx * w + gp * wx
        dphy[c, k, q] = gpy * w + gp * wy


@njit(cache=True)
def general_point(px: float, py: float, rho: float, nodes: ndarray, supp: ndarray,
                  nbr: ndarray, ng_row: int, wkind: int, bkind: int, m: int, tip: ndarray,
                  mask: ndarray, r: int, phi: ndarray, dphx: ndarray, dphy: ndarray, c: int,
                  q: int, P: ndarray, A: ndarray, Ax: ndarray, Ay: ndarray, Ainv: ndarray,
                  p0: ndarray, gx: ndarray, gy: ndarray, gam: ndarray, gamx: ndarray,
                  gamy: ndarray, work: ndarray, E: ndarray,
                  reuse: bool) -> tuple[float, int, int]:
    """MLS at point q of group c for any basis kind (m terms), written into
    phi, dphx, dphy; returns (condition estimate, count of positive
    weights, status). The arrays from P on are scratch of the group (E
    and ``reuse``: the candidates' enriched terms, see :func:`_moments`)."""
    seen = _moments(px, py, rho, nodes, supp, nbr, ng_row, wkind, bkind, m, tip, mask, r, phi,
                    dphx, dphy, c, q, P, A, Ax, Ay, p0, E, reuse)
    for a_ in range(m):
        for b_ in range(a_):
            A[a_, b_] = A[b_, a_]
            Ax[a_, b_] = Ax[b_, a_]
            Ay[a_, b_] = Ay[b_, a_]
    cond = invert(A, Ainv, m, work)
    if not np.isfinite(cond) or seen < m:
        return np.inf, seen, SINGULAR
    if not basis_gradient(px, py, rho, bkind, tip, gx, gy):
        return cond, seen, AT_TIP
    _gamma(m, Ainv, Ax, Ay, gx, gy, gam, gamx, gamy, p0, A)
    _functions(ng_row, m, P, gam, gamx, gamy, phi, dphx, dphy, c, q)
    return cond, seen, OK


@njit(cache=True, nogil=True)
def _general_part(p, n, xq, nodes, supp, nbr, nnb, rho, wkind, bkind, m, tips, mask, mask_row,
                  phi, dphx, dphy, cond, seen, status):
    """Groups p, p + n, p + 2n, … (part p of n, the parts run at once on n
    threads), the scratch arrays allocated once a part."""
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    P = np.empty((nmax, m))
    A = np.empty((m, m))
    Ax = np.empty((m, m))
    Ay = np.empty((m, m))
    Ainv = np.empty((m, m))
    p0 = np.empty(m)
    gx = np.empty(m)
    gy = np.empty(m)
    gam = np.empty(m)
    gamx = np.empty(m)
    gamy = np.empty(m)
    work = np.empty((m, 2 * m))
    E = np.empty((nmax, m))
    ntip = tips.shape[2]
    for c in range(p, ng, n):
        E[:, 0] = 0.0  # no enriched terms of the group's candidates yet
        row = nbr[c]
        for q in range(nq):
            reuse = bkind != 0
            for t in range(ntip):
                reuse = reuse and tips[c, q, t] == tips[c, 0, t]
            for k in range(nmax):
                phi[c, k, q] = 0.0
                dphx[c, k, q] = 0.0
                dphy[c, k, q] = 0.0
            cn, sn, st = general_point(xq[c, q, 0], xq[c, q, 1], rho[c], nodes, supp, row,
                                       nnb[c], wkind, bkind, m, tips[c, q], mask, mask_row[c],
                                       phi, dphx, dphy, c, q, P, A, Ax, Ay, Ainv, p0, gx, gy,
                                       gam, gamx, gamy, work, E, reuse)
            if st != OK:
                for k in range(nmax):
                    phi[c, k, q] = 0.0
                    dphx[c, k, q] = 0.0
                    dphy[c, k, q] = 0.0
            cond[c, q] = cn
            seen[c, q] = sn
            status[c, q] = st


def shape_general(xq: ndarray, nodes: ndarray, supp: ndarray, nbr: ndarray, nnb: ndarray,
                  rho: ndarray, wkind: int, bkind: int, m: int, tips: ndarray, mask: ndarray,
                  mask_row: ndarray, phi: ndarray, dphx: ndarray, dphy: ndarray,
                  cond: ndarray, seen: ndarray, status: ndarray) -> None:
    """MLS functions of groups of points for any basis kind, written into
    phi, dphx, dphy (ng, nmax, nq), cond, seen and status (ng, nq)
    (arguments as :func:`skfem_efg.mls.shape_functions`), in parts on
    numba's thread count (:func:`skfem_efg.threads.run_parts`); points that
    fail get zero functions."""
    run_parts(nparts(), _general_part, xq, nodes, supp, nbr, nnb, rho, wkind, bkind, m, tips,
              mask, mask_row, phi, dphx, dphy, cond, seen, status)
