"""One model for every FE / EFG / interface partition of a quad mesh.

``Model(mesh, material, efg=region)`` splits the cells (see
:mod:`skfem_efg.partition`), builds a scikit-fem vector Q4 basis on the FE
cells, an :class:`~skfem_efg.EFGBasis` on the EFG cells and an
:class:`~skfem_efg.InterfaceBasis` on the interface cells, all on the
global DOF numbering of ``Basis(mesh, ElementVector(ElementQuad1()))``, and
assembles over all of them. A pure-FE model builds no MLS data and never
imports the numba kernels.

Matrices and loads include each cell's thickness (``Elastic.thickness``,
1 by default): K = Σ t ∫BᵀDB, M = Σ t ∫ρ NᵀN, tractions t ∫ N·t̄ ds.

Modules: :mod:`~skfem_efg.model.core` (the :class:`Model` façade),
:mod:`~skfem_efg.model.options` (option groups),
:mod:`~skfem_efg.model.materials` (materials by cell),
:mod:`~skfem_efg.model.loads`, :mod:`~skfem_efg.model.evaluation`,
:mod:`~skfem_efg.model.parts` (arrays for the kernels),
:mod:`~skfem_efg.model.cracks` (where cracks are and differ) and, on the
EFG side (numba, imported on first use): :mod:`~skfem_efg.model.efg_side`,
:mod:`~skfem_efg.model.crack_update`, :mod:`~skfem_efg.model.sieve`,
:mod:`~skfem_efg.model.journal`.
"""

from .core import Model, ModelCache
from .options import CrackOptions, EFGOptions, FEOptions
from .parts import Part

__all__ = ["CrackOptions", "EFGOptions", "FEOptions", "Model", "ModelCache", "Part"]
