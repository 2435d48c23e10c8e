"""Volumetric locking: plane-strain Timoshenko beam, tip-deflection error
against ν for Q4 (full 2×2), Q4 with selective reduced integration and
linear EFG (d_max 3.5), on several grids (docs/robustness.md).

    python benchmarks/locking.py [--grids 24 48] [--nus 0.3 0.49 0.499 0.4999]
"""

from __future__ import annotations

import argparse

from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_model


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--grids", type=int, nargs="+", default=[24, 48],
                    help="cells along the length (4 : 1 aspect)")
    ap.add_argument("--nus", type=float, nargs="+", default=[0.3, 0.49, 0.499, 0.4999])
    args = ap.parse_args(argv)
    print(f"{'cells':>8} {'nu':>7} {'Q4 full':>10} {'Q4 selective':>13} {'EFG':>10} "
          f"{'full/sel':>9}")
    for nx in args.grids:
        ny = nx // 4
        for nu in args.nus:
            pb = Cantilever(nu=nu, plane="strain")
            full = solve_model(nx, ny, None, pb).tip_error
            sel = solve_model(nx, ny, None, pb, fe_integration="selective").tip_error
            efg = solve_efg(nx, ny, pb).tip_error
            print(f"{nx:>4}×{ny:<3} {nu:>7} {full:>10.3g} {sel:>13.3g} {efg:>10.3g} "
                  f"{full / sel:>9.1f}")


if __name__ == "__main__":
    main()
