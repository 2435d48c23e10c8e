"""The Kalthoff–Winkler impact plate: the crack path and its SIF history.

Half model (symmetry line at the bottom), plane strain maraging steel,
impact at 16.5 m/s below the notch (seed S5.4, REFERENCES §9). Writes the
crack path over the plate outline and the SIF history (÷ K_Ic) as PNG, and
prints the average crack angle (experiment 70°, seed's EFG 72–77°).

    python examples/kalthoff_plate.py [--nodes 31] [--no-prekink] [--quick] [--out out/kalthoff]

The crack starts, as in the seed, with a segment one nodal spacing long at
79° to the notch (``--prekink DEG`` for another angle, ``--no-prekink``
for none: the criterion then finds the kink).
"""

from __future__ import annotations

import argparse
import json

from skfem_efg.files import script_folder
from skfem_efg.problems import kalthoff


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nodes", type=int, default=31, help="nodes per side (31, 76, ...)")
    ap.add_argument("--t-end", type=float, default=90e-6, help="simulated time (s)")
    ap.add_argument("--prekink", type=float, default=79.0,
                    help="angle (degrees) of the first segment, one spacing long (seed: 79)")
    ap.add_argument("--no-prekink", action="store_true", help="start from the bare notch")
    ap.add_argument("--quick", action="store_true", help="31² nodes to 60 µs")
    ap.add_argument("--out", default="out/kalthoff")
    args = ap.parse_args(argv)
    out = script_folder(args.out)
    import matplotlib  # heavy: only the charts need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n, t_end = (31, 60e-6) if args.quick else (args.nodes, args.t_end)
    prekink = None if args.no_prekink else args.prekink
    r = kalthoff.run(n=n, t_end=t_end, prekink=prekink)
    s = r["sif"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    p = r["path"] * 1e3
    ax[0].plot([0, 100, 100, 0, 0], [0, 0, 100, 100, 0], "k-", lw=1)
    ax[0].plot([0, 0], [0, kalthoff.NOTCH_Y * 1e3], "b-", lw=4, label="impact")
    ax[0].plot(p[:, 0], p[:, 1], "r-", lw=1.5, label=f"crack ({r['angle']:.1f}° average)")
    ax[0].set(aspect="equal", xlabel="x (mm)", ylabel="y (mm)", title=f"{n}² nodes")
    ax[0].legend(fontsize=8, loc="upper left")
    t = s["t"] * 1e6
    ax[1].plot(t, s["KI"][:, 0] / kalthoff.K_IC, label="K_I")
    ax[1].plot(t, s["KII"][:, 0] / kalthoff.K_IC, label="K_II")
    ax[1].axhline(1.0, color="k", lw=0.8)
    ax[1].set(xlabel="t (µs)", ylabel="K / K_Ic", title="stress intensity at the running tip")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"kalthoff_{n}.png", dpi=110)
    plt.close(fig)
    summary = {"nodes": n, "prekink_deg": prekink, "angle_deg": r["angle"],
               "length_mm": r["length"] * 1e3, "steps": r["steps"], "time_s": r["time"],
               "stops": r["stops"]}
    (out / f"kalthoff_{n}.json").write_text(json.dumps(summary, indent=1))
    print(f"{n}² nodes: average crack angle {r['angle']:.1f}° (experiment 70°, seed 72–77°), "
          f"crack {r['length'] * 1e3:.1f} mm; {r['steps']} steps in {r['time']['run']:.1f} s "
          f"(updates {r['time']['updates']:.1f} s)")
    return summary


if __name__ == "__main__":
    main()
