"""Benchmark (b): EFG stiffness assembly against scikit-fem's Q4 asm.

For n×n-node square meshes, measured in one run (each case in its own
process so peak memory is its own; best of 3 warm repetitions):

- Q4: ``Basis(mesh, ElementVector(ElementQuad1()))`` + ``asm(linear_elasticity)``;
- EFG: ``EFGBasis(mesh)`` (neighbour search + shape functions, 4×4 Gauss,
  d_max 3.5) + ``stiffness`` (numba, straight into CSR);
- EFG through scikit-fem's own ``asm`` (correct, Nbfun² Python calls),
  only at the smallest size, to show why the fast path exists.

Target (issue 2): EFG / Q4 time ratio ≤ 10 at 100×100 nodes.

    python benchmarks/assembly.py [--sizes 50 100 150]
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


def case(kind: str, n: int) -> dict:
    import numpy as np
    import skfem
    from skfem.models.elasticity import linear_elasticity

    from skfem_efg import EFGBasis, Elastic, stiffness

    mat = Elastic(1.0, 0.3)
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, n), np.linspace(0, 1, n))
    small = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 6), np.linspace(0, 1, 6))
    stiffness(EFGBasis(small), mat)  # compile / load the kernels
    times = {}
    for _ in range(3):
        t0 = time.perf_counter()
        if kind == "q4":
            b = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()))
            t1 = time.perf_counter()
            K = skfem.asm(linear_elasticity(mat.lam, mat.mu), b)
        else:
            b = EFGBasis(m)
            t1 = time.perf_counter()
            if kind == "efg":
                K = stiffness(b, mat)
            else:
                K = skfem.asm(linear_elasticity(mat.lam, mat.mu), b)
        t2 = time.perf_counter()
        for key, val in (("basis", t1 - t0), ("assemble", t2 - t1), ("total", t2 - t0)):
            times[key] = min(times.get(key, np.inf), val)
        if kind == "efg_skfem":
            break
    return {"kind": kind, "n": n, "dofs": int(K.shape[0]), "nnz": int(K.nnz), **times,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def run_case(kind: str, n: int) -> dict:
    """One case in its own process, on this tree's skfem_efg."""
    path = os.environ.get("PYTHONPATH")
    env = {**os.environ, "PYTHONPATH": ROOT + (os.pathsep + path if path else "")}
    out = subprocess.run([sys.executable, __file__, "--case", kind, str(n)],
                         capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def measure(sizes=(50, 100, 150), slow_n: int = 30) -> dict:
    """The benchmark's measurements: ``rows``, one (Q4, EFG) pair of case
    dicts per size (times in s, best of 3; nnz; peak MB of each process),
    and at ``slow_n`` nodes per side EFG through scikit-fem's ``asm``
    (``slow``) against the fast path (``fast``)."""
    rows = [(run_case("q4", n), run_case("efg", n)) for n in sizes]
    return {"rows": rows, "slow": run_case("efg_skfem", slow_n), "fast": run_case("efg", slow_n)}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 100, 150])
    ap.add_argument("--case", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.case:
        print(json.dumps(case(args.case[0], int(args.case[1]))))
        return
    got = measure(args.sizes)
    rows, slow, fast = got["rows"], got["slow"], got["fast"]
    print("EFG stiffness assembly vs scikit-fem Q4 (same nodes; times in s, best of 3)")
    print(f"{'nodes':>8} {'DOFs':>7} {'Q4 total':>9} {'EFG basis':>9} {'EFG K':>7} "
          f"{'EFG total':>9} {'ratio':>6} {'nnz EFG/Q4':>10} {'MB Q4':>6} {'MB EFG':>7}")
    for q4, efg in rows:
        print(f"{q4['n']:>4}×{q4['n']:<3} {q4['dofs']:>7} {q4['total']:9.3f} {efg['basis']:9.3f} "
              f"{efg['assemble']:7.3f} {efg['total']:9.3f} {efg['total'] / q4['total']:6.1f} "
              f"{efg['nnz'] / q4['nnz']:10.1f} {q4['peak_mb']:6.0f} {efg['peak_mb']:7.0f}")
    print(f"\nat {slow['n']}×{slow['n']} nodes: EFG via scikit-fem asm {slow['assemble']:.2f} s "
          f"({slow['peak_mb']:.0f} MB peak) vs fast path {fast['assemble']:.3f} s "
          f"({fast['peak_mb']:.0f} MB): {slow['assemble'] / fast['assemble']:.0f}× faster")
    for q4, efg in rows:
        if q4["n"] == 100:
            r = efg["total"] / q4["total"]
            print(f"target ratio <= 10 at 100×100 nodes: {'met' if r <= 10 else 'NOT met'} "
                  f"({r:.1f})")


if __name__ == "__main__":
    main()
