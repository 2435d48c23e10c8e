"""Materials by cell: which :class:`~skfem_efg.Elastic` each cell of a
model has, its thickness-weighted D, ρ and thickness, and the warning
where two materials meet inside the EFG region."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy import ndarray

from ..materials import Elastic
from ..partition import FE, region_mask


@dataclass(frozen=True)
class CellMaterials:
    """materials : the distinct materials; cell : (ncells,) index into them."""

    materials: list
    cell: ndarray

    @classmethod
    def of(cls, mesh, material: Elastic | list) -> CellMaterials:
        """From one :class:`Elastic` or ``(Elastic, region)`` pairs that must
        cover every cell of ``mesh`` exactly once."""
        n = mesh.nelements
        if isinstance(material, Elastic):
            return cls([material], np.zeros(n, dtype=np.int64))
        if not isinstance(material, (list, tuple)) or not material:
            raise ValueError("material must be an Elastic or a list of (Elastic, region) pairs")
        materials = []
        cm = np.full(n, -1, dtype=np.int64)
        for k, pair in enumerate(material):
            if not (isinstance(pair, (list, tuple)) and len(pair) == 2
                    and isinstance(pair[0], Elastic)):
                raise ValueError(f"material[{k}] must be an (Elastic, region) pair")
            mask = region_mask(mesh, pair[1], f"material[{k}] region")
            if not mask.any():
                raise ValueError(f"material[{k}] region selects no cells (no centroid inside)")
            twice = np.nonzero(mask & (cm >= 0))[0]
            if twice.size:
                raise ValueError(f"material[{k}] overlaps material[{cm[twice[0]]}] at cells "
                                 f"{twice[:10].tolist()}")
            cm[mask] = k
            materials.append(pair[0])
            if pair[0].plane != materials[0].plane:
                raise ValueError(f"material[{k}] is plane {pair[0].plane}, material[0] plane "
                                 f"{materials[0].plane}: a model is one 2D idealisation (give "
                                 f"every material the same plane)")
        missing = np.nonzero(cm < 0)[0]
        if missing.size:
            raise ValueError(f"no material covers cells {missing[:10].tolist()} "
                             f"({missing.size} in all)")
        return cls(materials, cm)

    def D(self, cells: ndarray) -> ndarray:
        """Thickness-weighted Voigt D of cells, (n, 3, 3)."""
        Ds = np.array([m.D * m.thickness for m in self.materials])
        return np.ascontiguousarray(Ds[self.cell[cells]])

    def factor(self, cells: ndarray, attr: str) -> ndarray:
        """(n,) a material attribute of cells ("rho": times the thickness;
        "thickness": as it is)."""
        vals = np.array([getattr(m, attr) * (m.thickness if attr != "thickness" else 1.0)
                         for m in self.materials])
        return vals[self.cell[cells]]

    def check_jumps(self, mesh, kind: ndarray, stacklevel: int = 2) -> None:
        """Warn where two materials meet between EFG or interface cells
        (``kind`` per cell): the MLS functions are smooth there and cannot
        follow the strain jump (a 10⁴ contrast in series errs by 24 % at
        12 × 8 cells, O(h)); a jump on an FE–FE or FE–interface edge is
        represented exactly."""
        if len(self.materials) < 2:
            return
        a, b = mesh.f2t
        inner = b >= 0
        a, b = a[inner], b[inner]
        cm = self.cell
        jump = (kind[a] != FE) & (kind[b] != FE) & (cm[a] != cm[b])
        if np.any(jump):
            E = np.array([m.E for m in self.materials])
            ratio = np.maximum(E[cm[a[jump]]], E[cm[b[jump]]]) / np.minimum(
                E[cm[a[jump]]], E[cm[b[jump]]])
            f = np.nonzero(inner)[0][jump]
            x = mesh.p[:, mesh.facets[:, f[0]]].mean(axis=1)
            warnings.warn(f"materials meet inside the EFG/interface region on {jump.sum()} "
                          f"facet(s), e.g. near ({x[0]:.6g}, {x[1]:.6g}), Young's modulus ratio up "
                          f"to {ratio.max():.3g}: MLS shape functions are smooth across a "
                          f"material interface and smear its strain jump (O(h) error); put "
                          f"material interfaces in FE cells or on the FE–interface edge",
                          stacklevel=stacklevel + 1)
