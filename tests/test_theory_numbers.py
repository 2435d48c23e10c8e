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

from tables import theory  # noqa: E402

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
    6Δx. Measured 2026-12-17: +0.17, −0.10, +0.10, +0.05, +0.02 % at d = 2,
    2.5, 3, 4, 6Δx; held at 1.5× the largest: 0.26 %."""
    model, u, crack = sent(40, "fleming", 3.0, solution=True)
    ref = np.sqrt(np.pi * 0.5) * F_STAR
    err = [stress_intensity(model, u, crack, d=f / 40)[0] / ref - 1 for f in (2, 2.5, 3, 4, 6)]
    assert np.all(np.abs(err) < 1.5 * 0.0017), err


# the crack opening table (theory-cod), measured 2026-12-17: COD / Fleming's COD
COD = {
    ("linear", 3.5, "diffraction"): (0.972, 0.967, 0.952, 0.878, 0.811, 0.472, 0.267),
    ("√r", 3.5, "diffraction"): (0.950, 0.933, 0.872, 0.925, 0.762, 0.401, 0.250),
    ("√r", 2.5, "diffraction"): (0.925, 0.901, 0.835, 0.763, 0.569, 0.131, -0.038),
    ("√r", 2.5, "visibility"): (0.963, 0.954, 0.904, 0.849, 0.881, 1.085, 1.380),
    ("√r", 3.5, "visibility"): (1.065, 1.083, 1.099, 1.171, 1.528, 2.164, 2.857),
}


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
    basis −3.8 / −3.4 %. Measured 2026-12-17 (linear −1.26 % at 3Δx); each
    held between 1/1.5 and 1.5× its value."""
    for enrich, want in ((None, (-0.0126, -0.018)), ("sqrt-r", (-0.038, -0.034))):
        got = theory.sent_errors(40, enrich, 3.5)
        for g, w in zip(got, want):
            assert 1.5 * w < g < w / 1.5, (enrich, got)


def test_sqrt_r_sent_converges_slowly():
    """The √r basis converges, slowly: −7.4, −3.8, −2.3 % at 20, 40, 80
    cells (d = 3Δx, d_max 3.5, against F*; measured 2026-12-17; the 80-cell
    solve is in the slow test below). Here 20 and 40 cells, each held
    between 1/1.5 and 1.5× its value."""
    for nx, want in ((20, -0.074), (40, -0.038)):
        got = theory.sent_errors(nx, "sqrt-r", 3.5, dfacs=(3,))[0]
        assert 1.5 * want < got < want / 1.5, (nx, got)


@pytest.mark.slow
def test_sqrt_r_sent_at_80_cells():
    """Table theory-sent at 80 cells, d_max 3.5, diffraction: −2.3 / −1.8 %
    (d = 3Δx / 6Δx; measured 2026-12-17, held between 1/1.5 and 1.5×;
    about 25 s)."""
    got = theory.sent_errors(80, "sqrt-r", 3.5)
    for g, w in zip(got, (-0.023, -0.018)):
        assert 1.5 * w < g < w / 1.5, got
