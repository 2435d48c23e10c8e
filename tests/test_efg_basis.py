"""EFGBasis / EFGFacetBasis as scikit-fem bases: DOFs, asm, forms, probes."""

import numpy as np
import pytest
import skfem
from conftest import grid
from skfem import BilinearForm, LinearForm, asm
from skfem.helpers import dot
from skfem.models.elasticity import linear_elasticity

from skfem_efg import EFGBasis, EFGFacetBasis, Elastic, lumped_mass, mass, stiffness

MAT = Elastic(2.0e5, 0.3, 7.8e3)


def vector_q4(m):
    return skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()))


def test_dof_numbering_is_scikit_fem_vector_q4():
    m = grid(5, 3)
    b = EFGBasis(m)
    fe = vector_q4(m)
    assert b.N == fe.N == 2 * m.nvertices
    np.testing.assert_array_equal(b.nodal_dofs, fe.nodal_dofs)
    assert b.nodal_dofs[0, 3] == 6 and b.nodal_dofs[1, 3] == 7
    # local DOF 2k + c is component c of node nbr[:, k]
    nb = b.nbr
    ed = b.element_dofs
    valid = nb >= 0
    np.testing.assert_array_equal(ed[0::2].T[valid], 2 * nb[valid])
    np.testing.assert_array_equal(ed[1::2].T[valid], 2 * nb[valid] + 1)
    # nodal DOF queries are refused: EFG DOFs are node parameters (Dirichlet instead)
    with pytest.raises(ValueError, match="node parameters.*Dirichlet"):
        b.get_dofs(lambda x: np.isclose(x[0], 0.0))


@pytest.mark.parametrize("perturb", [0.0, 0.3])
def test_fast_stiffness_equals_scikit_fem_asm(perturb):
    m = grid(6, 4, perturb=perturb, seed=5)
    b = EFGBasis(m)
    K_skfem = asm(linear_elasticity(MAT.lam, MAT.mu), b)
    K_fast = stiffness(b, MAT)
    assert abs(K_fast - K_skfem).max() <= 1e-12 * abs(K_skfem).max()
    assert abs(K_fast - K_fast.T).max() <= 1e-14 * abs(K_fast).max()


def test_fast_stiffness_per_cell_material_and_subset():
    m = grid(8, 4)
    cells = np.arange(m.nelements)[m.p[0, m.t].mean(axis=0) > 0.6]
    b = EFGBasis(m, elements=cells)
    soft, hard = Elastic(1.0, 0.25), Elastic(1e4, 0.35, plane="strain")
    D = np.where((m.p[1, m.t[:, cells]].mean(axis=0) > 0.5)[:, None, None], hard.D, soft.D)
    K = stiffness(b, D)
    # reference: scikit-fem on each material's cells, summed
    ref = 0
    for mat, sel in ((soft, D[:, 0, 0] == soft.D[0, 0]), (hard, D[:, 0, 0] == hard.D[0, 0])):
        bb = EFGBasis(m, elements=cells[sel], nodes=b.nodes)
        ref = ref + asm(linear_elasticity(mat.lam, mat.mu), bb)
    # same nodes and supports, so the shape functions agree cell by cell
    assert abs(K - ref).max() <= 1e-12 * abs(ref).max()


def test_rigid_body_modes():
    m = grid(8, 4, perturb=0.3, seed=2)
    K = stiffness(EFGBasis(m, dmax=2.5), MAT)
    ev = np.sort(np.linalg.eigvalsh(K.toarray()))
    rel = ev / ev[-1]
    assert np.sum(np.abs(rel) < 1e-12) == 3
    assert rel[3] > 1e-9
    # rigid motions are in the kernel
    x, y = m.p
    for r in (np.c_[np.ones_like(x), 0 * x], np.c_[0 * x, np.ones_like(x)], np.c_[-y, x]):
        assert abs(K @ r.ravel()).max() < 1e-11 * abs(K).max() * abs(r).max()


def test_mass_lumped_is_row_sum_and_total():
    m = grid(6, 3, perturb=0.2)
    b = EFGBasis(m)
    M = mass(b, MAT.rho)
    ml = lumped_mass(b, MAT.rho)
    rows = np.asarray(M.sum(axis=1)).ravel()
    assert abs(rows - ml).max() <= 1e-12 * ml.max()
    assert ml.min() > 0
    assert ml.sum() / 2 == pytest.approx(MAT.rho * 2.0, rel=1e-13)  # area 2 × 1
    # consistent mass reproduces ∫ρ u·v for u = v = e_x
    ex = np.tile([1.0, 0.0], m.nvertices)
    assert ex @ M @ ex == pytest.approx(MAT.rho * 2.0, rel=1e-13)


def test_body_force_and_traction_forms():
    m = grid(6, 3)
    b = EFGBasis(m)

    @LinearForm
    def gravity(v, w):
        return -9.81 * MAT.rho * v[1]

    f = asm(gravity, b)
    assert f[1::2].sum() == pytest.approx(-9.81 * MAT.rho * 2.0, rel=1e-13)
    assert abs(f[0::2]).max() < 1e-12
    # traction on the right edge through the facet basis, using w.n and w.x
    m = m.with_boundaries({"right": lambda x: np.isclose(x[0], 2.0)})
    b = EFGBasis(m)
    fb = EFGFacetBasis(b, facets="right")
    np.testing.assert_allclose(np.asarray(fb.normals)[0], 1.0)

    @LinearForm
    def traction(v, w):
        return w.x[1] * dot(w.n, v)  # t = y n on x = 2

    f = asm(traction, fb)
    assert f[0::2].sum() == pytest.approx(0.5, rel=1e-13)  # ∫_0^1 y dy
    # outward normals on the whole boundary: ∮ n dΓ = 0, ∮ x·n dΓ = 2·area
    fb = b.boundary()
    n, x = np.asarray(fb.normals), np.asarray(fb.global_coordinates())
    assert abs((n * fb.dx).sum(axis=(1, 2))).max() < 1e-13
    assert ((x * n).sum(axis=0) * fb.dx).sum() == pytest.approx(4.0, rel=1e-13)


def test_vector_mass_form_and_functional():
    m = grid(4, 2)
    b = EFGBasis(m)
    M = asm(BilinearForm(lambda u, v, w: dot(u, v)), b)
    ey = np.tile([0.0, 1.0], m.nvertices)
    assert ey @ M @ ey == pytest.approx(2.0, rel=1e-13)
    u = np.random.default_rng(1).normal(size=b.N)
    area = skfem.Functional(lambda w: 1.0 + 0 * w.x[0]).assemble(b)
    assert area == pytest.approx(2.0, rel=1e-14)
    energy = skfem.Functional(lambda w: dot(w.u, w.u)).assemble(b, u=u)
    assert energy == pytest.approx(u @ M @ u, rel=1e-12)


def test_condense_and_solve_with_scikit_fem():
    """A partial EFG basis leaves untouched DOFs; scikit-fem's condense
    removes them, and penalty-free Dirichlet rows via condense are exact on
    linear fields only in FE: here the check is that the machinery runs and
    the linear patch solution comes back."""
    from skfem_efg import Dirichlet, solve

    m = grid(6, 3)
    b = EFGBasis(m)
    K = stiffness(b, MAT)

    def exact(x):
        return np.array([1e-3 * x[0], -0.3e-3 * x[1]])

    bc = Dirichlet(b.boundary(), exact, method="nitsche", material=MAT)
    Kn, fn = bc.terms()
    used = np.unique(b.element_dofs)
    u = skfem.solve(*skfem.condense(K + Kn, fn, I=used))
    ref = solve(K, np.zeros(b.N), bcs=[bc])
    assert abs(u - ref).max() < 1e-10 * abs(ref).max()


def test_probes_follow_scikit_fem_ordering():
    m = grid(5, 3, perturb=0.2)
    b = EFGBasis(m)
    fe = vector_q4(m)
    rng = np.random.default_rng(3)
    x = np.array([rng.uniform(0, 2, 11), rng.uniform(0, 1, 11)])

    def linear(p):
        return np.array([0.1 + 2 * p[0] - p[1], -0.3 + 0.5 * p[0] + 3 * p[1]])

    u = linear(m.p).T.ravel()  # nodal parameters of a linear field: both exact
    Pe, Pf = b.probes(x), fe.probes(x)
    assert Pe.shape == Pf.shape == (22, b.N)
    np.testing.assert_allclose(Pe @ u, Pf @ u, atol=1e-13)
    np.testing.assert_allclose((Pe @ u).reshape(2, -1), linear(x), atol=1e-13)
    np.testing.assert_allclose(b.strain(u, x), np.array([[2.0] * 11, [3.0] * 11, [-0.5] * 11]),
                               atol=1e-12)
    sig = b.stress(u, x, MAT)
    np.testing.assert_allclose(sig[:, 0], MAT.D @ np.array([2.0, 3.0, -0.5]), rtol=1e-12)
    np.testing.assert_allclose(b.nodal_values(u), m.p[:, b.nodes] * 0 + linear(m.p), atol=1e-13)


def test_lazy_basis_sequence():
    b = EFGBasis(grid(3, 2))
    assert len(b.basis) == b.Nbfun
    (df,) = b.basis[3]
    assert df.shape == (2, b.nelems, 16) and df.grad.shape == (2, 2, b.nelems, 16)
    np.testing.assert_array_equal(df[0], 0.0)  # DOF 3 is a y-component
    np.testing.assert_array_equal(df[1], b.phi[:, 1, :])
    with pytest.raises(IndexError):
        b.basis[b.Nbfun]


def test_partial_basis_leaves_other_dofs_empty():
    m = grid(8, 4)
    cells = np.nonzero(m.p[0, m.t].mean(axis=0) < 1.0)[0]
    b = EFGBasis(m, elements=cells)
    K = stiffness(b, MAT)
    far = np.nonzero(m.p[0] > 1.0 + 1e-9)[0]
    far = far[~np.isin(far, b.nodes)]
    assert far.size and K[2 * far].nnz == 0


@pytest.mark.parametrize("make, word", [
    (lambda: EFGBasis(skfem.MeshTri()), "MeshQuad"),
    (lambda: EFGBasis(grid(3, 2), elements=[0, 99]), "out of range"),
    (lambda: EFGBasis(grid(3, 2), elements=np.array([0.5])), "integers"),
    (lambda: EFGBasis(skfem.MeshQuad(np.array([[0, 1, 1, np.nan], [0, 0, 1, 1.0]]),
                                     np.array([[0], [1], [2], [3]]))), "non-finite"),
    (lambda: EFGBasis(grid(3, 2), elements=[0]).probes(np.array([[1.9], [0.9]])),
     "outside the EFG cells"),
    (lambda: EFGBasis(grid(3, 2)).probes(np.array([[5.0], [0.5]])), "outside"),
    (lambda: EFGBasis(grid(3, 2)).probes(np.array([[np.nan], [0.5]])), "non-finite"),
    (lambda: EFGBasis(grid(3, 2)).probes(np.zeros((3, 2))), "shape"),
    (lambda: EFGFacetBasis(EFGBasis(grid(3, 2)), facets="top"), "no boundary named"),
    (lambda: EFGFacetBasis(EFGBasis(grid(3, 2), elements=[0]), facets=[16]), "do not touch"),
    (lambda: EFGBasis(grid(3, 2)).interpolate(np.zeros(5)), "length"),
])
def test_bad_input(make, word):
    with pytest.raises(ValueError, match=word):
        make()
