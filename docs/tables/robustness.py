"""docs/robustness.md: locking against ν, the layered block, the steel bar,
crack-tip positions on the Williams patch, the memory estimate against
measured peaks.

The measurement functions here are also what the tests of
tests/test_robustness_numbers.py call, so a documented number and the test
holding it come from one computation.
"""

from __future__ import annotations

import warnings

import numpy as np

from tables import Block, Table

NUS = (0.3, 0.49, 0.499, 0.4999)


# ------------------------------------------------------------------ locking
def l2_error(basis, u, problem) -> float:
    """Relative L² displacement error on a basis's own quadrature."""
    uh = np.asarray(basis.interpolate(u))
    ue = problem.displacement(np.asarray(basis.global_coordinates()))
    return float(np.sqrt(np.einsum("igq,gq->", (uh - ue) ** 2, basis.dx)
                         / np.einsum("igq,gq->", ue**2, basis.dx)))


def locking_errors(nx: int, nu: float) -> dict:
    """Plane-strain Timoshenko beam, nx × nx/4 cells: (tip error, L² error)
    of Q4 full 2×2, Q4 selective and linear EFG (d_max 3.5), and EFG's
    energy error."""
    import skfem

    from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_model

    ny = nx // 4
    pb = Cantilever(nu=nu, plane="strain")
    out = {}
    for key, integration in (("full", "full"), ("selective", "selective")):
        r = solve_model(nx, ny, None, pb, fe_integration=integration)
        eb = skfem.Basis(r.basis.mesh, r.basis.fe.elem, intorder=7)
        out[key] = (r.tip_error, l2_error(eb, r.u, pb))
    r = solve_efg(nx, ny, pb)
    out["efg"] = (r.tip_error, l2_error(r.basis, r.u, pb))
    out["efg_energy"] = r.energy_error
    return out


def g2(v: float) -> str:
    """Two significant digits, exponent form outside [1e-3, 1e4) ("1.1e-4")."""
    if 1e-3 <= abs(v) < 1e4:
        return f"{v:.2g}"
    m, e = f"{v:.1e}".split("e")
    return f"{m}e{int(e)}"


def _pair(t, fmt=None):
    if fmt is None:
        return f"{g2(t[0])} / {g2(t[1])}"
    return f"{t[0]:{fmt}} / {t[1]:{fmt}}"


def _span2(v):
    a, b = f"{min(v):.2f}", f"{max(v):.2f}"
    return a if a == b else f"{a}–{b}"


def locking() -> Block:
    coarse = {nu: locking_errors(24, nu) for nu in NUS}
    fine = {nu: locking_errors(48, nu) for nu in NUS}
    rows = [(f"{nu}", _pair(c["full"], ".3g"), _pair(c["selective"], ".2g"),
             _pair(c["efg"])) for nu, c in coarse.items()]

    def tips(key):
        return ", ".join(g2(fine[nu][key][0]) for nu in NUS)

    rate = [np.log2(coarse[nu]["selective"][0] / fine[nu]["selective"][0]) for nu in NUS]
    rate_l2 = [np.log2(coarse[nu]["selective"][1] / fine[nu]["selective"][1]) for nu in NUS]
    full = coarse[0.499]["full"][0], fine[0.499]["full"][0]
    efg = [coarse[nu]["efg"][0] for nu in NUS]
    energy = [coarse[nu]["efg_energy"] for nu in NUS]
    return Block(rows, notes=[
        f"At 48 × 12 cells, tip errors for ν = {', '.join(str(n) for n in NUS)}: "
        f"Q4 full {tips('full')}; selective {tips('selective')}; EFG {tips('efg')}. "
        f"Selective integration converges from 24 × 6 to 48 × 12 at rate "
        f"{_span2(rate)} (tip) and {_span2(rate_l2)} (L²) for every ν; "
        f"full Q4 at ν = 0.499 is {100 * full[0]:.0f} % too stiff, "
        f"{100 * full[1]:.0f} % at twice the resolution; linear EFG's tip error grows "
        f"×{efg[-1] / efg[0]:.0f} from ν = 0.3 to 0.4999 (energy error "
        f"{energy[0]:.2g} → {energy[-1]:.2g})."])


# ------------------------------------------------------------ layered block
def bimaterial(ratio, layers, split, efg_gauss=4, n=(12, 8)):
    """Max relative displacement error of a 3 × 2 layered block with an EFG
    island (1, 2) × (0.5, 1.5), its exact solution on the whole boundary,
    and the "materials meet" warnings. "parallel": layers y < split /
    y > split, u = (εx, −νεy), ν = 0.3; "series": x < split / x > split,
    ν = 0, uniform σ_xx, u_x piecewise linear with a kink at x = split."""
    import skfem

    from skfem_efg import Elastic, Model

    L, H = 3.0, 2.0
    m = skfem.MeshQuad.init_tensor(np.linspace(0, L, n[0] + 1), np.linspace(0, H, n[1] + 1))
    nu = 0.3 if layers == "parallel" else 0.0
    soft, hard = Elastic(1.0, nu), Elastic(ratio, nu)
    k = 1 if layers == "parallel" else 0
    s = 1e-3

    def exact(x):
        if layers == "parallel":
            return np.array([s * x[0], -nu * s * x[1]])
        return np.array([np.where(x[0] < split, s * x[0], s * split + s * (x[0] - split) / ratio),
                         0 * x[0]])

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        model = Model(m, [(soft, lambda c: c[k] < split), (hard, lambda c: c[k] >= split)],
                      efg=(1.0, 2.0, 0.5, 1.5), fe_edges="boundary", efg_gauss=efg_gauss)
    D = model.dofs(facets=m.boundary_facets())
    u = model.solve(model.stiffness(), np.zeros(model.N), D=D, x=exact(m.p).T.ravel())
    x = np.array(np.meshgrid(np.linspace(0.01, L - 0.01, 31),
                             np.linspace(0.01, H - 0.01, 21))).reshape(2, -1)
    err = abs(model.displacement(u, x) - exact(x)).max() / abs(exact(x)).max()
    return float(err), [str(v.message) for v in w if "materials meet" in str(v.message)]


def layered_block() -> Block:
    def e(*a, **k):
        return bimaterial(*a, **k)[0]

    par1, par4, par8 = (e(1.0, "parallel", 1.0), e(1e4, "parallel", 1.0),
                        e(1e4, "parallel", 1.0, efg_gauss=8))
    s12, s24 = e(1e4, "series", 1.0), e(1e4, "series", 1.0, n=(24, 16))
    rows = [
        ("series (σ_xx uniform, ν = 0), jump on the FE–interface edge",
         f"{g2(e(1e4, 'series', 0.75))} (exact)"),
        ("parallel (u linear), jump through FE, interface and EFG cells, 4×4 Gauss",
         f"{g2(par4)} ({g2(par1)} at contrast 1)"),
        ("same, 8×8 Gauss", f"{g2(par8)}"),
        ("series, kink between interface and EFG cells, 12 × 8", f"{s12:.2g}"),
        ("same, 24 × 16", f"{s24:.2g} (rate {np.log2(s12 / s24):.1f})"),
        ("same at contrast 10", f"{e(10.0, 'series', 1.0):.2g}"),
    ]
    return Block(rows, notes=[
        f"The contrast's own effect on an exact linear field is the EFG quadrature "
        f"error, amplified ×{par4 / par1:.0f} at 10⁴."])


# ---------------------------------------------------------------- steel bar
CONCRETE_BAR = (30e9, 0.2, 2400.0, "concrete")
STEEL_BAR = (210e9, 0.3, 7850.0, "steel")


def shear_wall_mesh():
    """600 × 400 mm at 62 × 42 nodes (REFERENCES §9), the node lines nearest
    x = 150, 450 mm and y = 390 mm moved onto them so the bar is exactly
    300 × 10 mm."""
    import skfem

    x, y = np.linspace(0.0, 0.6, 62), np.linspace(0.0, 0.4, 42)
    for v in (0.15, 0.45):
        x[np.argmin(abs(x - v))] = v
    y[np.argmin(abs(y - 0.39))] = 0.39
    return skfem.MeshQuad.init_tensor(x, y)


def bar(c):
    """The steel bar's cells (by centroid)."""
    return (c[0] > 0.15) & (c[0] < 0.45) & (c[1] > 0.39)


def steel_bar_problem(efg, with_bar=True):
    """The wall with (or without) the bar, top pressure 250 MPa over 40 mm
    at the centre, vertical supports over 50 mm at both bottom ends (one x
    fixed): model, K, f, the loaded facets, the supported nodes, the fixed
    DOFs and the solution."""
    from skfem_efg import Elastic, Model

    concrete = Elastic(*CONCRETE_BAR[:3], name=CONCRETE_BAR[3])
    steel = Elastic(*STEEL_BAR[:3], name=STEEL_BAR[3])
    m = shear_wall_mesh()
    materials = [(steel, bar), (concrete, lambda c: ~bar(c))] if with_bar else concrete
    model = Model(m, materials, efg=efg)
    K = model.stiffness()
    top = m.facets_satisfying(lambda x: np.isclose(x[1], 0.4) & (abs(x[0] - 0.3) < 0.02 + 1e-9))
    f = model.pressure(top, 250e6)
    sup = np.nonzero(np.isclose(m.p[1], 0.0) & ((m.p[0] < 0.05 + 1e-9)
                                                 | (m.p[0] > 0.55 - 1e-9)))[0]
    D = np.concatenate([model.dofs(nodes=sup, components="y"), [2 * sup[0]]])
    return model, K, f, top, sup, D, model.solve(K, f, D=D)


def steel_bar(efg, with_bar=True) -> dict:
    """:func:`steel_bar_problem`: reaction − load and residual (relative),
    max deflection [m], 1-norm condition estimate of the condensed
    stiffness."""
    from scipy.sparse.linalg import LinearOperator, onenormest, splu

    model, K, f, _, sup, D, u = steel_bar_problem(efg, with_bar)
    r = K @ u - f
    load = f[1::2].sum()
    free = np.setdiff1d(np.arange(model.N), D)
    Kf = K[free][:, free].tocsc()
    lu = splu(Kf)
    inv = LinearOperator(Kf.shape, matvec=lu.solve, rmatvec=lambda x: lu.solve(x, trans="T"))
    state = np.random.get_state()  # noqa: NPY002 - onenormest draws from the legacy RNG
    np.random.seed(0)  # noqa: NPY002 - its random start vectors: the same every run
    cond = float(onenormest(Kf) * onenormest(inv))
    np.random.set_state(state)  # noqa: NPY002
    return {"reaction": abs(r[2 * sup + 1].sum() + load) / abs(load),
            "residual": np.linalg.norm(r[free]) / np.linalg.norm(f),
            "deflection": float(-u[1::2].min()), "cond": cond}


HYBRID = (0.1, 0.5, 0.0, 0.3)  # EFG cells below the bar; the bar stays in FE cells


def steel_bar_table() -> Block:
    rows, conds, plains = [], [], []
    for label, efg in (("pure FE", None), ("EFG below the bar", HYBRID)):
        s, plain = steel_bar(efg), steel_bar(efg, with_bar=False)
        conds.append(s["cond"])
        plains.append(plain["cond"])
        rows.append((label, g2(s["reaction"]), g2(s["residual"]),
                     f"{1e3 * s['deflection']:.4f} mm",
                     f"{g2(s['cond'])} ({g2(plain['cond'])} without the bar)"))
    return Block(rows, notes=[
        f"The EFG part, not the steel, dominates the conditioning: the EFG cells raise "
        f"it ×{g2(conds[1] / conds[0])} over pure FE, the bar only ×{conds[0] / plains[0]:.1f} "
        f"(FE) and ×{conds[1] / plains[1]:.1f} (with EFG); the direct solve is still "
        "accurate to round-off."])


# ----------------------------------------------------------- crack positions
G1, G2 = 0.0694318442029737, 0.3300094782075719  # 4-point Gauss abscissae on [0, 1]


def tip_patch(n=20, shift=(0.0, 0.0), angle=0.0):
    """Williams field (K_I = 1, K_II = 0.5, plane strain, ν = 0.3) imposed on
    the boundary of an (n+1)²-node square [-1, 1]² shifted by ``shift``
    cell sizes, a crack from the boundary to the tip at the origin at
    ``angle``, linear basis, d_max 3.5, diffraction. Returns the K errors
    [[K_I, K_II] at d = 3h, [K_I, K_II] at 6h] and the max displacement
    error relative to max |u| at r > 0.3."""
    import skfem

    from skfem_efg import Dirichlet, Elastic, Model
    from skfem_efg.fracture import stress_intensity
    from skfem_efg.fracture.fields import williams_displacement
    from skfem_efg.geometry import Crack

    mat = Elastic(1.0, 0.3, plane="strain")
    h = 2.0 / n
    x = np.linspace(-1, 1, n + 1) + shift[0] * h
    y = np.linspace(-1, 1, n + 1) + shift[1] * h
    m = skfem.MeshQuad.init_tensor(x, y)
    c, s = np.cos(angle), np.sin(angle)
    t = min(-x[0] / c, (-y[0] / s) if s > 0 else np.inf)
    crack = Crack(np.array([[-c * t, -s * t], [0.0, 0.0]]), tips="end")

    def exact(p):
        X, Y = c * p[0] + s * p[1], -s * p[0] + c * p[1]
        ul = williams_displacement(np.hypot(X, Y), np.arctan2(Y, X), 1.0, 0.5, mat.mu,
                                   mat.kappa)
        return np.array([c * ul[0] - s * ul[1], s * ul[0] + c * ul[1]])

    model = Model(m, mat, efg=(None, None, None, None), cracks=[crack], dmax=3.5)
    u = model.solve(model.stiffness(), np.zeros(model.N),
                    bcs=[Dirichlet(model.efg_boundary(m.boundary_facets()), exact)])
    K = np.array([stress_intensity(model, u, crack, d=f * h) for f in (3, 6)]) / [1.0, 0.5] - 1
    rng = np.random.default_rng(0)
    p = np.array([rng.uniform(x[0] + 0.01, x[-1] - 0.01, 1500),
                  rng.uniform(y[0] + 0.01, y[-1] - 0.01, 1500)])
    p = p[:, (abs(-s * p[0] + c * p[1]) > 1e-3) & (np.hypot(p[0], p[1]) > 0.3)]
    eu = abs(model.displacement(u, p) - exact(p)).max() / abs(exact(p)).max()
    return K, float(eu)


TIP_CASES = {
    "generic (tip inside a cell)": dict(n=21),
    "tip on a node, crack along a node row": dict(),
    "tip on a node, crack along a node diagonal": dict(angle=np.pi / 4),
    "tip on a node, 30°": dict(angle=np.pi / 6),
    "tip on a Gauss point, 30°": dict(shift=(-G2, -G1), angle=np.pi / 6),
    "tip on a Gauss point, 20°": dict(shift=(-G2, -G2), angle=np.radians(20)),
    "tip on a Gauss point, crack along a Gauss-point row": dict(shift=(-G2, -G2)),
}
OFFSETS = (1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1)


def _pct(v):
    return f"{100 * v:+.1f} %".replace("-", "−")


def _span(vals):
    a, b = _pct(min(vals)), _pct(max(vals))
    return a if a == b else f"{a[:-2]} … {b}"


def crack_positions() -> Block:
    rows, eus = [], []
    for label, kw in TIP_CASES.items():
        K, eu = tip_patch(**kw)
        eus.append(eu)
        rows.append((label, f"{_pct(K[0, 0])}, {_pct(K[0, 1])}",
                     f"{_pct(K[1, 0])}, {_pct(K[1, 1])}", f"{100 * eu:.1f} %"))
    off = [tip_patch(shift=(-0.5, -o)) for o in OFFSETS]
    eus += [eu for _, eu in off]
    rows.append(("crack 1e-4 … 0.1 h off a node row, tip mid-cell",
                 f"{_span([K[0, 0] for K, _ in off])}, {_span([K[0, 1] for K, _ in off])}",
                 f"{_span([K[1, 0] for K, _ in off])}, {_span([K[1, 1] for K, _ in off])}",
                 _span([eu for _, eu in off]).replace("+", "")))
    return Block(rows, notes=[
        f"The displacement error at r > 0.3 is {100 * min(eus):.1f}–{100 * max(eus):.1f} % "
        "in every case."])


# --------------------------------------------------------------- resources
EFG_ALL = {"efg": "all", "fe_edges": ["left"]}  # interface cells at the supported edge
#: (label, cells nx × ny, partition keys) of the static Timoshenko scene runs
RESOURCE_ROWS = [
    ("FE", (200, 50), {"efg": "none"}), ("FE", (400, 100), {"efg": "none"}),
    ("FE", (800, 200), {"efg": "none"}), ("FE", (300, 300), {"efg": "none"}),
    ("hybrid (EFG x ∈ [16, 32])", (96, 24), {}), ("hybrid", (192, 48), {}),
    ("hybrid", (384, 96), {}), ("hybrid, 6 × 6 Gauss", (192, 48), {"efg_gauss": 6}),
    ("EFG", (48, 12), EFG_ALL), ("EFG", (96, 24), EFG_ALL),
    ("EFG", (192, 48), EFG_ALL), ("EFG, 2 × 2 Gauss", (96, 24), {**EFG_ALL,
                                                                        "efg_gauss": 2}),
    ("EFG, d_max 2", (96, 24), {**EFG_ALL, "dmax": 2.0}),
]
#: the same without a solve (the scene's model and its stiffness, as an explicit run)
EXPLICIT_ROWS = [("FE", (400, 100), {"efg": "none"}), ("hybrid", (192, 48), {}),
                 ("EFG", (96, 24), EFG_ALL), ("EFG", (192, 48), EFG_ALL)]

_PEAK = """
import copy, json, resource, sys, tempfile
from skfem_efg.scenes.build import build
from skfem_efg.scenes.limits import memory
from skfem_efg.scenes.run import run_scene
from skfem_efg.scenes.schema import validate
scene = json.loads(sys.argv[1])
def run(sc):
    if sc["solver"]["type"] == "explicit":  # what an explicit run holds: model, stiffness
        build(validate(sc)).model.stiffness()
        return
    with tempfile.TemporaryDirectory() as tmp:
        run_scene(validate(sc), folder=tmp, echo=None, progress=False)
small = copy.deepcopy(scene)
small["geometry"].update(nx=8, ny=2)
run(small)  # imports, kernels, caches: the baseline
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
run(scene)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"measured": 1024.0 * (peak - base), "estimate": memory(validate(scene)).bytes}))
"""


def peak_memory(cells, partition, explicit=False) -> dict:
    """Peak-RSS increment [bytes] of a static Timoshenko scene run (build,
    stiffness, direct solve; with ``explicit`` the scene's model and its
    stiffness) in a fresh process, over the same run at 8 × 2 cells, and the
    scene's memory estimate."""
    import json
    import os
    import subprocess
    import sys

    from skfem_efg.scenes import builtin

    scene = builtin.scene("timoshenko")
    scene["geometry"].update(nx=cells[0], ny=cells[1])
    scene["partition"].update(partition)
    scene.pop("report", None)
    scene["output"] = {"folder": "out", "plots": False}
    if explicit:
        scene["materials"][0]["rho"] = 1.0
        scene["solver"] = {"type": "explicit", "dt": 1e-9, "t_end": 2e-9}
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run([sys.executable, "-c", _PEAK, json.dumps(scene)], env=env,
                         capture_output=True, text=True)
    if run.returncode:
        raise RuntimeError(f"peak_memory{cells, partition}: {run.stderr[-2000:]}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def resources_table() -> Block:
    rows = []
    for label, cells, part in RESOURCE_ROWS:
        r = peak_memory(cells, part)
        rows.append((label, f"{cells[0]} × {cells[1]}", f"{r['measured'] / 1e6:.0f} MB",
                     f"{r['estimate'] / 1e6:.0f} MB", f"{r['estimate'] / r['measured']:.2f}"))
    ratios = []
    for label, cells, part in EXPLICIT_ROWS:
        r = peak_memory(cells, part, explicit=True)
        ratios.append(f"{r['estimate'] / r['measured']:.2f} ({label} {cells[0]} × {cells[1]})")
    return Block(rows, timed_notes=[
        "Without a solve (the model and its stiffness, as in an explicit run), "
        "estimate / measured: "
        + ", ".join(ratios) + "."])


TABLES = [
    Table("robustness-locking", "docs/robustness.md",
          ("ν", "Q4, full 2×2", 'Q4, `fe_integration="selective"`', "linear EFG (d_max 3.5)"),
          locking, fast=True,
          what="plane-strain Timoshenko beam 24×6 (and 48×12): tip / L² error against ν"),
    Table("robustness-layered-block", "docs/robustness.md",
          ("layered block, exact solution on the boundary", "max displacement error"),
          layered_block, fast=True,
          what="E₂/E₁ = 10⁴ layered block with an EFG island: max displacement error"),
    Table("robustness-steel-bar", "docs/robustness.md",
          ("model", "reaction − load", "residual / ‖f‖", "max deflection", "cond₁(K_free)"),
          steel_bar_table, fast=True, timing_columns=(1, 2),  # round-off: machine-dependent
          what="the seed's shear wall with a steel bar: equilibrium, deflection, conditioning"),
    Table("robustness-crack-positions", "docs/robustness.md",
          ("case", "d = 3h (K_I, K_II)", "d = 6h (K_I, K_II)", "u error, r > 0.3"),
          crack_positions, fast=True,
          what="Williams patch 21² nodes, linear basis: K and u errors for degenerate tips"),
    Table("robustness-resources", "docs/robustness.md",
          ("model", "cells", "measured", "estimate", "ratio"),
          resources_table, fast=False, timing_columns=(2, 4),
          what="peak-RSS increment of Timoshenko scene runs against the memory estimate"),
]
