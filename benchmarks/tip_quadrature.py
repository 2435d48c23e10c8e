"""What the tip rule costs: the beam scene's model build with and without it.

The seed's three-point-bend beam (``skfem_efg.problems.beam.build``, its
defaults: 74 × 25 nodes, two cracks, linear basis, diffraction): the model
(bases of all parts), its stiffness and lumped mass, built

- "Gauss": as without the tip rule: 4 × 4 points in every uncut cell and
  4 × 4 on each triangle of a cut cell (``TIP_REACH = 0``, ``TIP_GAUSS =
  4``);
- "tip rule": the library's default (cells within one cell size of a tip
  get Duffy pieces fanned from the point nearest the tip, and cut cells
  and those cells 6 × 6 points per piece).

The two alternate (best of ``--repeat``, the rule caches cleared before
each build), so both see the same machine; the ratio is the target
(≤ 1.20 for the EFG part, which is nearly all of this build).

    python benchmarks/tip_quadrature.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def build_once(reach: float, gauss: int) -> tuple[float, int, int]:
    """(seconds, EFG quadrature points with weight, refined cells) of one build."""
    from skfem_efg.bases import cutcells
    from skfem_efg.problems.beam import build

    with cutcells.tip_rule(reach, gauss):
        t0 = time.perf_counter()
        setup = build()
        model = setup.model
        model.stiffness()
        model.mass()
        elapsed = time.perf_counter() - t0
    parts = [b for b in (model.efg, model.efg_cut, model.interface) if b is not None]
    points = int(sum(np.count_nonzero(b.dx) for b in parts))
    refined = 0 if model.efg_cut is None else int(model.efg_cut.nelems)
    return elapsed, points, refined


def measure(repeat: int = 3) -> dict:
    """{"rows": [(rule, seconds, points, cells), ...], "ratio": time tip rule /
    Gauss, "points": their point ratio}: best of ``repeat``, alternating."""
    from skfem_efg.bases import cutcells
    from skfem_efg.problems.edge_crack import warm_up

    warm_up()
    build_once(cutcells.TIP_REACH, cutcells.TIP_GAUSS)  # every kernel loaded
    rules = {"Gauss": (0.0, 4), "tip rule": (cutcells.TIP_REACH, cutcells.TIP_GAUSS)}
    best = {k: (np.inf, 0, 0) for k in rules}
    for _ in range(repeat):
        for name, (reach, gauss) in rules.items():
            t, pts, cells = build_once(reach, gauss)
            if t < best[name][0]:
                best[name] = (t, pts, cells)
    return {"rows": [(k, *v) for k, v in best.items()],
            "ratio": best["tip rule"][0] / best["Gauss"][0],
            "points": best["tip rule"][1] / best["Gauss"][1]}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    r = measure(args.repeat)
    print(f"{'rule':<10} {'build + K + m [s]':>18} {'EFG points':>11} {'own-rule cells':>15}")
    for name, t, pts, cells in r["rows"]:
        print(f"{name:<10} {t:18.3f} {pts:11d} {cells:15d}")
    print(f"ratio tip rule / Gauss: {r['ratio']:.3f} (target <= 1.20); points {r['points']:.3f}")


if __name__ == "__main__":
    main()
