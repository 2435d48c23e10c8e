"""Scalar Q1 functions and sparse probe matrices, shared by the bases and
the model.

Pure NumPy/scikit-fem (no MLS, no numba): a pure-FE model evaluates its
FE cells with :func:`q1_functions` and builds its probes with
:func:`probe_matrix`.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray
from scipy.sparse import coo_matrix, csr_matrix
from skfem import ElementQuad1
from skfem.mapping import Mapping

_Q1 = ElementQuad1()


def q1_functions(mapping: Mapping, X: ndarray, cells: ndarray) -> tuple[ndarray, ndarray]:
    """The four bilinear functions of quad cells at reference points.

    Parameters
    ----------
    mapping : the mesh's scikit-fem mapping.
    X : reference points, (2, nq) for every cell or (2, n, nq) per cell.
    cells : (n,) cell indices.

    Returns
    -------
    phi : (n, 4, nq) values N_i, i the local vertex (``mesh.t[i]``).
    dphi : (2, n, 4, nq) physical gradients ∇N_i.
    """
    vals = [_Q1.gbasis(mapping, X, i, tind=cells)[0] for i in range(4)]
    phi = np.stack([np.asarray(v) for v in vals], axis=1)
    dphi = np.stack([np.asarray(v.grad) for v in vals], axis=2)
    return phi, dphi


def probe_matrix(point: ndarray, node: ndarray, values: ndarray, npoints: int,
                 N: int) -> csr_matrix:
    """Sparse (2·npoints, N) matrix P of scalar functions applied per
    displacement component: P[c·npoints + point, 2·node + c] = value.

    point, node, values : (k,) triplets (point index, mesh vertex, value of
    that vertex's function at the point); N : number of DOFs (2 per vertex).
    """
    rows = np.concatenate([point, npoints + point])
    cols = np.concatenate([2 * node, 2 * node + 1])
    return coo_matrix((np.concatenate([values, values]), (rows, cols)),
                      shape=(2 * npoints, N)).tocsr()
