"""The production MLS kernel of the linear basis [1, x, y].

Specialised with scalars: per point, the 3×3 moment matrix A and its
derivatives A_,x, A_,y are 18 sums over the group's candidates, A is
inverted by cofactors, and singularity is judged on its Cholesky pivots.
Candidates are gathered per group so the neighbour loops are contiguous
and vectorise (fast-math reassociation, see
:data:`skfem_efg.mls.codes.FASTMATH`). The helpers are inlined into the
kernel, so the compiled code is one loop nest. The kernel is serial
(``nogil``) and runs in parts on Python threads
(:func:`skfem_efg.threads.run_parts`): numba's parallel loop round the
same body compiled in about three times as long on a fresh install
(docs/benchmarks.md, cold start).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray

from ..threads import nparts, run_parts
from .codes import FASTMATH, PIVOT_TOL
from .weights import scaled_weight, weight_fast

_INLINE = {"cache": True, "inline": "always", "fastmath": FASTMATH}


@njit(**_INLINE)
def _gather(nodes, supp, nbr, c, n, CX, CY, ISX, ISY):
    """Coordinates and inverse supports of group c's n candidates."""
    for k in range(n):
        i = nbr[c, k]
        CX[k] = nodes[i, 0]
        CY[k] = nodes[i, 1]
        ISX[k] = 1.0 / supp[i, 0]
        ISY[k] = 1.0 / supp[i, 1]


@njit(**_INLINE)
def _zero(phi, dphx, dphy, c, k0, k1, q0, q1):
    """Zero functions of slots k0..k1 at points q0..q1 of group c."""
    for k in range(k0, k1):
        for q in range(q0, q1):
            phi[c, k, q] = 0.0
            dphx[c, k, q] = 0.0
            dphy[c, k, q] = 0.0


@njit(**_INLINE)
def _point_weights(px, py, CX, CY, ISX, ISY, wkind, ir, n, W, WX, WY, AA, BB):
    """Weights (W, WX, WY) of the candidates at (px, py) and their scaled
    basis offsets (AA, BB) = −(x − x_I)/rho."""
    for k in range(n):
        dx = px - CX[k]
        dy = py - CY[k]
        w, wx, wy = weight_fast(dx, dy, ISX[k], ISY[k], wkind)
        W[k] = w
        WX[k] = wx
        WY[k] = wy
        AA[k] = -dx * ir
        BB[k] = -dy * ir


@njit(**_INLINE)
def _apply_factors(mask, r, q, px, py, CX, CY, ISX, ISY, wkind, n, W, WX, WY):
    """The weight factors of row r of ``mask`` at point q: hide (f = 0) or
    stretch (f ≠ 1 or a gradient) the candidates' weights."""
    for k in range(n):
        f = mask[0, r, k, q]
        fx = mask[1, r, k, q]
        fy = mask[2, r, k, q]
        if f == 0.0:
            W[k] = 0.0
            WX[k] = 0.0
            WY[k] = 0.0
        elif f != 1.0 or fx != 0.0 or fy != 0.0:
            W[k], WX[k], WY[k] = scaled_weight(px - CX[k], py - CY[k], ISX[k], ISY[k], wkind,
                                               f, fx, fy)


@njit(**_INLINE)
def _moments(W, WX, WY, AA, BB, n, M):
    """The moment sums of A, A_,x, A_,y into M (18,): (1, a, b, aa, ab, bb)
    weighted by w, then w_,x, then w_,y; returns the count of positive
    weights."""
    s0 = sa = sb = saa = sab = sbb = 0.0
    x0 = xa = xb = xaa = xab = xbb = 0.0
    y0 = ya = yb = yaa = yab = ybb = 0.0
    cnt = 0
    for k in range(n):
        w = W[k]
        wx = WX[k]
        wy = WY[k]
        a = AA[k]
        b = BB[k]
        cnt += w > 0.0
        wa = w * a
        wb = w * b
        s0 += w
        sa += wa
        sb += wb
        saa += wa * a
        sab += wa * b
        sbb += wb * b
        wa = wx * a
        wb = wx * b
        x0 += wx
        xa += wa
        xb += wb
        xaa += wa * a
        xab += wa * b
        xbb += wb * b
        wa = wy * a
        wb = wy * b
        y0 += wy
        ya += wa
        yb += wb
        yaa += wa * a
        yab += wa * b
        ybb += wb * b
    M[0], M[1], M[2], M[3], M[4], M[5] = s0, sa, sb, saa, sab, sbb
    M[6], M[7], M[8], M[9], M[10], M[11] = x0, xa, xb, xaa, xab, xbb
    M[12], M[13], M[14], M[15], M[16], M[17] = y0, ya, yb, yaa, yab, ybb
    return cnt


@njit(**_INLINE)
def _pivot_ratio(cnt, s0, sa, sb, saa, sab, sbb):
    """Smallest over largest Cholesky pivot of A (0 with fewer than 3
    positive weights): cofactors of a (nearly) rank-deficient matrix are
    round-off noise, so singularity is judged on the pivots."""
    ratio = 0.0
    if cnt >= 3 and s0 > 0.0:
        d1 = saa - sa * sa / s0
        if d1 > 0.0:
            e12 = sab - sa * sb / s0
            d2 = sbb - sb * sb / s0 - e12 * e12 / d1
            ratio = min(s0, d1, d2) / max(s0, saa, sbb)
    return ratio


@njit(**_INLINE)
def _write(phi, dphx, dphy, c, q, n, W, WX, WY, AA, BB, i00, i01, i02, i11, i12, i22, M, ir):
    """γ = A⁻¹ e₀, γ_,k = A⁻¹ (p̂_,k − A_,k γ) from the inverse's entries
    and the moments M; φ_I = γᵀp̂_I w_I and its gradient into the slots of
    group c at point q."""
    x0, xa, xb, xaa, xab, xbb = M[6], M[7], M[8], M[9], M[10], M[11]
    y0, ya, yb, yaa, yab, ybb = M[12], M[13], M[14], M[15], M[16], M[17]
    g0 = i00
    g1 = i01
    g2 = i02
    rx0 = -(x0 * g0 + xa * g1 + xb * g2)
    rx1 = ir - (xa * g0 + xaa * g1 + xab * g2)
    rx2 = -(xb * g0 + xab * g1 + xbb * g2)
    ry0 = -(y0 * g0 + ya * g1 + yb * g2)
    ry1 = -(ya * g0 + yaa * g1 + yab * g2)
    ry2 = ir - (yb * g0 + yab * g1 + ybb * g2)
    gx0 = i00 * rx0 + i01 * rx1 + i02 * rx2
    gx1 = i01 * rx0 + i11 * rx1 + i12 * rx2
    gx2 = i02 * rx0 + i12 * rx1 + i22 * rx2
    gy0 = i00 * ry0 + i01 * ry1 + i02 * ry2
    gy1 = i01 * ry0 + i11 * ry1 + i12 * ry2
    gy2 = i02 * ry0 + i12 * ry1 + i22 * ry2
    for k in range(n):
        w = W[k]
        a = AA[k]
        b = BB[k]
        gp = g0 + g1 * a + g2 * b
        phi[c, k, q] = gp * w
        dphx[c, k, q] = (gx0 + gx1 * a + gx2 * b) * w + gp * WX[k]
        dphy[c, k, q] = (gy0 + gy1 * a + gy2 * b) * w + gp * WY[k]


@njit(**_INLINE)
def _solve_point(phi, dphx, dphy, c, q, n, cnt, M, ir, W, WX, WY, AA, BB):
    """Invert A by cofactors and write the functions at point q of group c;
    returns the condition estimate (zero functions where A is singular)."""
    s0, sa, sb, saa, sab, sbb = M[0], M[1], M[2], M[3], M[4], M[5]
    c00 = saa * sbb - sab * sab
    c01 = sb * sab - sa * sbb
    c02 = sa * sab - sb * saa
    c11 = s0 * sbb - sb * sb
    c12 = sa * sb - s0 * sab
    c22 = s0 * saa - sa * sa
    det = s0 * c00 + sa * c01 + sb * c02
    anorm = max(abs(s0) + abs(sa) + abs(sb), abs(sa) + abs(saa) + abs(sab),
                abs(sb) + abs(sab) + abs(sbb))
    ratio = _pivot_ratio(cnt, s0, sa, sb, saa, sab, sbb)
    if not (ratio > PIVOT_TOL) or not np.isfinite(det):
        _zero(phi, dphx, dphy, c, 0, n, q, q + 1)
        return np.inf if ratio <= 0.0 or not np.isfinite(ratio) else 1.0 / ratio
    idet = 1.0 / det
    i00 = c00 * idet
    i01 = c01 * idet
    i02 = c02 * idet
    i11 = c11 * idet
    i12 = c12 * idet
    i22 = c22 * idet
    inorm = max(abs(i00) + abs(i01) + abs(i02), abs(i01) + abs(i11) + abs(i12),
                abs(i02) + abs(i12) + abs(i22))
    _write(phi, dphx, dphy, c, q, n, W, WX, WY, AA, BB, i00, i01, i02, i11, i12, i22, M, ir)
    return anorm * inorm


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
def _linear_part(p, n, xq, nodes, supp, nbr, nnb, rho, wkind, mask, mask_row, phi, dphx, dphy,
                 cond, seen):
    """Groups p, p + n, p + 2n, … (part p of n, the parts run at once on n
    threads), the helpers above inlined and the scratch arrays allocated
    once a part; NumPy's error model (a zero support or scale gives inf,
    which the caller refuses)."""
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    CX = np.empty(nmax)
    CY = np.empty(nmax)
    ISX = np.empty(nmax)
    ISY = np.empty(nmax)
    W = np.empty(nmax)
    WX = np.empty(nmax)
    WY = np.empty(nmax)
    AA = np.empty(nmax)
    BB = np.empty(nmax)
    M = np.empty(18)
    for c in range(p, ng, n):
        k = nnb[c]
        _gather(nodes, supp, nbr, c, k, CX, CY, ISX, ISY)
        _zero(phi, dphx, dphy, c, k, nmax, 0, nq)
        ir = 1.0 / rho[c]
        r = mask_row[c]
        for q in range(nq):
            px = xq[c, q, 0]
            py = xq[c, q, 1]
            _point_weights(px, py, CX, CY, ISX, ISY, wkind, ir, k, W, WX, WY, AA, BB)
            if r >= 0:
                _apply_factors(mask, r, q, px, py, CX, CY, ISX, ISY, wkind, k, W, WX, WY)
            cnt = _moments(W, WX, WY, AA, BB, k, M)
            seen[c, q] = cnt
            cond[c, q] = _solve_point(phi, dphx, dphy, c, q, k, cnt, M, ir, W, WX, WY, AA, BB)


def shape_linear(xq: ndarray, nodes: ndarray, supp: ndarray, nbr: ndarray, nnb: ndarray,
                 rho: ndarray, wkind: int, mask: ndarray, mask_row: ndarray, phi: ndarray,
                 dphx: ndarray, dphy: ndarray, cond: ndarray, seen: ndarray) -> None:
    """Linear-basis MLS functions of groups of points, written into phi,
    dphx, dphy (ng, nmax, nq), cond and seen (ng, nq) (arguments as
    :func:`skfem_efg.mls.shape_functions`, whose wrapper sets the status),
    in parts on numba's thread count (:func:`skfem_efg.threads.run_parts`)."""
    run_parts(nparts(), _linear_part, xq, nodes, supp, nbr, nnb, rho, wkind, mask, mask_row,
              phi, dphx, dphy, cond, seen)
