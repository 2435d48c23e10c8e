"""The explicit step kernel (numba): written once, compiled twice.

:func:`steps_kernel` is the Python body of a block of explicit steps;
:data:`steps_parallel` runs its ``prange`` loops on all threads,
:data:`steps_serial` on one (``prange`` is ``range`` there): for small
systems, where waking threads every step costs more than the product (and
a loaded machine makes every parallel region wait for a time slice). Both
are the same operations in the same order, so they give bit-identical
results.
"""

from __future__ import annotations

import types

import numpy as np
from numba import njit, prange
from numpy import ndarray

FASTMATH = {"reassoc", "contract"}
#: codes of the prescribed-motion kinds in the kernel
DISPLACEMENT, VELOCITY, ACCELERATION = 0, 1, 2


def steps_kernel(indptr: ndarray, indices: ndarray, data: ndarray, u: ndarray, v: ndarray,
                 a: ndarray, f: ndarray, minv: ndarray, dt: float, beta1: float, P: ndarray,
                 kind: ndarray, amp: ndarray, motion: ndarray, inc: ndarray, val: ndarray,
                 mP: ndarray, reactions: ndarray, ls: ndarray, fls: ndarray,
                 check_every: int, step0: int, out: ndarray, rows: ndarray,
                 contact: tuple) -> int:
    """``inc.shape[0]`` explicit Newmark steps in place; returns the steps
    done (fewer when u or v turned non-finite at a check).

    Each step: the predictor, the prescribed displacements u[P], then the
    corrector a = M⁻¹(f − K u) fused with the CSR product (K as ``indptr,
    indices, data``; minv (N,) = 1/m, 1 on P, where a then holds the
    residual f − K u), then the prescribed DOFs' v, a and reactions
    R = m a − (f − K u), and the external work of the step (loads and
    reactions, trapezoidal). Per prescribed DOF k: ``kind`` (DISPLACEMENT,
    VELOCITY, ACCELERATION), ``amp`` and ``motion`` (column of ``inc``,
    ``val``); per step j (rows): ``inc`` the motion's displacement
    increment (f(t₁) − f(t₀), or ∫f for a velocity), ``val`` its value at
    t₁ (velocity, acceleration). Loads: F on the DOFs ``ls`` is
    ``fls[j]`` at the step's start, ``fls[j + 1]`` at its end (``f`` holds
    it). u, v are checked finite whenever ``step0`` + steps done is a
    multiple of ``check_every``. ``out[0]`` accumulates the work (J);
    ``rows[j]`` gets step j's reactions; then :func:`contact_correct`."""
    n = inc.shape[0]
    h = 0.5 * dt * dt
    c0 = dt * (1.0 - beta1)
    c1 = dt * beta1
    nP = P.size
    uP0 = np.empty(nP)
    vP0 = np.empty(nP)
    aP0 = np.empty(nP)
    uls = np.empty(ls.size)
    for j in range(n):
        for k in range(nP):
            p = P[k]
            uP0[k] = u[p]
            vP0[k] = v[p]
            aP0[k] = a[p]
        for k in range(ls.size):
            uls[k] = u[ls[k]]
            f[ls[k]] = fls[j + 1, k]
        for i in prange(u.size):
            u[i] += dt * v[i] + h * a[i]
        for k in range(nP):
            if kind[k] == ACCELERATION:
                continue
            u[P[k]] = uP0[k] + amp[k] * inc[j, motion[k]]
        for i in prange(u.size):
            s = f[i]
            for q in range(indptr[i], indptr[i + 1]):
                s -= data[q] * u[indices[q]]
            an = s * minv[i]
            v[i] += c0 * a[i] + c1 * an
            a[i] = an
        work = 0.0
        for k in range(ls.size):
            work += 0.5 * (fls[j, k] + fls[j + 1, k]) * (u[ls[k]] - uls[k])
        for k in range(nP):
            p = P[k]
            resid = a[p]
            if kind[k] == DISPLACEMENT:
                vn = (u[p] - uP0[k]) / dt
                a[p] = (vn - vP0[k]) / dt
                v[p] = vn
            elif kind[k] == VELOCITY:
                vn = amp[k] * val[j, motion[k]]
                a[p] = (vn - vP0[k]) / dt
                v[p] = vn
            else:
                an = amp[k] * val[j, motion[k]]
                v[p] = vP0[k] + dt * ((1 - beta1) * aP0[k] + beta1 * an)
                a[p] = an
            R1 = mP[k] * a[p] - resid
            work += 0.5 * (reactions[k] + R1) * (u[p] - uP0[k])
            reactions[k] = R1
            rows[j, k] = R1
        out[0] += work
        if contact[9].size:  # out[1]: sweeps; out[2]: steps with a closed point
            out[1:] += contact_correct(u, v, a, dt, beta1, contact)
        if (step0 + j + 1) % check_every == 0:
            for i in range(u.size):
                if not (np.isfinite(u[i]) and np.isfinite(v[i])):
                    return j + 1
    return n


@njit(cache=True, fastmath=FASTMATH)
def contact_correct(u: ndarray, v: ndarray, a: ndarray, dt: float, beta1: float,
                    contact: tuple) -> ndarray:
    """The kinematic contact correction at the end of a step (u, v, a at
    t_{n+1}, free DOFs): the gaps g* = g₀ + B u*_{n+2} of the next predictor
    u* = u + Δt v + ½Δt² a; where some g* < 0, contact forces λ ≥ 0 with
    g* + c A λ ≥ 0, λ (g* + c A λ) = 0, c = Δt²(β₁ + ½) (projected
    Gauss–Seidel from λ = 0, until no sweep changes a gap by more than
    ``ctol`` × the worst predicted overlap), applied as
    a += M⁻¹Bᵀλ, v += β₁Δt M⁻¹Bᵀλ: the next predictor then closes the
    gaps. ``contact``: the gap operator B (CSR ``cptr, cidx, cdat``, one
    row a point), A = B M⁻¹Bᵀ (``aptr, aidx, adat``), the DOFs of B and
    their 1/m (0 where prescribed), buffers (N,), λ and g* (points,), the
    tolerance, the sweeps' limit, the gaps at rest g₀, and an overlap still
    allowed on top (``settle``, lowered here by ``drop`` a step to 0).
    Returns (sweeps, 1) or (0, 0) when every point is open (then nothing
    changes)."""
    (cptr, cidx, cdat, aptr, aidx, adat, cdofs, cminv, fc, lam, gs, ctol, csweeps, g0,
     settle, drop) = contact
    n = lam.size
    h = 0.5 * dt * dt
    worst = 0.0
    for k in range(n):
        g = g0[k] + settle[k]
        if settle[k] > 0.0:
            settle[k] = max(0.0, settle[k] - drop[k])
        for q in range(cptr[k], cptr[k + 1]):
            i = cidx[q]
            g += cdat[q] * (u[i] + dt * v[i] + h * a[i])
        gs[k] = g
        lam[k] = 0.0
        if -g > worst:
            worst = -g
    if worst == 0.0:
        return np.zeros(2)
    tol = ctol * worst
    c = dt * dt * (beta1 + 0.5)
    sweeps = 0
    for _ in range(csweeps):
        sweeps += 1
        change = 0.0
        for k in range(n):
            r = gs[k]
            diag = 0.0
            for q in range(aptr[k], aptr[k + 1]):
                j = aidx[q]
                r += c * adat[q] * lam[j]
                if j == k:
                    diag = c * adat[q]
            if diag <= 0.0:
                continue
            new = lam[k] - r / diag
            if new < 0.0:
                new = 0.0
            d = abs(new - lam[k]) * diag
            if d > change:
                change = d
            lam[k] = new
        if change <= tol:
            break
    for k in range(cdofs.size):
        fc[cdofs[k]] = 0.0
    for k in range(n):
        if lam[k] > 0.0:
            for q in range(cptr[k], cptr[k + 1]):
                fc[cidx[q]] += cdat[q] * lam[k]
    for k in range(cdofs.size):
        i = cdofs[k]
        da = fc[i] * cminv[k]
        a[i] += da
        v[i] += beta1 * dt * da
    out = np.ones(2)
    out[0] = sweeps
    return out


def _compile(py_func, name: str, parallel: bool):
    """``py_func`` compiled under its own name: numba's on-disk cache knows a
    function by its qualified name, not by its options, so the two
    compilations of one body need two names."""
    f = types.FunctionType(py_func.__code__, py_func.__globals__, name,
                           py_func.__defaults__, py_func.__closure__)
    f.__qualname__ = name
    f.__doc__ = py_func.__doc__
    return njit(cache=True, parallel=parallel, fastmath=FASTMATH)(f)


#: :func:`steps_kernel` on all threads
steps_parallel = _compile(steps_kernel, "steps_parallel", parallel=True)
#: :func:`steps_kernel` on one thread
steps_serial = _compile(steps_kernel, "steps_serial", parallel=False)
