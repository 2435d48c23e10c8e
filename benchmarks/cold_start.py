"""Benchmark: cold start, a script's time with an empty numba cache against
its time with a warm one (issue #22).

A fresh install has no compiled kernels: the first run compiles every
numba kernel it calls. Two cases, each run in a subprocess, first cold
(``NUMBA_CACHE_DIR`` pointing to a new, empty temporary directory, so the
user's own cache next to the sources is neither read nor touched) and then
warm (the same directory, now filled by the cold run):

- *small static*: the README's first script (EFG cantilever, 49 × 13
  nodes, stiffness, Lagrange-multiplier solve); target: cold at most 5 s
  more than warm;
- *quick beam*: ``python examples/beam_crack_growth.py --quick --out TMP``
  (crack growth, explicit dynamics, crack updates): no target (the issue
  sets one for the small script only); shown for what a scene compiles.

The machine may be shared: the table gives wall time and CPU time (user +
sys of the child) of every run, and the load average (``os.getloadavg``)
before each. The targets are judged on CPU time, which another process's
load inflates less than wall time (compiling is single-threaded, so on an
idle machine the extra CPU time is the extra wall time).

    python benchmarks/cold_start.py [--cases small,beam]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SMALL = '''
import numpy as np, skfem
from skfem import LinearForm, asm
from skfem.helpers import dot
from skfem_efg import EFGBasis, Elastic, Dirichlet, solve, stiffness

mat = Elastic(E=3e7, nu=0.3, rho=1.0, plane="stress")
mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 48, 49), np.linspace(-6, 6, 13))
mesh = mesh.with_boundaries({"left": lambda x: x[0] == 0, "right": lambda x: x[0] == 48})
efg = EFGBasis(mesh, dmax=3.5)
K = stiffness(efg, mat)
f = asm(LinearForm(lambda v, w: dot([0 * w.x[0], -1000 / 12 + 0 * w.x[0]], v)),
        efg.boundary("right"))
u = solve(K, f, bcs=[Dirichlet(efg.boundary("left"), 0.0, method="lagrange")])
print(efg.displacement(u, np.array([[48.0], [0.0]])))
'''

#: case name → (label, extra seconds allowed cold over warm)
TARGETS = {"small": ("small static", 5.0), "beam": ("quick beam", None)}


def _command(case: str, out: str) -> list[str]:
    if case == "small":
        return [sys.executable, "-c", SMALL]
    return [sys.executable, str(ROOT / "examples" / "beam_crack_growth.py"), "--quick",
            "--out", out]


def run_once(cmd: list[str], cache_dir: str) -> tuple[float, float]:
    """(wall, CPU = user + sys) in s of one child run with numba's cache in
    ``cache_dir``; raises if the child fails."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise RuntimeError(f"{cmd} failed:\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def measure(cases: list[str]) -> list[dict]:
    """One row per case: cold and warm wall and CPU times (s), the load
    average before each run, the extra CPU time and whether it meets the
    case's target."""
    rows = []
    for case in cases:
        label, target = TARGETS[case]
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as tmp:
            cache, out = str(Path(tmp) / "cache"), str(Path(tmp) / "out")
            cmd = _command(case, out)
            load_cold = os.getloadavg()[0]
            cold = run_once(cmd, cache)
            load_warm = os.getloadavg()[0]
            warm = run_once(cmd, cache)
        extra = cold[1] - warm[1]
        rows.append({"case": label, "cold_wall": cold[0], "cold_cpu": cold[1],
                     "warm_wall": warm[0], "warm_cpu": warm[1], "load_cold": load_cold,
                     "load_warm": load_warm, "extra_wall": cold[0] - warm[0],
                     "extra_cpu": extra, "target": target,
                     "ok": None if target is None else extra <= target})
    return rows


def _target(r: dict) -> str:
    """The target and whether it is met ("—" without one)."""
    if r["target"] is None:
        return "—"
    return f"≤ {r['target']:.0f}: {'met' if r['ok'] else 'not met'}"


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table."""
    lines = ["| case | cold wall / CPU (s) | warm wall / CPU (s) | extra wall / CPU (s) | "
             "target extra CPU (s) | load cold / warm |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['cold_wall']:.1f} / {r['cold_cpu']:.1f} | "
                     f"{r['warm_wall']:.1f} / {r['warm_cpu']:.1f} | "
                     f"{r['extra_wall']:.1f} / {r['extra_cpu']:.1f} | {_target(r)} | "
                     f"{r['load_cold']:.2f} / "
                     f"{r['load_warm']:.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="small,beam",
                    help="comma-separated cases: " + ", ".join(TARGETS))
    args = ap.parse_args()
    cases = [c for c in args.cases.split(",") if c]
    unknown = sorted(set(cases) - set(TARGETS))
    if unknown:
        ap.error(f"unknown cases {unknown}; choose from {sorted(TARGETS)}")
    print(f"{os.cpu_count()} cores, numba cache in a new temporary directory per case")
    print(table(measure(cases)))


if __name__ == "__main__":
    main()
