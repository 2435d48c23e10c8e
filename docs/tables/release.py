"""docs/fracture.md: a running tip's K with the advance released at once or
gradually (Freund's running crack, problems.freund.running_crack)."""

from __future__ import annotations

import numpy as np

from skfem_efg.problems.freund import running_crack

from . import Block, Table

PAGE = "docs/fracture.md"

#: (case, n_c, release, stages, keyword arguments of running_crack)
CASES = (
    ("1.15h per update, the stable step", 10, "sudden", None, {}),
    ("", 10, "gradual", 2, {}),
    ("", 10, "gradual", 5, {}),
    ("", 10, "gradual", None, {}),
    ("1.15h per update, step ÷ 30 (the seed's 300-step updates)", 300, "sudden", None,
     {"dt_divisor": 30}),
    ("", 300, "gradual", None, {"dt_divisor": 30}),
    ("", 300, "gradual", 30, {"dt_divisor": 30}),
    ("", 300, "gradual", 100, {"dt_divisor": 30}),
    ("1.15h per update, d = 3h", 10, "sudden", None, {"d": 0.3}),
    ("", 10, "gradual", None, {"d": 0.3}),
    ("0.4 c_R, 1.15h per update", 5, "sudden", None, {"speed": 0.4}),
    ("", 5, "gradual", None, {"speed": 0.4}),
    ("small advances: 0.23h per update", 2, "sudden", None, {}),
)


def release_table() -> Block:
    rows = []
    for case, n_c, release, stages, kw in CASES:
        r = running_crack(n_c, release, stages, **kw)
        ratio = r["ratio"]
        S = "" if release == "sudden" else f", S = {r['stages']}"
        rows.append([case, f"{release}{S}", f"{r['advance_h']:.2f}", str(ratio.size),
                     f"{ratio.min():.3f} … {ratio.max():.3f}",
                     f"{100 * np.abs(ratio - 1).max():.1f}", f"{r['run_s']:.1f}"])
    return Block(rows, notes=[
        "Freund's plate W × H = 24 × 8.1, a = 12, h = 0.1, plane strain, ν = 0.3; "
        "K_Ic = Freund's K at c_d t' = 1.5, then a straight run at 0.2 c_R (unless "
        "stated), J-domain d = 2h (unless stated), a check at every update; the ratio "
        "is K_I / (k(v)·K_I(t, 0)) at every check from c_d t' = 3 to H − h."])


TABLES = [
    Table("fracture-release", PAGE,
          ("case", "release", "advance per update (h)", "checks", "K_I / k(v)K_I(t, 0)",
           "worst |error| %", "run time (s)"),
          release_table, fast=False, timing_columns=(6,),
          what="Freund's running crack: K_I after sudden and gradual release of each advance"),
]
