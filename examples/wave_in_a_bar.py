"""Impact on a steel bar: a P-wave through FE, FE|EFG|FE and EFG models.

A strip with rollers on its long sides is hit at x = 0 by a piston moving
at v₀ = 1 m/s (REFERENCES §7): a compressive front σ_xx = −ρ c_d v₀ runs at
c_d. The same nodes are modelled in pure FE, with EFG in the middle
(interface cells between) and in pure EFG, all integrated with the
seed's explicit Newmark scheme (β₁ = 0.99). Prints front position,
plateau and piston reaction against the exact values, and writes to --out:

- ``wave_profiles.png``: σ_xx along the bar at the end, all three models;
- ``wave_energy.png``: kinetic, strain energy and external work (hybrid);
- ``hybrid/wave.pvd`` + ``hybrid/wave_NNNN.vtu``: the hybrid run for
  ParaView (:class:`skfem_efg.output.vtk.VTKSeries`: u^h, v, a, σ at the
  nodes; cell data region 0 FE, 1 EFG, 2 interface, and material);
- ``wave_hybrid.png``: an off-screen pyvista render of the hybrid bar's
  last state (if pyvista is installed).

    python examples/wave_in_a_bar.py [--quick] [--out DIR]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import skfem

from skfem_efg import (
    Elastic,
    EnergyHistory,
    Explicit,
    Model,
    Motion,
    PointHistory,
    ReactionHistory,
    Step,
    Support,
)
from skfem_efg.files import script_folder, write_atomically
from skfem_efg.output import plots
from skfem_efg.output.render import render
from skfem_efg.output.vtk import VTKSeries

STEEL = Elastic(200e9, 0.3, 8000.0, plane="strain")


def run(efg, nx, ny, L=0.2, H=0.008, beta1=0.99, vtu: Path | None = None):
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, L, nx + 1), np.linspace(0, H, ny + 1))
    model = Model(mesh, STEEL, efg=efg, fe_edges="boundary" if efg is not None else None)
    rollers = model.dofs(facets=lambda x: np.isclose(x[1], 0) | np.isclose(x[1], H),
                         components="y")
    piston = model.dofs(facets=lambda x: np.isclose(x[0], 0), components="x")
    solver = Explicit.from_model(model, beta1=beta1, motions=[
        Motion(piston, "velocity", 1.0, Step(0.0), "piston"), Support(rollers, "rollers")])
    t_end = 0.6 * L / STEEL.c_d
    steps = int(np.ceil(t_end / solver.dt))
    xs = np.linspace(0.5 * L / nx, L - 0.5 * L / nx, 4 * nx)
    recs = [PointHistory(model, np.array([xs, np.full_like(xs, H / 2)]), ("sigma",),
                         every=steps, name="line"),
            ReactionHistory("piston", every=5), EnergyHistory(every=5)]
    if vtu is not None:
        recs.append(VTKSeries(model, vtu, every=max(1, steps // 20), name="wave"))
    t0 = time.perf_counter()
    res = solver.run(steps=steps, recorders=recs)
    return model, xs, res, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a coarser bar (a few seconds)")
    ap.add_argument("--out", default="out/wave", help="output folder")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    nx, ny = (100, 4) if args.quick else (200, 8)
    L = 0.2
    layouts = {"FE": None, "FE|EFG|FE": (0.25 * L, 0.75 * L, None, None),
               "EFG": (None, None, None, None)}
    plateau = -STEEL.rho * STEEL.c_d * 1.0
    results, models = {}, {}
    print(f"{'model':10} {'cells':>34} {'steps':>5} {'front lag [h]':>13} {'plateau err':>11} "
          f"{'reaction/ρc_dv₀A':>16} {'time [s]':>8}")
    for name, efg in layouts.items():
        vtu = out / "hybrid" if name == "FE|EFG|FE" else None
        model, xs, res, secs = run(efg, nx, ny, L=L, vtu=vtu)
        s = res.histories["line"]["sigma"][-1][0] / plateau
        front = STEEL.c_d * res.state.t
        lag = (front - xs[np.argmax(s < 0.5)]) / (L / nx)
        behind = (xs > 0.05 * L) & (xs < front - 0.05 * L)
        h = res.histories["reaction piston"]
        late = h["t"] > 0.3 * res.state.t
        react = h["force"][late, 0].mean() / (-plateau * 0.008)
        results[name] = (xs, s, res)
        models[name] = model
        print(f"{name:10} {model.partition.summary():>34} {res.state.step:>5} {lag:13.2f} "
              f"{s[behind].mean() - 1:+11.4f} {react:16.4f} {secs:8.2f}")
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    for name, (xs, s, _) in results.items():
        ax.plot(1e3 * xs, s, label=name, lw=1.2)
    front = STEEL.c_d * results["FE"][2].state.t
    ax.plot(1e3 * np.array([0, front, front, L]), [1, 1, 0, 0], "k--", lw=0.8, label="exact")
    ax.axvspan(1e3 * 0.25 * L, 1e3 * 0.75 * L, color="0.9", zorder=0)
    ax.set_xlabel("x [mm] (shaded: EFG part of the hybrid)")
    ax.set_ylabel("σ_xx / (−ρ c_d v₀)")
    ax.set_title(f"P-wave after {1e6 * results['FE'][2].state.t:.1f} µs, β₁ = 0.99")
    ax.legend(fontsize=8)
    fig.tight_layout()
    write_atomically(out / "wave_profiles.png",
                     lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    hybrid = results["FE|EFG|FE"][2]
    plots.energy_balance(hybrid.histories["energy"], path=out / "wave_energy.png",
                         title="hybrid bar: energy balance (β₁ = 0.99 damps)",
                         ylabel="energy per unit thickness [J/m]")
    try:
        render(out / "wave_hybrid.png", models["FE|EFG|FE"], hybrid.state.u, "sigma_xx",
               scale=0.0, window_size=(1600, 260),
               title="FE / EFG / FE bar: sigma_xx [Pa] at the end; lines: region borders")
        print(f"wrote {out / 'wave_hybrid.png'}")
    except ImportError as err:
        print(f"no render: {err}")
    print(f"wrote {out / 'wave_profiles.png'}, {out / 'wave_energy.png'}, "
          f"{out / 'hybrid' / 'wave.pvd'}")
    return results


if __name__ == "__main__":
    main()
