"""The seed's shear wall (S6.4): where cracking starts."""

import numpy as np
import pytest

from skfem_efg.problems import shear_wall


def test_precrack_scan_bottom_crack_first():
    """10 mm pre-cracks at the mid-plane, σ₀ = 250 MPa, T₁ = 0.12 ms, 62 × 42
    nodes: the vertical crack at the bottom surface ("0 cm") reaches K_Ic
    first, at 0.124 ms (seed: 0.125 ms, Figure 6.16); the horizontal cracks
    are first closed by the compression wave (K_I < 0, no contact) and open
    later, when the wave reflected from the bottom arrives (5.5 cm at
    0.141 ms, 20.5 cm at 0.173 ms; seed: 20.5 cm at 0.13 ms)."""
    r = shear_wall.precrack_scan(heights=(0.0, 0.055, 0.205), t_end=0.2e-3)
    assert r["order"][0] == "0cm"
    assert 0.11e-3 < r["first"]["0cm"] < 0.14e-3
    k = r["names"].index("20.5cm")
    arrive = r["t"] > 0.04e-3
    assert r["KI_over_KIc"][arrive, k].min() < 0  # closed by the compression wave first
    assert np.isfinite(r["first"]["20.5cm"])
    assert np.all(np.isfinite(r["KI_over_KIc"]))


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
def test_shear_wall_experiment_one():
    """To 0.4 ms (measured): the vertical crack runs straight up from the
    bottom centre to 197 mm, where its J-domain meets the horizontal crack
    (seed ≈ 150 mm); the horizontal crack at 205 mm runs both ways along
    y ≈ 205–212 mm to x ≈ 160 and 440 mm, then curves down to y ≈ 100 mm at
    x = 108 and 492 mm (seed: curved, ≈ 400 mm long, crossing the mid-plane
    near 200 mm)."""
    r = shear_wall.run(t_end=0.4e-3)
    v = r["paths"]["vertical"]
    assert v[-1, 1] > 0.15 and np.abs(v[:, 0] - shear_wall.WIDTH / 2).max() < 0.01
    h = r["paths"]["horizontal"]
    assert np.ptp(h[:, 0]) > 0.3
    mid = np.abs(h[:, 0] - shear_wall.WIDTH / 2) < 0.1
    assert np.all(np.abs(h[mid, 1] - 0.205) < 0.015)
