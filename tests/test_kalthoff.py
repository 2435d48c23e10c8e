"""The Kalthoff–Winkler plate: the crack runs at about 70° (experiment),
72–77° (seed's EFG)."""

import numpy as np
import pytest

from skfem_efg.scenes import kalthoff


def _check(r):
    assert 65.0 <= r["angle"] <= 78.0, r["angle"]
    assert r["length"] > 0.03
    s = r["sif"]
    grew = s["running"][:, 0] > 0
    assert grew.any()
    first = s["t"][np.argmax(grew)]
    assert 10e-6 < first < 40e-6  # after the wave from the impact reaches the tip
    # mode II dominates before initiation (the impact shears the ligament)
    before = s["t"] < first
    k = np.argmax(np.abs(s["Keq"][before, 0]))
    assert abs(s["KII"][before][k, 0]) > abs(s["KI"][before][k, 0])


def test_kalthoff_31():
    """31² nodes, 90 µs: average angle (chord notch tip → final tip)
    measured 75.0° (74.5–76.1° before round-off-level changes in the
    stiffness patch and the diffraction factors: the path is that
    sensitive; seed 72.1° on 31², experiment 70°); initiation in mode II
    (K_II −72 MPa√m, K_I −30 at 15 µs), at 16.5 µs."""
    _check(kalthoff.run(n=31))


@pytest.mark.slow
def test_kalthoff_76():
    """76² nodes: measured 75.4° (seed 75.2°)."""
    _check(kalthoff.run(n=76))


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
