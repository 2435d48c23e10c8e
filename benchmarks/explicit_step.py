"""Benchmark: time per explicit step against one CSR product with the same K,
on one thread, on all threads and as a user's run picks (``threads="auto"``),
idle and with one other process busy on a whole core.

The sparse matrix–vector product K·u is the memory-bound floor of an
explicit step. Models: pure-FE and hybrid (EFG in the middle third) strips
of ~10⁴ and ~10⁵ DOFs, and the seed's beam (problems.beam, 74 × 25 nodes;
its K has just over 10⁶ entries). Per model, in one run: scipy's K @ u (one
thread), and the mean step of runs of at least 400 steps and 2 s (best of
3 rounds of the three, interleaved so that a change of the machine's load
hits each alike, each on a fresh integrator, so ``auto`` pays its probes)
with the serial kernel, the parallel kernel and ``auto`` (the kernel it
settled on shown).
The kernels give bit-identical results.

Targets (issue 4 and "threads that never hurt"): auto step / K@u ≤ 1.3;
with one core busy, auto no slower than the one-thread step; idle, auto
at least as fast as the better fixed kernel (5 % for noise).

    python benchmarks/explicit_step.py [--dofs 10000 100000] [--no-busy]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np
import skfem

from skfem_efg import Elastic, Explicit, Load, Model, Motion, Step, Support

STEPS = 400  # steps of a timed run at least
RUN_SECONDS = 2.0  # and at least this long on one thread (probes amortise as in a run)
MODES = ("serial", "parallel", "auto")
REPEAT = 3  # rounds of the three modes (best of each)


def _best(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _strip(n_dofs: int, hybrid: bool) -> tuple[str, Explicit]:
    mat = Elastic(31.37e9, 0.2, 2400.0)
    ny = max(4, int(round(np.sqrt(n_dofs / 2 / 3))))
    nx = int(round(n_dofs / 2 / (ny + 1))) - 1
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 3, nx + 1), np.linspace(0, 1, ny + 1))
    model = Model(m, mat, efg=(1.0, 2.0, None, None) if hybrid else None)
    left = model.dofs(facets=lambda x: np.isclose(x[0], 0))
    top = model.traction(lambda x: np.isclose(x[1], 1.0), (0.0, -1e5))
    pull = Motion(model.dofs(nodes=[m.nvertices - 1], components="x"), "velocity", 0.1,
                  Step(0.0), "pull")
    s = Explicit.from_model(model, loads=[Load(top, Step(0.0))],
                            motions=[Support(left, "clamp"), pull])
    return ("FE|EFG|FE" if hybrid else "FE"), s


def _beam() -> tuple[str, Explicit]:
    from skfem_efg.problems import beam

    return "beam 74 × 25", beam.build(0.672).solver


def _like(s: Explicit, mode: str) -> Explicit:
    """``s``'s problem on a fresh integrator whose kernel choice is ``mode``."""
    return Explicit(s.K, s.m, dt=s.dt, beta1=s.beta1, loads=s.loads, motions=s.motions,
                    omega_max=s.omega_max, threads=mode)


def measure(dofs=(10_000, 100_000)) -> dict:
    """The benchmark's measurements: ``threads`` (numba's), ``parallel_nnz``
    (below it ``auto`` keeps one thread without timing) and ``rows``, one
    dict per model: name, dofs, nnz, ``matvec`` (s, scipy's one-thread K @ u,
    best of 3 × 50), ``steps`` (of a timed run), ``serial``/``parallel``/
    ``auto`` (s per step, the best of three runs on a fresh integrator),
    ``kernel`` (what auto settled on) and ``rss_mb``, this process's peak
    so far."""
    import numba

    from skfem_efg.solvers import explicit

    models = [_strip(n, h) for n in dofs for h in (False, True)] + [_beam()]
    rows = []
    for name, s in models:
        u = np.random.default_rng(0).normal(size=s.N)
        K = s.K
        t_mv = _best(lambda K=K, u=u: [K @ u for _ in range(50)]) / 50
        row = {"model": name, "dofs": s.N, "nnz": int(K.nnz), "matvec": t_mv}
        probe = _like(s, "serial")
        probe.run(steps=5)  # load the kernels outside the timing
        t1 = _best(lambda probe=probe: probe.run(steps=20), 1) / 20
        steps = max(STEPS, int(np.ceil(RUN_SECONDS / t1)))
        row["steps"] = steps
        for mode in MODES:  # load each kernel outside the timing
            _like(s, mode).run(steps=5)
        best = dict.fromkeys(MODES, np.inf)
        for _ in range(REPEAT):  # the modes interleaved: a change of load hits all three
            for mode in MODES:
                fresh = _like(s, mode)
                t0 = time.perf_counter()
                fresh.run(steps=steps)
                best[mode] = min(best[mode], (time.perf_counter() - t0) / steps)
                if mode == "auto":
                    row["kernel"] = fresh.kernel_choice.choice
        row.update(best)
        row["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        rows.append(row)
    return {"threads": numba.get_num_threads(), "parallel_nnz": explicit.PARALLEL_NNZ,
            "rows": rows}


def report(got: dict, label: str) -> float:
    """Print one measurement's table; the worst auto / best-fixed ratio."""
    print(f"\n{label}: scipy K@u on 1 thread; numba {got['threads']} threads; auto times "
          f"both kernels from {got['parallel_nnz']:,} stiffness entries")
    print(f"{'model':>13} {'DOFs':>8} {'nnz/row':>7} {'K@u ms':>8} {'serial':>8} "
          f"{'parallel':>8} {'auto':>8} {'picked':>8} {'auto/K@u':>8} {'auto/best':>9}")
    worst = 0.0
    for r in got["rows"]:
        best = min(r["serial"], r["parallel"])
        worst = max(worst, r["auto"] / best)
        print(f"{r['model']:>13} {r['dofs']:>8,} {r['nnz'] / r['dofs']:7.0f} "
              f"{1e3 * r['matvec']:8.3f} {1e3 * r['serial']:8.3f} {1e3 * r['parallel']:8.3f} "
              f"{1e3 * r['auto']:8.3f} {r['kernel']:>8} {r['auto'] / r['matvec']:8.2f} "
              f"{r['auto'] / best:9.2f}")
    return worst


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--dofs", type=int, nargs="+", default=[10_000, 100_000])
    ap.add_argument("--no-busy", action="store_true", help="skip the loaded-machine run")
    args = ap.parse_args(argv)
    worst = report(measure(args.dofs), "idle")
    print(f"target idle auto ≤ 1.05 × the better kernel: "
          f"{'met' if worst <= 1.05 else 'NOT met'} (worst {worst:.2f})")
    if not args.no_busy:
        from busy import one_core_busy

        with one_core_busy():
            got = measure(args.dofs)
        report(got, "one core busy")
        worst = max(r["auto"] / r["serial"] for r in got["rows"])
        print(f"target busy auto ≤ 1.05 × one thread: {'met' if worst <= 1.05 else 'NOT met'} "
              f"(worst {worst:.2f})")


if __name__ == "__main__":
    main()
