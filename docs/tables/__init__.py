"""Measured tables of the docs: what each one measures and where it goes.

Every table of README.md and docs/ that states a measurement is a `Table`
in one of this package's modules (one module per page or topic, each with a
module-level ``TABLES`` list). ``docs/gen_numbers.py`` runs them and writes
each between its markers in its page::

    <!-- table:NAME (python docs/gen_numbers.py NAME) -->
    | ... the table, then notes and the measurement stamp ... |
    <!-- /table:NAME -->

Fast tables (seconds) are re-run by ``python docs/gen_numbers.py --check`` in
CI and must match what is committed to the last digit shown (one unit of it
for a rounding flip); slow ones (long runs, timings) are re-run by the
command in their marker and checked in CI for presence and header only.
Columns of run times are never compared: the machines are shared.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def example(name: str):
    """The module of ``examples/<name>.py`` (the examples folder is on the
    path only while it is imported)."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


@dataclass(frozen=True)
class Block:
    """What one run of a table gives.

    rows: the table's rows, cells already formatted (str).
    notes: markdown lines under the table whose numbers are deterministic
        (compared in ``--check``).
    timed_notes: lines whose numbers come from run times (never compared).
    """

    rows: Sequence[Sequence[str]]
    notes: Sequence[str] = ()
    timed_notes: Sequence[str] = ()


@dataclass(frozen=True)
class Table:
    """One measured table.

    name: marker id, unique (``[a-z0-9-]+``).
    page: the file it lives in, relative to the repository root.
    header: the column titles.
    build: runs the measurement and returns a `Block`.
    fast: True when it runs in seconds (re-run and compared in CI).
    timing_columns: indices of columns that are run times (not compared).
    what: one line, what is measured (``--list``).
    """

    name: str
    page: str
    header: Sequence[str]
    build: Callable[[], Block]
    fast: bool = True
    timing_columns: Sequence[int] = field(default_factory=tuple)
    what: str = ""
