"""Benchmark (c): Timoshenko cantilever, error against run time: FE, FE|EFG|FE, EFG.

Same nodes for every method (12×3 … 96×24 cells, REFERENCES §7–8); the
hybrid has EFG in the middle third, interface cells and FE at both ends;
relative energy-norm error; run time split into shape functions,
assembly and solve; best of 3 warm runs. Writes
``out/benchmarks/timoshenko.csv`` and ``timoshenko.png``.

    python benchmarks/timoshenko_error_vs_time.py [--grids 12 24 48 96]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from skfem_efg.problems.timoshenko import solve_efg, solve_fe, solve_model


def best(run, repeat=3):
    results = [run() for _ in range(repeat)]
    return min(results, key=lambda r: r.time)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--grids", type=int, nargs="+", default=[12, 24, 48, 96],
                    help="cells along the length (4 : 1 aspect)")
    ap.add_argument("--out", default="out/benchmarks")
    args = ap.parse_args(argv)
    solve_efg(12, 3)  # compile
    solve_model(12, 3, (16.0, 32.0, None, None))
    methods = {
        "FE Q4": lambda nx, ny: solve_fe(nx, ny),
        "FE|EFG|FE": lambda nx, ny: solve_model(nx, ny, (16.0, 32.0, None, None)),
        "EFG lagrange": lambda nx, ny: solve_efg(nx, ny, bc="lagrange"),
        "EFG nitsche": lambda nx, ny: solve_efg(nx, ny, bc="nitsche"),
    }
    rows = []
    for nx in args.grids:
        ny = nx // 4
        for name, run in methods.items():
            r = best(lambda run=run, nx=nx, ny=ny: run(nx, ny))
            rows.append((name, r))
    print(f"{'method':13} {'grid':>7} {'DOFs':>6} {'energy err':>10} {'tip err':>9} "
          f"{'shape f.':>8} {'assemble':>8} {'solve':>7} {'total':>7}")
    for name, r in rows:
        t = r.times
        print(f"{name:13} {r.nx:>3}×{r.ny:<3} {r.ndofs:>6} {r.energy_error:10.3e} "
              f"{r.tip_error:9.2e} {t.get('shape functions', 0):8.3f} {t['assemble']:8.3f} "
              f"{t['solve']:7.3f} {r.time:7.3f}")
    fe = [r for n, r in rows if n == "FE Q4"]
    efg = [r for n, r in rows if n == "EFG lagrange"]
    # cheapest EFG run that beats the finest FE run
    target = fe[-1].energy_error
    cheap = min((r for r in efg if r.energy_error <= target), key=lambda r: r.time)
    print(f"\nEFG {cheap.nx}×{cheap.ny} ({cheap.energy_error:.2e}) beats FE {fe[-1].nx}×"
          f"{fe[-1].ny} ({target:.2e}) in {cheap.time / fe[-1].time:.2f}× the FE time")
    hy = [r for n, r in rows if n == "FE|EFG|FE"]
    for f_, h_, e_ in zip(fe, hy, efg):
        print(f"{f_.nx}×{f_.ny}: error EFG/FE {e_.energy_error / f_.energy_error:.3f}, "
              f"hybrid/FE {h_.energy_error / f_.energy_error:.3f}; time EFG/FE "
              f"{e_.time / f_.time:.1f}×, hybrid/FE {h_.time / f_.time:.1f}×")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "timoshenko.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["method", "nx", "ny", "dofs", "energy_error", "tip_error", "time_s"])
        for name, r in rows:
            w.writerow([name, r.nx, r.ny, r.ndofs, r.energy_error, r.tip_error, r.time])
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.2))
    for name in methods:
        rs = [r for n, r in rows if n == name]
        ax.loglog([r.time for r in rs], [r.energy_error for r in rs], "o-", label=name)
    ax.set_xlabel("run time [s]")
    ax.set_ylabel("relative energy-norm error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "timoshenko.png", dpi=120)
    print(f"wrote {out / 'timoshenko.csv'} and {out / 'timoshenko.png'}")


if __name__ == "__main__":
    main()
