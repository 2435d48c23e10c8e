"""A scikit-fem user's toolbox on the EFG bases: ``skfem_efg.asm`` equals
scikit-fem's ``asm`` to round-off on every form of the list below (on EFG,
cut-and-enriched EFG, interface and facet bases), ``get_dofs`` refuses
EFG DOFs, and every ``CellBasis`` method is the meshfree one (none of
scikit-fem's FE code runs on an EFG basis)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import skfem
from skfem import BilinearForm, Functional, LinearForm
from skfem.helpers import ddot, div, dot, grad, sym_grad
from skfem.models.elasticity import linear_elasticity

import skfem_efg
from skfem_efg.bases.toolbox import ScalarEFGBasis
from skfem_efg.forms import asm
from skfem_efg.geometry import Crack

ROOT = Path(__file__).resolve().parents[1]
MAT = skfem_efg.Elastic(30e3, 0.2)
ANISO = np.array([[5.0, 1.2, 0.3], [1.2, 3.0, -0.4], [0.3, -0.4, 1.1]])


def grid(nx=10, ny=5, L=2.0, H=1.0, perturb=0.2, seed=3):
    m = skfem.MeshQuad.init_tensor(np.linspace(0, L, nx + 1), np.linspace(0, H, ny + 1))
    rng = np.random.default_rng(seed)
    inner = ~np.isin(np.arange(m.nvertices), m.boundary_nodes())
    h = L / nx
    p = m.p.copy()
    p[:, inner] += perturb * h * rng.uniform(-0.5, 0.5, (2, inner.sum()))
    return skfem.MeshQuad(p, m.t).with_boundaries(
        {"left": lambda x: x[0] < 1e-9, "right": lambda x: x[0] > L - 1e-9})


@pytest.fixture(scope="module")
def bases():
    """An EFG basis on a perturbed grid, the cut-and-enriched EFG cells and
    the interface cells of a hybrid model with a crack."""
    m = grid()
    efg = skfem_efg.EFGBasis(m)
    crack = Crack(np.array([[0.93, 0.0], [0.93, 0.43]]), tips="end", name="c")
    model = skfem_efg.Model(grid(12, 6, L=3.0, H=1.5), MAT, efg=(0.75, 2.25, None, None),
                            cracks=[crack], enrich="fleming")
    return {"efg": efg, "cut": model.efg_cut, "interface": model.interface,
            "model efg": model.efg}


@BilinearForm
def elasticity(u, v, w):
    return ddot(sym_grad(u), sym_grad(v)) * 2.0 + 0.7 * div(u) * div(v)


@BilinearForm
def mass_x(u, v, w):
    return (1.0 + w.x[0] * w.x[1]) * dot(u, v)


@BilinearForm
def laplace_variable(u, v, w):
    return (2.0 + np.sin(w.x[0])) * ddot(grad(u), grad(v))


@BilinearForm
def anisotropic(u, v, w):
    eu = [u.grad[0][0], u.grad[1][1], u.grad[0][1] + u.grad[1][0]]
    ev = [v.grad[0][0], v.grad[1][1], v.grad[0][1] + v.grad[1][0]]
    return sum(ANISO[i, j] * eu[j] * ev[i] for i in range(3) for j in range(3))


@BilinearForm
def convection(u, v, w):  # not symmetric: value times gradient
    return u[0] * v.grad[1][0] + w.x[1] * u.grad[0][1] * v[1]


@LinearForm
def body_force(v, w):
    return w.x[0] * v[1] - np.cos(w.x[1]) * v[0] + 0.3 * v.grad[0][1]


def close(a, b):
    a = a.toarray() if hasattr(a, "toarray") else np.asarray(a)
    b = b.toarray() if hasattr(b, "toarray") else np.asarray(b)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


FORMS = [linear_elasticity(1.0, 0.4), elasticity, mass_x, laplace_variable, anisotropic,
         convection]


@pytest.mark.parametrize("which", ["efg", "cut", "interface"])
@pytest.mark.parametrize("form", FORMS, ids=lambda f: f.form.__name__)
def test_bilinear_forms_equal_scikit_fem(bases, which, form):
    """Every form of the list, on EFG, cut-and-enriched (per-cell rule) and
    interface cells: 1e-15…4e-16 relative (2026-12-17), held at 1e-13."""
    b = bases[which]
    assert close(asm(form, b), skfem.asm(form, b)) < 1e-13


@pytest.mark.parametrize("which", ["efg", "cut", "interface"])
def test_linear_forms_and_functionals_equal_scikit_fem(bases, which):
    b = bases[which]
    assert close(asm(body_force, b), skfem.asm(body_force, b)) < 1e-13
    u = np.random.default_rng(0).normal(size=b.N)
    fun = Functional(lambda w: w.x[0] ** 2 + dot(w.u, w.u))
    assert close(asm(fun, b, u=u), skfem.asm(fun, b, u=u)) < 1e-13
    coeff = LinearForm(lambda v, w: dot(w.u, v) + w.u.grad[0][1] * v[0])
    assert close(asm(coeff, b, u=u), skfem.asm(coeff, b, u=u)) < 1e-13


def test_robin_on_efg_facets(bases):
    fb = bases["efg"].boundary("right")
    robin = BilinearForm(lambda u, v, w: (3.0 + w.x[1]) * dot(u, v) + w.n[0] * u[1] * v[1])
    assert close(asm(robin, fb), skfem.asm(robin, fb)) < 1e-13
    trac = LinearForm(lambda v, w: w.x[1] * v[0])
    assert close(asm(trac, fb), skfem.asm(trac, fb)) < 1e-13


@pytest.mark.parametrize("which", ["efg", "model efg"])
def test_u_p_coupling_with_a_q1_pressure(bases, which):
    """A u–p block with the pressure on the EFG basis's own points, both
    ways round, and the scalar EFG view with a Q1 coefficient."""
    b = bases[which]
    q1 = b.with_element(skfem.ElementQuad1())
    up = BilinearForm(lambda u, p, w: div(u) * p)
    pu = BilinearForm(lambda p, v, w: div(v) * p)
    B = asm(up, b, q1)
    assert B.shape == (q1.N, b.N)
    assert close(B, skfem.asm(up, b, q1)) < 1e-13
    assert close(asm(pu, q1, b), skfem.asm(pu, q1, b)) < 1e-13
    assert close(asm(pu, q1, b), B.T) < 1e-13


def test_mismatched_quadrature_is_refused(bases):
    b = bases["efg"]
    other = skfem.CellBasis(b.mesh, skfem.ElementQuad1(), intorder=3)
    with pytest.raises(ValueError, match="quadrature mismatch"):
        asm(BilinearForm(lambda u, p, w: div(u) * p), b, other)
    shifted = b.with_element(skfem.ElementQuad1())
    shifted.dx = shifted.dx * 1.01
    with pytest.raises(ValueError, match="different points or weights.*group 0"):
        asm(BilinearForm(lambda u, p, w: div(u) * p), b, shifted)


def test_forms_the_fast_path_cannot_take_fall_back_with_a_warning(bases):
    """A nonlinear form and one that reads u.hess go through scikit-fem's
    loop (same answer) with a warning that says why; fast=True refuses."""
    b = bases["efg"]
    nonlinear = BilinearForm(lambda u, v, w: u[0] ** 2 * v[0] + dot(u, v))
    with pytest.warns(UserWarning, match="not bilinear"):
        K = asm(nonlinear, b)
    assert close(K, skfem.asm(nonlinear, b)) == 0
    with pytest.raises(ValueError, match="no fast path.*not bilinear"):
        asm(nonlinear, b, fast=True)
    hess = BilinearForm(lambda u, v, w: u.hess[0][0][0] * v[0])
    with pytest.raises(ValueError, match="fails on value-and-gradient"):
        asm(hess, b, fast=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert close(asm(mass_x, b, fast=False), skfem.asm(mass_x, b)) == 0


def test_lists_of_bases_sum_like_scikit_fem(bases):
    """asm over a list of bases sums the blocks (with w.idx), as
    scikit-fem's."""
    parts = [bases["model efg"], bases["cut"], bases["interface"]]
    form = BilinearForm(lambda u, v, w: (1.0 + w.idx[0]) * dot(u, v))
    assert close(asm(form, parts), skfem.asm(form, parts)) < 1e-13


def test_asm_takes_plain_functions():
    m = grid(4, 2)
    b = skfem_efg.EFGBasis(m)
    assert close(asm(lambda u, v, w: dot(u, v), b), skfem.asm(lambda u, v, w: dot(u, v), b)) < 1e-13
    assert abs(asm(lambda w: 1.0 + 0 * w.x[0], b) - 2.0) < 1e-12  # the area
    with pytest.raises(TypeError, match="form function takes 1-4"):
        asm(lambda: 0, b)


def test_fast_elasticity_equals_the_hand_written_kernel(bases):
    for which in ("efg", "cut", "interface"):
        b = bases[which]
        K = asm(linear_elasticity(MAT.lam, MAT.mu), b)
        assert close(K, skfem_efg.stiffness(b, MAT)) < 1e-13


# -- get_dofs -----------------------------------------------------------------

def test_get_dofs_refuses_efg_dofs_naming_dirichlet(bases):
    b = bases["efg"]
    for call in (lambda: b.get_dofs("left"), lambda: b.get_dofs(), lambda: b.get_dofs(
            nodes=[0, 1]), lambda: b.boundary("left").get_dofs("left"),
                 lambda: b.split_bases()[0].get_dofs("left")):
        with pytest.raises(ValueError, match="node parameters.*Dirichlet"):
            call()


def test_interface_get_dofs_on_fe_nodes_only():
    """Facets whose vertices are all FE nodes take nodal DOFs (the interface
    approximation is bilinear there); a facet touching an EFG node is
    refused naming the nodes."""
    m = grid(12, 6, L=3.0, H=1.5, perturb=0.0)
    model = skfem_efg.Model(m, MAT, efg=(1.0, 2.0, None, None))
    ib = model.interface
    fe_left = ib.get_dofs("left").all()
    assert np.array_equal(np.sort(fe_left), model.dofs(facets="left"))
    efg_cols = lambda x: (x[0] > 1.0 - 1e-9) & (x[0] < 2.0 + 1e-9)  # noqa: E731
    with pytest.raises(ValueError, match=r"nodes \[.*\] are EFG nodes.*Dirichlet"):
        ib.get_dofs(nodes=efg_cols)


def test_condense_on_an_efg_edge_cannot_be_written():
    """The issue's case: condense(K, f, D=efg.get_dofs("left")) gave a
    99.6 % energy error on the Timoshenko beam; it is now refused, and the
    refusal's advice (Dirichlet, Lagrange) gives the EFG answer: energy
    error 1.159e-2 on 12 × 3 cells (measured 2026-12-17), held at 1.5×."""
    from skfem_efg.problems import timoshenko

    problem = timoshenko.Cantilever()
    m = problem.mesh(12, 3)
    efg = skfem_efg.EFGBasis(m)
    with pytest.raises(ValueError, match="Dirichlet"):
        efg.get_dofs("left")
    assert timoshenko.solve_efg(12, 3).energy_error < 1.5 * 1.159e-2


# -- CellBasis methods ---------------------------------------------------------

def test_no_cellbasis_method_is_inherited():
    """Every method and property scikit-fem's CellBasis defines (it
    evaluates FE functions) is replaced on the EFG, interface and scalar
    bases."""
    from skfem_efg.bases.interface import InterfaceBasis

    own = [k for k, v in vars(skfem.CellBasis).items()
           if not k.startswith("__") and (callable(v) or isinstance(v, property))]
    assert len(own) >= 12
    for cls in (skfem_efg.EFGBasis, InterfaceBasis, ScalarEFGBasis):
        inherited = [k for k in own if getattr(cls, k) is vars(skfem.CellBasis)[k]]
        assert not inherited, (cls.__name__, inherited)


def linear_field(x):
    return np.array([1.0 + 2.0 * x[0] - 0.5 * x[1], -0.3 + 0.7 * x[0] + 1.5 * x[1]])


@pytest.mark.parametrize("which", ["efg", "cut", "interface"])
def test_project_reproduces_linear_fields(bases, which):
    """MLS is linearly complete: the L² projection of a linear field is the
    field itself (its parameters reproduce it at any point)."""
    b = bases[which]
    u = b.project(linear_field)
    pts = np.asarray(b.global_coordinates()).reshape(2, -1)[:, ::7]
    assert abs(b.interpolator(u)(pts) - linear_field(pts)).max() < 1e-10
    ux, sx = b.split(u)[0]
    assert abs(sx.interpolator(ux)(pts) - linear_field(pts)[0]).max() < 1e-10
    tx = sx.project(lambda x: linear_field(x)[0])  # the scalar basis's own projection
    assert abs(sx.interpolator(tx)(pts) - linear_field(pts)[0]).max() < 1e-10


def test_project_on_some_elements(bases):
    b = bases["efg"]
    cells = np.arange(5)
    u = b.project(linear_field, elements=cells)
    touched = np.unique(b.nbr[cells][b.nbr[cells] >= 0])
    assert np.all(u.reshape(-1, 2)[np.setdiff1d(np.arange(b.mesh.nvertices), touched)] == 0)
    assert np.any(u.reshape(-1, 2)[touched] != 0)


def test_interpolator_point_source_and_probes_agree(bases):
    b = bases["efg"]
    u = np.random.default_rng(1).normal(size=b.N)
    x = np.array([[0.31, 1.42, 1.9], [0.12, 0.55, 0.97]])
    f = b.interpolator(u)
    assert f(x).shape == (2, 3)
    assert np.allclose(f(x), (b.probes(x) @ u).reshape(2, 3), rtol=0, atol=1e-14)
    trailing = np.stack([x, x], axis=-1)  # (2, 3, 2): trailing axes kept
    assert f(trailing).shape == (2, 3, 2)
    assert np.allclose(b.point_source(x[:, 0]), b.probes(x[:, :1]).toarray()[0])
    s = b.split_bases()[0]
    assert s.interpolator(u[0::2])(x).shape == (3,)
    assert np.allclose(s.interpolator(u[0::2])(x), f(x)[0], rtol=0, atol=1e-14)


def test_refinterp_evaluates_at_the_refined_vertices(bases):
    b = bases["cut"]
    u = b.project(linear_field)
    M, w = b.refinterp(u, nrefs=2)
    assert M.nelements == 16 * b.nelems and w.shape == (M.nvertices,)
    assert abs(w - np.hypot(*linear_field(M.p))).max() < 1e-10
    (ux, sx), (uy, sy) = b.split(u)
    Mx, wx = sx.refinterp(ux, nrefs=1)
    assert abs(wx - linear_field(Mx.p)[0]).max() < 1e-10


def test_scikit_fem_plot_and_draw_take_efg_bases(bases):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from skfem.visuals.matplotlib import draw, plot

    for which in ("efg", "interface"):
        b = bases[which]
        u = b.project(linear_field)
        y = b.split_bases()[1]
        for ax in (plot(b, u), draw(b), b.plot(u), plot(y, u[1::2], shading="gouraud")):
            assert ax is not None
        plt.close("all")


def test_split_and_the_scalar_basis(bases):
    b = bases["efg"]
    ix = b.split_indices()
    assert [i.tolist()[:3] for i in ix] == [[0, 2, 4], [1, 3, 5]]
    s0, s1 = b.split_bases()
    assert isinstance(s0, ScalarEFGBasis) and s0.N == b.mesh.nvertices and s0.Nbfun == b.Nbfun // 2
    lap = BilinearForm(lambda u, v, w: (1.0 + w.x[0]) * dot(grad(u), grad(v)) + u * v)
    assert close(asm(lap, s0), skfem.asm(lap, s0)) < 1e-13
    src = LinearForm(lambda v, w: np.exp(w.x[1]) * v)
    assert close(asm(src, s0), skfem.asm(src, s0)) < 1e-13
    with pytest.raises(ValueError, match="scalar EFG facet basis"):
        s0.boundary("left")


def test_with_element_and_with_elements(bases):
    b = bases["cut"]
    q = b.with_element(skfem.ElementQuad1())
    assert np.allclose(np.asarray(q.global_coordinates()), np.asarray(b.global_coordinates()))
    assert np.array_equal(q.dx, b.dx)
    e = bases["efg"]
    sub = e.with_elements(np.arange(4, 9))
    assert np.array_equal(sub.tind, np.arange(4, 9))
    rows = np.isin(e.tind, sub.tind)
    assert np.array_equal(sub.nbr, e.nbr[rows][:, :sub.nbr.shape[1]])
    assert np.allclose(sub.phi, e.phi[rows][:, :sub.phi.shape[1]], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="have no rule in this basis"):
        b.with_elements(np.setdiff1d(np.arange(b.mesh.nelements), b.tind)[:2])
    assert b.zero_w().shape == b.dx.shape


def test_compatibility_table_lists_every_basis_method():
    """docs/skfem.md's table names every public method and attribute of
    scikit-fem's AbstractBasis and CellBasis."""
    text = (ROOT / "docs" / "skfem.md").read_text()
    table = text[text.index("<!-- compatibility -->"):text.index("<!-- /compatibility -->")]
    first = [row.split("|")[1] for row in table.splitlines() if row.startswith("| `")]
    listed = {n for cell in first for n in re.findall(r"`([A-Za-z_0-9]+)`", cell)}
    public = {k for cls in (skfem.assembly.basis.AbstractBasis, skfem.CellBasis)
              for k in vars(cls) if not k.startswith("_")}
    public |= {"N", "Nbfun", "nelems", "X", "W", "dx", "mesh", "elem", "mapping", "dofs",
               "basis", "tind", "doflocs"}
    assert not public - listed, sorted(public - listed)


def test_what_has_no_meaning_is_refused_with_what_to_use(bases):
    b = bases["efg"]
    fb = b.boundary("right")
    for call, match in ((lambda: fb.project(linear_field), "offered on the cell basis"),
                        (lambda: fb.split_bases(), "offered on the cell basis"),
                        (lambda: fb.with_element(skfem.ElementQuad1()), "on the cell basis"),
                        (lambda: b * b.with_element(skfem.ElementQuad1()), "bmat"),
                        (lambda: skfem_efg.stiffness(b.split_bases()[0], MAT), "is scalar"),
                        (lambda: b.project(np.zeros((3, 2))), "expected"),
                        (lambda: b.refinterp(np.zeros(7)), "expected")):
        with pytest.raises((ValueError, TypeError), match=match):
            call()


@pytest.mark.parametrize("efg", [(1.0, 2.0, None, None), None])
def test_a_whole_hybrid_solution_plots(efg):
    """Model.refinterp and Model.plot: |u^h| over FE, interface and EFG
    cells at once (a pure-FE model too), equal to the model's own
    evaluation at the refined vertices."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = grid(12, 6, L=3.0, H=1.5, perturb=0.0)
    model = skfem_efg.Model(m, MAT, efg=efg)
    u = np.random.default_rng(2).normal(size=model.N)
    M, w = model.refinterp(u, nrefs=2)
    assert M.nelements == 16 * m.nelements and w.shape == (M.nvertices,)
    inner = (M.p[0] > 1e-9) & (M.p[0] < 3.0 - 1e-9) & (M.p[1] > 1e-9) & (M.p[1] < 1.5 - 1e-9)
    sample = np.nonzero(inner)[0][::37]
    want = np.hypot(*model.displacement(u, M.p[:, sample]))
    assert abs(w[sample] - want).max() < 1e-12 * abs(want).max()
    assert model.plot(u, shading="gouraud") is not None
    plt.close("all")
    with pytest.raises(ValueError, match="nrefs"):
        model.refinterp(u, nrefs=-1)
