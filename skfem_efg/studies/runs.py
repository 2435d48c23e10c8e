"""One run of a study: its parameters, its id, its folder and its record."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import shutil
import socket
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from ..files import write_atomically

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


def write_json(path: Path, data) -> None:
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
    write_json(folder / "params.json", params)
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
    write_json(folder / "result.json", record)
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


def infrastructure_failure(params: dict, folder: Path, scene: Scene, exc: BaseException,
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
    write_json(folder / "result.json", record)
    return record


def is_fresh(path: Path, since: float) -> bool:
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
