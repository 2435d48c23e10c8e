"""Benchmark: a whole crack-growth run against its step kernel's floor.

The floor of an explicit run is its number of steps × the time of one step
of the bare kernel (:func:`~skfem_efg.solvers.kernels.steps_kernel` called
on 500 steps at once, the better of one thread and all, best of 3),
measured in the same process on the run's first and last K. The run's
time (model build excluded; the split: steps, SIF evaluation, crack
updates, the rest) over that floor says what the run spends off the
kernel: recorders, the driver's bookkeeping, SIFs, updates. Measured idle
and with one other process busy on a whole core (started here).

Target (issue "lean and steady"): the seed's beam (problems.beam, 74 × 25
nodes, 53 025 steps) at ≤ 1.3 × its floor.

    python benchmarks/run_floor.py [--quick] [--no-busy]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

TARGET = 1.3
FLOOR_STEPS = 500


def kernel_floor(solver, state) -> dict:
    """s per step of the bare kernel on ``solver``'s K from a copy of
    ``state``: one thread, all threads (best of 3 blocks of FLOOR_STEPS
    through the run's own :meth:`Stepper.advance`, its tables of motions
    and loads included: a few µs a step)."""
    from skfem_efg.solvers import kernels

    out = {}
    for name, kernel in (("serial", kernels.steps_serial), ("parallel", kernels.steps_parallel)):
        best = np.inf
        for _ in range(3):
            s = state.copy()
            t0 = time.perf_counter()
            solver.stepper.advance(s, FLOOR_STEPS, kernel)
            best = min(best, (time.perf_counter() - t0) / FLOOR_STEPS)
        out[name] = best
    return out


def measure(quick: bool) -> dict:
    """One beam run and its floor (before and after it, on its first and
    last K)."""
    from skfem_efg.problems import beam

    kw = {"nx": 38, "ny": 13} if quick else {}
    setup = beam.build(**kw)
    s = setup.solver
    st0 = s.initial_state()
    s.run(steps=5)  # load the kernels
    before = kernel_floor(s, st0)
    r = beam.run(**kw)
    res = r["result"]
    after = kernel_floor(res.solver, res.state)
    floor = min(min(before.values()), min(after.values()))
    t = r["time"]
    return {"steps": r["steps"], "run": t["run"], "build": t["build"], "sifs": t["sifs"],
            "updates": t["updates"], "stepping": res.timing["steps"],
            "kernel": res.timing["kernel"]["kernel"], "floor": floor,
            "serial": min(before["serial"], after["serial"]),
            "parallel": min(before["parallel"], after["parallel"])}


def report(m: dict, label: str) -> float:
    """Print one row; the run / floor ratio."""
    fl = m["steps"] * m["floor"]
    ratio = m["run"] / fl
    rest = m["run"] - m["stepping"] - m["sifs"] - m["updates"]
    print(f"{label:>14} {m['steps']:>6} {1e3 * m['serial']:7.3f} {1e3 * m['parallel']:7.3f} "
          f"{fl:7.1f} {m['run']:7.1f} {m['stepping']:7.1f} {m['sifs']:6.1f} "
          f"{m['updates']:6.1f} {rest:6.1f} {m['kernel']:>8} {ratio:6.2f}")
    return ratio


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the 38 × 13 beam")
    ap.add_argument("--no-busy", action="store_true", help="skip the loaded-machine run")
    args = ap.parse_args(argv)
    print(f"beam {'38 × 13' if args.quick else '74 × 25'}: the run (build excluded) over "
          f"steps × the better bare kernel (ms a step, one thread / all)")
    print(f"{'machine':>14} {'steps':>6} {'1 thr':>7} {'all':>7} {'floor s':>7} {'run s':>7} "
          f"{'steps':>7} {'SIFs':>6} {'upd.':>6} {'rest':>6} {'kernel':>8} {'ratio':>6}")
    ratios = [report(measure(args.quick), "idle")]
    if not args.no_busy:
        from busy import one_core_busy

        with one_core_busy():
            ratios.append(report(measure(args.quick), "one core busy"))
    worst = max(ratios)
    print(f"target run ≤ {TARGET} × floor: {'met' if worst <= TARGET else 'NOT met'} "
          f"(worst {worst:.2f})")


if __name__ == "__main__":
    main()
