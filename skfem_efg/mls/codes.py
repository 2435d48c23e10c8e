"""Codes and tolerances shared by the MLS kernels."""

from __future__ import annotations

import numpy as np
from numpy import ndarray

WEIGHTS = {"cubic-tensor": 0, "quartic-tensor": 1, "cubic-circle": 2, "quartic-circle": 3}
BASES = {"linear": (0, 3), "sqrt-r": (1, 4), "fleming": (2, 7)}

# status codes of a point
OK, SINGULAR, ILL_CONDITIONED, AT_TIP = 0, 1, 2, 3

# Reassociation lets LLVM vectorise the neighbour reductions; no 'nnan' or
# 'ninf', so non-finite values stay detectable; no 'arcp'/'nsz', whose code
# gave other bits when loaded from numba's cache than when freshly compiled
# (a checkpoint written by one process was then refused by the next).
FASTMATH = {"reassoc", "contract"}
# smallest accepted Cholesky pivot of the moment matrix relative to its
# largest diagonal entry: below it the matrix is rank-deficient to round-off
PIVOT_TOL = 1e-13


def weight_code(weight: str) -> int:
    """Kernel code of a weight name (one of :data:`WEIGHTS`)."""
    try:
        return WEIGHTS[weight]
    except KeyError:
        raise ValueError(f"unknown weight {weight!r}; choose one of {sorted(WEIGHTS)}") from None


def basis_code(basis: str) -> tuple[int, int]:
    """(kind code, number of terms m) of a basis name (one of :data:`BASES`)."""
    try:
        return BASES[basis]
    except KeyError:
        raise ValueError(f"unknown MLS basis {basis!r}; choose one of {sorted(BASES)}") from None


def kernel_array(a: ndarray, dtype: type) -> ndarray:
    """a as a writable C-ordered array of dtype (a itself if it is one): one
    array type per kernel argument, so that a kernel compiles once (a
    read-only or strided view is a numba type of its own)."""
    a = np.asarray(a)
    if a.dtype == dtype and a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.array(a, dtype=dtype, order="C")
