"""From a validated scene to a :class:`~skfem_efg.Model`, load vectors with
time functions, supports and motions.

Errors the schema cannot see (a crack outside the EFG region, a support on
EFG nodes, a box that selects nothing) are raised as
:class:`~skfem_efg.scenes.schema.SceneError` naming the scene key.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import skfem
from numpy import ndarray

from ..materials import Elastic
from ..model import Model
from ..partition import region_mask
from ..solvers import timefunctions as tf
from .schema import SceneError


@dataclass
class Built:
    """A scene's model and its loads and boundary conditions.

    loads : [(name, vector (N,), TimeFunction)]; supports, motions :
    [(name, dofs, ...)] as dicts with keys name, dofs, kind, amplitude, f.
    """

    model: object
    mesh: object
    loads: list = field(default_factory=list)
    supports: list = field(default_factory=list)
    motions: list = field(default_factory=list)
    cracks: list = field(default_factory=list)


def _err(key: str, why: str, source: str):
    return SceneError([(key, why)], source)


def _graded(a: float, b: float, n: int, ratio: float) -> ndarray:
    """n cells on [a, b], last / first width = ratio (geometric)."""
    if ratio == 1.0:
        return np.linspace(a, b, n + 1)
    if n == 1:
        return np.array([a, b])
    q = ratio ** (1.0 / (n - 1))
    w = q ** np.arange(n)
    x = np.concatenate([[0.0], np.cumsum(w)]) / w.sum()
    return a + (b - a) * x


def node_lines(geom: dict) -> tuple[ndarray, ndarray]:
    """The x and y node coordinates of a validated [geometry] table."""
    if geom.get("x_nodes") is not None:
        return np.array(geom["x_nodes"]), np.array(geom["y_nodes"])
    return (_graded(*geom["x"], geom["nx"], geom["x_ratio"]),
            _graded(*geom["y"], geom["ny"], geom["y_ratio"]))


def mesh_of(geom: dict) -> skfem.MeshQuad:
    """A ``skfem.MeshQuad`` with boundaries left, right, bottom, top."""
    x, y = node_lines(geom)
    m = skfem.MeshQuad.init_tensor(x, y)
    x0, x1, y0, y1 = x[0], x[-1], y[0], y[-1]
    tol = 1e-9 * max(x1 - x0, y1 - y0)
    return m.with_boundaries({
        "left": lambda p: np.abs(p[0] - x0) < tol, "right": lambda p: np.abs(p[0] - x1) < tol,
        "bottom": lambda p: np.abs(p[1] - y0) < tol, "top": lambda p: np.abs(p[1] - y1) < tol})


def box_tuple(b: dict) -> tuple:
    """A scene box table as ``(x0, x1, y0, y1)``, None for an open side."""
    return (b.get("x0"), b.get("x1"), b.get("y0"), b.get("y1"))


def _in_box(x: ndarray, b: dict, tol: float) -> ndarray:
    lo = [b.get("x0"), b.get("y0")]
    hi = [b.get("x1"), b.get("y1")]
    ok = np.ones(x.shape[1:], dtype=bool)
    for k in range(2):
        if lo[k] is not None:
            ok &= x[k] >= lo[k] - tol
        if hi[k] is not None:
            ok &= x[k] <= hi[k] + tol
    return ok


def time_function(t: dict) -> tf.TimeFunction:
    """A TimeFunction from a validated [.time] table."""
    v = 1.0 if t.get("value") is None else t["value"]
    kind = t["type"]
    if kind == "constant":
        return tf.Constant(v)
    if kind == "step":
        return tf.Step(t.get("t0") or 0.0, v)
    if kind == "ramp_hold":
        return tf.RampHold(t["t1"], v)
    if kind == "triangle":
        return tf.Triangle(t["t1"], v)
    return tf.Tabulated(t["times"], t["values"])


def _facets(mesh, item: dict, key: str, source: str) -> ndarray:
    tol = 1e-9 * float(np.ptp(mesh.p, axis=1).max())
    if item.get("edge") is not None:
        fac = np.unique(np.concatenate([mesh.boundaries[e] for e in item["edge"]]))
    else:
        mid = mesh.p[:, mesh.facets].mean(axis=1)
        fac = np.intersect1d(np.nonzero(_in_box(mid, item["box"], tol))[0],
                             mesh.boundary_facets())
    if fac.size == 0:
        raise _err(f"{key}.box", "selects no boundary facet", source)
    return fac


def _nodes(mesh, item: dict, key: str, source: str) -> ndarray:
    if item.get("point") is not None:
        p = np.asarray(item["point"])
        d = np.hypot(mesh.p[0] - p[0], mesh.p[1] - p[1])
        k = int(np.argmin(d))
        h = float(np.ptp(mesh.p, axis=1).max())
        if d[k] > 0.5 * h:
            raise _err(f"{key}.point", f"{item['point']} is far from the body", source)
        return np.array([k])
    if item.get("edge") is not None:
        return np.unique(mesh.facets[:, _facets(mesh, item, key, source)])
    tol = 1e-9 * float(np.ptp(mesh.p, axis=1).max())
    nodes = np.nonzero(_in_box(mesh.p, item["box"], tol))[0]
    if nodes.size == 0:
        raise _err(f"{key}.box", "selects no node", source)
    return nodes


def _materials(scene: dict, mesh, source: str):
    mats = []
    for i, m in enumerate(scene["materials"]):
        try:
            mats.append(Elastic(m["E"], m["nu"], m["rho"], m["plane"], m["thickness"],
                                name=m["name"]))
        except ValueError as err:
            raise _err(f"materials[{i}]", str(err).removeprefix("Elastic: "), source) from None
    if len(mats) == 1:
        reg = scene["materials"][0]["region"]
        mask = None if reg is None else region_mask(mesh, box_tuple(reg))
        if mask is not None and not mask.all():
            raise _err("materials[0].region", f"selects {int(mask.sum())} of the "
                       f"{mesh.nelements} cells: a single material covers every cell (leave "
                       f"region out, or give the rest a material)", source)
        return mats[0]
    masks = [None if m["region"] is None else region_mask(mesh, box_tuple(m["region"]))
             for m in scene["materials"]]
    given = [mk for mk in masks if mk is not None]
    rest = ~np.any(given, axis=0) if given else np.ones(mesh.nelements, bool)
    return [(mat, rest if mk is None else mk) for mat, mk in zip(mats, masks)]


def _holes(scene: dict, source: str) -> tuple[list, list]:
    """The scene's cracks and cavities (geometry objects)."""
    cracks, cavities = [], []
    if not (scene["cracks"] or scene["cavities"]):
        return cracks, cavities
    # geometry loads numba: a scene without cracks or cavities does without it
    from ..geometry import Circle, Crack, Rectangle

    for i, c in enumerate(scene["cracks"]):
        try:
            cracks.append(Crack(np.array(c["points"]), c["tips"], c["name"]))
        except ValueError as err:
            raise _err(f"cracks[{i}]", str(err), source) from None
    for i, c in enumerate(scene["cavities"]):
        try:
            cavities.append(Circle(c["cx"], c["cy"], c["r"]) if c["type"] == "circle"
                            else Rectangle(c["x0"], c["y0"], c["x1"], c["y1"]))
        except ValueError as err:
            raise _err(f"cavities[{i}]", str(err), source) from None
    return cracks, cavities


def _fe_edges(mesh, part: dict, source: str):
    """``partition.fe_edges`` and ``fe_boxes`` as the Model takes them:
    None, "boundary", edge names, or the union's facet indices."""
    names, boxes = part["fe_edges"], part["fe_boxes"]
    if names is not None and "boundary" in names:
        if boxes:
            raise _err("partition.fe_boxes", "fe_edges = \"boundary\" takes the whole boundary "
                                             "already; leave fe_boxes out", source)
        return "boundary"  # the whole boundary of the EFG region
    if not boxes:
        return names
    fac = [mesh.boundaries[e] for e in names or ()]
    tol = 1e-9 * float(np.ptp(mesh.p, axis=1).max())
    mid = mesh.p[:, mesh.facets].mean(axis=1)
    for k, b in enumerate(boxes):
        got = np.intersect1d(np.nonzero(_in_box(mid, b, tol))[0], mesh.boundary_facets())
        if got.size == 0:
            raise _err(f"partition.fe_boxes[{k}]", "selects no boundary facet", source)
        fac.append(got)
    return np.unique(np.concatenate(fac))


def _model(scene: dict, mesh, cracks: list, cavities: list, source: str) -> Model:
    """The scene's Model: partition, materials, cracks and cavities."""
    part = scene["partition"]
    efg = part["efg"]
    efg_region = (None if efg == "none" else (None, None, None, None) if efg == "all"
                  else box_tuple(efg))
    if (cracks or cavities) and efg_region is None:
        raise _err("partition.efg", "cracks and cavities need EFG cells around them; set an "
                                    "EFG box or \"all\"", source)
    fe_edges = _fe_edges(mesh, part, source)
    kw = dict(efg=efg_region, interface="auto" if part["interface"] == "auto" else None,
              fe_edges=fe_edges, ramp=part["ramp"], dmax=part["dmax"],
              efg_gauss=part["efg_gauss"], fe_gauss=part["fe_gauss"], lumping=part["lumping"])
    if cracks or cavities:
        kw.update(cracks=cracks, cavities=cavities,
                  enrich={"none": None, "sqrt": "sqrt-r"}.get(part["enrich"], part["enrich"]),
                  criterion=part["criterion"])
    elif part["enrich"] != "none":
        raise _err("partition.enrich", "enrichment needs cracks", source)
    try:
        materials = _materials(scene, mesh, source)
    except SceneError:
        raise
    except ValueError as err:  # a region the schema let through
        raise _err("materials", str(err), source) from None
    try:
        return Model(mesh, materials, **kw)
    except ValueError as err:
        raise _err("partition", str(err), source) from None


def _load_vector(model: Model, mesh, ld: dict, key: str, source: str) -> ndarray:
    """The (N,) vector of one [[loads]] entry (point, traction or pressure)."""
    try:
        if ld["type"] == "point":
            return model.point_load(np.array(ld["point"])[:, None],
                                    np.array(ld["value"])[:, None])
        fac = _facets(mesh, ld, key, source)
        shape = _profile(mesh, fac, ld["profile"])
        if ld["type"] == "pressure":
            p = ld["value"]
            return model.pressure(fac, (lambda x, s=shape, p=p: p * s(x)))
        t = np.array(ld["value"])
        return model.traction(fac, (lambda x, s=shape, t=t:
                                    t.reshape((2,) + (1,) * (x.ndim - 1)) * s(x)))
    except ValueError as err:
        raise _err(key, str(err), source) from None


def _condition(model: Model, mesh, kind: str, bc: dict, key: str, source: str) -> dict:
    """One [[supports]] or [[motions]] entry as a dict (name, dofs, ...)."""
    nodes = _nodes(mesh, bc, key, source)
    try:
        dofs = model.dofs(nodes=nodes, components=bc["components"])
    except ValueError as err:
        raise _err(key, f"{err}; or set partition.fe_edges", source) from None
    entry = {"name": bc["name"], "dofs": dofs}
    if kind == "motions":
        entry.update(kind=bc["kind"], amplitude=bc["amplitude"], f=time_function(bc["time"]))
    return entry


def build(scene: dict, source: str = "scene") -> Built:
    """Model, loads and boundary conditions of a validated scene."""
    mesh = mesh_of(scene["geometry"])
    cracks, cavities = _holes(scene, source)
    model = _model(scene, mesh, cracks, cavities, source)
    out = Built(model, mesh, cracks=cracks)
    for i, ld in enumerate(scene["loads"]):
        f = time_function(ld["time"])
        out.loads.append((ld["name"], _load_vector(model, mesh, ld, f"loads[{i}]", source), f))
    for kind in ("supports", "motions"):
        for i, bc in enumerate(scene[kind]):
            getattr(out, kind).append(_condition(model, mesh, kind, bc, f"{kind}[{i}]", source))
    return out


def _profile(mesh, fac: ndarray, profile: str):
    """Shape s(x) of a load along its facets: 1, or 1.5·(1 − ξ²) over the
    straight span of the facets (ξ ∈ [−1, 1]; mean 1)."""
    if profile == "uniform":
        return lambda x: np.ones(x.shape[1:])
    p = mesh.p[:, mesh.facets[:, fac].ravel()]
    span = np.ptp(p, axis=1)
    k = int(np.argmax(span))
    lo, hi = p[k].min(), p[k].max()
    return lambda x: 1.5 * (1.0 - ((2 * x[k] - lo - hi) / (hi - lo)) ** 2)
