"""docs/index.md: the 1D P-wave of examples/wave_in_a_bar.py, front, plateau,
reaction and interface reflection for FE, FE|EFG|FE and EFG."""

from __future__ import annotations

import numpy as np

from tables import Block, Table, example

NX, NY, L = 200, 8, 0.2
LAYOUTS = {"FE": None, "FE\\|EFG\\|FE": (0.25 * L, 0.75 * L, None, None),
           "EFG": (None, None, None, None)}


def wave_runs(beta1: float) -> dict:
    """{layout: measures} of the example's bar (200 × 8 cells, v₀ = 1 m/s,
    ended after 120 cells of travel) at this β₁."""
    ex = example("wave_in_a_bar")
    steel = ex.STEEL
    plateau = -steel.rho * steel.c_d * 1.0
    out = {}
    for name, efg in LAYOUTS.items():
        _, xs, res, _ = ex.run(efg, NX, NY, L=L, beta1=beta1)
        s = res.histories["line"]["sigma"][-1][0] / plateau
        front = steel.c_d * res.state.t
        behind = (xs > 0.05 * L) & (xs < front - 0.05 * L)
        h = res.histories["reaction piston"]
        late = h["t"] > 0.3 * res.state.t
        e = res.histories["energy"]
        out[name] = {
            "xs": xs, "s": s,
            "lag": (front - xs[np.argmax(s < 0.5)]) / (L / NX),
            "plateau": s[behind].mean() - 1,
            "noise": abs(s[behind] - 1).max(),
            "reaction": h["force"][late, 0].mean() / (-plateau * 0.008) - 1,
            "lost": -e["balance"][-1] / e["work"][-1],  # (work − T − W) / work
        }
    fe, hy = out["FE"], out["FE\\|EFG\\|FE"]
    first_fe = (fe["xs"] > 0.002) & (fe["xs"] < 0.045)  # only a reflected wave differs here
    hy["reflection"] = abs(hy["s"] - fe["s"])[first_fe].max()
    return out


def _pct(v: float, digits: int, sign: str = "+") -> str:
    return f"{100 * v:{sign}.{digits}f} %".replace("-", "−")


def _sci(v: float) -> str:
    return f"{v:.0e}".replace("e-0", "e-")


def wave() -> Block:
    rows, runs = [], {}
    for beta1 in (0.99, 0.5):
        runs[beta1] = wave_runs(beta1)
        for name, m in runs[beta1].items():
            rows.append((name, f"{beta1:g}", f"{m['lag']:.2f} h", _pct(m["plateau"], 2),
                         _pct(m["noise"], 1, ""), _pct(m["reaction"], 3),
                         _pct(m["lost"], 1, ""),
                         _pct(m["reflection"], 2, "") if "reflection" in m else "—"))
    d, u = runs[0.99], runs[0.5]
    hy = "FE\\|EFG\\|FE"
    lags = ", ".join(f"{m['lag']:.2f} h ({n})" for n, m in d.items())
    return Block(rows, notes=[
        f"With β₁ = 0.99 the front lags c_d·t by {lags}; the plateaus are within "
        f"{100 * max(abs(m['plateau']) for m in d.values()):.2f} % of −ρ c_d v₀, the "
        f"piston reaction within {_sci(max(abs(m['reaction']) for m in d.values()))} of "
        f"ρ c_d v₀ A, and the wave reflected at the FE/EFG interface is "
        f"{100 * d[hy]['reflection']:.2f} % of the front. With β₁ = 0.5 the EFG part "
        f"keeps undamped high-frequency noise (±{100 * u['EFG']['noise']:.0f} % pointwise, "
        f"front {u['EFG']['lag']:.1f} h behind, {100 * u[hy]['reflection']:.0f} % "
        "pointwise reflected), which is why the seed damps with β₁ = 0.99."])


TABLES = [
    Table("wave-front", "docs/index.md",
          ("model", "β₁", "front lag behind c_d·t", "plateau error",
           "largest deviation behind the front", "piston reaction error",
           "energy lost", "reflection at the interface"),
          wave, fast=True,
          what="1D P-wave, 200 × 8 cells: front lag, plateau, reaction, reflection"),
]
