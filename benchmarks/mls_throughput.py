"""Benchmark (a): MLS shape functions + gradients per second, linear basis.

Regular 100×100-node grid, d_max = 3.5, tensor cubic weights: every
Gauss point sees 7 × 7 = 49 nodes. Measured in one run, best of 3, warm
(compiled), all numba threads:

- the headline: a whole ``EFGBasis(mesh)`` build (quadrature points,
  neighbour search, allocation of the output arrays, the kernel), what a
  user pays for a basis;
- kernel only (the neighbour lists and output arrays given):
  per-point neighbour lists (49 candidates each), the production kernel;
- per-cell lists (64 candidates, 49 nonzero), the lists ``EFGBasis`` uses;
- a straightforward numba kernel (generic m×m Gauss–Jordan per point);
- naive NumPy (a Python loop over points, vectorised over neighbours).

and the neighbour search for each kind of list, which the kernel-only rows
leave out.

Targets (issue #22), idle, on 2 cores: the kernel ≥ 3 M points/s and a
whole build ≥ 1.5 M points/s.

    python benchmarks/mls_throughput.py [--n 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import skfem
from numba import get_num_threads

from skfem_efg import EFGBasis, mls


def best(fn, repeat=3):
    out, ts = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return min(ts), out


def naive_numpy(points, nodes, supp, lists):
    """Textbook MLS: per point, weights, A, A_x, A_y and solves in NumPy."""
    out = []
    for x, nb in zip(points, lists):
        d = x - nodes[nb]
        r = np.abs(d) / supp[nb]
        w1 = np.where(r <= 0.5, 2 / 3 - 4 * r**2 + 4 * r**3, 4 / 3 * (1 - r) ** 3)
        dw1 = np.where(r <= 0.5, -8 * r + 12 * r**2, -4 * (1 - r) ** 2) * np.sign(d) / supp[nb]
        w = w1[:, 0] * w1[:, 1]
        wx, wy = dw1[:, 0] * w1[:, 1], w1[:, 0] * dw1[:, 1]
        P = np.c_[np.ones(len(nb)), nodes[nb]]
        A = (P.T * w) @ P
        Ax = (P.T * wx) @ P
        Ay = (P.T * wy) @ P
        p = np.array([1.0, *x])
        g = np.linalg.solve(A, p)
        gx = np.linalg.solve(A, np.array([0, 1.0, 0]) - Ax @ g)
        gy = np.linalg.solve(A, np.array([0, 0, 1.0]) - Ay @ g)
        out.append((P @ g * w, P @ gx * w + P @ g * wx, P @ gy * w + P @ g * wy))
    return out


KINDS = (("build", "whole EFGBasis build (search + alloc + kernel)"),
         ("per_point", "kernel only, per-point lists (49)"),
         ("per_cell", "kernel only, per-cell lists (64, EFGBasis's)"),
         ("generic", "kernel only, straightforward numba (generic m×m)"),
         ("naive", "naive NumPy kernel (extrapolated from 2000 pts)"))


def measure(n: int = 100) -> dict:
    """The benchmark's measurements on an n×n-node grid: ``times`` (s, best
    of 3, warm) for each key of `KINDS`, ``search_cell`` / ``search_point``
    (the neighbour searches the kernel-only rows leave out), ``points``,
    ``candidates`` (median per point) and ``threads`` (numba's)."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, n), np.linspace(0, 1, n))
    b = EFGBasis(m)  # compiles the kernels
    c = b.cloud
    xq = b.xq
    npts = xq.shape[0] * xq.shape[1]
    pts = np.ascontiguousarray(xq.reshape(-1, 1, 2))
    nbr_p, nnb_p = c.neighbours(pts)
    nbr_c, nnb_c = c.neighbours(xq)
    rho_p = np.full(nbr_p.shape[0], 3.5 / (n - 1))
    rho_c = np.full(nbr_c.shape[0], 3.5 / (n - 1))
    tips = np.zeros((1, 1, 3))
    mask = np.ones((3, 1, 1, 1))

    def linear(points, nbr, nnb, rho):
        return mls.shape_functions(points, c.x, c.supp, nbr, nnb, rho, 0, 0, 3, tips, mask,
                                   np.full(points.shape[0], -1), 1e12)

    def generic(points, nbr, nnb, rho):
        ng, nq = points.shape[:2]
        nmax = nbr.shape[1]
        phi = np.empty((ng, nmax, nq))
        dphi = np.empty((2, ng, nmax, nq))
        cond = np.zeros((ng, nq))
        seen = np.zeros((ng, nq), np.int32)
        status = np.zeros((ng, nq), np.int8)
        mls.general.shape_general(points, c.x, c.supp, nbr, nnb, rho, 0, 0, 3,
                                  np.zeros(points.shape[:2] + (3,)), mask, np.full(ng, -1), phi,
                                  dphi[0], dphi[1], cond, seen, status)
        return phi

    linear(pts, nbr_p, nnb_p, rho_p)
    generic(pts[:100], nbr_p[:100], nnb_p[:100], rho_p[:100])
    t = {}
    t["per_point"], out = best(lambda: linear(pts, nbr_p, nnb_p, rho_p))
    t["per_cell"], _ = best(lambda: linear(xq, nbr_c, nnb_c, rho_c))
    t["generic"], phi_gen = best(lambda: generic(pts, nbr_p, nnb_p, rho_p))
    assert abs(phi_gen - out[0]).max() < 1e-12
    k = min(2000, npts)
    lists = [nbr_p[i, : nnb_p[i]] for i in range(k)]
    t_np, _ = best(lambda: naive_numpy(pts[:k, 0], c.x, c.supp, lists), repeat=1)
    t["naive"] = t_np * npts / k
    t_search, _ = best(lambda: c.neighbours(pts), repeat=1)
    t_search_c, _ = best(lambda: c.neighbours(xq))
    t["build"], _ = best(lambda: EFGBasis(m))
    return {"n": n, "points": npts, "candidates": int(np.median(nnb_p)),
            "threads": get_num_threads(), "times": t, "search_cell": t_search_c,
            "search_point": t_search}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100, help="nodes per side")
    args = ap.parse_args(argv)
    r = measure(args.n)
    n, npts, t = r["n"], r["points"], r["times"]
    print(f"MLS throughput, linear basis, {n}×{n} nodes, {npts} points, "
          f"{r['candidates']} candidates per point, {r['threads']} numba threads "
          "(naive NumPy: one thread)")
    print(f"{'':52} {'time [s]':>9} {'points/s':>12} {'vs naive':>9}")
    for key, name in KINDS:
        print(f"{name:52} {t[key]:9.3f} {npts / t[key]:12,.0f} {t['naive'] / t[key]:9.0f}×")
    print(f"neighbour search (node bins + support test), not in the kernel rows: per-cell lists "
          f"{r['search_cell']:.3f} s, per-point lists {r['search_point']:.3f} s")
    for name, key, target in (("whole EFGBasis build", "build", 1.5e6),
                              ("kernel only, per-cell", "per_cell", 3e6),
                              ("kernel only, per-point", "per_point", 3e6)):
        rate = npts / t[key]
        print(f"target >= {target:,.0f} points/s, {name}: "
              f"{'met' if rate >= target else 'NOT met'} ({rate:,.0f})")


if __name__ == "__main__":
    main()
