"""Benchmark: time per explicit step against one CSR product with the same K.

The sparse matrix–vector product K·u is the memory-bound floor of an
explicit step. For pure-FE and hybrid (EFG in the middle third) strips of
~10⁴ and ~10⁵ DOFs, measured in one run: scipy's K @ u (one thread),
the integrator's step with the kernel a user gets by default (fused numba
predictor + CSR product + update, prescribed DOFs, load; one thread below
``explicit.PARALLEL_NNZ`` stiffness entries, all numba threads from it),
steps per second and peak memory (RSS of this process); then, separately
labelled, the step with each kernel forced (one thread; all threads) and
its ratio to the same one-thread K @ u.

Target (issue 4): default step / matvec ≤ 1.3.

    python benchmarks/explicit_step.py [--dofs 10000 100000]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np
import skfem

from skfem_efg import Elastic, Explicit, Load, Model, Motion, Step, Support


def timed(fn, repeat):
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def measure(dofs=(10_000, 100_000)) -> dict:
    """The benchmark's measurements: ``threads`` (numba's), ``parallel_nnz``
    (the default kernel's switch) and ``rows``, one dict per model: name,
    dofs, nnz, ``default`` (threads of the kernel a user's run picks) and
    the best-of-3 × 50 times in s of scipy's one-thread K @ u (``matvec``),
    the default step (``step``), the step forced to one thread (``one``)
    and to all threads (``all``); ``rss_mb``, this process's peak so far."""
    import numba

    from skfem_efg.solvers import explicit

    mat = Elastic(31.37e9, 0.2, 2400.0)
    nt = numba.get_num_threads()
    rows = []
    for n_dofs in dofs:
        ny = max(4, int(round(np.sqrt(n_dofs / 2 / 3))))
        nx = int(round(n_dofs / 2 / (ny + 1))) - 1
        m = skfem.MeshQuad.init_tensor(np.linspace(0, 3, nx + 1), np.linspace(0, 1, ny + 1))
        for name, efg in (("FE", None), ("FE|EFG|FE", (1.0, 2.0, None, None))):
            model = Model(m, mat, efg=efg)
            K = model.stiffness()
            left = model.dofs(facets=lambda x: np.isclose(x[0], 0))
            top = model.traction(lambda x: np.isclose(x[1], 1.0), (0.0, -1e5))
            s = Explicit.from_model(model, loads=[Load(top, Step(0.0))],
                                    motions=[Support(left, "clamp"),
                                             Motion(model.dofs(nodes=[m.nvertices - 1],
                                                               components="x"), "velocity",
                                                    0.1, Step(0.0), "pull")])
            st = s.initial_state()
            u = np.random.default_rng(0).normal(size=K.shape[0])
            Kc = s.K
            t_mv = timed(lambda Kc=Kc, u=u: Kc @ u, 50)
            saved = explicit.PARALLEL_NNZ
            try:
                for force in (0, 1 << 62):  # compile both kernels before timing
                    explicit.PARALLEL_NNZ = force
                    s.step(st)
                explicit.PARALLEL_NNZ = saved
                # the default: what a user's run picks
                default = nt if Kc.nnz >= explicit.PARALLEL_NNZ else 1
                t_st = timed(lambda s=s, st=st: s.step(st), 50)
                explicit.PARALLEL_NNZ = 1 << 62  # forced: one thread
                t_1 = timed(lambda s=s, st=st: s.step(st), 50)
                explicit.PARALLEL_NNZ = 0  # forced: all threads
                t_n = timed(lambda s=s, st=st: s.step(st), 50)
            finally:
                explicit.PARALLEL_NNZ = saved
            rows.append({"model": name, "dofs": int(K.shape[0]), "nnz": int(Kc.nnz),
                         "default": default, "matvec": t_mv, "step": t_st, "one": t_1,
                         "all": t_n,
                         "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024})
    return {"threads": nt, "parallel_nnz": explicit.PARALLEL_NNZ, "rows": rows}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--dofs", type=int, nargs="+", default=[10_000, 100_000])
    args = ap.parse_args(argv)
    got = measure(args.dofs)
    nt = got["threads"]
    print(f"scipy K@u: 1 thread; numba: {nt} threads available; default kernel: 1 thread "
          f"below {got['parallel_nnz']:.0e} stiffness entries, {nt} from it")
    print(f"{'model':>10} {'DOFs':>7} {'nnz/row':>7} {'K@u [ms]':>9} {'default':>8} "
          f"{'step [ms]':>9} {'ratio':>6} {'steps/s':>8} | {'forced 1 thr':>12} {'ratio':>6} "
          f"{f'forced {nt} thr':>12} {'ratio':>6} {'RSS MB':>7}")
    for r in got["rows"]:
        t_mv, t_st, t_1, t_n = r["matvec"], r["step"], r["one"], r["all"]
        print(f"{r['model']:>10} {r['dofs']:>7} {r['nnz'] / r['dofs']:7.0f} {1e3 * t_mv:9.3f} "
              f"{str(r['default']) + ' thr':>8} {1e3 * t_st:9.3f} {t_st / t_mv:6.2f} "
              f"{1 / t_st:8.0f} | {1e3 * t_1:10.3f}ms {t_1 / t_mv:6.2f} {1e3 * t_n:10.3f}ms "
              f"{t_n / t_mv:6.2f} {r['rss_mb']:7.0f}")
    worst = max(r["step"] / r["matvec"] for r in got["rows"])
    print(f"target default step / matvec <= 1.3: {'met' if worst <= 1.3 else 'NOT met'} "
          f"(worst {worst:.2f}); every ratio is against scipy's one-thread K@u")


if __name__ == "__main__":
    main()
