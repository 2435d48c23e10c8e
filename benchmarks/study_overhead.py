"""Benchmark: what a study costs beyond its runs, local pool against Dask.

N runs of a scene that only sleeps (no CPU, so the shared machine's load
does not matter) on 2 workers: wall time against the ideal N·t/2, and the
same with t = 0 (pure per-run overhead: submit, pickling, result.json,
table). Pool / cluster start-up is excluded.

    python benchmarks/study_overhead.py [--runs 40] [--sleep 0.25]
"""

from __future__ import annotations

import argparse
import multiprocessing
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from skfem_efg.studies import grid, run_study


def sleep_scene(params, folder):
    time.sleep(params["t"])
    return {"slept": params["t"]}


def timed(executor, params, folder) -> float:
    t0 = time.perf_counter()
    run_study(sleep_scene, params, folder, executor, progress=False)
    return time.perf_counter() - t0


def measure(runs: int = 40, sleep: float = 0.25) -> list[tuple]:
    """The benchmark's rows: (executor, sleep per run, wall, ideal wall,
    runner cost per run), all in s, for the local pool and Dask at ``sleep``
    and at 0 s."""
    from distributed import Client, LocalCluster

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        pool = ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver"))
        [f.result() for f in [pool.submit(time.sleep, 0.2) for _ in range(2)]]
        with LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                          dashboard_address=":0") as cluster, Client(cluster) as client:
            for t in (sleep, 0.0):
                params = grid(i=range(runs), t=[t])
                ideal = runs * t / 2
                for name, ex in (("local pool", pool), ("Dask", client)):
                    wall = timed(ex, params, Path(tmp) / f"{name}-{t}")
                    rows.append((name, t, wall, ideal, (wall - ideal) / runs))
        pool.shutdown()
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--sleep", type=float, default=0.25)
    args = ap.parse_args(argv)
    rows = measure(args.runs, args.sleep)
    print(f"{args.runs} runs on 2 workers")
    print(f"{'executor':10} {'sleep [s]':>9} {'wall [s]':>9} {'ideal [s]':>9} "
          f"{'overhead/run [ms]':>18}")
    for name, t, wall, ideal, per in rows:
        print(f"{name:10} {t:9.2f} {wall:9.2f} {ideal:9.2f} {1e3 * per:18.1f}")


if __name__ == "__main__":
    main()
