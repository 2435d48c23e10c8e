"""Parameter studies: many independent runs of one scene, on any executor.

A *scene* is a top-level (picklable) callable ``scene(params, folder) ->
dict`` that runs one simulation with the parameters ``params`` (a dict of
JSON scalars), writes its artefacts into ``folder`` (an empty directory of
its own) and returns summary metrics (a flat dict of JSON scalars).

:func:`run_study` runs a list of parameter sets (or a :func:`grid`)
through a :class:`concurrent.futures.Executor` — a local process pool by
default, or a Dask ``distributed.Client`` — and keeps everything on disk::

    folder/
      study.json            scene name, parameter sets
      runs/<run_id>/        one folder per run (id = hash of its parameters)
        params.json
        result.json         written atomically when the run ends (ok or failed)
        traceback.txt       when it failed
        ...                 the scene's artefacts
      results.csv           the tidy table (one row per run)
      results.parquet       the same, when pyarrow is importable
      study.lock            held while a process runs the study

A run counts as finished once its ``result.json`` exists; re-running a
study skips finished runs (``force=True`` repeats them; failed runs are
repeated unless ``retry_failed=False``), so an interrupted study resumes
where it stopped. Workers must see ``folder`` (a shared file system on a
cluster).
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import multiprocessing
import os
import shutil
import socket
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from tqdm.auto import tqdm

from .files import write_atomically
from .problems import get

try:
    import fcntl
except ImportError:  # not POSIX: no study lock
    fcntl = None

Scene = Callable[[dict, Path], Mapping]

#: columns the runner writes; parameters and metrics must not use these names
RESERVED = ("run_id", "status", "run_time_s", "error_type", "error_message", "traceback",
            "folder", "artefacts", "host", "pid", "started")
_OWN_FILES = {"params.json", "result.json", "traceback.txt"}


def grid(**axes: Iterable) -> list[dict]:
    """Cartesian product of parameter axes, last axis fastest:
    ``grid(nx=[20, 40], enrich=[None, "fleming"])`` → 4 parameter sets."""
    for name, values in axes.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise TypeError(f"grid axis {name!r} must be a list of values, got {values!r}")
    names = list(axes)
    return [dict(zip(names, combo)) for combo in itertools.product(*(list(axes[n])
                                                                    for n in names))]


def _scalar(value, where: str):
    """A JSON scalar from a Python/NumPy scalar; TypeError otherwise."""
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:
        value = value.item()  # numpy scalar
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value
    raise TypeError(f"{where} must be None, bool, int, float or str, got {type(value).__name__}"
                    f" {value!r}")


def normalise(params: Mapping) -> dict:
    """Parameters as a plain dict of JSON scalars with string keys (order
    kept); TypeError / ValueError naming the offending entry."""
    if not isinstance(params, Mapping):
        raise TypeError(f"a parameter set must be a dict, got {type(params).__name__}")
    out = {}
    for key, value in params.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"parameter names must be non-empty strings, got {key!r}")
        if key in RESERVED:
            raise ValueError(f"parameter name {key!r} is reserved for the results table")
        v = _scalar(value, f"parameter {key!r}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"parameter {key!r} is {v}")
        out[key] = v
    return out


def run_id(params: Mapping) -> str:
    """Stable 12-hex-digit id: SHA-256 of the parameters' canonical JSON
    (sorted keys; 3 and 3.0 are different parameters)."""
    text = json.dumps(normalise(params), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def scene_name(scene: Callable) -> str:
    """``module:qualname`` of a scene."""
    return f"{getattr(scene, '__module__', '?')}:{getattr(scene, '__qualname__', repr(scene))}"


def _write_json(path: Path, data) -> None:
    def write(tmp):
        with open(tmp, "w") as fh:
            json.dump(data, fh, indent=1, allow_nan=True)
            fh.write("\n")
    write_atomically(path, write)


def execute(scene: Scene, params: dict, folder: str | Path) -> dict:
    """Run one scene in an emptied ``folder`` and write ``result.json``
    there atomically (also on failure). Returns the record. Runs on the
    worker; exceptions of the scene are recorded, never raised."""
    folder = Path(folder)
    if folder.exists():
        shutil.rmtree(folder)  # leftovers of an interrupted or forced run
    folder.mkdir(parents=True)
    _write_json(folder / "params.json", params)
    record = {"run_id": folder.name, "scene": scene_name(scene), "params": params,
              "status": "ok", "metrics": {}, "error_type": None, "error_message": None,
              "traceback": None, "host": socket.gethostname(), "pid": os.getpid(),
              "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    t0 = time.perf_counter()
    try:
        metrics = scene(dict(params), folder)
        record["metrics"] = _check_metrics(metrics, params)
    except Exception as exc:  # noqa: BLE001 — every failure is data
        record.update(status="failed", error_type=type(exc).__name__,
                      error_message=str(exc), traceback="traceback.txt")
        tb = traceback.format_exc()
        write_atomically(folder / "traceback.txt", lambda tmp: Path(tmp).write_text(tb))
    record["run_time_s"] = time.perf_counter() - t0
    record["artefacts"] = sorted(str(p.relative_to(folder)) for p in folder.rglob("*")
                                 if p.is_file() and p.name not in _OWN_FILES
                                 and not p.name.startswith("."))
    _write_json(folder / "result.json", record)
    return record


def _check_metrics(metrics, params: dict) -> dict:
    if not isinstance(metrics, Mapping):
        raise TypeError(f"the scene returned {type(metrics).__name__}, expected a dict of "
                        "metrics")
    out = {}
    for key, value in metrics.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"metric names must be non-empty strings, got {key!r}")
        if key in RESERVED or key in params:
            raise ValueError(f"metric name {key!r} collides with a "
                             f"{'parameter' if key in params else 'reserved column'}")
        v = _scalar(value, f"metric {key!r}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"metric {key!r} is {v} (return None for 'not applicable')")
        out[key] = v
    return out


def _infrastructure_failure(params: dict, folder: Path, scene: Scene, exc: BaseException,
                            attempts: int) -> dict:
    """Record a run whose worker died or could not run it at all."""
    folder.mkdir(parents=True, exist_ok=True)
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    write_atomically(folder / "traceback.txt", lambda tmp: Path(tmp).write_text(tb))
    record = {"run_id": folder.name, "scene": scene_name(scene), "params": params,
              "status": "failed", "metrics": {}, "error_type": type(exc).__name__,
              "error_message": f"{exc} (the worker died or could not run the task; "
                               f"{attempts} attempt(s))",
              "traceback": "traceback.txt", "host": None, "pid": None, "started": None,
              "run_time_s": None, "artefacts": []}
    _write_json(folder / "result.json", record)
    return record


def _fresh(path: Path, since: float) -> bool:
    """Whether ``path`` exists and was written after ``since`` (epoch s)."""
    try:
        return path.stat().st_mtime >= since
    except OSError:
        return False


def read_record(folder: Path) -> dict | None:
    """The run's ``result.json`` or None (not finished, or unreadable)."""
    try:
        with open(folder / "result.json") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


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


def _row(record: dict, folder: Path, root: Path) -> dict:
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


def _columns(rows: list[dict], params: list[str]) -> tuple[list[str], list[str]]:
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
            rows.append(_row(rec, run, root))
    return rows


def _as_executor(executor, max_workers: int | None):
    """(executor, owned): a Dask Client becomes its ``get_executor()``;
    None becomes a local process pool (forkserver where available)."""
    if executor is None:
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        return ProcessPoolExecutor(max_workers=max_workers, mp_context=ctx), True
    if isinstance(executor, Executor):
        return executor, False
    if hasattr(executor, "get_executor"):  # distributed.Client (dask imported by its owner)
        return executor.get_executor(pure=False), False
    raise TypeError(f"executor must be a concurrent.futures.Executor or a "
                    f"distributed.Client, got {type(executor).__name__}")


def run_study(scene: Scene | str, params: Iterable[Mapping] | Mapping[str, Iterable],
              folder: str | Path, executor: Executor | Any = None, *, force: bool = False,
              retry_failed: bool = True, max_workers: int | None = None,
              progress: bool = True, retries: int = 1, table_every: float = 5.0
              ) -> StudyResult:
    """Run ``scene`` once per parameter set, each run independent.

    Parameters
    ----------
    scene : top-level callable ``scene(params: dict, folder: Path) -> dict``,
        or its name (``"sent"``, ``"cantilever"``, ``"module:function"``; see
        :data:`skfem_efg.problems.SCENES`).
    params : list of parameter dicts, or a dict of axes (→ :func:`grid`).
    folder : study folder (created); must be visible to the workers.
    executor : None (local :class:`~concurrent.futures.ProcessPoolExecutor`
        with ``max_workers``), any :class:`~concurrent.futures.Executor`, or a
        Dask ``distributed.Client`` (runs go through ``client.get_executor()``).
    force : repeat finished runs too.
    retry_failed : repeat runs recorded as failed (default); else keep them.
    retries : when a local worker process dies (segfault, out of memory,
        ``os._exit``), the runs it may have been running are repeated one at a
        time; a run that kills its worker alone more than ``retries`` times is
        recorded as failed. Dask retries lost workers itself (``KilledWorker``
        is recorded as the failure).
    table_every : rewrite the table at most this often [s] while running.

    Returns a :class:`StudyResult`; the table is on disk whatever happens.
    """
    t_start = time.perf_counter()
    if isinstance(scene, str):
        scene = get(scene)
    if not callable(scene):
        raise TypeError(f"scene must be a callable or a scene name, got {scene!r}")
    sets = grid(**params) if isinstance(params, Mapping) else [normalise(p) for p in params]
    sets = [normalise(p) for p in sets]
    if not sets:
        raise ValueError("a study needs at least one parameter set")
    ids = [run_id(p) for p in sets]
    seen: dict[str, int] = {}
    for i, rid in enumerate(ids):
        if rid in seen:
            raise ValueError(f"parameter sets {seen[rid]} and {i} are identical: {sets[i]}")
        seen[rid] = i
    root = Path(folder)
    (root / "runs").mkdir(parents=True, exist_ok=True)
    lock = _lock(root)
    try:
        return _run_locked(scene, sets, ids, root, executor, force, retry_failed, max_workers,
                           progress, retries, table_every, t_start)
    finally:
        lock.close()  # releases the lock (so does the kernel when the process dies)


def _lock(root: Path) -> IO:
    """An exclusive lock on ``root/study.lock``: one process per study
    folder at a time (POSIX; elsewhere no lock)."""
    fh = open(root / "study.lock", "a")
    if fcntl is None:
        return fh
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise RuntimeError(f"another process is running the study in {root}") from None
    return fh


def _claim_folder(root: Path, name: str, sets: list[dict], force: bool) -> None:
    """Write ``study.json``; ValueError if the folder holds another scene's study."""
    info = root / "study.json"
    if info.exists() and not force:
        old = json.loads(info.read_text()).get("scene")
        if old != name:
            raise ValueError(f"{root} holds a study of scene {old!r}, not {name!r}; use another "
                             "folder or force=True")
    _write_json(info, {"scene": name, "params": sets})


def _finished_runs(ids: list[str], runs: Path, name: str, force: bool,
                   retry_failed: bool) -> tuple[dict[str, dict], list[str]]:
    """(records of the runs to keep, ids of the runs to do)."""
    records: dict[str, dict] = {}
    todo = []
    for rid in ids:
        rec = None if force else read_record(runs / rid)
        if rec is not None and rec.get("scene") == name and (
                rec["status"] == "ok" or not retry_failed):
            records[rid] = rec
        else:
            todo.append(rid)
    return records, todo


@dataclass
class _Queue:
    """Runs still to do: ``todo`` goes out as one batch; ``suspects`` (runs
    started when a local worker died) go one at a time, each allowed
    ``retries`` deaths of its worker while running alone."""

    todo: list[str]
    retries: int
    suspects: list[str] = field(default_factory=list)
    solo_breaks: dict[str, int] = field(default_factory=dict)

    def __post_init__(self):
        self.solo_breaks = dict.fromkeys(self.todo, 0)

    def __bool__(self) -> bool:
        return bool(self.todo or self.suspects)

    def next_batch(self) -> list[str]:
        batch, self.todo = (self.todo, []) if self.todo else ([self.suspects.pop(0)], [])
        return batch

    def requeue(self, rid: str, runs: Path, since: float, alone: bool) -> bool:
        """Queue a run again after its local worker died (False: give up)."""
        if not alone:  # which run killed the worker? rerun suspects alone
            started = _fresh(runs / rid / "params.json", since)
            (self.suspects if started else self.todo).append(rid)
            return True
        self.solo_breaks[rid] += 1
        if self.solo_breaks[rid] <= self.retries:
            self.suspects.append(rid)
            return True
        return False


@dataclass
class _StudyRun:
    """One :func:`run_study` call inside its locked folder: the records so
    far, the table written from them, the progress bar."""

    scene: Scene
    ids: list[str]
    by_id: dict[str, dict]
    root: Path
    param_names: list[str]
    records: dict[str, dict]
    bar: Any = None
    failed: int = 0

    @property
    def runs(self) -> Path:
        return self.root / "runs"

    def table(self) -> tuple[list[dict], list[str], tuple[Path, Path | None]]:
        """Write the table of the finished runs: (rows, columns, paths)."""
        rs = [_row(self.records[r], self.runs / r, self.root) for r in self.ids
              if r in self.records]
        columns, _ = _columns(rs, self.param_names)
        return rs, columns, write_table(rs, columns, self.root)

    def record(self, rid: str, rec: dict) -> None:
        self.records[rid] = rec
        self.failed += rec["status"] == "failed"
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, refresh=False)

    def outcome(self, fut, rid: str, queue: _Queue, since: float, alone: bool,
                owned: bool) -> tuple[dict | None, bool]:
        """(the run's record, or None when it is queued again; whether its
        worker pool broke)."""
        try:
            return fut.result(), False
        except BaseException as exc:  # worker died / task not runnable
            if isinstance(exc, KeyboardInterrupt):
                raise
            broken = isinstance(exc, BrokenProcessPool)
            folder = self.runs / rid
            rec = read_record(folder) if _fresh(folder / "result.json", since) else None
            if rec is None and owned and broken and queue.requeue(rid, self.runs, since, alone):
                return None, broken
            if rec is None:
                rec = _infrastructure_failure(self.by_id[rid], folder, self.scene, exc,
                                              queue.solo_breaks.get(rid, 0) or 1)
            return rec, broken

    def run(self, queue: _Queue, executor: Any, max_workers: int | None,
            table_every: float) -> None:
        """Run the queue to its end, rewriting the table at most every
        ``table_every`` s; a broken local pool is replaced."""
        pool, owned = (None, False)
        last_table = time.monotonic()
        try:
            while queue:
                if pool is None:
                    pool, owned = _as_executor(executor, max_workers)
                batch = queue.next_batch()
                since = time.time() - 0.05  # file times lag the clock by up to a tick
                futures = {pool.submit(execute, self.scene, self.by_id[rid], self.runs / rid): rid
                           for rid in batch}
                broken = False
                for fut in as_completed(futures):
                    rid = futures[fut]
                    rec, b = self.outcome(fut, rid, queue, since, len(batch) == 1, owned)
                    broken = broken or b
                    if rec is None:
                        continue
                    self.record(rid, rec)
                    if time.monotonic() - last_table > table_every:
                        self.table()
                        last_table = time.monotonic()
                if broken and owned:
                    pool.shutdown(wait=True, cancel_futures=True)
                    pool = None
        finally:
            if owned and pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)


def _run_locked(scene: Scene, sets: list[dict], ids: list[str], root: Path, executor: Any,
                force: bool, retry_failed: bool, max_workers: int | None, progress: bool,
                retries: int, table_every: float, t_start: float) -> StudyResult:
    name = scene_name(scene)
    _claim_folder(root, name, sets, force)
    param_names: list[str] = []
    for p in sets:
        param_names += [k for k in p if k not in param_names]
    records, todo = _finished_runs(ids, root / "runs", name, force, retry_failed)
    skipped = len(records)
    study = _StudyRun(scene, ids, dict(zip(ids, sets)), root, param_names, records)
    if progress:
        study.bar = tqdm(total=len(ids), initial=skipped, desc=Path(root).name, unit="run")
    study.failed = sum(r["status"] == "failed" for r in records.values())
    try:
        study.run(_Queue(todo, retries), executor, max_workers, table_every)
    except BaseException:
        if study.records:
            study.table()  # whatever finished is in the table, even on Ctrl-C
        raise
    finally:
        if study.bar is not None:
            study.bar.close()
    rs, columns, (csv_path, pq_path) = study.table()
    _, metrics = _columns(rs, param_names)
    return StudyResult(rs, csv_path, pq_path, ran=len(ids) - skipped, skipped=skipped,
                       failed=study.failed, wall_time_s=time.perf_counter() - t_start,
                       params=param_names, metrics=metrics)
