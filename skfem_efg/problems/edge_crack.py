"""Single edge crack in tension (SENT), static: K_I against Tada and F*.

Plane strain, E = 1, ν = 0.3, width W = 1, x ∈ [0, W], y ∈ [−W, W]
(total height 2W), crack along y = 0 from x = 0 to a = αW, uniform
traction σ = 1 on y = ±W, EFG for |y| < band·W with FE rows at the loaded
ends, uniform nodes W/nx. K_I from the interaction integral on a square of
half side d·Δx (REFERENCES §7): K_I = σ√(πa)·F(α) with Tada's polynomial
F(0.5) = 2.8291 and the converged F* = 2.8246 at α = 0.5.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import skfem

from ..files import write_atomically
from ..fracture import stress_intensity
from ..geometry import Crack
from ..materials import Elastic
from ..model import Model

#: converged SENT factor at a/W = 0.5, H/W = 2 (plane strain, ν = 0.3; REFERENCES §7)
F_STAR = 2.8246
#: converged F of this plate (total height 2W) at a/W: Fleming enrichment,
#: the library's defaults, Richardson from 40, 80 and 160 cells across
#: (docs/theory.md, table theory-sent-references, which a test compares)
F_CONVERGED = {0.1: 1.19163, 0.3: 1.66418, 0.5: 2.83058, 0.7: 6.36572}


def tada_sent_factor(alpha: float) -> float:
    """Tada's geometry factor F(a/W) for a single edge crack in a long strip
    under uniform end traction, K_I = σ√(πa)·F (0.5 % for a/W ≤ 0.6;
    REFERENCES §7)."""
    a = float(alpha)
    if not 0.0 < a < 1.0:
        raise ValueError(f"a/W must lie in (0, 1), got {alpha}")
    return 1.122 - 0.231 * a + 10.55 * a**2 - 21.71 * a**3 + 30.382 * a**4


def _enrich(enrich):
    """The library's basis names; "linear"/None → linear basis."""
    if enrich in (None, "", "linear", "none"):
        return None
    if enrich in ("sqrt-r", "fleming"):
        return enrich
    raise ValueError(f"enrich must be None/'linear', 'sqrt-r' or 'fleming', got {enrich!r}")


def sent(nx: int, enrich: str | None = None, dmax: float = 3.5, alpha: float = 0.5,
         dfac: float = 3.0, band: float = 0.7, criterion: str = "diffraction", efg_gauss: int = 4,
         solution: bool = False, diffraction_power: float = 2.0, across: float = 0.5) -> tuple:
    """Build and solve the SENT plate with nx cells across W, the crack at
    fraction ``across`` of its row of cells (0.5: midway between two node
    rows; the inner rows move, the loaded edges stay).

    Returns (K_I, run time [s] = build + assembly + solve + K, number of
    nodes); with ``solution=True`` (model, u, crack) instead.
    """
    if int(nx) != nx or nx < 2:
        raise ValueError(f"nx (cells across W) must be an integer ≥ 2, got {nx}")
    if not 0.0 < across < 1.0:
        raise ValueError(f"across must lie in (0, 1) of the crack's row of cells, got {across}")
    nx = int(nx)
    mat = Elastic(1.0, 0.3, plane="strain")
    y = np.linspace(-1, 1, 2 * nx + 2)
    y[1:-1] += (0.5 - across) * (y[1] - y[0])
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, nx + 1), y)
    crack = Crack(np.array([[0.0, 0.0], [alpha, 0.0]]), tips="end")
    t0 = time.perf_counter()
    model = Model(m, mat, efg=(None, None, -band, band), cracks=[crack], enrich=_enrich(enrich),
                  dmax=dmax, criterion=criterion, efg_gauss=efg_gauss,
                  diffraction_power=diffraction_power)
    K = model.stiffness()
    f = (model.traction(lambda x: np.isclose(x[1], 1.0), (0.0, 1.0))
         + model.traction(lambda x: np.isclose(x[1], -1.0), (0.0, -1.0)))
    bl = int(np.argmin(np.hypot(m.p[0], m.p[1] + 1)))
    br = int(np.argmin(np.hypot(m.p[0] - 1, m.p[1] + 1)))
    D = np.concatenate([model.dofs(nodes=[bl]), model.dofs(nodes=[br], components="y")])
    u = model.solve(K, f, D=D)
    if solution:
        return model, u, crack
    KI, _ = stress_intensity(model, u, crack, d=dfac / nx)
    return float(KI), time.perf_counter() - t0, int(m.nvertices)


def sent_scene(params: dict, folder: Path) -> dict:
    """Study scene (see :mod:`skfem_efg.studies`): SENT with parameters
    ``nx`` (cells across W, required), ``d`` (J-domain half side / Δx,
    default 3), ``dmax`` (3.5), ``enrich`` (None, "sqrt-r", "fleming"),
    ``efg_gauss`` (4), ``alpha`` (a/W, 0.5), ``criterion`` ("diffraction").

    Metrics: K_I, K_II, F = K_I/(σ√(πa)), F_tada and the relative errors
    of F against Tada (``error_tada``) and, at a/W = 0.5, against F*
    (``error_ref``); nodes, ``solve_time_s``. Artefact ``displacement.vtu``
    (nodal u^h; on the crack line the vertices carry one face's value).
    """
    known = {"nx", "d", "dmax", "enrich", "efg_gauss", "alpha", "criterion", "band"}
    unknown = set(params) - known
    if unknown:
        raise ValueError(f"sent_scene: unknown parameters {sorted(unknown)}; known {sorted(known)}")
    if "nx" not in params:
        raise ValueError("sent_scene needs parameter 'nx' (cells across W)")
    alpha = float(params.get("alpha", 0.5))
    kw = dict(enrich=params.get("enrich"), dmax=float(params.get("dmax", 3.5)), alpha=alpha,
              dfac=float(params.get("d", 3.0)), band=float(params.get("band", 0.7)),
              criterion=params.get("criterion", "diffraction"),
              efg_gauss=int(params.get("efg_gauss", 4)))
    nx = params["nx"]
    t0 = time.perf_counter()
    model, u, crack = sent(nx, solution=True, **kw)
    KI, KII = stress_intensity(model, u, crack, d=kw["dfac"] / int(nx))
    elapsed = time.perf_counter() - t0
    F = KI / np.sqrt(np.pi * alpha)
    Ft = tada_sent_factor(alpha)
    _save_vtu(model, u, Path(folder) / "displacement.vtu")
    return {"K_I": float(KI), "K_II": float(KII), "F": float(F), "F_tada": Ft,
            "error_tada": float(F / Ft - 1),
            "error_ref": float(F / F_STAR - 1) if np.isclose(alpha, 0.5) else None,
            "nodes": int(model.mesh.nvertices), "solve_time_s": elapsed}


def _save_vtu(model, u, path: Path) -> None:
    import meshio  # heavy (0.3 s to import): only this artefact needs it

    mesh = model.mesh
    uh = model.nodal_values(u)
    z = np.zeros(mesh.nvertices)
    out = meshio.Mesh(np.c_[mesh.p.T, z], [("quad", mesh.t.T)],
                      point_data={"u": np.c_[uh.T, z]},
                      cell_data={"region": [model.partition.kind.astype(np.int32)]})
    write_atomically(path, lambda tmp: meshio.write(tmp, out, file_format="vtu"))


def warm_up() -> None:
    """Load (from numba's cache, or compile) the kernels of every basis on
    a tiny plate, so that timed runs in this process don't pay for it."""
    for enrich, dmax in ((None, 3.5), ("sqrt-r", 2.5), ("fleming", 3.0)):
        sent(8, enrich, dmax, dfac=1.5)
