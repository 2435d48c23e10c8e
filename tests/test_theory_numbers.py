"""docs/theory.md, "What the seed's √r basis reaches": its measured numbers
held at 1.5× today's values (2026-12-17). The tables themselves are written
by ``python docs/gen_numbers.py theory-sent theory-williams-patch theory-cod``
from the functions of docs/tables/theory.py, which these tests call."""

import sys
from pathlib import Path

import numpy as np
import pytest
import skfem

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))

import gen_numbers as gen  # noqa: E402
from tables import theory  # noqa: E402


def page_rows(name: str) -> list:
    """The body rows of table ``name`` on docs/theory.md, as
    docs/gen_numbers.py wrote them from a run (the values these tests hold
    at 1.5×)."""
    return gen.page_rows("docs/theory.md", name)


def _num(text: str) -> float:
    return float(text.replace("−", "-"))

from skfem_efg import EFGBasis  # noqa: E402
from skfem_efg.bases.discontinuity import Discontinuities  # noqa: E402
from skfem_efg.fracture import stress_intensity  # noqa: E402
from skfem_efg.geometry import Crack  # noqa: E402
from skfem_efg.problems.edge_crack import F_STAR, sent  # noqa: E402


def test_blended_sqrt_r_gradients_match_central_differences():
    """∇ of Σ φ_I f_I (random nodal f) of the blended [1, x, y, √r] basis
    (ramp r₁ = 0.1 … r₂ = 0.3 around the tip, so points inside, on and
    outside the ramp) against central differences with h = 1e-5 (their
    truncation error, not round-off). Measured 2026-12-17: 1.85e-8 of
    max |∇|; held at 1.5×."""
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, 42), np.linspace(-1, 1, 42))
    crack = Crack(np.array([[-1.0, 0.0], [0.0, 0.0]]), tips="end")
    b = EFGBasis(m, discontinuities=Discontinuities([crack], enrich="sqrt-r",
                                                    enrich_radius=(0.1, 0.3)), dmax=2.5)
    rng = np.random.default_rng(2)
    f = rng.standard_normal(m.nvertices)
    x = np.array([rng.uniform(-0.35, 0.35, 300), rng.uniform(-0.35, 0.35, 300)])
    x = x[:, (np.abs(x[1]) > 0.02) & (np.hypot(*x) > 0.05)]

    def field(p):
        d = b.mls_at(p)
        F = np.where(d.nbr >= 0, f[np.maximum(d.nbr, 0)], 0.0)
        return (np.einsum("gk,gk->g", F, d.phi[:, :, 0]),
                np.array([np.einsum("gk,gk->g", F, d.dphi[k, :, :, 0]) for k in range(2)]))

    _, grad = field(x)
    h = 1e-5
    fd = np.array([(field(x + h * e[:, None])[0] - field(x - h * e[:, None])[0]) / (2 * h)
                   for e in np.eye(2)])
    assert abs(fd - grad).max() < 1.5 * 1.85e-8 * abs(grad).max()


def test_fleming_sent_within_0p2_percent_of_f_star():
    """docs/theory.md: the Fleming basis needs no help from the weights,
    SENT (a/W = 0.5, 40 cells, d_max 3) within 0.2 % of F* for d = 2 …
    6Δx. Measured 2026-12-17: +0.17, −0.11, +0.09, +0.05, +0.02 % at d = 2,
    2.5, 3, 4, 6Δx; held at 1.5× the largest: 0.26 %."""
    model, u, crack = sent(40, "fleming", 3.0, solution=True)
    ref = np.sqrt(np.pi * 0.5) * F_STAR
    err = [stress_intensity(model, u, crack, d=f / 40)[0] / ref - 1 for f in (2, 2.5, 3, 4, 6)]
    assert np.all(np.abs(err) < 1.5 * 0.0017), err


#: the crack opening table (theory-cod): COD / Fleming's COD per (basis, d_max, criterion)
COD = {(lab, float(dm), crit): tuple(_num(v) for v in cells)
       for (lab, dm, crit), cells in ((tuple(r[0].split(", ")), r[1:])
                                      for r in page_rows("theory-cod"))}


@pytest.mark.slow
def test_crack_opening_near_the_tip():
    """The crack opening of SENT (40 cells) at r = 8Δx … Δx/10 behind the
    tip relative to the Fleming solution's: every ratio's distance from 1
    within 1.5× its measured value (table theory-cod, 2026-12-17), on the
    same side of 1; diffraction falls short (√r, d_max 3.5: 5 % at 8Δx),
    visibility overshoots at d_max 3.5. 17 s."""
    ref = theory.cod("fleming", 3.0, "diffraction")
    for (label, dmax, crit), want in COD.items():
        got = theory.cod(None if label == "linear" else "sqrt-r", dmax, crit) / ref
        dev, want_dev = got - 1, np.array(want) - 1
        assert np.all(np.abs(dev) < 1.5 * np.abs(want_dev) + 5e-4), (label, dmax, crit, got)
        assert np.all(np.sign(dev) == np.sign(want_dev)), (label, dmax, crit, got)


def test_sent_at_40_cells_linear_and_sqrt_r():
    """Table theory-sent, diffraction λ = 2, d_max 3.5, 40 cells, against
    F*: the linear basis −1.3 / −1.8 % (d = 3Δx / 6Δx; −0.7 / −0.7 in the
    table before the diffraction round-off and tip-fan corrections), the √r
    basis −3.6 / −3.2 %. Measured 2026-12-17 (linear −1.31 % at 3Δx); each
    held between 1/1.5 and 1.5× its value."""
    for enrich, want in ((None, (-0.0131, -0.018)), ("sqrt-r", (-0.036, -0.032))):
        got = theory.sent_errors(40, enrich, 3.5)
        for g, w in zip(got, want):
            assert 1.5 * w < g < w / 1.5, (enrich, got)


def test_sqrt_r_sent_converges_slowly():
    """The √r basis converges, slowly: −7.1, −3.6, −2.1 % at 20, 40, 80
    cells (d = 3Δx, d_max 3.5, against F*; measured 2026-12-17; the 80-cell
    solve is in the slow test below). Here 20 and 40 cells, each held
    between 1/1.5 and 1.5× its value."""
    for nx, want in ((20, -0.071), (40, -0.036)):
        got = theory.sent_errors(nx, "sqrt-r", 3.5, dfacs=(3,))[0]
        assert 1.5 * want < got < want / 1.5, (nx, got)


@pytest.mark.slow
def test_sqrt_r_sent_at_80_cells():
    """Table theory-sent at 80 cells (d = 3Δx / 6Δx), measured 2026-12-17:
    the default (diffraction λ = 2, d_max 3.5) −2.1 / −1.7 %, the closest
    setting (λ = 4, d_max 4.0) −1.3 / −0.8 %; held between 1/1.5 and 1.5×
    (half a last digit added). About 50 s."""
    for lam, dmax, want in ((2.0, 3.5, (-0.021, -0.017)), (4.0, 4.0, (-0.013, -0.008))):
        got = theory.sent_errors(80, "sqrt-r", dmax, lam=lam)
        for g, w in zip(got, want):
            assert 1.5 * w - 5e-4 < g < w / 1.5 + 5e-4, (lam, dmax, got)


def _table(text):
    """{(label, d_max): [[a, b], ...]} of '−0.51 / +0.39' cells, in fractions."""
    out = {}
    for line in text.strip().splitlines():
        label, dmax, *cells = (c.strip() for c in line.split("|"))
        out[(label, float(dmax))] = [[float(v.replace("−", "-")) / 100 for v in c.split("/")]
                                     for c in cells]
    return out


def _held(got, want):
    """|got| ≤ 1.5 |want| + half the last digit shown, on the same side of 0."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    ok = np.abs(got) <= 1.5 * np.abs(want) + 5e-5
    return bool(np.all(ok & ((np.sign(got) == np.sign(want)) | (np.abs(want) < 2e-4))))


#: table theory-williams-patch, √r basis, 42² nodes (the 82² row left out)
PATCH = _table("\n".join(" | ".join(r) for r in page_rows("theory-williams-patch")
                         if "82²" not in r[0]))


@pytest.mark.slow
def test_williams_patch_table():
    """Every K error of the 42²-node rows of table theory-williams-patch
    (√r basis; the default d_max 3.5 ≤ 0.52 %, d_max 4.0 ≤ 0.33 %, λ = 4 at
    d_max 4.0 ≤ 0.55 %, visibility to −8.7 %, as measured 2026-12-17) within
    1.5× the page's value, on the same side of 0. About 45 s."""
    for label, crit, lam, dmax in theory.PATCH_ROWS:
        got = theory.williams_patch(dmax=dmax, criterion=crit, lam=lam)
        assert _held(got, PATCH[(label, dmax)]), (label, dmax, got)


@pytest.mark.slow
def test_williams_patch_loaded_by_tractions():
    """The note under theory-williams-patch: the patch loaded by its
    tractions, K_I for d = 3 … 8Δx, measured 2026-12-17: √r d_max 3.5
    −1.7, −2.1, −1.7, −1.6 %; d_max 2.5 −3.2 … −4.8 %; linear −0.7 … −1.5 %;
    Fleming +0.03 … +0.21 %. Each held at 1.5× (its range's ends for the
    ranges), on the same side of 0. About 25 s."""
    cases = ((dict(), (-0.017, -0.021, -0.017, -0.016)), (dict(dmax=2.5), (-0.032, -0.048)),
             (dict(enrich=None), (-0.007, -0.015)),
             (dict(enrich="fleming", dmax=3.0), (0.0003, 0.0021)))
    for kw, want in cases:
        KI = np.array([k[0] for k in theory.williams_patch(**kw, load="traction")])
        if len(want) == 4:
            assert _held(KI, want), (kw, KI)
        else:
            lo, hi = sorted(want, key=abs)
            assert np.all(np.sign(KI) == np.sign(hi)), (kw, KI)
            assert np.abs(KI).max() <= 1.5 * abs(hi) + 5e-5, (kw, KI)
            assert np.abs(KI).min() >= abs(lo) / 1.5 - 5e-5, (kw, KI)


#: table theory-sent, 40-cell columns (√r basis, then the linear basis)
SENT40 = _table("\n".join(" | ".join([r[0], r[1], r[3], r[5]]) for r in page_rows("theory-sent")))


@pytest.mark.slow
def test_sent_table_at_40_cells():
    """Every 40-cell entry of table theory-sent (√r and linear basis, d =
    3Δx / 6Δx against F*) within 1.5× the page's value (half a last digit
    added: the table shows 0.1 %), on the same side of 0. About 40 s."""
    for label, crit, lam, dmax in theory.SENT_ROWS:
        want = SENT40[(label, dmax)]
        for enrich, w in (("sqrt-r", want[0]), (None, want[1])):
            got = theory.sent_errors(40, enrich, dmax, crit, lam)
            ok = np.all(np.abs(got) <= 1.5 * np.abs(w) + 5e-4) and np.all(
                np.sign(got) == np.sign(w))
            assert ok, (label, dmax, enrich, got)


#: table theory-lumping: min m / max m, Δt limit (s) per row
LUMPING = {r[0]: (_num(r[1]), _num(r[2])) for r in page_rows("theory-lumping")}


@pytest.mark.slow
def test_lumping_table():
    """Table theory-lumping on the SENT scene (20 × 41 cells): the lumped
    mass ratio and the stable step of every basis and lumping within 1.5×
    (from both sides) of the values measured on 2026-12-17; for the linear
    basis also the energy balance of the fixed crack at β₁ = ½ (2.8e-3 of
    max W, held at 1.5×) and the growth run (0.2691 m, held at 1.5×: a
    regression guard for the growth, not verification)."""
    from skfem_efg import Explicit, Support
    from skfem_efg.scenes.build import build

    for label, enrich, lumping in theory.LUMPING_ROWS:
        built = build(theory.sent_growth_scene(enrich, lumping))
        m = built.model.mass()
        dt = Explicit(built.model.stiffness(), m, beta1=0.99,
                      motions=[Support(s["dofs"]) for s in built.supports]).dt_limit
        want_ratio, want_dt = LUMPING[label]
        assert want_ratio / 1.5 < m.min() / m.max() < 1.5 * want_ratio, label
        assert want_dt / 1.5 < dt < 1.5 * want_dt, label
    row = theory.lumping_row(None, "rowsum")
    assert row["energy"] < 1.5 * 2.8e-3, row
    grown = float(row["growth"].split()[1])
    assert 0.2691 / 1.5 < grown < 1.5 * 0.2691, row


@pytest.mark.slow
def test_sqrt_r_sent_over_a_w_at_d_max_4():
    """The note under theory-sent: √r basis, d_max 4.0, 40 cells, d = 6Δx
    against Tada for a/W = 0.2 … 0.6, measured 2026-12-17: −2.0, −1.7, −1.5,
    −2.3, −2.5 % (steady; before the corrections +3.9 % at 0.6); each held
    between 1/1.5 and 1.5× (half a last digit added). About 15 s."""
    for alpha, want in zip((0.2, 0.3, 0.4, 0.5, 0.6), (-0.020, -0.017, -0.015, -0.023, -0.025)):
        got = theory.sent_errors(40, "sqrt-r", 4.0, alpha=alpha, dfacs=(6,), tada=True)[0]
        assert 1.5 * want - 5e-4 < got < want / 1.5 + 5e-4, (alpha, got)
