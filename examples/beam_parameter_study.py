"""The seed's parameter study (S5.2, Sim-01…Sim-18) on its beam, reduced.

One parameter at a time around a reference "Sim-03" (γ = 0.672, constant
speed; the beam's defaults: ¾-in notch, Fleming, gradual release, no
contact): the J-domain d (seed Table 5.1), the time step Δt (5.2), d_max
(5.3; 3.0 … 4.5, where the seed's 2.5 leaves Fleming's 7-term moment
matrix singular next to the notch), the stiffness-update interval n_c
(5.5) and β₁ (5.8), each run
through :func:`skfem_efg.studies.run_study` (local processes, or a Dask
LocalCluster with ``--dask``; resumable). Plots the notch crack's K_I/K_Ic
history per series (like the seed's Figures 5.4–5.10) and the run time
normalised by Sim-03 (Figure 5.20).

The reference here is the beam at 38 × 13 nodes, Δt = Δt_crit/10, n_c = 100,
L_n = 500 to 1.2 ms (``--full``: the seed's 74 × 25, Δt_crit/30, 300/1500,
1.5 ms — about 25 s a run).

    python examples/beam_parameter_study.py [--full] [--dask] [--out out/beam_study]
"""

from __future__ import annotations

import argparse

import numpy as np

from skfem_efg.files import script_folder
from skfem_efg.studies import local_dask, run_id, run_study

K_IC = 0.8e6


def series(full: bool) -> tuple[dict, dict]:
    if full:
        ref = {"gamma": 0.672, "t_end": 1.5e-3}
        dts = (1 / 15, 1 / 30, 1 / 60)
        ncs = (150, 300, 750)
    else:
        ref = {"gamma": 0.672, "nx": 38, "ny": 13, "dt_factor": 0.1, "n_c": 100, "L_n": 500,
               "t_end": 1.2e-3}
        dts = (0.2, 0.1, 0.05)
        ncs = (50, 100, 250)
    return ref, {
        "d (× Δx)": [{**ref, "d_factor": v} for v in (1.0, 1.5, 2.5)],
        "Δt (× Δt_crit)": [{**ref, "dt_factor": v} for v in dts],
        # Fleming's 7 terms need more nodes than the seed's linear basis: at
        # d_max = 2.5 the moment matrix next to the notch is singular
        "d_max": [{**ref, "dmax": v} for v in (3.0, 3.5, 4.5)],
        "n_c (steps)": [{**ref, "n_c": v, "L_n": 5 * v} for v in ncs],
        "β₁": [{**ref, "beta1": v} for v in (0.9, 0.99)],
    }


KEY = {"d (× Δx)": "d_factor", "Δt (× Δt_crit)": "dt_factor", "d_max": "dmax",
       "n_c (steps)": "n_c", "β₁": "beta1"}
DEFAULT = {"d_factor": 1.5, "dt_factor": None, "dmax": 3.5, "n_c": None, "beta1": 0.99}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full", action="store_true", help="the seed's resolution")
    ap.add_argument("--dask", action="store_true", help="run on a Dask LocalCluster")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="out/beam_study")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref, groups = series(args.full)
    unique = {}
    for runs in groups.values():
        for p in runs:
            unique[tuple(sorted(p.items()))] = p
    params = list(unique.values())
    client, close = local_dask(args.workers) if args.dask else (None, lambda: None)
    try:
        res = run_study("beam", params, out / "study", executor=client,
                        max_workers=args.workers, progress=False)
    finally:
        close()

    by_id = {r["run_id"]: r for r in res.rows}

    def row_of(p):
        return by_id.get(run_id(p))

    ref_row = row_of(ref)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for ax, (name, runs) in zip(axes.ravel(), groups.items()):
        for p in runs:
            r = row_of(p)
            if r is None or r.get("status") != "ok":
                continue
            data = np.genfromtxt(out / "study" / r["folder"] / "sif.csv", delimiter=",",
                                 names=True)
            key = KEY[name]
            ax.plot(data["t"] * 1e6, data["notch_KI"] / K_IC, label=f"{key} = {p.get(key, 'ref')}")
        ax.axhline(1.0, color="k", lw=0.7)
        ax.set(title=name, xlabel="t (µs)", ylabel="notch K_I / K_Ic")
        ax.legend(fontsize=7)
    ax = axes.ravel()[-1]
    t_ref = ref_row["time_run_s"] if ref_row else np.nan
    names, ratios = [], []
    for name, runs in groups.items():
        for p in runs:
            r = row_of(p)
            if r is not None and r.get("status") == "ok":
                names.append(f"{KEY[name]}={p.get(KEY[name])}")
                ratios.append(r["time_run_s"] / t_ref)
    ax.barh(names, ratios)
    ax.axvline(1.0, color="k", lw=0.7)
    ax.set(title="run time / Sim-03", xlabel="ratio")
    ax.tick_params(axis="y", labelsize=7)
    fig.tight_layout()
    fig.savefig(out / "beam_study.png", dpi=110)
    plt.close(fig)
    print(f"{len(res.rows)} runs ({res.failed} failed) in {out / 'study'}; wrote "
          f"{out / 'beam_study.png'}")
    for r in res.rows:
        if r.get("status") == "ok":
            print(f"  {r['run_id']}: grew {r['grew']:8s} notch initiation "
                  f"{(r['notch_initiation_time'] or np.nan) * 1e6:6.1f} µs, peak load "
                  f"{r['peak_load_N']:6.0f} N, run {r['time_run_s']:5.1f} s")
    return res


if __name__ == "__main__":
    main()
