"""An inclined centre crack in a plate under tension, with every output.

A crack of length 2a at β = 30° in a 20a × 20a plate (plane strain,
σ_yy = 1 on the top and bottom): FE far away on a graded grid, EFG with
the Fleming basis around the crack. Prints K_I, K_II at both tips against
the infinite-plate values K_I = σ√(πa) cos²β, K_II = σ√(πa) sin β cos β
(the finite plate adds ≈ +0.6 %) and writes to --out:

- ``plate.pvd`` with ``plate.vtu`` (u, σ, von Mises at the nodes; region
  and material per cell) and ``plate_cracks.vtu`` (the crack polyline),
  for ParaView (:func:`skfem_efg.output.vtk.write_state`);
- ``plate_von_mises.png``: the deformed plate near the crack (a view of
  the EFG region), an off-screen pyvista render (if pyvista is installed);
- ``plate_crack.png``: the crack on the model outline and the FE / EFG /
  interface borders (matplotlib).

    python examples/inclined_crack_output.py [--quick] [--out DIR]
"""

from __future__ import annotations

import argparse

import numpy as np
import skfem

from skfem_efg import Elastic, Model
from skfem_efg.files import script_folder
from skfem_efg.fracture import stress_intensity
from skfem_efg.geometry import Crack
from skfem_efg.output import plots
from skfem_efg.output.render import render
from skfem_efg.output.vtk import write_state
from skfem_efg.problems.grids import graded_axis

MAT = Elastic(1.0, 0.3, plane="strain")


def solve(h: float, beta_deg: float = 30.0, a: float = 1.0, W: float = 10.0):
    c = graded_axis(h, 1.5 * a, W)
    mesh = skfem.MeshQuad.init_tensor(c, c)
    b = np.radians(beta_deg)
    d = a * np.array([np.cos(b), np.sin(b)])
    crack = Crack(np.array([-d, d]) + np.array([1e-3, 1.3e-3]), tips="both", name="inclined")
    model = Model(mesh, MAT, efg=(-1.4 * a, 1.4 * a, -1.4 * a, 1.4 * a), cracks=[crack],
                  enrich="fleming", dmax=3.0)
    f = (model.traction(lambda x: np.isclose(x[1], W), (0.0, 1.0))
         + model.traction(lambda x: np.isclose(x[1], -W), (0.0, -1.0)))
    bl = int(np.argmin(np.hypot(mesh.p[0] + W, mesh.p[1] + W)))
    br = int(np.argmin(np.hypot(mesh.p[0] - W, mesh.p[1] + W)))
    D = np.concatenate([model.dofs(nodes=[bl]), model.dofs(nodes=[br], components="y")])
    u = model.solve(model.stiffness(), f, D=D)
    k0 = np.sqrt(np.pi * a)
    exact = (k0 * np.cos(b) ** 2, k0 * np.sin(b) * np.cos(b))
    ks = {tip: stress_intensity(model, u, crack, tip, d=6 * h) for tip in ("start", "end")}
    return model, u, crack, ks, exact


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a coarser grid (seconds)")
    ap.add_argument("--out", default="out/inclined_crack", help="output folder")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    h = 0.1 if args.quick else 0.05
    model, u, crack, ks, exact = solve(h)
    print(f"{model}\n{'tip':6} {'K_I':>8} {'err':>8} {'K_II':>8} {'err':>8}")
    for tip, (KI, KII) in ks.items():
        print(f"{tip:6} {KI:8.4f} {KI / exact[0] - 1:+8.2%} {KII:8.4f} {KII / exact[1] - 1:+8.2%}")
    write_state(out / "plate.pvd", model, u)
    plots.crack_paths(model, path=out / "plate_crack.png", view=(-2, 2, -2, 2),
                      title="inclined crack, FE / EFG / interface borders")
    files = ["plate.pvd", "plate_crack.png"]
    try:
        render(out / "plate_von_mises.png", model, u, "von_mises", window_size=(900, 800),
               view=(-1.6, 1.6, -1.6, 1.6),
               title="von Mises stress near the crack, deformed, crack faces in red")
        files.append("plate_von_mises.png")
    except ImportError as err:
        print(f"no render: {err}")
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return model, ks, exact


if __name__ == "__main__":
    main()
