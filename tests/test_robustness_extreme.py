"""Robustness, extreme cases: d_max range, 40 %-perturbed nodes, crack
tips on nodes and Gauss points, cracks along node rows, meeting cracks,
the stability limit with a 10⁴ contrast, 10⁶ steps and unit scaling
(issue 9, docs/robustness.md)."""

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import skfem
from conftest import grid

from skfem_efg import (
    Dirichlet,
    Elastic,
    EnergyHistory,
    Explicit,
    Load,
    Model,
    PointHistory,
    RampHold,
    Support,
)
from skfem_efg.fracture import stress_intensity
from skfem_efg.geometry import Crack
from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_model
from skfem_efg.solvers.explicit import BlowUpError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
from tables import robustness as robustness_tables  # noqa: E402

STRAIN = Elastic(1.0, 0.3, plane="strain")
G1, G2 = 0.0694318442029737, 0.3300094782075719  # 4-point Gauss abscissae on [0, 1]


# --------------------------------------------------------------------- d_max
# Measured energy errors, Timoshenko beam, 24 × 6 cells, cubic-tensor weight:
# d_max 1.5: 0.061, 2: 0.021, 2.5: 0.0096, 3.5: 0.0060, 4.5: 0.0024,
# 5: 0.0025, 6: 0.0031; d_max 1 raises (a point sees 2 nodes).
@pytest.mark.parametrize("dmax, bound", [(1.5, 0.07), (2.0, 0.025), (2.5, 0.012), (3.5, 0.007),
                                         (4.5, 0.003), (5.0, 0.003), (6.0, 0.004)])
def test_dmax_range_works_and_warns_when_large(dmax, bound):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = solve_efg(24, 6, Cantilever(), dmax=dmax)
    assert r.energy_error < bound
    msgs = [str(x.message) for x in w if issubclass(x.category, UserWarning)]
    big = [s for s in msgs if "is large: a point sees about" in s]
    assert bool(big) == (dmax > 4.5), msgs
    if big:  # the beam is 7 nodes deep: 50 at d_max 5, 65 at 6
        n = int(big[0].split("sees about ")[1].split()[0])
        assert n == {5.0: 50, 6.0: 65}[dmax]


def test_dmax_too_small_is_a_clear_error():
    with pytest.raises(ValueError, match=r"sees 2 node\(s\).*Increase dmax \(now 1\)"):
        solve_efg(24, 6, Cantilever(), dmax=1.0)


# ------------------------------------------------------------ perturbed nodes
def linear(x):
    return np.array([1e-3 + 2e-3 * x[0] - 1e-3 * x[1], -2e-3 + 0.5e-3 * x[0] + 3e-3 * x[1]])


LAYOUTS = {"FE": None, "EFG": (None, None, None, None), "FE|EFG|FE": (1.0, 2.0, None, None),
           "island": (1.0, 2.0, 0.5, 1.5)}


def patch_error(layout, efg_gauss):
    m = grid(12, 8, L=3.0, H=2.0, perturb=0.4, seed=2)  # seed 2: every cell convex
    model = Model(m, Elastic(1.0, 0.3), efg=LAYOUTS[layout], fe_edges="boundary",
                  efg_gauss=efg_gauss)
    D = model.dofs(facets=m.boundary_facets())
    u = model.solve(model.stiffness(), np.zeros(model.N), D=D, x=linear(m.p).T.ravel())
    x = np.array(np.meshgrid(np.linspace(0.01, 2.99, 23),
                             np.linspace(0.01, 1.99, 17))).reshape(2, -1)
    return abs(model.displacement(u, x) - linear(x)).max() / 3e-3


# Measured 2026-12-17 at 40 % perturbation, 4×4 / 8×8 Gauss: FE 1.4e-15 /
# 1.4e-15; EFG 1.4e-3 / 8.1e-5; FE|EFG|FE 5.9e-4 / 3.4e-5; island 2.1e-4 / 1.2e-5.
PERTURBED = {"EFG": (1.4e-3, 8.1e-5), "FE|EFG|FE": (5.9e-4, 3.4e-5), "island": (2.1e-4, 1.2e-5)}


@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_patch_test_with_40_percent_perturbed_nodes(layout):
    """Q4 exact (round-off, held at 1e-12); EFG parts exact up to
    quadrature error (held at 1.5× the values above), which falls ≥ 15×
    from 4×4 to 8×8 Gauss points (the expected behaviour: MLS functions
    are rational, no finite rule is exact)."""
    e4 = patch_error(layout, 4)
    if layout == "FE":
        assert e4 < 1e-12
        return
    e8 = patch_error(layout, 8)
    ref4, ref8 = PERTURBED[layout]
    assert e4 < 1.5 * ref4 and e8 < 1.5 * ref8 and e8 < e4 / 15, (e4, e8)


def test_timoshenko_convergence_with_40_percent_perturbed_nodes():
    """Random 40 % perturbation (seeds giving convex cells): EFG energy
    error 0.0250 → 0.0132 from 12 × 3 to 24 × 6 cells (rate 0.92, linear
    basis: 1), within 2.5× the regular grid's 0.0116 → 0.0060 (measured
    2026-12-17; each held at 1.5×)."""
    pb = Cantilever()
    e = [solve_efg(nx, ny, pb, mesh=pb.mesh(nx, ny, perturb=0.4, seed=1)).energy_error
         for nx, ny in ((12, 3), (24, 6))]
    rate = np.log2(e[0] / e[1])
    assert 0.75 < rate < 1.3 and e[0] < 1.5 * 0.0250 and e[1] < 1.5 * 0.0132, e
    assert solve_efg(12, 3, pb).energy_error < 1.5 * 0.0116


def test_folded_cells_are_refused():
    """40 % random perturbation of 48 × 12 cells folds five cells: a clear
    error for FE and EFG alike (pure FE included: scikit-fem alone would
    solve on them)."""
    pb = Cantilever()
    m = pb.mesh(48, 12, perturb=0.4, seed=2)
    with pytest.raises(ValueError, match=r"cells \[72, 205, 309, 547, 548\].*not convex"):
        solve_model(48, 12, None, pb, mesh=m)
    with pytest.raises(ValueError, match="not convex"):
        solve_efg(48, 12, pb, mesh=m)


def alternating_mesh_error(nx, ny, **kw):
    """EFG energy error of the Timoshenko beam on a mesh whose interior
    nodes move by ±0.4 h in x, alternating node by node (trapezoidal cells
    with 0.2h and 1.8h edges)."""
    pb = Cantilever()
    m = pb.mesh(nx, ny)
    p = m.p.copy()
    i = np.rint(p[0] / (pb.L / nx)).astype(int)
    j = np.rint((p[1] + pb.D / 2) / (pb.D / ny)).astype(int)
    inner = np.setdiff1d(np.arange(m.nvertices), m.boundary_nodes())
    p[0, inner] += 0.4 * pb.L / nx * (-1.0) ** (i[inner] + j[inner])
    mesh = skfem.MeshQuad(p, m.t).with_boundaries({
        "left": lambda x: np.isclose(x[0], 0.0), "right": lambda x: np.isclose(x[0], pb.L)})
    return solve_efg(nx, ny, pb, mesh=mesh, **kw).energy_error


@pytest.mark.slow
def test_alternating_trapezoids_integrate_badly():
    """docs/robustness.md (integration on distorted background cells is not
    reliable; about 10 s). Measured 2026-12-17: EFG energy errors 0.037, 0.034, 0.17 at
    12 × 3, 24 × 6, 48 × 12 (no convergence), 0.116 with 6×6 Gauss points
    and 0.066 with d_max 5 at 48 × 12; each held between 1/1.5 and 1.5×."""
    got = [alternating_mesh_error(12, 3), alternating_mesh_error(24, 6),
           alternating_mesh_error(48, 12), alternating_mesh_error(48, 12, intorder=11)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # d_max 5 is large: a warning
        got.append(alternating_mesh_error(48, 12, dmax=5.0))
    for g, w in zip(got, (0.0367, 0.0338, 0.170, 0.116, 0.0656)):
        assert w / 1.5 < g < 1.5 * w, got


# --------------------------------------------------------------------- cracks
def williams_patch(n=20, shift=(0.0, 0.0), angle=0.0):
    """Williams field (K_I = 1, K_II = 0.5) imposed on the boundary of an
    (n+1)²-node square [-1, 1]² shifted by ``shift`` cell sizes; a crack
    from the boundary to the tip at the origin, at ``angle``. Returns
    (K_I − 1, K_II/0.5 − 1) for d = 3h and 6h, and the max displacement
    error relative to max |u| at r > 0.3 (away from the tip): the
    computation docs/robustness.md's table robustness-crack-positions is
    written from."""
    return robustness_tables.tip_patch(n=n, shift=shift, angle=angle)


# (K_I − 1, K_II/K_II − 1) at d = 3h | 6h and the displacement error at
# r > 0.3, measured 2026-12-17 (docs/robustness.md, robustness-crack-positions):
#   generic (n = 21, tip in a cell):    (+2.4 %, +1.9 %) | (+1.7 %, +1.4 %)  1.3 %
#   tip on a node, crack on a node row: (+2.1 %, +1.5 %) | (+1.8 %, +1.6 %)  1.6 %
#   tip on a node, crack on a diagonal: (+1.7 %, −3.4 %) | (+1.8 %, −1.2 %)  2.2 %
#   tip on a node, 30°:                 (+2.2 %, +3.6 %) | (+1.7 %, +2.1 %)  1.3 %
#   tip on a Gauss point, 30°:          (+2.3 %, +3.1 %) | (+1.8 %, +2.0 %)  1.4 %
#   tip on a Gauss point, 20°:          (+2.4 %, +2.6 %) | (+1.9 %, +2.0 %)  1.5 %
#   tip on a Gauss point, crack along a Gauss-point row:
#                                       (+1.9 %, +1.3 %) | (+1.6 %, +1.2 %)  1.4 %
# The last two rest on diffraction paths to a tip not being tested against the
# tip's own segment (geometry.crack_diffraction); the tip-on-node rows on the
# fan of a cell with the tip on its boundary covering the whole cell
# (bases.cutcells). Each is held at 1.5× (largest |K| error at 3h, at 6h,
# displacement error).
CRACK_CASES = {
    "generic": (dict(n=21), 0.024, 0.017, 0.013),
    "tip on node, crack on node row": (dict(), 0.021, 0.018, 0.016),
    "tip on node, crack on diagonal": (dict(angle=np.pi / 4), 0.034, 0.018, 0.022),
    "tip on node, 30 deg": (dict(angle=np.pi / 6), 0.036, 0.021, 0.013),
    "tip on Gauss point, 30 deg": (dict(shift=(-G2, -G1), angle=np.pi / 6), 0.031, 0.020,
                                   0.014),
    "tip on Gauss point, 20 deg": (dict(shift=(-G2, -G2), angle=np.radians(20)), 0.026, 0.020,
                                   0.015),
    "tip on Gauss point, crack on Gauss row": (dict(shift=(-G2, -G2)), 0.019, 0.016, 0.014),
}


@pytest.mark.parametrize("case", list(CRACK_CASES))
def test_crack_tip_on_nodes_and_gauss_points(case):
    """Degenerate tip and crack positions are decided by fixed rules
    (geometry.py): finite solution, K and the displacement within 1.5× the
    errors measured on 2026-12-17 (table above); the crack reaches the
    boundary in every case (an edge crack)."""
    kw, near, far, disp = CRACK_CASES[case]
    K, eu = williams_patch(**kw)
    assert np.all(abs(K[0]) < 1.5 * near) and np.all(abs(K[1]) < 1.5 * far), K
    assert eu < 1.5 * disp, eu


@pytest.mark.parametrize("offset", [1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1])
def test_crack_just_off_a_node_row(offset):
    """Crack ``offset`` h above a node row, tip mid-cell: diffraction paths
    to the tip are not tested against the tip's own segment (where
    round-off at u = 1 would decide). Measured 2026-12-17 over the offsets:
    K_I +1.8 … +2.0 % (d = 3h), +1.6 … +1.7 % (6h), K_II +3.2 … +3.3 %,
    +1.5 … +1.6 %, displacement error 1.3 %; held at 1.5×."""
    K, eu = williams_patch(shift=(-0.5, -offset))
    assert np.all(abs(K[0]) < 1.5 * np.array([0.020, 0.033])), K
    assert np.all(abs(K[1]) < 1.5 * np.array([0.017, 0.016])) and eu < 1.5 * 0.013, (K, eu)


def test_tip_on_a_gauss_point_is_stable_under_round_off():
    """Tip exactly on a Gauss point (and on the line node–tip–Gauss point):
    K moves smoothly with a shift of the grid, no jump. Measured 2026-12-17:
    2.7e-14, 2.0e-11, 2.0e-8 under shifts of 1e-12, 1e-9, 1e-6 h (before
    the round-off rule K_I swung by 14 % under 1e-12 h); held at 1.5× (the
    first at 1e-12: round-off)."""
    ref, _ = williams_patch(shift=(-G2, -G2), angle=np.radians(20))
    for eps, moved in ((1e-12, 1e-12 / 1.5), (1e-9, 2.0e-11), (1e-6, 2.0e-8)):
        K, _ = williams_patch(shift=(-G2 + eps, -G2 + eps), angle=np.radians(20))
        assert abs(K - ref).max() < 1.5 * moved, (eps, K, ref)
    assert np.all(abs(ref) < 0.03)


def test_a_tip_on_the_boundary_is_refused_and_the_mouth_is_open():
    """A crack whose 'tip' lies on the boundary (tips="both" for an edge
    crack) is refused, naming the tip: diffraction joins the faces round
    such a tip, which closed the mouth (the opening there was 1.2e-8 of
    the 7.8 of tips="end", and K_I at the real tip 61 % low). With
    tips="end" the mouth opens and K at the end tip is positive; asking
    for K at the mouth is a clear error; a crack beyond the boundary is
    refused."""
    m = grid(12, 12, L=2.0, H=2.0)
    with pytest.raises(ValueError, match=r"its start tip at \(0, 1\) lies on the body's "
                                         r"boundary .* give tips='end'"):
        Model(m, STRAIN, efg=(None, None, None, None),
              cracks=[Crack(np.array([[0.0, 1.0], [0.8, 1.0]]), tips="both")])
    c = Crack(np.array([[0.0, 1.0], [0.8, 1.0]]), tips="end")
    model = Model(m, STRAIN, efg=(None, None, None, None), cracks=[c])
    u = model.solve(model.stiffness(), model.traction(lambda x: np.isclose(x[1], 2.0),
                                                      (0.0, 1e-3)),
                    bcs=[Dirichlet(model.efg_boundary(lambda x: np.isclose(x[1], 0.0)),
                                   lambda x: 0 * x)])
    assert np.all(np.isfinite(u))
    d = model.displacement(u, np.array([[1e-9, 1e-9], [1.0 + 1e-9, 1.0 - 1e-9]]))
    assert d[1, 0] - d[1, 1] > 0.3 * abs(d).max()  # the mouth opens
    KI, _ = stress_intensity(model, u, c, "end", d=0.5)
    assert np.isfinite(KI) and KI > 0
    with pytest.raises(ValueError, match="has no tip at its start"):
        stress_intensity(model, u, c, "start", d=0.5)
    with pytest.raises(ValueError, match="leaves the body"):
        Model(m, STRAIN, efg=(None, None, None, None),
              cracks=[Crack(np.array([[-0.1, 1.0], [0.8, 1.0]]))])


@pytest.mark.parametrize("b", [
    [[0.5, 0.5], [0.5, 1.0]],  # T: ends on crack a
    [[0.8, 1.0], [1.2, 1.4]],  # kink: shares a's end point
    [[0.5, 0.5], [0.5, 1.5]],  # X: crosses a
    [[0.4, 1.0], [1.2, 1.0]],  # collinear overlap
], ids=["T", "shared end", "X", "collinear"])
def test_two_cracks_meeting_is_a_clear_error(b):
    """Branched or crossing cracks are not modelled: ValueError naming both."""
    m = grid(12, 12, L=2.0, H=2.0)
    a = Crack(np.array([[0.2, 1.0], [0.8, 1.0]]), name="a")
    with pytest.raises(ValueError, match="cracks 'a' and 'b' overlap"):
        Model(m, STRAIN, efg=(None, None, None, None),
              cracks=[a, Crack(np.array(b, dtype=float), name="b")])


def test_two_cracks_almost_meeting_are_handled():
    """A 1e-6 gap between two cracks is geometry, not an error: finite."""
    m = grid(12, 12, L=2.0, H=2.0)
    a = Crack(np.array([[0.2, 1.0], [0.8, 1.0]]), name="a")
    b = Crack(np.array([[0.5, 0.5], [0.5, 1.0 - 1e-6]]), name="b")
    model = Model(m, STRAIN, efg=(None, None, None, None), cracks=[a, b])
    u = model.solve(model.stiffness(), model.traction(lambda x: np.isclose(x[1], 2.0),
                                                      (0.0, 1e-3)),
                    bcs=[Dirichlet(model.efg_boundary(lambda x: np.isclose(x[1], 0.0)),
                                   lambda x: 0 * x)])
    assert np.all(np.isfinite(u))


# ------------------------------------------------------------ stability limit
@pytest.fixture
def one_thread():
    """Tiny models step 100× faster on one numba thread on a loaded machine
    (measured 26 µs against 3.6 ms per step for 54 DOFs at load 6 on 2 cores)."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


def contrast_model():
    """12 × 8 cells, an EFG island, E₂/E₁ = 10⁴ across it (parallel layers)."""
    m = grid(12, 8, L=3.0, H=2.0)
    soft, hard = Elastic(1.0, 0.3, 1.0), Elastic(1e4, 0.3, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # materials meet inside the island
        model = Model(m, [(soft, lambda c: c[1] < 1.0), (hard, lambda c: c[1] >= 1.0)],
                      efg=(1.0, 2.0, 0.5, 1.5))
    clamp = model.dofs(nodes=np.nonzero(np.isclose(m.p[0], 0.0))[0])
    return model, clamp


def test_stability_limit_with_a_stiffness_contrast(one_thread):
    """The 0.99 / 1.01 limit test of tests/test_explicit.py on a 10⁴
    contrast (ω_max set by the stiff layer), started from a bent state that
    excites every mode: 0.99 runs 5000 steps with bounded energy (the
    step-velocity energy of the top mode oscillates: min 0.936 E₀, max
    E₀, last/first-tenth means 0.994), 1.01 is refused, and forced it blows
    up (BlowUpError at step 100)."""
    model, clamp = contrast_model()
    K, m = model.stiffness(), model.mass()
    s = Explicit(K, m, motions=[Support(clamp)])
    u0 = np.zeros(model.N)
    u0[1::2] = 1e-3 * model.mesh.p[0] ** 2  # bent: every mode excited
    u0[clamp] = 0.0
    ok = Explicit(K, m, dt=0.99 * s.dt_limit, motions=[Support(clamp)], energy_every=50,
                  omega_max=s.omega_max)
    res = ok.run(steps=5000, state=ok.initial_state(u0=u0), recorders=[EnergyHistory(50)])
    e = res.histories["energy"]
    total = (e["kinetic"] + e["strain"]) / (e["kinetic"][0] + e["strain"][0])
    assert np.all(np.isfinite(res.state.u))
    assert 0.936 / 1.5 < total.min() and total.max() < 1.0 + 1e-9
    assert 1 - total.min() < 1.5 * 0.064  # measured 2026-12-17: min 0.936 E₀
    assert abs(total[-10:].mean() / total[:10].mean() - 1) < 1.5 * 0.006  # measured 0.994
    with pytest.raises(ValueError, match="exceeds the stability limit"):
        Explicit(K, m, dt=1.01 * s.dt_limit, motions=[Support(clamp)])
    with pytest.warns(UserWarning, match="exceeds"):
        bad = Explicit(K, m, dt=1.01 * s.dt_limit, motions=[Support(clamp)], force=True)
    with pytest.raises(BlowUpError):
        bad.run(steps=50_000, state=bad.initial_state(u0=u0))


@pytest.mark.slow
def test_a_million_steps_with_bounded_energy_drift(one_thread):
    """10⁶ central-difference steps (β₁ = 0.5) of a tiny hybrid cantilever
    released from a static deflection: energy oscillates within a bound
    and does not trend (measured: max |E − E₀| = 7.3e-4 E₀, last-tenth
    mean − first-tenth mean = 1.3e-5 E₀ on 2026-12-17, held at 1.37× and
    1.5×; 42 s on one thread)."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 4, 9), np.linspace(0, 1, 3))
    model = Model(m, Elastic(1.0, 0.3, 1.0), efg=(1.0, 3.0, None, None))
    clamp = model.dofs(facets=lambda x: np.isclose(x[0], 0))
    K = model.stiffness()
    u0 = model.solve(K, model.traction(lambda x: np.isclose(x[0], 4), (0.0, -1e-3)), D=clamp)
    s = Explicit.from_model(model, beta1=0.5, motions=[Support(clamp)], energy_every=1000)
    res = s.run(steps=1_000_000, state=s.initial_state(u0=u0),
                recorders=[EnergyHistory(every=1000)])
    e = res.histories["energy"]
    total = e["kinetic"] + e["strain"]
    drift = abs(total - total[0]).max() / total[0]
    tenth = total.size // 10
    trend = abs(total[-tenth:].mean() - total[:tenth].mean()) / total[0]
    assert drift < 1e-3 and trend < 1.5 * 1.3e-5, (drift, trend)


# ------------------------------------------------------------------- units
def units_model(scale_m, scale_pa, scale_kg):
    """The same hybrid plate in units where 1 m = scale_m, 1 Pa = scale_pa,
    1 kg = scale_kg (seconds throughout): m–Pa–kg (1, 1, 1) or
    mm–MPa–tonne (1e3, 1e-6, 1e-3)."""
    rho = 7850.0 * scale_kg / scale_m**3
    steel = Elastic(210e9 * scale_pa, 0.3, rho, plane="strain")
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 0.3, 13) * scale_m,
                                   np.linspace(0, 0.1, 5) * scale_m)
    model = Model(m, steel, efg=(0.1 * scale_m, 0.2 * scale_m, None, None))
    clamp = model.dofs(facets=lambda x: np.isclose(x[0], 0.0))
    t = 1e6 * scale_pa  # 1 MPa shear on the free end
    f = model.traction(lambda x: np.isclose(x[0], 0.3 * scale_m), (0.0, -t))
    return model, clamp, f


def test_units_mm_mpa_give_the_same_results_static_and_dynamic(one_thread):
    """m–Pa–kg against mm–MPa–t (hybrid FE|EFG|FE plate, steel): static u
    (×1e3) and σ (×1e-6) agree to round-off (measured 2026-12-17:
    1.2e-13 / 1.7e-13), the stable limits agree (measured 2e-16) and an
    explicit run with the same Δt gives u(t) ×1e3 (measured 1.5e-14); held
    at 1e-12 (round-off, machine-dependent)."""
    res = {}
    for key, sc in (("SI", (1.0, 1.0, 1.0)), ("mm", (1e3, 1e-6, 1e-3))):
        model, clamp, f = units_model(*sc)
        K = model.stiffness()
        u = model.solve(K, f, D=clamp)
        x = np.array([[0.15, 0.25], [0.05, 0.02]]) * sc[0]
        sig = model.stress(u, x)
        s = Explicit.from_model(model, motions=[Support(clamp)], loads=[Load(f, RampHold(2e-5))])
        res[key] = (model.displacement(u, x) / sc[0], sig / sc[1], s, model, x)
    (u1, s1, d1, _, _), (u2, s2, d2, _, _) = res["SI"], res["mm"]
    assert abs(u2 - u1).max() < 1e-12 * abs(u1).max()
    assert abs(s2 - s1).max() < 1e-12 * abs(s1).max()
    assert d2.dt_limit == pytest.approx(d1.dt_limit, rel=1e-12)
    dt = 0.9 * min(d1.dt_limit, d2.dt_limit)
    hist = []
    for (_, _, d, model, x), sc in ((res["SI"], 1.0), (res["mm"], 1e3)):
        run = Explicit(d.K, d.m, dt=dt, motions=d.motions, loads=d.loads)
        out = run.run(steps=400, recorders=[PointHistory(model, x, ("u",), every=10)])
        hist.append(out.histories["points"]["u"] / sc)
    assert abs(hist[1] - hist[0]).max() < 1e-12 * abs(hist[0]).max()


def test_a_blow_up_never_reaches_a_checkpoint(tmp_path, one_thread):
    """Forced Δt = 1.5 × the limit, finiteness checked every 1000 steps but
    checkpoints every 7: the run stops at the first non-finite checkpoint
    step and the file holds the last finite state (a NaN state is never
    written, so never resumed)."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 4, 9), np.linspace(0, 1, 3))
    model = Model(m, Elastic(1.0, 0.3, 1.0))
    clamp = model.dofs(facets=lambda x: np.isclose(x[0], 0))
    K, mass = model.stiffness(), model.mass()
    u0 = model.solve(K, model.traction(lambda x: np.isclose(x[0], 4), (0.0, -1e-3)), D=clamp)
    lim = Explicit(K, mass, motions=[Support(clamp)]).dt_limit
    with pytest.warns(UserWarning, match="exceeds"):
        bad = Explicit(K, mass, dt=1.5 * lim, motions=[Support(clamp)], force=True,
                       check_every=1000, energy_every=1000)
    path = tmp_path / "run.npz"
    with pytest.raises(BlowUpError) as info:
        bad.run(steps=20_000, state=bad.initial_state(u0=u0), checkpoint=path,
                checkpoint_every=7)
    assert info.value.step % 7 == 0 and info.value.step < 1000
    with np.load(path) as z:
        assert all(np.all(np.isfinite(z[k])) for k in ("u", "v", "a"))
