"""docs/fracture.md: how the seed's scenes converge and where they change
outcome: the Kalthoff–Winkler angle against the grid (31² … 203², with a
Richardson-style estimate) and the beam's notch → midspan transition
against γ (a Dask study)."""

from __future__ import annotations

import resource
import time
from pathlib import Path

import numpy as np

from . import Block, Table, example

PAGE = "docs/fracture.md"
IMG = Path(__file__).resolve().parents[2] / "docs" / "img"

# -- the Kalthoff–Winkler plate (slow: 151² takes minutes) -------------------

KALTHOFF_SEED = {31: "72.1°", 76: "75.2°", 100: "76.6° (101²)", 151: "75.4°", 203: ""}
KALTHOFF_LABEL = {100: "100² (the seed's 101² puts the notch on a node row)"}
#: the grids of the table fracture-kalthoff
KALTHOFF_GRIDS = (31, 76, 100, 151)
#: the finer grids of the table fracture-kalthoff-fine (each run tens of minutes);
#: 203², not 201², whose node rows take the notch line (the grid is refused)
KALTHOFF_FINE = (203,)
KALTHOFF_PLOT = "kalthoff_convergence.png"
#: the bare notch (no pre-kink) is run up to this grid
BARE_UP_TO = 151


def _start(r: dict) -> tuple[float, float, float]:
    """First running time (s) and K_I, K_II (Pa√m) at the last check before it."""
    s = r["sif"]
    grew = s["running"][:, 0] > 0
    k = int(np.argmax(grew))
    return float(s["t"][k]), float(s["KI"][k - 1, 0]), float(s["KII"][k - 1, 0])


def _minus(x: float, digits: int = 0) -> str:
    return f"{x:.{digits}f}".replace("-", "−")


def richardson(h: np.ndarray, a: np.ndarray) -> dict:
    """Converged value of a(h) from the three finest grids, a = a∞ + C h^p
    (p from the three, h not in constant ratio: solved by bisection on p),
    when the differences keep their sign and p > 0; else None for p and
    a∞. Also the least-squares a∞ of a = a∞ + C h over every grid from the
    second on (p = 1), with the largest residual."""
    h3, a3 = h[-3:], a[-3:]
    out = {"p": None, "limit": None}
    d1, d2 = a3[1] - a3[0], a3[2] - a3[1]
    if d1 * d2 > 0 and abs(d2) < abs(d1):
        ratio = d2 / d1

        def f(p):
            return (h3[2] ** p - h3[1] ** p) / (h3[1] ** p - h3[0] ** p) - ratio

        lo, hi = 1e-3, 10.0
        if f(lo) * f(hi) < 0:
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
            p = 0.5 * (lo + hi)
            C = d2 / (h3[2] ** p - h3[1] ** p)
            out = {"p": p, "limit": a3[2] - C * h3[2] ** p}
    X = np.column_stack([np.ones(h.size - 1), h[1:]])
    coef, *_ = np.linalg.lstsq(X, a[1:], rcond=None)
    out["linear"], out["slope"] = float(coef[0]), float(coef[1])
    out["residual"] = float(np.abs(X @ coef - a[1:]).max())
    return out


def _fits(pre_a, bare_a, grids) -> tuple[list[str], dict]:
    """The notes on the converged angle with and without the pre-kink over
    ``grids`` (angles in °), and the fit with the pre-kink."""
    h = 0.1 / (np.array(grids) - 1)
    notes = []
    for label, a in (("with the pre-kink", np.array(pre_a)), ("from the bare notch",
                                                              np.array(bare_a))):
        fit = richardson(h[:a.size], a)
        rich = (f"Richardson from the three finest grids: p = {fit['p']:.2f}, "
                f"{fit['limit']:.1f}°" if fit["p"] is not None else
                "no Richardson estimate (the three finest grids' differences change sign "
                "or do not shrink)")
        notes.append(f"- Converged angle {label}: {rich}; a∞ + C h fitted to {grids[1]}² … "
                     f"{grids[a.size - 1]}²: "
                     f"{fit['linear']:.1f}° (largest residual {fit['residual']:.1f}°), "
                     f"{fit['linear'] - 70:+.1f}° from the experiment's 70°.")
        if label.startswith("with"):
            pre_fit = fit
    return notes, pre_fit


def _plot(grids, pre, bare, fit) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = 0.1 / (np.array(grids) - 1) * 1e3
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(h, pre, "o-", label="the seed's pre-kink (default)")
    ax.plot(h[:len(bare)], bare, "s--", label="from the bare notch")
    seed = [(0.1 / (n - 1) * 1e3, float(KALTHOFF_SEED[n].split("°")[0]))
            for n in grids if KALTHOFF_SEED[n]]
    ax.plot(*zip(*seed), "k^", label="seed (EFG)")
    ax.axhline(70.0, color="k", lw=0.8, label="experiment 70°")
    hh = np.linspace(0, h[1:].max(), 50)
    ax.plot(hh, fit["linear"] + fit["slope"] * 1e-3 * hh, ":", color="C0",
            label=f"a∞ + C h fitted to 76² on: {fit['linear']:.1f}°")
    ax.set(xlabel="nodal spacing h (mm)", ylabel="average crack angle (°)", xlim=(0, None),
           title="Kalthoff–Winkler plate: angle against the grid")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(IMG / KALTHOFF_PLOT, dpi=110)
    plt.close(fig)


def _grid(n: int, with_bare: bool) -> dict:
    """One grid's runs (with the pre-kink, and from the bare notch when
    ``with_bare``): its table row, note, timing note and angles."""
    from skfem_efg.problems import kalthoff

    t0 = time.perf_counter()
    pre = kalthoff.run(n=n)
    wall = time.perf_counter() - t0
    bare = kalthoff.run(n=n, prekink=None) if with_bare else None
    row = [KALTHOFF_LABEL.get(n, f"{n}²"), f"{pre['angle']:.1f}°", f"{wall:.1f} s",
           f"{bare['angle']:.1f}°" if bare else "not run", KALTHOFF_SEED[n] or "—", "70°"]
    tp, KIp, KIIp = _start(pre)
    text = (f"- {n}²: starts at {tp * 1e6:.1f} µs with the pre-kink (K_I {KIp / 1e6:.0f}, "
            f"K_II {KIIp / 1e6:.1f} MPa√m at the check before)")
    if bare is not None:
        tb, KIb, KIIb = _start(bare)
        text += (f", {tb * 1e6:.1f} µs from the bare notch (K_I {_minus(KIb / 1e6)}, "
                 f"K_II {_minus(KIIb / 1e6)})")
    t = pre["time"]
    return {"n": n, "row": row, "note": text + f"; {pre['steps']} steps.",
            "timed": f"- {n}², with the pre-kink: build {t['build']:.1f} s, run "
                     f"{t['run']:.1f} s (updates {t['updates']:.1f} s, SIFs {t['sifs']:.1f} s).",
            "pre": pre["angle"], "bare": None if bare is None else bare["angle"]}


def _committed(name: str) -> list[dict]:
    """The grids and angles of table ``name`` as committed in the page (none
    when it has no rows yet)."""
    from gen_numbers import page_rows  # docs/ is on the path when gen_numbers runs

    try:
        rows = page_rows(PAGE, name)
    except ValueError:
        return []
    out = []
    for r in rows:
        bare = r[3].rstrip("°")
        out.append({"n": int(r[0].split("²")[0]), "pre": float(r[1].rstrip("°")),
                    "bare": None if bare == "not run" else float(bare)})
    return out


def _converged(grids: list[dict], notes: list[str], timed: list[str]) -> None:
    """The fits and the plot over ``grids`` (every grid of both tables),
    their notes appended to ``notes``, the peak memory to ``timed``."""
    grids = sorted(grids, key=lambda g: g["n"])
    ns = [g["n"] for g in grids]
    pre = [g["pre"] for g in grids]
    bare = [g["bare"] for g in grids if g["bare"] is not None]
    fit_notes, pre_fit = _fits(pre, bare, ns)
    notes += fit_notes
    _plot(ns, pre, bare, pre_fit)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
    timed.append(f"- Peak memory of the process: {rss:.1f} GB.")


def kalthoff_angles() -> Block:
    runs = [_grid(n, n <= BARE_UP_TO) for n in KALTHOFF_GRIDS]
    notes, timed = [r["note"] for r in runs], [r["timed"] for r in runs]
    _converged(runs + _committed("fracture-kalthoff-fine"), notes, timed)
    return Block([r["row"] for r in runs], notes=notes, timed_notes=timed)


def kalthoff_fine() -> Block:
    """203² (and any finer grid of KALTHOFF_FINE) with and without the
    pre-kink; the fits and the plot over these and fracture-kalthoff's
    committed grids."""
    runs = [_grid(n, True) for n in KALTHOFF_FINE]
    notes, timed = [r["note"] for r in runs], [r["timed"] for r in runs]
    _converged(runs + _committed("fracture-kalthoff"), notes, timed)
    return Block([r["row"] for r in runs], notes=notes, timed_notes=timed)


# -- the beam's transition against γ (slow: about 40 full runs on Dask) ------

TRANSITION_PLOT = "beam_transition.png"
TRANSITION_OUT = Path(__file__).resolve().parents[2] / "out" / "beam_transition"


def beam_transition() -> Block:
    """The γ scan of examples/beam_transition.py on a two-worker Dask
    LocalCluster (its study folder is kept under out/, so a rerun computes
    only what is missing): which crack starts first and grows, the angles
    and peak load per γ and law, and the transitions γ*."""
    ex = example("beam_transition")
    rows_by_law = ex.scan(TRANSITION_OUT)
    ex.plot(rows_by_law, IMG / TRANSITION_PLOT)
    rows, notes = [], []
    for law in ex.SPEEDS:
        for r in rows_by_law[law]:
            c = ex.describe(r)
            rows.append([f"{c['gamma']:.3f}", law, c["first"], c["grew"], c["angles"] or "—",
                         f"{c['peak_kN']:.2f} kN", f"{c['start_us']:.0f} µs"])
        for t in ex.transitions(rows_by_law[law]):
            notes.append(f"- {law} speed: {t['from']} → {t['to']} at γ* = {t['gamma']:.4f} ± "
                         f"{t['pm']:.4f}" + (" (against the order notch → both → midspan)"
                                             if t["backwards"] else ""))
    notes.append(f"![which crack grows against γ](img/{TRANSITION_PLOT})")
    return Block(rows, notes=notes)


KALTHOFF_HEADER = ("nodes", "average angle (chord), default", "run time",
                   "without the pre-kink", "seed", "experiment")

TABLES = [
    Table("fracture-kalthoff", PAGE, KALTHOFF_HEADER, kalthoff_angles, fast=False,
          timing_columns=(2,),
          what="Kalthoff–Winkler: average crack angle on 31²…151² nodes, with/without "
               "pre-kink, Richardson estimate, plot"),
    Table("fracture-kalthoff-fine", PAGE, KALTHOFF_HEADER, kalthoff_fine, fast=False,
          timing_columns=(2,),
          what="Kalthoff–Winkler on 203² nodes, with/without pre-kink; the estimates and "
               "the plot over every grid"),
    Table("fracture-beam-transition", PAGE,
          ("γ", "speed", "starts first", "grows", "first angles (midspan/notch)",
           "peak load", "first initiation"),
          beam_transition, fast=False,
          what="the beam's γ scan on Dask: which crack grows, transitions γ*, plot"),
]
