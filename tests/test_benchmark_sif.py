"""The SENT K_I errors of docs/benchmarks.md (f), against the converged
F* = 2.8246 (REFERENCES §7; Tada's polynomial gives 2.8291): SENT, plane
strain, a/W = 0.5, d = 3Δx, the bases and settings of
benchmarks/sif_error_vs_time.py. Each error is held at 1.5× its magnitude
measured on 2026-12-17, with its sign."""

import numpy as np
import pytest

from skfem_efg.problems.edge_crack import F_STAR, sent

BASES = {"linear": (None, 3.5, "diffraction"), "sqrt-r": ("sqrt-r", 3.5, "diffraction"),
         "fleming": ("fleming", 3.0, "diffraction"),
         "linear, visibility": (None, 2.0, "visibility"),
         "fleming, visibility": ("fleming", 3.0, "visibility")}

#: K_I / (σ√(πa)·F*) − 1 measured on 2026-12-17 (docs/benchmarks.md (f))
MEASURED = {("linear", 20): -0.03477, ("linear", 40): -0.01306,
            ("sqrt-r", 20): -0.07083, ("sqrt-r", 40): -0.03624,
            ("fleming", 20): -0.00153, ("fleming", 40): +0.00094,
            ("linear, visibility", 20): +0.02993, ("linear, visibility", 40): +0.00217,
            ("fleming, visibility", 20): -0.01103, ("fleming, visibility", 40): -0.00792}
MEASURED_80 = {"linear": -0.0027, "sqrt-r": -0.0212, "fleming": +0.0017,
               "linear, visibility": -0.0117, "fleming, visibility": -0.0078}


def _error(basis: str, nx: int) -> float:
    enrich, dmax, criterion = BASES[basis]
    KI, _, _ = sent(nx, enrich, dmax, criterion=criterion)
    return KI / (np.sqrt(np.pi * 0.5) * F_STAR) - 1


@pytest.mark.parametrize("basis,nx", sorted(MEASURED))
def test_sent_error_against_f_star(basis, nx):
    """20 and 40 cells across (docs/benchmarks.md (f), the fast table):
    measured values in MEASURED (2026-12-17), held at 1.5× with their sign."""
    err, ref = _error(basis, nx), MEASURED[basis, nx]
    assert np.sign(err) == np.sign(ref) and abs(err) <= 1.5 * abs(ref), (basis, nx, err)


@pytest.mark.slow
@pytest.mark.parametrize("basis", sorted(MEASURED_80))
def test_sent_error_against_f_star_80_cells(basis):
    """80 cells across (docs/benchmarks.md (f), the slow table): measured
    −0.26, −2.29, +0.18, −1.15, −0.55 % (linear, √r, Fleming, linear
    visibility, Fleming visibility; 2026-12-17), held at 1.5× with their sign;
    about 65 s in all on 2 idle cores."""
    err, ref = _error(basis, 80), MEASURED_80[basis]
    assert np.sign(err) == np.sign(ref) and abs(err) <= 1.5 * abs(ref), (basis, err)
