"""Memory per DOF of the Kalthoff–Winkler plate (issue 22).

For each N (N × N nodes, 2N² DOFs) a fresh process builds the plate
(:func:`skfem_efg.problems.kalthoff.build`: the model, K, the lumped mass
and the explicit integrator with its step-size estimate), runs ``--steps``
steps and then ``--updates`` crack updates as the growth driver does them
(the notch's tip advanced by d/2 each, K and m patched in place). Printed
per DOF (KB = 1024 bytes):

- build: resident memory after the build (VmRSS), and its parts: the
  shape-function arrays held by the model's bases (``mls``, points,
  weights), K (data, indices, indptr), the CSR pattern the model keeps,
  and the rest (interpreter, libraries, compiled kernels, everything else);
- peak: the high-water mark (VmHWM) over build, run and updates;
- after: VmRSS after the updates;

beside the target (12 KB per DOF at peak), and the largest N whose
peak fits in ``--budget`` GB, the peak taken as a + b·DOFs through the
two largest N measured, with its run time to 90 µs (≈ N³, from
``--t151`` s at 151²).

(101² puts the notch on a node row: 103² instead.) Run with the
repository on PYTHONPATH to measure its working tree.

    python benchmarks/memory_per_dof.py [--n 51 103 151] [--steps 200] [--updates 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import numpy as np

KB = 1024.0
TARGET_KB = 12.0


def _status(key: str) -> int:
    """VmRSS / VmHWM of this process in bytes (0 off Linux)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _arrays_nbytes(obj, seen: set, depth: int = 0) -> int:
    """Bytes of the NumPy arrays reachable from ``obj``'s attributes (views
    counted once, by their base buffer)."""
    if depth > 3 or id(obj) in seen:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        base = obj
        while isinstance(base.base, np.ndarray):
            base = base.base
        if id(base) in seen and base is not obj:
            return 0
        seen.add(id(base))
        return base.nbytes
    if isinstance(obj, (list, tuple)):
        return sum(_arrays_nbytes(o, seen, depth + 1) for o in obj)
    d = getattr(obj, "__dict__", None)
    if d is None and hasattr(obj, "__dataclass_fields__"):
        d = {k: getattr(obj, k) for k in obj.__dataclass_fields__}
    if not d:
        return 0
    return sum(_arrays_nbytes(v, seen, depth + 1) for k, v in d.items()
               if k not in ("mesh", "cloud", "disc", "mapping", "elem", "_base"))


def _shape_bytes(model) -> int:
    seen: set = set()
    return sum(_arrays_nbytes(b, seen) for b in (model.efg, model.efg_cut, model.interface)
               if b is not None)


def _advance(model, d: float):
    """The model's cracks with the notch's tip moved by d along its last segment."""
    from skfem_efg.geometry import Crack

    out = []
    for c in model.cracks:
        pts = np.array(c.points, dtype=float)
        e = pts[-1] - pts[-2]
        pts[-1] = pts[-1] + d * e / np.hypot(*e)
        out.append(Crack(pts, tips=c.tips, name=c.name))
    return out


def measure(n: int, steps: int, updates: int) -> dict:
    """One plate in this process: the numbers of the table (bytes)."""
    import gc

    from skfem_efg.problems import kalthoff

    base = _status("VmRSS")
    model, solver, growth = kalthoff.build(n)
    gc.collect()
    K = solver.K
    row = {"n": n, "dofs": int(model.N), "base": base, "build": _status("VmRSS"),
           "build_hwm": _status("VmHWM"), "shape": _shape_bytes(model),
           "K": int(K.data.nbytes + K.indices.nbytes + K.indptr.nbytes)}
    pat = model.cache.pattern
    seen: set = set()
    _arrays_nbytes([K.indices, K.indptr], seen)  # the pattern shares K's index arrays
    row["pattern"] = 0 if pat is None else _arrays_nbytes(pat, seen)
    if steps:
        solver.run(steps=steps, driver=growth, progress=False)
    d = 0.5 * (0.1 / (n - 1)) * 2.0
    for _ in range(updates):
        K2, m2, _ = model.update_cracks(_advance(model, d), solver.K, solver.m, inplace=True)
        solver.update_matrices(K2, m2)
    gc.collect()
    row.update(after=_status("VmRSS"), peak=_status("VmHWM"),
               shape_after=_shape_bytes(model))
    return row


def _row_text(r: dict) -> str:
    n, kb = r["dofs"], lambda b: b / r["dofs"] / KB
    other = r["build"] - r["shape"] - r["K"] - r["pattern"]
    return (f"{r['n']:>4}² {n:>7} | {kb(r['build']):6.1f} {kb(r['shape']):6.1f} "
            f"{kb(r['K']):5.1f} {kb(r['pattern']):5.1f} {kb(other):6.1f} | "
            f"{kb(r['peak']):6.1f} {kb(r['after']):6.1f} | {r['peak'] / 2**30:6.2f} "
            f"{'yes' if kb(r['peak']) <= TARGET_KB else 'no':>5}")


def largest_fitting(rows: list, budget: float) -> tuple[int, float]:
    """(largest n with n² nodes whose peak fits ``budget`` bytes, bytes per
    DOF): the peak as a + b·DOFs through the two largest plates measured
    (one plate: a = the interpreter's RSS before the build)."""
    rows = sorted(rows, key=lambda r: r["dofs"])
    hi = rows[-1]
    if len(rows) > 1:
        lo = rows[-2]
        b = (hi["peak"] - lo["peak"]) / (hi["dofs"] - lo["dofs"])
    else:
        b = (hi["peak"] - hi["base"]) / hi["dofs"]
    a = hi["peak"] - b * hi["dofs"]
    return int(np.floor(np.sqrt((budget - a) / b / 2.0))), b


def measure_all(ns, steps: int, updates: int) -> list:
    """:func:`measure` of each N, each in a fresh process."""
    rows = []
    for n in ns:
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "--steps",
                              str(steps), "--updates", str(updates)],
                             check=True, capture_output=True, text=True).stdout
        rows.append(json.loads(out.strip().splitlines()[-1]))
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[51, 103, 151])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--updates", type=int, default=2)
    ap.add_argument("--budget", type=float, default=24.0, help="GB (2^30 bytes)")
    ap.add_argument("--t151", type=float, default=450.0, help="run time (s) at 151²")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(measure(a.one, a.steps, a.updates)))
        return
    rows = measure_all(a.n, a.steps, a.updates)
    print(f"KB per DOF (target ≤ {TARGET_KB:g} at peak); {a.steps} steps, "
          f"{a.updates} crack updates")
    print("    N    DOFs |  build  shape     K   patt  other |   peak  after | peak GB  ≤12?")
    for r in rows:
        print(_row_text(r))
    nmax, slope = largest_fitting(rows, a.budget * 2**30)
    t = a.t151 * (nmax / 151.0) ** 3
    print(f"peak grows by {slope / KB:.1f} KB per DOF (the two largest plates); largest plate "
          f"within {a.budget:g} GB at peak: {nmax}² nodes, {2 * nmax * nmax} DOFs; run to "
          f"90 µs ≈ {t:.0f} s ({t / 3600:.1f} h, ≈ N³ from {a.t151:g} s at 151²)")


if __name__ == "__main__":
    main()
