"""Stress intensity factors wherever the tip sits: the tip rule of the cells
round a tip, the default J-domain and its room, the Williams patch with
the tip off the node lines."""

import numpy as np
import pytest
import skfem
from scipy import integrate

from skfem_efg import Elastic, Model
from skfem_efg.bases.cutcells import (
    cells_cut,
    cells_near_tips,
    cells_refined,
    cut_cell_quadrature,
)
from skfem_efg.fracture import default_domain, stress_intensity
from skfem_efg.geometry import Crack, crack_segment_table
from skfem_efg.problems.williams_patch import williams_patch

MAT = Elastic(1.0, 0.3, plane="strain")


def _unit(n=8):
    return skfem.MeshQuad.init_tensor(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))


def _rule(mesh, cell, table):
    """Physical points (2, m) and weights (m,) of the rule of one cell."""
    X, W = cut_cell_quadrature(mesh, np.array([cell]), table)
    x = mesh._mapping().F(X, tind=np.array([cell]))[:, 0]
    det = np.abs(mesh._mapping().detDF(X, tind=np.array([cell])))[0]
    return x, W[0] * det


def test_the_cells_round_a_tip_are_the_cut_ones_and_their_neighbours():
    """Tip at 0.98 of a cell along, 0.3 across: the cell that holds it is
    cut; the 3 × 3 block round it (and the cells within one cell size of
    it) get the tip rule; a cell two cells away does not."""
    m = _unit()
    h = 1 / 8
    tip = np.array([4 * h + 0.98 * h, 4 * h + 0.3 * h])
    table = crack_segment_table([Crack(np.array([[0.0, tip[1]], tip]), tips="end")])
    cells = np.arange(m.nelements)
    near = cells_near_tips(m, cells, table)
    c = m.p[:, m.t].mean(axis=1)
    dist = np.abs(c - tip[:, None]).max(axis=0)  # centroid offsets in the max norm
    assert set(np.nonzero(dist < 1.5 * h)[0]) <= set(near)
    assert not set(np.nonzero(dist > 2.5 * h)[0]) & set(near)
    assert set(cells_refined(m, cells, table)) == set(near) | set(cells_cut(m, cells, table))


@pytest.mark.parametrize("f, measured", [(0.9, 1.1e-4), (0.98, 2.7e-3), (0.999, 2.1e-3)])
def test_the_tip_rule_integrates_polynomials_and_the_tip_singularity(f, measured):
    """The uncut cell just ahead of a tip at f of its cell (in line with
    the cell's centre): the rule is a rule of the cell (exact for x^a y^b,
    a + b <= 4, to round-off) and integrates the 1/r of the strain energy
    round the tip far better than the 4 × 4 Gauss points it replaces.
    Measured 2026-12-17, relative error of ∫ 1/r: 4 × 4 Gauss 1.4e-2,
    6.1e-2, 9.5e-2 at f = 0.9, 0.98, 0.999; the tip rule 1.1e-4, 2.7e-3,
    2.1e-3 (held at 1.5×)."""
    m = _unit()
    h = 1 / 8
    tip = np.array([3 * h + f * h, 4.5 * h])
    table = crack_segment_table([Crack(np.array([[0.0, tip[1]], tip]), tips="end")])
    c = m.p[:, m.t].mean(axis=1)
    ahead = int(np.argmin(np.hypot(c[0] - 4.5 * h, c[1] - 4.5 * h)))
    assert ahead in cells_near_tips(m, np.arange(m.nelements), table)
    x0, y0 = m.p[:, m.t[0, ahead]]
    assert np.isclose(x0, 4 * h) and np.isclose(y0, 4 * h)
    assert ahead not in cells_cut(m, np.arange(m.nelements), table)
    x, w = _rule(m, ahead, table)
    for a in range(5):
        for b in range(5 - a):
            exact = ((x0 + h) ** (a + 1) - x0 ** (a + 1)) / (a + 1) * (
                (y0 + h) ** (b + 1) - y0 ** (b + 1)) / (b + 1)
            assert np.sum(w * x[0] ** a * x[1] ** b) == pytest.approx(exact, rel=1e-13)

    def inv_r(y, xx):
        return 1.0 / np.hypot(xx - tip[0], y - tip[1])

    ref, _ = integrate.dblquad(inv_r, x0, x0 + h, y0, y0 + h, epsabs=0, epsrel=1e-11)
    got = np.sum(w / np.hypot(x[0] - tip[0], x[1] - tip[1]))
    g, gw = np.polynomial.legendre.leggauss(4)
    gx, gy = np.meshgrid(x0 + 0.5 * h * (g + 1), y0 + 0.5 * h * (g + 1))
    gauss = np.sum(np.outer(gw, gw).T * 0.25 * h * h / np.hypot(gx - tip[0], gy - tip[1]))
    assert abs(got / ref - 1) < 1.5 * measured
    assert abs(gauss / ref - 1) > 20 * abs(got / ref - 1)


def test_the_default_j_domain_and_its_room():
    """3 nodal spacings where there is room; shrunk to the room (to 1 %)
    by the top edge and by another crack; refused, naming the tip, where
    not even one spacing fits. stress_intensity's default is this d."""
    n = 20
    h = 1 / n
    m = _unit(n)
    mid = Crack(np.array([[0.0, 0.5 + 0.3 * h], [0.5 + 0.4 * h, 0.5 + 0.3 * h]]), tips="end",
                name="mid")
    top = Crack(np.array([[0.0, 1 - 2 * h], [0.5 + 0.4 * h, 1 - 2 * h]]), tips="end", name="top")
    model = Model(m, MAT, efg=(None, None, None, None), cracks=[mid, top], enrich="fleming")
    assert default_domain(model, mid) == pytest.approx(3 * h, rel=1e-12)
    d_top = default_domain(model, top)
    assert 0.99 * 2 * h <= d_top <= 2 * h * (1 + 1e-9)
    u = np.random.default_rng(1).normal(size=model.N)
    assert stress_intensity(model, u, top) == stress_intensity(model, u, top, d=d_top)
    below = Crack(np.array([[1.0, 0.5 - 1.2 * h], [0.6, 0.5 - 1.2 * h]]), tips="end", name="b")
    model2 = Model(m, MAT, efg=(None, None, None, None), cracks=[mid, below])
    d_mid = default_domain(model2, mid)
    assert 0.99 * 0.08 <= d_mid <= 0.08  # the square reaches x = 0.6 at d = 0.08
    edge = Crack(np.array([[0.5 + 0.4 * h, 0.0], [0.5 + 0.4 * h, 1 - 0.5 * h]]), tips="end",
                 name="edge")
    model3 = Model(m, MAT, efg=(None, None, None, None), cracks=[edge])
    with pytest.raises(ValueError, match=r"crack 'edge' \(end tip at \(0\.52, 0\.975\)\) "
                                         r"leaves the body"):
        stress_intensity(model3, np.zeros(model3.N), edge)


def test_a_crack_that_is_not_in_the_model_is_refused():
    m = _unit(10)
    c = Crack(np.array([[0.0, 0.53], [0.5, 0.53]]), tips="end", name="c")
    model = Model(m, MAT, efg=(None, None, None, None), cracks=[c])
    other = Crack(np.array([[0.0, 0.53], [0.6, 0.53]]), tips="end", name="c")
    with pytest.raises(ValueError, match="not the model's crack"):
        stress_intensity(model, np.zeros(model.N), other)


#: tip positions (along, across the crack) in its cell where the error peaks
#: in the scan of docs/theory.md, away from the node rows
WORST = [(0.98, 0.5), (0.0, 0.8), (0.9, 0.2), (0.5, 0.6)]


def test_williams_patch_near_a_node_row():
    """The crack along a node row or a small fraction of a spacing off it
    (Fleming, 20², the defaults): cells with the crack along an edge count
    as cut and the tip/cut rule takes 8 × 8 points a triangle, which
    resolves the steep rise of the diffracted weights of nodes on or next
    to the crack line. Measured 2026-12-24 at the tip 0.2 along its cell:
    K_I / K_II +0.02 / +0.02 % on the row, +0.21 / −0.21 % at 0.02 of a
    spacing off it (with 4 × 4 points on the row and 6 × 6 a triangle
    beside it: −0.35 / −1.38 % and +0.19 / −0.92 %); held at 1.5× the
    measured or 0.1 %, whichever is larger."""
    e1, e2 = williams_patch(20, tip=(0.2, 0.0), enrich="fleming")
    assert abs(e1) < 0.001 and abs(e2) < 0.001, (e1, e2)
    e1, e2 = williams_patch(20, tip=(0.2, 0.02), enrich="fleming")
    assert abs(e1) < 1.5 * 0.0021 and abs(e2) < 1.5 * 0.0021, (e1, e2)


@pytest.mark.parametrize("tip", WORST)
def test_williams_patch_fleming_at_the_defaults(tip):
    """Williams' field imposed round a 20 × 20 patch, Fleming enrichment,
    every other setting the library's default: K_I, K_II within the
    0.5 % target at tip positions where they peak off the node rows."""
    e1, e2 = williams_patch(20, tip=tip, enrich="fleming")
    assert abs(e1) < 0.005 and abs(e2) < 0.005, (e1, e2)


def test_sif_history_and_crack_growth_use_the_same_default_domain():
    """SIFHistory and CrackGrowth without d record what stress_intensity
    gives with its default J-domain on the same state."""
    from skfem_efg.fracture import CrackGrowth, SIFHistory
    from skfem_efg.problems.freund import build

    for driver in ("history", "growth"):
        model, solver, crack = build(h=0.25, width=6.0, height=2.25, crack=3.0)
        if driver == "history":
            rec = SIFHistory(model, [(crack, "end")], every=5)
            res = solver.run(steps=40, recorders=[rec])
            got = res.histories["sif"]["KI"][-1, 0]
        else:
            g = CrackGrowth(model, 1e9, speed=0.1, n_c=5, L_n=5)  # never grows
            res = solver.run(steps=40, driver=g)
            got = res.histories["growth"]["KI"][-1, 0]
        st = res.state
        want, _ = stress_intensity(model, st.u, crack, velocity=st.v, acceleration=st.a)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-300), driver
        assert abs(want) > 0


def _graded_hole_model(criterion, slot=False):
    """A hole of radius 0.2 (or a slot 0.02 wide) in a graded, nearly pure
    EFG plate: spacing 0.025 within 0.45 of it, growing by 1.25 per cell to
    the edges (the largest support in the cloud is ~25 times the one at
    the hole, and reaches farther than the hole is wide)."""
    from skfem_efg.geometry import Circle, Rectangle
    from skfem_efg.problems.grids import graded_axis

    c = graded_axis(0.025, 0.45, 2.4, 1.25)
    m = skfem.MeshQuad.init_tensor(c, c)
    cav = Rectangle(-0.01, -0.1, 0.01, 0.1) if slot else Circle(0.0, 0.0, 0.2)
    model = Model(m, Elastic(1.0, 0.3, plane="stress"), efg=(-1.8, 1.8, -1.8, 1.8),
                  cavities=[cav], cavity_criterion=criterion)
    return model, model.cloud.reach


def test_the_cavity_criterion_looks_at_the_supports_that_reach_the_cavity():
    """"auto" cuts the weights of the nodes whose supports reach across the
    cavity, not by the largest support in the model: on a graded grid no
    support reaches across the wide hole (the same K as "none", where the
    whole cloud's reach used to call it slender and cut every weight), and
    the nodes round the slender slot are cut (the same K as "visibility")."""
    models = {c: _graded_hole_model(c) for c in ("auto", "none", "visibility")}
    phi = {c: m.efg.phi for c, (m, _) in models.items()}
    reach = models["auto"][1]
    assert reach > 0.4 / 2  # the whole cloud's reach would call the hole slender
    assert np.array_equal(phi["auto"], phi["none"])
    assert not np.array_equal(phi["auto"], phi["visibility"])
    slot = {c: _graded_hole_model(c, slot=True)[0].efg.phi for c in ("auto", "visibility")}
    assert np.array_equal(slot["auto"], slot["visibility"])


def _sent_tip_errors(enrich, fractions):
    """SENT, 40 cells across, the tip at ``fractions`` of the cell past
    a/W = 0.5, every setting the default: K_I against F*·F(a)/F(0.5)
    (the converged F* at a/W = 0.5 carried to the tip by Tada's factor,
    whose slope over a cell is good to far better than its 0.5 %)."""
    from skfem_efg.problems.edge_crack import F_STAR, sent, tada_sent_factor

    out = []
    for f in fractions:
        a = 0.5 + f / 40
        model, u, crack = sent(40, enrich, 3.5, alpha=a, solution=True)
        ref = np.sqrt(np.pi * a) * F_STAR * tada_sent_factor(a) / tada_sent_factor(0.5)
        out.append(stress_intensity(model, u, crack)[0] / ref - 1)
    return np.array(out)


def test_sent_k_wherever_the_tip_sits_in_its_cell():
    """SENT at the defaults with the tip at 0 … 0.98 of its cell: measured
    2026-12-17 over 11 positions (0, 0.1, …, 0.9, 0.98) Fleming −0.02 …
    +0.14 % (before the tip rule and the 3-spacing default: −0.25 …
    +2.50 %, worst at 0.98), the linear basis −1.31 … −1.78 % (−1.81 …
    +0.32 % before). Held at 1.5× the worst at five of them: 0.21 % and
    2.7 %."""
    f = (0.0, 0.5, 0.7, 0.9, 0.98)
    assert np.abs(_sent_tip_errors("fleming", f)).max() < 1.5 * 0.0014
    assert np.abs(_sent_tip_errors(None, f)).max() < 1.5 * 0.0178


@pytest.mark.slow
@pytest.mark.parametrize("nu", [0.2, 0.25, 0.3, 0.35])
def test_freund_at_the_default_domain_for_any_poisson_ratio(nu):
    """Freund's suddenly loaded crack (h = 0.1, linear basis, the default
    J-domain 3h) with the crack on a node row (H = 4) and between rows
    (H = 4.1), from c_d(t − t₀) = 10h to the window's end: measured
    2026-12-17 at ν = 0.2, 0.25, 0.3, 0.35 on the row 0.62, 0.61, 0.78,
    1.03 %, between rows 1.69, 0.96, 1.10, 1.50 % (the issue's 2 %; at
    the former 1.5h 5.8–6.2 %); held at 1.5× the largest, 2.5 %."""
    from skfem_efg.materials import Elastic
    from skfem_efg.problems.freund import freund_plate, worst_errors

    mat = Elastic(E=1.0, nu=nu, rho=1.0, plane="strain")
    for height in (4.0, 4.1):
        r = freund_plate(h=0.1, d_factors=(3.0,), material=mat, height=height)
        err = worst_errors(r, [1.0])[0]
        assert err < 1.5 * 0.0169, (height, err)


#: SENT at 40 cells, the crack at 0.02 of its row of cells (next to a node
#: row), the tip on a node column: K_I error measured 2026-12-17 (%)
NEAR_ROW_SENT = {0.1: -0.027, 0.3: -0.223, 0.5: -0.333, 0.7: -0.566}


@pytest.mark.parametrize("alpha", [0.1, 0.3, 0.5, 0.7])
def test_sent_at_every_crack_length_with_the_crack_anywhere_in_its_row(alpha):
    """SENT at 40 cells, Fleming, the defaults, the tip on a node column at
    a/W = 0.1 … 0.7: with the crack at 0.25 and 0.5 of its row of cells
    K_I is within the 0.5 % target of the converged F (F_CONVERGED,
    Richardson from 40/80/160 cells; measured 2026-12-18 −0.17 … −0.40 %
    and +0.03 … −0.17 %). At 0.02, next to a node row, it is not at
    a/W = 0.7 (NEAR_ROW_SENT, −0.57 %): held at 1.5× as a regression
    guard (see test_williams_patch_near_a_node_row). The whole 11 × 3
    scan per a/W is docs/theory.md's theory-sent-scan."""
    from skfem_efg.problems.edge_crack import F_CONVERGED, sent

    for across in (0.02, 0.25, 0.5):
        model, u, crack = sent(40, "fleming", alpha=alpha, across=across, solution=True)
        err = stress_intensity(model, u, crack)[0] / np.sqrt(np.pi * alpha) / F_CONVERGED[alpha] - 1
        bound = 0.005 if across > 0.02 else max(1.5 * abs(NEAR_ROW_SENT[alpha]) / 100, 0.001)
        assert abs(err) < bound, (across, err)


def test_the_converged_sent_factors_are_the_documented_ones():
    """F_CONVERGED is the F∞ column of docs/theory.md's theory-sent-references
    (to its five decimals), and that column is the Richardson limit of the
    row's 40/80/160-cell values."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
    from gen_numbers import page_rows

    from skfem_efg.problems.edge_crack import F_CONVERGED

    rows = page_rows("docs/theory.md", "theory-sent-references")
    assert [float(r[0]) for r in rows] == sorted(F_CONVERGED)
    for r in rows:
        f = [float(v) for v in r[1:4]]
        q = (f[0] - f[1]) / (f[1] - f[2])
        inf = f[2] + (f[2] - f[1]) / (abs(q) - 1)
        assert float(r[5]) == F_CONVERGED[float(r[0])]
        assert abs(inf - float(r[5])) < 2e-5, r


@pytest.mark.slow
def test_sent_scan_row_as_documented():
    """docs/theory.md's theory-sent-scan, row a/W = 0.7 (the hardest: the
    steepest F), Fleming: regenerated, its range equals the page's to
    0.01 %; with the crack at 0.25 and 0.5 of its row of cells it lies
    within the 0.5 % target, at 0.02 (next to a node row) it does not
    (test_williams_patch_near_a_node_row)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
    from gen_numbers import page_rows
    from tables.theory import sent_scan_errors

    row = next(r for r in page_rows("docs/theory.md", "theory-sent-scan") if r[0] == "0.7")
    lo, hi = (float(v.replace("−", "-")) for v in row[2].split(" … "))
    e = 100 * sent_scan_errors(0.7, "fleming")
    assert e.min() == pytest.approx(lo, abs=0.011) and e.max() == pytest.approx(hi, abs=0.011)
    assert np.abs(e[:, 1:]).max() < 0.5, e


@pytest.mark.slow
def test_freund_start_transient_scales_with_the_domain():
    """Freund's plate at h = 0.05, ν = 0.2, the crack between node rows:
    soon after the load reaches the crack (c_d(t − t₀) ≈ 4d of the 3h
    domain) the larger square reads lower (K_I error at d = 5h below that
    at 3h, by more than 0.5 %), and from 5d of each domain on the 3h and
    5h squares are within 1.5 % (docs/theory.md's theory-freund-window)."""
    from skfem_efg.materials import Elastic
    from skfem_efg.problems.freund import freund_plate, worst_errors

    mat = Elastic(E=1.0, nu=0.2, rho=1.0, plane="strain")
    r = freund_plate(h=0.05, d_factors=(3.0, 5.0), material=mat, height=4.05)
    s = mat.c_d * r["t"]
    k = int(np.argmin(np.abs(s - 4 * 0.15)))
    e = r["KI"][k] / r["K_freund"][k] - 1
    assert e[1] < e[0] - 0.005, e
    for j, d in enumerate((0.15, 0.25)):
        assert worst_errors(r, [5 * d], column=j)[0] < 0.015, d
