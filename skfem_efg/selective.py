"""Selective reduced integration of Q4 elasticity (no volumetric locking).

The isotropic stiffness splits as ∫ε(v)ᵀDε(u) = ∫λ div u div v + ∫2μ ε(u):ε(v):
the λ (volumetric) term is integrated with one Gauss point per cell, the μ
(deviatoric) term with the basis's own (2×2) rule (Hughes 1980, "Generalization
of selective integration procedures to anisotropic and nonlinear media").
As ν → 0.5 the volumetric term alone would lock a fully integrated Q4 mesh; at
one point it imposes one incompressibility constraint per cell, which a Q4
mesh can meet. The μ term at 2×2 keeps the stiffness free of hourglass modes,
and both terms integrate constant strains exactly, so the patch test holds.

``Model(..., fe_integration="selective")`` uses this on its FE cells;
:func:`selective_elasticity` does it for a plain scikit-fem basis.
"""

from __future__ import annotations

import numpy as np
import skfem
from skfem import BilinearForm
from skfem.helpers import ddot, div, sym_grad

FE_INTEGRATIONS = ("full", "selective")


def check_fe_integration(value: str, fe_gauss: int) -> str:
    """Validate the ``fe_integration`` option of a model."""
    if value not in FE_INTEGRATIONS:
        raise ValueError(f"fe_integration must be one of {FE_INTEGRATIONS}, got {value!r}")
    if value == "selective" and fe_gauss < 2:
        raise ValueError(f"fe_integration='selective' integrates the deviatoric part with "
                         f"fe_gauss × fe_gauss points and needs fe_gauss >= 2, got {fe_gauss}")
    return value


def volumetric_form(lam: float) -> BilinearForm:
    """scikit-fem bilinear form ∫ λ div u div v (vector bases)."""
    @BilinearForm
    def form(u, v, w):
        return lam * div(u) * div(v)

    return form


def deviatoric_form(mu: float) -> BilinearForm:
    """scikit-fem bilinear form ∫ 2μ ε(u):ε(v) (vector bases)."""
    @BilinearForm
    def form(u, v, w):
        return 2.0 * mu * ddot(sym_grad(u), sym_grad(v))

    return form


def one_point_basis(basis: skfem.CellBasis) -> skfem.CellBasis:
    """The same element on the same cells as ``basis``, with one Gauss point
    per cell (the cell centre)."""
    X = np.full((basis.mesh.dim(), 1), 0.5)  # centre of the unit square
    W = np.array([1.0])
    return skfem.Basis(basis.mesh, basis.elem, elements=basis.tind, quadrature=(X, W))


def selective_elasticity(basis: skfem.CellBasis, lam: float, mu: float,
                         reduced: skfem.CellBasis | None = None):
    """Stiffness (N, N) of plane elasticity on a scikit-fem vector Q4 basis
    with the λ term at one Gauss point per cell and the μ term on ``basis``.

    lam, mu : plane-state Lamé constants (``Elastic.lam``, ``Elastic.mu``);
    reduced : a one-point basis to reuse (built by :func:`one_point_basis`
    otherwise).
    """
    for name, val in (("lam", lam), ("mu", mu)):
        if not np.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val}")
    if not mu > 0:
        raise ValueError(f"mu must be > 0, got {mu}")
    if not isinstance(basis.elem, skfem.ElementVector) or not isinstance(
            basis.elem.elem, skfem.ElementQuad1):
        raise ValueError(f"selective integration is for ElementVector(ElementQuad1()) bases, "
                         f"got {type(basis.elem).__name__}")
    red = one_point_basis(basis) if reduced is None else reduced
    return skfem.asm(deviatoric_form(mu), basis) + skfem.asm(volumetric_form(lam), red)


def split_D(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Voigt (…, 3, 3) isotropic D → (volumetric λ m mᵀ, deviatoric rest)."""
    lam = D[..., 0, 1]
    vol = np.zeros_like(D)
    vol[..., :2, :2] = lam[..., None, None]
    return vol, D - vol
