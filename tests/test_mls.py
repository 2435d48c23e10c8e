"""MLS kernels: consistency, gradients, weights, enriched bases, errors."""

import subprocess
import sys

import numpy as np
import pytest
import skfem
from conftest import grid

from skfem_efg import EFGBasis, mls
from skfem_efg.bases.nodes import NodeCloud
from skfem_efg.mls.weights import spline, spline_branchless

WEIGHTS = sorted(mls.WEIGHTS)


def nodal(basis, values):
    """Per-group neighbour values (ng, nmax) of a nodal array, 0 on padding."""
    return np.where(basis.nbr >= 0, values[np.maximum(basis.nbr, 0)], 0.0)


@pytest.mark.parametrize("weight", WEIGHTS)
@pytest.mark.parametrize("perturb", [0.0, 0.3])
def test_consistency(weight, perturb):
    m = grid(8, 5, perturb=perturb, seed=3)
    b = EFGBasis(m, weight=weight)
    X = nodal(b, m.p[0])
    Y = nodal(b, m.p[1])
    x, y = b.xq[..., 0], b.xq[..., 1]
    tol = 1e-12
    assert abs(b.phi.sum(axis=1) - 1).max() < tol
    assert abs(np.einsum("gk,gkq->gq", X, b.phi) - x).max() < tol
    assert abs(np.einsum("gk,gkq->gq", Y, b.phi) - y).max() < tol
    for k, (ex, ey) in enumerate([(1.0, 0.0), (0.0, 1.0)]):
        assert abs(b.dphi[k].sum(axis=1)).max() < tol
        assert abs(np.einsum("gk,gkq->gq", X, b.dphi[k]) - ex).max() < tol
        assert abs(np.einsum("gk,gkq->gq", Y, b.dphi[k]) - ey).max() < tol
    # padding is exactly zero
    pad = b.nbr < 0
    assert np.all(b.phi[pad] == 0) and np.all(b.dphi[:, pad] == 0)


@pytest.mark.parametrize("weight", WEIGHTS)
@pytest.mark.parametrize("perturb", [0.0, 0.3])
def test_gradients_against_finite_differences(weight, perturb):
    m = grid(8, 5, perturb=perturb, seed=4)
    b = EFGBasis(m, weight=weight)
    rng = np.random.default_rng(7)
    x = np.array([rng.uniform(0.1, 1.9, 40), rng.uniform(0.1, 0.9, 40)])
    h = 1e-5
    Px, Py = b.gradient_probes(x)
    for P, e in ((Px, np.array([[h], [0.0]])), (Py, np.array([[0.0], [h]]))):
        fd = (b.probes(x + e) - b.probes(x - e)) / (2 * h)
        err = abs(fd - P).max()
        assert err < 1e-7 * abs(P).max(), err


def test_probes_match_cell_values():
    m = grid(6, 3, perturb=0.2)
    b = EFGBasis(m)
    u = np.random.default_rng(0).normal(size=b.N)
    xq = b.xq.reshape(-1, 2).T
    at_points = b.probes(xq) @ u
    field = b.interpolate(u)
    np.testing.assert_allclose(at_points.reshape(2, -1), np.asarray(field).reshape(2, -1),
                               rtol=0, atol=1e-13 * abs(at_points).max())
    g = b.gradient(u, xq)
    np.testing.assert_allclose(g, field.grad.reshape(2, 2, -1), atol=1e-12 * abs(g).max())


@pytest.mark.parametrize("quartic", [False, True])
def test_spline_weights(quartic):
    r = np.linspace(0, 1.2, 2401)
    w = np.array([spline(t, quartic)[0] for t in r])
    dw = np.array([spline(t, quartic)[1] for t in r])
    assert w[0] == pytest.approx(1.0 if quartic else 2 / 3)
    assert np.all(w[r >= 1] == 0) and np.all(dw[r >= 1] == 0)
    assert np.all(np.diff(w[r <= 1]) < 0)  # monotone decreasing
    fd = np.gradient(w, r)
    inner = (r > 0.01) & (r < 0.99)
    assert abs(fd[inner] - dw[inner]).max() < 1e-5
    # C1 (cubic: C2) at the joint r = 1/2 and at r = 1
    for t in (0.5, 1.0):
        lo, hi = spline(t - 1e-9, quartic), spline(min(t + 1e-9, 1.5), quartic)
        assert abs(lo[0] - hi[0]) < 1e-8 and abs(lo[1] - hi[1]) < 1e-7
    # the branch-free version used in the linear kernel agrees
    for t in r[r <= 1]:
        assert np.allclose(spline_branchless(t, quartic), spline(t, quartic),
                           rtol=0, atol=1e-14)  # round-off: other operation order


def test_tensor_support_follows_spacing():
    m = grid(8, 4, L=2.0, H=2.0)  # spacings 0.25 × 0.5
    b = EFGBasis(m, dmax=2.5)
    np.testing.assert_allclose(b.cloud.supp[:, 0], 2.5 * 0.25)
    np.testing.assert_allclose(b.cloud.supp[:, 1], 2.5 * 0.5)


@pytest.mark.parametrize("basis", ["sqrt-r", "fleming"])
def test_enriched_bases_reproduce_their_terms(basis):
    m = grid(10, 6, perturb=0.2, seed=1)
    cloud = NodeCloud(m, np.arange(m.nvertices), dmax=3.0)
    rng = np.random.default_rng(2)
    pts = np.stack([rng.uniform(0.05, 1.95, 60), rng.uniform(0.05, 0.95, 60)], axis=1)
    tip = np.array([1.013, 0.507, 0.3])  # tip and crack angle (rad)
    d = cloud.evaluate(pts[:, None, :], basis=basis, tips=tip)

    def terms(x, y):
        ex, ey = x - tip[0], y - tip[1]
        r = np.hypot(ex, ey)
        th = np.arctan2(-np.sin(tip[2]) * ex + np.cos(tip[2]) * ey,
                        np.cos(tip[2]) * ex + np.sin(tip[2]) * ey)
        out = [np.ones_like(x), x, y]
        if basis == "sqrt-r":
            return out + [np.sqrt(r)]
        s = np.sqrt(r)
        return out + [s * np.cos(th / 2), s * np.sin(th / 2), s * np.sin(th / 2) * np.sin(th),
                      s * np.cos(th / 2) * np.sin(th)]

    nb = np.maximum(d.nbr, 0)
    h = 1e-6
    for T, Tx in zip(terms(*m.p[:, nb]), terms(pts[:, 0], pts[:, 1])):
        T = np.where(d.nbr >= 0, T, 0.0)
        assert abs(np.einsum("gk,gk->g", T, d.phi[..., 0]) - Tx).max() < 1e-10
    for k, e in enumerate([(h, 0.0), (0.0, h)]):
        plus = terms(pts[:, 0] + e[0], pts[:, 1] + e[1])
        minus = terms(pts[:, 0] - e[0], pts[:, 1] - e[1])
        for T, tp, tm in zip(terms(*m.p[:, nb]), plus, minus):
            T = np.where(d.nbr >= 0, T, 0.0)
            fd = (tp - tm) / (2 * h)
            assert abs(np.einsum("gk,gk->g", T, d.dphi[k, ..., 0]) - fd).max() < 1e-6


@pytest.mark.parametrize("basis", ["sqrt-r", "fleming"])
def test_a_group_whose_points_have_other_tips_gets_each_points_functions(basis):
    """The enriched kernel keeps a group's candidate terms for the points
    that share the first point's tip: points of one group whose tips
    differ (two tips with kinked paths) get the functions each point gets
    alone in a group of its own (to round-off: a group's basis scale and
    candidate list are its own)."""
    m = grid(10, 6, perturb=0.2, seed=3)
    cloud = NodeCloud(m, np.arange(m.nvertices), dmax=3.0)
    rng = np.random.default_rng(4)
    pts = np.stack([rng.uniform(0.6, 1.4, 16), rng.uniform(0.2, 0.8, 16)], axis=1)
    path = [2.0, 0.15, -0.15, 0.0, np.pi, 0.3, -0.3, 0.1, 2.9]  # n = 2, (d, u, v, ψ) rows
    tip_a = np.array([1.013, 0.507, 0.3] + path)
    tip_b = np.array([0.9, 0.45, -0.4] + path)
    tips = np.where((np.arange(16) % 3 == 1)[:, None], tip_b, tip_a)
    together = cloud.evaluate(pts[None], basis=basis, tips=tips[None])
    alone = cloud.evaluate(pts[:, None], basis=basis, tips=tips[:, None])
    for g in range(16):
        k = together.nbr[0] >= 0
        mine = {n: j for j, n in enumerate(alone.nbr[g]) if n >= 0}
        order = [mine.get(n, -1) for n in together.nbr[0, k]]
        got = together.phi[0, k, g]
        want = np.where(np.array(order) >= 0, alone.phi[g, order, 0], 0.0)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
        got = together.dphi[:, 0, k, g]
        want = np.where(np.array(order) >= 0, alone.dphi[:, g, order, 0], 0.0)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11)


def test_enriched_basis_refuses_the_tip_point():
    m = grid(6, 4)
    cloud = NodeCloud(m, np.arange(m.nvertices), dmax=3.0)
    tip = np.array([1.0, 0.5, 0.0])
    with pytest.raises(ValueError, match="crack tip"):
        cloud.evaluate(np.array([[[1.0, 0.5]]]), basis="sqrt-r", tips=tip)
    with pytest.raises(ValueError, match="tip data"):
        cloud.evaluate(np.array([[[1.0, 0.5]]]), basis="sqrt-r")


def test_singular_moment_matrix_is_reported():
    m = grid(6, 4)
    with pytest.raises(ValueError) as info:
        EFGBasis(m, dmax=0.6)
    msg = str(info.value)
    assert "singular" in msg or "ill-conditioned" in msg
    assert "node(s)" in msg and "dmax" in msg and "cell" in msg


def test_ill_conditioned_moment_matrix_is_reported():
    with pytest.raises(ValueError, match="ill-conditioned.*condition estimate"):
        EFGBasis(grid(6, 4), cond_max=2.0)


@pytest.mark.parametrize("bad", [dict(weight="gauss"), dict(basis="quadratic"),
                                 dict(dmax=-1.0), dict(dmax=float("nan"))])
def test_bad_options(bad):
    with pytest.raises(ValueError):
        EFGBasis(grid(4, 2), **bad)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_units_scale_invariance(scale):
    """mm against m: the shifted, scaled basis makes φ scale-free and ∇φ
    scale as 1/length, to round-off."""
    m = grid(6, 4, perturb=0.2, seed=9)
    import skfem

    ms = skfem.MeshQuad(m.p * scale, m.t)
    b, bs = EFGBasis(m), EFGBasis(ms)
    np.testing.assert_array_equal(b.nbr, bs.nbr)
    assert abs(bs.phi - b.phi).max() < 1e-13
    assert abs(bs.dphi * scale - b.dphi).max() < 1e-12 * abs(b.dphi).max()


@pytest.mark.parametrize("dmax", [1.5, 2.0, 4.5, 6.0])
def test_support_range_keeps_consistency(dmax):
    b = EFGBasis(grid(10, 5, perturb=0.3, seed=2), dmax=dmax)
    X = nodal(b, b.mesh.p[0])
    assert abs(b.phi.sum(axis=1) - 1).max() < 1e-12
    assert abs(np.einsum("gk,gkq->gq", X, b.dphi[0]) - 1).max() < 1e-11


def _brute_force_lists(cloud, xq):
    """Every node whose support holds at least one point of a group, by
    testing all (node, point) pairs."""
    d = xq[:, :, None, :] - cloud.x[None, None, :, :]  # (ng, nq, nn, 2)
    if cloud.wkind <= 1:
        inside = (np.abs(d) < cloud.supp).all(axis=-1)
    else:
        with np.errstate(over="ignore"):  # a point at 1e300: inf, not held
            inside = (d ** 2).sum(-1) < cloud.supp[:, 0] ** 2
    return [np.nonzero(row)[0] for row in inside.any(axis=1)]


@pytest.mark.parametrize("weight", ["cubic-tensor", "cubic-circle"])
@pytest.mark.parametrize("layout", ["regular", "graded", "perturbed", "one row"])
def test_binned_search_finds_exactly_the_supports_that_hold_a_point(weight, layout):
    """The neighbour search (nodes in bins, then the support test) gives,
    per group, exactly the nodes a test of every (node, point) pair finds,
    sorted: on graded spacings (supports 27× apart), perturbed nodes, a
    single row of nodes, points outside the cloud, points on the edge of a
    support (not held: the weight is zero there) and groups with a point
    at 1e300 (whose bin index would overflow an integer)."""
    rng = np.random.default_rng(7)
    x, y = np.linspace(0, 1, 23), np.linspace(0, 2, 13)
    if layout == "graded":
        x = x ** 3
    if layout == "one row":
        y = np.array([0.0, 0.1])
    mesh = skfem.MeshQuad.init_tensor(x, y)
    if layout == "perturbed":
        h = np.array([[x[1] - x[0]], [y[1] - y[0]]])
        inner = (mesh.p[0] > 0) & (mesh.p[0] < 1) & (mesh.p[1] > 0) & (mesh.p[1] < y[-1])
        mesh = type(mesh)(mesh.p + inner * rng.uniform(-0.25, 0.25, mesh.p.shape) * h, mesh.t)
    cloud = NodeCloud(mesh, np.arange(mesh.nvertices), dmax=2.5, weight=weight)
    lo, hi = cloud.x.min(axis=0), cloud.x.max(axis=0)
    span = hi - lo
    xq = lo - 0.2 * span + rng.uniform(0, 1.4, (300, 4, 2)) * span
    xq[:20, 0] = cloud.x[:20] + cloud.supp[:20] * [1.0, 0.0]  # on a support's edge
    xq[20:23, 1, 0] = [1e300, -1e300, 1e20]  # far points: the group's others keep their lists
    xq = np.ascontiguousarray(xq)
    nbr, nnb = cloud.neighbours(xq)
    want = _brute_force_lists(cloud, xq)
    assert nbr.shape[1] == max(1, max(w.size for w in want))
    for g, w in enumerate(want):
        assert nnb[g] == w.size
        np.testing.assert_array_equal(nbr[g, :w.size], w)
        assert (nbr[g, w.size:] == -1).all()


def test_each_mls_kernel_compiles_once_whatever_views_it_is_given():
    """Read-only points, a tip broadcast to every point (a read-only view)
    and a strided selection reach the kernels as one array type each, so
    every MLS kernel has one compiled version (each further one cost
    seconds on a fresh install). In a subprocess, to count from zero."""
    code = """
import numpy as np, skfem
from skfem_efg.bases.nodes import NodeCloud
from skfem_efg.mls import general, linear, search
m = skfem.MeshQuad.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 1, 5))
cloud = NodeCloud(m, np.arange(m.nvertices), dmax=3.0)
pts = np.random.default_rng(0).uniform(0.1, 0.9, (12, 4, 2))
ro = pts.copy()
ro.flags.writeable = False
strided = np.concatenate([pts, pts], axis=1)[:, ::2]
tip = np.array([1.013, 0.507, 0.3])
for xq in (pts, ro, strided):
    cloud.evaluate(xq, basis="linear")
    full = np.broadcast_to(tip, xq.shape[:2] + (3,))
    for tips in (tip, full, full.copy()):
        cloud.evaluate(xq, basis="fleming", tips=tips)
print(*(len(k.overloads) for k in (linear._linear_part, general._general_part,
                                    search._search_part)))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["1", "1", "1"], out
