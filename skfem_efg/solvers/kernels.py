"""The explicit step kernel (numba): written once, compiled twice.

:func:`step_kernel` is the Python body; :data:`step_parallel` runs its
``prange`` loops on all threads, :data:`step_serial` on one (``prange`` is
``range`` there): for small systems, where waking threads every step costs
more than the product (and a loaded machine makes every parallel region
wait for a time slice). Both are the same operations in the same order.
"""

from __future__ import annotations

import types

from numba import njit, prange
from numpy import ndarray

FASTMATH = {"reassoc", "contract"}


def step_kernel(indptr: ndarray, indices: ndarray, data: ndarray, u: ndarray, v: ndarray,
                a: ndarray, f: ndarray, minv: ndarray, dt: float, beta1: float, P: ndarray,
                uP: ndarray) -> None:
    """One explicit Newmark step in place: the predictor, the prescribed
    displacements u[P] = uP, then the corrector a = M⁻¹(f − K u) fused with
    the CSR product (K as ``indptr, indices, data``; minv (N,) = 1/m)."""
    h = 0.5 * dt * dt
    for i in prange(u.size):
        u[i] += dt * v[i] + h * a[i]
    for k in range(P.size):
        u[P[k]] = uP[k]
    c0 = dt * (1.0 - beta1)
    c1 = dt * beta1
    for i in prange(u.size):
        s = f[i]
        for k in range(indptr[i], indptr[i + 1]):
            s -= data[k] * u[indices[k]]
        an = s * minv[i]
        v[i] += c0 * a[i] + c1 * an
        a[i] = an


def _compile(py_func, name: str, parallel: bool):
    """``py_func`` compiled under its own name: numba's on-disk cache knows a
    function by its qualified name, not by its options, so the two
    compilations of one body need two names."""
    f = types.FunctionType(py_func.__code__, py_func.__globals__, name,
                           py_func.__defaults__, py_func.__closure__)
    f.__qualname__ = name
    f.__doc__ = py_func.__doc__
    return njit(cache=True, parallel=parallel, fastmath=FASTMATH)(f)


#: :func:`step_kernel` on all threads
step_parallel = _compile(step_kernel, "step_parallel", parallel=True)
#: :func:`step_kernel` on one thread
step_serial = _compile(step_kernel, "step_serial", parallel=False)
