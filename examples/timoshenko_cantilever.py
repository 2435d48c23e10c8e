"""Timoshenko cantilever: FE (scikit-fem Q4), hybrid FE|EFG|FE and pure EFG on the same nodes.

Prints the error-against-run-time table, and writes to --out:

- ``errors.csv``: method, grid, DOFs, energy and tip errors, run times;
- ``error_vs_time.png``: relative energy error against run time;
- ``cantilever_hybrid.vtu``: the finest hybrid solution for ParaView (u^h
  and σ evaluated at the nodes, the exact u beside it, cell data "region"
  0 = FE, 1 = EFG, 2 = interface).

    python examples/timoshenko_cantilever.py [--quick] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from skfem_efg.files import script_folder, write_atomically
from skfem_efg.output.plots import error_vs_time
from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_fe, solve_model

HYBRID = (16.0, 32.0, None, None)  # EFG in the middle third, FE at both ends


def run(grids, bc="lagrange"):
    rows = []
    for nx, ny in grids:
        rows += [solve_fe(nx, ny), solve_model(nx, ny, HYBRID), solve_efg(nx, ny, bc=bc)]
    return rows



def save_table(rows, path: Path) -> None:
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["method", "nx", "ny", "dofs", "energy_error", "tip_error", "time_s"])
            for r in rows:
                w.writerow([r.kind, r.nx, r.ny, r.ndofs, f"{r.energy_error:.6e}",
                            f"{r.tip_error:.6e}", f"{r.time:.6f}"])

    write_atomically(path, write)


def save_plot(rows, path: Path) -> None:
    names = {"FE": "FE (scikit-fem Q4)", "hybrid": "FE|EFG|FE (interface cells)",
             "EFG": "EFG (linear MLS, dmax 3.5)"}
    results, labels = {}, {}
    for kind, name in names.items():
        rs = [r for r in rows if r.kind == kind]
        results[name] = ([r.time for r in rs], [r.energy_error for r in rs])
        labels[name] = [f"{r.nx}×{r.ny}" for r in rs]
    error_vs_time(results, path=path, labels=labels, xlabel="run time [s] (assembly + solve)",
                  ylabel="relative energy-norm error",
                  title="Timoshenko cantilever: error against run time")


def save_vtu(result, problem: Cantilever, path: Path) -> None:
    import meshio  # heavy (0.3 s to import): only the VTU file needs it

    model = result.basis
    mesh = model.mesh
    x = mesh.p
    u = model.nodal_values(result.u)
    sigma = model.stress(result.u, x, cells=model.vertex_cells())
    points = np.c_[x.T, np.zeros(mesh.nvertices)]
    out = meshio.Mesh(
        points, [("quad", mesh.t.T)],
        point_data={"u": np.c_[u.T, np.zeros(mesh.nvertices)],
                    "u_exact": np.c_[problem.displacement(x).T, np.zeros(mesh.nvertices)],
                    "sigma_xx": sigma[0], "sigma_yy": sigma[1], "sigma_xy": sigma[2]},
        cell_data={"region": [model.partition.kind.astype(np.int32)]},
    )
    write_atomically(path, lambda tmp: meshio.write(tmp, out, file_format="vtu"))


def main(argv=None) -> list:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse grids only (a few seconds)")
    ap.add_argument("--out", default="out/timoshenko", help="output folder")
    ap.add_argument("--bc", default="lagrange", choices=["lagrange", "nitsche", "penalty"])
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    grids = [(12, 3), (24, 6)] if args.quick else [(12, 3), (24, 6), (48, 12), (96, 24)]
    solve_model(*grids[0], HYBRID)  # compile the numba kernels before timing
    solve_efg(*grids[0])
    rows = run(grids, bc=args.bc)
    print(f"{'method':7} {'grid':>7} {'DOFs':>6} {'energy err':>11} {'tip err':>10} "
          f"{'time [s]':>9}")
    for r in rows:
        print(f"{r.kind:7} {r.nx:>3}×{r.ny:<3} {r.ndofs:>6} {r.energy_error:>11.3e} "
              f"{r.tip_error:>10.2e} {r.time:>9.3f}")
    save_table(rows, out / "errors.csv")
    save_plot(rows, out / "error_vs_time.png")
    finest = [r for r in rows if r.kind == "hybrid"][-1]
    save_vtu(finest, Cantilever(), out / "cantilever_hybrid.vtu")
    print(f"wrote {out / 'errors.csv'}, {out / 'error_vs_time.png'}, "
          f"{out / 'cantilever_hybrid.vtu'}")
    return rows


if __name__ == "__main__":
    main()
