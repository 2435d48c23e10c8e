"""Essential conditions on pure-EFG models: patch tests and the solver."""

import numpy as np
import pytest
from conftest import grid

from skfem_efg import Dirichlet, EFGBasis, Elastic, solve, stiffness

MAT = Elastic(1.0, 0.3)


def linear_field(x):
    return np.array([1e-3 + 2e-3 * x[0] - 1e-3 * x[1], -2e-3 + 0.5e-3 * x[0] + 3e-3 * x[1]])


def patch_error(method, intorder, perturb, factor=None):
    """Max displacement and strain error of the displacement patch test
    (exact linear field on the whole boundary), relative to 3e-3."""
    m = grid(8, 4, perturb=perturb, seed=11)
    b = EFGBasis(m, intorder=intorder)
    bc = Dirichlet(b.boundary(), linear_field, method=method, material=MAT, factor=factor)
    u = solve(stiffness(b, MAT), np.zeros(b.N), bcs=[bc])
    uh = b.interpolate(u)
    eu = abs(np.asarray(uh) - linear_field(np.asarray(b.global_coordinates()))).max()
    g = uh.grad
    ee = max(abs(g[0, 0] - 2e-3).max(), abs(g[1, 1] - 3e-3).max(),
             abs(g[0, 1] + g[1, 0] + 0.5e-3).max())
    return eu / 3e-3, ee / 3e-3


# EFG passes the patch test only to quadrature accuracy (REFERENCES §2):
# measured displacement errors (relative) at 2×2, 4×4, 6×6 Gauss points
# measured 2026-12-17, held at 1.5×:
# regular grid:   lagrange 2.99e-4, 3.52e-5, 1.38e-5; nitsche 3.09e-4, 4.45e-5, 1.10e-5
# 30 % perturbed: lagrange 1.35e-2, 6.74e-4, 2.53e-4; nitsche 1.13e-2, 7.64e-4, 2.29e-4
MEASURED = {("lagrange", 0.0): (2.99e-4, 3.52e-5, 1.38e-5),
            ("nitsche", 0.0): (3.09e-4, 4.45e-5, 1.10e-5),
            ("lagrange", 0.3): (1.35e-2, 6.74e-4, 2.53e-4),
            ("nitsche", 0.3): (1.13e-2, 7.64e-4, 2.29e-4)}


@pytest.mark.parametrize("perturb", [0.0, 0.3])
@pytest.mark.parametrize("method", ["lagrange", "nitsche"])
def test_patch_test_to_quadrature_accuracy(method, perturb):
    errors = [patch_error(method, order, perturb)[0] for order in (3, 7, 11)]
    for order, err, want in zip((3, 7, 11), errors, MEASURED[method, perturb]):
        assert err <= 1.5 * want, (order, err, want)
    assert errors[2] < errors[0] / 5  # it is quadrature error: it falls with the order


def test_patch_test_penalty():
    # the penalty error is O(1/factor) on top of the quadrature error
    e3 = patch_error("penalty", 7, 0.0, factor=1e3)[0]
    e6 = patch_error("penalty", 7, 0.0, factor=1e6)[0]
    # measured 2026-12-17: 4.39e-4 and 3.80e-5 (the 1e6 one is the quadrature floor)
    assert e3 <= 1.5 * 4.39e-4 and e6 <= 1.5 * 3.80e-5 and e6 < e3 / 5


def test_lagrange_multipliers_are_reactions():
    """Uniaxial tension σ_xx = p: on x = 0 the exact u (u_x = 0,
    u_y = −νpy/E) by Lagrange multipliers, traction p on x = 2. The
    multipliers are the reaction traction: λ = p along the edge (to
    quadrature accuracy) and K u + Gᵀλ = f."""
    from skfem import LinearForm, asm

    m = grid(8, 4).with_boundaries({"left": lambda x: np.isclose(x[0], 0),
                                    "right": lambda x: np.isclose(x[0], 2)})
    b = EFGBasis(m)
    p = 3.0

    @LinearForm
    def pull(v, w):
        return p * v[0]

    f = asm(pull, b.boundary("right"))
    bcx = Dirichlet(b.boundary("left"), 0.0, components="x")
    bcy = Dirichlet(b.boundary("left"), lambda x: np.array([0 * x[0], -MAT.nu * p * x[1] / MAT.E]),
                    components="y")
    K = stiffness(b, MAT)
    u = solve(K, f, bcs=[bcx, bcy])
    lam_x = u.multipliers[: bcx.multiplier_nodes().size]
    np.testing.assert_allclose(lam_x, p, rtol=1e-3)  # measured 3.6e-4 (quadrature)
    Gx, _ = bcx.constraint()
    Gy, _ = bcy.constraint()
    lam_y = u.multipliers[lam_x.size:]
    residual = K @ u + Gx.T @ lam_x + Gy.T @ lam_y - f
    assert abs(residual).max() < 1e-10 * abs(f).max()
    # and the solution is the uniform one
    x = np.array([[0.5, 1.0, 1.5], [0.2, 0.5, 0.8]])
    np.testing.assert_allclose(b.strain(u, x)[0], p / MAT.E, rtol=1e-3)  # measured 2.6e-4


def test_unconstrained_body_is_reported():
    b = EFGBasis(grid(4, 2))
    f = np.zeros(b.N)
    f[0] = 1.0
    with pytest.raises(ValueError, match="singular"):
        solve(stiffness(b, MAT), f)


@pytest.mark.parametrize("kwargs, word", [
    (dict(method="hard"), "method"),
    (dict(components="z"), "components"),
    (dict(method="nitsche"), "material"),
    (dict(value=(1.0, 2.0, 3.0)), "value"),
    (dict(value=lambda x: np.nan * x), "non-finite"),
    (dict(factor=-1.0, method="penalty"), "factor"),
])
def test_bad_dirichlet(kwargs, word):
    b = EFGBasis(grid(4, 2))
    with pytest.raises(ValueError, match=word):
        bc = Dirichlet(b.boundary(), **kwargs)
        solve(stiffness(b, MAT), np.zeros(b.N), bcs=[bc])


def test_solve_checks_shapes_and_values():
    b = EFGBasis(grid(4, 2))
    K = stiffness(b, MAT)
    with pytest.raises(ValueError, match="expected"):
        solve(K, np.zeros(3))
    f = np.zeros(b.N)
    f[0] = np.inf
    with pytest.raises(ValueError, match="non-finite"):
        solve(K, f)
    with pytest.raises(ValueError, match="out of range"):
        solve(K, np.zeros(b.N), D=[b.N + 4])


def test_cg_matches_direct_on_a_hybrid_model():
    from skfem_efg import Model
    from skfem_efg.problems.timoshenko import Cantilever

    c = Cantilever()
    m = c.mesh(24, 6)
    model = Model(m, c.material, efg=(16.0, 32.0, None, None))
    K = model.stiffness()
    f = model.traction("right", c.traction_right)
    D = model.dofs(facets="left")
    x = c.displacement(m.p).T.ravel()
    direct = model.solve(K, f, D=D, x=x)
    it = solve(K, f, D=D, x=x, method="cg", tol=1e-12)
    assert abs(it - direct).max() < 1e-8 * abs(direct).max()
    assert it.iterations > 0
    with pytest.raises(ValueError, match="saddle"):
        b = EFGBasis(grid(4, 2))
        solve(stiffness(b, MAT), np.zeros(b.N), bcs=[Dirichlet(b.boundary(), 0.0)],
              method="cg")
