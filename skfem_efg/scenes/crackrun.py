"""The cracks of an explicit scene run: the growth driver of ``[growth]``,
the SIF records of ``output.history.sifs``, and what each writes.

- growth: ``sif.csv`` (K_I, K_II, K_eq, speed, tip position per tip at
  each SIF record), ``cracks.csv`` (the final polylines), ``sif.png``
  (K / K_Ic), ``speed.png`` and ``cracks.png``;
- stationary tips: ``sif.csv`` (K_I, K_II per tip) and, with
  ``output.history.K_Ic``, ``sif.png`` (K / K_Ic).

Each also returns a summary (JSON-ready dict) that the run writes to
``summary.json``: per tip the growth length, the chord angle from where
it started, why it stopped; or the peak K_I and when K_I first reached
K_Ic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import write_csv
from ..output import plots
from .schema import SceneError, sif_tip


def growth_driver(scene: dict, built, source: str):
    """The :class:`~skfem_efg.fracture.CrackGrowth` driver of a
    ``[growth]`` table (None without one)."""
    g = scene.get("growth")
    if g is None:
        return None
    from ..fracture.growth import CrackGrowth  # numba: fracture loads the MLS kernels

    try:
        return CrackGrowth(built.model, g["K_Ic"], speed=g["speed"], n_c=g["n_c"], L_n=g["L_n"],
                           d=g["d"], region=g["region"], segment=g["segment"],
                           max_speed=g["max_speed"], sif_every=g["sif_every"],
                           release=g["release"], release_stages=g["release_stages"])
    except ValueError as err:
        raise SceneError([("growth", str(err))], source) from None


def tip_starts(built) -> dict:
    """(crack name, which) → (2,) tip position before the run."""
    out = {}
    for c in built.cracks:
        if c.tips in ("both", "start"):
            out[(c.name, "start")] = c.points[0].copy()
        if c.tips in ("both", "end"):
            out[(c.name, "end")] = c.points[-1].copy()
    return out


def growth_outputs(growth, hist: dict, starts: dict, folder: Path, plots_on: bool,
                   say) -> tuple[list, dict]:
    """The growth files and summary (see the module docstring)."""
    files = []
    names = [f"{t.crack}_{t.which}" for t in growth.tips]
    cols = ["t"] + [f"{n}_{q}" for n in names for q in ("KI", "KII", "Keq", "speed", "x", "y")]
    data = [hist["t"]] + [hist[q][:, k] for k in range(len(names))
                          for q in ("KI", "KII", "Keq", "speed", "x", "y")]
    rows = np.column_stack(data).tolist() if len(hist["t"]) else []
    files.append(write_csv(folder / "sif.csv", cols, rows))
    paths = growth.paths()
    prow = [[name, i, x, y] for name, p in paths.items() for i, (x, y) in enumerate(p)]
    files.append(write_csv(folder / "cracks.csv", ["crack", "vertex", "x", "y"], prow))
    if plots_on and len(hist["t"]):
        K, T, V, TV = {}, {}, {}, {}
        for k, n in enumerate(names):
            ok = np.isfinite(hist["KI"][:, k])
            if ok.any():
                T[n] = hist["t"][ok]
                K[n] = np.column_stack([hist["KI"][ok, k], hist["KII"][ok, k]])
            ok = np.isfinite(hist["speed"][:, k])
            if ok.any():
                TV[n], V[n] = hist["t"][ok], hist["speed"][ok, k]
        if K:
            plots.sif_history(T, K, growth.K_Ic, path=folder / "sif.png")
            files.append(folder / "sif.png")
        if V:
            plots.crack_speeds(TV, V, path=folder / "speed.png")
            files.append(folder / "speed.png")
        plots.crack_paths(growth.model, path=folder / "cracks.png")
        files.append(folder / "cracks.png")
    summary = {}
    for k, t in enumerate(growth.tips):
        p = paths[t.crack]
        end = p[-1] if t.which == "end" else p[0]
        chord = end - starts[(t.crack, t.which)]
        running = hist["running"][:, k] > 0 if len(hist["t"]) else np.zeros(0, bool)
        angle = float(np.degrees(np.arctan2(chord[1], chord[0]))) if t.length > 0 else None
        summary[names[k]] = {"grew_m": t.length, "tip": end.tolist(), "chord_angle_deg": angle,
                             "starts_s": float(hist["t"][np.argmax(running)])
                             if running.any() else None, "stopped": t.stopped}
        say(f"  crack {t.crack} ({t.which} tip): grew {t.length:.4g} m"
            + (f", chord at {angle:.1f}° from the x axis" if angle is not None else "")
            + (f"; stopped: {t.stopped}" if t.stopped else ""))
    return files, {"tips": summary}


def sif_recorder(scene: dict, built):
    """The :class:`~skfem_efg.fracture.history.SIFHistory` of
    ``output.history.sifs`` (None without it)."""
    hist = scene["output"]["history"]
    if not hist["sifs"]:
        return None
    from ..fracture.history import SIFHistory  # numba: fracture loads the MLS kernels

    return SIFHistory(built.model, sif_tips(hist["sifs"], built.cracks), d=hist["sif_d"],
                      every=hist["every"], name="sif")


def sif_tips(entries: list, cracks: list) -> list:
    """The (crack, which) pairs of ``output.history.sifs`` entries, in order."""
    by_name = {c.name: c for c in cracks}
    out, seen = [], set()
    for entry in entries:
        name, which = sif_tip(entry)
        c = by_name[name]
        ends = [which] if which else (["start", "end"] if c.tips == "both" else [c.tips])
        out += [(c, w) for w in ends if (name, w) not in seen]
        seen.update((name, w) for w in ends)
    return out


def sif_outputs(rec, h: dict, K_Ic: float | None, folder: Path, plots_on: bool,
                say) -> tuple[list, dict]:
    """The stationary tips' files and summary (see the module docstring)."""
    names = [f"{c.name}_{w}" for c, w in rec.tips]
    cols = ["t"] + [f"{n}_{q}" for n in names for q in ("KI", "KII")]
    data = [h["t"]] + [h[q][:, k] for k in range(len(names)) for q in ("KI", "KII")]
    files = [write_csv(folder / "sif.csv", cols, np.column_stack(data).tolist()
                       if len(h["t"]) else [])]
    if plots_on and K_Ic is not None and len(h["t"]):
        K = {n: np.column_stack([h["KI"][:, k], h["KII"][:, k]]) for k, n in enumerate(names)}
        plots.sif_history(h["t"], K, K_Ic, path=folder / "sif.png")
        files.append(folder / "sif.png")
    tips = {}
    for k, n in enumerate(names):
        KI = h["KI"][:, k]
        tips[n] = {"peak_KI": float(KI.max()) if KI.size else None,
                   "peak_KI_s": float(h["t"][np.argmax(KI)]) if KI.size else None}
        if K_Ic is not None:
            hit = np.nonzero(KI >= K_Ic)[0]
            tips[n]["reaches_K_Ic_s"] = float(h["t"][hit[0]]) if hit.size else None
    summary = {"tips": tips}
    if K_Ic is not None:
        reached = {n: v["reaches_K_Ic_s"] for n, v in tips.items()
                   if v["reaches_K_Ic_s"] is not None}
        first = min(reached, key=reached.get) if reached else None
        summary["first_to_reach_K_Ic"] = first
        say(f"  first tip to reach K_Ic: {first} at t = {reached[first]:.4g} s" if first
            else "  no tip reaches K_Ic")
    return files, summary
