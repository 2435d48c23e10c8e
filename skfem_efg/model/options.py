"""Option groups of a :class:`~skfem_efg.model.Model`.

Three frozen values replace the flat keyword list: :class:`FEOptions` (FE
cells), :class:`EFGOptions` (EFG and interface cells) and
:class:`CrackOptions` (cracks and cavities). ``Model`` takes them as
``fe_options=``, ``efg_options=``, ``crack_options=``, and still takes
every field under its flat keyword (``dmax=``, ``efg_gauss=``,
``enrich=``, ... see :data:`KEYWORDS`), which overrides the group's value.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from numpy import ndarray

from ..checks import positive_integer, positive_number
from ..selective import check_fe_integration

LUMPINGS = ("auto", "rowsum", "hrz")


@dataclass(frozen=True)
class FEOptions:
    """FE cells.

    gauss : Gauss points per direction (2; 1 warns: one point needs
        hourglass control).
    integration : "full" (every term with gauss², the default) or
        "selective": the λ (volumetric) term of FE cells at one Gauss point,
        the μ term at gauss² (no volumetric locking as ν → 0.5; see
        :mod:`skfem_efg.selective`). EFG and interface cells are unchanged.
    """

    gauss: int = 2
    integration: str = "full"

    def __post_init__(self):
        positive_integer(self.gauss, "fe_gauss: the number of Gauss points per direction")
        check_fe_integration(self.integration, self.gauss)


@dataclass(frozen=True)
class EFGOptions:
    """EFG and interface cells.

    dmax, weight, support : EFG supports (see :class:`~skfem_efg.EFGBasis`);
        support (nnodes, 2) or None.
    gauss : Gauss points per direction in EFG/interface cells (4).
    cond_max : largest accepted condition number of a moment matrix.
    lumping : lumped mass: "auto" (the default: "hrz" when the cracks are
        enriched, else "rowsum"), "rowsum" (S2.35) or "hrz" (cell-wise
        diagonal scaling: positive with enriched bases; see
        :attr:`Options.lumping`).
    ramp : "linear" or "cubic" interface ramp.
    """

    dmax: float = 3.5
    weight: str = "cubic-tensor"
    support: ndarray | None = field(default=None, compare=False)
    gauss: int = 4
    cond_max: float = 1e12
    lumping: str = "auto"
    ramp: str = "linear"

    def __post_init__(self):
        positive_number(self.dmax, "dmax")
        positive_integer(self.gauss, "efg_gauss: the number of Gauss points per direction")
        if self.gauss < 2:
            raise ValueError("efg_gauss = 1: one Gauss point per direction cannot integrate the "
                             "products of MLS gradients (the stiffness is near-singular: a bar "
                             "in tension stretched −47 instead of 1.985); use at least 2 (the "
                             "default is 4)")
        positive_number(self.cond_max, "cond_max")
        if self.lumping not in LUMPINGS:
            raise ValueError(f"lumping must be 'auto', 'rowsum' or 'hrz', got {self.lumping!r}")


@dataclass(frozen=True)
class CrackOptions:
    """Cracks and cavities (see :class:`~skfem_efg.bases.discontinuity.Discontinuities`).

    enrich : None, "sqrt-r" or "fleming" tip enrichment.
    enrich_radius : (r₁, r₂) of the enrichment ramp, or None (from the supports).
    enrich_ramp : the enrichment ramp ("quintic").
    criterion : "diffraction" (or "visibility") for the weights at cracks.
    diffraction_power : λ ≥ 1 of the diffraction factor (2, as in the seed).
    cavity_criterion : "auto" or a criterion for the cavities.
    """

    enrich: str | None = None
    enrich_radius: tuple | None = None
    enrich_ramp: str = "quintic"
    criterion: str = "diffraction"
    diffraction_power: float = 2.0
    cavity_criterion: str = "auto"

    def discontinuity_keywords(self) -> dict:
        """The keywords of ``Discontinuities(...)`` these options give."""
        return dict(enrich=self.enrich, enrich_radius=self.enrich_radius, ramp=self.enrich_ramp,
                    criterion=self.criterion, power=self.diffraction_power,
                    cavity_criterion=self.cavity_criterion)


#: flat ``Model`` keyword -> (option group, field)
KEYWORDS = {
    "fe_gauss": ("fe", "gauss"), "fe_integration": ("fe", "integration"),
    "dmax": ("efg", "dmax"), "weight": ("efg", "weight"), "support": ("efg", "support"),
    "efg_gauss": ("efg", "gauss"), "cond_max": ("efg", "cond_max"),
    "lumping": ("efg", "lumping"), "ramp": ("efg", "ramp"),
    "enrich": ("crack", "enrich"), "enrich_radius": ("crack", "enrich_radius"),
    "enrich_ramp": ("crack", "enrich_ramp"), "criterion": ("crack", "criterion"),
    "cavity_criterion": ("crack", "cavity_criterion"),
    "diffraction_power": ("crack", "diffraction_power"),
}


@dataclass(frozen=True)
class Options:
    """The three groups of one model."""

    fe: FEOptions
    efg: EFGOptions
    crack: CrackOptions

    @property
    def lumping(self) -> str:
        """The lumping scheme in use: ``efg.lumping``, with "auto" as "hrz"
        when the cracks are enriched (``crack.enrich``) and "rowsum" when
        not. Row sums of enriched (√r, Fleming) functions can be negative or
        tiny where the enrichment ramps off, and a tiny mass sets a tiny
        stable time step; HRZ masses are positive and keep each cell's mass.
        Without enrichment both are positive and the row sums are the exact
        ∫ρφ_I (S2.35)."""
        if self.efg.lumping != "auto":
            return self.efg.lumping
        return "rowsum" if self.crack.enrich is None else "hrz"


def gather_options(keywords: dict[str, Any], fe: FEOptions | None = None,
                   efg: EFGOptions | None = None,
                   crack: CrackOptions | None = None) -> Options:
    """The option groups (defaults where None) with the flat ``keywords``
    (names of :data:`KEYWORDS`) put in; TypeError for any other name."""
    groups = {"fe": fe or FEOptions(), "efg": efg or EFGOptions(),
              "crack": crack or CrackOptions()}
    expected = {"fe": FEOptions, "efg": EFGOptions, "crack": CrackOptions}
    for key, value in groups.items():
        if not isinstance(value, expected[key]):
            raise TypeError(f"{key}_options must be a {expected[key].__name__}, "
                            f"got {type(value).__name__}")
    changes: dict[str, dict] = {"fe": {}, "efg": {}, "crack": {}}
    for name, value in keywords.items():
        if name not in KEYWORDS:
            raise TypeError(f"Model() got an unexpected keyword argument {name!r}")
        group, attr = KEYWORDS[name]
        changes[group][attr] = value
    return Options(**{k: replace(v, **changes[k]) if changes[k] else v
                      for k, v in groups.items()})
