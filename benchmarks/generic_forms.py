"""Benchmark: any scikit-fem form on an EFG basis.

Three ways to assemble the same matrix on the Timoshenko cantilever's
EFG basis (4×4 Gauss, d_max 3.5), measured in one run:

- scikit-fem's ``asm``: its loop over pairs of local DOFs (one form call
  per pair, ~6400 per cell), one repetition;
- ``skfem_efg.asm``: the generic fast path (coefficients from 36 form
  calls, BLAS local matrices, numba scatter), best of 3;
- the hand-written kernels ``skfem_efg.stiffness`` and
  ``skfem_efg.consistent_mass``, best of 3 (numba on all threads).

Forms: isotropic elasticity, the consistent mass, and an anisotropic
elasticity with a coefficient varying in x (no hand-written kernel).
Targets: the generic path within 2× of the hand-written one, and ≥ 50×
faster than scikit-fem's loop.

    python benchmarks/generic_forms.py [--sizes 48x12 96x24] [--no-loop]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

FORMS = ("elasticity", "mass", "anisotropic, varying")
D_ANISO = np.array([[5.0, 1.2, 0.3], [1.2, 3.0, -0.4], [0.3, -0.4, 1.1]])


def _forms(mat):
    from skfem import BilinearForm
    from skfem.helpers import dot
    from skfem.models.elasticity import linear_elasticity

    @BilinearForm
    def anisotropic(u, v, w):
        eu = [u.grad[0][0], u.grad[1][1], u.grad[0][1] + u.grad[1][0]]
        ev = [v.grad[0][0], v.grad[1][1], v.grad[0][1] + v.grad[1][0]]
        c = 1.0 + 0.1 * w.x[0]
        return c * sum(D_ANISO[i, j] * eu[j] * ev[i] for i in range(3) for j in range(3))

    return {"elasticity": linear_elasticity(mat.lam, mat.mu),
            "mass": BilinearForm(lambda u, v, w: mat.rho * dot(u, v)),
            "anisotropic, varying": anisotropic}


def _best(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def measure_size(nx: int, ny: int, loop: bool = True) -> dict:
    """Times (s) of each form on the nx × ny cantilever: 'generic', 'hand'
    (None without a kernel), 'loop' (None unless ``loop``), and the largest
    relative difference between the paths' matrices."""
    import numba
    import skfem

    from skfem_efg import EFGBasis, Elastic, consistent_mass, stiffness
    from skfem_efg.forms import asm
    from skfem_efg.problems.timoshenko import Cantilever

    mat = Elastic(1e3, 0.3, rho=2.0)
    efg = EFGBasis(Cantilever().mesh(nx, ny))
    forms = _forms(mat)
    small = EFGBasis(skfem.MeshQuad.init_tensor(*2 * [np.linspace(0, 1, 5)]))
    for f in forms.values():  # compile / load the kernels
        asm(f, small)
    stiffness(small, mat), consistent_mass(small, 1.0)
    hand = {"elasticity": lambda: stiffness(efg, mat),
            "mass": lambda: consistent_mass(efg, mat.rho)}
    out = {"dofs": int(efg.N), "cells": int(efg.nelems), "nbfun": int(efg.Nbfun),
           "threads": numba.get_num_threads(), "forms": {}}
    for name, form in forms.items():
        tg, Kg = _best(lambda f=form: asm(f, efg))
        row = {"generic": tg, "hand": None, "loop": None, "diff": 0.0}
        scale = abs(Kg).max()
        if name in hand:
            row["hand"], Kh = _best(hand[name])
            row["diff"] = max(row["diff"], abs(Kg - Kh).max() / scale)
        if loop:
            row["loop"], Kl = _best(lambda f=form: skfem.asm(f, efg), repeat=1)
            row["diff"] = max(row["diff"], abs(Kg - Kl).max() / scale)
        out["forms"][name] = row
    return out


def measure(sizes=((48, 12), (96, 24)), loop: bool = True) -> dict:
    return {f"{nx}x{ny}": measure_size(nx, ny, loop) for nx, ny in sizes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["48x12", "96x24"])
    ap.add_argument("--no-loop", action="store_true", help="leave out scikit-fem's loop")
    a = ap.parse_args()
    sizes = [tuple(int(v) for v in s.split("x")) for s in a.sizes]
    res = measure(sizes, loop=not a.no_loop)
    print(f"{'mesh':>7} {'form':>22} {'loop':>9} {'generic':>9} {'hand':>9} "
          f"{'generic/hand':>13} {'loop/generic':>13} {'max diff':>9}")
    for size, r in res.items():
        for name, row in r["forms"].items():
            loop_t = "" if row["loop"] is None else f"{row['loop']:.3f}"
            hand_t = "" if row["hand"] is None else f"{row['hand']:.4f}"
            gh = "" if row["hand"] is None else f"{row['generic'] / row['hand']:.2f}"
            lg = "" if row["loop"] is None else f"{row['loop'] / row['generic']:.0f}"
            print(f"{size:>7} {name:>22} {loop_t:>9} {row['generic']:9.4f} {hand_t:>9} "
                  f"{gh:>13} {lg:>13} {row['diff']:9.1e}")
    print(f"numba threads: {next(iter(res.values()))['threads']}")


if __name__ == "__main__":
    main()
