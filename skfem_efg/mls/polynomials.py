"""The MLS polynomial bases p̂(z) at a point x̄ and their gradients.

Kinds (:data:`skfem_efg.mls.codes.BASES`): 0 linear [1, x, y] (m = 3),
1 "sqrt-r" [1, x, y, √r] (m = 4, S2.59), 2 "fleming", the 7-term intrinsic
basis that spans the Williams near-tip field. The basis is shifted to x̄
and scaled by rho (p̂ = T p with a constant invertible T), so the moment
matrix stays O(1). ``tip`` is (x_t, y_t, α), the crack tip and angle,
optionally followed by the crack's path behind the tip (n, then n rows
(d_k, u_k, v_k, ψ_k): distance to the tip, tip-frame coordinates and
unwrapped angle of the k-th vertex behind it; see
:meth:`skfem_efg.bases.discontinuity.Discontinuities.tip_table`). With a
path of two or more segments θ is unwrapped into (ψ(r) − 2π, ψ(r)], ψ(r)
the angle of the crack point at distance r from the tip, so the branch cut
of the √r terms follows a kinked crack instead of the line of its last
segment.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray


@njit(cache=True)
def _path_flip(r, th, tip):
    """Whether θ = atan2 ∈ (−π, π] must move by an odd multiple of 2π into
    (ψ(r) − 2π, ψ(r)] (ψ: the crack's tip-frame angle at distance r from
    the tip along its path); the √r terms then change sign."""
    n = int(tip[3])
    if n < 2 or r <= tip[4]:  # on the last segment's reach: ψ = π, no shift
        return False
    psi = tip[4 + 4 * (n - 1) + 3]  # beyond the path: its last vertex
    for k in range(1, n):
        b = 4 + 4 * k
        if r <= tip[b]:
            a = b - 4
            au = tip[a + 1]
            av = tip[a + 2]
            bu = tip[b + 1] - au
            bv = tip[b + 2] - av
            bb = bu * bu + bv * bv
            ab = au * bu + av * bv
            disc = ab * ab - bb * (au * au + av * av - r * r)
            t = (-ab + np.sqrt(max(disc, 0.0))) / bb  # |a + t b| = r
            ang = np.arctan2(av + t * bv, au + t * bu) - tip[a + 3]
            psi = tip[a + 3] + ang - 2.0 * np.pi * np.round(ang / (2.0 * np.pi))
            break
    shift = np.floor((psi - th) / (2.0 * np.pi))
    return shift % 2.0 != 0.0


@njit(cache=True, inline="always")
def _fleming_terms(zx, zy, tx, ty, ca, sa, out, k0, tip):
    """The four √r terms at z in the crack frame (x₁ along the crack)."""
    ex = zx - tx
    ey = zy - ty
    x1 = ca * ex + sa * ey
    x2 = -sa * ex + ca * ey
    r = np.sqrt(x1 * x1 + x2 * x2)
    th = np.arctan2(x2, x1)
    sr = np.sqrt(r)
    if tip.shape[0] > 3 and _path_flip(r, th, tip):
        sr = -sr  # θ + 2π: cos θ/2 and sin θ/2 change sign
    c2 = np.cos(0.5 * th)
    s2 = np.sin(0.5 * th)
    st = np.sin(th)
    out[k0] = sr * c2
    out[k0 + 1] = sr * s2
    out[k0 + 2] = sr * s2 * st
    out[k0 + 3] = sr * c2 * st


@njit(cache=True, inline="always")
def fill_linear(zx: float, zy: float, x0: float, y0: float, rho: float, out: ndarray) -> None:
    """The linear terms of p̂(z), [1, (x − x̄)/rho, (y − ȳ)/rho], into out[:3]."""
    out[0] = 1.0
    out[1] = (zx - x0) / rho
    out[2] = (zy - y0) / rho


@njit(cache=True)
def fill_basis(zx: float, zy: float, x0: float, y0: float, rho: float, bkind: int,
               tip: ndarray, out: ndarray) -> None:
    """p̂(z) into out[:m] (without subtracting the value at x̄ for √r terms)."""
    fill_linear(zx, zy, x0, y0, rho, out)
    if bkind == 1:
        ex = zx - tip[0]
        ey = zy - tip[1]
        out[3] = np.sqrt(np.sqrt(ex * ex + ey * ey) / rho)
    elif bkind == 2:
        _fleming_terms(zx, zy, tip[0], tip[1], np.cos(tip[2]), np.sin(tip[2]), out, 3,
                       tip)
        s = 1.0 / np.sqrt(rho)
        for k in range(3, 7):
            out[k] *= s


@njit(cache=True)
def basis_gradient(x0: float, y0: float, rho: float, bkind: int, tip: ndarray, gx: ndarray,
                   gy: ndarray) -> bool:
    """∇p̂ at z = x̄ into gx[:m], gy[:m]; returns False at a crack tip."""
    gx[0] = 0.0
    gy[0] = 0.0
    gx[1] = 1.0 / rho
    gy[1] = 0.0
    gx[2] = 0.0
    gy[2] = 1.0 / rho
    if bkind == 0:
        return True
    ex = x0 - tip[0]
    ey = y0 - tip[1]
    r = np.sqrt(ex * ex + ey * ey)
    if r <= 1e-14 * rho:
        return False
    if bkind == 1:
        # d/dz sqrt(r/rho) = (z - tip) / (2 r^{3/2} sqrt(rho))
        c = 1.0 / (2.0 * r * np.sqrt(r) * np.sqrt(rho))
        gx[3] = c * ex
        gy[3] = c * ey
        return True
    ca = np.cos(tip[2])
    sa = np.sin(tip[2])
    x1 = ca * ex + sa * ey
    x2 = -sa * ex + ca * ey
    th = np.arctan2(x2, x1)
    sr = np.sqrt(r)
    c2 = np.cos(0.5 * th)
    s2 = np.sin(0.5 * th)
    ct = np.cos(th)
    st = np.sin(th)
    # g(θ) and g'(θ) of the four terms √r g(θ)
    g = (c2, s2, s2 * st, c2 * st)
    dg = (-0.5 * s2, 0.5 * c2, 0.5 * c2 * st + s2 * ct, -0.5 * s2 * st + c2 * ct)
    s = 1.0 / np.sqrt(rho)
    if tip.shape[0] > 3 and _path_flip(r, th, tip):
        s = -s  # θ + 2π: g and g' change sign
    for k in range(4):
        d1 = (ct * g[k] - 2.0 * st * dg[k]) / (2.0 * sr)  # ∂/∂x₁
        d2 = (st * g[k] + 2.0 * ct * dg[k]) / (2.0 * sr)  # ∂/∂x₂
        gx[3 + k] = s * (ca * d1 - sa * d2)
        gy[3 + k] = s * (sa * d1 + ca * d2)
    return True
