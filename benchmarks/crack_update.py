"""Incremental crack update against a full EFG rebuild (issue 6, item 3).

The seed's three-point-bend beam (74 × 25 nodes, EFG x ∈ [0.0251, 0.2067] m,
d = 1.5Δx): a crack from the bottom at midspan advances by d/2. "Full"
builds the model for the new crack (EFG basis of all EFG cells, stiffness
and lumped mass); "update" is what the growth driver pays at each update
(``CrackGrowth._update``): ``Model.update_cracks`` on the solver's K and m
(rebuild the affected cells, patch them in place), then
``solver.update_matrices`` on an ``Explicit`` built from the model (its
share of the update is printed; the solver's fingerprint is taken before
the clock starts, as ``Explicit.run`` does). Rows: the first
update after a build, straight and kinked; then a crack growing by
``--advances`` steps of d/2 with a 10° kink every third (the median update
after the first). Both in the same run, best of ``--repeat``; the ratio is
the target (≤ 0.10). Full builds and updates alternate, so both see the
same machine (below 2000 cells both run on one numba thread).

    python benchmarks/crack_update.py [--repeat 3] [--advances 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def beam_model(cracks, **kw):
    import skfem

    from skfem_efg import Elastic, Model

    mat = Elastic(E=31.37e9, nu=0.2, rho=2400.0, plane="stress", thickness=0.0254)
    L, D = 0.2286, 0.0762
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, L, 74), np.linspace(0, D, 25))
    fe = lambda x: (x[0] < 0.0188) | (x[0] > 0.2098)  # noqa: E731
    efg = lambda x: (x[0] > 0.0251) & (x[0] < 0.2067)  # noqa: E731
    del fe
    return Model(mesh, mat, efg=efg, cracks=cracks, **kw)


def growing_path(x0, a0, d, n):
    """Crack polylines of a tip advancing n times by d/2 from (x0, a0), as
    the growth driver does: a new 10°-kinked segment every third advance,
    the last segment extended in between."""
    pts = [np.array([x0, 0.0]), np.array([x0, a0])]
    angle = np.pi / 2
    out = [np.array(pts)]
    for k in range(n):
        if k % 3 == 0:
            angle += np.radians(10.0) * (-1) ** (k // 3)
            pts.append(pts[-1].copy())
        pts[-1] = pts[-1] + 0.5 * d * np.array([np.cos(angle), np.sin(angle)])
        out.append(np.array(pts))
    return out


def driver_update(model, solver, cracks):
    """One update as the growth driver does it: the model patches the
    solver's K and m in place, the solver takes them back. Returns K, m,
    the affected cells, the total time and the update_matrices time."""
    t0 = time.perf_counter()
    K, m, cells = model.update_cracks(cracks, solver.K, solver.m, inplace=True)
    t1 = time.perf_counter()
    solver.update_matrices(K, m)
    t2 = time.perf_counter()
    return solver.K, solver.m, cells, t2 - t0, t2 - t1


def new_solver(model):
    """An integrator on the model, as a run starts it (fingerprint taken)."""
    from skfem_efg import Explicit

    solver = Explicit.from_model(model)
    solver.fingerprint()
    return solver


def measure(repeat: int = 3, advances: int = 10) -> dict:
    """The benchmark's measurements: ``threads`` (numba's) and ``rows``,
    one tuple per case: (case, cells affected, EFG cells, best full build
    [s], best update [s], paired median ratio, max |ΔK|/|K|, max |Δm|/|m|
    against the fresh build, median share of update_matrices)."""
    from skfem_efg.geometry import Crack

    dx = 0.2286 / 73
    d = 1.5 * dx
    x0, a0 = 0.1143, 0.0762 * 0.25
    states = [np.array([[x0, 0.0], [x0, a0]]),
              np.array([[x0, 0.0], [x0, a0 + d / 2]]),                       # straight
              np.array([[x0, 0.0], [x0, a0 + d / 2], [x0 + 0.3 * d, a0 + d]])]  # kinked
    crack = lambda p: [Crack(p, tips="end", name="notch")]  # noqa: E731
    model = beam_model(crack(states[0]))
    driver_update(model, new_solver(model), crack(states[1]))  # warm-up (compilation)
    import numba

    rows = []
    threads = numba.get_num_threads()

    def full_build(pts):
        t0 = time.perf_counter()
        ref = beam_model(crack(pts))
        Kf, mf = ref.stiffness(), ref.mass()
        return ref, Kf, mf, time.perf_counter() - t0

    # full builds and updates alternate, so that both see the same machine
    for k in (1, 2):  # the first update after a build
        full, upd, ratios, shares = [], [], [], []
        for _ in range(repeat):
            ref, Kf, mf, t_full = full_build(states[k])
            trial = beam_model(crack(states[k - 1]))
            if k == 2:
                trial.update_cracks(crack(states[1]))
            solver = new_solver(trial)
            K1, m1, cells, t_upd, t_um = driver_update(trial, solver, crack(states[k]))
            upd.append(t_upd)
            shares.append(t_um / t_upd)
            full.append(t_full)
            ratios.append(upd[-1] / t_full)
        err = abs(K1 - Kf).max() / abs(Kf).max()
        n_cells = int((ref.partition.kind != 0).sum())
        rows.append((("first, straight", "first, kinked")[k - 1], cells.size, n_cells, min(full),
                     min(upd), float(np.median(ratios)), err, np.abs(m1 - mf).max() / mf.max(),
                     float(np.median(shares))))
    # a growing crack: the median update after the first
    path = growing_path(x0, a0, d, advances)
    full, times, ratios, shares = [], [], [], []
    for _ in range(repeat):
        ref, Kf, mf, t_full = full_build(path[-1])
        trial = beam_model(crack(path[0]))
        solver = new_solver(trial)
        run, sizes = [], []
        for pts in path[1:]:
            K1, m1, cells, t_upd, t_um = driver_update(trial, solver, crack(pts))
            run.append(t_upd)
            shares.append(t_um / t_upd)
            sizes.append(cells.size)
        times.append(run[1:])
        full.append(t_full)
        ratios.append(float(np.median(run[1:])) / t_full)
    upd = float(np.median(np.min(times, axis=0)))
    err = abs(K1 - Kf).max() / abs(Kf).max()
    rows.append((f"growing ×{advances}", int(np.median(sizes[1:])), n_cells, min(full), upd,
                 float(np.median(ratios)), err, np.abs(m1 - mf).max() / mf.max(),
                 float(np.median(shares))))
    return {"threads": threads, "rows": rows}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--advances", type=int, default=10)
    args = ap.parse_args(argv)
    got = measure(args.repeat, args.advances)
    rows, threads = got["rows"], got["threads"]
    print(f"{'advance d/2':16s} {'cells':>6s} {'of':>6s} {'full s':>8s} {'update s':>9s} "
          f"{'ratio':>6s} {'paired':>7s} {'upd_mat':>7s} {'|ΔK|/|K|':>9s} {'|Δm|/|m|':>9s}")
    for r in rows:
        print(f"{r[0]:16s} {r[1]:6d} {r[2]:6d} {r[3]:8.3f} {r[4]:9.4f} {r[4] / r[3]:6.3f} "
              f"{r[5]:7.3f} {r[8]:7.1%} {r[6]:9.1e} {r[7]:9.1e}")
    print(f"numba threads {threads} (below 2000 cells the build and the update run on one); "
          "full builds and updates alternate; ratio: best update / best full build of "
          "--repeat; paired: the median ratio of an update to the build timed next to it. "
          "update: update_cracks + solver.update_matrices, as the driver pays it; upd_mat: "
          "the median share of update_matrices in it. first: the first update after a "
          "build; growing: the median of updates 2… of a crack advancing as in the growth "
          "driver. Target ratio <= 0.10")


if __name__ == "__main__":
    main()
