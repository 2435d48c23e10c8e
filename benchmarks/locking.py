"""Volumetric locking: plane-strain Timoshenko beam, tip-deflection error
against ν for Q4 (full 2×2), Q4 with selective reduced integration and
linear EFG (d_max 3.5), on several grids. The measurement is
``locking_errors`` of docs/tables/robustness.py, which also writes the
table of docs/robustness.md (``python docs/gen_numbers.py robustness-locking``).

    python benchmarks/locking.py [--grids 24 48] [--nus 0.3 0.49 0.499 0.4999]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))

from tables.robustness import locking_errors  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--grids", type=int, nargs="+", default=[24, 48],
                    help="cells along the length (4 : 1 aspect)")
    ap.add_argument("--nus", type=float, nargs="+", default=[0.3, 0.49, 0.499, 0.4999])
    args = ap.parse_args(argv)
    print(f"{'cells':>8} {'nu':>7} {'Q4 full':>10} {'Q4 selective':>13} {'EFG':>10} "
          f"{'full/sel':>9}")
    for nx in args.grids:
        for nu in args.nus:
            e = locking_errors(nx, nu)
            full, sel, efg = e["full"][0], e["selective"][0], e["efg"][0]
            print(f"{nx:>4}×{nx // 4:<3} {nu:>7} {full:>10.3g} {sel:>13.3g} {efg:>10.3g} "
                  f"{full / sel:>9.1f}")


if __name__ == "__main__":
    main()
