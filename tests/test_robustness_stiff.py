"""Robustness, stiff cases: volumetric locking and its remedy, a 10⁴
stiffness contrast, and the seed's steel bar in concrete (issue 9, docs/robustness.md)."""

import functools
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import skfem
from conftest import grid
from skfem.models.elasticity import linear_elasticity

from skfem_efg import Elastic, Model, selective_elasticity
from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_model
from skfem_efg.selective import one_point_basis

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
from tables import robustness as robustness_tables  # noqa: E402


@pytest.mark.parametrize("nu", [0.3, 0.499])
def test_plane_strain_cantilever_solution_is_exact(nu):
    """The plane-strain displacement's gradient equals D⁻¹σ (central
    differences, measured 1e-10 relative) and it satisfies the clamp
    u(0, 0) = 0."""
    pb = Cantilever(nu=nu, plane="strain")
    rng = np.random.default_rng(0)
    x = np.array([rng.uniform(0, pb.L, 20), rng.uniform(-pb.D / 2, pb.D / 2, 20)])
    h = 1e-4
    g = np.array([(pb.displacement(x + h * e[:, None]) - pb.displacement(x - h * e[:, None]))
                  / (2 * h) for e in np.eye(2)])  # g[k, i] = ∂u_i/∂x_k
    eps = np.array([g[0, 0], g[1, 1], g[1, 0] + g[0, 1]])
    assert abs(eps - pb.strain(x)).max() < 1e-8 * abs(pb.strain(x)).max()
    assert np.allclose(pb.displacement(np.zeros((2, 1))), 0.0)
    with pytest.raises(ValueError, match="plane"):
        Cantilever(plane="3d")


def l2_error(basis, u, problem):
    """Relative L² displacement error on a basis's own quadrature."""
    uh = np.asarray(basis.interpolate(u))
    ue = problem.displacement(np.asarray(basis.global_coordinates()))
    return float(np.sqrt(np.einsum("igq,gq->", (uh - ue) ** 2, basis.dx)
                         / np.einsum("igq,gq->", ue**2, basis.dx)))


def fe_errors(nu, integration, nx=24, ny=6):
    """(tip error, L² error) of Q4 on the plane-strain Timoshenko beam."""
    pb = Cantilever(nu=nu, plane="strain")
    r = solve_model(nx, ny, None, pb, fe_integration=integration)
    eb = skfem.Basis(r.basis.mesh, r.basis.fe.elem, intorder=7)
    return r.tip_error, l2_error(eb, r.u, pb)


def efg_errors(nu, nx=24, ny=6):
    pb = Cantilever(nu=nu, plane="strain")
    r = solve_efg(nx, ny, pb)
    return r.tip_error, l2_error(r.basis, r.u, pb), r.energy_error


# Measured 2026-12-17 on 24 × 6 cells, plane strain (tip-deflection error, L²
# error; docs/robustness.md, table robustness-locking):
#   ν       Q4 full          Q4 selective      linear EFG (d_max 3.5)
#   0.3     0.0151  0.0148   0.0015  0.0015    1.1e-4  1.2e-4
#   0.49    0.215   0.209    0.0059  0.0062    6.4e-4  6.4e-4
#   0.499   0.606   0.583    0.0062  0.0065    5.3e-3  5.2e-3
#   0.4999  0.744   0.714    0.0063  0.0065    4.9e-2  4.8e-2
# and at 48 × 12 (tip): full 0.0038, 0.069, 0.38, 0.69; selective 3.9e-4,
# 1.5e-3, 1.6e-3, 1.6e-3; EFG 3.0e-5, 2.1e-4, 2.0e-3, 1.9e-2.
LOCKING = {  # ν: (full tip, L²), (selective tip, L²), (EFG tip, L²) at 24 × 6
    0.3: ((0.0151, 0.0148), (0.0015, 0.0015), (1.1e-4, 1.2e-4)),
    0.49: ((0.215, 0.209), (0.0059, 0.0062), (6.4e-4, 6.4e-4)),
    0.499: ((0.606, 0.583), (0.0062, 0.0065), (5.3e-3, 5.2e-3)),
    0.4999: ((0.744, 0.714), (0.0063, 0.0065), (4.9e-2, 4.8e-2)),
}
LOCKING_48 = {0.3: (0.0038, 3.9e-4, 3.0e-5), 0.49: (0.069, 1.5e-3, 2.1e-4),
              0.499: (0.38, 1.6e-3, 2.0e-3), 0.4999: (0.69, 1.6e-3, 1.9e-2)}


@pytest.mark.parametrize("nu", list(LOCKING))
def test_q4_locks_and_selective_integration_does_not(nu):
    """Fully integrated Q4 locks as ν → 0.5; the λ term at one Gauss point
    keeps it at the ν = 0.3 level. Every error of the table above within
    1.5× its measured value (2026-12-17), the locking ones from below too."""
    full, sel = fe_errors(nu, "full"), fe_errors(nu, "selective")
    for got, ref in ((full, LOCKING[nu][0]), (sel, LOCKING[nu][1])):
        assert got[0] < 1.5 * ref[0] and got[1] < 1.5 * ref[1], (nu, got, ref)
    assert full[0] > LOCKING[nu][0][0] / 1.5  # it does lock
    if nu >= 0.49:
        assert full[0] > 30 * sel[0], (full, sel)


@pytest.mark.parametrize("nu", list(LOCKING))
def test_linear_efg_locks_mildly(nu):
    """Linear EFG (d_max 3.5, 7th-order Gauss) locks too but less: tip and
    L² errors within 1.5× the table above (measured 2026-12-17), energy
    error 0.0063 at ν = 0.3 and 0.23 at 0.4999 (×1.5); no selective rule
    is offered for EFG."""
    tip, l2, energy = efg_errors(nu)
    ref = LOCKING[nu][2]
    assert tip < 1.5 * ref[0] and l2 < 1.5 * ref[1], (tip, l2)
    if nu == 0.3:
        assert energy < 1.5 * 0.0063
    if nu == 0.4999:
        assert 0.23 / 1.5 < energy < 1.5 * 0.23
        assert tip > 100 * efg_errors(0.3)[0]  # it does lock (measured ×427)


@pytest.mark.parametrize("nu", list(LOCKING))
def test_selective_integration_converges_at_second_order_for_every_nu(nu):
    """docs/robustness.md: selective Q4 converges at O(h²) for every ν.
    Measured 2026-12-17 from 24 × 6 to 48 × 12: rate 1.99 (tip) and
    1.99–2.00 (L²) at ν = 0.3 … 0.4999, against ≈ 1 for nothing: held at
    > 1.9; the 48 × 12 tip errors of the three methods within 1.5× their
    measured values."""
    pb = Cantilever(nu=nu, plane="strain")
    coarse, fine = fe_errors(nu, "selective"), fe_errors(nu, "selective", 48, 12)
    assert np.log2(coarse[0] / fine[0]) > 1.9 and np.log2(coarse[1] / fine[1]) > 1.9
    full48 = solve_model(48, 12, None, pb).tip_error
    efg48 = solve_efg(48, 12, pb).tip_error
    for got, ref in zip((full48, fine[0], efg48), LOCKING_48[nu]):
        assert got < 1.5 * ref, (got, ref)


def distorted(nx=6, ny=4, seed=1):
    return grid(nx, ny, L=3.0, H=2.0, perturb=0.3, seed=seed)


def linear(x):
    return np.array([1e-3 + 2e-3 * x[0] - 1e-3 * x[1], -2e-3 + 0.5e-3 * x[0] + 3e-3 * x[1]])


def selective_patch(efg, perturb, efg_gauss=4):
    m = grid(12, 8, L=3.0, H=2.0, perturb=perturb, seed=1)
    model = Model(m, Elastic(1.0, 0.499, plane="strain"), efg=efg, fe_edges="boundary",
                  fe_integration="selective", efg_gauss=efg_gauss)
    D = model.dofs(facets=m.boundary_facets())
    u = model.solve(model.stiffness(), np.zeros(model.N), D=D, x=linear(m.p).T.ravel())
    x = m.p[:, ::3]
    return abs(model.displacement(u, x) - linear(x)).max() / 3e-3


def test_selective_integration_passes_the_patch_test():
    """Linear displacement on the boundary at ν = 0.499 (λ/μ = 998):
    selective pure FE on a 30 %-distorted mesh is exact to round-off
    (measured 1.5e-13, held at 1e-12: round-off). With an EFG island the
    error is the EFG quadrature error, amplified by λ/μ like with full FE
    integration. Measured 2026-12-17, held at 1.5×: 5.3e-5 on the regular
    grid; distorted 1.1e-2 at 4×4 Gauss, 9.0e-4 at 8×8 (full FE
    integration: 8.6e-3, 6.8e-4, not held; at ν = 0.3: 2.5e-4, 1.6e-5)."""
    assert selective_patch(None, 0.3) < 1e-12
    assert selective_patch(ISLAND, 0.0) < 1.5 * 5.3e-5
    e4, e8 = selective_patch(ISLAND, 0.3), selective_patch(ISLAND, 0.3, efg_gauss=8)
    assert e4 < 1.5 * 1.13e-2 and e8 < 1.5 * 9.0e-4 and e8 < e4 / 8
    m = grid(12, 8, L=3.0, H=2.0, perturb=0.3, seed=1)
    model = Model(m, Elastic(1.0, 0.3, plane="strain"), efg=ISLAND, fe_edges="boundary",
                  fe_integration="selective")
    u = model.solve(model.stiffness(), np.zeros(model.N), D=model.dofs(
        facets=m.boundary_facets()), x=linear(m.p).T.ravel())
    x = m.p[:, ::3]
    assert abs(model.displacement(u, x) - linear(x)).max() / 3e-3 < 1.5 * 2.5e-4


def test_selective_helper_on_plain_scikit_fem_basis():
    """selective_elasticity on a plain Basis: rank 2n − 3 (no hourglass
    modes), equals Model(fe_integration="selective") and, at λ = 0, the
    fully integrated μ part."""
    m = distorted()
    mat = Elastic(1.0, 0.45, plane="strain")
    basis = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()), intorder=3)  # 2×2
    assert basis.X.shape == (2, 4)
    K = selective_elasticity(basis, mat.lam, mat.mu)
    Km = Model(m, mat, fe_integration="selective").stiffness()
    assert abs(K - Km).max() < 1e-13 * abs(K).max()
    ev = np.linalg.eigvalsh(K.toarray())
    assert np.sum(ev < 1e-10 * ev.max()) == 3  # rigid motions only
    K0 = selective_elasticity(basis, 0.0, mat.mu)
    Kf = skfem.asm(linear_elasticity(0.0, mat.mu), basis)
    assert abs(K0 - Kf).max() < 1e-13 * abs(Kf).max()
    assert one_point_basis(basis).X.shape == (2, 1)


def test_selective_option_in_a_hybrid_model_changes_only_fe_cells():
    """K(selective) − K(full) is zero on rows of EFG-only nodes and equals
    the scikit-fem difference on the FE cells."""
    m = grid(12, 8, L=3.0, H=2.0)
    mat = Elastic(1.0, 0.49, plane="strain")
    efg = (1.0, 2.0, 0.5, 1.5)
    Kf = Model(m, mat, efg=efg).stiffness()
    model = Model(m, mat, efg=efg, fe_integration="selective")
    dK = model.stiffness() - Kf
    cells = model.partition.cells(0)
    b = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()), elements=cells, intorder=3)
    ref = selective_elasticity(b, mat.lam, mat.mu) - skfem.asm(
        linear_elasticity(mat.lam, mat.mu), b)
    assert abs(dK - ref).max() < 1e-10 * abs(Kf).max()


@pytest.mark.parametrize("value, gauss, word", [("reduced", 2, "fe_integration"),
                                                 ("selective", 1, "fe_gauss"),
                                                 (None, 2, "fe_integration")])
def test_fe_integration_is_validated(value, gauss, word):
    with pytest.raises(ValueError, match=word), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        Model(grid(), Elastic(1.0, 0.3), fe_integration=value, fe_gauss=gauss)


# ---------------------------------------------------------------------------
# stiffness contrast 10⁴
# ---------------------------------------------------------------------------
L, H = 3.0, 2.0
ISLAND = (1.0, 2.0, 0.5, 1.5)  # interface cells [0.75, 2.25] × [0.25, 1.75]


def bimaterial(ratio, layers, split, efg_gauss=4, n=(12, 8)):
    """Max relative displacement error of a layered block with its exact
    solution on the whole boundary, and the "materials meet" warnings
    (the computation of docs/robustness.md's table robustness-layered-block;
    EFG island ISLAND). "parallel": layers y < split / y > split,
    u = (εx, −νεy) (ν = 0.3 both); "series": x < split / x > split, ν = 0,
    uniform σ_xx, u_x piecewise linear with a kink at x = split."""
    return robustness_tables.bimaterial(ratio, layers, split, efg_gauss=efg_gauss, n=n)


def test_contrast_on_the_fe_interface_edge_is_exact():
    """Series layers with E₂/E₁ = 10⁴ meeting on the FE–interface edge x = 0.75:
    exact (measured 3.9e-9 on 2026-12-17, held at 1.5×: the solve's
    round-off times the contrast; the interface and EFG cells see a linear
    field), and no warning."""
    err, warned = bimaterial(1e4, "series", 0.75)
    assert err < 1.5 * 3.9e-9 and not warned


def test_contrast_across_interface_and_efg_cells_parallel():
    """Parallel layers (u linear, jump at y = 1 through FE, interface and EFG
    cells): exact up to the EFG quadrature error, which the contrast
    amplifies. Measured 2026-12-17, held at 1.5×: 6.8e-6 (E₂/E₁ = 1),
    1.8e-3 (10⁴) at 4×4 Gauss, 9.9e-5 at 8×8."""
    e1, _ = bimaterial(1.0, "parallel", 1.0)
    e4, warned = bimaterial(1e4, "parallel", 1.0)
    e8, _ = bimaterial(1e4, "parallel", 1.0, efg_gauss=8)
    assert e1 < 1.5 * 6.8e-6 and e4 < 1.5 * 1.8e-3 and e8 < 1.5 * 9.9e-5 and e8 < e4 / 10
    assert warned  # materials meet between EFG / interface cells


def test_contrast_inside_efg_cells_series_is_smeared_and_warned():
    """Series layers with the kink at x = 1.0 inside the EFG/interface
    region: smooth MLS functions cannot follow the strain jump. Measured
    2026-12-17, held at 1.5×: max error 0.24 at 12 × 8 cells, 0.11 at
    24 × 16 (O(h)), 0.059 at E₂/E₁ = 10; the model warns."""
    e, warned = bimaterial(1e4, "series", 1.0)
    ef, _ = bimaterial(1e4, "series", 1.0, n=(24, 16))
    e10, _ = bimaterial(10.0, "series", 1.0)
    assert warned and "Young's modulus ratio up to 1e+04" in warned[0]
    assert 0.15 < e < 1.5 * 0.24 and ef < 1.5 * 0.11 and ef < 0.6 * e and e10 < 1.5 * 0.059


# ---------------------------------------------------------------------------
# the seed's steel bar in the shear wall
# ---------------------------------------------------------------------------
HYBRID = robustness_tables.HYBRID  # EFG cells below the bar; the bar stays in FE cells


@functools.cache
def steel_bar_problem(efg):
    """:func:`tables.robustness.steel_bar_problem` with the bar (cached:
    two tests use it)."""
    return robustness_tables.steel_bar_problem(efg)


@pytest.mark.parametrize("efg", [None, HYBRID])
def test_steel_bar_in_concrete_static(efg):
    """Top pressure 250 MPa over 40 mm at the centre, vertical supports over
    50 mm at both bottom ends: finite, reactions equal the load and the
    residual vanishes to round-off (measured 2026-12-17: 1.5e-13 FE,
    2.9e-15 hybrid; residual 1.8e-13 / 1.3e-13 of |f|; held at 1e-12:
    round-off, machine-dependent). 1-norm condition estimate of the
    condensed K (held at 1.5×): 4.6e5 pure FE, 1.5e12 with EFG cells below
    the bar: the EFG part, not the steel, dominates the conditioning.
    The deflection: test_regression_guard_steel_bar_deflection."""
    from scipy.sparse.linalg import LinearOperator, onenormest, splu

    model, K, f, top, sup, D, u = steel_bar_problem(efg)
    m = model.mesh
    steel = model.cell_material == 0
    x, y = m.p[0, m.t[:, steel]], m.p[1, m.t[:, steel]]
    assert (x.max() - x.min(), y.max() - y.min()) == pytest.approx((0.3, 0.01), rel=1e-12)
    assert steel.sum() == 31  # one row of 31 cells of 9.68 mm
    load = f[1::2].sum()
    ends = m.p[0, m.facets[:, top]]
    width = float(np.abs(ends[1] - ends[0]).sum())  # whole facets: 4 × 9.68 mm
    assert abs(width - 0.04) < 0.01
    assert load == pytest.approx(-250e6 * width, rel=1e-12)
    assert np.all(np.isfinite(u))
    r = K @ u - f
    assert abs(r[2 * sup + 1].sum() + load) < 1e-12 * abs(load)
    free = np.setdiff1d(np.arange(model.N), D)
    Kf = K[free][:, free].tocsc()
    lu = splu(Kf)
    inv = LinearOperator(Kf.shape, matvec=lu.solve, rmatvec=lambda x: lu.solve(x, trans="T"))
    cond = onenormest(Kf) * onenormest(inv)
    assert cond < 1.5 * (4.6e5 if efg is None else 1.5e12), cond
    assert np.linalg.norm(r[free]) < 1e-12 * np.linalg.norm(f)


def test_regression_guard_steel_bar_deflection():
    """Regression guard, not verification: value from the code on
    2026-12-17 (no closed form exists for this wall): largest deflection
    1.3142 mm pure FE and 1.3147 mm with EFG cells below the bar, both held
    at 1.3145 mm ± 0.05 %. It guards the
    two-material stiffness, the pressure load and the EFG|FE coupling of
    the shear wall against unintended change. The one check independent of
    a recorded value: the FE and the hybrid discretisations agree to
    0.05 % (measured 0.04 %)."""
    fe, hybrid = (-steel_bar_problem(e)[-1][1::2].min() for e in (None, HYBRID))
    assert fe == pytest.approx(1.3145e-3, rel=5e-4)
    assert hybrid == pytest.approx(1.3145e-3, rel=5e-4)
    assert hybrid == pytest.approx(fe, rel=5e-4)
