"""The J-domain a tip keeps between evaluations (fracture/jdomain.py): the
integrals as linear functionals of u, u̇, ü equal the evaluation from the
fields at the points; a crack update makes the tip's domain anew."""

import numpy as np
import pytest
import skfem

from skfem_efg import Elastic, Model
from skfem_efg.fracture import interaction
from skfem_efg.fracture.interaction import stress_intensity
from skfem_efg.geometry import Crack

MAT = Elastic(200e9, 0.3, 7850.0)


def _model(tip_x: float = 0.53, efg=lambda c: c[0] < 2):
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 21), np.linspace(0, 1, 21))
    crack = Crack(np.array([[0.0, 0.5], [tip_x, 0.52]]), tips="end", name="c")
    return Model(m, MAT, efg=efg, interface="auto", cracks=[crack], enrich="fleming"), crack


@pytest.mark.parametrize("speed", [0.0, 900.0])
@pytest.mark.parametrize("hybrid", [False, True])
def test_functional_equals_the_fields_at_the_points(speed, hybrid):
    """Random u, u̇, ü (static and dynamic, stationary and running tip, the
    square over EFG only or over EFG, interface and FE cells): the kept
    functional gives the direct evaluation's integrals to 1e-12 of their
    size (measured 2026-12-17: ≤ 4e-15)."""
    model, crack = _model(efg=(lambda c: c[0] < 0.62) if hybrid else (lambda c: c[0] < 2))
    rng = np.random.default_rng(3)
    u, v, a = rng.standard_normal((3, model.N))
    own = interaction.model_crack(model, crack)
    d = 0.09 if hybrid else 0.15  # hybrid: the square reaches the FE cells at x > 0.62
    tip = interaction._TipDomain(model, crack, own, "end", d, ())
    if hybrid:
        assert tip.points.x[0].max() > 0.62
    geo = tip.geometry(speed)
    for state in ((u, None, None), (u, v, a)):
        direct = geo.integrals(tip.selected.samples(*state), selected=True)
        kept = tip.functional(speed).integrals(*state)
        assert np.abs(kept - direct).max() <= 1e-12 * np.abs(direct).max()


def test_repeated_evaluations_agree_and_an_update_renews_the_domain():
    """A stationary tip read again gives the same K (to round-off: the
    first reading comes from the fields at the points); after the model's
    crack grows, K at the new tip equals that of a model built with the
    grown crack (to 1e-9: the updated and the fresh model agree to
    round-off), not the old tip's."""
    model, crack = _model()
    K = model.stiffness()
    rng = np.random.default_rng(0)
    u = rng.standard_normal(model.N)
    k1 = stress_intensity(model, u, crack)
    for _ in range(2):  # the first reading from the fields, the next from the functional
        assert np.allclose(stress_intensity(model, u, crack), k1, rtol=1e-12, atol=0)
    grown = Crack(np.vstack([crack.points, [[0.61, 0.53]]]), tips="end", name="c")
    model.update_cracks([grown], K)
    k2 = stress_intensity(model, u, grown)
    fresh, _ = _model()
    fresh.update_cracks([grown])
    k3 = stress_intensity(fresh, u, grown)
    assert k2 != k1
    assert np.allclose(k2, k3, rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match="not the model's crack"):
        stress_intensity(model, u, crack)
