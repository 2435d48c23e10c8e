"""The EFG side of a model: construction of its meshfree bases, and the
numba-bearing names the façade uses (assembly pattern, lumping, facet
bases, the crack update).

:class:`~skfem_efg.model.Model` imports this module only through
``core._efg_side()``, the lazy numba boundary of the package: a pure-FE
model never loads it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy import ndarray

from ..assembly import Pattern, lumped_mass
from ..bases.cutcells import cells_refined, cut_cell_quadrature
from ..bases.discontinuity import Discontinuities
from ..bases.efg import EFGBasis, EFGFacetBasis
from ..bases.interface import InterfaceBasis
from ..bases.nodes import NodeCloud
from ..partition import EFG, INTERFACE, Partition
from .crack_update import CrackUpdate
from .options import CrackOptions, EFGOptions

__all__ = ["CrackUpdate", "EFGFacetBasis", "EFGParts", "Pattern", "build_efg_parts",
           "discontinuities", "lumped_mass"]


class EFGParts(NamedTuple):
    """The meshfree parts of a model (None where empty); ``efg_live``: the
    slots of ``efg`` in use (False where the cut part holds the cell)."""

    cloud: NodeCloud
    efg: EFGBasis | None
    efg_cut: EFGBasis | None
    interface: InterfaceBasis | None
    efg_live: ndarray | None = None


def discontinuities(cracks, cavities, options: CrackOptions) -> Discontinuities:
    """The :class:`Discontinuities` of a model's cracks and cavities."""
    return Discontinuities(cracks, cavities, **options.discontinuity_keywords())


def _efg_cells(mesh, cells: ndarray, cloud: NodeCloud, disc, options: EFGOptions,
               quadrature: tuple[ndarray, ndarray]):
    """(cloud, Gauss part, cut part, live slots) of the EFG cells ``cells``:
    the cells a crack cuts get triangles on each side, those round a tip a
    fan from their point nearest the tip (:func:`cells_refined`). The Gauss
    part has a slot for every cell, emptied (zero weights) where the cut
    part holds it, so that a crack update can give a cell back to it."""
    cut = np.zeros(0, dtype=np.int64)
    if disc is not None and (disc.cracks or disc.cavities):
        cut = cells_refined(mesh, cells, disc.table, disc.cavities)
    efg = EFGBasis(mesh, elements=cells, cloud=cloud, quadrature=quadrature,
                   cond_max=options.cond_max, discontinuities=disc)
    cloud = efg.cloud  # cavities may have removed unseen nodes
    live = ~np.isin(efg.tind, cut)
    if not live.all():
        gone = np.nonzero(~live)[0]
        efg.dx[gone] = 0.0
        efg.mls.phi[gone] = 0.0
        efg.mls.dphi[:, gone] = 0.0
        efg.refresh()
    efg_cut = None
    if cut.size:
        efg_cut = EFGBasis(mesh, elements=cut, cloud=cloud,
                           quadrature=cut_cell_quadrature(mesh, cut, disc.table, options.gauss,
                                                          disc.cavities),
                           cond_max=options.cond_max, discontinuities=disc)
    return cloud, efg, efg_cut, live


def build_efg_parts(mesh, partition: Partition, disc, options: EFGOptions,
                    quadrature: tuple[ndarray, ndarray]) -> EFGParts:
    """Node cloud, EFG (uncut, cut) and interface bases of a partition
    with discontinuities ``disc`` (or None) and the EFG Gauss rule
    ``quadrature`` (X (2, nq), W (nq,))."""
    kind = partition.kind
    nodes = np.nonzero(partition.efg_node)[0]
    if disc is not None and disc.cavities:
        nodes = nodes[~disc.inside_cavity(mesh.p[:, nodes])]
    cloud = NodeCloud(mesh, nodes, dmax=options.dmax, weight=options.weight,
                      support=options.support)
    efg = efg_cut = interface = live = None
    if np.any(kind == EFG):
        cloud, efg, efg_cut, live = _efg_cells(mesh, partition.cells(EFG), cloud, disc, options,
                                               quadrature)
    if np.any(kind == INTERFACE):
        interface = InterfaceBasis(mesh, partition.cells(INTERFACE), partition.fe_node, cloud,
                                   ramp=options.ramp, quadrature=quadrature,
                                   cond_max=options.cond_max,
                                   discontinuities=disc if disc is not None
                                   and disc.cracks else None)
    return EFGParts(cloud, efg, efg_cut, interface, live)
