"""run_study: the queue of runs, the study lock, the executor and the table."""

from __future__ import annotations

import json
import multiprocessing
import time
from collections.abc import Iterable, Mapping
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from tqdm.auto import tqdm

from ..problems import get
from .runs import (
    Scene,
    execute,
    grid,
    infrastructure_failure,
    is_fresh,
    normalise,
    read_record,
    run_id,
    scene_name,
    write_json,
)
from .table import StudyResult, table_columns, table_row, write_table

try:
    import fcntl
except ImportError:  # not POSIX: no study lock
    fcntl = None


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
    write_json(info, {"scene": name, "params": sets})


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
            started = is_fresh(runs / rid / "params.json", since)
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
        rs = [table_row(self.records[r], self.runs / r, self.root) for r in self.ids
              if r in self.records]
        columns, _ = table_columns(rs, self.param_names)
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
            rec = read_record(folder) if is_fresh(folder / "result.json", since) else None
            if rec is None and owned and broken and queue.requeue(rid, self.runs, since, alone):
                return None, broken
            if rec is None:
                rec = infrastructure_failure(self.by_id[rid], folder, self.scene, exc,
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
    _, metrics = table_columns(rs, param_names)
    return StudyResult(rs, csv_path, pq_path, ran=len(ids) - skipped, skipped=skipped,
                       failed=study.failed, wall_time_s=time.perf_counter() - t_start,
                       params=param_names, metrics=metrics)
