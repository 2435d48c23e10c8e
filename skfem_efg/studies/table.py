"""The tidy table of a study (results.csv, results.parquet) and its reader."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..files import write_atomically
from .runs import RESERVED, read_record


@dataclass
class StudyResult:
    """Outcome of :func:`run_study`: the table rows (dicts, in the order of
    the parameter sets) and where they were written."""

    rows: list[dict]
    csv: Path
    parquet: Path | None
    ran: int = 0
    skipped: int = 0
    failed: int = 0
    wall_time_s: float = 0.0
    params: list[str] = field(default_factory=list)
    metrics: list[str] = field(default_factory=list)

    def column(self, name: str) -> list:
        """One column (parameter, metric or runner column) as a list."""
        if self.rows and not any(name in r for r in self.rows):
            raise KeyError(f"no column {name!r}; have {list(self.rows[0])}")
        return [r.get(name) for r in self.rows]

    def select(self, **params: Any) -> list[dict]:
        """Rows whose parameters equal the given values."""
        return [r for r in self.rows if all(r.get(k) == v for k, v in params.items())]

    def ok(self) -> list[dict]:
        return [r for r in self.rows if r["status"] == "ok"]


def table_row(record: dict, folder: Path, root: Path) -> dict:
    row = {"run_id": record["run_id"], "status": record["status"]}
    row.update(record["params"])
    row.update(record["metrics"])
    row.update(run_time_s=record.get("run_time_s"), error_type=record.get("error_type"),
               error_message=record.get("error_message"),
               traceback=(str((folder / record["traceback"]).relative_to(root))
                          if record.get("traceback") else None),
               folder=str(folder.relative_to(root)),
               artefacts=";".join(record.get("artefacts") or []),
               host=record.get("host"), pid=record.get("pid"), started=record.get("started"))
    return row


def table_columns(rows: list[dict], params: list[str]) -> tuple[list[str], list[str]]:
    metrics: list[str] = []
    for r in rows:
        for k in r:
            if k not in RESERVED and k not in params and k not in metrics:
                metrics.append(k)
    return ["run_id", "status", *params, *metrics, *RESERVED[2:]], metrics


def write_table(rows: list[dict], columns: list[str], root: Path) -> tuple[Path, Path | None]:
    """``results.csv`` (always) and ``results.parquet`` (when pyarrow is
    importable), both atomically. Empty cells / nulls for missing values."""
    def write_csv(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns, restval="")
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if v is None else v) for k, v in r.items()})

    path = write_atomically(root / "results.csv", write_csv)
    try:  # optional: the parquet table only
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return path, None
    data = {c: [r.get(c) for r in rows] for c in columns}
    arrays = {}
    for c, values in data.items():
        try:
            arrays[c] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed types: keep them as text
            arrays[c] = pa.array([None if v is None else str(v) for v in values])
    table = pa.table(arrays)
    pq_path = write_atomically(root / "results.parquet", lambda tmp: pq.write_table(table, tmp))
    return path, pq_path


def read_table(folder: str | Path) -> list[dict]:
    """Rows of every finished run in a study folder (from the runs'
    ``result.json``, so also for a study that is still running)."""
    root = Path(folder)
    rows = []
    for run in sorted((root / "runs").glob("*")):
        rec = read_record(run)
        if rec is not None:
            rows.append(table_row(rec, run, root))
    return rows
