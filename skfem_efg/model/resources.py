"""Memory estimate of a model before it is built, and the machine's available memory.

:func:`estimate` predicts the peak memory of building a model, assembling
its stiffness and solving it directly, from the node and cell counts, the
Gauss points of the EFG cells and the nodes an EFG point sees (its support
size m):

    bytes = c_LU · n log₂(2n) · √r + c_B · (n r)^1.5 + c_EFG · (EFG points) · m

with n nodes, each coupled with r nodes in the stiffness (9 through Q4
cells, those within the union of two supports through EFG cells): the first
two terms are the direct solver's factors (and the stiffness with its
assembly), the last the EFG shape functions and their gradients. The
constants are fitted to the peak-RSS increments of 13 static scene runs
(the Timoshenko cantilever: pure FE 200 × 50 to 800 × 200 and 300 × 300
cells, hybrid 96 × 24 to 384 × 96, all EFG 48 × 12 to 192 × 48, d_max 2
and 3.5, 2 × 2 to 6 × 6 Gauss points, 39 MB to 1.9 GB); the estimate lies
between 0.69 (all EFG 192 × 48) and 1.20 of the measured peak (the fit
scaled by 1.05), within a factor 1.5 on each (``docs/robustness.md``).
Without the solve (``solve=False``: an explicit run, or
:class:`~skfem_efg.Model` itself, which builds the model and its
stiffness) the first two terms are 480 bytes per FE coupling and 120 per
EFG coupling (measured on the stiffness and mass of pure FE 400 × 100,
hybrid 192 × 48, all EFG 96 × 24 and 192 × 48: 0.98 to 1.19 of the
measured peak).
:class:`~skfem_efg.Model` and ``skfem-efg run`` (also with ``--check``)
refuse a model whose estimate exceeds :func:`available_memory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: bytes per node · log₂(DOFs) · √(nodes coupled with it): the direct solver's factors
PER_FILL = 193.0
#: bytes per (node couplings)^1.5: the factors' dense fronts
PER_FRONT = 0.150
#: bytes per EFG Gauss point and node it sees: shape functions, gradients, indices
PER_EFG_SHAPE = 25.2
#: bytes per node coupling through FE / EFG cells of the stiffness and its assembly
PER_FE_COUPLING, PER_EFG_COUPLING = 480.0, 120.0


def _size(nbytes: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes / 1e3:.3g} kB"


@dataclass(frozen=True)
class Estimate:
    """The predicted peak memory of a model build and solve.

    bytes : the estimate; dofs : 2 × nodes; nodes, fe_cells, efg_cells
    (EFG and interface); neighbours : nodes an EFG point sees; couplings :
    node pairs coupled in the stiffness.
    """

    bytes: float
    dofs: int
    nodes: int
    fe_cells: int
    efg_cells: int
    neighbours: float
    couplings: float

    def __str__(self) -> str:
        parts = f"{self.fe_cells} FE" + (f", {self.efg_cells} EFG/interface"
                                         if self.efg_cells else "")
        return f"about {_size(self.bytes)} ({parts} cells, {self.dofs} DOFs)"

    @property
    def text(self) -> str:
        """The estimate in readable units, e.g. ``1.2 GB``."""
        return _size(self.bytes)


def neighbours(dmax: float, weight: str = "cubic-tensor") -> float:
    """Nodes an EFG point sees on a regular grid: (2 d_max)² for tensor
    weights, π d_max² for circular ones."""
    return math.pi * dmax ** 2 if weight.endswith("circle") else (2.0 * dmax) ** 2


def estimate(nodes: int, fe_cells: int, efg_cells: int = 0, efg_gauss: int = 4,
             dmax: float = 3.5, weight: str = "cubic-tensor", solve: bool = True) -> Estimate:
    """Predicted peak memory of building, assembling and solving a model.

    nodes : mesh vertices; fe_cells : FE cells (their quadrature is a small
    share); efg_cells : EFG and interface cells; efg_gauss : Gauss points
    per direction in them; dmax, weight : the EFG supports (:func:`neighbours`);
    solve : with a direct solve (True) or the model and its stiffness only.
    """
    nodes, fe_cells, efg_cells = int(nodes), int(fe_cells), int(efg_cells)
    m = neighbours(dmax, weight) if efg_cells else 0.0
    cells = max(fe_cells + efg_cells, 1)
    efg_share = efg_cells / cells
    # a node couples with 9 nodes through Q4 cells, with the nodes within
    # 2 d_max (the union of two supports) through EFG cells
    fe_reach = 9.0 * (1 - efg_share)
    efg_reach = neighbours(2 * dmax + 0.5, weight) * efg_share
    reach = fe_reach + efg_reach
    couplings = nodes * reach
    dofs = 2 * nodes
    log = math.log2(max(dofs, 2))
    shapes = PER_EFG_SHAPE * efg_cells * efg_gauss ** 2 * m
    if solve:
        nbytes = PER_FILL * nodes * log * math.sqrt(reach) + PER_FRONT * couplings ** 1.5
    else:
        nbytes = nodes * (PER_FE_COUPLING * fe_reach + PER_EFG_COUPLING * efg_reach)
    nbytes += shapes
    return Estimate(float(nbytes), dofs, nodes, fe_cells, efg_cells, m, couplings)


def available_memory() -> int | None:
    """The memory available to a new allocation [bytes]: psutil's
    ``virtual_memory().available`` if installed, else ``MemAvailable``
    of ``/proc/meminfo``; None when neither can be read."""
    try:
        import psutil  # optional
    except ImportError:
        psutil = None
    if psutil is not None:
        return int(psutil.virtual_memory().available)
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


class ResourceError(MemoryError):
    """A model or run that would not fit in the available memory."""


def too_big(est: Estimate, available: int | None = None) -> str | None:
    """Why ``est`` does not fit (a message with the estimate and the
    available memory), or None when it fits or the memory is unknown."""
    free = available_memory() if available is None else available
    if free is None or est.bytes <= free:
        return None
    return (f"the model needs {est} and the machine has {_size(free)} available")
