"""Moving-least-squares (MLS) kernels: weights, bases, shape functions.

Pure array code, no scikit-fem. Points come in *groups* (an integration
cell, a boundary facet, or a single probe point), each with ``nq`` points
and one padded candidate list of nodes shared by the group's points
(padding entries are ``-1`` and produce exactly zero functions).

Conventions (seed §2.2, REFERENCES §2):

- node supports are half-widths ``(s_x, s_y) = d_max · (c_x, c_y)``;
  tensor weights use ``w(|x − x_I|/s_x) · w(|y − y_I|/s_y)`` (S2.5–S2.12),
  circular weights use ``w(‖x − x_I‖/s_x)`` (the builder sets s_x = s_y);
- the polynomial basis is shifted to the evaluation point and scaled,
  ``p̂(z) = T p(z)`` with a constant invertible ``T``: the shape functions
  do not change, the moment matrix stays O(1);
- φ_I = γᵀ p̂_I w_I, γ = A⁻¹ p̂(x), γ_,k = A⁻¹(p̂_,k − A_,k γ),
  φ_I,k = γ_,kᵀ p̂_I w_I + γᵀ p̂_I w_I,k.

Basis kinds: ``"linear"`` [1, x, y] (m = 3), ``"sqrt-r"`` [1, x, y, √r]
(m = 4, S2.59) and ``"fleming"``, the 7-term intrinsic basis that spans
the Williams near-tip field. The enriched kinds need, per point, the tip
position and the crack angle (``tips[..., :] = (x_t, y_t, α)``).

Modules: :mod:`~skfem_efg.mls.codes` (names, status codes, tolerances),
:mod:`~skfem_efg.mls.weights`, :mod:`~skfem_efg.mls.polynomials` (p̂ and
∇p̂), :mod:`~skfem_efg.mls.linear` (the production kernel of the linear
basis), :mod:`~skfem_efg.mls.general` (any basis),
:mod:`~skfem_efg.mls.search` (support search); this module holds the
wrapper :func:`shape_functions` that picks a kernel and checks the points.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray

from . import codes, general, linear, polynomials, search, weights
from .codes import (
    AT_TIP,
    BASES,
    FASTMATH,
    ILL_CONDITIONED,
    OK,
    PIVOT_TOL,
    SINGULAR,
    WEIGHTS,
    basis_code,
    kernel_array,
    weight_code,
)
from .general import shape_general
from .linear import shape_linear
from .search import NodeBins, node_bins, search_candidates

__all__ = ["AT_TIP", "BASES", "FASTMATH", "ILL_CONDITIONED", "OK", "PIVOT_TOL", "SINGULAR",
           "WEIGHTS", "NodeBins", "basis_code", "codes", "general", "linear", "node_bins",
           "polynomials", "search", "search_candidates", "shape_functions", "weight_code",
           "weights"]


def shape_functions(xq: ndarray, nodes: ndarray, supp: ndarray, nbr: ndarray, nnb: ndarray,
                    rho: ndarray, wkind: int, bkind: int, m: int, tips: ndarray,
                    mask: ndarray, mask_row: ndarray,
                    cond_max: float) -> tuple[ndarray, ndarray, ndarray, ndarray, ndarray]:
    """MLS shape functions and gradients for groups of points.

    xq : (ng, nq, 2) points; nodes : (nn, 2); supp : (nn, 2) support
    half-widths; nbr : (ng, nmax) candidate nodes (-1 padded, first nnb[g]
    valid); rho : (ng,) basis scale; tips : (ng, nq, 3) (x_t, y_t, α) for
    the enriched kinds; mask : (3, nrows, nmax, nq) weight factors of the
    groups with mask_row[g] ≥ 0 (row of ``mask``; −1: no factors): f,
    ∂f/∂x, ∂f/∂y with the weight taken at f·(x − x_I): f = 0 hides a node
    (visibility), f = 1 leaves it, f > 1 stretches the distance
    (diffraction around a tip). Returns phi (ng, nmax, nq), dphi (2, ng,
    nmax, nq), cond (ng, nq), seen (ng, nq), status (ng, nq); points that
    fail have all-zero functions and a nonzero status.
    """
    # one array type per argument, so that each kernel compiles once
    xq, nodes, supp, rho, tips, mask = (kernel_array(a, np.float64)
                                        for a in (xq, nodes, supp, rho, tips, mask))
    nbr, nnb, mask_row = (kernel_array(a, np.int64) for a in (nbr, nnb, mask_row))
    if mask_row.shape != (xq.shape[0],):
        raise ValueError(f"mask_row must have one entry a group ({xq.shape[0]}), got "
                         f"{mask_row.shape}")
    ng, nq = xq.shape[0], xq.shape[1]
    nmax = nbr.shape[1]
    phi = np.empty((ng, nmax, nq))
    dphi = np.empty((2, ng, nmax, nq))
    cond = np.zeros((ng, nq))
    seen = np.zeros((ng, nq), dtype=np.int32)
    if bkind == 0:
        shape_linear(xq, nodes, supp, nbr, nnb, rho, wkind, mask, mask_row, phi, dphi[0],
                     dphi[1], cond, seen)
        status = np.where(np.isfinite(cond) & (seen >= 3), OK, SINGULAR).astype(np.int8)
    else:
        status = np.zeros((ng, nq), dtype=np.int8)
        shape_general(xq, nodes, supp, nbr, nnb, rho, wkind, bkind, m, tips, mask, mask_row,
                      phi, dphi[0], dphi[1], cond, seen, status)
    bad = (status == OK) & (cond > cond_max)
    if bad.any():
        status[bad] = ILL_CONDITIONED
    failed = status != OK
    if failed.any():
        g, q = np.nonzero(failed)
        phi[g, :, q] = 0.0
        dphi[:, g, :, q] = 0.0
    return phi, dphi, cond, seen, status
