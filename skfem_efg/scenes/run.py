"""Running a scene: a static solve or an explicit run, then its outputs.

:func:`run_scene` checks the output folder and (when renders are asked
for) pyvista before any work, builds the model (:mod:`.build`), solves,
and writes into the output folder, each file atomically:

- ``NAME.pvd`` + VTU files (:mod:`skfem_efg.output.vtk`);
- ``render_COMPONENT.png`` renders of the final state;
- ``history.csv`` (points), ``reactions.csv``, ``energy.csv`` and their
  charts (explicit); ``points.csv`` and ``reactions.csv`` (static);
- the cracks' ``sif.csv``, ``cracks.csv`` and charts (:mod:`.crackrun`);
- ``summary.json`` (explicit): steps, peak reactions, the cracks' summary;
- ``report.csv``: the ``[[report]]`` values against their references.
"""

from __future__ import annotations

import json
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..files import check_folder, write_atomically, write_csv
from ..output import plots
from ..output.render import RenderSeries, import_pyvista, render
from ..output.vtk import VTKSeries, write_state
from ..solvers.errors import BlowUpError, LumpedMassError, TimeStepError
from ..solvers.explicit import Explicit, Load, Motion
from ..solvers.recorders import EnergyHistory, PointHistory, ReactionHistory
from . import crackrun, limits
from .build import build
from .overrides import UserError, apply_override
from .schema import SceneError, validate
from .tomlfile import load

#: the file a failed run leaves in its output folder when it wrote files
FAILED = "FAILED.txt"


#: estimated run time [s] above which a run is announced with a warning
ETA_WARN = 2 * 3600.0


class SceneRunError(RuntimeError):
    """A scene run that failed on a numerical consequence of a key's value
    (not an input error: the key was valid before the run); ``errors`` is a
    list of (key path, why), as in :class:`SceneError`."""

    def __init__(self, errors: list[tuple[str, str]], source: str = "scene"):
        self.errors = list(errors)
        self.source = source
        super().__init__(f"{source}: " + "; ".join(f"{k}: {why}" for k, why in self.errors))


#: what a lumped-mass error of a scene adds to its reason
LUMPING_HINT = ('row sums of enriched shape functions can be negative; lumping = "hrz" '
                '(the default "auto" with enrichment) keeps every mass positive')


#: what a blow-up of a growing scene with Fleming's basis adds to its message
FLEMING_GROWTH_HINT = ('partition.enrich = "fleming": the step is kept between crack '
                       "updates while an update can lower the stability limit; lower "
                       'solver.dt_factor, or grow cracks with enrich = "sqrt" or "none"')


@dataclass
class SceneResult:
    """What a run produced: the model, final DOFs, report rows
    (dicts name, type, value, reference, reference_name, error), files
    written and the wall time."""

    model: object
    u: np.ndarray
    reports: list = field(default_factory=list)
    files: list = field(default_factory=list)
    seconds: float = 0.0
    result: object = None  # the Explicit Result for explicit runs
    summary: dict = field(default_factory=dict)  # explicit runs: as in summary.json


def load_scene(path: str | Path, overrides: Sequence[str] = ()) -> dict:
    """Read and validate a scene file; ``overrides`` are ``"key.path=VALUE"``
    strings as for ``skfem-efg run --set``. SceneError on any problem."""
    data = load(path)
    for text in overrides:
        try:
            apply_override(data, text)
        except UserError as err:
            raise SceneError([("", str(err))], str(path)) from None
    return validate(data, str(path))


def run_scene(scene: dict, source: str = "scene", folder: str | Path | None = None,
              progress: bool | None = None,
              echo: Callable[[str], object] | None = print) -> SceneResult:
    """Run a validated scene; ``folder`` overrides ``output.folder``;
    ``echo`` receives the summary lines (None: silent). Everything drawn or
    written after the run (renders, VTK) shows the cracks the model holds
    then (``model.cracks``), grown or not."""
    say = echo if echo is not None else (lambda *_: None)
    out = scene["output"]
    limits.check(scene, source)  # memory, points, steps: before the folder is made
    folder = check_folder(out["folder"] if folder is None else folder)
    if out["render"]:
        import_pyvista()  # ImportError with the install hint before any work
    before = _listing(folder)
    try:
        return _run(scene, source, folder, progress, say)
    except BaseException as err:
        _mark_failed(folder, before, err)
        raise


def _listing(folder: Path) -> dict:
    return {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}


def _mark_failed(folder: Path, before: dict, err: BaseException) -> None:
    """After a failed run that wrote files: FAILED.txt naming the error and
    the files this run wrote (each complete, the set not)."""
    now = _listing(folder)
    new = sorted(n for n, t in now.items() if before.get(n) != t and n != FAILED)
    if not new:
        return
    text = (f"this run failed: {type(err).__name__}: {err}\n"
            f"files it wrote before failing (complete, but not a full result):\n"
            + "".join(f"  {n}\n" for n in new))
    write_atomically(folder / FAILED, lambda tmp: Path(tmp).write_text(text))


def _run(scene: dict, source: str, folder: Path, progress, say) -> SceneResult:
    out = scene["output"]
    t0 = time.perf_counter()
    built = build(scene, source)
    model = built.model
    name = scene["scene"]["name"]
    say(f"{name}: {model.partition.summary()}, {model.N} DOFs")
    if scene["solver"]["type"] == "static":
        res = _static(scene, built, folder, source, say)
    else:
        res = _explicit(scene, built, folder, progress, say, source)
    for k, r in enumerate(out["render"]):
        file = _render_file(r, k, source)
        res.files.append(render(folder / file, model, res.u, r["component"], scale=r["scale"],
                                cracks=model.cracks, window_size=(r["width"], r["height"]),
                                title=f"{name}: {r['component']}", view=r["view"],
                                clim=r["range"]))
    res.seconds = time.perf_counter() - t0
    (folder / FAILED).unlink(missing_ok=True)  # a complete run: no stale mark
    say(f"wrote {len(res.files)} file(s) to {folder} in {res.seconds:.2f} s")
    return res


# --------------------------------------------------------------------------


def _render_file(r: dict, k: int, source: str) -> str:
    file = r["file"] or f"render_{r['component']}.png"
    if not file.endswith(".png") or "/" in file:
        raise SceneError([(f"output.render[{k}].file", f"must be a plain file name ending in "
                                                      f".png, got {file!r}")], source)
    return file


def _static(scene, built, folder: Path, source: str, say) -> SceneResult:
    model = built.model
    K = model.stiffness()
    f = np.zeros(model.N)
    for _, vec, tf in built.loads:
        f += vec * tf(0.0)
    D, x = [], np.zeros(model.N)
    for s in built.supports:
        D.append(s["dofs"])
    for m in built.motions:
        D.append(m["dofs"])
        x[m["dofs"]] = m["amplitude"] * m["f"](0.0)
    D = np.unique(np.concatenate(D)) if D else None
    u = model.solve(K, f, D=D, x=x if D is not None else None)
    res = SceneResult(model, u)
    out = scene["output"]
    stem = scene["scene"]["name"]
    if out["vtu"]:
        res.files.append(write_state(folder / f"{stem}.pvd", model, u, cracks=model.cracks))
    hist = out["history"]
    if hist["points"]:
        pts = np.array(hist["points"]).T
        uh = model.displacement(u, pts)
        s = model.stress(u, pts)
        rows = [[*pts[:, i], *uh[:, i], *s[:, i]] for i in range(pts.shape[1])]
        res.files.append(write_csv(folder / "points.csv", ["x", "y", "u_x", "u_y", "sigma_xx",
                                                            "sigma_yy", "sigma_xy"], rows))
    if hist["reactions"]:
        r = K @ u - f
        rows = []
        for bc in built.supports + built.motions:
            if bc["name"] in hist["reactions"]:
                d = bc["dofs"]
                rows.append([bc["name"], r[d[d % 2 == 0]].sum(), r[d[d % 2 == 1]].sum()])
                say(f"  reaction {bc['name']}: ({rows[-1][1]:.6g}, {rows[-1][2]:.6g})")
        res.files.append(write_csv(folder / "reactions.csv", ["name", "R_x", "R_y"], rows))
    for i, rep in enumerate(scene["report"]):
        res.reports.append(_report(rep, built, u, f"report[{i}]", source))
    if res.reports:
        for r in res.reports:
            line = f"  {r['name']}: {r['value']:.6g}"
            if r["reference"] is not None and r["error"] is not None:
                line += (f" ({r['reference_name']} {r['reference']:.6g}, "
                         f"{r['error']:+.3%})")
            elif r["reference"] is not None:  # a zero reference: no relative error
                line += f" ({r['reference_name']} 0, difference {r['value']:+.6g})"
            say(line)
        res.files.append(write_csv(folder / "report.csv",
                                    ["name", "type", "value", "reference", "reference_name",
                                     "relative_error"],
                                    [[r["name"], r["type"], r["value"], r["reference"],
                                      r["reference_name"], r["error"]] for r in res.reports]))
    return res


def _report(rep: dict, built, u, key: str, source: str) -> dict:
    model = built.model
    if rep["type"] == "sif":
        from ..fracture import stress_intensity  # numba: fracture loads the MLS kernels

        crack = next(c for c in model.cracks if c.name == rep["crack"])
        try:
            KI, KII = stress_intensity(model, u, crack, rep["tip"], rep["d"],
                                       others=model.cracks)
        except ValueError as err:
            raise SceneError([(key, str(err))], source) from None
        value = KI
        name = rep["name"] or f"K_I {crack.name} {rep['tip']}"
    else:
        try:
            value = float(model.displacement(u, np.array(rep["point"])[:, None])[
                "xy".index(rep["component"]), 0])
        except ValueError as err:
            raise SceneError([(f"{key}.point", str(err))], source) from None
        name = rep["name"] or f"u_{rep['component']} at {rep['point']}"
    ref = rep["reference"]
    err = None if ref in (None, 0.0) else value / ref - 1.0
    return {"name": name, "type": rep["type"], "value": float(value), "reference": ref,
            "reference_name": rep["reference_name"], "error": err}


def _solver(scene: dict, built, source: str) -> Explicit:
    """The explicit integrator of a scene; SceneError naming ``solver.dt``
    for a time step above the stability limit, else ``solver``."""
    sv = scene["solver"]
    motions = [Motion(m["dofs"], m["kind"], m["amplitude"], m["f"], m["name"])
               for m in built.motions]
    motions += [Motion(s["dofs"], "displacement", 0.0, 1.0, s["name"]) for s in built.supports]
    loads = [Load(vec, tf, name) for name, vec, tf in built.loads]
    kw = {"beta1": 0.5 if sv["beta1"] is None else sv["beta1"]}
    if sv["dt"] is not None:
        kw["dt"] = sv["dt"]
    elif sv["dt_factor"] is not None:
        kw["safety"] = sv["dt_factor"]
    try:
        m = built.model.mass()
    except ValueError as err:  # the chosen lumping fails on this model
        raise SceneError([("partition.lumping", f"{err}; {LUMPING_HINT}")], source) from None
    touching = [c for c, spec in zip(built.cracks, scene.get("cracks") or [])
                if spec.get("contact", True)]
    if touching and sv.get("contact"):
        from ..fracture.contact import face_contact  # the fracture package only here

        try:
            openings = {c.name: tuple(spec["opening"]) for c, spec
                        in zip(built.cracks, scene.get("cracks") or [])
                        if spec.get("contact", True) and spec.get("opening") is not None}
            kw["contact"] = face_contact(built.model, touching, openings=openings)
        except ValueError as err:
            raise SceneError([("solver.contact", str(err))], source) from None
    try:
        return Explicit(built.model.stiffness(), m, loads=loads, motions=motions, **kw)
    except LumpedMassError as err:
        raise SceneError([("partition.lumping", f"{err}; {LUMPING_HINT}")], source) from None
    except TimeStepError as err:
        raise SceneError([("solver.dt", err.reason)], source) from None
    except ValueError as err:
        raise SceneError([("solver", str(err))], source) from None


def _recorders(scene: dict, model, folder: Path, source: str) -> tuple[list, VTKSeries | None]:
    """The recorders the ``[output]`` table asks for, and the VTK series
    among them (None without one)."""
    out = scene["output"]
    hist = out["history"]
    recs = []
    vtk = None
    if out["vtu"]:
        vtk = VTKSeries(model, folder, every=out["vtu_every"], name=scene["scene"]["name"],
                        cracks=lambda: model.cracks)
        recs.append(vtk)
    for k, r in enumerate(out["render"]):
        if r["every"] is not None:
            recs.append(RenderSeries(model, folder, r["every"],
                                     _render_file(r, k, source)[:-4], cracks=lambda: model.cracks,
                                     component=r["component"], scale=r["scale"],
                                     window_size=(r["width"], r["height"]), view=r["view"],
                                     clim=r["range"]))
    if hist["points"]:
        recs.append(PointHistory(model, np.array(hist["points"]).T, hist["quantities"],
                                 every=hist["every"], name="points"))
    for r in hist["reactions"] or []:
        recs.append(ReactionHistory(r, every=hist["every"], name=f"reaction {r}"))
    if hist["energy"]:
        recs.append(EnergyHistory(every=hist["every"]))
    return recs, vtk


def _explicit(scene, built, folder: Path, progress, say, source: str) -> SceneResult:
    model = built.model
    sv = scene["solver"]
    solver = _solver(scene, built, source)
    steps = int(np.ceil(sv["t_end"] / solver.dt - 1e-9))
    out = scene["output"]
    _announce(scene, solver, steps, source, say)
    recs, vtk = _recorders(scene, model, folder, source)
    sifs = crackrun.sif_recorder(scene, built)
    recs += [sifs] if sifs is not None else []
    starts = crackrun.tip_starts(built)
    growth = crackrun.growth_driver(scene, built, source)  # the recorders see the grown cracks
    try:
        result = solver.run(t_end=sv["t_end"], recorders=recs, driver=growth, progress=progress)
    except LumpedMassError as err:  # a crack update made the lumped mass non-positive
        raise SceneRunError([("partition.lumping", f"after a crack update: {err}; "
                                                   f"{LUMPING_HINT}")], source) from None
    except BlowUpError as err:
        if growth is None or scene["partition"]["enrich"] != "fleming":
            raise
        raise BlowUpError(f"{err}; {FLEMING_GROWTH_HINT}", err.step, err.t, err.state) from None
    res = SceneResult(model, result.state.u, result=result)
    res.summary = {"steps": result.state.step, "t": result.state.t, "dt": solver.dt}
    if growth is not None:
        files, res.summary["growth"] = crackrun.growth_outputs(
            growth, result.histories["growth"], starts, folder, out["plots"], say)
        res.files += files
    if sifs is not None:
        files, res.summary["sifs"] = crackrun.sif_outputs(
            sifs, result.histories["sif"], out["history"]["K_Ic"], folder, out["plots"], say)
        res.files += files
    if vtk is not None:
        res.files.append(vtk.pvd)
    H = result.histories
    if "points" in H:
        res.files.append(_points_csv(H["points"], out["history"]["quantities"], folder))
    react = {k.removeprefix("reaction "): v for k, v in H.items() if k.startswith("reaction ")}
    if react:
        res.files += _reaction_outputs(react, folder, out["plots"])
        res.summary["peak_reaction_N"] = {n: np.abs(v["force"]).max(axis=0).tolist()
                                          for n, v in react.items()}
    if "energy" in H:
        res.files += _energy_outputs(H["energy"], folder, out["plots"], say)
    text = json.dumps(res.summary, indent=1)
    res.files.append(write_atomically(folder / "summary.json",
                                      lambda tmp: Path(tmp).write_text(text)))
    say(f"  {result.state.step} steps to t = {result.state.t:.4g} s")
    return res


def _announce(scene: dict, solver: Explicit, steps: int, source: str, say) -> None:
    """Refuse more than solver.max_steps; print the step count, the ETA
    (from two timed steps on a scratch state) and the output volume; warn
    above the thresholds of :mod:`.limits` (or an ETA above ETA_WARN)."""
    sv = scene["solver"]
    if steps > sv["max_steps"]:
        raise SceneError([("solver.t_end", f"t_end = {sv['t_end']:g} s takes {steps:.3g} steps "
                                           f"(dt = {solver.dt:.4g} s), above solver.max_steps = "
                                           f"{sv['max_steps']:.3g}: shorten t_end or raise "
                                           "max_steps")], source)
    st = solver.initial_state()
    solver.step(st)  # the first step may compile the kernel
    t = time.perf_counter()
    solver.step(st)
    eta = steps * (time.perf_counter() - t)
    volume = limits.output_volume(scene, solver.N // 2, steps)
    say(f"  explicit: dt = {solver.dt:.4g} s ({solver.dt / solver.dt_limit:.2f} of the limit), "
        f"{steps} steps, β₁ = {solver.beta1:g}; ETA about {_duration(eta)}, output about "
        f"{volume / 1e6:.3g} MB")
    why = [text for text, above in ((f"{steps:.3g} steps", steps > limits.STEPS_WARN),
                                    (f"an ETA of about {_duration(eta)}", eta > ETA_WARN),
                                    (f"about {volume / 1e9:.3g} GB of output",
                                     volume > limits.OUTPUT_WARN)) if above]
    if why:
        warnings.warn(f"{source}: a long run: {', '.join(why)} (solver.t_end = {sv['t_end']:g})",
                      UserWarning, stacklevel=5)  # run_scene's caller


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.3g} s"
    return f"{seconds / 60:.3g} min" if seconds < 7200 else f"{seconds / 3600:.3g} h"


def _points_csv(h: dict, quantities, folder: Path) -> Path:
    """history.csv: t and each quantity's components at each point."""
    cols, data = ["t"], [h["t"][:, None]]
    for q in quantities:
        a = h[q]  # (nt, ncomp, npts)
        comps = ("x", "y") if q != "sigma" else ("xx", "yy", "xy")
        for j in range(a.shape[2]):
            for c, cn in enumerate(comps):
                cols.append(f"{q}_{cn}[{j}]")
                data.append(a[:, c, j][:, None])
    return write_csv(folder / "history.csv", cols, np.hstack(data).tolist())


def _reaction_outputs(react: dict, folder: Path, plots_on: bool) -> list:
    """reactions.csv (x, y per motion or support) and its chart."""
    t = next(iter(react.values()))["t"]
    cols = ["t"] + [f"{n}_{c}" for n in react for c in ("x", "y")]
    rows = np.column_stack([t] + [v["force"][:, c] for v in react.values()
                                  for c in range(2)]).tolist()
    files = [write_csv(folder / "reactions.csv", cols, rows)]
    if plots_on:
        plots.reactions(react, path=folder / "reactions.png")
        files.append(folder / "reactions.png")
    return files


def _energy_outputs(e: dict, folder: Path, plots_on: bool, say) -> list:
    """energy.csv (kinetic, strain, work, balance) and its chart."""
    keys = ("kinetic", "strain", "work", "balance")
    files = [write_csv(folder / "energy.csv", ["t", *keys],
                        np.column_stack([e["t"]] + [e[k] for k in keys]).tolist())]
    if plots_on:
        plots.energy_balance(e, path=folder / "energy.png")
        files.append(folder / "energy.png")
    say(f"  energy at the end: kinetic {e['kinetic'][-1]:.4g}, strain {e['strain'][-1]:.4g},"
        f" work {e['work'][-1]:.4g}, balance {e['balance'][-1]:+.3g}")
    return files
