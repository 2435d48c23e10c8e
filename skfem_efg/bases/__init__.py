"""scikit-fem-compatible bases: EFG (MLS) cells and facets."""

from .efg import EFGBasis, EFGFacetBasis

__all__ = ["EFGBasis", "EFGFacetBasis"]
