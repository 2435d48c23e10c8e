"""scikit-fem-compatible bases: EFG (MLS) cells and facets."""

from importlib import import_module

__all__ = ["EFGBasis", "EFGFacetBasis"]


def __getattr__(name):
    # lazy: the EFG bases load the numba kernels, and the pure-FE model uses bases.q1
    if name in __all__:
        return getattr(import_module("skfem_efg.bases.efg"), name)
    raise AttributeError(f"module 'skfem_efg.bases' has no attribute {name!r}")
