"""What a scene will cost, known before it is built: memory, steps, output.

:func:`check` runs on a validated scene (``skfem-efg run --check`` and
:func:`~skfem_efg.scenes.run.run_scene` before the build). From the node
lines of the grid alone (no mesh is made) it counts nodes, FE and EFG
cells, estimates the memory of the model (:mod:`skfem_efg.model.resources`)
and refuses a scene that cannot fit, naming the grid keys; it refuses
report, history and point-load points outside the body; for an explicit
run it bounds the step count from below by t_end · c_d / (4 h_min · safety)
(the stable step of Q4 and EFG cells with lumped mass is at most about
2.2 h / c_d) and refuses more than ``solver.max_steps``; it estimates the
output volume (VTU frames, PNG renders) and warns above
:data:`OUTPUT_WARN` bytes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..materials import Elastic
from ..model.resources import Estimate, estimate, too_big
from .build import node_lines
from .schema import SceneError

#: output volume [bytes] above which a run is announced with a warning
OUTPUT_WARN = 5e9
#: step count above which a run is announced with a warning
STEPS_WARN = 10_000_000
#: bytes per node of one VTU frame (binary, displacement, velocity and stress fields)
VTU_BYTES_PER_NODE = 200.0
#: bytes per pixel of a PNG render (upper bound of the compressed size)
PNG_BYTES_PER_PIXEL = 1.0
#: the stable step of lumped Q4 and EFG cells is below DT_BOUND · h_min / c_d
DT_BOUND = 4.0
#: cells along one side above which a grid is refused without making its node lines
#: (2·10⁷ nodes or more: tens of GB for the stiffness alone)
MAX_CELLS_PER_SIDE = 10_000_000


@dataclass
class Limits:
    """What :func:`check` found: the memory estimate, the explicit step
    count (a lower bound unless ``solver.dt`` is given; None for static
    runs), the output volume [bytes] and warnings (lines)."""

    memory: Estimate
    steps: int | None = None
    output: float = 0.0
    warnings: list = field(default_factory=list)
    exact: bool = False  # steps from a given solver.dt

    def lines(self) -> list[str]:
        """Summary lines for the command line."""
        out = [f"memory: {self.memory}"]
        if self.steps is not None:
            out.append(f"explicit run: {'' if self.exact else 'at least '}{self.steps:.4g} "
                       f"steps, output about {_gb(self.output)}")
        return out + [f"warning: {w}" for w in self.warnings]


def _gb(nbytes: float) -> str:
    return f"{nbytes / 1e9:.3g} GB" if nbytes >= 1e8 else f"{nbytes / 1e6:.3g} MB"


def _grid_keys(geom: dict) -> str:
    return ("geometry.x_nodes, geometry.y_nodes" if geom.get("x_nodes") is not None
            else "geometry.nx, geometry.ny")


def _cells_in(lines: np.ndarray, lo, hi) -> tuple[int, int]:
    """First and one-past-last cell whose centre lies in (lo, hi) along one line of nodes."""
    c = 0.5 * (lines[1:] + lines[:-1])
    inside = np.ones(c.size, bool)
    if lo is not None:
        inside &= c > lo
    if hi is not None:
        inside &= c < hi
    k = np.nonzero(inside)[0]
    return (int(k[0]), int(k[-1]) + 1) if k.size else (0, 0)


def cell_counts(scene: dict, x: np.ndarray, y: np.ndarray) -> tuple[int, int]:
    """(FE cells, EFG + interface cells) of a scene's grid: the EFG box by
    cell centres, one layer of interface cells around it (``auto``)."""
    nx, ny = x.size - 1, y.size - 1
    efg = scene["partition"]["efg"]
    if efg == "none":
        return nx * ny, 0
    if efg == "all":
        return 0, nx * ny
    i0, i1 = _cells_in(x, efg.get("x0"), efg.get("x1"))
    j0, j1 = _cells_in(y, efg.get("y0"), efg.get("y1"))
    if i1 == i0 or j1 == j0:
        return nx * ny, 0
    if scene["partition"]["interface"] == "auto":
        i0, j0, i1, j1 = max(i0 - 1, 0), max(j0 - 1, 0), min(i1 + 1, nx), min(j1 + 1, ny)
    n = (i1 - i0) * (j1 - j0)
    return nx * ny - n, n


def memory(scene: dict) -> Estimate:
    """The memory estimate of a scene's model: build, stiffness and a direct
    solve (static) or the model and its stiffness (explicit)."""
    x, y = node_lines(scene["geometry"])
    fe, efg = cell_counts(scene, x, y)
    part = scene["partition"]
    return estimate(x.size * y.size, fe, efg, part["efg_gauss"], part["dmax"],
                    solve=scene["solver"]["type"] == "static")


def _points_outside(scene: dict, x: np.ndarray, y: np.ndarray) -> list:
    """(key, why) for report, history and point-load points outside the body."""
    tol = 1e-9 * max(x[-1] - x[0], y[-1] - y[0])
    where = [(f"output.history.points[{k}]", p)
             for k, p in enumerate(scene["output"]["history"]["points"] or [])]
    where += [(f"report[{i}].point", r["point"]) for i, r in enumerate(scene["report"])
              if r.get("point") is not None]
    where += [(f"loads[{i}].point", ld["point"]) for i, ld in enumerate(scene["loads"])
              if ld.get("point") is not None and ld["type"] == "point"]
    body = f"[{x[0]:g}, {x[-1]:g}] × [{y[0]:g}, {y[-1]:g}]"
    out = [(key, f"{p} lies outside the body {body}") for key, p in where
           if not (x[0] - tol <= p[0] <= x[-1] + tol and y[0] - tol <= p[1] <= y[-1] + tol)]
    cracks = {c["name"]: c for c in scene["cracks"]}
    for i, r in enumerate(scene["report"]):
        if r["type"] != "sif" or r.get("d") is None or r.get("crack") not in cracks:
            continue
        pts = cracks[r["crack"]]["points"]
        tip, d = pts[-1 if r["tip"] == "end" else 0], r["d"]
        if not (x[0] <= tip[0] <= x[-1] and y[0] <= tip[1] <= y[-1]):
            continue  # a crack leaving the body: the build names it
        # the disc of radius d lies inside the J-domain (a square of half side d)
        if tip[0] - d < x[0] - tol or tip[0] + d > x[-1] + tol or tip[1] - d < y[0] - tol \
                or tip[1] + d > y[-1] + tol:
            out.append((f"report[{i}].d", f"the J-domain of half side {d:g} around the "
                                          f"{r['tip']} tip {tip} leaves the body {body}; use "
                                          "a smaller d"))
    return out


def min_steps(scene: dict, x: np.ndarray, y: np.ndarray) -> int:
    """The explicit step count: exact for a given ``solver.dt``, else a
    lower bound from the fastest dilatational wave and the smallest cell."""
    sv = scene["solver"]
    if sv["dt"] is not None:
        return int(math.ceil(sv["t_end"] / sv["dt"] - 1e-9))
    try:
        c_d = max(Elastic(m["E"], m["nu"], m["rho"], m["plane"]).c_d
                  for m in scene["materials"])
    except ValueError:  # a bad material: the build names it
        return 0
    h = float(min(np.diff(x).min(), np.diff(y).min()))
    safety = 0.9 if sv["dt_factor"] is None else sv["dt_factor"]
    return max(int(sv["t_end"] * c_d / (DT_BOUND * h * safety)), 1)


def output_volume(scene: dict, nodes: int, steps: int) -> float:
    """Bytes of the VTU frames and PNG frames an explicit run of ``steps`` writes."""
    out = scene["output"]
    total = 0.0
    if out["vtu"]:
        total += (steps // out["vtu_every"] + 2) * nodes * VTU_BYTES_PER_NODE
    for r in out["render"]:
        if r["every"] is not None:
            total += (steps // r["every"] + 2) * r["width"] * r["height"] * PNG_BYTES_PER_PIXEL
    return total


def check(scene: dict, source: str = "scene") -> Limits:
    """The :class:`Limits` of a validated scene; SceneError (every problem,
    each with its key path) for a model that cannot fit in the available
    memory, points outside the body or an explicit run above
    ``solver.max_steps``."""
    geom = scene["geometry"]
    huge = [(f"geometry.{k}", f"{geom[k]} cells along one side are more than "
                              f"{MAX_CELLS_PER_SIDE:.0e}: the model cannot fit in memory")
            for k in ("nx", "ny") if (geom.get(k) or 0) > MAX_CELLS_PER_SIDE]
    if huge:
        raise SceneError(huge, source)
    x, y = node_lines(geom)
    errors = _points_outside(scene, x, y)
    est = memory(scene)
    why = too_big(est)
    if why:
        errors.append((_grid_keys(scene["geometry"]), f"{why}; use a coarser grid"))
    lim = Limits(est)
    sv = scene["solver"]
    if sv["type"] == "explicit":
        lim.steps = min_steps(scene, x, y)
        lim.exact = sv["dt"] is not None
        lim.output = output_volume(scene, est.nodes, lim.steps)
        what = "steps" if sv["dt"] is not None else "steps at least"
        if lim.steps > sv["max_steps"]:
            errors.append(("solver.t_end", f"t_end = {sv['t_end']:g} s takes {lim.steps:.3g} "
                                           f"{what}, above solver.max_steps = "
                                           f"{sv['max_steps']:.3g}: shorten t_end or raise "
                                           "max_steps"))
        elif lim.steps > STEPS_WARN:
            lim.warnings.append(f"solver.t_end: {lim.steps:.3g} {what}")
        if lim.output > OUTPUT_WARN:
            lim.warnings.append(f"output: about {_gb(lim.output)} of VTU/PNG frames "
                                "(raise output.vtu_every or output.render[].every)")
    if errors:
        raise SceneError(errors, source)
    return lim
