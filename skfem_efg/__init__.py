"""skfem_efg: Element-Free Galerkin bases for scikit-fem, FE–EFG coupling and
dynamic crack propagation in 2D linear elasticity.

Heavy modules (numba kernels) load on first use: ``import skfem_efg`` and
a pure-FE script never compile them.
"""

from importlib import import_module

from .materials import Elastic

__version__ = "0.1.0"

_LAZY = {
    "EFGBasis": "skfem_efg.bases.efg",
    "EFGFacetBasis": "skfem_efg.bases.efg",
    "InterfaceBasis": "skfem_efg.bases.interface",
    "Model": "skfem_efg.model",
    "consistent_mass": "skfem_efg.assembly",
    "stiffness": "skfem_efg.assembly",
    "mass": "skfem_efg.assembly",
    "lumped_mass": "skfem_efg.assembly",
    "Dirichlet": "skfem_efg.boundary",
    "solve": "skfem_efg.solvers.static",
}

__all__ = ["Elastic", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'skfem_efg' has no attribute {name!r}")
