"""FE–EFG coupling: partitions, interface cells, Model assembly and loads."""

import subprocess
import sys

import numpy as np
import pytest
import skfem
from conftest import grid
from skfem import asm
from skfem.models.elasticity import linear_elasticity

import skfem_efg.model as model_package
from skfem_efg import Elastic, InterfaceBasis, Model
from skfem_efg.assembly import consistent_mass, lumped_mass, stiffness
from skfem_efg.bases.nodes import NodeCloud
from skfem_efg.geometry import Crack
from skfem_efg.partition import EFG, FE, INTERFACE, partition

MAT = Elastic(1.0, 0.3, 2.0)
LAYOUTS = {"FE": None, "EFG": (None, None, None, None), "FE|EFG": (1.5, None, None, None),
           "EFG|FE": (None, 1.5, None, None), "FE|EFG|FE": (1.0, 2.0, None, None),
           "island": (1.0, 2.0, 0.5, 1.5)}


def linear(x):
    return np.array([1e-3 + 2e-3 * x[0] - 1e-3 * x[1], -2e-3 + 0.5e-3 * x[0] + 3e-3 * x[1]])


def patch(layout, ramp="linear", perturb=0.0, efg_gauss=4):
    """Displacement patch test: exact linear u at every boundary node (the
    EFG boundary becomes interface rows via fe_edges='boundary')."""
    m = grid(12, 8, L=3.0, H=2.0, perturb=perturb, seed=4)
    model = Model(m, MAT, efg=LAYOUTS[layout], fe_edges="boundary", ramp=ramp,
                  efg_gauss=efg_gauss)
    D = model.dofs(facets=m.boundary_facets())
    u = model.solve(model.stiffness(), np.zeros(model.N), D=D, x=linear(m.p).T.ravel())
    x = np.array(np.meshgrid(np.linspace(0.01, 2.99, 23), np.linspace(0.01, 1.99, 17)))
    x = x.reshape(2, -1)
    eu = abs(model.displacement(u, x) - linear(x)).max() / 3e-3
    e = model.strain(u, x)
    ee = max(abs(e[0] - 2e-3).max(), abs(e[1] - 3e-3).max(), abs(e[2] + 0.5e-3).max()) / 3e-3
    return model, eu, ee


# docs/index.md, accuracy notes: the hybrid patch test on a regular grid,
# 4×4 Gauss: displacement ≤ 3e-5, strain ≤ 3.4e-4 relative. Measured
# 2026-12-17 (relative to 3e-3), every layout and both ramps: displacement
# 2.07e-5 … 3.01e-5, strain 2.27e-4 … 3.37e-4 (quadrature accuracy,
# REFERENCES §2); pure FE: round-off. Held at 1.5× the largest.
@pytest.mark.parametrize("ramp", ["linear", "cubic"])
@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_patch_test_every_layout(layout, ramp):
    model, eu, ee = patch(layout, ramp)
    if layout == "FE":
        assert model.cloud is None and eu < 1e-12 and ee < 1e-11
    else:
        assert eu <= 1.5 * 3.01e-5 and ee <= 1.5 * 3.37e-4, (eu, ee)


#: 30 %-perturbed nodes, measured 2026-12-17 (displacement, strain) at 4×4 /
#: 8×8 Gauss (docs/index.md: ≤ 1.5e-3 and 2.5e-2, falling 7–18× at 8×8).
PERTURBED = {"EFG": ((1.53e-3, 2.48e-2), (1.49e-4, 1.34e-3)),
             "FE|EFG|FE": ((4.88e-4, 3.33e-3), (4.84e-5, 2.95e-4)),
             "island": ((2.41e-4, 2.14e-3), (3.66e-5, 2.31e-4))}


@pytest.mark.parametrize("layout", ["EFG", "FE|EFG|FE", "island"])
def test_patch_test_perturbed_and_quadrature(layout):
    """Each error of PERTURBED at 1.5× what it measures, and 8×8 points at
    least 4× better than 4×4 (it is quadrature error; measured 6.6–18×)."""
    (mu, me), (mu8, me8) = PERTURBED[layout]
    _, eu, ee = patch(layout, perturb=0.3)
    assert eu <= 1.5 * mu and ee <= 1.5 * me, (eu, ee)
    _, eu8, ee8 = patch(layout, perturb=0.3, efg_gauss=8)
    assert eu8 <= 1.5 * mu8 and ee8 <= 1.5 * me8, (eu8, ee8)
    assert eu8 < eu / 4 and ee8 < ee / 4  # it is quadrature error


@pytest.mark.parametrize("ramp", ["linear", "cubic"])
@pytest.mark.parametrize("perturb", [0.0, 0.3])
def test_interface_consistency(ramp, perturb):
    m = grid(12, 6, L=3.0, H=1.5, perturb=perturb, seed=1)
    P = partition(m, efg=(1.0, 2.0, None, None))
    cloud = NodeCloud(m, np.nonzero(P.efg_node)[0])
    ib = InterfaceBasis(m, P.cells(INTERFACE), P.fe_node, cloud, ramp=ramp)
    X = np.where(ib.nbr >= 0, m.p[0, np.maximum(ib.nbr, 0)], 0.0)
    Y = np.where(ib.nbr >= 0, m.p[1, np.maximum(ib.nbr, 0)], 0.0)
    assert abs(ib.phi.sum(axis=1) - 1).max() < 1e-12
    assert abs(np.einsum("gk,gkq->gq", X, ib.phi) - ib.xq[..., 0]).max() < 1e-12
    assert abs(np.einsum("gk,gkq->gq", Y, ib.phi) - ib.xq[..., 1]).max() < 1e-12
    for d, (ex, ey) in enumerate([(1, 0), (0, 1)]):
        assert abs(ib.dphi[d].sum(axis=1)).max() < 1e-12
        assert abs(np.einsum("gk,gkq->gq", X, ib.dphi[d]) - ex).max() < 1e-12
        assert abs(np.einsum("gk,gkq->gq", Y, ib.dphi[d]) - ey).max() < 1e-12


def interface_edges(model, kind):
    """Facets between interface cells and cells of ``kind`` (FE or EFG)."""
    f2t = model.mesh.f2t
    inner = f2t[1] >= 0
    k0 = model.partition.kind[f2t[0]]
    k1 = np.where(inner, model.partition.kind[np.maximum(f2t[1], 0)], -1)
    sel = inner & (((k0 == INTERFACE) & (k1 == kind)) | ((k1 == INTERFACE) & (k0 == kind)))
    return np.nonzero(sel)[0]


@pytest.mark.parametrize("ramp", ["linear", "cubic"])
def test_displacement_continuity_across_interfaces(ramp):
    m = grid(12, 8, L=3.0, H=2.0, perturb=0.25, seed=3)
    model = Model(m, MAT, efg=LAYOUTS["island"], ramp=ramp)
    u = np.random.default_rng(5).normal(size=model.N)
    for kind in (FE, EFG):
        fac = interface_edges(model, kind)
        assert fac.size > 0
        s = np.linspace(0.05, 0.95, 7)
        p0, p1 = m.p[:, m.facets[0, fac]], m.p[:, m.facets[1, fac]]
        x = (p0[:, :, None] + (p1 - p0)[:, :, None] * s).reshape(2, -1)
        c0 = np.repeat(m.f2t[0, fac], s.size)
        c1 = np.repeat(m.f2t[1, fac], s.size)
        a = model.probes_at(x, c0) @ u
        b = model.probes_at(x, c1) @ u
        assert abs(a - b).max() < 1e-12 * abs(a).max(), kind


def test_cubic_ramp_is_C1():
    m = grid(12, 6, L=3.0, H=1.5)
    P = partition(m, efg=(1.0, 2.0, None, None))
    cloud = NodeCloud(m, np.nonzero(P.efg_node)[0])
    cells = P.cells(INTERFACE)
    # reference points on the four cell edges and inside
    t = np.linspace(0, 1, 5)
    edges = np.concatenate([np.array([t, 0 * t]), np.array([t, 1 + 0 * t]),
                            np.array([0 * t, t]), np.array([1 + 0 * t, t])], axis=1)
    for ramp in ("linear", "cubic"):
        ib = InterfaceBasis(m, cells, P.fe_node, cloud, ramp=ramp)
        _, _, R, dR = ib.ramp_at(cells, edges)
        on = (R < 1e-14) | (R > 1 - 1e-14)  # points on Γ_FE or Γ_EFG
        assert on.any()
        g = np.hypot(*dR)[on]
        if ramp == "cubic":
            assert g.max() < 1e-12
        else:
            assert g.max() > 0.1
        # the cubic ramp's gradient is the chain rule of 3R² − 2R³ (FD check)
    ib = InterfaceBasis(m, cells, P.fe_node, cloud, ramp="cubic")
    Xm = np.array([[0.3, 0.6], [0.4, 0.7]])
    h = 1e-6
    _, _, R, dR = ib.ramp_at(cells, Xm)
    x = ib.mapping.F(Xm, tind=cells)
    xp = x + np.array([h, 0])[:, None, None]
    Xp = ib.mapping.invF(xp, tind=cells)
    _, _, Rp, _ = ib.ramp_at(cells, Xp)
    assert abs((Rp - R) / h - dR[0]).max() < 1e-4


def test_fast_assembly_equals_asm_on_every_basis_kind():
    m = grid(8, 4, L=2.0, perturb=0.2)
    model = Model(m, MAT, efg=(0.5, 1.5, None, None), ramp="cubic")
    for basis in (model.efg, model.interface):
        Ks = asm(linear_elasticity(MAT.lam, MAT.mu), basis)
        assert abs(stiffness(basis, MAT) - Ks).max() <= 1e-12 * abs(Ks).max()
        Ms = asm(skfem.BilinearForm(lambda u, v, w: MAT.rho * (u[0] * v[0] + u[1] * v[1])),
                 basis)
        assert abs(consistent_mass(basis, MAT.rho) - Ms).max() <= 1e-12 * abs(Ms).max()
        rows = np.asarray(Ms.sum(axis=1)).ravel()
        assert abs(lumped_mass(basis, MAT.rho, check=False) - rows).max() <= 1e-12 * rows.max()
    K = model.stiffness()
    ref = asm(linear_elasticity(MAT.lam, MAT.mu), model.fe) + sum(
        asm(linear_elasticity(MAT.lam, MAT.mu), b) for b in (model.efg, model.interface))
    assert abs(K - ref).max() <= 1e-12 * abs(ref).max()
    assert abs(K - K.T).max() <= 1e-13 * abs(K).max()
    mform = skfem.BilinearForm(lambda u, v, w: MAT.rho * (u[0] * v[0] + u[1] * v[1]))
    Mref = sum(asm(mform, b) for b in (model.fe, model.efg, model.interface))
    Mc = model.mass(lumped=False)
    assert abs(Mc - Mref).max() <= 1e-12 * abs(Mref).max()
    ev = np.linalg.eigvalsh(K.toarray())
    assert np.sum(np.abs(ev / ev[-1]) < 1e-12) == 3  # rigid-body modes of the hybrid


def test_mass_and_loads_every_part():
    m = grid(12, 8, L=3.0, H=2.0).with_boundaries({
        "left": lambda x: np.isclose(x[0], 0), "right": lambda x: np.isclose(x[0], 3),
        "top": lambda x: np.isclose(x[1], 2)})
    thick = 0.04
    mat = Elastic(30e9, 0.2, 2400.0, thickness=thick)
    model = Model(m, mat, efg=(1.0, None, 0.5, None))
    kinds = model.partition.kind[m.f2t[0, m.boundaries["top"]]]
    assert set(kinds) == {FE, EFG, INTERFACE}  # the top edge crosses all parts
    ml = model.mass()
    Mc = model.mass(lumped=False)
    area = 6.0
    assert ml.sum() / 2 == pytest.approx(2400 * thick * area, rel=1e-12)
    assert np.asarray(Mc.sum(axis=1)).ravel() == pytest.approx(ml, rel=1e-10, abs=1e-9)
    f = model.body_force((0.0, -9.81 * 2400))
    assert f[1::2].sum() == pytest.approx(-9.81 * 2400 * thick * area, rel=1e-12)
    f = model.traction("top", lambda x: np.array([0 * x[0], -1e6 * x[0]]))
    assert f[1::2].sum() == pytest.approx(-1e6 * thick * 4.5, rel=1e-12)  # ∫_0^3 x dx
    f = model.pressure("right", 2e6)
    assert f[0::2].sum() == pytest.approx(-2e6 * thick * 2.0, rel=1e-12)
    x = np.array([[0.5, 2.2], [0.5, 1.3]])  # an FE point and an EFG point
    F = np.array([[1.0, 2.0], [3.0, 4.0]])
    f = model.point_load(x, F)
    assert f[0::2].sum() == pytest.approx(3.0) and f[1::2].sum() == pytest.approx(7.0)
    node = 14  # an FE vertex: the nodal force lands on its DOFs only
    assert model.partition.fe_node[node]
    f = model.point_load(m.p[:, [node]], np.array([[5.0], [6.0]]))
    assert f[2 * node] == pytest.approx(5.0) and abs(f).sum() == pytest.approx(11.0)


def test_probes_and_nodal_values_across_parts():
    m = grid(12, 8, L=3.0, H=2.0, perturb=0.2)
    model = Model(m, MAT, efg=LAYOUTS["island"])
    u = linear(m.p).T.ravel()
    rng = np.random.default_rng(2)
    x = np.array([rng.uniform(0, 3, 50), rng.uniform(0, 2, 50)])
    np.testing.assert_allclose(model.displacement(u, x), linear(x), atol=1e-14)
    np.testing.assert_allclose(model.nodal_values(u), linear(m.p), atol=1e-14)
    fe = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()))
    v = rng.normal(size=model.N)
    xf = x[:, model.partition.kind[model.find_cells(x)] == FE]
    np.testing.assert_allclose(model.probes(xf) @ v, fe.probes(xf) @ v, atol=1e-12)
    s = model.stress(u, x)
    np.testing.assert_allclose(s, np.repeat((MAT.D @ [2e-3, 3e-3, -0.5e-3])[:, None], 50, 1),
                               atol=1e-12)


def test_two_materials_in_series_exact_in_fe():
    """Bars in series (ν = 0): σ_xx uniform, strains E-weighted; Q4 is exact."""
    m = grid(8, 2, L=2.0, H=1.0)
    soft, hard = Elastic(1.0, 0.0), Elastic(4.0, 0.0)
    model = Model(m, [(soft, (None, 1.0, None, None)), (hard, (1.0, None, None, None))])
    K = model.stiffness()
    right = np.nonzero(np.isclose(m.p[0], 2.0))[0]
    f = model.pressure(lambda x: np.isclose(x[0], 2.0), -1.0)  # pull with σ = 1
    D = np.concatenate([model.dofs(nodes=np.nonzero(np.isclose(m.p[0], 0))[0], components="x"),
                        model.dofs(nodes=[0], components="y")])
    u = model.solve(K, f, D=D)
    ux = u[2 * right]
    assert ux == pytest.approx(1.0 / 1.0 + 1.0 / 4.0, rel=1e-12)


def test_pure_fe_model_leaves_out_mls():
    code = ("import sys, numpy as np, skfem\n"
            "from skfem_efg import Model, Elastic\n"
            "m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 1, 5))\n"
            "md = Model(m, Elastic(1.0, 0.3))\n"
            "K = md.stiffness(); M = md.mass(); Mc = md.mass(lumped=False)\n"
            "P = md.probes(np.array([[0.3], [0.4]])); md.nodal_values(np.zeros(md.N))\n"
            "f = md.traction(lambda x: x[0] == 1, (1.0, 0.0))\n"
            "bad = [k for k in sys.modules if k == 'numba' or k.startswith('skfem_efg.mls')"
            " or (k.startswith('skfem_efg.bases.') and k != 'skfem_efg.bases.q1')"
            " or k.startswith('skfem_efg.assembly')]\n"
            "assert not bad, bad\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_pure_fe_model_equals_scikit_fem():
    m = grid(6, 3)
    model = Model(m, MAT)
    fe = skfem.Basis(m, skfem.ElementVector(skfem.ElementQuad1()))
    Ks = asm(linear_elasticity(MAT.lam, MAT.mu), fe)
    assert abs(model.stiffness() - Ks).max() <= 1e-14 * abs(Ks).max()


def test_boundary_rows_with_corners_take_prescribed_motion():
    """EFG everywhere, interface rows on the left and bottom edges (meeting
    at a corner): nodal conditions there impose u exactly on those edges."""
    m = grid(10, 6, L=2.0, H=1.2)
    model = Model(m, MAT, efg=(None, None, None, None),
                  fe_edges=[lambda x: np.isclose(x[0], 0), lambda x: np.isclose(x[1], 0)])
    corner = 0
    assert model.partition.fe_node[corner]
    D = model.dofs(facets=lambda x: np.isclose(x[0], 0) | np.isclose(x[1], 0))
    xv = linear(m.p).T.ravel()
    u = model.solve(model.stiffness(), np.zeros(model.N), D=D, x=xv)
    edge = np.array([np.linspace(0, 0, 9), np.linspace(0, 1.2, 9)])
    np.testing.assert_allclose(model.displacement(u, edge), linear(edge), atol=1e-15)


@pytest.mark.parametrize("kwargs, word", [
    (dict(efg=(1.0, 2.0, None, None), interface=None), "touch EFG cells"),
    (dict(efg=(1.0, 2.0, None, None), interface=(1.5, 2.5, None, None)), "both EFG and interface"),
    (dict(efg=(1.0, 2.0, 0.25, 1.75)), "no FE node"),
    (dict(efg=(1.0, 2.0, None, None), fe_edges=lambda x: np.isclose(x[0], 0)),
     "border FE cells"),
    (dict(efg=(1.0, 2.0, None, None), fe_edges=[3]), "not on the boundary"),
    (dict(material=[(MAT, (None, 1.0, None, None))]), "no material covers"),
    (dict(material=[(MAT, (None, 2.0, None, None)), (MAT, (1.0, None, None, None))]),
     "overlaps"),
    (dict(material=[MAT]), "pair"),
    (dict(efg="left half"), "cannot read a region"),
    (dict(efg=(2.0, 1.0, None, None)), "empty"),
    (dict(efg=lambda c: c[0]), "boolean"),
    (dict(ramp="quintic", efg=(1.0, 2.0, None, None)), "ramp"),
    (dict(efg_gauss=0), "Gauss"),
])
def test_bad_partitions(kwargs, word):
    m = grid(12, 8, L=3.0, H=2.0)
    kw = dict(material=MAT)
    kw.update(kwargs)
    mat = kw.pop("material")
    with pytest.raises(ValueError, match=word):
        Model(m, mat, **kw)


def test_essential_condition_on_efg_edge_is_refused():
    m = grid(12, 8, L=3.0, H=2.0)
    model = Model(m, MAT, efg=(None, 1.5, None, None))
    with pytest.raises(ValueError, match="EFG nodes.*fe_edges"):
        model.dofs(facets=m.facets_satisfying(lambda x: np.isclose(x[0], 0)))
    with pytest.raises(ValueError, match="outside the mesh"):
        model.probes(np.array([[4.0], [1.0]]))
    with pytest.raises(ValueError, match="boundary facets"):
        model.pressure(m.facets_satisfying(lambda x: np.isclose(x[0], 1.5)), 1.0)


def test_materials_by_region_add_up():
    """A stiff bar in a soft matrix across FE, interface and EFG cells: K is
    the sum of each material on its own cells (the other material made
    vanishingly soft)."""
    m = grid(12, 8, L=3.0, H=2.0)
    concrete = Elastic(30e9, 0.2, 2400.0)
    steel = Elastic(210e9, 0.3, 7850.0)
    void = Elastic(1e-280, 0.2, 1e-280)
    bar = (None, None, 1.7, 1.9)
    rest = lambda c: ~((c[1] > 1.7) & (c[1] < 1.9))  # noqa: E731
    efg = (1.0, 2.0, None, None)
    K = Model(m, [(steel, bar), (concrete, rest)], efg=efg).stiffness()
    Ks = Model(m, [(steel, bar), (void, rest)], efg=efg).stiffness()
    Kc = Model(m, [(void, bar), (concrete, rest)], efg=efg).stiffness()
    assert abs(K - Ks - Kc).max() <= 1e-12 * abs(K).max()
    M = Model(m, [(steel, bar), (concrete, rest)], efg=efg).mass()
    # the bar is the cell row with centroids at y = 1.875 (height 0.25)
    assert M.sum() / 2 == pytest.approx(7850 * 3 * 0.25 + 2400 * 3 * 1.75, rel=1e-12)


def test_scikit_fem_condense_and_enforce_on_model_dofs():
    m = grid(8, 4, L=2.0)
    model = Model(m, MAT, efg=(0.5, 1.5, None, None), fe_edges="boundary")
    K = model.stiffness()
    D = model.dofs(facets=m.boundary_facets())
    x = linear(m.p).T.ravel()
    u = skfem.solve(*skfem.condense(K, np.zeros(model.N), D=D, x=x))
    A, b = skfem.enforce(K, np.zeros(model.N), D=D, x=x)
    u2 = skfem.solve(A, b)
    assert abs(u - u2).max() < 1e-12
    pts = np.array([[0.3, 1.0, 1.7], [0.5, 0.5, 0.5]])
    assert abs(model.displacement(u, pts) - linear(pts)).max() < 1e-4 * 3e-3


def test_option_groups_and_flat_keywords_agree():
    """EFGOptions/CrackOptions give the model the flat keywords give; a flat
    keyword overrides its group; an unknown keyword is a TypeError."""
    m = grid(8, 4)
    crack = Crack(np.array([[1.05, 0.0], [1.05, 0.4]]), tips="end", name="c")
    efg = (0.5, 1.5, None, None)
    flat = Model(m, MAT, efg=efg, cracks=[crack], dmax=3.0, efg_gauss=3, criterion="visibility")
    grouped = Model(m, MAT, efg=efg, cracks=[crack],
                    efg_options=model_package.EFGOptions(dmax=3.0, gauss=3),
                    crack_options=model_package.CrackOptions(criterion="visibility"))
    assert flat.options == grouped.options
    assert abs(flat.stiffness() - grouped.stiffness()).max() == 0
    mixed = Model(m, MAT, efg=efg, efg_options=model_package.EFGOptions(dmax=3.0), dmax=2.5)
    assert mixed.options.efg.dmax == 2.5
    with pytest.raises(TypeError, match="unexpected keyword argument 'dmaxx'"):
        Model(m, MAT, dmaxx=3.0)
