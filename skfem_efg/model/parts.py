"""The parts of a model as arrays for the assembly kernels: FE cells as
scalar Q1 functions on the mesh's vertex numbering, EFG and interface
cells as their MLS data."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy import ndarray

from ..bases.q1 import q1_functions
from ..selective import one_point_basis


class Part(NamedTuple):
    """One group of cells with padded node lists.

    nbr : (ng, nmax) mesh vertices, -1 padded; nnb : (ng,) counts;
    phi : (ng, nmax, nq) values; dphi : (2, ng, nmax, nq) gradients;
    dx : (ng, nq) quadrature weights (Jacobian included); cells : (ng,)
    mesh cells.
    """

    nbr: ndarray
    nnb: ndarray
    phi: ndarray
    dphi: ndarray
    dx: ndarray
    cells: ndarray


def _fe_part(mesh, mapping, X, dx, cells: ndarray) -> Part:
    phi, dphi = q1_functions(mapping, X, cells)
    nbr = np.ascontiguousarray(mesh.t[:, cells].T, dtype=np.int64)
    return Part(nbr, np.full(cells.size, 4, dtype=np.int64), phi, dphi, dx, cells)


def fe_part(fe, cells: ndarray) -> Part:
    """The FE cells ``cells`` of the scikit-fem basis ``fe`` at its
    quadrature points."""
    return _fe_part(fe.mesh, fe.mapping, fe.X, fe.dx, cells)


def fe_one_point_part(fe, cells: ndarray) -> Part:
    """The FE cells ``cells`` of ``fe`` at their centres (one point each)."""
    b = one_point_basis(fe)
    return _fe_part(fe.mesh, b.mapping, b.X, b.dx, cells)


def basis_part(basis) -> Part:
    """An EFG or interface basis as a :class:`Part`."""
    return Part(basis.nbr, basis.nnb, basis.phi, basis.dphi, basis.dx, basis.tind)
