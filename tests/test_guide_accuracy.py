"""The accuracy numbers of docs/index.md that no other test holds at 1.5×
what they measure: the EFG patch test, the Williams patch per J-domain
size (Fleming and linear bases, and Fleming with visibility weights), and
the circular hole with its weights cut (visibility). The SENT, inclined
crack and diffraction-hole numbers of the same page are held in
tests/test_cracks.py; the √r basis's in docs/theory.md's generated tables."""

import pytest
from test_boundary import patch_error
from test_cracks import D_FACTORS, hole_stress, williams_patch

from skfem_efg.fracture import stress_intensity


@pytest.mark.parametrize("perturb, measured", [(0.0, 3.52e-5), (0.3, 6.74e-4)])
def test_efg_patch_test(perturb, measured):
    """docs/index.md: EFG passes the patch test to quadrature accuracy,
    displacement error 3.5e-5 (4×4 Gauss, Lagrange edges) on a regular
    grid, 6.7e-4 on 30 %-perturbed nodes (measured 2026-12-17: 3.52e-5,
    6.74e-4; the page said 1.2e-3 before), held at 1.5×."""
    assert patch_error("lagrange", 7, perturb)[0] <= 1.5 * measured


#: |K/K_exact − 1| on the 42²-node Williams patch for d = 3, 4, 6, 8 Δx,
#: (K_I, K_II), measured 2026-12-17 (docs/index.md "Accuracy")
WILLIAMS = {
    "fleming": (dict(dmax=3.0, enrich="fleming"),
                [(2.316e-3, 1.887e-3), (1.293e-3, 1.111e-3), (5.71e-4, 5.02e-4),
                 (3.17e-4, 2.91e-4)]),
    "linear": (dict(dmax=3.5),
               [(1.583e-2, 1.121e-2), (1.221e-2, 1.072e-2), (9.65e-3, 7.88e-3),
                (8.77e-3, 6.90e-3)]),
    "fleming-visibility": (dict(dmax=3.0, enrich="fleming", criterion="visibility"),
                           [(1.537e-2, 3.444e-2), (1.212e-2, 2.231e-2),
                            (7.44e-3, 1.324e-2), (5.14e-3, 9.91e-3)]),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(WILLIAMS))
def test_williams_patch_per_domain_size(name):
    """docs/index.md: Williams field (K_I = 1, K_II = 0.5) imposed on a
    42²-node patch, d = 3 / 4 / 6 / 8 Δx: Fleming (d_max 3) 0.23 / 0.13 /
    0.057 / 0.032 % (K_I), linear (d_max 3.5) 1.6 / 1.2 / 0.96 / 0.88 %;
    Fleming with visibility weights 1.5 / 1.2 / 0.74 / 0.51 % (K_I) and
    3.4 … 1.0 % (K_II). Each K error of WILLIAMS (measured 2026-12-17) at
    1.5× what it measures; visibility also from below (the claim is that
    it is worse than diffraction)."""
    kw, measured = WILLIAMS[name]
    model, u, crack, h = williams_patch(**kw)
    for f, (mI, mII) in zip(D_FACTORS, measured):
        KI, KII = stress_intensity(model, u, crack, d=f * h)
        eI, eII = abs(KI - 1), abs(KII / 0.5 - 1)
        assert eI <= 1.5 * mI and eII <= 1.5 * mII, (f, eI, eII)
        if name == "fleming-visibility":
            assert eI >= mI / 1.5, (f, eI)


@pytest.mark.slow
def test_hole_with_cut_weights_overshoots():
    """docs/index.md: at a wide hole cutting the weights (visibility) leaves
    shadow-line jumps, the edge stress reads 3.23 against Kirsch's 2.99
    at r = 1.001a (+8.0 %; measured 2026-12-17 3.2323), where not cutting
    (the default "auto" here) reads 2.98 (−0.5 %, held in test_cracks.py).
    The visibility error held at 1.5× both ways."""
    r = 0.1001
    kirsch = 1 + 0.5 * (0.1 / r) ** 2 + 1.5 * (0.1 / r) ** 4
    err = float(hole_stress([0.1001], "visibility")[0]) / kirsch - 1
    assert 0.080 / 1.5 <= err <= 1.5 * 0.080, err
