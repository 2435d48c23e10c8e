"""The scene-file schema (TOML) and its validation.

:func:`validate` checks a parsed scene (nested dicts and lists, as
``tomllib`` gives) against :data:`SCHEMA` and returns a copy with every
default filled in; every problem is reported at once in a
:class:`SceneError`, each line naming the key path (``loads[1].edge``) and
why. Unknown keys are errors (a typo must not be silently ignored).

Tables (see ``docs/scenes.md`` for the full reference):
``[scene]`` name and description; ``[geometry]`` rectangle and node counts
or explicit (graded) coordinates; ``[partition]`` EFG box, interface, FE
edges and EFG options; ``[[materials]]`` by region; ``[[loads]]`` tractions
and pressures on named edges or boxes with a time function;
``[[supports]]`` and ``[[motions]]``; ``[[cracks]]``, ``[[cavities]]``;
``[solver]`` static or explicit; ``[output]`` VTU series, renders,
histories (CSV); ``[[report]]`` checks against reference values;
``[growth]`` (crack growth in explicit runs).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..geometry import Crack
from .kinds import (
    REQUIRED,
    Checked,
    Key,
    Many,
    Table,
    Unsupported,
    boolean,
    integer,
    is_number,
    nonneg,
    number,
    numbers,
    one_of,
    points,
    positive,
    show,
    string,
    strings,
)

EDGES = ("left", "right", "bottom", "top")
#: largest render width or height [pixels] (the render module's limit)
MAX_RENDER_SIDE = 8192
TIME_FUNCTIONS = ("constant", "step", "ramp_hold", "triangle", "table")


class SceneError(ValueError):
    """Errors in a scene file: ``errors`` is a list of (key path, why)."""

    def __init__(self, errors: list[tuple[str, str]], source: str = "scene"):
        self.errors = list(errors)
        self.source = source
        lines = "\n".join(f"  {k}: {why}" if k else f"  {why}" for k, why in self.errors)
        super().__init__(f"{source}: {len(self.errors)} error(s)\n{lines}")


def _box_extra(t, path):
    out = []
    for a, b in (("x0", "x1"), ("y0", "y1")):
        if t.get(a) is not None and t.get(b) is not None and not t[a] < t[b]:
            out.append((f"{path}", f"needs {a} < {b}, got {t[a]} and {t[b]}"))
    return out


BOX = Table({"x0": Key(number, doc="left side (leave out for open)"),
             "x1": Key(number, doc="right side"),
             "y0": Key(number, doc="bottom side"),
             "y1": Key(number, doc="top side")},
            doc="a box of cells (centroid inside) or facets (midpoint inside); open sides "
                "left out", extra=_box_extra)


def _time_extra(t, path):
    kind = t["type"]
    need = {"constant": (), "step": (), "ramp_hold": ("t1",), "triangle": ("t1",),
            "table": ("times", "values")}[kind]
    allowed = {"constant": ("value",), "step": ("t0", "value"),
               "ramp_hold": ("t1", "value"), "triangle": ("t1", "value"),
               "table": ("times", "values")}[kind]
    out = [(f"{path}.{k}", f"is required for type = {kind!r}") for k in need
           if t.get(k) is None]
    out += [(f"{path}.{k}", f"does not apply to type = {kind!r} (it takes {list(allowed)})")
            for k in ("t0", "t1", "value", "times", "values")
            if t.get(k) is not None and k not in allowed]
    if kind == "table" and t.get("times") is not None and t.get("values") is not None \
            and len(t["times"]) != len(t["values"]):
        out.append((f"{path}.values", f"needs as many values as times ({len(t['times'])})"))
    return out


TIME = Table({"type": Key(one_of(*TIME_FUNCTIONS), "constant",
                          "constant, step, ramp_hold, triangle or table"),
              "t0": Key(number, doc="step: switch-on time [s] (0)"),
              "t1": Key(positive, doc="ramp_hold: ramp time; triangle: pulse duration [s]"),
              "value": Key(number, doc="level (1)"),
              "times": Key(numbers(increasing=True), doc="table: times [s]"),
              "values": Key(numbers(), doc="table: values")},
             doc="a time function multiplying the load or motion", extra=_time_extra)


def _where_extra(t, path, what="edge"):
    given = [k for k in ("edge", "box", "point") if t.get(k) is not None]
    if len(given) != 1:
        return [(path, f"give exactly one of edge, box, point (got {given or 'none'})")]
    return []


def _geometry_extra(t, path):
    rect = [k for k in ("x", "y", "nx", "ny") if t.get(k) is not None]
    grid = [k for k in ("x_nodes", "y_nodes") if t.get(k) is not None]
    if grid and rect:
        return [(path, f"give either x, y, nx, ny (a rectangle) or x_nodes, y_nodes (a graded "
                       f"grid), not both (got {rect + grid})")]
    if grid:
        return [(f"{path}.{k}", "is required for a graded grid") for k in ("x_nodes", "y_nodes")
                if t.get(k) is None]
    out = [(f"{path}.{k}", "is required (or give x_nodes and y_nodes)")
           for k in ("x", "y", "nx", "ny") if t.get(k) is None]
    for k in ("x", "y"):
        v = t.get(k)
        if v is not None and not v[0] < v[1]:
            out.append((f"{path}.{k}", f"needs {k}[0] < {k}[1], got {v}"))
    return out


GEOMETRY = Table({
    "x": Key(numbers(2), doc="[x0, x1] extent of the rectangle"),
    "y": Key(numbers(2), doc="[y0, y1]"),
    "nx": Key(integer(1), doc="cells along x"),
    "ny": Key(integer(1), doc="cells along y"),
    "x_ratio": Key(positive, 1.0, "grading: last / first cell width along x"),
    "y_ratio": Key(positive, 1.0, "grading: last / first cell height along y"),
    "x_nodes": Key(numbers(min_len=2, increasing=True), doc="explicit node x coordinates"),
    "y_nodes": Key(numbers(min_len=2, increasing=True), doc="explicit node y coordinates"),
}, doc="the body: a rectangle of quad cells; edges are named left, right, bottom, top",
    extra=_geometry_extra, optional=False)


def _partition_extra(t, path):
    out = []
    if t["efg"] is not None and not isinstance(t["efg"], (dict, str)):
        out.append((f"{path}.efg", "must be \"all\", \"none\" or a box table"))
    return out


def efg_region(v: Any) -> Checked:
    if isinstance(v, str):
        return (v, None) if v in ("all", "none") else (
            None, f"must be \"all\", \"none\" or a box table {{x0 = ..., x1 = ...}}, got {v!r}")
    if isinstance(v, dict):
        return v, None
    return None, f"must be \"all\", \"none\" or a box table, got {show(v)}"


PARTITION = Table({
    "efg": Key(efg_region, "none", "EFG cells: \"none\" (pure FE), \"all\" or a box"),
    "interface": Key(one_of("auto", "none"), "auto", "one layer of interface cells (auto)"),
    "fe_edges": Key(strings(EDGES + ("boundary",)), doc="EFG edges that get interface rows "
                    "with FE nodes (for supports and motions): names or \"boundary\""),
    "fe_boxes": Many(BOX, "boxes of EFG boundary facets (midpoint inside) that get interface "
                          "rows with FE nodes, as fe_edges (e.g. part of an edge)"),
    "ramp": Key(one_of("linear", "cubic"), "linear", "interface ramp"),
    "dmax": Key(positive, 3.5, "EFG support scale"),
    "enrich": Key(one_of("none", "sqrt", "fleming"), "none", "crack-tip enrichment"),
    "lumping": Key(one_of("auto", "rowsum", "hrz"), "auto", "lumped mass of EFG cells: "
                   "\"auto\" (\"hrz\" with enrichment, else \"rowsum\"), \"rowsum\" or \"hrz\""),
    "criterion": Key(one_of("diffraction", "visibility"), "diffraction",
                     "crack weight criterion"),
    "efg_gauss": Key(integer(2), 4, "Gauss points per direction in EFG/interface cells"),
    "fe_gauss": Key(integer(2), 2, "Gauss points per direction in FE cells"),
}, doc="FE / EFG / interface cells and EFG options", extra=_partition_extra)


def _material_extra(t, path):
    return []


MATERIAL = Table({
    "name": Key(string, "", "label"),
    "E": Key(positive, REQUIRED, "Young's modulus [Pa]"),
    "nu": Key(number, REQUIRED, "Poisson's ratio"),
    "rho": Key(positive, 1.0, "density [kg/m³]"),
    "plane": Key(one_of("stress", "strain"), "stress", "plane stress or plane strain"),
    "thickness": Key(positive, 1.0, "out-of-plane thickness [m]"),
    "region": Key(lambda v: (v, None) if isinstance(v, dict) else
                  (None, f"must be a box table, got {show(v)}"),
                  doc="box of cells (leave out on one material: the rest)"),
}, doc="materials by region")

WHERE = {
    "edge": Key(strings(EDGES), doc="named edge(s): left, right, bottom, top"),
    "box": Key(lambda v: (v, None) if isinstance(v, dict) else
               (None, f"must be a box table, got {show(v)}"),
               doc="boundary facets (loads) or nodes (supports) inside a box"),
    "point": Key(numbers(2), doc="[x, y]: the nearest node (supports and motions only)"),
}


def _load_extra(t, path):
    out = _where_extra(t, path)
    if t.get("point") is not None and t["type"] != "point":
        out.append((f"{path}.point", "only point loads act at a point; tractions and "
                                     "pressures act on an edge or box"))
    if t["type"] == "pressure" and not isinstance(t["value"], float):
        out.append((f"{path}.value", "a pressure is one number"))
    if t["type"] in ("traction", "point") and not isinstance(t["value"], list):
        out.append((f"{path}.value", f"a {t['type']} is a pair [x, y]"))
    if t["profile"] != "uniform" and t["type"] == "point":
        out.append((f"{path}.profile", "does not apply to point loads"))
    if t["type"] == "point" and t.get("point") is None and not out:
        out.append((f"{path}.point", "a point load needs point = [x, y] (an edge or a box "
                                     "takes a traction or a pressure)"))
    return out


def number_or_pair(v: Any) -> Checked:
    if is_number(v):
        return number(v)
    return numbers(2)(v)


LOAD = Table({
    "name": Key(string, "load", "label"),
    "type": Key(one_of("traction", "pressure", "point"), "traction",
                "traction (force/area vector), pressure (normal, positive inwards) or a "
                "point force"),
    **WHERE,
    "value": Key(number_or_pair, REQUIRED, "[t_x, t_y] [Pa], pressure [Pa] or [F_x, F_y] [N]"),
    "profile": Key(one_of("uniform", "parabolic"), "uniform",
                   "distribution along the edge: uniform, or parabolic with the same mean"),
    "time": TIME,
}, doc="loads", extra=_load_extra)

SUPPORT = Table({
    "name": Key(string, "support", "label (reactions are recorded under it)"),
    **WHERE,
    "components": Key(one_of("x", "y", "xy"), "xy", "fixed components"),
}, doc="fixed supports (FE nodes)", extra=_where_extra)


def _motion_extra(t, path):
    return _where_extra(t, path)


MOTION = Table({
    "name": Key(string, "motion", "label (reactions are recorded under it)"),
    **WHERE,
    "components": Key(one_of("x", "y", "xy"), "xy", "moved components"),
    "kind": Key(one_of("displacement", "velocity", "acceleration"), "velocity",
                "what is prescribed (static solves take displacement)"),
    "amplitude": Key(number, 1.0, "amplitude [m, m/s or m/s²]"),
    "time": TIME,
}, doc="prescribed motions (FE nodes)", extra=_motion_extra)

def _crack_extra(t, path):
    """The polyline itself (zero-length segments, folds, self-crossings),
    the notch's opening."""
    try:
        Crack(np.array(t["points"]), t["tips"], t["name"])
    except ValueError as err:
        return [(f"{path}.points", str(err))]
    o = t.get("opening")
    if o is not None and not (o[0] >= 0 and o[1] > 0):
        return [(f"{path}.opening", f"needs width ≥ 0 and length > 0 [m], got {o}")]
    if o is not None and not t.get("contact", True):
        return [(f"{path}.opening", "applies to faces in contact (contact = false here)")]
    return []


CRACK = Table({
    "name": Key(string, "crack", "label"),
    "points": Key(points(2), REQUIRED, "polyline [[x, y], ...]"),
    "tips": Key(one_of("both", "start", "end", "none"), "both", "which ends are tips"),
    "contact": Key(boolean, True, "explicit: its faces may touch (solver.contact)"),
    "opening": Key(numbers(2), doc="explicit: [width, length] [m]: the first length from the "
                                   "first vertex is a notch whose faces stand width apart at "
                                   "rest (contact once closed by that; default: touching)"),
}, doc="cracks (in EFG cells)", extra=_crack_extra)


def _cavity_extra(t, path):
    need = {"circle": ("cx", "cy", "r"), "rectangle": ("x0", "y0", "x1", "y1")}[t["type"]]
    out = [(f"{path}.{k}", f"is required for a {t['type']}") for k in need if t.get(k) is None]
    out += [(f"{path}.{k}", f"does not apply to a {t['type']}")
            for k in ("cx", "cy", "r", "x0", "y0", "x1", "y1")
            if t.get(k) is not None and k not in need]
    return out


CAVITY = Table({
    "type": Key(one_of("circle", "rectangle"), REQUIRED, "circle or rectangle"),
    "cx": Key(number), "cy": Key(number), "r": Key(positive, doc="circle: centre and radius"),
    "x0": Key(number), "y0": Key(number), "x1": Key(number),
    "y1": Key(number, doc="rectangle: corners"),
}, doc="cavities (in EFG cells)", extra=_cavity_extra)


def _solver_extra(t, path):
    out = []
    if t["type"] == "explicit" and t.get("t_end") is None:
        out.append((f"{path}.t_end", "is required for an explicit run"))
    if t["type"] == "static":
        out += [(f"{path}.{k}", "applies to explicit runs only")
                for k in ("t_end", "dt", "beta1", "dt_factor") if t.get(k) is not None]
        if t.get("contact"):
            out.append((f"{path}.contact", "applies to explicit runs only"))
    if t.get("beta1") is not None and not 0.5 <= t["beta1"] < 1:
        out.append((f"{path}.beta1", f"must lie in [0.5, 1), got {t['beta1']}"))
    if t.get("dt_factor") is not None and not 0 < t["dt_factor"] <= 1:
        out.append((f"{path}.dt_factor", f"must lie in (0, 1], got {t['dt_factor']}"))
    if t.get("dt") is not None and t.get("dt_factor") is not None:
        out.append((path, "give dt or dt_factor, not both"))
    return out


SOLVER = Table({
    "type": Key(one_of("static", "explicit"), "static", "static solve or explicit dynamics"),
    "t_end": Key(positive, doc="explicit: duration [s]"),
    "dt": Key(positive, doc="explicit: time step [s] (default: dt_factor × stability limit)"),
    "dt_factor": Key(positive, doc="explicit: fraction of the stability limit (0.9)"),
    "beta1": Key(number, doc="explicit: Newmark β₁ in [0.5, 1) (0.5)"),
    "max_steps": Key(integer(1), 100_000_000, "explicit: refuse a run of more steps"),
    "contact": Key(boolean, False, "explicit: frictionless contact of the crack faces (they "
                                   "touch, never pass through; [[cracks]] contact = false "
                                   "leaves a crack out)"),
}, doc="solver", extra=_solver_extra)

RENDER = Table({
    "component": Key(one_of("sigma_xx", "sigma_yy", "sigma_xy", "von_mises"), "von_mises",
                     "stress component"),
    "scale": Key(nonneg, doc="displacement magnification (default: auto)"),
    "width": Key(integer(16, MAX_RENDER_SIDE), 1200, f"pixels (at most {MAX_RENDER_SIDE})"),
    "height": Key(integer(16, MAX_RENDER_SIDE), 600, f"pixels (at most {MAX_RENDER_SIDE})"),
    "file": Key(string, doc="PNG file name (default: render_COMPONENT.png)"),
    "view": Key(numbers(4), doc="[x0, x1, y0, y1] window (default: the whole body)"),
    "range": Key(numbers(2, increasing=True), doc="[low, high] colour range (default: the "
                                                 "data's)"),
    "every": Key(integer(1), doc="explicit: also a frame every so many steps "
                                 "(FILE_NNNN.png)"),
}, doc="pyvista PNG renders of the final state (needs the viz extra)",
    extra=lambda t, p: [] if t.get("view") is None or (
        t["view"][0] < t["view"][1] and t["view"][2] < t["view"][3]) else
    [(f"{p}.view", f"needs x0 < x1 and y0 < y1, got {t['view']}")])

HISTORY = Table({
    "points": Key(points(), doc="[[x, y], ...] points to record"),
    "quantities": Key(strings(("u", "v", "a", "sigma")), ["u"], "u, v, a, sigma"),
    "every": Key(integer(1), 1, "explicit: steps between records"),
    "reactions": Key(strings(), doc="names of supports/motions whose reactions to record"),
    "energy": Key(boolean, False, "explicit: record the energy balance"),
    "sifs": Key(strings(), doc="explicit, without [growth]: crack tips whose K_I, K_II to "
                               "record (sif.csv): a crack's name (its tips) or NAME:start, "
                               "NAME:end"),
    "sif_d": Key(positive, doc="J-domain half side [m] of those records (default 3 nodal "
                               "spacings, less where there is less room)"),
    "K_Ic": Key(positive, doc="toughness [Pa√m] of those records: the chart shows K / K_Ic "
                              "and the summary when each tip first reaches it"),
}, doc="time histories written as CSV")

OUTPUT = Table({
    "folder": Key(string, "out/scene", "output folder (relative to the working directory)"),
    "vtu": Key(boolean, True, "write VTU/PVD files for ParaView"),
    "vtu_every": Key(integer(1), 100, "explicit: steps between VTU files"),
    "plots": Key(boolean, True, "matplotlib charts of the histories"),
    "render": Many(RENDER, "renders"),
    "history": HISTORY,
}, doc="outputs")


def _report_extra(t, path):
    out = []
    if t["type"] == "sif" and t.get("crack") is None:
        out.append((f"{path}.crack", "is required for a sif report"))
    if t["type"] == "displacement" and t.get("point") is None:
        out.append((f"{path}.point", "is required for a displacement report"))
    return out


REPORT = Table({
    "type": Key(one_of("sif", "displacement"), REQUIRED,
                "sif (K_I at a crack tip) or displacement (at a point)"),
    "name": Key(string, "", "label"),
    "crack": Key(string, doc="sif: crack name"),
    "tip": Key(one_of("start", "end"), "end", "sif: which tip"),
    "d": Key(positive, doc="sif: J-domain half side (default 3 nodal spacings, less where "
                           "there is less room)"),
    "point": Key(numbers(2), doc="displacement: [x, y]"),
    "component": Key(one_of("x", "y"), "y", "displacement component"),
    "reference": Key(number, doc="reference value to compare with"),
    "reference_name": Key(string, "reference", "where the reference comes from"),
}, doc="results printed and written to report.csv (static runs)", extra=_report_extra)

def speed_value(v: Any) -> Checked:
    """A crack speed: a positive number (m/s) or "stress" (S3.65)."""
    if v == "stress":
        return v, None
    x, why = positive(v)
    if why:
        return None, f"must be a positive speed in m/s or \"stress\", got {show(v)}"
    return x, None


def _growth_extra(t, path):
    out = []
    if t["L_n"] < t["n_c"] or t["L_n"] % t["n_c"]:
        out.append((f"{path}.L_n", f"must be a multiple of n_c ({t['n_c']}), got {t['L_n']}"))
    S = t.get("release_stages")
    if S is not None and t["release"] == "sudden":
        out.append((f"{path}.release_stages", "needs release = \"gradual\""))
    elif S is not None and t["n_c"] % S:
        out.append((f"{path}.release_stages", f"must divide n_c ({t['n_c']}), got {S}"))
    if t.get("region") is not None:
        r = t["region"]
        if not (r[0] < r[2] and r[1] < r[3]):
            out.append((f"{path}.region", f"needs x0 < x1 and y0 < y1, got {r}"))
    return out


GROWTH = Table({
    "K_Ic": Key(positive, REQUIRED, "fracture toughness [Pa√m]"),
    "speed": Key(speed_value, "stress", "crack speed [m/s], or \"stress\": c_R(K_eq/K_Ic − 1)"),
    "n_c": Key(integer(1), 300, "steps between advances and stiffness updates"),
    "L_n": Key(integer(1), 1500, "steps between criterion checks (a multiple of n_c)"),
    "d": Key(positive, doc="J-domain half side [m] (default 3 nodal spacings, less where "
                           "there is less room)"),
    "region": Key(numbers(4), doc="[x0, y0, x1, y1] where cracks may grow (default: the EFG "
                                   "part)"),
    "segment": Key(nonneg, doc="minimum segment length before a kink [m] (default d/2)"),
    "max_speed": Key(positive, 0.9, "cap of the stress law, × c_R"),
    "sif_every": Key(integer(1), doc="steps between SIF records (default L_n)"),
    "release": Key(one_of("sudden", "gradual"), "gradual",
                   "an advance's change of K and m: at once, or linearly over the next n_c "
                   "steps (K then read when it is complete)"),
    "release_stages": Key(integer(1), doc="stages of a gradual release (divides n_c; "
                                          "default the largest divisor of n_c up to 10)"),
}, doc="crack growth during an explicit run (every crack tip may grow)",
    extra=_growth_extra, absent_none=True)

SCENE = Table({"name": Key(string, "scene", "name"),
               "description": Key(string, "", "one line")}, doc="about the scene")

SCHEMA = Table({
    "scene": SCENE,
    "geometry": GEOMETRY,
    "partition": PARTITION,
    "materials": Many(MATERIAL, min_len=1),
    "loads": Many(LOAD),
    "supports": Many(SUPPORT),
    "motions": Many(MOTION),
    "cracks": Many(CRACK),
    "cavities": Many(CAVITY),
    "solver": SOLVER,
    "output": OUTPUT,
    "report": Many(REPORT),
    "growth": GROWTH,
}, optional=False)


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------


def _validate_table(data, spec: Table, path: str, errors: list) -> dict:
    where = path or "the file"
    if not isinstance(data, dict):
        errors.append((path, f"must be a table, got {show(data)}"))
        return {}
    out = {}
    for key in data:
        if key not in spec.keys:
            near = [k for k in spec.keys if k.lower() == str(key).lower()
                    or _close(str(key), k)]
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            errors.append((_join(path, key), f"unknown key in {where}{hint}; "
                                             f"allowed: {sorted(spec.keys)}"))
    for key, sub in spec.keys.items():
        p = _join(path, key)
        val = data.get(key)
        if isinstance(sub, Unsupported):
            if key in data:
                if sub.handler is not None:
                    out[key] = sub.handler(val, p, errors)
                else:
                    errors.append((p, sub.message))
            continue
        if isinstance(sub, Table):
            if val is None and not sub.optional:
                errors.append((p, "table is required"))
                continue
            if val is None and sub.absent_none:
                out[key] = None
                continue
            out[key] = _validate_table({} if val is None else val, sub, p, errors)
            continue
        if isinstance(sub, Many):
            if val is None:
                val = []
            if isinstance(val, dict):
                errors.append((p, f"must be an array of tables ([[{key}]]), got one table "
                                  f"([{key}])"))
                continue
            if not isinstance(val, list):
                errors.append((p, f"must be an array of tables ([[{key}]]), got {show(val)}"))
                continue
            if len(val) < sub.min_len:
                errors.append((p, f"needs at least {sub.min_len} entry ([[{key}]])"))
            out[key] = [_validate_table(v, sub.table, f"{p}[{i}]", errors)
                        for i, v in enumerate(val)]
            continue
        if val is None:
            if sub.default is REQUIRED:
                errors.append((p, "is required"))
                out[key] = None
            else:
                out[key] = sub.default
            continue
        v, why = sub.check(val)
        if why:
            errors.append((p, why))
            out[key] = None
        else:
            out[key] = v
    if spec.extra is not None and not errors_under(errors, path):
        errors.extend(spec.extra(out, path))
    return out


def errors_under(errors: list, path: str) -> bool:
    return any(k == path or k.startswith(path + ".") or k.startswith(path + "[")
               for k, _ in errors) if path else bool(errors)


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _close(a: str, b: str) -> bool:
    """One edit apart (a typo)."""
    if abs(len(a) - len(b)) > 1 or a == b:
        return False
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b)) == 1 or any(
            a[:i] + a[i + 1] + a[i] + a[i + 2:] == b for i in range(len(a) - 1))
    s, t = (a, b) if len(a) < len(b) else (b, a)
    return any(t[:i] + t[i + 1:] == s for i in range(len(t)))


def _check_boxes(scene: dict, errors: list) -> None:
    """Box tables inside partition, materials, loads and BCs."""
    def box(v, p):
        got = _validate_table(v, BOX, p, errors)
        v.clear()
        v.update(got)

    part = scene.get("partition") or {}
    if isinstance(part.get("efg"), dict):
        box(part["efg"], "partition.efg")
    for name in ("materials", "loads", "supports", "motions"):
        for i, t in enumerate(scene.get(name) or []):
            for key in ("region", "box"):
                if isinstance(t.get(key), dict):
                    box(t[key], f"{name}[{i}].{key}")


def _check_references(scene: dict, errors: list) -> None:
    mats = scene.get("materials") or []
    norgn = [i for i, m in enumerate(mats) if m.get("region") is None]
    if len(mats) > 1 and len(norgn) > 1:
        errors.append(("materials", f"with several materials at most one may leave out "
                                    f"region (the rest); materials {norgn} do"))
    names = [c.get("name") for c in scene.get("cracks") or []]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        errors.append(("cracks", f"crack names must be unique; repeated: {dup}"))
    bcs = [t.get("name") for k in ("supports", "motions") for t in scene.get(k) or []]
    dup = sorted({n for n in bcs if bcs.count(n) > 1})
    if dup:
        errors.append(("supports", f"support and motion names must be unique; repeated: {dup}"))
    for i, r in enumerate(scene.get("report") or []):
        if r.get("type") == "sif" and r.get("crack") is not None and r["crack"] not in names:
            errors.append((f"report[{i}].crack", f"no crack named {r['crack']!r}; there are "
                                                 f"{names}"))
    hist = (scene.get("output") or {}).get("history") or {}
    for k, name in enumerate(hist.get("reactions") or []):
        if name not in bcs:
            errors.append((f"output.history.reactions[{k}]", f"no support or motion named "
                                                             f"{name!r}; there are {bcs}"))
    solver = scene.get("solver") or {}
    _check_sif_tips(scene, hist, errors)
    if solver.get("type") == "static":
        for i, m in enumerate(scene.get("motions") or []):
            if m.get("kind") != "displacement":
                errors.append((f"motions[{i}].kind", "a static solve takes displacement "
                                                     f"motions only, got {m.get('kind')!r}"))
        if hist.get("energy"):
            errors.append(("output.history.energy", "applies to explicit runs only"))
        for i, r in enumerate((scene.get("output") or {}).get("render") or []):
            if r.get("every") is not None:
                errors.append((f"output.render[{i}].every", "applies to explicit runs only"))
        for name in ("loads", "motions"):
            for i, t in enumerate(scene.get(name) or []):
                if (t.get("time") or {}).get("type", "constant") != "constant":
                    errors.append((f"{name}[{i}].time", "a static solve takes constant loads "
                                   "and motions (time functions apply to explicit runs)"))
    if solver.get("contact") and not any(c.get("contact", True)
                                          for c in scene.get("cracks") or []):
        errors.append(("solver.contact", "there are no cracks whose faces could touch "
                                         "([[cracks]] with contact = true)"))
    if scene.get("growth") is not None:
        if solver.get("type") != "explicit":
            errors.append(("growth", "crack growth needs an explicit run ([solver] type = "
                                     "\"explicit\")"))
        if not names:
            errors.append(("growth", "there are no cracks to grow ([[cracks]])"))
    if solver.get("type") == "explicit" and scene.get("report"):
        errors.append(("report", "reports apply to static runs (use output.history for "
                                 "explicit runs)"))


def sif_tip(entry: str) -> tuple[str, str | None]:
    """``"NAME"`` → (NAME, None: all its tips); ``"NAME:start"`` / ``"NAME:end"``
    → (NAME, which)."""
    name, sep, which = entry.rpartition(":")
    return (name, which) if sep and which in ("start", "end") else (entry, None)


def _check_sif_tips(scene: dict, hist: dict, errors: list) -> None:
    """``output.history.sifs``: tips that exist, an explicit run without growth."""
    if not hist.get("sifs"):
        for k in ("sif_d", "K_Ic"):
            if hist.get(k) is not None:
                errors.append((f"output.history.{k}", "applies to output.history.sifs"))
        return
    if (scene.get("solver") or {}).get("type") != "explicit":
        errors.append(("output.history.sifs", "applies to explicit runs (a static run reports "
                                              "K with [[report]] type = \"sif\")"))
    if scene.get("growth") is not None:
        errors.append(("output.history.sifs", "with [growth] the SIFs of every tip are "
                                              "recorded already (sif.csv); leave sifs out"))
    tips = {c.get("name"): c.get("tips") for c in scene.get("cracks") or []}
    for k, entry in enumerate(hist["sifs"]):
        name, which = sif_tip(entry)
        if name not in tips:
            errors.append((f"output.history.sifs[{k}]", f"no crack named {name!r}; there are "
                                                       f"{list(tips)}"))
        elif tips[name] == "none" or (which is not None and tips[name] not in ("both", which)):
            errors.append((f"output.history.sifs[{k}]", f"crack {name!r} has tips = "
                                                       f"{tips[name]!r}: no {which or 'tip'}"))


def validate(data: dict, source: str = "scene") -> dict:
    """A validated copy of a parsed scene with all defaults; SceneError
    listing every problem otherwise."""
    errors: list = []
    out = _validate_table(data, SCHEMA, "", errors)
    _check_boxes(out, errors)
    _check_references(out, errors)
    if errors:
        raise SceneError(errors, source)
    return out
