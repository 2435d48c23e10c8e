"""Benchmark: stress-intensity error against run time for the EFG bases.

Single edge crack in tension (SENT, plane strain, ν = 0.3, a/W = 0.5,
total height 2W, EFG for |y| < 0.7W with FE rows at the loaded ends),
uniform nodes W/20 … W/80; linear, √r and Fleming bases with the
diffraction criterion (and linear/Fleming with the seed's visibility);
K_I from the interaction integral (d = 3Δx) against the converged F* = 2.8246
(REFERENCES §7; the Tada polynomial gives 2.8291). Run time = model build
+ assembly + solve + K. The √r row uses d_max 3.5, its best setting
(docs/theory.md, "What the seed's √r basis reaches"). Writes
``out/benchmarks/sif.csv`` and ``sif.png``.

    python benchmarks/sif_error_vs_time.py [--nx 20 40 80]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from skfem_efg.problems.edge_crack import F_STAR, sent

BASES = {"linear": (None, 3.5, "diffraction"), "sqrt-r": ("sqrt-r", 3.5, "diffraction"),
         "fleming": ("fleming", 3.0, "diffraction"),
         "linear, visibility": (None, 2.0, "visibility"),
         "fleming, visibility": ("fleming", 3.0, "visibility")}


def measure(nx=(20, 40, 80), bases=tuple(BASES)) -> list[tuple]:
    """The benchmark's rows: (basis, cells across W, nodes, K_I error
    against F*, run time in s) for each basis of `BASES` named in ``bases``
    and each size. The errors are deterministic; the times are not."""
    sent(10, None, 2.0)  # compile
    sent(10, "fleming", 3.0)
    rows = []
    for name in bases:
        enrich, dmax, crit = BASES[name]
        for n in nx:
            KI, t, nn = sent(n, enrich, dmax, criterion=crit)
            rows.append((name, n, nn, KI / (np.sqrt(np.pi * 0.5) * F_STAR) - 1, t))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--nx", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--out", default="out/benchmarks")
    args = ap.parse_args(argv)
    rows = measure(args.nx)
    print(f"{'basis':18} {'cells/W':>7} {'nodes':>6} {'K_I error':>10} {'time [s]':>9}")
    for name, n, nn, err, t in rows:
        print(f"{name:18} {n:>7} {nn:>6} {err:>+10.3%} {t:9.2f}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "sif.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["basis", "cells_per_W", "nodes", "KI_error", "time_s"])
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for name in BASES:
        rs = [r for r in rows if r[0] == name]
        ax.loglog([r[4] for r in rs], [abs(r[3]) for r in rs], "o-", label=name)
    ax.set_xlabel("run time [s]")
    ax.set_ylabel("|K_I error| (SENT, a/W = 0.5)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "sif.png", dpi=120)
    print(f"wrote {out / 'sif.csv'} and {out / 'sif.png'}")


if __name__ == "__main__":
    main()
