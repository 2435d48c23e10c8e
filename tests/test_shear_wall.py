"""The seed's shear wall (S6.4): where cracking starts."""

import numpy as np
import pytest

from skfem_efg.problems import shear_wall


def test_precrack_scan_bottom_crack_first():
    """10 mm pre-cracks at the mid-plane, σ₀ = 250 MPa, T₁ = 0.12 ms, 62 × 42
    nodes, K recorded every 5.4 µs: the vertical crack at the bottom
    surface ("0 cm") reaches K_Ic first, measured 2026-12-17 at 0.1244 ms,
    the seed's 0.125 ms (Figure 6.16) to 0.6 µs, held within one record
    (5.4 µs; 1.5 × 0.6 µs is below the sampling). The horizontal cracks are
    first closed by the compression wave (K_I < 0, no contact: 20.5 cm down
    to −7.1 K_Ic here) and open later, when the wave reflected from the
    bottom arrives: 5.5 cm at 0.1406 ms, 20.5 cm at 0.1730 ms (seed:
    20.5 cm at 0.13 ms; regression guard, not verification: values from the
    code on 2026-12-17, held within one record)."""
    r = shear_wall.precrack_scan(heights=(0.0, 0.055, 0.205), t_end=0.2e-3)
    step = r["t"][1] - r["t"][0]
    assert r["order"] == ["0cm", "5.5cm", "20.5cm"]
    assert abs(r["first"]["0cm"] - 0.125e-3) < step
    assert abs(r["first"]["5.5cm"] - 0.1406e-3) < step
    assert abs(r["first"]["20.5cm"] - 0.1730e-3) < step
    k = r["names"].index("20.5cm")
    arrive = r["t"] > 0.04e-3
    assert -1.5 * 7.1 < r["KI_over_KIc"][arrive, k].min() < -7.1 / 1.5  # closed first
    assert np.all(np.isfinite(r["KI_over_KIc"]))


@pytest.mark.slow
def test_regression_guard_precrack_scan_all_heights():
    """Regression guard, not verification: values from the code on
    2026-12-17 (the seed has 20.5 cm second, at 0.13 ms). All seven
    pre-cracks to 0.3 ms: K_Ic first reached at 0cm 0.1244 ms, then 5.5 cm
    0.1406, 30.5 cm 0.1514, 10.5 and 25.5 cm 0.1568, 15.5 cm 0.1622,
    20.5 cm 0.1730 ms, each held within one record (5.4 µs); the
    compression wave closes the horizontal cracks first, 30.5 cm down to
    −13.0 K_Ic (held within 1.5× either way)."""
    r = shear_wall.precrack_scan()
    step = r["t"][1] - r["t"][0]
    want = {"0cm": 0.1244, "5.5cm": 0.1406, "10.5cm": 0.1568, "15.5cm": 0.1622,
            "20.5cm": 0.1730, "25.5cm": 0.1568, "30.5cm": 0.1514}
    for name, t in want.items():
        assert abs(r["first"][name] - t * 1e-3) < step, (name, r["first"][name])
    k = r["names"].index("30.5cm")
    low = r["KI_over_KIc"][r["t"] > 0.04e-3, k].min()
    assert -1.5 * 13.0 < low < -13.0 / 1.5, low


def test_shear_wall_growth_starts_at_the_bottom():
    """Experiment I, vertical 25 mm crack at the bottom centre and a 10 mm
    horizontal one at 205 mm, 0.5 c_s: the vertical crack grows upwards
    (seed: ≈ 150 mm, Figure 6.15) from 0.12 ms on."""
    r = shear_wall.run(t_end=0.2e-3)
    p = r["paths"]["vertical"]
    assert p[-1, 1] > 0.05
    assert abs(p[-1, 0] - shear_wall.WIDTH / 2) < 0.05
    assert np.isfinite(r["sif"]["KI"]).any()


@pytest.mark.slow
def test_regression_guard_shear_wall_experiment_one():
    """Regression guard, not verification: values from the code on
    2026-12-17 (the seed's Figures 6.15 and 7.8 are only qualitative: a
    vertical crack ≈ 150 mm and a curved horizontal one ≈ 400 mm long). To
    0.4 ms (1480 steps): the vertical crack runs straight up from the bottom
    centre (|x − 300 mm| ≤ 1.5 mm) and stops at y = 197.4 mm, where its
    J-domain reaches the horizontal crack (recorded); the horizontal crack
    at 205 mm runs both ways along y = 201.8–211.2 mm to x = 162 and
    438 mm, then curves down to (108, 97) and (492, 98) mm. Held: the stop
    within 3 mm, the straightness at 1.5 × 1.5 mm, the flat part's y within
    3 mm of its range, the ends within 10 mm."""
    r = shear_wall.run(t_end=0.4e-3)
    v = r["paths"]["vertical"]
    assert abs(v[-1, 1] - 0.1974) < 0.003, v[-1]
    assert np.abs(v[:, 0] - shear_wall.WIDTH / 2).max() < 1.5 * 0.0015
    assert [s[0] for s in r["stops"]] == ["vertical"] and "horizontal" in r["stops"][0][2]
    h = r["paths"]["horizontal"]
    flat = (h[:, 0] > 0.162 - 1e-3) & (h[:, 0] < 0.438 + 1e-3)
    assert 0.2018 - 0.003 < h[flat, 1].min() and h[flat, 1].max() < 0.2112 + 0.003
    for end, want in ((h[0], (0.1081, 0.0970)), (h[-1], (0.4922, 0.0981))):
        assert np.hypot(*(end - want)) < 0.010, end
