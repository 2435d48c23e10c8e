"""Parameter study on the SENT plate, after the seed's chapter 5.2.

The seed varies one parameter at a time around a reference analysis
"Sim-03" (Tables 5.1–5.8: J-domain size d, Δt, d_max, Gauss cell, K update,
coupling, basis, β₁), plots the SIF of each series (Figures 5.4–5.10) and
the computer time normalised by Sim-03 (Figure 5.20). Here, at reduced
size and on the static single-edge-crack plate (a/W = 0.5, K_I against the
converged F* = 2.8246), the series are

- d (J-domain half side / Δx): 0.5, 1.0, 1.5, 3.0        (seed Table 5.1)
- d_max (support radius / Δx): 2.0, 2.5, 3.5, 4.5         (seed Table 5.3)
- basis: linear, √r, Fleming                              (seed Table 5.7)
- nodes: 10, 20, 40, 60 cells across W                    (the node density)

around the reference "Sim-03": linear basis, d = 1.5Δx, d_max = 3.5Δx,
4×4 Gauss points per cell, 20 cells across W (10 with ``--quick``). All
runs go through :func:`skfem_efg.studies.run_study` — a local process pool
by default, a Dask LocalCluster with ``--dask`` — and land in
``<out>/study`` (resumable: run again and only missing runs are computed).
Writes ``<out>/study/results.csv``, ``sif_per_parameter.png`` and
``time_normalised.png``.

    python examples/parameter_study.py [--quick] [--dask] [--workers 2] [--out DIR]
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from skfem_efg.files import write_atomically
from skfem_efg.problems.edge_crack import sent_scene, warm_up
from skfem_efg.studies import local_dask, run_id, run_study

BASES = {"linear": None, "√r": "sqrt-r", "Fleming": "fleming"}


def series(quick: bool) -> tuple[dict, dict[str, list[dict]]]:
    """(reference parameters, {series name: parameter sets}); every series
    contains the reference run."""
    ref = {"nx": 10 if quick else 20, "d": 1.5, "dmax": 3.5, "enrich": None, "efg_gauss": 4}
    nodes = [6, 8, 10, 12] if quick else [10, 20, 40, 60]
    out = {
        "d": [{**ref, "d": d} for d in (0.5, 1.0, 1.5, 3.0)],
        "dmax": [{**ref, "dmax": v} for v in (2.0, 2.5, 3.5, 4.5)],
        "basis": [{**ref, "enrich": b} for b in BASES.values()],
        "nx": [{**ref, "nx": n} for n in nodes],
    }
    return ref, out


def label(p: dict, name: str) -> str:
    if name == "basis":
        return next(k for k, v in BASES.items() if v == p["enrich"])
    return f"{p[name]:g}"


def make_executor(args):
    """(executor, cleanup): a warmed-up local pool or a Dask LocalCluster
    client; numba's kernels are loaded in every worker before timing."""
    if args.dask:
        client, close = local_dask(args.workers)
        client.run(warm_up)
        return client, close
    pool = ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("forkserver"),
                               initializer=warm_up)
    for f in [pool.submit(time.sleep, 0.2) for _ in range(args.workers)]:
        f.result()  # the workers start (and warm up) now, not inside the timed study
    return pool, pool.shutdown


def plot_sif(res, ref: dict, groups: dict, path: Path) -> None:
    """Figures 5.4–5.10 analogue: F/F* − 1 per parameter value, one panel per series."""
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {r["run_id"]: r for r in res.rows}
    fig, axes = plt.subplots(1, len(groups), figsize=(3.2 * len(groups), 3.4), sharey=True)
    for ax, (name, sets) in zip(axes, groups.items()):
        xs = list(range(len(sets)))
        ys = [rows[run_id(p)]["error_ref"] for p in sets]
        ok = [(x, 100 * y) for x, y in zip(xs, ys) if y is not None]
        ax.plot(*zip(*ok), "o-", label="K_I against F*")
        for x, p in zip(xs, sets):
            if rows[run_id(p)]["status"] != "ok":
                ax.annotate("failed", (x, 0), ha="center", color="C3", fontsize=8)
            if p == ref:
                ax.plot(x, 100 * rows[run_id(p)]["error_ref"], "s", ms=10, mfc="none",
                        color="k", label="Sim-03 (reference)")
        ax.set_xticks(xs, [label(p, name) for p in sets])
        ax.set_xlabel({"d": "d / Δx", "dmax": "d_max / Δx", "basis": "basis",
                       "nx": "cells across W"}[name])
        ax.axhline(0, color="0.6", lw=0.8)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("K_I error [%] (SENT, a/W = 0.5)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Stress intensity per parameter (cf. seed Figs. 5.4–5.10)")
    fig.tight_layout()
    write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)


def plot_time(res, ref: dict, groups: dict, path: Path) -> None:
    """Figure 5.20 analogue: run time of every run normalised by Sim-03."""
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {r["run_id"]: r for r in res.rows}
    t_ref = rows[run_id(ref)]["run_time_s"]
    names, values, colors = ["Sim-03"], [1.0], ["k"]
    for k, (name, sets) in enumerate(groups.items()):
        for p in sets:
            if p == ref:
                continue  # one column per analysis, as in the seed
            r = rows[run_id(p)]
            names.append(f"{name} = {label(p, name)}")
            values.append(r["run_time_s"] / t_ref if r["run_time_s"] is not None else 0.0)
            colors.append(f"C{k}")
    fig, ax = plt.subplots(figsize=(max(6.0, 0.45 * len(names)), 3.8))
    ax.bar(range(len(names)), values, color=colors)
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=8)
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_ylabel("run time / run time of Sim-03")
    ax.set_title("Computer time normalised by the reference (cf. seed Fig. 5.20)")
    fig.tight_layout()
    write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse plates only (seconds)")
    ap.add_argument("--dask", action="store_true", help="run on a Dask LocalCluster")
    ap.add_argument("--workers", type=int, default=2, help="worker processes")
    ap.add_argument("--force", action="store_true", help="repeat finished runs")
    ap.add_argument("--out", default="out/parameter_study", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    ref, groups = series(args.quick)
    sets = list({run_id(p): p for ps in groups.values() for p in ps}.values())
    executor, close = make_executor(args)
    try:
        t0 = time.perf_counter()
        res = run_study(sent_scene, sets, out / "study", executor, force=args.force)
        wall = time.perf_counter() - t0
    finally:
        close()
    rows = {r["run_id"]: r for r in res.rows}
    t_ref = rows[run_id(ref)]["run_time_s"]
    print(f"{'series':6} {'value':>8} {'nodes':>6} {'F':>8} {'vs F*':>8} {'vs Tada':>8} "
          f"{'time [s]':>8} {'/Sim-03':>7}")
    for name, ps in groups.items():
        for p in ps:
            r = rows[run_id(p)]
            if r["status"] != "ok":
                print(f"{name:6} {label(p, name):>8}  failed: {r['error_type']}: "
                      f"{r['error_message']}")
                continue
            print(f"{name:6} {label(p, name):>8} {r['nodes']:>6} {r['F']:8.4f} "
                  f"{r['error_ref']:+8.2%} {r['error_tada']:+8.2%} {r['run_time_s']:8.2f} "
                  f"{r['run_time_s'] / t_ref:7.2f}")
    print(f"{len(sets)} runs ({res.ran} computed, {res.skipped} already done, {res.failed} "
          f"failed) in {wall:.1f} s on {args.workers} {'Dask' if args.dask else 'local'} "
          f"workers; table {res.csv}")
    plot_sif(res, ref, groups, out / "sif_per_parameter.png")
    plot_time(res, ref, groups, out / "time_normalised.png")
    print(f"wrote {out / 'sif_per_parameter.png'} and {out / 'time_normalised.png'}")
    return res, wall


if __name__ == "__main__":
    main()
