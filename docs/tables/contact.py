"""docs/fracture.md: the seed's scenes with and without crack-face contact
(Kalthoff–Winkler, the shear wall's pre-crack scan, the beam)."""

from __future__ import annotations

import time
import warnings

import numpy as np

from . import Block, Table

PAGE = "docs/fracture.md"


def _touching(solver) -> str:
    """Steps with a closed contact point, of all steps run."""
    out = solver.stepper.out
    return f"{out[2]:.0f} steps touch, {out[1] / max(out[2], 1):.0f} sweeps a step"


def contact_scenes() -> Block:
    from skfem_efg.problems import beam, kalthoff
    from skfem_efg.problems import shear_wall as sw

    rows = []
    for n in (31, 76):
        cells = []
        for contact in (False, True):
            t0 = time.perf_counter()
            r = kalthoff.run(n=n, contact=contact)
            wall = time.perf_counter() - t0
            KI = np.nanmin(r["sif"]["KI"][:, 0]) / kalthoff.K_IC
            cells.append(f"{r['angle']:.1f}°, lowest K_I {KI:.2f} K_Ic; {wall:.0f} s"
                         + (f"; {_touching(r['result'].solver)}" if contact else ""))
        rows.append([f"Kalthoff–Winkler {n}², average angle (experiment 70°)", *cells])
    cells = []
    for contact in (False, True):
        t0 = time.perf_counter()
        r = sw.precrack_scan(contact=contact)
        wall = time.perf_counter() - t0
        low = r["KI_over_KIc"].min(axis=0)
        first = r["order"][0]
        cells.append(f"first {first} at {r['first'][first] * 1e3:.3f} ms; lowest K_I "
                     f"{low.max():.1f} … {low.min():.1f} K_Ic; {wall:.0f} s")
    rows.append(["shear wall I, pre-crack scan (0 … 30.5 cm)", *cells])
    cells = []
    for contact in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tips stop at the body's edge
            t0 = time.perf_counter()
            r = beam.run(nx=38, ny=13, dt_factor=0.1, n_c=100, L_n=500, contact=contact)
            wall = time.perf_counter() - t0
        cells.append(f"{r['grew']}, peak {r['peak_load'] / 1e3:.2f} kN; {wall:.0f} s"
                     + (f"; {_touching(r['setup'].solver)}" if contact else ""))
    rows.append(["beam, γ = 0.672, 38 × 13 (the quick one)", *cells])
    return Block(rows)


TABLES = [
    Table("fracture-contact", PAGE, ("scene", "without contact", "with contact"),
          contact_scenes, fast=False,
          what="the seed's scenes with and without crack-face contact"),
]
