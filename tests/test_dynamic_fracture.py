"""Dynamic fracture: moving-crack fields, the dynamic interaction integral,
Freund's suddenly loaded crack."""

import numpy as np
import pytest
import skfem

from skfem_efg import Elastic, Explicit, Load, Model, Step
from skfem_efg.fracture import CrackGrowth, SIFHistory
from skfem_efg.fracture.fields import (
    energy_release_rate,
    moving_crack_fields,
    moving_crack_stress,
    williams_displacement,
)
from skfem_efg.fracture.interaction import (
    Domain,
    Samples,
    interaction_integrals,
    sif_from_integrals,
)
from skfem_efg.geometry import Crack

STEEL = Elastic(E=200e9, nu=0.3, rho=7800.0, plane="strain")
CONCRETE = Elastic(E=31.37e9, nu=0.2, rho=2400.0, plane="stress")


def _points(n=60, seed=0):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.05, 1.0, n)
    th = rng.uniform(-0.99 * np.pi, 0.99 * np.pi, n)
    return r, th, r * np.cos(th), r * np.sin(th)


@pytest.mark.parametrize("mat", [STEEL, CONCRETE], ids=["strain", "stress"])
@pytest.mark.parametrize("frac", [0.2, 0.6, 0.9])
def test_moving_fields_gradients_hooke_and_motion(mat, frac):
    """∇u and ∇(u_,1) against central differences (h = 1e-6); Hooke's law
    on ∇u reproduces REFERENCES §6's closed-form stresses; the stresses
    satisfy σ_ij,j = ρv²u_i,11 (differences). Largest relative errors over
    the six cases, measured 2026-12-17 (docs/fracture.md's table): ∇u
    3.6e-9, ∇(u_,1) 9.8e-10, Hooke 2.1e-14, motion 7.4e-8; held at 1.5×."""
    v = frac * mat.c_R
    r, th, x1, x2 = _points()
    u, g, h1 = moving_crack_fields(x1, x2, v, mat)
    u11 = h1[:, :, 0]
    h = 1e-6
    for j, (dx, dy) in enumerate(((h, 0), (0, h))):
        up = moving_crack_fields(x1 + dx, x2 + dy, v, mat)[0]
        um = moving_crack_fields(x1 - dx, x2 - dy, v, mat)[0]
        assert np.abs((up - um) / (2 * h) - g[:, :, j]).max() < 5.4e-9 * np.abs(g).max()
    for j, (dx, dy) in enumerate(((h, 0), (0, h))):
        gp = moving_crack_fields(x1 + dx, x2 + dy, v, mat)[1]
        gm = moving_crack_fields(x1 - dx, x2 - dy, v, mat)[1]
        assert np.abs((gp - gm)[:, :, 0] / (2 * h) - h1[:, :, j]).max() < 1.4e-9 * np.abs(h1).max()

    def stress(a, b):
        gg = moving_crack_fields(a, b, v, mat)[1]
        eps = np.array([gg[:, 0, 0], gg[:, 1, 1], gg[:, 0, 1] + gg[:, 1, 0]])
        return np.einsum("ij,jmn->min", mat.D, eps)

    closed = moving_crack_stress(x1, x2, v, mat)
    np.testing.assert_allclose(stress(x1, x2), closed, atol=3.1e-14 * np.abs(closed).max())
    d1 = (stress(x1 + h, x2) - stress(x1 - h, x2)) / (2 * h)
    d2 = (stress(x1, x2 + h) - stress(x1, x2 - h)) / (2 * h)
    div = np.stack([d1[:, 0] + d2[:, 2], d1[:, 2] + d2[:, 1]], axis=1)
    assert np.abs(div - mat.rho * v**2 * u11).max() < 1.1e-7 * np.abs(div).max()


def test_moving_fields_tend_to_williams():
    """v = 10⁻³ c_s: the Williams displacements to O(v²/c²): measured
    2026-12-17 7.8e-7 (plane strain, either mode), G(v)/G(0) − 1 = 6.6e-7;
    held at 1.5×."""
    r, th, x1, x2 = _points()
    u = moving_crack_fields(x1, x2, 1e-3 * STEEL.c_s, STEEL)[0]
    for mode, (KI, KII) in enumerate(((1, 0), (0, 1))):
        w = williams_displacement(r, th, KI, KII, STEEL.mu, STEEL.kappa)
        assert np.abs(u[mode] - w).max() < 1.15e-6 * np.abs(w).max()
    G0 = energy_release_rate(1.0, 0.5, 0.0, STEEL)
    Gs = energy_release_rate(1.0, 0.5, 1e-3 * STEEL.c_s, STEEL)
    assert abs(Gs / G0 - 1) < 1.0e-6


def test_bad_speed():
    with pytest.raises(ValueError, match="crack speed"):
        moving_crack_fields(np.ones(1), np.ones(1), 1.01 * STEEL.c_R, STEEL)


def _grid(half=0.3, cells=40, order=8):
    g, w = np.polynomial.legendre.leggauss(order)
    e = np.linspace(-half, half, cells + 1)
    xs = ((e[:-1, None] + e[1:, None]) / 2 + (e[1] - e[0]) / 2 * g[None]).ravel()
    ws = np.tile((e[1] - e[0]) / 2 * w, cells)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    return np.array([X.ravel(), Y.ravel()]), np.outer(ws, ws).ravel()


@pytest.mark.parametrize("mat", [STEEL, CONCRETE], ids=["strain", "stress"])
@pytest.mark.parametrize("frac", [0.0, 0.3, 0.7])
def test_dynamic_interaction_integral_of_exact_moving_fields(mat, frac):
    """The steady fields of a crack running at v (K_I = 1, K_II = 0.4, with
    u̇ = −v u_,1, ü = v²u_,11) on a fine Gauss grid, in a rotated frame:
    the dynamic interaction integral with moving auxiliary fields and G(v)
    gives K back. Measured 2026-12-17, largest relative error of (K_I, K_II)
    on 16² points per cell: 8e-11 (v = 0), 4.8e-8 (0.3 c_R), 4.4e-7
    (0.7 c_R), held at 1.5× (6.6e-7 for all); the quadrature error it is (on
    8² points 5.8e-6 at 0.7 c_R) is docs/fracture.md's table. Without the
    inertia terms K is off by 2.0 % (plane strain) and 2.1 % (plane
    stress) at 0.3 c_R, asserted within 1.5× of 2.0 % either way. At v = 0
    the static fields with zero u̇, ü."""
    KI, KII, angle = 1.0, 0.4, 0.6
    v = frac * mat.c_R
    xl, wt = _grid(order=16)
    Q = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    x = Q @ xl
    if v == 0:
        from skfem_efg.fracture.fields import williams_gradient, williams_stress

        r, th = np.hypot(*xl), np.arctan2(xl[1], xl[0])
        Gl = williams_gradient(r, th, KI, KII, mat.mu, mat.kappa)
        Sv = williams_stress(r, th, KI, KII)
        Vl = np.zeros((2, wt.size))
        Al = np.zeros((2, wt.size))
        GVl = np.zeros((2, 2, wt.size))
    else:
        _, g, h1 = moving_crack_fields(xl[0], xl[1], v, mat)
        Gl = KI * g[0] + KII * g[1]
        eps = np.array([Gl[0, 0], Gl[1, 1], Gl[0, 1] + Gl[1, 0]])
        Sv = mat.D @ eps
        H = KI * h1[0] + KII * h1[1]  # ∇(u_,1)
        Vl = -v * Gl[:, 0]
        Al = v**2 * H[:, 0]
        GVl = -v * H
    G = np.einsum("ai,ijn,bj->abn", Q, Gl, Q)
    S = np.array([[Sv[0], Sv[2]], [Sv[2], Sv[1]]])
    S = np.einsum("ai,ijn,bj->abn", Q, S, Q)
    smp = Samples(x, wt, G, np.array([S[0, 0], S[1, 1], S[0, 1]]), np.zeros(wt.size, int),
                  Q @ Vl, np.einsum("ai,ijn,bj->abn", Q, GVl, Q), Q @ Al)
    dom = Domain(np.zeros(2), angle, 0.24)
    K = sif_from_integrals(interaction_integrals(dom, smp, mat, v), mat, v)
    np.testing.assert_allclose(K, [KI, KII], rtol=6.6e-7)
    if v > 0:  # static auxiliary fields on a running crack are wrong by O(v²)
        Ks = sif_from_integrals(interaction_integrals(dom, smp, mat, 0.0), mat, 0.0)
        assert abs(Ks[0] - KI) > 1e-3
        smp.vel = smp.vel_grad = smp.acc = None  # no inertia terms: off by O(v²)
        Kn = sif_from_integrals(interaction_integrals(dom, smp, mat, v), mat, v)
        if frac == 0.3:
            assert 0.020 / 1.5 < np.abs(np.asarray(Kn) / [KI, KII] - 1).max() < 1.5 * 0.0206


def test_freund_suddenly_loaded_crack():
    """Freund's K_I(t) on an EFG plate (121×41 nodes, h = 0.1, β₁ = 0.99),
    dynamic interaction integral with the ρü term, d = 2h and 3h, against
    the exact history over c_d(t − t₀) ∈ [10h, H = 40h]. Measured
    2026-12-17 (the tip rule round the tip): max error 1.87 % for d = 2h
    (at 10.9h), 0.78 % for 3h; the two d agree within 1.86 %; d = 1.5h:
    5.9 % (at 10.9h), 1.9 % from 16h on; held at 1.5× these (the issue's
    target was 5 % and 3 %). Before 10h the front, smeared over a few h by
    dispersion, is still passing: −17 % at 1.6h, −4.5 % (2h) / −6.4 % (3h)
    at 6.3h (docs/fracture.md's table,
    not asserted: the front's arrival, not accuracy). (The first measurement,
    1.3 % / 1.0 %, was of a plate whose tip cell missed half its area: the
    cut-cell fix of 7a46db7 moved it here.)"""
    from skfem_efg.problems.freund import freund_plate

    r = freund_plate(h=0.1, d_factors=(2.0, 3.0, 1.5))
    cd = r["material"].c_d
    s = cd * r["t"]
    win = (s >= 10 * r["h"]) & (s <= cd * r["window"] * (1 + 1e-9))
    assert win.sum() >= 10
    err = np.abs(r["KI"][win] / r["K_freund"][win, None] - 1).max(axis=0)
    assert err[0] < 1.5 * 0.0187 and err[1] < 1.5 * 0.0078 and err[2] < 1.5 * 0.059, err
    late = win & (s >= 16 * r["h"])
    assert np.abs(r["KI"][late, 2] / r["K_freund"][late] - 1).max() < 1.5 * 0.0192
    spread = np.abs(r["KI"][win, 0] / r["KI"][win, 1] - 1)
    assert spread.max() < 1.5 * 0.0186, spread
    assert np.all(np.isfinite(r["KI"]))


def test_sif_history_of_a_growing_crack_names_the_driver_history():
    """A SIFHistory recording a tip that a CrackGrowth driver moves stops
    with an error that points at the driver's own history (K at a running
    tip needs its speed, which only the driver knows)."""
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 11), np.linspace(-1, 1, 22))
    mat = Elastic(1.0, 0.3, 1.0, plane="strain")
    crack = Crack(np.array([[0.0, 0.0], [0.5, 0.0]]), tips="end", name="edge")
    model = Model(mesh, mat, efg=(None, None, -0.7, 0.7), cracks=[crack])
    f = (model.traction(lambda x: np.isclose(x[1], 1.0), (0.0, 1.0))
         + model.traction(lambda x: np.isclose(x[1], -1.0), (0.0, -1.0)))
    solver = Explicit.from_model(model, beta1=0.99, loads=[Load(f, Step())])
    sif = SIFHistory(model, [(crack, "end")], every=10)
    growth = CrackGrowth(model, K_Ic=0.5, speed=0.2 * mat.c_R, n_c=10, L_n=20)
    with pytest.raises(ValueError, match=r"do not move.*histories\['growth'\]"):
        solver.run(t_end=2.5, recorders=[sif], driver=growth)
