"""The seed's three-point-bend concrete beam (S5.2–5.3; John & Shah 1990;
Organ 1996; REFERENCES §9).

A 9 × 3 × 1 in plane-stress beam on two supports 8 in apart, loaded at
mid-top by a velocity ramp v(t) = v₀t/t₁ (then v₀) on ten FE nodes, with a
3/32 in crack at midspan and a notch from the bottom at the offset γ·4 in
from midspan. FE | interface | EFG | interface | FE along the beam (seed's
x-ranges on 74 × 25 nodes), the top load nodes made FE nodes by a row of
interface cells (seed §4.2.2). Whether the notch crack, the midspan crack
or both grow depends on γ (seed Table 5.11: 0.672 notch, 0.705 both,
0.734 midspan).

Where the seed is silent or illegible, the experiment and an accurate K
govern, never the seed's table (docs/fracture.md sets the outcome beside
Table 5.11 and the experiment):

- the notch is John & Shah's ``NOTCH`` = 3/4 in = 0.25 D (the experiment
  and the Abaqus benchmark of the same beam; the seed's "… of an inch" is
  illegible); ``notch=0.5 * INCH`` gives the ½-in variant;
- K comes from Fleming's enrichment with HRZ lumping (``MODEL_OPTIONS``;
  the midspan crack's static K within a few per cent of 1.122σ√(πa),
  where diffraction without enrichment reads 14 % low and the seed's
  visibility 16 % high); ``model_options={"enrich": None, "lumping":
  "auto"}`` gives the linear basis, ``{"criterion": "visibility", ...}``
  the seed's criterion;
- an advance is released gradually over the ``N_C`` = 300 steps that
  follow (the seed's S5.3 update interval): read right after a sudden
  advance of 1.15 nodal spacings (0.2 c_R at 300 steps) K is 20–27 % low
  on Freund's plate, released gradually within 5 % (docs/fracture.md);
  ``release="sudden"`` gives the seed's scheme back; ``contact=True``
  lets the crack faces touch (opt-in: the scenes' tables are measured
  without it, docs/fracture.md);
- the constant crack speed is ``CONSTANT_SPEED`` = 0.2 c_R (Organ's
  variable-speed runs averaged 19 % of c_R); the supports sit on the
  nearest nodes (7.96 in apart on 74 nodes); FE cells use 2×2 Gauss
  points (the seed's 1×1 needs hourglass control, which we do not have);
  the seed's left interface, [0.0188, 0.0251] m, is two cells wide on 74
  nodes: the inner column has no FE node, so its ramp would be 0
  everywhere, and it is EFG here.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import skfem

from ..fracture.growth import CrackGrowth
from ..geometry import Crack
from ..materials import Elastic
from ..model import Model
from ..solvers.explicit import Explicit, Motion, Support
from ..solvers.recorders import ReactionHistory
from ..solvers.timefunctions import RampHold
from .metrics import fracture_metrics

INCH = 0.0254
LENGTH, DEPTH, THICKNESS = 9 * INCH, 3 * INCH, 1 * INCH
SPAN = 8 * INCH
CONCRETE = Elastic(E=31.37e9, nu=0.2, rho=2400.0, plane="stress", thickness=THICKNESS)
K_IC = 0.8e6  # Pa√m
CONSTANT_SPEED = 0.2  # × c_R
FE_X = (0.0188, 0.2098)      # FE: x < 0.0188 and x > 0.2098 (m)
EFG_X = (0.0219, 0.2067)     # EFG between; one column of interface cells each side
LOAD_WIDTH = 0.0282          # m, ten nodes at mid-top
V0, T1 = 0.06, 196e-6        # m/s, s
NOTCH = 0.75 * INCH          # John & Shah's notch (illegible in the seed; see above)
N_C = 300                    # steps between stiffness updates (the seed's S5.3)
#: the model's options of the default beam (Fleming's enrichment, HRZ mass)
MODEL_OPTIONS = {"dmax": 3.5, "efg_gauss": 4, "fe_gauss": 2, "enrich": "fleming",
                 "lumping": "hrz"}


@dataclass
class BeamSetup:
    """Everything a run needs: model, solver, growth driver, cracks, load."""

    model: object
    solver: object
    growth: object
    cracks: list
    load: str
    supports: str
    dx: float


def build(gamma: float = 0.672, speed: str | float = "constant", nx: int = 74, ny: int = 25,
          dt_factor: float = 1 / 30, n_c: int = N_C, L_n: int = 1500, d_factor: float = 1.5,
          notch: float = NOTCH, midspan: float = 3 / 32 * INCH, beta1: float = 0.99,
          sif_every: int | None = None, material: Elastic = CONCRETE,
          K_Ic: float = K_IC, model_options: dict | None = None,
          release: str = "gradual", contact: bool = False) -> BeamSetup:
    """Model, solver and growth driver of the beam.

    gamma : notch offset from midspan as a fraction of half the span (0…1).
    speed : "constant" (``CONSTANT_SPEED`` × c_R), "stress" (S3.65) or m/s.
    nx, ny : nodes along and across (seed 74 × 25).
    dt_factor : Δt = dt_factor · h_min/c_d (seed 1/30).
    n_c, L_n : steps between stiffness updates / criterion checks (seed S5.3:
        ``N_C`` = 300, 1500).
    d_factor : J-domain half side in nodal spacings (seed 1.5).
    sif_every : steps between SIF records (default n_c; the criterion
        still acts every L_n).
    model_options : :class:`Model` arguments over ``MODEL_OPTIONS`` (criterion,
        enrich, lumping, dmax…).
    release : how an advance's change of K and m is applied ("gradual" or
        "sudden", :class:`CrackGrowth`); contact : crack-face contact
        (:mod:`skfem_efg.fracture.contact`; off by default).
    """
    if not 0 < gamma < 1:
        raise ValueError(f"gamma must lie in (0, 1), got {gamma}")
    if nx < 20 or ny < 8:
        raise ValueError(f"the beam needs at least 20 × 8 nodes, got {nx} × {ny}")
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, LENGTH, nx), np.linspace(0, DEPTH, ny))
    dx = LENGTH / (nx - 1)
    centre = LENGTH / 2

    def efg(c):
        return (c[0] > EFG_X[0]) & (c[0] < EFG_X[1])

    def load_edge(x):
        return np.isclose(x[1], DEPTH) & (np.abs(x[0] - centre) < 0.5 * LOAD_WIDTH + 1e-3 * dx)

    x_notch = centre - gamma * SPAN / 2
    cracks = [Crack(np.array([[centre, 0.0], [centre, midspan]]), tips="end", name="midspan"),
              Crack(np.array([[x_notch, 0.0], [x_notch, notch]]), tips="end", name="notch")]
    options = {**MODEL_OPTIONS, **(model_options or {})}
    model = Model(mesh, material, efg=efg, interface="auto", fe_edges=load_edge,
                  cracks=cracks, **options)
    top = np.nonzero(load_edge(mesh.p))[0]
    p = mesh.p
    bottom = np.nonzero(np.isclose(p[1], 0.0))[0]
    sup = [bottom[np.argmin(np.abs(p[0, bottom] - (centre + s * SPAN / 2)))] for s in (-1, 1)]
    motions = [Motion(model.dofs(nodes=top, components="y"), "velocity", -V0, RampHold(T1),
                      name="load"),
               Support(model.dofs(nodes=np.array(sup), components="y"), name="supports")]
    h_min = min(dx, DEPTH / (ny - 1))
    dt = dt_factor * h_min / material.c_d
    solver = Explicit.from_model(model, dt=dt, beta1=beta1, motions=motions,
                                 contact=_contact(model) if contact else None)
    if speed == "constant":
        v = CONSTANT_SPEED * material.c_R
    elif speed == "stress":
        v = "stress"
    else:
        v = float(speed)
    growth = CrackGrowth(model, K_Ic, speed=v, n_c=n_c, L_n=L_n, d=d_factor * dx,
                         sif_every=n_c if sif_every is None else sif_every, release=release)
    return BeamSetup(model, solver, growth, cracks, "load", "supports", dx)


def run(gamma: float = 0.672, speed: str | float = "constant", t_end: float = 1.5e-3,
        progress: bool = False, checkpoint: str | None = None, recorders=(), **kw) -> dict:
    """Run the beam to ``t_end`` (s). Returns histories (reaction at the load
    and the supports, the supports' also per node: ``each`` columns left,
    right; SIFs per tip), crack paths, which crack grew, the peak
    load reaction (N) and the run-time split (s). ``recorders``: more
    recorders, or a callable setup -> recorders (to attach output to the
    model built here)."""
    t0 = time.perf_counter()
    setup = build(gamma, speed, **kw)
    t_build = time.perf_counter() - t0
    solver, growth = setup.solver, setup.growth
    every = max(1, setup.growth.n_c // 10)
    extra = list(recorders(setup) if callable(recorders) else recorders)
    recs = [ReactionHistory("load", every=every, name="load"),
            ReactionHistory("supports", every=every, name="supports", each=True), *extra]
    t1 = time.perf_counter()
    res = solver.run(t_end=t_end, recorders=recs, driver=growth, progress=progress,
                     checkpoint=checkpoint)
    t_run = time.perf_counter() - t1
    grown = {t.crack: t.length for t in growth.tips}
    which = [name for name, length in grown.items() if length > 0]
    label = "both" if len(which) == 2 else (which[0] if which else "none")
    load = res.histories["load"]
    return {
        "gamma": gamma, "speed": speed, "setup": setup, "result": res,
        "sif": res.histories["growth"], "tips": [(t.crack, t.which) for t in growth.tips],
        "load": load, "supports": res.histories["supports"],
        "peak_load": float(np.max(np.abs(load["force"][:, 1]))),
        "paths": growth.paths(), "grown": grown, "grew": label, "stops": growth.stops,
        "time": {"build": t_build, "run": t_run, "updates": growth.timing["updates"],
                 "sifs": growth.timing["sifs"],
                 "steps": t_run - growth.timing["updates"] - growth.timing["sifs"]},
        "steps": res.state.step, "dt": solver.dt,
    }


STUDY_PARAMETERS = {"gamma", "speed", "nx", "ny", "dt_factor", "n_c", "L_n", "d_factor",
                    "notch", "beta1", "t_end", "dmax", "efg_gauss", "enrich", "criterion",
                    "release", "contact"}


def beam_scene(params: dict, folder: str | Path) -> dict:
    """Study scene (see :mod:`skfem_efg.studies`; the seed's parameter study,
    S5.2): the beam with parameters among ``STUDY_PARAMETERS`` (``notch`` in
    inches; ``dmax``, ``efg_gauss``, ``enrich``, ``criterion`` go to the
    model). Metrics per crack (``notch_…``, ``midspan_…``: peak K_I and its
    time, initiation time, crack length and chord angle, the first
    segment's angle), which crack grew, the peak load (N) over the run and
    up to 100 µs after the first initiation, the run-time split; artefacts ``sif.csv`` (the SIF
    history) and ``paths.json``."""
    unknown = set(params) - STUDY_PARAMETERS
    if unknown:
        raise ValueError(f"beam_scene: unknown parameters {sorted(unknown)}; known "
                         f"{sorted(STUDY_PARAMETERS)}")
    p = dict(params)
    model_options = {k: p.pop(k) for k in ("dmax", "efg_gauss", "enrich", "criterion") if k in p}
    if "notch" in p:
        p["notch"] = float(p["notch"]) * INCH
    r = run(model_options=model_options, **p)
    s = r["sif"]
    running_any = (s["running"] > 0).any(axis=1)
    first = float(s["t"][np.argmax(running_any)]) if running_any.any() else np.inf
    window = r["load"]["t"] <= first + 100e-6
    out = {"grew": r["grew"], "peak_load_N": r["peak_load"], "steps": r["steps"],
           "peak_load_at_start_N": float(np.max(np.abs(r["load"]["force"][window, 1]))),
           **{f"time_{k}_s": v for k, v in r["time"].items()}}
    for k, (name, _) in enumerate(r["tips"]):
        running = s["running"][:, k] > 0
        start = float(s["t"][np.argmax(running)]) if running.any() else None
        n0 = len(r["setup"].cracks[k].points)
        e = r["paths"][name][min(n0, len(r["paths"][name]) - 1)] - r["paths"][name][n0 - 1]
        out[f"{name}_first_angle_deg"] = (float(np.degrees(np.arctan2(e[1], e[0])))
                                          if r["grown"][name] > 0 else None)
        KI = np.nan_to_num(s["KI"][:, k], nan=-np.inf)
        tip0 = r["setup"].cracks[k].points[-1]
        path = np.vstack([tip0, r["paths"][name][len(r["setup"].cracks[k].points):]])
        m = fracture_metrics(s["t"], np.where(np.isfinite(KI), KI, np.nanmin(s["KI"][:, k])),
                             path, start)
        out.update({f"{name}_{key}": val for key, val in m.items()})
    folder = Path(folder)
    header = "t," + ",".join(f"{n}_KI,{n}_KII" for n, _ in r["tips"])
    rows = np.column_stack([s["t"]] + [c for k in range(len(r["tips"]))
                                       for c in (s["KI"][:, k], s["KII"][:, k])])
    np.savetxt(folder / "sif.csv", rows, delimiter=",", header=header, comments="")
    (folder / "paths.json").write_text(json.dumps({k: v.tolist() for k, v in r["paths"].items()}))
    return out


def _contact(model):
    """The crack faces' contact points (the fracture package only here)."""
    from ..fracture.contact import face_contact

    return face_contact(model)
