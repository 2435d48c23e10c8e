"""docs/gen_numbers.py: the comparison that keeps documented tables honest."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
import gen_numbers as gen  # noqa: E402
from tables import Block, Table  # noqa: E402


@pytest.mark.parametrize("a, b, same", [
    ("−1.8 %", "−1.9 %", True),        # a rounding flip: one unit of the last digit
    ("−1.8 %", "−2.0 %", False),       # two units: the number moved
    ("2.31e-01", "2.32e-01", True),
    ("2.31e-01", "2.34e-01", False),
    ("0.66", "0.7", False),            # fewer digits is another text
    ("12×3", "12×3", True),
    ("singular system", "singular", False),
    ("+0.3 %", "−0.3 %", False),
])
def test_numbers_match_to_their_last_digit(a, b, same):
    assert gen._same_numbers(a, b) is same


def test_compare_skips_run_times_and_names_the_cell():
    t = Table("t", "README.md", ("grid", "error", "time"), lambda: None,
              timing_columns=(2,))
    old = gen.render(t, Block([("12×3", "1.16e-02", "0.005 s")]))
    same = gen.render(t, Block([("12×3", "1.16e-02", "9.9 s")]))
    moved = gen.render(t, Block([("12×3", "1.19e-02", "0.005 s")]))
    assert gen.compare(t, old, same) == []
    (problem,) = gen.compare(t, old, moved)
    assert "'error'" in problem and "1.16e-02" in problem and "1.19e-02" in problem


def test_every_table_has_its_block_in_its_page():
    """Each declared table sits between its markers, header as declared."""
    for t in gen.all_tables():
        assert gen.check_slow(t) == [], t.name


def test_a_row_of_the_wrong_width_is_refused():
    t = Table("t", "README.md", ("a", "b"), lambda: None)
    with pytest.raises(ValueError, match="row 0 has 3 cells"):
        gen.render(t, Block([("1", "2", "3")]))


def test_notes_are_compared_and_timed_notes_are_not():
    t = Table("t", "README.md", ("grid", "time"), lambda: None, timing_columns=(1,))
    rows = [("12×3", "0.005 s")]
    old = gen.render(t, Block(rows, notes=["EFG is 18× more accurate."],
                              timed_notes=["EFG is 15× slower."]))
    faster = gen.render(t, Block(rows, notes=["EFG is 18× more accurate."],
                                 timed_notes=["EFG is 3× slower."]))
    moved = gen.render(t, Block(rows, notes=["EFG is 25× more accurate."],
                                timed_notes=["EFG is 15× slower."]))
    assert gen.compare(t, old, faster, timed_notes=1) == []
    (problem,) = gen.compare(t, old, moved, timed_notes=1)
    assert "25×" in problem
