"""The seed's beam at full size (74 × 25 nodes, 1.5 ms, 53 025 steps; about
1.5 minutes each on two cores, hence slow): the default row of
docs/fracture.md's table fracture-beam-outcomes and one cell of each other
row, which the same function (docs/tables/fracture.py: beam_summary, one
run per case and process) writes."""

import sys
from pathlib import Path

import pytest

from skfem_efg.problems import beam

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
from tables import fracture as ft  # noqa: E402

#: seed Table 5.11 (S5.3): which crack grows, and the seed's initial angles
SEED = {(0.672, "constant"): "notch", (0.705, "constant"): "both",
        (0.734, "constant"): "midspan"}

#: measured 2026-12-17 (docs/fracture.md's table, to its digits): which
#: crack grew, the first segments' angles (° from the x axis), which crack
#: started first, the peak load-point reaction (N, up to 100 µs after the
#: first initiation) and the first initiation (s)
MEASURED = {
    (0.672, "constant"): ("notch", {"notch": 71.0}, "notch", 5500.0, 934e-6),
    (0.705, "constant"): ("both", {"notch": 70.0, "midspan": 90.0}, "midspan", 5220.0, 976e-6),
    (0.734, "constant"): ("midspan", {"midspan": 90.0}, "midspan", 5230.0, 976e-6),
    (0.734, "stress"): ("midspan", {"midspan": 90.0}, "midspan", 5430.0, 976e-6),
}
CHECK = 1500 * 1.5e-3 / 53025  # s between criterion checks (42 µs)


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [0.672, 0.705, 0.734])
def test_beam_full_size_grows_the_cracks_of_table_5_11(gamma):
    """The default method (diffraction, ½-in notch, 50-step updates,
    constant speed 0.2 c_R) grows the crack(s) of the seed's Table 5.11 at
    each γ (0.672 notch, 0.705 both, 0.734 midspan: exact)."""
    assert ft.beam_summary(gamma)["grew"] == SEED[gamma, "constant"]


@pytest.mark.slow
@pytest.mark.parametrize("gamma, speed", list(MEASURED))
def test_regression_guard_beam_full_size(gamma, speed):
    """Regression guard, not verification: values from the code on
    2026-12-17 (docs/fracture.md's table; the seed: notch 70° at 0.672, 58°
    and 90° at 0.705, ≈ 4 kN, the notch with the stress-driven speed at
    0.734). Which crack grew and started first; each first segment's angle
    within 1.5° (the criterion's angle moves with round-off, see
    tests/test_kalthoff.py); the first initiation within one criterion
    check (42 µs); the peak load within 1 % (the table's 3 digits; the
    values are the table's rounded ones, hence 1 % and not its last
    digit). And,
    from another method of this library, the peak against K_Ic over the
    static K per newton of the crack that starts first
    (tests/test_fracture_beam_static.py): the dynamic run's overshoot over
    it held at 1.5× its measured value."""
    grew, angles, first, peak, start = MEASURED[gamma, speed]
    r = ft.beam_summary(gamma, speed)
    assert (r["grew"], r["first"]) == (grew, first), r
    assert set(r["angles"]) == set(angles)
    for name, a in angles.items():
        assert abs(r["angles"][name] - a) <= 1.5, (name, r["angles"])
    assert abs(r["start"] - start) < CHECK * 1.01, r["start"]
    assert abs(r["peak"] / peak - 1) < 0.01, r["peak"]
    static = ft.beam_static_k(gamma)[first, 1.5][0] / 1e3  # Pa√m per N
    over, measured = (p * static / beam.K_IC - 1 for p in (r["peak"], peak))
    assert abs(over) <= 1.5 * abs(measured), (over, measured)


@pytest.mark.slow
def test_regression_guard_beam_seed_visibility_three_quarter_inch_notch():
    """Regression guard, not verification: value from the code on
    2026-12-17 (docs/fracture.md's table, row "¾ in (John & Shah's), 300,
    visibility"; the README's Status cites it). The seed's own visibility
    criterion with the experiment's ¾-in notch and 300-step updates, γ =
    0.672: the midspan crack grows (the seed grows the notch) at a peak
    load of 4.00 kN (seed ≈ 4 kN), held within 1 % (the table's 3 digits)."""
    kw = dict(ft.BEAM_ROWS[-1][2])
    r = ft.beam_summary(0.672, "constant", **kw)
    assert r["grew"] == "midspan", r
    assert abs(r["peak"] / 4000.0 - 1) < 0.01, r["peak"]


#: one cell of each other row of the table (row index in ft.BEAM_ROWS, γ,
#: speed) as the regenerated table has it on 2026-12-17: which crack grew,
#: the first segments' angles, the peak load (N) and the first initiation (s)
OTHER_ROWS = {
    (1, 0.734, "stress"): ("midspan", {"midspan": 90.0}, 5420.0, 976e-6),
    (2, 0.672, "constant"): ("midspan", {"midspan": 90.0}, 4830.0, 891e-6),
    (3, 0.705, "constant"): ("notch", {"notch": 63.0}, 4540.0, 806e-6),
    (4, 0.734, "constant"): ("both", {"midspan": 90.0, "notch": 61.0}, 4720.0, 891e-6),
    (5, 0.705, "constant"): ("both", {"midspan": 90.0, "notch": 67.0}, 4700.0, 891e-6),
    (6, 0.734, "constant"): ("midspan", {"midspan": 90.0}, 3970.0, 764e-6),
}


@pytest.mark.slow
@pytest.mark.parametrize("row, gamma, speed", list(OTHER_ROWS))
def test_regression_guard_beam_other_rows(row, gamma, speed):
    """Regression guard, not verification: one cell of each non-default row
    of docs/fracture.md's table (the seed's 300-step updates; Fleming with
    the ½-, ¾- and ⅝-in notches; the seed's visibility criterion), the
    cell the page's argument leans on: which crack grew, each first
    segment's angle within 1.5°, the first initiation within one criterion
    check, the peak within 1 % (the table's three digits)."""
    grew, angles, peak, start = OTHER_ROWS[row, gamma, speed]
    r = ft.beam_summary(gamma, speed, **dict(ft.BEAM_ROWS[row][2]))
    assert r["grew"] == grew, r
    assert set(r["angles"]) == set(angles)
    for name, a in angles.items():
        assert abs(r["angles"][name] - a) <= 1.5, (name, r["angles"])
    assert abs(r["start"] - start) < CHECK * 1.01, r["start"]
    assert abs(r["peak"] / peak - 1) < 0.01, r["peak"]
