"""The seed's concrete shear wall under projectile impact (S6–S7).

First the pre-crack scan of S6.4 (K_I/K_Ic of 10 mm pre-cracks at the
mid-plane: which reaches K_Ic first), then Experiment I's growth: a
vertical crack from the bottom centre and a horizontal crack at 205 mm.
Writes two PNG charts and a JSON summary.

    python examples/shear_wall.py [--quick] [--out out/shear_wall]
"""

from __future__ import annotations

import argparse
import json

from skfem_efg.files import script_folder
from skfem_efg.problems import shear_wall as sw


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="three pre-cracks, growth to 0.2 ms")
    ap.add_argument("--out", default="out/shear_wall")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    heights = (0.0, 0.055, 0.205) if args.quick else (0.0, 0.055, 0.105, 0.155, 0.205, 0.255,
                                                      0.305)
    scan = sw.precrack_scan(heights=heights, t_end=0.2e-3 if args.quick else 0.3e-3)
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, name in enumerate(scan["names"]):
        ax.plot(scan["t"] * 1e3, scan["KI_over_KIc"][:, k], label=f"SIF I-{name}",
                lw=2 if k == 0 else 1)
    ax.axhline(1.0, color="r", ls=":")
    first = scan["order"][0]
    ax.set(xlabel="t (ms)", ylabel="K_I / K_Ic", ylim=(-3, 8),
           title=f"pre-cracks: {first} first, at {scan['first'][first] * 1e3:.3f} ms")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "precrack_scan.png", dpi=110)
    plt.close(fig)

    grow = sw.run(t_end=0.2e-3 if args.quick else 0.4e-3)
    fig, ax = plt.subplots(figsize=(7, 5))
    W, H = sw.WIDTH * 1e3, sw.HEIGHT * 1e3
    ax.plot([0, W, W, 0, 0], [0, 0, H, H, 0], "k-", lw=1)
    ax.plot([150, 450], [H - 5, H - 5], color="0.5", lw=4, label="steel bar")
    x0, x1, y1 = (v * 1e3 for v in sw.EFG_BOX)
    ax.plot([x0, x1, x1, x0, x0], [0, 0, y1, y1, 0], color="0.7", lw=0.8, label="EFG part")
    for p in grow["paths"].values():
        ax.plot(p[:, 0] * 1e3, p[:, 1] * 1e3, "r.-", ms=3, lw=1.5)
    ax.set(aspect="equal", xlabel="x (mm)", ylabel="y (mm)", title="Experiment I: crack paths")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "experiment1.png", dpi=110)
    plt.close(fig)
    summary = {"first": scan["order"][0], "first_time_ms": scan["first"][scan["order"][0]] * 1e3,
               "reach_K_Ic_ms": {k: v * 1e3 for k, v in scan["first"].items()},
               "grown_mm": {k: v * 1e3 for k, v in grow["grown"].items()},
               "stops": grow["stops"], "paths_mm": {k: (v * 1e3).round(2).tolist()
                                                    for k, v in grow["paths"].items()}}
    (out / "shear_wall.json").write_text(json.dumps(summary, indent=1))
    print(f"pre-crack scan: {scan['order'][0]} reaches K_Ic first, at "
          f"{summary['first_time_ms']:.3f} ms (seed: bottom surface, 0.125 ms)")
    v = grow["paths"]["vertical"]
    print(f"growth: the vertical crack reaches y = {v[-1, 1] * 1e3:.0f} mm; the horizontal "
          f"crack spans x = {grow['paths']['horizontal'][:, 0].min() * 1e3:.0f} … "
          f"{grow['paths']['horizontal'][:, 0].max() * 1e3:.0f} mm")
    return summary


if __name__ == "__main__":
    main()
