"""Cracks, cavities, visibility, enrichment and static stress intensity
factors (first part of the crack issue)."""

import numpy as np
import pytest
import skfem
from conftest import grid

from skfem_efg import Dirichlet, EFGBasis, Elastic, Model, geometry
from skfem_efg.bases.visibility import blocked
from skfem_efg.fracture import equivalent_k, kink_angle, stress_intensity
from skfem_efg.fracture.fields import williams_displacement, williams_gradient, williams_stress
from skfem_efg.fracture.interaction import Domain, Samples, interaction_integrals
from skfem_efg.geometry import Circle, Crack, Rectangle, Union
from skfem_efg.problems.edge_crack import F_STAR, sent
from skfem_efg.problems.edge_crack import tada_sent_factor as tada_F

STRAIN = Elastic(1.0, 0.3, plane="strain")


# ---------------------------------------------------------------- geometry
def test_crack_validation():
    with pytest.raises(ValueError, match="zero length"):
        Crack(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))
    with pytest.raises(ValueError, match="intersects itself"):
        Crack(np.array([[0, 0], [2, 0], [2, 1], [1, -1.0]]))
    with pytest.raises(ValueError, match="tips"):
        Crack(np.array([[0, 0], [1, 0.0]]), tips="left")
    with pytest.raises(ValueError, match="shape"):
        Crack(np.array([0.0, 1.0]))
    c = Crack(np.array([[0, 0], [1, 0], [2, 1.0]]), tips="both")
    (p0, d0), (p1, d1) = c.tip_points
    assert np.allclose(p0, [0, 0]) and np.allclose(d0, [-1, 0])
    assert np.allclose(d1, np.array([1, 1]) / np.sqrt(2))
    assert c.length == pytest.approx(1 + np.sqrt(2))


def test_segment_crossings_one_against_many():
    """segments_cross_many: a proper crossing, a T, a shared end, a
    collinear overlap count; parallel, collinear-apart and near misses do
    not; a 199-segment zigzag with a hook back across its segment 3 is
    refused naming segments 3 and 201."""
    a, b = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    c = np.array([[1, -1], [1, 0], [2, 0], [1, 0], [0, 1], [3, 0], [1, 1e-6]], dtype=float)
    d = np.array([[1, 1], [1, 1], [3, 1], [3, 0], [2, 1], [4, 0], [1, 1]], dtype=float)
    hit = geometry.segments_cross_many(a, b, c, d)
    assert hit.tolist() == [True, True, True, True, False, False, False]
    assert hit.tolist() == [geometry.segments_cross(a, b, ci, di) for ci, di in zip(c, d)]
    x = np.arange(200) * 0.1
    zig = np.column_stack([x, 0.05 * (np.arange(200) % 2)])
    back = np.vstack([zig, [[19.9, 1.0], [0.35, 1.0], [0.35, -1.0]]])  # 201 crosses 3
    Crack(zig)
    with pytest.raises(ValueError, match=r"segments 3 and 201"):
        Crack(back)
    # every pair at once (broadcast) equals one against many, row by row
    S0, S1 = back[:-1], back[1:]
    every = geometry.segments_cross_many(S0[:, None], S1[:, None], S0[None], S1[None])
    assert every.shape == (S0.shape[0], S0.shape[0])
    for i in (0, 3, 100, 201):
        assert every[i].tolist() == geometry.segments_cross_many(S0[i], S1[i], S0, S1).tolist()
    assert np.array_equal(every, every.T) and every[3, 201]
    # a long zigzag (3000 segments) is checked in row blocks: the first
    # crossing pair in row order is named
    x = np.arange(3001) * 0.01
    long = np.column_stack([x, 0.005 * (np.arange(3001) % 2)])
    Crack(long)
    with pytest.raises(ValueError, match=r"segments 1500 and 3002"):
        Crack(np.vstack([long, [[x[-1], 1.0], [x[1500] + 0.002, 1.0], [x[1500] + 0.002, -1.0]]]))


def test_visibility_rules():
    c = Crack(np.array([[-1.0, 0.0], [0.0, 0.0], [1.0, 1.0]]), tips="both")
    P = np.array([[-0.5, -0.5, 0.5, -1.5, 0.5, -0.5, -0.5], [0.5, 0.5, 0.8, 0.0, 0.5, 0.0, 0.3]])
    Q = np.array([[-0.5, 0.3, 0.5, -1.2, 0.3, -0.2, -0.5], [-0.5, -0.2, 0.2, 0.0, 0.7, 0.0, 0.1]])
    got = blocked(P, Q, [c])
    # crossing; crossing the first segment; crossing the kinked second one;
    # beyond the start tip; parallel above; along the crack line (a point on
    # the line belongs to the left side, both ends on it); same side
    assert got.tolist() == [True, True, True, False, False, False, False]
    # a segment through the interior vertex (0, 0) is blocked exactly once
    assert blocked(np.array([[-0.5], [0.5]]), np.array([[0.5], [-0.5]]), [c])[0]
    # through a tip: not blocked
    assert not blocked(np.array([[-1.0], [0.5]]), np.array([[-1.0], [-0.5]]), [c])[0]


def test_cavities():
    rect, circ = Rectangle(0, 0, 1, 1), Circle(2, 0.5, 0.5)
    tunnel = Union((Rectangle(0, 0, 1, 1), Circle(0.5, 1.0, 0.5)))
    x = np.array([[0.5, 2.0, 0.5, 0.5], [0.5, 0.5, 1.3, 1.6]])
    assert rect.contains(x).tolist() == [True, False, False, False]
    assert circ.contains(x).tolist() == [False, True, False, False]
    assert tunnel.contains(x).tolist() == [True, False, True, False]
    P = np.array([[-1.0, -1.0, 1.5, 2.0], [0.5, 2.0, -1.0, -1.0]])
    Q = np.array([[3.0, 3.0, 1.5, 2.0], [0.5, 2.0, 2.0, 2.0]])
    assert blocked(P, Q, cavities=[rect]).tolist() == [True, False, False, False]
    assert blocked(P, Q, cavities=[circ]).tolist() == [True, False, False, True]
    assert blocked(P, Q, cavities=[tunnel]).tolist() == [True, False, False, False]
    with pytest.raises(ValueError):
        Rectangle(1, 0, 0, 1)
    with pytest.raises(ValueError):
        Circle(0, 0, -1)


# -------------------------------------------------------------- visibility
def through_crack_model(n=21):
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, n + 1), np.linspace(-1, 1, n + 1))
    crack = Crack(np.array([[-1.0, 0.0], [1.0, 0.0]]), tips="none")
    return m, crack


def test_visibility_keeps_consistency_and_cuts_the_support():
    m, _ = through_crack_model()
    crack = Crack(np.array([[-1.0, 0.0], [0.0, 0.0]]), tips="end")
    from skfem_efg.bases.discontinuity import Discontinuities

    b = EFGBasis(m, discontinuities=Discontinuities([crack], criterion="visibility"))
    X = np.where(b.nbr >= 0, m.p[0, np.maximum(b.nbr, 0)], 0.0)
    assert abs(b.phi.sum(axis=1) - 1).max() < 1e-12
    assert abs(np.einsum("gk,gkq->gq", X, b.phi) - b.xq[..., 0]).max() < 1e-12
    assert abs(np.einsum("gk,gkq->gq", X, b.dphi[0]) - 1).max() < 1e-11
    above = (m.p[1, np.maximum(b.nbr, 0)] > 0) & (m.p[0, np.maximum(b.nbr, 0)] < -0.05)
    below = (b.xq[..., 1] < 0) & (b.xq[..., 0] < -0.05)
    leak = b.phi * (above[:, :, None] & below[:, None, :] & (b.nbr >= 0)[:, :, None])
    assert np.all(leak == 0)


def test_two_blocks_separated_by_a_crack():
    """A crack through the body: each block carries its own uniaxial-stress
    field (traction-free crack faces), reproduced to quadrature accuracy
    (measured 8.6e-4: the cells the crack cuts in half)."""
    m, crack = through_crack_model()
    nu_ = STRAIN.nu / (1 - STRAIN.nu)

    def exact(x):
        up = x[1] > 0
        return np.where(up, np.array([1e-3 + 2e-3 * x[0], -nu_ * 2e-3 * x[1]]),
                        np.array([-1e-3 - 1e-3 * x[0], 0.5e-3 + nu_ * 1e-3 * x[1]]))

    model = Model(m, STRAIN, efg=(None, None, None, None), cracks=[crack])
    u = model.solve(model.stiffness(), np.zeros(model.N),
                    bcs=[Dirichlet(model.efg_boundary(m.boundary_facets()), exact)])
    rng = np.random.default_rng(0)
    x = np.array([rng.uniform(-0.95, 0.95, 300), rng.uniform(-0.95, 0.95, 300)])
    x = x[:, abs(x[1]) > 1e-3]
    assert abs(model.displacement(u, x) - exact(x)).max() < 2e-3 * 3e-3


def test_cavity_removes_nodes_and_points():
    m = grid(16, 16, L=2.0, H=2.0)
    hole = Circle(1.0, 1.0, 0.3)
    b = EFGBasis(m, cavities=[hole])
    inside = hole.contains(m.p)
    assert not np.isin(np.nonzero(inside)[0], b.nodes).any()
    area = b.dx.sum()
    assert area == pytest.approx(4.0 - np.pi * 0.09, rel=0.02)  # Gauss points dropped
    assert np.all(b.dx[hole.contains(np.moveaxis(b.xq, -1, 0))] == 0)
    assert abs(b.phi.sum(axis=1)[b.dx > 0] - 1).max() < 1e-12


# ----------------------------------------------------------- enrichment
@pytest.mark.parametrize("enrich", ["sqrt-r", "fleming"])
def test_blended_enrichment_keeps_linear_consistency(enrich):
    m = grid(20, 20, L=2.0, H=2.0)
    crack = Crack(np.array([[0.0, 1.05], [1.02, 1.05]]), tips="end")
    b = EFGBasis(m, cracks=[crack], enrich=enrich, dmax=3.0)
    X = np.where(b.nbr >= 0, m.p[0, np.maximum(b.nbr, 0)], 0.0)
    Y = np.where(b.nbr >= 0, m.p[1, np.maximum(b.nbr, 0)], 0.0)
    assert abs(b.phi.sum(axis=1) - 1).max() < 1e-11
    assert abs(np.einsum("gk,gkq->gq", Y, b.phi) - b.xq[..., 1]).max() < 1e-11
    for k, (ex, ey) in enumerate([(1, 0), (0, 1)]):
        assert abs(np.einsum("gk,gkq->gq", X, b.dphi[k]) - ex).max() < 1e-9
        assert abs(np.einsum("gk,gkq->gq", Y, b.dphi[k]) - ey).max() < 1e-9


@pytest.mark.parametrize("criterion", ["diffraction", "visibility"])
def test_sqrt_r_basis_reproduces_sqrt_r(criterion):
    """Inside r₁ the [1, x, y, √r] MLS functions reproduce √r and its
    gradient (x − x_t)/(2 r^{3/2}) exactly, with either criterion (measured
    1.6e-15 and 1.3e-13 relative): the enriched kernel is right, so what
    the √r basis misses on cracks is the basis' own limit (docs/theory.md)."""
    from skfem_efg.bases.discontinuity import Discontinuities

    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, 42), np.linspace(-1, 1, 42))
    crack = Crack(np.array([[-1.0, 0.0], [0.0, 0.0]]), tips="end")
    disc = Discontinuities([crack], enrich="sqrt-r", criterion=criterion,
                           enrich_radius=(0.3, 0.4))
    b = EFGBasis(m, discontinuities=disc, dmax=2.5)
    rng = np.random.default_rng(1)
    x = np.array([rng.uniform(-0.2, 0.2, 300), rng.uniform(-0.2, 0.2, 300)])
    x = x[:, np.abs(x[1]) > 1e-3]
    d = b.mls_at(x)
    S = np.where(d.nbr >= 0, np.sqrt(np.hypot(*m.p))[np.maximum(d.nbr, 0)], 0.0)
    r = np.hypot(*x)
    assert abs(d.phi[:, :, 0].sum(axis=1) - 1).max() < 1e-13
    assert abs(np.einsum("gk,gk->g", S, d.phi[:, :, 0]) - np.sqrt(r)).max() < 1e-13
    exact = x / (2 * r**1.5)
    for k in range(2):
        got = np.einsum("gk,gk->g", S, d.dphi[k, :, :, 0])
        assert abs(got - exact[k]).max() < 1e-11 * abs(exact).max()


# ------------------------------------------------------------------ fields
@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_williams_fields(plane):
    mat = Elastic(2.0, 0.3, plane=plane)
    rng = np.random.default_rng(0)
    x = np.array([rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50)])
    r, th = np.hypot(*x), np.arctan2(x[1], x[0])
    h = 1e-6
    for KI, KII in ((1, 0), (0, 1), (0.7, -0.4)):
        def u(p, KI=KI, KII=KII):
            return williams_displacement(np.hypot(*p), np.arctan2(p[1], p[0]), KI, KII,
                                         mat.mu, mat.kappa)

        G = williams_gradient(r, th, KI, KII, mat.mu, mat.kappa)
        fd = np.array([[(u(x + e)[i] - u(x - e)[i]) / (2 * h) for e in
                        (np.array([[h], [0]]), np.array([[0], [h]]))] for i in range(2)])
        assert abs(fd - G).max() < 1e-8 * abs(G).max()
        sig = mat.D @ np.array([G[0, 0], G[1, 1], G[0, 1] + G[1, 0]])
        assert abs(sig - williams_stress(r, th, KI, KII)).max() < 1e-13 * abs(sig).max()


def test_kink_angle_and_equivalent_k():
    KI = np.array([1.0, 1.0, 1.0, 0.0, 1.0])
    KII = np.array([0.5, 1.0, 2.0, 1.0, 0.0])
    np.testing.assert_allclose(np.degrees(kink_angle(KI, KII)),
                               [-40.21, -53.13, -61.34, -70.53, 0.0], atol=5e-3)
    np.testing.assert_allclose(equivalent_k(KI, KII), [1.2828, 1.7889, 2.9005, 1.1547, 1.0],
                               atol=5e-5)
    assert kink_angle(1.0, -1.0) == pytest.approx(-kink_angle(1.0, 1.0))


def test_interaction_integral_of_the_exact_field():
    """Exact Williams fields on a fine Gauss grid in the crack frame (the tip
    at a grid corner): K back to round-off, for a rotated frame too."""
    KI, KII = 1.0, 0.5
    g, w = np.polynomial.legendre.leggauss(8)
    e = np.linspace(-0.3, 0.3, 41)
    xs = ((e[:-1, None] + e[1:, None]) / 2 + (e[1] - e[0]) / 2 * g[None]).ravel()
    ws = np.tile((e[1] - e[0]) / 2 * w, 40)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    x, wt = np.array([X.ravel(), Y.ravel()]), np.outer(ws, ws).ravel()
    for angle in (0.0, 0.7):  # a rotated crack frame: the fields rotate with it
        Q = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        xl = x.copy()
        x_glob = Q @ xl
        r, th = np.hypot(*xl), np.arctan2(xl[1], xl[0])
        Gl = williams_gradient(r, th, KI, KII, STRAIN.mu, STRAIN.kappa)
        Sl = williams_stress(r, th, KI, KII)
        G = np.einsum("ai,ijn,bj->abn", Q, Gl, Q)
        S = np.array([[Sl[0], Sl[2]], [Sl[2], Sl[1]]])
        S = np.einsum("ai,ijn,bj->abn", Q, S, Q)
        dom = Domain(np.zeros(2), angle, 0.24)  # kinks of q on grid lines
        smp = Samples(x_glob, wt, G, np.array([S[0, 0], S[1, 1], S[0, 1]]),
                      np.zeros(wt.size, dtype=int))
        I = interaction_integrals(dom, smp, STRAIN)
        np.testing.assert_allclose(0.5 * STRAIN.E_prime * I, [KI, KII], rtol=1e-8)


def williams_patch(n=41, dmax=2.0, enrich=None, mat=STRAIN, **model_kw):
    """Williams field (K_I = 1, K_II = 0.5) imposed (Lagrange) on the boundary
    of an (n+1)²-node patch with a crack from the edge to the centre."""
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, n + 1), np.linspace(-1, 1, n + 1))
    crack = Crack(np.array([[-1.0, 0.0], [0.0, 0.0]]), tips="end")
    KI, KII = 1.0, 0.5

    def exact(x):
        return williams_displacement(np.hypot(x[0], x[1]), np.arctan2(x[1], x[0]), KI, KII,
                                     mat.mu, mat.kappa)

    model = Model(m, mat, efg=(None, None, None, None), cracks=[crack], dmax=dmax,
                  enrich=enrich, **model_kw)
    u = model.solve(model.stiffness(), np.zeros(model.N),
                    bcs=[Dirichlet(model.efg_boundary(m.boundary_facets()), exact)])
    return model, u, crack, 2.0 / n


# Measured K errors % (K_I, K_II) on the 42²-node patch, diffraction, q
# smooth from the tip, the tip rule round the tip, for d = 3, 4, 6, 8 Δx
# (2026-12-17):
# linear, d_max 2:   (1.91, 2.00) (1.48, 1.54) (1.17, 1.13) (1.06, 0.98)
# linear, d_max 3.5: (1.66, 1.20) (1.27, 1.11) (0.99, 0.82) (0.90, 0.72)
# √r, d_max 2.5:     (−0.54, 0.34) (0.13, 0.46) (0.86, 0.56) (1.11, 0.61)
# √r, d_max 3.5:     (0.35, 0.28) (0.02, 0.22) (0.40, 0.26) (0.52, 0.29)
#   (82² nodes:      see docs/theory.md, theory-williams-patch)
# Fleming, d_max 3:  (0.21, 0.18) (0.12, 0.11) (0.05, 0.05) (0.03, 0.03)
# With visibility instead (the seed's criterion) Fleming stays at ~0.5–1 %,
# √r (d_max 2.5) at −3.8 … −0.03 %, worse with larger d_max.
D_FACTORS = (3, 4, 6, 8)


@pytest.mark.parametrize("kw, far, near", [
    (dict(dmax=3.5), 0.0148, 0.0249), (dict(dmax=3.5, enrich="sqrt-r"), 0.006, 0.005),
    (dict(dmax=3.0, enrich="fleming"), 0.0008, 0.0025)],
    ids=["linear", "sqrt-r", "fleming"])
def test_williams_patch(kw, far, near):
    """Williams field (K_I = 1, K_II = 0.5) imposed (Lagrange) on the boundary
    of a 42²-node patch with a crack from the edge to the centre: within
    ``far`` for d = 6, 8 Δx, within ``near`` for d = 3, 4 Δx (measured values
    above, re-measured 2026-12-17; each bound ≤ 1.5× the largest error it
    holds, e.g. Fleming 0.21 % near, 0.05 % far). The √r basis misses the
    issue's 0.3 % here (0.52 % at d = 8Δx) and reaches it on 82² nodes
    (:func:`test_williams_patch_sqrt_r_fine`); prescribed displacements hide its stiff tip, see
    :func:`test_single_edge_crack_sqrt_r`."""
    model, u, crack, h = williams_patch(**kw)
    for f in D_FACTORS:
        tol = far if f >= 6 else near
        KI, KII = stress_intensity(model, u, crack, d=f * h)
        assert KI == pytest.approx(1.0, rel=tol) and KII == pytest.approx(0.5, rel=tol), f


# --------------------------------------------------------------- bad input
def test_bad_cracks_and_domains():
    m = grid(12, 12, L=2.0, H=2.0)
    with pytest.raises(ValueError, match="leaves the body"):
        Model(m, STRAIN, efg=(None, None, None, None),
              cracks=[Crack(np.array([[1.0, 1.0], [3.0, 1.0]]))])
    with pytest.raises(ValueError, match="EFG region"):
        Model(m, STRAIN, efg=(None, 1.0, None, None),
              cracks=[Crack(np.array([[0.5, 1.05], [1.5, 1.05]]))])
    a = Crack(np.array([[0.2, 1.0], [1.0, 1.0]]), name="a")
    with pytest.raises(ValueError, match="overlap"):
        Model(m, STRAIN, efg=(None, None, None, None),
              cracks=[a, Crack(np.array([[0.5, 0.5], [0.5, 1.5]]), name="b")])
    b = Crack(np.array([[1.3, 0.3], [1.3, 0.9]]), name="b")
    model = Model(m, STRAIN, efg=(None, None, None, None), cracks=[a, b])
    u = np.zeros(model.N)
    with pytest.raises(ValueError, match="reaches crack 'b'"):
        stress_intensity(model, u, a, "end", d=0.35, others=[a, b])
    with pytest.raises(ValueError, match="leaves the body"):
        stress_intensity(model, u, a, "start", d=0.5)
    with pytest.raises(ValueError, match="no tip"):
        stress_intensity(model, u, Crack(np.array([[0.2, 1.0], [1.0, 1.0]]), tips="end"),
                         "start")


def test_single_edge_crack_fleming():
    """SENT, plane strain, H/W = 2, 40 cells across, Fleming basis with the
    diffraction criterion, d = 6Δx, against Tada's F (itself within 0.5 %
    for α ≤ 0.6). Measured 2026-12-17: −0.30, −0.03, +0.33, −0.14, +0.04 %
    for α = 0.2 … 0.6, so within 0.33 %; held at 1.5× that: 0.50 %."""

    for alpha in (0.2, 0.3, 0.4, 0.5, 0.6):
        KI, _, _ = sent(40, "fleming", 3.0, alpha=alpha, dfac=6.0)
        err = KI / (np.sqrt(np.pi * alpha) * tada_F(alpha)) - 1
        assert abs(err) < 0.0050, (alpha, err)



@pytest.mark.slow
def test_williams_patch_sqrt_r_fine():
    """The √r basis (d_max 3.5, diffraction) on an 82²-node Williams patch:
    K_I, K_II for d = 3 … 8Δx measured 2026-12-17 ≤ 0.30 % (K_I −0.30 % at
    4Δx: at the issue's 0.3 %, ≤ 0.25 % before the tip rule; table
    theory-williams-patch); held at 1.5×: 0.45 %. 65 s on 2 busy cores."""
    model, u, crack, h = williams_patch(n=81, dmax=3.5, enrich="sqrt-r")
    for f in D_FACTORS:
        KI, KII = stress_intensity(model, u, crack, d=f * h)
        assert KI == pytest.approx(1.0, rel=0.0045) and KII == pytest.approx(0.5, rel=0.0045), f


SQRT_R_SENT = {0.2: -0.0273, 0.3: -0.0255, 0.4: -0.0247, 0.5: -0.0340, 0.6: -0.0395}


@pytest.mark.parametrize("alpha", list(SQRT_R_SENT))
def test_single_edge_crack_sqrt_r(alpha):
    """SENT as :func:`test_single_edge_crack_fleming` with the seed's √r basis
    (d_max 3.5, its best setting): K_I is *below* Tada for α = 0.2 … 0.6.
    Measured 2026-12-17: −2.73, −2.55, −2.47, −3.40, −3.95 % (−2.68,
    −1.31, −2.36, −3.02, −3.10 % before the diffraction round-off fix), so
    it misses the issue's 1 %; each held between 1/1.5 and 1.5× its value.
    A single radial √r term has no angular shape: with diffraction weights
    (continuous at the tip) its MLS coefficient is the same on both faces,
    the faces open only by the weights' jump, which vanishes at the tip,
    and the tip is too stiff; with visibility the shadow lines ahead of the
    tip make K depend on d (docs/theory.md, table theory-sent)."""
    KI, _, _ = sent(40, "sqrt-r", 3.5, alpha=alpha, dfac=6.0)
    err = KI / (np.sqrt(np.pi * alpha) * tada_F(alpha)) - 1
    want = SQRT_R_SENT[alpha]
    assert 1.5 * want < err < want / 1.5, (alpha, err)


def test_small_efg_patch_in_fe_equals_large_efg_region():
    """SENT with EFG only in |y| < 0.3W (FE and interface cells around)
    against EFG in |y| < 0.7W: the same K to 0.5 % (measured 0.01–0.06 %)."""
    big, _, _ = sent(20, "fleming", 3.0)
    small, _, _ = sent(20, "fleming", 3.0, band=0.3)
    assert small == pytest.approx(big, rel=0.005)


def inclined_centre_crack(beta):
    """Centre crack of length 2a at β to the x-axis in a 20a × 20a plate
    under σ_yy = 1 (FE far field, graded; EFG with the Fleming basis near
    the crack), d = 6h: K_I / (√(πa) cos²β) − 1 and K_II / (√(πa) sin β
    cos β) − 1 (None at β = 0) at the start and end tips."""
    a, W, h = 1.0, 10.0, 0.05
    fine = np.arange(-1.5, 1.5 + 1e-9, h)
    out, step = [1.5], h
    while out[-1] < W - 1e-9:
        step *= 1.25
        out.append(min(W, out[-1] + step))
    c = np.unique(np.round(np.concatenate([-np.array(out[::-1]), fine, np.array(out)]), 9))
    m = skfem.MeshQuad.init_tensor(c, c)
    b = np.radians(beta)
    d = a * np.array([np.cos(b), np.sin(b)])
    crack = Crack(np.array([-d, d]) + np.array([1e-3, 1.3e-3]), tips="both")
    model = Model(m, STRAIN, efg=(-1.4, 1.4, -1.4, 1.4), cracks=[crack], enrich="fleming",
                  dmax=3.0)
    f = (model.traction(lambda x: np.isclose(x[1], W), (0.0, 1.0))
         + model.traction(lambda x: np.isclose(x[1], -W), (0.0, -1.0)))
    bl = int(np.argmin(np.hypot(m.p[0] + W, m.p[1] + W)))
    br = int(np.argmin(np.hypot(m.p[0] - W, m.p[1] + W)))
    D = np.concatenate([model.dofs(nodes=[bl]), model.dofs(nodes=[br], components="y")])
    u = model.solve(model.stiffness(), f, D=D)
    k0 = np.sqrt(np.pi * a)
    errs = []
    for which in ("start", "end"):
        KI, KII = stress_intensity(model, u, crack, which, d=6 * h)
        errs.append((KI / (k0 * np.cos(b) ** 2) - 1,
                     KII / (k0 * np.sin(b) * np.cos(b)) - 1 if beta else abs(KII) / k0))
    return np.array(errs)


@pytest.mark.parametrize("beta", [0, 30, 45, 60])
def test_inclined_centre_crack(beta):
    """K_I = √(πa) cos²β, K_II = √(πa) sin β cos β (infinite plate) at
    both tips of :func:`inclined_centre_crack`. Measured 2026-12-17:
    K_I +1.16 … +1.33 %, K_II +0.87 … +1.04 % over β = 0 … 60° (the
    finite plate alone adds ≈ +0.6 %); held at 1.5× the largest: 2.0 %;
    K_II at β = 0 is 0 to 0.2 % of √(πa)."""
    e = inclined_centre_crack(beta)
    assert np.all(abs(e) < 0.020), e


def test_degenerate_cells_are_refused():
    c = np.array([0.0, 0.5, 0.5 + 1e-12, 1.0])
    m = skfem.MeshQuad.init_tensor(c, c)
    with pytest.raises(ValueError, match="degenerate"):
        Model(m, STRAIN)


def test_diffraction_weights_are_continuous_around_the_tip():
    """f → 1 where the blocked segment grazes the tip; f = 0 where a
    segment without a tip blocks; f = ((s₁+s₂)/s₀)^λ and its gradient by FD."""
    from skfem_efg.bases.visibility import crack_diffraction
    from skfem_efg.geometry import crack_segment_table

    c = Crack(np.array([[-1.0, 0.0], [0.0, 0.0]]), tips="end")
    table = crack_segment_table([c])
    node = np.array([[-0.2, 0.3]])
    # points below the crack, approaching the grazing line through the tip
    xs = np.array([[0.15, -0.3], [0.19, -0.3], [0.199, -0.3], [0.3, -0.3], [-0.5, -0.3]])
    F, FX, FY = crack_diffraction(node, xs[None], np.zeros((1, 1), dtype=np.int64), table,
                                  np.ones((1, len(table)), dtype=bool), 2.0)
    f = F[0, 0]
    # the ray node → tip continues to (0.2, −0.3): points 0-2 approach it
    assert f[3] == 1.0 and f[4] > f[0]  # beyond the grazing line: visible
    s0 = np.hypot(*(xs[0] - node[0]))
    s1, s2 = np.hypot(*node[0]), np.hypot(*xs[0])
    assert f[0] == pytest.approx(((s1 + s2) / s0) ** 2, rel=1e-12)
    assert f[0] > f[1] > f[2] > 1.0 and f[2] - 1 < 1e-4
    h = 1e-7
    for k, e in enumerate((np.array([h, 0]), np.array([0, h]))):
        Fp, _, _ = crack_diffraction(node, (xs[:1] + e)[None], np.zeros((1, 1), dtype=np.int64),
                                     table, np.ones((1, len(table)), dtype=bool), 2.0)
        Fm, _, _ = crack_diffraction(node, (xs[:1] - e)[None], np.zeros((1, 1), dtype=np.int64),
                                     table, np.ones((1, len(table)), dtype=bool), 2.0)
        fd = (Fp[0, 0, 0] - Fm[0, 0, 0]) / (2 * h)
        assert fd == pytest.approx((FX, FY)[k][0, 0, 0], rel=1e-5)
    through = Crack(np.array([[-1.0, 0.0], [1.0, 0.0]]), tips="none")
    F2, _, _ = crack_diffraction(node, xs[None], np.zeros((1, 1), dtype=np.int64),
                                 crack_segment_table([through]), np.ones((1, 1), dtype=bool), 2.0)
    assert np.all(F2 == 0)


def test_diffraction_patch():
    """The diffraction criterion on the Williams patch, linear basis,
    d_max 3.5, d = 3…8Δx: measured 2026-12-17 ≤ 1.66 % (the values above
    :data:`D_FACTORS`); held at 1.5×: 2.5 %. The functions of every cell in
    use (the Gauss part's live slots, the cut part) sum to 1."""
    model, u, crack, h = williams_patch(dmax=3.5, criterion="diffraction")
    live = model.cache.efg_live
    for b, rows in ((model.efg, live), (model.efg_cut, slice(None))):
        assert abs(b.phi[rows].sum(axis=1) - 1).max() < 1e-12
    for f in D_FACTORS:
        KI, KII = stress_intensity(model, u, crack, d=f * h)
        assert KI == pytest.approx(1.0, rel=0.025) and KII == pytest.approx(0.5, rel=0.025)


def hole_stress(r, cavity_criterion="auto"):
    """σ_xx at (0, r) by a hole of radius a = 0.1 in an 8 × 8 plate under
    σ_xx = 1 (plane stress, graded FE far field, EFG d_max 2.5 around the
    hole; the cavity's weights by ``cavity_criterion``)."""
    from skfem_efg.problems.kirsch import hole_stress as plate

    return plate(r, 0.1, 0.02, 0.6, 4.0, 1.2, 0.5, dmax=2.5, cavity_criterion=cavity_criterion)


def test_circular_hole_stress_concentration():
    """Kirsch: σ_xx = σ(1 + ½(a/r)² + 3/2(a/r)⁴) on the y-axis by the hole
    of :func:`hole_stress`. Measured 2026-12-17: 2.977 at r = 1.001a
    (−0.53 % against Kirsch's 2.993 there), −0.006 % at r = 1.05a, −0.19 %
    at 1.1a (−1.72, −0.52, −0.12 % when the cut cells' Gauss points
    inside the hole were just dropped); held at 1.5×: 0.80 %, 0.05 % (at
    least) and 0.29 %."""
    from skfem_efg.problems.kirsch import kirsch

    r = np.array([0.1001, 0.105, 0.11])
    err = np.abs(hole_stress(r) / kirsch(r, 0.1) - 1)
    assert np.all(err < [0.0080, 0.0005, 0.0029]), err


def test_k_is_independent_of_the_domain_size():
    """SENT a/W = 0.5, 40 cells across, Fleming: K for d = 1 … 3 Δx against
    the converged F*. Measured 2026-12-17: −0.02, −0.37, +0.17, −0.11,
    +0.09 % (so within 0.37 %, spread 0.55 %; +0.78 … −0.34 %, spread
    1.12 %, before the tip rule); held at 1.5×: 0.56 % and 0.83 %."""
    model, u, crack = sent(40, "fleming", 3.0, solution=True)
    ref = np.sqrt(np.pi * 0.5) * F_STAR
    K = np.array([stress_intensity(model, u, crack, d=f / 40)[0] for f in (1, 1.5, 2, 2.5, 3)])
    assert np.all(np.abs(K / ref - 1) < 0.0056)
    assert np.ptp(K) / ref < 0.0083


def test_short_last_segment_shifts_the_domain():
    """S3.9.2: for a last segment shorter than d the square moves back so
    95 % of the segment lies inside; q stays 1 at the tip."""
    from skfem_efg.fracture.interaction import domain_for

    c = Crack(np.array([[0.0, 0.0], [1.0, 0.0], [1.1, 0.05]]), tips="end")
    a_s = np.hypot(0.1, 0.05)
    dom = domain_for(c, "end", 0.3)
    assert dom.c1 == pytest.approx(0.3 - 0.95 * a_s)
    assert dom.angle == pytest.approx(np.arctan2(0.05, 0.1))
    q, _ = dom.q(np.zeros((2, 1)))
    assert q[0] == pytest.approx(1.0)
    back = dom.local(np.array([[1.1 - 0.95 * 0.1], [0.05 - 0.95 * 0.05]]))
    assert back[0, 0] == pytest.approx(dom.c1 - dom.d)  # the square's back edge
    assert domain_for(c, "end", 0.05).c1 == 0.0  # long enough: centred


def test_williams_patch_plane_stress():
    model, u, crack, h = williams_patch(dmax=3.0, enrich="fleming",
                                        mat=Elastic(1.0, 0.3, plane="stress"))
    KI, KII = stress_intensity(model, u, crack, d=6 * h)
    assert KI == pytest.approx(1.0, rel=1e-3) and KII == pytest.approx(0.5, rel=1e-3)


@pytest.mark.parametrize("pts", [
    [[0.5, 0.0], [0.5, 0.1]],          # along a node line, tip on a cell edge
    [[0.5, 0.0], [0.5, 0.125]],        # tip on a node
    [[0.51, 0.0], [0.51, 0.1]],        # tip inside a cell
    [[0.2, 0.05], [0.5, 0.1], [0.6, 0.3]],  # kinked, a vertex on a line
])
def test_cut_cells_keep_their_area(pts):
    """The triangles of every cut cell cover it exactly (a tip on an edge
    with the crack along that edge lost half a cell before a fix), so the
    model's mass is exact: Σm = ρ·area to 1e-13."""
    from skfem_efg.bases.cutcells import cell_pieces, cells_cut
    from skfem_efg.geometry import crack_segment_table

    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 33), np.linspace(0, 0.5, 17))
    crack = Crack(np.array(pts, dtype=float), tips="end" if pts[0][1] == 0 else "both")
    tab = crack_segment_table([crack])
    for c in cells_cut(m, np.arange(m.nelements), tab):
        poly = m.p[:, m.t[:, c]].T
        tris = cell_pieces(poly, tab, 1e-12)
        e1 = np.array([t[1] - t[0] for t in tris])
        e2 = np.array([t[2] - t[0] for t in tris])
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
        assert area == pytest.approx(1 / 32 / 32, rel=1e-12), c
    model = Model(m, STRAIN, efg=lambda x: np.ones(x.shape[1], bool), cracks=[crack])
    assert model.mass()[0::2].sum() == pytest.approx(STRAIN.rho * 0.5, rel=1e-13)


def test_cut_cell_points_map_back_exactly():
    """Cut-cell points go back to reference coordinates in closed form on
    parallelograms and by Newton's method on other quads: both give the
    physical points again (F(X) = x to 1e-15) and scikit-fem's |det DF|."""
    from skfem_efg.bases.cutcells import _map_back

    skew = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 1, 4))
    skew = skfem.MeshQuad(skew.p + np.array([[0.3], [0.0]]) * skew.p[1], skew.t)  # sheared
    bent = skfem.MeshQuad(skew.p + 0.02 * np.sin(7 * skew.p), skew.t)  # not parallelograms
    rng = np.random.default_rng(3)
    for mesh in (skew, bent):
        mapping = mesh._mapping()
        cells = np.arange(mesh.nelements)
        Xr = rng.uniform(0.05, 0.95, (2, cells.size, 9))
        x = mapping.F(Xr, tind=cells)
        X, det = _map_back(mesh, mapping, x, cells)
        assert np.abs(mapping.F(X, tind=cells) - x).max() < 1e-15
        assert np.abs(X - Xr).max() < 1e-12
        assert np.allclose(det, np.abs(mapping.detDF(X, tind=cells)), rtol=1e-13)


def test_diffraction_power_is_a_model_option():
    """``diffraction_power`` reaches the weights (λ = 4 changes K), and λ < 1
    is refused by name."""
    from skfem_efg.problems.edge_crack import sent

    k2 = sent(10, "fleming")[0]
    k4 = sent(10, "fleming", diffraction_power=4.0)[0]
    assert k4 != pytest.approx(k2, rel=1e-6)
    model, _, _ = sent(10, "fleming", solution=True, diffraction_power=4.0)
    assert model.discontinuities.power == 4.0
    with pytest.raises(ValueError, match="diffraction power"):
        sent(10, "fleming", diffraction_power=0.5)


def test_crack_factors_prune_only_segments_that_cannot_block():
    """crack_factors tests a pair (node, point) only against the segments
    whose box meets that of the node and its group's points and whose line
    separates them (visibility.node_segments): on a zig-zag crack of 40
    short segments with both tips inside, points on its vertices and lines
    among random ones, the factors equal those of every listed segment
    tested (pair_factor against all) bit for bit, with diffraction and
    visibility."""
    from numba import njit

    from skfem_efg.bases.visibility import (
        crack_factors,
        listed_segments,
        pair_factor,
        segment_sides,
    )
    from skfem_efg.geometry import crack_segment_table

    @njit(cache=False)
    def brute(nodes_x, xq, nbr, table, over, lam, diffraction, out):
        ng, nq = xq.shape[0], xq.shape[1]
        for g in range(ng):
            ids = np.empty(table.shape[0], dtype=np.int64)
            ns = listed_segments(over, g, ids)
            if ns == 0:
                continue
            sn = np.empty((nbr.shape[1], ns), dtype=np.int8)
            sp = np.empty((nq, ns), dtype=np.int8)
            nk = segment_sides(nodes_x, xq, nbr, table, ids, ns, g, sn, sp)
            every = np.arange(ns)
            for k in range(nk):
                i = nbr[g, k]
                for q in range(nq):
                    f, fx, fy = pair_factor(nodes_x[i, 0], nodes_x[i, 1], xq[g, q, 0], xq[g, q, 1],
                                            table, ids, ns, sn, sp, k, q, every, ns,
                                            diffraction, lam)
                    out[0, g, k, q], out[1, g, k, q], out[2, g, k, q] = f, fx, fy

    rng = np.random.default_rng(3)
    x = np.linspace(0.2, 0.8, 41)
    pts = np.column_stack([x, 0.5 + 0.03 * (-1.0) ** np.arange(41)])
    table = crack_segment_table([Crack(pts, tips="both")])
    nodes = np.array(np.meshgrid(np.linspace(0, 1, 21), np.linspace(0, 1, 21))).reshape(2, -1).T
    ng, nq, nmax = 30, 24, 40
    centres = rng.uniform(0.15, 0.85, (ng, 2))
    xq = centres[:, None, :] + rng.uniform(-0.04, 0.04, (ng, nq, 2))
    xq[:5, :3] = pts[rng.integers(0, 41, (5, 3))]  # on vertices
    s = rng.uniform(size=(5, 3, 1))
    xq[5:10, :3] = pts[10:13] + s * (pts[11:14] - pts[10:13])  # on segments
    d = np.linalg.norm(nodes[None] - centres[:, None], axis=2)
    nbr = np.argsort(d, axis=1)[:, :nmax].astype(np.int64)
    nbr[::4, -5:] = -1  # groups with fewer nodes
    over = np.ones((ng, table.shape[0]), dtype=np.bool_)
    for diffraction, lam in ((True, 2.0), (True, 1.5), (False, 1.0)):
        got = crack_factors(nodes, xq, nbr, table, over, lam, diffraction)
        want = np.zeros_like(got)
        want[0] = 1.0
        brute(nodes, xq, nbr, table, over, lam, diffraction, want)
        assert np.array_equal(got, want), (diffraction, lam)
        assert 0 < np.count_nonzero(got[0] != 1.0) < got[0].size  # blocked and free pairs
