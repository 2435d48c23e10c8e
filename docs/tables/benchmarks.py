"""docs/benchmarks.md: the benchmark tables, from the scripts' own measurements.

Each table calls the measurement function of its script in ``benchmarks/``
(the script's ``main`` prints the same rows), so the page and the script
cannot time different things. Where the page compares a loaded machine, the
run is repeated with one core kept busy by a spinning process the table
starts and stops itself. Every table but the SIF errors at 20 and 40 cells
times things, so they are slow tables: ``python docs/gen_numbers.py NAME``.
"""

from __future__ import annotations

import os
import re

import numpy as np

from benchmarks.busy import one_core_busy
from tables import Block, Table

PAGE = "docs/benchmarks.md"
# the sizes the page documents (a smaller run: set these before build())
MLS_N = 100
ASSEMBLY_SIZES, ASSEMBLY_SLOW_N = (50, 100, 150), 30
HYBRID_DOFS = (20000, 100000)
STEP_DOFS = (10_000, 100_000)
SIF_FAST, SIF_SLOW = (20, 40), (80,)
STUDY_RUNS, STUDY_SLEEP = 40, 0.25
CRACK_REPEAT, CRACK_ADVANCES = 3, 10
TIP_REPEAT = 5
MEMORY_N, MEMORY_STEPS, MEMORY_UPDATES = (51, 103, 151), 200, 2


def _load() -> float:
    return os.getloadavg()[0]


def idle_and_busy(measure, *args) -> tuple[dict, dict, str]:
    """``measure(*args)`` on the machine as it is, then with one core busy:
    (idle result, busy result, the loads sentence of :func:`_loads`)."""
    l0 = _load()
    idle = measure(*args)
    l1 = _load()
    with one_core_busy():
        busy = measure(*args)
        l2 = _load()
    return idle, busy, _loads(l0, l1, l2)


def _loads(start: float, end: float, busy: float | None = None) -> str:
    """The 1-minute load averages of a table's run (the machine is shared)."""
    text = f"1-minute load average {start:.1f} at the start of the run, {end:.1f} at its end"
    if busy is not None:
        text += (f"; {busy:.1f} at the end of the run with one core busy (a spinning process "
                 "the table starts and stops)")
    return text + "."


def _g3(x: float) -> str:
    """Three significant digits, trailing zeros kept (30.0, 0.0250)."""
    return f"{x:#.3g}".rstrip(".")


def _rate(points_per_s: float) -> str:
    return f"{points_per_s / 1e6:.2f} M" if points_per_s >= 1e6 else f"{points_per_s / 1e3:.0f} k"


def _s(t: float) -> str:
    return f"{_g3(t)} s"


def _ms(t: float) -> str:
    return f"{_g3(1e3 * t)} ms"


def _x(r: float) -> str:
    """A ratio: two decimals, none from 100."""
    return f"{r:.2f}" if r < 100 else f"{r:.0f}"


def _pct(x: float, digits: int = 2) -> str:
    return f"{100 * x:+.{digits}f} %".replace("-", "−")


def _met(ok: bool) -> str:
    return "met" if ok else "**not met**"


def mls() -> Block:
    from benchmarks.mls_throughput import measure

    labels = {
        "build": "**a whole `EFGBasis(mesh)` build** (quadrature points, neighbour search, "
                 "output allocation, kernel)",
        "per_point": "kernel only, per-point lists ({c} candidates)",
        "per_cell": "kernel only, per-cell lists (the lists `EFGBasis` uses)",
        "generic": "kernel only, straightforward numba (generic m×m Gauss–Jordan)",
        "naive": "naive NumPy kernel (loop over points, extrapolated from 2000)"}
    idle, busy, loads = idle_and_busy(measure, MLS_N)
    npts, t, tb = idle["points"], idle["times"], busy["times"]
    rows = [(labels[k].format(c=idle["candidates"]), _s(t[k]), _rate(npts / t[k]),
             f"{t['naive'] / t[k]:.0f}×", _rate(npts / tb[k])) for k in labels]
    kern, cell, whole = npts / t["per_point"], npts / t["per_cell"], npts / t["build"]
    return Block(
        rows,
        notes=[f"Linear basis, {MLS_N}×{MLS_N} nodes, d_max 3.5, {idle['candidates']} "
               f"support nodes per point, {npts:,} points, warm, best of 3; numba on "
               f"{idle['threads']} threads, the naive NumPy kernel on one."],
        timed_notes=[
            f"The kernel-only rows are given the neighbour lists and the output arrays; the "
            f"neighbour search they leave out took {_s(idle['search_cell'])} for the "
            f"per-cell lists (`EFGBasis`'s) and {_s(idle['search_point'])} for per-point "
            f"lists. Targets: the kernel ≥ 3 M points/s: {_met(cell >= 3e6)} on per-cell "
            f"lists ({_rate(cell)} points/s; {_rate(kern)} on per-point lists); a whole "
            f"build ≥ 1.5 M points/s: {_met(whole >= 1.5e6)} ({_rate(whole)}: the search, "
            f"the allocation and first-touch page faults are "
            f"{100 * (1 - t['per_cell'] / t['build']):.0f} % of it).",
            loads])


def assembly() -> Block:
    import numba

    from benchmarks.assembly import measure

    l0 = _load()
    got = measure(ASSEMBLY_SIZES, ASSEMBLY_SLOW_N)
    l1 = _load()
    rows, ratio = [], {}
    for q4, efg in got["rows"]:
        n = q4["n"]
        ratio[n] = efg["total"] / q4["total"]
        rows.append((f"{n}×{n}", f"{q4['dofs']:,}", _s(q4["total"]), _s(efg["basis"]),
                     _s(efg["assemble"]), _s(efg["total"]), f"{ratio[n]:.1f}",
                     f"{efg['nnz'] / q4['nnz']:.1f}",
                     f"{q4['peak_mb']:.0f} / {efg['peak_mb']:.0f}"))
    slow, fast = got["slow"], got["fast"]
    notes = [f"Q4: `Basis(mesh, ElementVector(ElementQuad1()))` + `asm(linear_elasticity)` "
             f"(NumPy, one thread); EFG: `EFGBasis(mesh)` (neighbour search + shape "
             f"functions, 4×4 Gauss, d_max 3.5) + `stiffness` on numba's "
             f"{numba.get_num_threads()} threads (one below 2000 cells); each case in its own "
             "process, best of 3 warm repetitions."]
    if 100 in ratio:
        notes.append(f"Target ratio ≤ 10 at 100×100: {_met(ratio[100] <= 10)} "
                     f"({ratio[100]:.1f}).")
    n = slow["n"]
    notes.append(f"At {n}×{n} nodes scikit-fem's own `asm` on the EFG basis takes "
                 f"{_s(slow['assemble'])} and {slow['peak_mb']:.0f} MB against "
                 f"{_s(fast['assemble'])} for the fast path "
                 f"({slow['assemble'] / fast['assemble']:.0f}×).")
    return Block(rows, timed_notes=[*notes, _loads(l0, l1)])


def hybrid() -> Block:
    from benchmarks.hybrid_assembly import measure, slopes

    l0 = _load()
    sizes = measure(HYBRID_DOFS)
    l1 = _load()
    rows, fe, lines = [], [], []
    for size in sizes:
        base = size["base"]
        for r in size["rows"]:
            cells = " / ".join(re.findall(r"\d+", r["info"]))
            rows.append((f"{2 * size['n'] ** 2:,}", f"{r['frac']:g}", cells,
                         f"{r['build']:.3f}", f"{r['assemble']:.3f}", _s(r["total"]),
                         f"{r['total'] / base['total']:.2f}", f"{r['peak_mb']:.0f}"))
        fe.append(size["rows"][0]["total"] / base["total"])
        sl = slopes(size)
        if sl:
            per = ", ".join(f"{x:#.2g}".rstrip(".") for x in sl)
            lines.append(f"{per} s at {2 * size['n'] ** 2:,} DOFs "
                         f"(spread {max(sl) / min(sl):.2f})")
    import numba

    notes = [f"The model's EFG kernels run on numba's {numba.get_num_threads()} threads (one "
             "below 2000 cells), scikit-fem's `asm` on one (NumPy). "
             f"Pure FE against scikit-fem's own assembly: "
             f"{', '.join(f'{x:.2f}×' for x in fe)} (target ≤ 1.2×: "
             f"{_met(max(fe) <= 1.2)})."]
    if lines:
        notes.append("Linear growth with the EFG fraction (target): the EFG cost per unit "
                     "fraction at 0.25, 0.5 and 1 is " + "; ".join(lines) + ".")
    return Block(rows, timed_notes=[*notes, _loads(l0, l1)])


def _step_notes(idle: dict, busy: dict) -> list[str]:
    nt = idle["threads"]
    ratio = [r["auto"] / r["matvec"] for r in idle["rows"]]
    idle_best = max(r["auto"] / min(r["serial"], r["parallel"]) for r in idle["rows"])
    busy_one = max(r["auto"] / r["serial"] for r in busy["rows"])
    bad = [f"{r['model']} {r['dofs']:,}" for r, x in zip(idle["rows"], ratio) if x > 1.3]
    return [
        f"scipy's `K @ u` runs on one thread; the step kernels on one thread and on all "
        f"{nt} numba threads; `auto` (the default) times both on the run's own steps from "
        f"`explicit.PARALLEL_NNZ` = {idle['parallel_nnz']:,} stiffness entries, below it one "
        "thread. Each step time is the mean of a run on a fresh integrator (its probes "
        "included; the best of three rounds of the three modes, interleaved) of at least "
        "400 steps and 2 s on one thread "
        f"({min(r['steps'] for r in idle['rows']):,}–{max(r['steps'] for r in idle['rows']):,}"
        " steps).",
        f"Targets: idle, auto within 5 % of the better kernel: {_met(idle_best <= 1.05)} "
        f"(worst {_x(idle_best)}); one core busy, auto no slower than one thread (5 %): "
        f"{_met(busy_one <= 1.05)} (worst {_x(busy_one)}); auto step / K@u ≤ 1.3: "
        f"{_met(not bad)}" + ("" if not bad else f" on {', '.join(bad)}")
        + f" (measured {_x(min(ratio))}–{_x(max(ratio))}).",
    ]


def explicit_step() -> Block:
    from benchmarks.explicit_step import measure

    idle, busy, loads = idle_and_busy(measure, STEP_DOFS)
    rows = []
    for r, b in zip(idle["rows"], busy["rows"]):
        mv = r["matvec"]
        rows.append((r["model"].replace("|", "\\|"), f"{r['dofs']:,}",
                     f"{r['nnz'] / r['dofs']:.0f}", _ms(mv), _ms(r["serial"]),
                     _ms(r["parallel"]), f"{_ms(r['auto'])} ({r['kernel']})",
                     _x(r["auto"] / mv), _x(r["auto"] / min(r["serial"], r["parallel"])),
                     f"{_ms(b['serial'])}, {_ms(b['parallel'])}, {_ms(b['auto'])} "
                     f"({b['kernel']})", _x(b["auto"] / b["serial"]),
                     f"{r['rss_mb']:,.0f}"))
    return Block(rows, timed_notes=[*_step_notes(idle, busy), loads])


SIF_LABELS = {"linear": "linear, d_max 3.5 (diffraction)",
              "sqrt-r": "√r, d_max 3.5 (diffraction)",
              "fleming": "Fleming, d_max 3 (diffraction)",
              "linear, visibility": "linear, d_max 2 (visibility)",
              "fleming, visibility": "Fleming, d_max 3 (visibility)"}


def _nodes(nx: int) -> int:
    return (nx + 1) * (2 * nx + 2)


def _sif_rows(sizes) -> tuple[list, dict]:
    from benchmarks.sif_error_vs_time import measure

    got = {(b, n): (err, t) for b, n, _, err, t in measure(sizes)}
    rows = []
    for key, label in SIF_LABELS.items():
        row = [label]
        for n in sizes:
            err, t = got[key, n]
            row += [_pct(err), f"{t:#.2g}".rstrip(".") + " s"]
        rows.append(row)
    return rows, got


def _sif_threads() -> str:
    import numba

    return (f"Run times with numba on {numba.get_num_threads()} threads (one below 2000 "
            "cells) and scipy's `spsolve` (one thread).")


def sif_fast() -> Block:
    l0 = _load()
    rows, got = _sif_rows(SIF_FAST)
    l1 = _load()
    n0 = SIF_FAST[0]
    fl = got["fleming", n0][0]
    lin = {n: got["linear", n][0] for n in SIF_FAST}
    ratio = [got["sqrt-r", n][1] / got["fleming", n][1] for n in SIF_FAST]
    return Block(
        rows,
        notes=[f"The Fleming basis on {n0} cells across (uniform nodes, no crack-fitted "
               f"mesh) is within {abs(100 * fl):.2f} % of F*; the linear basis reads "
               + ", ".join(f"{_pct(e)} at {n}" for n, e in lin.items()) + " cells."],
        timed_notes=[f"{_sif_threads()} The √r row costs "
                     f"{', '.join(f'{x:.1f}×' for x in ratio)} the "
                     f"Fleming (diffraction) row's time at {', '.join(map(str, SIF_FAST))} "
                     f"cells. {_loads(l0, l1)}"])


def sif_slow() -> Block:
    l0 = _load()
    rows, got = _sif_rows(SIF_SLOW)
    l1 = _load()
    n = SIF_SLOW[-1]
    ratio = got["sqrt-r", n][1] / got["fleming", n][1]
    lin, fl = got["linear", n], got["fleming", n]
    return Block(rows, timed_notes=[
        f"{_sif_threads()} At {n} cells the √r row costs {ratio:.1f}× the Fleming "
        "(diffraction) row's time; "
        f"linear EFG needs {n} cells and {lin[1]:.2g} s for {abs(100 * lin[0]):.2f} %, "
        f"Fleming reads {_pct(fl[0])} in {fl[1]:.2g} s.", _loads(l0, l1)])


def study() -> Block:
    from benchmarks.study_overhead import measure

    l0 = _load()
    got = measure(STUDY_RUNS, STUDY_SLEEP)
    l1 = _load()
    names = {"local pool": "local process pool", "Dask": "Dask LocalCluster (2 processes)"}
    zero = {name: per for name, t, _, _, per in got if t == 0.0}
    rows = [(names[name], f"{wall:.2f} s", f"{ideal:.2f} s", _ms(per), _ms(zero[name]))
            for name, t, wall, ideal, per in got if t > 0.0]
    return Block(rows, notes=[
        f"{STUDY_RUNS} runs of a scene that only sleeps {STUDY_SLEEP} s (no CPU, so other "
        "jobs on the machine matter little) on 2 workers, pool / cluster start-up "
        "excluded; runs of 0 s give the pure per-run cost."], timed_notes=[_loads(l0, l1)])


CRACK_LABELS = {"first, straight": "first after a build, straight",
                "first, kinked": "first after a build, kinked"}


def crack_update() -> Block:
    from benchmarks.crack_update import measure

    idle, busy, loads = idle_and_busy(measure, CRACK_REPEAT, CRACK_ADVANCES)
    rows, ratios, busy_r = [], [], []
    for r, b in zip(idle["rows"], busy["rows"]):
        label = CRACK_LABELS.get(r[0], f"growing, {CRACK_ADVANCES} advances "
                                       f"(median of 2…{CRACK_ADVANCES})")
        ratios.append(r[4] / r[3])
        busy_r.append(b[4] / b[3])
        rows.append((label, f"{r[1]}", f"{r[2]}", _s(r[3]), _ms(r[4]), f"{ratios[-1]:.3f}",
                     f"{r[5]:.3f}", f"{100 * r[8]:.1f} %", f"{busy_r[-1]:.3f}"))
    dk = max(r[6] for r in idle["rows"])
    dm = max(r[7] for r in idle["rows"])
    return Block(rows, timed_notes=[
        f"Both the full builds and the updates run on one numba thread (below 2000 cells; "
        f"{idle['threads']} available), alternating, best of {CRACK_REPEAT}.",
        f"Target ratio ≤ 0.10, with `update_matrices` counted: "
        f"{_met(max(ratios) <= 0.10)} (measured {min(ratios):.3f}–{max(ratios):.3f}; "
        f"{min(busy_r):.3f}–{max(busy_r):.3f} with one core busy). Patched K and m equal "
        f"a fresh build to {dk:.1e} / {dm:.1e} (largest entry difference over the "
        "largest entry).",
        loads])


def tip_rule() -> Block:
    from benchmarks.tip_quadrature import measure

    idle, busy, loads = idle_and_busy(measure, TIP_REPEAT)
    rows = [(name, _s(t), f"{pts:,}", f"{cells}") for name, t, pts, cells in idle["rows"]]
    return Block(rows, notes=[
        f"The tip rule adds {100 * (idle['points'] - 1):.1f} % points."], timed_notes=[
        f"Build + K + m with the tip rule / without: {idle['ratio']:.2f} (target ≤ 1.20: "
        f"{_met(idle['ratio'] <= 1.20)}); {busy['ratio']:.2f} with one core busy. Best of "
        f"{TIP_REPEAT}, alternating, the rule caches cleared before each build.",
        loads])


GENERIC_SIZES = ((48, 12), (96, 24))


def generic_forms() -> Block:
    from benchmarks.generic_forms import measure

    l0 = _load()
    idle = measure(GENERIC_SIZES, loop=True)
    l1 = _load()
    with one_core_busy():
        busy = measure(GENERIC_SIZES, loop=False)
        l2 = _load()
    rows, worst_hand, worst_loop = [], 0.0, np.inf
    for size, r in idle.items():
        for name, row in r["forms"].items():
            b = busy[size]["forms"][name]
            gh = row["generic"] / row["hand"] if row["hand"] else None
            gh_busy = b["generic"] / b["hand"] if b["hand"] else None
            lg = row["loop"] / row["generic"]
            worst_hand = max(worst_hand, gh or 0.0, gh_busy or 0.0)
            worst_loop = min(worst_loop, lg)
            rows.append((f"{size.replace('x', ' × ')} ({r['dofs']} DOFs)", name,
                         _s(row["loop"]), _ms(row["generic"]),
                         _ms(row["hand"]) if row["hand"] else "(none)",
                         _x(gh) if gh else "", f"{lg:.0f}×",
                         _x(gh_busy) if gh_busy else "",
                         f"{row['diff']:.0e}"))
    threads = next(iter(idle.values()))["threads"]
    return Block(rows, notes=[
        f"The Timoshenko cantilever's EFG basis (4 × 4 Gauss, d_max 3.5). scikit-fem's loop: "
        f"one run; the others best of 3. Threads: scikit-fem's loop one; the generic path "
        f"and the hand-written kernels numba on {threads} threads. Largest difference: the "
        f"largest entry of the difference of two paths' matrices over the largest entry."],
        timed_notes=[
        f"Targets: generic within 2× of the hand-written path: {_met(worst_hand <= 2.0)} "
        f"(worst {_x(worst_hand)}, idle or busy); ≥ 50× faster than scikit-fem's loop: "
        f"{_met(worst_loop >= 50)} (least {worst_loop:.0f}×).", _loads(l0, l1, l2)])


def run_floor() -> Block:
    from benchmarks.run_floor import TARGET, measure

    idle, busy, loads = idle_and_busy(measure, False)
    rows, ratios = [], []
    for label, m in (("idle", idle), ("one core busy", busy)):
        fl = m["steps"] * m["floor"]
        ratios.append(m["run"] / fl)
        rest = m["run"] - m["stepping"] - m["sifs"] - m["updates"]
        rows.append((label, f"{m['steps']:,}", _ms(m["serial"]), _ms(m["parallel"]), _s(fl),
                     _s(m["run"]), _s(m["stepping"]), _s(m["sifs"]), _s(m["updates"]),
                     _s(rest), m["kernel"], _x(ratios[-1])))
    return Block(rows, timed_notes=[
        f"Target run ≤ {TARGET} × floor: {_met(max(ratios) <= TARGET)} (idle "
        f"{_x(ratios[0])}, one core busy {_x(ratios[1])}).", loads])


def contact_cost() -> Block:
    from benchmarks.contact_cost import measure

    idle, busy, loads = idle_and_busy(measure, 0.1, 3000, 5)
    rows, ratios = [], []
    for label, m in (("idle", idle), ("one core busy", busy)):
        ratios.append(m["with"] / m["without"])
        rows.append((label, f"{m['dofs']:,}", f"{m['points']}", _s(m["without"]),
                     _s(m["with"]), f"{ratios[-1]:.3f}", "no" if m["touched"] == 0 else "yes"))
    return Block(rows, timed_notes=[
        f"Target with / without ≤ 1.10 where nothing touches: {_met(max(ratios) <= 1.10)}.",
        loads])


def memory() -> Block:
    from benchmarks.memory_per_dof import KB, TARGET_KB, largest_fitting, measure_all

    got = measure_all(MEMORY_N, MEMORY_STEPS, MEMORY_UPDATES)
    rows = []
    for r in got:
        kb = lambda b, r=r: f"{b / r['dofs'] / KB:.1f}"  # noqa: E731
        other = r["build"] - r["shape"] - r["K"] - r["pattern"]
        rows.append((f"{r['n']}²", f"{r['dofs']:,}", kb(r["build"]), kb(r["shape"]), kb(r["K"]),
                     kb(r["pattern"]), kb(other), kb(r["peak"]), kb(r["after"]),
                     f"{r['peak'] / 2**30:.2f}"))
    nmax, slope = largest_fitting(got, 24 * 2**30)
    worst = got[-1]["peak"] / got[-1]["dofs"] / KB
    return Block(rows, notes=[
        f"{MEMORY_STEPS} steps of the growth run, then {MEMORY_UPDATES} crack updates (the "
        "notch's tip advanced by half its J-domain each, K and m patched in place); KB = "
        "1024 bytes per DOF. *other*: the interpreter, the libraries, the compiled kernels "
        "and every other array.",
        f"Target ≤ {TARGET_KB:g} KB per DOF at peak on {got[-1]['n']}²: "
        f"{_met(worst <= TARGET_KB)} ({worst:.1f}). The peak grows by {slope / KB:.1f} KB "
        f"per added DOF (the two largest plates): the largest plate within 24 GB at peak "
        f"has {nmax}² nodes ({2 * nmax * nmax:,} DOFs)."])


def cold_start() -> Block:
    from benchmarks.cold_start import _target, measure

    got = measure(["small", "beam"])
    rows = [(r["case"], f"{r['cold_wall']:.1f} / {r['cold_cpu']:.1f}",
             f"{r['warm_wall']:.1f} / {r['warm_cpu']:.1f}",
             f"{r['extra_wall']:.1f} / {r['extra_cpu']:.1f}", _target(r),
             f"{r['load_cold']:.1f} / {r['load_warm']:.1f}") for r in got]
    return Block(rows, timed_notes=[
        "Seconds, wall / CPU (user + sys of the child process); each case cold (an empty "
        "`NUMBA_CACHE_DIR`, a new temporary directory) then warm (the same directory). "
        "Targets are judged on the extra CPU time."])


TABLES = [
    Table("bench-mls-throughput", PAGE,
          ("what is timed", "time", "points/s", "vs naive NumPy", "points/s, one core busy"),
          mls, fast=False, what="MLS shape functions + gradients per second, linear basis"),
    Table("bench-assembly", PAGE,
          ("nodes", "DOFs", "Q4 basis+asm", "EFG basis", "EFG K", "EFG total", "ratio",
           "nnz EFG/Q4", "peak MB Q4 / EFG"),
          assembly, fast=False, what="EFG stiffness assembly against scikit-fem's Q4 asm"),
    Table("bench-hybrid-assembly", PAGE,
          ("DOFs", "EFG fraction", "cells (FE / EFG / interface)", "build [s]",
           "assemble [s]", "total", "vs skfem", "peak MB"),
          hybrid, fast=False, what="hybrid FE|EFG model build + assembly against the EFG share"),
    Table("bench-explicit-step", PAGE,
          ("model", "DOFs", "nnz/row", "K@u (1 thread)", "step, 1 thread", "all threads",
           "auto (kernel kept)", "auto / K@u", "auto / better kernel",
           "one core busy: 1 thread, all, auto", "busy: auto / 1 thread", "RSS MB"),
          explicit_step, fast=False, timing_columns=tuple(range(3, 11)),
          what="explicit step on one thread, all threads and auto, idle and busy"),
    Table("bench-sif", PAGE,
          ("basis (criterion)", f"{SIF_FAST[0]} cells across ({_nodes(SIF_FAST[0])} nodes)",
           "time", f"{SIF_FAST[1]} ({_nodes(SIF_FAST[1])} nodes)", "time"),
          sif_fast, fast=True, timing_columns=(2, 4),
          what="SENT K_I error against F* and run time, 20 and 40 cells across"),
    Table("bench-sif-fine", PAGE,
          ("basis (criterion)", f"{SIF_SLOW[0]} cells across ({_nodes(SIF_SLOW[0])} nodes)",
           "time"),
          sif_slow, fast=False, what="SENT K_I error against F* and run time, 80 cells across"),
    Table("bench-study-overhead", PAGE,
          ("executor", "wall", "ideal", "runner cost per run", "runner cost per run, runs of 0 s"),
          study, fast=False, what="study runner cost per run, local pool against Dask"),
    Table("bench-crack-update", PAGE,
          ("advance", "cells affected", "of", "full rebuild", "update", "ratio (best / best)",
           "paired median", "`update_matrices` share", "ratio, one core busy"),
          crack_update, fast=False, what="incremental crack update against a full rebuild"),
    Table("bench-generic-forms", "docs/skfem.md",
          ("mesh", "form", "scikit-fem's loop", "generic (`skfem_efg.asm`)", "hand-written",
           "generic / hand", "loop / generic", "one core busy: generic / hand",
           "largest difference"),
          generic_forms, fast=False, timing_columns=(2, 3, 4, 5, 6, 7),
          what="any form on an EFG basis: scikit-fem's loop, the generic path, the kernels"),
    Table("bench-run-floor", PAGE,
          ("machine", "steps", "kernel, 1 thread", "all threads", "floor", "run", "steps",
           "SIFs", "updates", "rest", "kernel kept", "run / floor"),
          run_floor, fast=False, timing_columns=tuple(range(2, 12)),
          what="the beam's whole run against steps × its bare kernel, idle and busy"),
    Table("bench-contact", PAGE,
          ("machine", "DOFs", "face nodes", "3000 steps without contact", "with contact",
           "with / without", "faces touched"),
          contact_cost, fast=False, timing_columns=(3, 4, 5),
          what="crack-face contact where nothing touches (Freund's plate), idle and busy"),
    Table("bench-memory", PAGE,
          ("plate", "DOFs", "after build", "shape functions", "K", "pattern", "other",
           "peak", "after updates", "peak GB"),
          memory, fast=False, what="Kalthoff memory per DOF: after build, parts, peak"),
    Table("bench-cold-start", PAGE,
          ("case", "cold", "warm", "extra", "target (extra CPU)", "load cold / warm"),
          cold_start, fast=False, timing_columns=(1, 2, 3, 4, 5),
          what="a script's run with an empty numba cache against a warm one"),
    Table("bench-tip-rule", PAGE,
          ("quadrature round the tips", "build + K + m", "EFG points", "own-rule cells"),
          tip_rule, fast=False, timing_columns=(1,),
          what="the beam scene's build with and without the tip rule"),
]
