"""The Kalthoff–Winkler plate: the crack runs at about 70° (experiment),
72–77° (seed's EFG)."""

import numpy as np
import pytest

from skfem_efg.problems import kalthoff


def _check(r, mode):
    assert 65.0 <= r["angle"] <= 78.0, r["angle"]
    assert r["length"] > 0.03
    s = r["sif"]
    grew = s["running"][:, 0] > 0
    assert grew.any()
    first = s["t"][np.argmax(grew)]
    assert 10e-6 < first < 40e-6  # after the wave from the impact reaches the tip
    # before initiation: mode II at the bare notch (the impact shears the
    # ligament), mode I at the tip of the seed's 79° pre-kink (it points
    # about where the hoop stress peaks)
    before = s["t"] < first
    k = np.argmax(np.abs(s["Keq"][before, 0]))
    KI, KII = abs(s["KI"][before][k, 0]), abs(s["KII"][before][k, 0])
    assert (KII > KI) if mode == "II" else (KI > 3 * KII), (KI, KII)


def test_kalthoff_31():
    """31² nodes, 90 µs, the seed's pre-kink: average angle (chord notch tip
    → final tip) measured 73.7° (seed 72.1° on 31², experiment 70°); the
    tip starts at 21.2 µs in mode I (|K_II| < K_I/3 asserted; 76²: K_I
    67, K_II 3.8 MPa√m just before it starts)."""
    _check(kalthoff.run(n=31), "I")


def test_kalthoff_31_bare_notch():
    """Without the pre-kink: measured 75.5°; initiation in mode II (K_II −72
    MPa√m, K_I −30 at 15 µs), at 16.5 µs. The path is sensitive to
    round-off (74.5–76.1° on 31² over summation orders of the stiffness
    patch, docs/fracture.md), hence the wide bounds."""
    _check(kalthoff.run(n=31, prekink=None), "II")


@pytest.mark.slow
def test_kalthoff_76():
    """76² nodes: measured 74.8° (seed 75.2°)."""
    _check(kalthoff.run(n=76), "I")


def test_kalthoff_bad_input():
    with pytest.raises(ValueError, match="node row"):
        kalthoff.build(n=41)
    with pytest.raises(ValueError, match="at least"):
        kalthoff.build(n=5)
    with pytest.raises(ValueError, match="prekink"):
        kalthoff.build(n=31, prekink=95.0)


def test_kalthoff_prekink():
    """The seed's first segment: one nodal spacing at 79° from the notch tip."""
    model, _, _ = kalthoff.build(n=31, prekink=79.0)
    p = model.cracks[0].points
    assert p.shape == (3, 2)
    e = p[2] - p[1]
    assert np.isclose(np.hypot(*e), 0.1 / 30)
    assert np.isclose(np.degrees(np.arctan2(e[1], e[0])), 79.0)
