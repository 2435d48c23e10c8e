"""docs/studies.md: the one-factor-at-a-time SENT series of
examples/parameter_study.py around Sim-03 (F, errors, run time)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from tables import Block, Table, example

SERIES = {"d": "d / Δx", "dmax": "d_max / Δx", "basis": "basis", "nx": "cells across W"}


def sent_series() -> list[tuple[str, str, dict, dict]]:
    """(series, value, params, metrics + "time") of every distinct run of the
    example's full study (Sim-03 once, in the d series), one after the other
    in this process (numba warmed up first)."""
    from skfem_efg.problems.edge_crack import sent_scene, warm_up

    ex = example("parameter_study")
    ref, groups = ex.series(quick=False)
    warm_up()
    out, seen = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name, sets in groups.items():
            for p in sets:
                if p in seen:
                    continue
                seen.append(p)
                folder = Path(tmp) / str(len(seen))
                folder.mkdir()
                t0 = time.perf_counter()
                m = sent_scene(p, folder)
                m["time"] = time.perf_counter() - t0
                value = f"{p[name]:.1f}" if name in ("d", "dmax") else ex.label(p, name)
                out.append((name, value, p, m))
    return out


def _pct(v: float) -> str:
    return f"{100 * v:+.2f} %".replace("-", "−")


def studies() -> Block:
    runs = sent_series()
    t_ref = next(m["time"] for name, v, p, m in runs if name == "d" and v == "1.5")
    rows, last = [], None
    for name, value, _p, m in runs:
        is_ref = name == "d" and value == "1.5"
        shown = "**1.5 (Sim-03)**" if is_ref else value
        time_cell = f"1 ({t_ref:.2f} s)" if is_ref else f"{m['time'] / t_ref:.2f}"
        rows.append((SERIES[name] if name != last else "", shown, f"{m['nodes']}",
                     f"{m['F']:.4f}", _pct(m["error_ref"]), _pct(m["error_tada"]), time_cell))
        last = name
    by = {(name, v): m for name, v, _, m in runs}
    lin = [by[("nx", "10")], by[("d", "1.5")], by[("nx", "40")], by[("nx", "60")]]
    fl = by[("basis", "Fleming")]
    return Block(rows, notes=[
        "As in the seed's Sim-01, the smallest J domain (d = 0.5Δx) is off; with the "
        "linear basis the error falls with the node density "
        f"({_pct(lin[0]['error_ref'])} → {_pct(lin[-1]['error_ref'])} against F* from 10 to "
        f"60 cells) and the Fleming basis is within "
        f"{100 * max(abs(fl['error_ref']), abs(fl['error_tada'])):.2f} % of both references "
        "on the reference grid; a larger d_max costs time without gaining accuracy "
        "(seed §5.2.7)."])


TABLES = [
    Table("studies-sent-series", "docs/studies.md",
          ("series", "value", "nodes", "F", "vs F*", "vs Tada", "time / Sim-03"),
          studies, fast=False, timing_columns=(6,),
          what="SENT one-factor-at-a-time series around Sim-03 (examples/parameter_study.py)"),
]
