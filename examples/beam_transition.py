"""Where the seed's beam changes from a notch crack to a midspan crack.

The notch sits at γ·4 in from midspan; near midspan (small γ) it is the
notch crack that grows, far from it (large γ) the midspan crack (seed
Table 5.11: 0.672 notch, 0.705 both, 0.734 midspan). This scans γ at the
beam's defaults (:mod:`skfem_efg.problems.beam`: John & Shah's ¾-in notch,
Fleming, gradual release, no contact, 74 × 25 nodes, 1.5 ms) with the
constant crack speed and with the stress-driven one, on a coarse grid
(0.60 … 0.80, step 0.02) and then finer (0.005) inside every bracket
where the outcome changes. For each γ: which crack starts first, which
grows, the first segments' angles and the peak load-point reaction up to
100 µs after the first initiation. The transitions γ* (notch → both and
both → midspan) are located to half their final bracket.

All runs go through :func:`skfem_efg.studies.run_study` on a Dask
LocalCluster (``--pool``: a local process pool), two workers of one
thread each, and land in ``<out>/study`` (resumable). Writes
``<out>/transition.csv``, ``<out>/transition.png`` and prints the table.

    python examples/beam_transition.py [--quick] [--pool] [--workers 2] [--out DIR]

``--quick`` scans the 38 × 13 beam (Δt_crit/10, updates every 100 steps)
on a coarser grid, in a few minutes.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from skfem_efg.files import script_folder, write_atomically
from skfem_efg.studies import local_dask, run_id, run_study

SPEEDS = ("constant", "stress")
#: outcomes in the order γ moves them (notch near midspan, midspan far)
ORDER = {"notch": 0, "both": 1, "midspan": 2}
QUICK = {"nx": 38, "ny": 13, "dt_factor": 0.1, "n_c": 100, "L_n": 500}


def coarse_grid(quick: bool) -> list[float]:
    step = 0.04 if quick else 0.02
    return [round(g, 4) for g in np.arange(0.60, 0.80 + 1e-9, step)]


def params(gamma: float, speed: str, quick: bool) -> dict:
    return {"gamma": gamma, "speed": speed, **(QUICK if quick else {})}


def brackets(rows: list[dict]) -> list[tuple[float, float, str, str]]:
    """(γ_lo, γ_hi, outcome below, outcome above) of neighbouring γ (sorted
    rows of one speed law) whose outcomes differ."""
    out = []
    for a, b in zip(rows, rows[1:]):
        if a["grew"] != b["grew"]:
            out.append((a["gamma"], b["gamma"], a["grew"], b["grew"]))
    return out


def refine(rows: list[dict], step: float) -> list[float]:
    """γ values every ``step`` inside each bracket wider than ``step``."""
    new = []
    for lo, hi, _, _ in brackets(rows):
        n = int(round((hi - lo) / step))
        new += [round(lo + k * (hi - lo) / n, 4) for k in range(1, n)]
    return new


def transitions(rows: list[dict]) -> list[dict]:
    """Each change of outcome along γ: its bracket, midpoint γ* and half
    width (the uncertainty), and whether the outcomes run back (a change
    against the notch → both → midspan order)."""
    return [{"from": a, "to": b, "gamma": 0.5 * (lo + hi), "pm": 0.5 * (hi - lo),
             "backwards": ORDER.get(b, -1) < ORDER.get(a, -1)}
            for lo, hi, a, b in brackets(rows)]


def _executor(pool: bool, workers: int):
    """(executor, close): Dask LocalCluster client or a process pool, each
    worker on one thread (two runs on two cores)."""
    os.environ["NUMBA_NUM_THREADS"] = "1"  # the workers inherit it
    if pool:
        from concurrent.futures import ProcessPoolExecutor

        ex = ProcessPoolExecutor(workers)
        return ex, ex.shutdown
    return local_dask(workers)


def scan(out: Path, quick: bool = False, pool: bool = False, workers: int = 2,
         fine: float = 0.005) -> dict[str, list[dict]]:
    """Run the scan (coarse grid, then refinement) and return, per speed
    law, the rows sorted by γ (the study's result rows)."""
    executor, close = _executor(pool, workers)
    sets = {s: [params(g, s, quick) for g in coarse_grid(quick)] for s in SPEEDS}
    try:
        for _ in range(3):  # coarse, then refine twice (never more than the fine step)
            todo = [p for s in SPEEDS for p in sets[s]]
            res = run_study("beam", todo, out / "study", executor=executor,
                            max_workers=workers, progress=False)
            by_id = {r["run_id"]: r for r in res.rows}
            rows = {s: sorted((by_id[run_id(p)] for p in sets[s]), key=lambda r: r["gamma"])
                    for s in SPEEDS}
            failed = [r for s in SPEEDS for r in rows[s] if r.get("status") != "ok"]
            if failed:
                raise RuntimeError(f"{len(failed)} beam runs failed, e.g. γ = "
                                   f"{failed[0]['gamma']} ({failed[0]['speed']}): see "
                                   f"{out / 'study' / failed[0]['folder']}")
            step = (0.01 if _ == 0 else fine) * (2 if quick else 1)
            more = {s: refine(rows[s], step) for s in SPEEDS}
            if not any(more.values()):
                break
            for s in SPEEDS:
                sets[s] += [params(g, s, quick) for g in more[s]]
    finally:
        close()
    return rows


def first_started(r: dict) -> str:
    t = {c: r.get(f"{c}_initiation_time") for c in ("notch", "midspan")}
    t = {c: v for c, v in t.items() if v is not None and np.isfinite(v)}
    if not t:
        return "none"
    low = min(t.values())
    both = [c for c, v in t.items() if v == low]
    return "both" if len(both) == 2 else both[0]


def describe(r: dict) -> dict:
    """The table's cells of one run."""
    angles = "/".join(f"{r[f'{c}_first_angle_deg']:.0f}°" for c in ("midspan", "notch")
                      if r.get(f"{c}_first_angle_deg") is not None)
    return {"gamma": r["gamma"], "speed": r["speed"], "first": first_started(r),
            "grew": r["grew"], "angles": angles, "peak_kN": r["peak_load_at_start_N"] / 1e3,
            "start_us": min(v for v in (r.get("notch_initiation_time"),
                                        r.get("midspan_initiation_time"), np.inf)
                            if v is not None) * 1e6}


def plot(rows: dict[str, list[dict]], path: Path) -> None:
    import matplotlib  # heavy: only the chart needs it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, s in enumerate(SPEEDS):
        g = np.array([r["gamma"] for r in rows[s]])
        level = np.array([ORDER.get(r["grew"], np.nan) for r in rows[s]])
        axes[0].plot(g, level + 0.06 * (k - 0.5), "o-" if k == 0 else "s--",
                     label=f"{s} speed")
        axes[1].plot(g, [r["peak_load_at_start_N"] / 1e3 for r in rows[s]],
                     "o-" if k == 0 else "s--", label=f"{s} speed")
        for t in transitions(rows[s]):
            axes[0].axvspan(t["gamma"] - t["pm"], t["gamma"] + t["pm"], alpha=0.2,
                            color="C0" if k == 0 else "C1")
    for g, what in ((0.672, "notch"), (0.705, "both"), (0.734, "midspan")):
        axes[0].plot(g, ORDER[what], "k*", ms=12)
    axes[0].plot([], [], "k*", ms=12, label="seed Table 5.11 (constant speed)")
    axes[0].plot(0.734, ORDER["notch"], "k*", ms=12, mfc="none",
                 label="seed, stress-driven speed (0.734: notch)")
    axes[1].axhline(4.0, color="k", lw=0.8, ls=":", label="seed ≈ 4 kN")
    axes[0].set(yticks=[0, 1, 2], yticklabels=["notch", "both", "midspan"],
                ylabel="crack that grew", title="The beam: which crack grows against γ")
    axes[1].set(xlabel="γ (notch offset / half span)", ylabel="peak load (kN)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the 38 × 13 beam, coarser grid")
    ap.add_argument("--pool", action="store_true", help="a local process pool, not Dask")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="out/beam_transition")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    rows = scan(out, args.quick, args.pool, args.workers)
    lines = ["gamma,speed,first,grew,angles,peak_kN,start_us"]
    for s in SPEEDS:
        for r in rows[s]:
            c = describe(r)
            lines.append(f"{c['gamma']},{s},{c['first']},{c['grew']},{c['angles']},"
                         f"{c['peak_kN']:.3f},{c['start_us']:.0f}")
            print(f"  γ = {c['gamma']:.3f} {s:8s} first {c['first']:7s} grew {c['grew']:7s} "
                  f"{c['angles']:9s} {c['peak_kN']:.2f} kN at {c['start_us']:.0f} µs")
        for t in transitions(rows[s]):
            print(f"{s}: {t['from']} → {t['to']} at γ* = {t['gamma']:.4f} ± {t['pm']:.4f}"
                  + ("  (runs back)" if t["backwards"] else ""))
    write_atomically(out / "transition.csv", lambda tmp: Path(tmp).write_text(
        "\n".join(lines) + "\n"))
    plot(rows, out / "transition.png")
    print(f"wrote {out / 'transition.csv'}, {out / 'transition.png'}")
    return rows


if __name__ == "__main__":
    main()
