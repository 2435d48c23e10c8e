"""docs/fracture.md: the dynamic interaction integral's checks, Freund's
plate, the seed's beam and the Kalthoff–Winkler plate."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from tables import Block, Table

PAGE = "docs/fracture.md"
ROOT = Path(__file__).resolve().parents[2]


# -- the seed's beam (slow: ~30 full runs of 1.5 ms) -------------------------

INCH = 0.0254
#: the linear basis with diffraction and row-sum lumping over the beam's defaults
LINEAR = {"enrich": None, "lumping": "auto"}
#: the seed's criterion (visibility) on the linear basis
VISIBILITY = {"criterion": "visibility", **LINEAR}
#: the seed's scheme: an advance at once (the faces pass through each other,
#: as by default)
SEED_SCHEME = {"release": "sudden", "contact": False}
GAMMAS = (0.672, 0.705, 0.734)
#: rows of the notch/basis table: label, basis, run arguments over the beam's
#: defaults (¾ in, Fleming, gradual release, no contact, 300-step updates),
#: which cells (γ, speed) are run ("all": the three γ at constant speed and
#: 0.734 stress)
BEAM_ROWS = (
    ("**¾ in (default)**", "Fleming", {}, "all"),
    ("¾ in, at once", "Fleming", SEED_SCHEME, "all"),
    ("¾ in", "linear", {"model_options": LINEAR}, "all"),
    ("⅝ in", "Fleming", {"notch": 0.625 * INCH}, "all"),
    ("½ in", "Fleming", {"notch": 0.5 * INCH}, "all"),
    ("½ in, 50, at once", "linear",
     {"notch": 0.5 * INCH, "n_c": 50, "model_options": LINEAR, **SEED_SCHEME}, "all"),
    ("¾ in (John & Shah's), at once", "visibility (the seed's)",
     {"model_options": VISIBILITY, **SEED_SCHEME}, "all"),
    ("½ in, at once", "visibility (the seed's)",
     {"notch": 0.5 * INCH, "model_options": VISIBILITY, **SEED_SCHEME},
     ((0.734, "constant"),)),
)
#: the row of the seed's method on the experiment's notch
SEED_ROW = 6
CELLS = tuple((g, "constant") for g in GAMMAS) + ((0.734, "stress"),)
_BEAM_RUNS: dict = {}


def beam_summary(gamma: float, speed: str = "constant", **kw) -> dict:
    """One full beam run (1.5 ms) reduced to what the tables show: which
    crack grew (and which started first), the first segment's angle of each grown crack (degrees
    from the x axis), the peak load-point reaction up to 100 µs after the
    first initiation (N), the first initiation time (s), the speeds of the
    grown tips and the run-time split. Cached per arguments (the two beam
    tables share runs)."""
    from skfem_efg.problems import beam

    key = (gamma, speed, repr(sorted(kw.items())))
    if key in _BEAM_RUNS:
        return _BEAM_RUNS[key]
    disk = _cache_file(key)
    if disk.exists():  # the same run of the same source (a regeneration that broke off)
        _BEAM_RUNS[key] = json.loads(disk.read_text())
        return _BEAM_RUNS[key]
    if not _BEAM_RUNS:  # compile (or load) the numba kernels outside the timed runs
        beam.run(gamma=gamma, speed=speed, nx=38, ny=13, dt_factor=0.1,
                 n_c=100, L_n=500, **{k: v for k, v in kw.items() if k == "model_options"})
    r = beam.run(gamma=gamma, speed=speed, **kw)
    s, tips = r["sif"], r["tips"]
    running = s["running"] > 0
    start = float(s["t"][np.argmax(running.any(axis=1))]) if running.any() else np.nan
    ld = r["load"]
    window = ld["t"] <= start + 100e-6
    starts = [float(s["t"][np.argmax(running[:, k])]) if running[:, k].any() else np.inf
              for k in range(len(tips))]
    left = r["supports"]["each"][:, 0]  # the left support node's y reaction
    out = {"grew": r["grew"], "peak": float(np.max(np.abs(ld["force"][window, 1]))),
           "left_peak": float(np.max(np.abs(left))),
           "start": start, "first": tips[int(np.argmin(starts))][0], "angles": {},
           "speeds": {}, "time": r["time"],
           "steps": r["steps"], "updates": r["setup"].growth.updates}
    for k, (name, _) in enumerate(tips):
        if r["grown"][name] <= 0:
            continue
        p = r["paths"][name]
        n0 = len(r["setup"].cracks[k].points)
        e = p[n0] - p[n0 - 1]
        out["angles"][name] = float(np.degrees(np.arctan2(e[1], e[0])))
        v = s["speed"][running[:, k], k]
        y = s["y"][running[:, k], k]
        cap = r["setup"].growth.max_speed * beam.CONCRETE.c_R
        arrests = int(np.sum(running[:-1, k] & ~running[1:, k]))
        capped = v >= cap * (1 - 1e-9)
        out["speeds"][name] = {"first": float(v[0]), "max_below_cap": float(v[~capped].max())
                               if (~capped).any() else float("nan"),
                               "cap": cap, "cap_from_y": float(y[capped][0]) if capped.any()
                               else None, "arrests": arrests, "end_y": float(y[-1])}
    _BEAM_RUNS[key] = out
    disk.parent.mkdir(parents=True, exist_ok=True)
    disk.write_text(json.dumps(out))
    return out


def _cache_file(key) -> Path:
    """out/tables_cache/beam/<hash of the run's arguments and of every source
    file of the package>.json: a summary is reused only for the same code."""
    h = hashlib.sha256(repr(key).encode())
    for f in sorted((ROOT / "skfem_efg").rglob("*.py")):
        h.update(f.read_bytes())
    return ROOT / "out" / "tables_cache" / "beam" / f"{h.hexdigest()[:20]}.json"


def _beam_cell(r: dict, bold: bool, stress: bool) -> str:
    label = f"**{r['grew']}**" if bold else r["grew"]
    ang = "/".join(f"{a:.0f}°" for a in r["angles"].values())
    text = f"{label} {ang}, {r['peak'] / 1e3:.2f} kN, {r['start'] * 1e6:.0f} µs"
    if stress:
        parts = []
        for name, v in r["speeds"].items():
            cap = (f"cap ({v['cap'] / 1e3:.1f} km/s) from y = {v['cap_from_y'] * 1e3:.0f} mm"
                   if v["cap_from_y"] is not None else "below the cap")
            arrests = f", {v['arrests']} arrest{'s' if v['arrests'] != 1 else ''}" \
                if v["arrests"] else ""
            parts.append(f"{name} {v['first']:.0f} m/s at the start, ≤ "
                         f"{v['max_below_cap']:.0f} m/s below the cap{arrests}, {cap}")
        text += "; " + "; ".join(parts)
    return text


def beam_outcomes() -> Block:
    rows = []
    for k, (notch, basis, kw, cells) in enumerate(BEAM_ROWS):
        row = [notch, basis]
        for g, speed in CELLS:
            if cells != "all" and (g, speed) not in cells:
                row.append("")
                continue
            row.append(_beam_cell(beam_summary(g, speed, **kw), k == 0, speed == "stress"))
        rows.append(row)
    return Block(rows)


def beam_checks() -> Block:
    """What the seed's ≈ 4 kN could be besides the load-point reaction: the
    left support alone, the load nodes' inertia, coarser FE quadrature."""
    from skfem_efg.problems import beam

    rows = []
    for k in (0, SEED_ROW):
        notch, basis, kw, _ = BEAM_ROWS[k]
        peaks = [beam_summary(g, s, **kw)["left_peak"] for g, s in CELLS]
        lo, hi = (f"{p / 1e3:.1f}" for p in (min(peaks), max(peaks)))
        rows.append([f"left support alone, peak over the run ({notch.strip('*')}, {basis}; "
                     "the four cells)", f"{lo} kN" if lo == hi else f"{lo}–{hi} kN"])
    setup = beam.build(0.672)
    load = next(mo for mo in setup.solver.motions if mo.name == setup.load)
    inertia = float(setup.solver.m[load.dofs].sum()) * beam.V0 / beam.T1
    rows.append(["load nodes' inertia during the ramp, Σm·V₀/T₁", f"{inertia:.1f} N"])
    fine, coarse = (beam_summary(0.734, **kw) for kw in ({}, {"model_options": {"fe_gauss": 1}}))
    rows.append(["1 × 1 FE Gauss points (default 2 × 2), γ = 0.734: peak, first initiation",
                 f"{coarse['peak'] / 1e3:.2f} kN (2 × 2: {fine['peak'] / 1e3:.2f} kN), "
                 f"{coarse['start'] * 1e6:.0f} µs (2 × 2: {fine['start'] * 1e6:.0f} µs)"])
    return Block(rows)


def beam_run_times() -> Block:
    rows = []
    for label, kw in (("default (gradual release)", {}),
                      ("at once", SEED_SCHEME)):
        runs = [beam_summary(g, s, **kw) for g, s in CELLS]
        t = runs[0]["time"]
        split = (f"build {t['build']:.1f} s, steps {t['steps']:.1f}, SIFs {t['sifs']:.1f}, "
                 f"{runs[0]['updates']} updates {t['updates']:.1f}")
        rows.append([label, *(f"{r['time']['build'] + r['time']['run']:.1f} s" for r in runs),
                     split])
    return Block(rows, notes=[f"{runs[0]['steps']} steps to 1.5 ms, updates every 300."])


# -- the Kalthoff–Winkler plate (slow: 151² takes minutes) -------------------

ROUNDOFF = 1e-14  # relative size of the perturbation of K's entries


def kalthoff_roundoff() -> Block:
    """The path's sensitivity to round-off on 31², with the pre-kink and
    from the bare notch: the average
    angle unperturbed and with K's entries perturbed by ROUNDOFF × N(0, 1)
    at the start and after every crack update (seeds 0–3; the size of
    another summation order of each patch)."""
    from skfem_efg.problems import kalthoff

    def perturbed(seed):
        rng = np.random.default_rng(seed)

        def before(model, solver, growth):
            update = solver.update_matrices

            def perturbed_update(K, m):
                K.data *= 1.0 + ROUNDOFF * rng.standard_normal(K.nnz)
                update(K, m)

            solver.update_matrices = perturbed_update
            perturbed_update(solver.K, solver.m)
        return before

    rows = []
    for label, kw in (("31², the seed's pre-kink (default)", {}),
                      ("31², bare notch", {"prekink": None})):
        angles = [kalthoff.run(n=31, before=None if s is None else perturbed(s), **kw)
                  ["angle"] for s in (None, 0, 1, 2, 3)]
        rest = ", ".join(f"{a:.1f}°" for a in angles[1:])
        rows.append([label, f"{angles[0]:.1f}°", rest, f"{max(angles) - min(angles):.1f}°"])
    return Block(rows)


def _scene_run(name: str):
    """A full built-in scene run (its files in a scratch folder)."""
    import tempfile

    from skfem_efg.scenes import builtin
    from skfem_efg.scenes.run import run_scene
    from skfem_efg.scenes.schema import validate

    with tempfile.TemporaryDirectory() as tmp:
        return run_scene(validate(builtin.scene(name)), folder=tmp, progress=False,
                         echo=None)


def shear_wall_two() -> Block:
    """Experiment II's pre-crack scan (the shear_wall_2_scan scene): when
    each pre-crack's K_I first reaches K_Ic, and its peak."""
    from skfem_efg.problems import shear_wall as sw

    scan = _scene_run("shear_wall_2_scan").summary["sifs"]
    rows = []
    for name, tip in scan["tips"].items():
        t = tip["reaches_K_Ic_s"]
        rows.append([name.removesuffix("_end"), "never" if t is None else f"{t * 1e3:.3f} ms",
                     f"{tip['peak_KI'] / sw.K_IC:.2f}"])
    return Block(rows)


def _short_reason(why: str) -> str:
    """A tip's stop reason without its coordinates and details."""
    if "reaches crack" in why:
        return "its J-domain met another crack"
    if "leaves the body" in why:
        return "its J-domain left the body"
    return why.split(" near ")[0].split(" (")[0]


def shear_wall_two_growth() -> Block:
    """Experiment II's growth (the shear_wall_2 scene): per tip how far, at
    which chord angle, from when; the vertical tip's K when it starts and
    its lowest K_I while running."""
    from skfem_efg.problems import shear_wall as sw

    run = _scene_run("shear_wall_2")
    grow = run.summary["growth"]["tips"]
    h = run.result.histories["growth"]
    k = list(grow).index("vertical_end")
    on = np.nonzero(h["running"][:, k] > 0)[0]
    first = (h["KI"][on[0], k] / sw.K_IC, h["KII"][on[0], k] / sw.K_IC)
    low = np.argmin(h["KI"][on, k])
    rows = []
    for name, tip in grow.items():
        angle = tip["chord_angle_deg"]
        rows.append([name.replace("_", " "), f"{tip['grew_m'] * 1e3:.0f} mm",
                     "" if angle is None else f"{angle:.0f}°",
                     f"{tip['starts_s'] * 1e3:.3f} ms" if tip["starts_s"] else "never",
                     _short_reason(tip["stopped"])])
    return Block(rows, notes=[f"The vertical tip at its first running record: K_I = "
                              f"{first[0]:.2f}, K_II = {first[1]:.2f} K_Ic; its lowest K_I "
                              f"while running: {h['KI'][on[low], k] / sw.K_IC:.2f} K_Ic at "
                              f"{h['t'][on[low]] * 1e3:.3f} ms."])


TABLES = [
    Table("fracture-shear-wall-2", PAGE,
          ("pre-crack", "K_I first reaches K_Ic", "peak K_I / K_Ic (to 0.3 ms)"),
          shear_wall_two, fast=True,
          what="shear wall, Experiment II: pre-crack scan (the shear_wall_2_scan scene)"),
    Table("fracture-shear-wall-2-growth", PAGE,
          ("tip", "grew (to 0.4 ms)", "chord angle", "starts", "stopped"),
          shear_wall_two_growth, fast=False,
          what="shear wall, Experiment II: growth (the shear_wall_2 scene)"),
    Table("fracture-interaction-checks", PAGE,
          ("check (tests/test_dynamic_fracture.py)", "result"), lambda: interaction_checks(),
          fast=True, what="dynamic interaction integral: moving fields and K of exact fields"),
    Table("fracture-freund", PAGE,
          ("c_d(t − t₀)", "error, d = 2h", "error, d = 3h", "error, d = 1.5h"),
          lambda: freund_table(), fast=True,
          what="Freund's suddenly loaded crack: K_I error against the exact history"),
    Table("fracture-beam-static-k", PAGE, ("crack", "basis", "γ = 0.672", "γ = 0.705",
                                           "γ = 0.734"),
          lambda: beam_static_table(), fast=True,
          what="seed's beam, static 1 kN: K of the midspan and notch cracks per basis"),
    Table("fracture-beam-outcomes", PAGE,
          ("notch", "basis", "γ = 0.672", "γ = 0.705", "γ = 0.734",
           "0.734, stress-driven speed"),
          beam_outcomes, fast=False,
          what="seed's beam: which crack grows, first angle, peak load, initiation (29 runs)"),
    Table("fracture-kalthoff-roundoff", PAGE,
          ("nodes", "average angle", "K perturbed by 1e-14 at every update (seeds 0–3)", "spread"),
          kalthoff_roundoff, fast=False,
          what="Kalthoff–Winkler 31²: the path's angle with K perturbed at round-off"),
    Table("fracture-beam-checks", PAGE, ("check", "value"), beam_checks, fast=False,
          what="seed's beam: left support's peak, load nodes' inertia, 1 × 1 FE Gauss points"),
    Table("fracture-beam-run-times", PAGE,
          ("the beam (¾ in, Fleming)", "γ = 0.672", "0.705", "0.734", "0.734 stress",
           "split (γ = 0.672)"),
          beam_run_times, fast=False, timing_columns=(1, 2, 3, 4, 5),
          what="seed's beam: run time of the full 1.5 ms, with and without contact and "
               "gradual release"),
]


# -- checks of the dynamic interaction integral (fast, deterministic) --------

def _fd_errors(mat, frac):
    """Relative errors of ∇u, ∇(u_,1) (central differences), Hooke's law
    against the closed-form stresses and σ_ij,j − ρv²u_i,11 (differences)."""
    from skfem_efg.fracture.fields import moving_crack_fields, moving_crack_stress

    v = frac * mat.c_R
    rng = np.random.default_rng(0)
    r, th = rng.uniform(0.05, 1.0, 60), rng.uniform(-0.99 * np.pi, 0.99 * np.pi, 60)
    x1, x2 = r * np.cos(th), r * np.sin(th)
    _, g, h1 = moving_crack_fields(x1, x2, v, mat)
    h = 1e-6
    grad = hess = 0.0
    for j, (dx, dy) in enumerate(((h, 0), (0, h))):
        up, gp, _ = moving_crack_fields(x1 + dx, x2 + dy, v, mat)
        um, gm, _ = moving_crack_fields(x1 - dx, x2 - dy, v, mat)
        grad = max(grad, np.abs((up - um) / (2 * h) - g[:, :, j]).max() / np.abs(g).max())
        hess = max(hess, np.abs((gp - gm)[:, :, 0] / (2 * h) - h1[:, :, j]).max()
                   / np.abs(h1).max())

    def stress(a, b):
        gg = moving_crack_fields(a, b, v, mat)[1]
        return np.einsum("ij,jmn->min", mat.D,
                         np.array([gg[:, 0, 0], gg[:, 1, 1], gg[:, 0, 1] + gg[:, 1, 0]]))

    closed = moving_crack_stress(x1, x2, v, mat)
    hooke = np.abs(stress(x1, x2) - closed).max() / np.abs(closed).max()
    d1 = (stress(x1 + h, x2) - stress(x1 - h, x2)) / (2 * h)
    d2 = (stress(x1, x2 + h) - stress(x1, x2 - h)) / (2 * h)
    div = np.stack([d1[:, 0] + d2[:, 2], d1[:, 2] + d2[:, 1]], axis=1)
    motion = np.abs(div - mat.rho * v**2 * h1[:, :, 0]).max() / np.abs(div).max()
    return grad, hess, hooke, motion


def _williams_error(mat):
    """v = 10⁻³ c_s: the moving fields against Williams' (max relative)."""
    from skfem_efg.fracture.fields import moving_crack_fields, williams_displacement

    rng = np.random.default_rng(0)
    r, th = rng.uniform(0.05, 1.0, 60), rng.uniform(-0.99 * np.pi, 0.99 * np.pi, 60)
    u = moving_crack_fields(r * np.cos(th), r * np.sin(th), 1e-3 * mat.c_s, mat)[0]
    return max(np.abs(u[m] - (w := williams_displacement(r, th, *KK, mat.mu, mat.kappa))).max()
               / np.abs(w).max() for m, KK in enumerate(((1, 0), (0, 1))))


def _exact_field_samples(mat, v, order=16, angle=0.6, KI=1.0, KII=0.4):
    """Samples of the exact steady fields of a crack running at v (static
    Williams' at v = 0) on a Gauss grid of 40² cells, rotated by ``angle``."""
    from skfem_efg.fracture.fields import (
        moving_crack_fields,
        williams_gradient,
        williams_stress,
    )
    from skfem_efg.fracture.interaction import Samples

    g1, w1 = np.polynomial.legendre.leggauss(order)
    e = np.linspace(-0.3, 0.3, 41)
    xs = ((e[:-1, None] + e[1:, None]) / 2 + (e[1] - e[0]) / 2 * g1[None]).ravel()
    ws = np.tile((e[1] - e[0]) / 2 * w1, 40)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    xl, wt = np.array([X.ravel(), Y.ravel()]), np.outer(ws, ws).ravel()
    Q = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    if v == 0:
        r, th = np.hypot(*xl), np.arctan2(xl[1], xl[0])
        Gl = williams_gradient(r, th, KI, KII, mat.mu, mat.kappa)
        Sv = williams_stress(r, th, KI, KII)
        Vl, Al, GVl = np.zeros((2, wt.size)), np.zeros((2, wt.size)), np.zeros((2, 2, wt.size))
    else:
        _, g, h1 = moving_crack_fields(xl[0], xl[1], v, mat)
        Gl, H = KI * g[0] + KII * g[1], KI * h1[0] + KII * h1[1]
        Sv = mat.D @ np.array([Gl[0, 0], Gl[1, 1], Gl[0, 1] + Gl[1, 0]])
        Vl, Al, GVl = -v * Gl[:, 0], v**2 * H[:, 0], -v * H
    rot = lambda T: np.einsum("ai,ijn,bj->abn", Q, T, Q)  # noqa: E731
    S = rot(np.array([[Sv[0], Sv[2]], [Sv[2], Sv[1]]]))
    return Samples(Q @ xl, wt, rot(Gl), np.array([S[0, 0], S[1, 1], S[0, 1]]),
                   np.zeros(wt.size, int), Q @ Vl, rot(GVl), Q @ Al)


def moving_field_sif_error(mat, frac, order=16, inertia=True):
    """Max relative error of (K_I, K_II) = (1, 0.4) from the dynamic
    interaction integral of the exact fields (moving auxiliary fields)."""
    from skfem_efg.fracture.interaction import Domain, interaction_integrals, sif_from_integrals

    v = frac * mat.c_R
    smp = _exact_field_samples(mat, v, order)
    if not inertia:
        smp.vel = smp.vel_grad = smp.acc = None
    K = sif_from_integrals(interaction_integrals(Domain(np.zeros(2), 0.6, 0.24), smp, mat, v),
                           mat, v)
    return float(np.abs(np.asarray(K) / [1.0, 0.4] - 1).max())


def _materials():
    from skfem_efg import Elastic

    return (Elastic(E=200e9, nu=0.3, rho=7800.0, plane="strain"),
            Elastic(E=31.37e9, nu=0.2, rho=2400.0, plane="stress"))


def interaction_checks() -> Block:
    mats = _materials()
    fd = np.array([_fd_errors(m, f) for m in mats for f in (0.2, 0.6, 0.9)]).max(axis=0)
    will = max(_williams_error(m) for m in mats)
    fine = max(moving_field_sif_error(m, 0.7) for m in mats)
    coarse = max(moving_field_sif_error(m, 0.7, order=8) for m in mats)
    bare = min(moving_field_sif_error(m, 0.3, order=8, inertia=False) for m in mats)
    rows = [
        ("∇u, ∇(u_,1) of the moving fields against differences",
         f"{fd[:2].max():.0e}"),
        ("Hooke's law on ∇u against REFERENCES §6's closed-form stresses", f"{fd[2]:.0e}"),
        ("σ_ij,j = ρv²u_i,11 (differences)", f"{fd[3]:.0e}"),
        ("v = 10⁻³ c_s against Williams (O(v²/c²))", f"{will:.0e}"),
        ("exact moving fields (K_I = 1, K_II = 0.4, v = 0.7 c_R, rotated frame) → K, "
         "16² points per cell", f"{fine:.0e}"),
        ("the same, 8² points per cell (quadrature error)", f"{coarse:.0e}"),
        ("the same without the inertia terms, v = 0.3 c_R", f"{100 * bare:.1f} %"),
    ]
    return Block(rows, notes=[
        "Largest relative error over plane strain (steel) and plane stress (concrete); the "
        "fields at v = 0.2, 0.6, 0.9 c_R; K at 0.7 c_R, where the error is largest (the test "
        "also runs v = 0 and 0.3 c_R, errors below a tenth of it); the last row the smaller "
        "of the two."])


# -- Freund's suddenly loaded crack (fast: one run, ~6 s) --------------------

FREUND_AT = (1.6, 6.3, 10.9, 14.0, 20.0, 31.0, 40.0)  # c_d(t − t₀)/h shown
FREUND_D = (2.0, 3.0, 1.5)


def freund_errors() -> dict:
    """Freund's plate (121 × 41 nodes, h = 0.1): c_d(t − t₀)/h of the
    records, K_I/K_Freund − 1 for d = 2h, 3h, 1.5h, the valid window
    (c_d(t − t₀) ∈ [10h, H]) and the error maxima over it."""
    from skfem_efg.problems.freund import freund_plate

    r = freund_plate(h=0.1, d_factors=FREUND_D)
    keep = r["t"] <= r["window"] * (1 + 1e-9)  # c_d(t − t₀) ≤ H
    s = r["material"].c_d * r["t"][keep] / r["h"]
    with np.errstate(divide="ignore", invalid="ignore"):  # K_Freund = 0 before t₀
        err = r["KI"][keep] / r["K_freund"][keep, None] - 1
    win = s >= 10
    late = win & (s >= 16)
    return {"s": s, "err": err, "win": win,
            "max": np.abs(err[win]).max(axis=0), "argmax": s[win][np.abs(err[win]).argmax(axis=0)],
            "max_late": np.abs(err[late]).max(axis=0),
            "spread": float(np.abs(r["KI"][keep][win, 0] / r["KI"][keep][win, 1] - 1).max())}


def freund_table() -> Block:
    f = freund_errors()
    rows = []
    for at in FREUND_AT:  # the nearest record (the last one ≤ H for 40h)
        k = int(np.argmin(np.abs(f["s"] - at)))
        rows.append([f"{f['s'][k]:.1f}h", *(f"{100 * e:+.1f} %".replace("-", "−")
                                            for e in f["err"][k])])
    m, a = f["max"], f["argmax"]
    return Block(rows, notes=[
        f"Over the valid window after the front has passed ({f['s'][f['win']][0]:.1f}h … "
        f"{f['s'][f['win']][-1]:.1f}h) the error is at most {100 * m[0]:.1f} % for d = 2h "
        f"(at {a[0]:.1f}h), {100 * m[1]:.1f} % for 3h and {100 * m[2]:.1f} % for 1.5h "
        f"({100 * f['max_late'][2]:.1f} % from 16h on); d = 2h and 3h agree within "
        f"{100 * f['spread']:.1f} %."])


# -- the beam statically: K per kN of load (fast, ~1 s per model) ------------

BASES = (("diffraction", LINEAR), ("visibility", VISIBILITY), ("Fleming", {}))


def _static_solution(setup, dofs_x=None):
    """u of a static solve with the run's supports (and one x DOF), a
    uniform load-point displacement scaled to a 1 kN reaction."""
    m = setup.model
    K = m.stiffness()
    motions = {mo.name: mo for mo in setup.solver.motions}
    ld, sp = motions["load"].dofs, motions["supports"].dofs
    x = np.zeros(K.shape[0])
    x[ld] = -1.0
    fix_x = m.dofs(nodes=[int(np.argmin(m.mesh.p[0]))], components="x")
    u = m.solve(K, np.zeros(K.shape[0]), D=np.concatenate([ld, sp, fix_x]), x=x)
    return u * 1e3 / -(K @ u)[ld].sum()


def beam_static_k(gamma: float, notch: float | None = None, model_options=None,
                  d_factors=(1.5,)) -> dict:
    """K_I, K_II (Pa√m per kN) of the midspan and notch cracks of the
    seed's beam (74 × 25 nodes) under a static 1 kN at the load point, for
    J-domain half sides d = f·Δx."""
    from skfem_efg.fracture import stress_intensity
    from skfem_efg.problems import beam

    s = beam.build(gamma, notch=beam.NOTCH if notch is None else notch,
                   model_options=model_options)
    u = _static_solution(s)
    return {(c.name, f): stress_intensity(s.model, u, c, d=f * s.dx)
            for c in s.cracks for f in d_factors}


def uncracked_bottom_stress(nx: int = 296, ny: int = 100) -> float:
    """σ_xx (Pa) at the bottom of midspan of the uncracked beam, Q4 FE on
    nx × ny nodes, the same supports and 1 kN at the load point."""
    import skfem

    from skfem_efg import Model
    from skfem_efg.problems import beam

    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, beam.LENGTH, nx),
                                      np.linspace(0, beam.DEPTH, ny))
    m = Model(mesh, beam.CONCRETE)
    p, c = mesh.p, beam.LENGTH / 2
    top = np.nonzero(np.isclose(p[1], beam.DEPTH)
                     & (np.abs(p[0] - c) < 0.5 * beam.LOAD_WIDTH + 1e-9))[0]
    bottom = np.nonzero(np.isclose(p[1], 0.0))[0]
    sup = [bottom[np.argmin(np.abs(p[0, bottom] - (c + s * beam.SPAN / 2)))] for s in (-1, 1)]
    K = m.stiffness()
    ld = m.dofs(nodes=top, components="y")
    D = np.concatenate([ld, m.dofs(nodes=np.array(sup), components="y"),
                        m.dofs(nodes=[int(np.argmin(p[0]))], components="x")])
    x = np.zeros(K.shape[0])
    x[ld] = -1.0
    u = m.solve(K, np.zeros(K.shape[0]), D=D, x=x)
    u *= 1e3 / -(K @ u)[ld].sum()
    return float(m.stress(u, np.array([[c], [0.0]]))[0, 0])


def _k_cell(K, mode2=False):
    KI, KII = K
    return f"{KI / 1e6:.3f}, {KII / 1e6:.3f}" if mode2 else f"{KI / 1e6:.3f}"


def beam_static_table() -> Block:
    runs = {(b, g): beam_static_k(g, notch=0.5 * INCH, model_options=o,
                                  d_factors=(1.5, 1.0, 0.7, 0.5) if b == "Fleming" else (1.5,))
            for b, o in BASES for g in GAMMAS}
    deep = {g: beam_static_k(g, notch=0.75 * INCH, model_options=LINEAR) for g in GAMMAS}
    rows = [["midspan", b, *(_k_cell(runs[b, g]["midspan", 1.5]) for g in GAMMAS)]
            for b, _ in BASES]
    rows += [["notch ½ in (K_I, K_II)", b, *(_k_cell(runs[b, g]["notch", 1.5], True)
                                             for g in GAMMAS)] for b, _ in BASES]
    rows.append(["notch ¾ in (K_I, K_II)", "diffraction",
                 *(_k_cell(deep[g]["notch", 1.5], True) for g in GAMMAS)])
    sigma = uncracked_bottom_stress(148, 50)
    ref = 1.122 * sigma * np.sqrt(np.pi * 3 / 32 * INCH)
    fl = [v[0] for (name, _), v in runs["Fleming", 0.672].items() if name == "midspan"]
    mid = {b: np.array([runs[b, g]["midspan", 1.5][0] for g in GAMMAS]) / ref - 1
           for b, _ in BASES}
    def span(x):
        lo, hi = (f"{100 * v:+.0f}".replace("-", "−") for v in (x.min(), x.max()))
        return f"{lo} %" if lo == hi else f"{lo}…{hi} %"

    return Block(rows, notes=[
        f"MPa√m per kN of load-point reaction, J-domain d = 1.5Δx. The midspan crack "
        f"(a = 3/32 in) against 1.122σ√(πa) = {ref / 1e6:.3f} from the uncracked bottom "
        f"stress σ = {sigma / 1e6:.3f} MPa (Q4 FE, 148 × 50 nodes): diffraction "
        f"{span(mid['diffraction'])}, visibility {span(mid['visibility'])}, Fleming "
        f"{span(mid['Fleming'])}; Fleming's K_I over d = 1.5, 1.0, 0.7, 0.5Δx "
        f"(γ = 0.672): {min(fl) / 1e6:.3f}–{max(fl) / 1e6:.3f}."])
