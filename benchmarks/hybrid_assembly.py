"""Benchmark: assembly of hybrid FE|EFG models against the EFG fraction.

Square n×n-node meshes (2·10⁴ and 10⁵ DOFs); the EFG part is the strip
x < f (f = 0, 0.25, 0.5, 1) with one layer of interface cells after it.
Each case runs in its own process (peak memory is its own), best of 3:
model construction (bases, shape functions) + ``stiffness()`` +
``mass()``, against plain scikit-fem (Basis + asm(linear_elasticity) +
lumped mass) on the same mesh.

Targets (issue 3): time grows linearly with the EFG fraction, and the pure
FE model is within 1.2× of plain scikit-fem.

    python benchmarks/hybrid_assembly.py [--dofs 20000 100000]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = str(Path(__file__).resolve().parent.parent)


def case(kind: str, n: int, frac: float) -> dict:
    import numpy as np
    import skfem

    from skfem_efg import Elastic, Model

    mat = Elastic(30e9, 0.2, 2400.0)
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, n), np.linspace(0, 1, n))
    if kind == "model" and frac > 0:  # compile / load the kernels outside the timing
        small = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 9), np.linspace(0, 1, 9))
        Model(small, mat, efg=(None, 0.5, None, None)).stiffness()
    best = {}
    for _ in range(3):
        t0 = time.perf_counter()
        if kind == "skfem":
            from skfem.models.elasticity import linear_elasticity

            # the model's FE quadrature: 2×2 Gauss points (intorder 3)
            b = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()), intorder=3)
            t1 = time.perf_counter()
            K = skfem.asm(linear_elasticity(mat.lam, mat.mu), b)
            M = skfem.asm(skfem.LinearForm(lambda v, w: mat.rho * (v[0] + v[1])), b)
            info = "plain scikit-fem"
        else:
            efg = None if frac == 0 else (None, frac if frac < 1 else None, None, None)
            model = Model(m, mat, efg=efg)
            t1 = time.perf_counter()
            K = model.stiffness()
            M = model.mass()
            info = model.partition.summary()
        t2 = time.perf_counter()
        for key, val in (("build", t1 - t0), ("assemble", t2 - t1), ("total", t2 - t0)):
            best[key] = min(best.get(key, 1e99), val)
        del K, M
    return {"kind": kind, "n": n, "frac": frac, "info": info, **best,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def run_case(kind, n, frac):
    """One case in its own process, on this tree's skfem_efg."""
    path = os.environ.get("PYTHONPATH")
    env = {**os.environ, "PYTHONPATH": ROOT + (os.pathsep + path if path else "")}
    out = subprocess.run([sys.executable, __file__, "--case", kind, str(n), str(frac)],
                         capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def measure(dofs=(20000, 100000), fractions=(0.0, 0.25, 0.5, 1.0)) -> list[dict]:
    """The benchmark's measurements, one dict per size: ``n`` (nodes per
    side), ``base`` (plain scikit-fem) and ``rows`` (the model at each EFG
    fraction); each case a dict of best-of-3 times (build, assemble, total,
    in s), the partition summary ``info`` and ``peak_mb`` of its process."""
    out = []
    for d in dofs:
        n = int(round((d / 2) ** 0.5))
        out.append({"n": n, "base": run_case("skfem", n, 0.0),
                    "rows": [run_case("model", n, f) for f in fractions]})
    return out


def slopes(size: dict) -> list[float] | None:
    """EFG cost per unit fraction at 0.25, 0.5, 1 (equal when linear)."""
    t = {r["frac"]: r["total"] for r in size["rows"]}
    if not all(f in t for f in (0.0, 0.25, 0.5, 1.0)):
        return None
    return [(t[f] - t[0.0]) / f for f in (0.25, 0.5, 1.0)]


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--dofs", type=int, nargs="+", default=[20000, 100000])
    ap.add_argument("--fractions", type=float, nargs="+", default=[0.0, 0.25, 0.5, 1.0])
    ap.add_argument("--case", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.case:
        print(json.dumps(case(args.case[0], int(args.case[1]), float(args.case[2]))))
        return
    print("Hybrid FE|EFG assembly (model build + stiffness + lumped mass), best of 3")
    for size in measure(args.dofs, args.fractions):
        n, base, rows = size["n"], size["base"], size["rows"]
        print(f"\n{n}×{n} nodes, {2 * n * n} DOFs; plain scikit-fem {base['total']:.3f} s "
              f"({base['peak_mb']:.0f} MB)")
        print(f"{'EFG frac':>8} {'cells':>36} {'build':>7} {'assemble':>8} {'total':>7} "
              f"{'vs skfem':>8} {'MB':>6}")
        for r in rows:
            print(f"{r['frac']:8.2f} {r['info']:>36} {r['build']:7.3f} {r['assemble']:8.3f} "
                  f"{r['total']:7.3f} {r['total'] / base['total']:8.2f} {r['peak_mb']:6.0f}")
        slope = slopes(size)
        if slope:
            print(f"EFG cost per unit fraction: {slope[0]:.2f}, {slope[1]:.2f}, {slope[2]:.2f} s "
                  f"(linear growth: equal numbers; spread "
                  f"{max(slope) / min(slope):.2f})")
            print(f"pure-FE model / plain scikit-fem: {rows[0]['total'] / base['total']:.2f} "
                  f"(target <= 1.2)")


if __name__ == "__main__":
    main()
