"""The static solve refuses a rigid-body motion its constraints leave free,
also when the load does no work on it (it used to return an arbitrary
multiple of the motion), and names the motion; problems constrained by
nodal D, by Dirichlet conditions of every method, by both, with cracks
and badly conditioned are solved. D must hold integer DOF indices (or be
a boolean mask), and x needs D."""

import warnings

import numpy as np
import pytest
import skfem
from conftest import grid

import skfem_efg.solvers.static as static
from skfem_efg import Dirichlet, Elastic, Model, solve
from skfem_efg.geometry import Crack

MAT = Elastic(1.0, 0.3)
HYBRID = (0.5, 1.5, None, None)
EFG_ALL = (None, None, None, None)
METHODS = ("lagrange", "penalty", "nitsche")
FREE = r"singular .* rigid-body motion is not constrained: "


def strip(efg, **kw) -> Model:
    """[0, 2] × [0, 1] in 8 × 4 cells with named sides."""
    m = grid().with_boundaries({"left": lambda x: np.isclose(x[0], 0.0),
                                "right": lambda x: np.isclose(x[0], 2.0),
                                "bottom": lambda x: np.isclose(x[1], 0.0),
                                "top": lambda x: np.isclose(x[1], 1.0)})
    return Model(m, MAT, efg=efg, **kw)


def rollers(model: Model, method: str) -> list:
    """u_x = 0 on x = 0 and u_y = 0 on y = 0 (EFG Dirichlet conditions)."""
    return [Dirichlet(model.efg_boundary("left"), 0.0, components="x", method=method,
                      material=MAT),
            Dirichlet(model.efg_boundary("bottom"), 0.0, components="y", method=method,
                      material=MAT)]


@pytest.fixture(params=[False, True], ids=["checked", "examined"])
def examined(request, monkeypatch):
    """'examined': every system goes through the free-motion examination
    (NEAR_SINGULAR = inf), as an ill-conditioned one does."""
    if request.param:
        monkeypatch.setattr(static, "NEAR_SINGULAR", np.inf)
    return request.param


# ------------------------------------------------------------- refused
@pytest.mark.parametrize("efg", [None, HYBRID], ids=["FE", "hybrid"])
def test_one_pin_leaves_the_rotation_free(efg):
    """The reported case: one pin at (0, 0.5), a pull on x = 2 that does no
    work on the rotation about the pin (u_y at the far corners was −4.9 and
    −5.2 in the hybrid model: an arbitrary rotation)."""
    model = strip(efg)
    K, f = model.stiffness(), model.traction("right", (1.0, 0.0))
    pin = model.dofs(nodes=[2])  # (0, 0.5)
    with pytest.raises(ValueError, match=FREE + r"the constraints \(D: 2 DOFs\) leave a "
                                              r"rigid-body rotation free \(fix a second point"):
        model.solve(K, f, D=pin)
    # a roller at (2, 0.5) takes the rotation: the answer is symmetric about y = 0.5
    far = int(np.argmin(np.hypot(model.mesh.p[0] - 2.0, model.mesh.p[1] - 0.5)))
    u = model.solve(K, f, D=np.concatenate([pin, model.dofs(nodes=[far], components="y")]))
    (ux0, ux1), (uy0, uy1) = model.displacement(u, np.array([[2.0, 2.0], [0.2, 0.8]]))
    assert ux0 > 1.0 and ux0 == pytest.approx(ux1, rel=1e-9) and uy0 == pytest.approx(-uy1)


@pytest.mark.parametrize("efg", [None, HYBRID], ids=["FE", "hybrid"])
def test_free_translations_are_named(efg):
    model = strip(efg)
    K, f = model.stiffness(), model.traction("right", (1.0, 0.0))
    with pytest.raises(ValueError, match=FREE + r"the constraints \(D: 5 DOFs\) leave a "
                                              r"translation in y free"):
        model.solve(K, f, D=model.dofs(facets="left", components="x"))
    with pytest.raises(ValueError, match=FREE + r"no constraint is given .* leaves translations "
                                              r"in x and y and a rigid-body rotation free"):
        model.solve(K, np.zeros(model.N))  # no load: it used to return u = 0


@pytest.mark.parametrize("method", METHODS)
def test_dirichlet_conditions_that_leave_a_rotation_free(method):
    """u_x = 0 on y = 0 and u_y = 0 on x = 0 leave the rotation about the
    origin free; the load (1, 0) on x = 2 with (0, 1/4) on y = 1 balances
    its moment, so it does no work on it."""
    model = strip(EFG_ALL)
    bcs = [Dirichlet(model.efg_boundary("bottom"), 0.0, components="x", method=method,
                     material=MAT),
           Dirichlet(model.efg_boundary("left"), 0.0, components="y", method=method,
                     material=MAT)]
    f = model.traction("right", (1.0, 0.0)) + model.traction("top", (0.0, 0.25))
    with pytest.raises(ValueError, match=FREE + rf"the constraints \(bcs: 2 {method}\) leave a "
                                              r"rigid-body rotation free"):
        model.solve(model.stiffness(), f, bcs=bcs)


def test_nodal_and_dirichlet_constraints_that_leave_a_translation_free():
    """FE on the left, EFG on the right: u_x = 0 at FE nodes of x = 0 (D)
    and on the EFG edge x = 2 (bcs) leave the y translation free."""
    model = strip((1.0, None, None, None))
    bc = Dirichlet(model.efg_boundary("right"), 0.0, components="x")
    with pytest.raises(ValueError, match=FREE + r"the constraints \(D: 5 DOFs; bcs: 1 "
                                              r"lagrange\) leave a translation in y free"):
        model.solve(model.stiffness(), model.traction("top", (1.0, 0.0)),
                    D=model.dofs(facets="left", components="x"), bcs=[bc])


def test_a_crack_that_cuts_a_block_free():
    """A crack through the body: the lower block is held on y = −1, the
    upper one is free; the message names the part."""
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, 11), np.linspace(-1, 1, 11))
    crack = Crack(np.array([[-1.0, 0.0], [1.0, 0.0]]), tips="none")
    model = Model(m, MAT, efg=EFG_ALL, cracks=[crack])
    K = model.stiffness()
    bottom = Dirichlet(model.efg_boundary(lambda x: np.isclose(x[1], -1.0)), 0.0)
    with pytest.raises(ValueError, match=FREE + r".*leave translations in x and y and a "
                                              r"rigid-body rotation of part 2 of 2"):
        model.solve(K, np.zeros(model.N), bcs=[bottom])
    top = Dirichlet(model.efg_boundary(lambda x: np.isclose(x[1], 1.0)), (0.0, 1e-3))
    u = model.solve(K, np.zeros(model.N), bcs=[bottom, top])
    uy = model.displacement(u, np.array([[0.0, 0.0], [0.5, -0.5]]))[1]
    assert uy == pytest.approx([1e-3, 0.0], abs=2e-5)


# ------------------------------------------------------------- solved
@pytest.mark.parametrize("method", METHODS)
def test_dirichlet_rollers_give_uniaxial_tension(method, examined):
    """u_x = 0 on x = 0, u_y = 0 on y = 0, pull 1 on x = 2: the exact
    u = (x, −ν y) (E = 1) to the method's accuracy."""
    model = strip(EFG_ALL)
    u = model.solve(model.stiffness(), model.traction("right", (1.0, 0.0)),
                    bcs=rollers(model, method))
    x = np.array([[2.0, 1.0, 0.5], [0.5, 1.0, 0.25]])
    exact = np.array([x[0], -MAT.nu * x[1]])
    assert abs(model.displacement(u, x) - exact).max() < 2e-3
    assert (u.multipliers is not None) == (method == "lagrange")


@pytest.mark.parametrize("efg", [None, HYBRID], ids=["FE", "hybrid"])
def test_nodal_rollers_give_uniaxial_tension(efg, examined):
    model = strip(efg)
    D = np.concatenate([model.dofs(facets="left", components="x"),
                        model.dofs(nodes=[0], components="y")])
    u = model.solve(model.stiffness(), model.traction("right", (1.0, 0.0)), D=D)
    x = np.array([[2.0, 1.0], [0.5, 1.0]])
    assert abs(model.displacement(u, x) - np.array([x[0], -MAT.nu * x[1]])).max() < 1e-3


def test_nodal_and_dirichlet_constraints_together(examined):
    """Clamped FE nodes on x = 0 (D) and u_y = 0 on the EFG part of y = 0
    (bcs, Lagrange) under a pull: solved, the clamp holds."""
    model = strip((1.0, None, None, None))
    bc = Dirichlet(model.efg_boundary(lambda x: np.isclose(x[1], 0.0) & (x[0] > 1.3)), 0.0,
                   components="y")
    u = model.solve(model.stiffness(), model.traction("right", (1.0, 0.0)),
                    D=model.dofs(facets="left"), bcs=[bc])
    assert np.all(np.isfinite(u)) and abs(u[model.dofs(facets="left")]).max() == 0.0
    assert model.displacement(u, np.array([[2.0], [0.5]]))[0, 0] > 1.5


def test_a_crack_that_does_not_cut_the_body_through(examined):
    """A centre crack in the EFG part of a plate held by a pin and a roller
    only (the fewest supports): solved, and the crack opens."""
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, 13), np.linspace(-1, 1, 13))
    m = m.with_boundaries({"top": lambda x: np.isclose(x[1], 1.0),
                           "bottom": lambda x: np.isclose(x[1], -1.0)})
    crack = Crack(np.array([[-0.31, 0.02], [0.31, 0.02]]), tips="both")
    model = Model(m, MAT, efg=(-0.7, 0.7, -0.7, 0.7), cracks=[crack], enrich="fleming")
    f = model.traction("top", (0.0, 1.0)) + model.traction("bottom", (0.0, -1.0))
    corners = [int(np.argmin(np.hypot(m.p[0] - a, m.p[1] + 1))) for a in (-1.0, 1.0)]
    D = np.concatenate([model.dofs(nodes=corners[:1]), model.dofs(nodes=corners[1:],
                                                                   components="y")])
    u = model.solve(model.stiffness(), f, D=D)
    opening = np.diff(model.displacement(u, np.array([[0.0, 0.0], [0.0, 0.04]]))[1])[0]
    assert np.all(np.isfinite(u)) and opening > 0


@pytest.mark.parametrize("bc, kw", [("penalty", dict(factor=1e8)), ("lagrange", dict(dmax=6.0))])
def test_badly_conditioned_but_constrained_systems_are_solved(bc, kw):
    """A clamped EFG cantilever with a penalty factor of 1e8, or supports of
    6 spacings (the scaled system's smallest singular value is 6e-12 and
    4e-13, below NEAR_SINGULAR: examined; the motions with little energy
    are a soft bending mode, and coefficient patterns the MLS smooths to a
    zero field): solved, with the energy error they had before the check
    (measured 0.200 and 3.74e-4), held at 1.5×."""
    from skfem_efg.problems.timoshenko import solve_efg

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # d_max 6 is large
        r = solve_efg(48, 12, bc=bc, **kw)
    assert r.energy_error < 1.5 * {"penalty": 0.200, "lagrange": 3.74e-4}[bc]


def test_the_check_keeps_the_answer():
    """The scaled factorization gives scikit-fem's condense answer."""
    model = strip(None)
    K, f = model.stiffness(), model.traction("right", (0.3, 1.0))
    D = model.dofs(facets="left")
    ref = skfem.solve(*skfem.condense(K, f, D=D))
    np.testing.assert_allclose(model.solve(K, f, D=D), ref, rtol=1e-10, atol=1e-12)


# ------------------------------------------------------------- D and x
@pytest.fixture
def fe():
    model = strip(None)
    D = np.concatenate([model.dofs(nodes=[2]), model.dofs(nodes=[0], components="x")])
    return model, model.stiffness(), model.traction("right", (1.0, 0.0)), D


def test_float_dofs_are_refused_unless_integral(fe):
    """D + 0.3 used to be truncated to D silently."""
    model, K, f, D = fe
    with pytest.raises(ValueError, match=r"solve: D must hold integer DOF indices, got "
                                         r"non-integer values \[4\.3, 5\.3, 0\.3\]"):
        solve(K, f, D=D.astype(float) + 0.3)
    with pytest.raises(ValueError, match=r"D must hold integer DOF indices .* got <U1"):
        solve(K, f, D=np.array(["4"]))
    u = solve(K, f, D=D)
    # integral floats (np.concatenate with an empty list makes them) are indices
    np.testing.assert_array_equal(solve(K, f, D=np.concatenate([D, []])), u)


def test_a_boolean_mask_selects_its_dofs(fe):
    """A mask used to be read as the DOFs 0 and 1."""
    model, K, f, D = fe
    mask = np.zeros(model.N, dtype=bool)
    mask[D] = True
    np.testing.assert_array_equal(solve(K, f, D=mask), solve(K, f, D=D))
    with pytest.raises(ValueError, match=r"a boolean mask D must have shape \(90,\), got \(4,\)"):
        solve(K, f, D=mask[:4])


def test_x_without_d_is_refused(fe):
    """x holds the values at D; without D it used to be ignored."""
    model, K, f, D = fe
    with pytest.raises(ValueError, match=r"solve: x holds the values at the prescribed DOFs D "
                                         r"and is not read without D"):
        solve(K, f, x=np.ones(model.N))
    x = np.zeros(model.N)
    x[D] = 1e-3  # a rigid shift of the supports: the same strain
    u = solve(K, f, D=D, x=x)
    np.testing.assert_allclose(u[D], 1e-3)
