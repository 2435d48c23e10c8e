"""MLS weight functions of a node: cubic and quartic splines, tensor or
circular supports (S2.5–S2.12), and the diffraction-stretched weight.

Offsets are dx = x − x_I, dy = y − y_I; supports are half-widths (s_x,
s_y), or their inverses for the branch-free kernels of the linear basis.
Weight kinds are :data:`skfem_efg.mls.codes.WEIGHTS`: 0 cubic tensor,
1 quartic tensor, 2 cubic circle, 3 quartic circle. Every function returns
the weight with its gradient (w, ∂w/∂x, ∂w/∂y) unless it says otherwise.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .codes import FASTMATH


@njit(cache=True, inline="always")
def spline(r: float, quartic: bool) -> tuple[float, float]:
    """1D weight and dw/dr at r >= 0 (cubic spline S2.6 or quartic), in
    factored forms that vanish exactly at r = 1:
    cubic 4/3 − 4r + 4r² − 4/3 r³ = 4/3 (1 − r)³ on (½, 1],
    quartic 1 − 6r² + 8r³ − 3r⁴ = (1 − r)³ (1 + 3r)."""
    if r >= 1.0:
        return 0.0, 0.0
    s = 1.0 - r
    if quartic:
        return s * s * s * (1.0 + 3.0 * r), -12.0 * r * s * s
    if r <= 0.5:
        return 2.0 / 3.0 - 4.0 * r * r + 4.0 * r * r * r, -8.0 * r + 12.0 * r * r
    return (4.0 / 3.0) * s * s * s, -4.0 * s * s


@njit(cache=True, inline="always")
def spline_over_r(r: float, quartic: bool) -> float:
    """(dw/dr)/r, finite at r = 0 (for circular weights)."""
    if r >= 1.0:
        return 0.0
    if quartic:
        return -12.0 * (1.0 - r) * (1.0 - r)
    if r <= 0.5:
        return -8.0 + 12.0 * r
    return -4.0 * (1.0 - r) * (1.0 - r) / r


@njit(cache=True, inline="always")
def weight(dx: float, dy: float, sx: float, sy: float,
           wkind: int) -> tuple[float, float, float]:
    """Weight of a node seen from dx = x − x_I, dy = y − y_I: (w, w_x, w_y)."""
    quartic = wkind == 1 or wkind == 3
    if wkind <= 1:
        ax = abs(dx)
        ay = abs(dy)
        if ax >= sx or ay >= sy:
            return 0.0, 0.0, 0.0
        wx, dwx = spline(ax / sx, quartic)
        wy, dwy = spline(ay / sy, quartic)
        gx = dwx / sx if dx >= 0.0 else -dwx / sx
        gy = dwy / sy if dy >= 0.0 else -dwy / sy
        return wx * wy, gx * wy, wx * gy
    d2 = dx * dx + dy * dy
    if d2 >= sx * sx:
        return 0.0, 0.0, 0.0
    r = np.sqrt(d2) / sx
    w, _ = spline(r, quartic)
    c = spline_over_r(r, quartic) / (sx * sx)
    return w, c * dx, c * dy


@njit(cache=True, inline="always", fastmath=FASTMATH)
def spline_branchless(r: float, quartic: bool) -> tuple[float, float]:
    """spline for r in [0, 1] without data-dependent branches; exactly
    zero at r = 1."""
    s = 1.0 - r
    s2 = s * s
    if quartic:
        return s2 * s * (1.0 + 3.0 * r), -12.0 * r * s2
    inner = r <= 0.5
    r2 = r * r
    w1 = 2.0 / 3.0 - 4.0 * r2 + 4.0 * r2 * r
    d1 = -8.0 * r + 12.0 * r2
    w2 = (4.0 / 3.0) * s2 * s
    d2 = -4.0 * s2
    return (w1 if inner else w2), (d1 if inner else d2)


@njit(cache=True, inline="always", fastmath=FASTMATH)
def weight_fast(dx: float, dy: float, isx: float, isy: float,
                wkind: int) -> tuple[float, float, float]:
    """weight from inverse supports, branch-free in the data."""
    quartic = wkind == 1 or wkind == 3
    if wkind <= 1:
        rx = min(abs(dx) * isx, 1.0)
        ry = min(abs(dy) * isy, 1.0)
        wx, dwx = spline_branchless(rx, quartic)
        wy, dwy = spline_branchless(ry, quartic)
        gx = np.copysign(isx, dx) * dwx
        gy = np.copysign(isy, dy) * dwy
        return wx * wy, gx * wy, wx * gy
    r = min(np.sqrt(dx * dx + dy * dy) * isx, 1.0)
    w, dw = spline_branchless(r, quartic)
    c = dw / max(r, 1e-300) * isx * isx
    if r <= 0.0:
        c = (-12.0 if quartic else -8.0) * isx * isx
    return w, c * dx, c * dy


@njit(cache=True, inline="always")
def scaled_weight(dx: float, dy: float, isx: float, isy: float, wkind: int, f: float,
                  fx: float, fy: float) -> tuple[float, float, float]:
    """Weight at the offset stretched by the factor f(x) (≥ 1; the
    diffraction method): w(f·dx, f·dy) and its gradient by the chain rule,
    fx, fy = ∂f/∂x, ∂f/∂y."""
    w, gx, gy = weight_fast(f * dx, f * dy, isx, isy, wkind)
    return (w, gx * (f + dx * fx) + gy * (dy * fx), gx * (dx * fy) + gy * (f + dy * fy))


@njit(cache=True)
def covers(dx: float, dy: float, sx: float, sy: float, wkind: int) -> bool:
    """The offset (dx, dy) lies inside the support half-widths (sx, sy)."""
    if wkind <= 1:
        return abs(dx) < sx and abs(dy) < sy
    return dx * dx + dy * dy < sx * sx
