"""Checkpoints of an explicit run: one ``.npz`` file, written atomically.

It holds the state (u, v, a, reactions, step, t, work), each recorder's
state under ``rec{k}_`` and the driver's under ``driver_``, and a
``manifest`` (JSON) that says what the checkpoint may resume: the format
version, the problem's fingerprint (K, m, Δt, β₁, loads, motions; each
part hashed, Δt and β₁ as numbers), the fingerprint of the run's start
state, the recorders and the driver with their types, names and settings
(:func:`describe`), and a SHA-256 checksum of every stored array; the
``checksum`` entry is the manifest's own. A resume checks all of it
before it restores anything and refuses, with a :class:`CheckpointError`
that says what differs, a file altered or damaged, a problem, start,
recorder set or driver that differs, or a checkpoint past the run's end.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy import ndarray

from ..files import OutputFolderError, check_folder, write_atomically
from .errors import CheckpointError
from .state import State

if TYPE_CHECKING:
    from .explicit import Explicit
    from .protocols import Driver, Recorder

#: the checkpoint layout; a file of another version is refused
FORMAT = 2
DRIVER = "driver_"
MANIFEST, CHECKSUM = "manifest", "checksum"
_RESTART = "delete it or pass resume=False to start over"


def _sha(*chunks: bytes | memoryview) -> str:
    h = hashlib.sha256()
    for c in chunks:
        h.update(c)
    return h.hexdigest()


def array_checksum(arr: ndarray) -> str:
    """SHA-256 (hex) of an array's dtype, shape and bytes."""
    arr = np.ascontiguousarray(arr)
    return _sha(arr.dtype.str.encode(), repr(arr.shape).encode(), arr.tobytes())


def _function_key(f) -> bytes:
    return repr((type(f).__name__, f.times.tolist(), f.values.tolist(), f.after)).encode()


def problem_fingerprint(solver: Explicit) -> dict[str, Any]:
    """What defines the run of an :class:`~skfem_efg.solvers.explicit.Explicit`
    solver, part by part: hashes of K, m, the loads and the motions, and
    the time step and β₁ as numbers (the parts a resume compares)."""
    K = solver.K
    loads = [ld.vector.tobytes() + _function_key(ld.f) for ld in solver.loads]
    motions = [mo.dofs.tobytes() + np.asarray(mo.amplitude).tobytes()
               + mo.kind.encode() + _function_key(mo.f) for mo in solver.motions]
    # the arrays' own buffers (same bytes as tobytes(), without a copy of K)
    return {"stiffness K": _sha(*(memoryview(np.ascontiguousarray(a)).cast("B")
                                  for a in (K.indptr, K.indices, K.data))),
            "lumped mass m": _sha(memoryview(np.ascontiguousarray(solver.m)).cast("B")),
            "time step dt": float(solver.dt), "beta1": float(solver.beta1),
            "loads": _sha(*loads), "motions": _sha(*motions),
            **({} if solver.contact is None else {"contact": _sha(
                *(memoryview(np.ascontiguousarray(a)).cast("B") for a in (
                    solver.contact.B.indptr, solver.contact.B.indices,
                    solver.contact.B.data)))})}


def problem_signature(solver: Explicit) -> str:
    """SHA-256 (hex) of the solver's (frozen) :func:`problem_fingerprint`:
    K, m, dt, β₁, the loads and the motions."""
    return _sha(json.dumps(solver.fingerprint(), sort_keys=True).encode())


def state_fingerprint(st: State) -> str:
    """SHA-256 (hex) of a state (step, t, work, u, v, a, reactions): the
    start of a run, which a resume must share."""
    return _sha(np.array([st.step, st.t, st.work]).tobytes(),
                *(np.ascontiguousarray(x).tobytes() for x in (st.u, st.v, st.a, st.reactions)))


def _jsonable(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return repr(x)


def describe(plugin: Recorder | Driver) -> dict[str, Any]:
    """A recorder's or driver's type, ``name``, ``every`` and, when it has a
    ``settings()`` method, its settings, as JSON values (what a checkpoint
    stores and a resume compares)."""
    d = {"type": type(plugin).__name__, "name": str(plugin.name), "every": int(plugin.every)}
    settings = getattr(plugin, "settings", None)
    if callable(settings):
        d.update(settings())
    return json.loads(json.dumps(d, default=_jsonable))


def checkpoint_path(checkpoint: str | Path) -> Path:
    """``checkpoint`` as a path, its folder made (as output folders are) and
    checked writable, before a run starts: ValueError for a folder,
    :class:`~skfem_efg.files.OutputFolderError` naming the folder."""
    path = Path(checkpoint)
    if path.is_dir():
        raise CheckpointError(f"checkpoint {str(path)!r} is a folder: give a file in it, e.g. "
                              f"{str(path / 'run.npz')!r}")
    try:
        check_folder(path.parent)
    except OutputFolderError as err:
        raise OutputFolderError(f"checkpoint {str(path)!r}: {err}") from None
    return path


def save_checkpoint(path: Path, solver: Explicit, st: State, recorders: Sequence[Recorder],
                    driver: Driver | None = None, start: str = "") -> None:
    """Write the checkpoint of ``solver`` at state ``st`` to ``path``;
    ``start`` is :func:`state_fingerprint` of the run's start state."""
    arrays = {"u": st.u, "v": st.v, "a": st.a, "reactions": st.reactions,
              "scalars": np.array([st.step, st.t, st.work])}
    for k, rec in enumerate(recorders):
        for key, val in rec.get_state().items():
            arrays[f"rec{k}_{key}"] = np.asarray(val)
    if driver is not None:
        for key, val in driver.get_state().items():
            arrays[DRIVER + key] = np.asarray(val)
    manifest = {"format": FORMAT, "step": int(st.step), "t": float(st.t),
                "problem": solver.fingerprint(), "start": start,
                "recorders": [describe(r) for r in recorders],
                "driver": None if driver is None else describe(driver),
                "arrays": {key: array_checksum(val) for key, val in arrays.items()}}
    text = json.dumps(manifest, sort_keys=True)
    arrays[MANIFEST] = np.array(text)
    arrays[CHECKSUM] = np.array(_sha(text.encode()))

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:  # a file object: savez adds no suffix
            np.savez(fh, **arrays)

    write_atomically(path, write)


def _read(path: Path) -> tuple[dict, dict]:
    """The arrays and the manifest of the checkpoint at ``path``, every
    checksum verified."""
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} is corrupt or not a checkpoint: "
                              f"{err}; {_RESTART}") from None
    if MANIFEST not in data or CHECKSUM not in data:
        raise CheckpointError(f"checkpoint {path} has no manifest (written by an older "
                              f"skfem_efg, or not a checkpoint), so it cannot be checked; "
                              f"{_RESTART}")
    text = str(data.pop(MANIFEST))
    if _sha(text.encode()) != str(data.pop(CHECKSUM)):
        raise CheckpointError(f"checkpoint {path}: its manifest does not match its checksum "
                              f"(the file was altered or damaged); {_RESTART}")
    manifest = json.loads(text)
    if manifest.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path} has format {manifest.get('format')}, this "
                              f"skfem_efg reads format {FORMAT}; {_RESTART}")
    sums = manifest["arrays"]
    if set(sums) != set(data):
        raise CheckpointError(f"checkpoint {path}: arrays {sorted(set(sums) ^ set(data))} are "
                              f"missing or not in its manifest (altered); {_RESTART}")
    bad = [key for key, val in data.items() if array_checksum(val) != sums[key]]
    if bad:
        raise CheckpointError(f"checkpoint {path}: arrays {bad} do not match their checksums "
                              f"(the file was altered or damaged); {_RESTART}")
    return data, manifest


def _label(d: dict | None, keys: Sequence[str]) -> str:
    if d is None:
        return "none"
    args = []
    for k in keys:
        text = repr(d.get(k))
        args.append(f"{k}={text if len(text) <= 60 else text[:57] + '...'}")
    return f"{d['type']}({', '.join(args)})"


def plugin_difference(what: str, stored: dict | None, now: dict | None) -> str:
    """"" when two :func:`describe` dicts agree, else e.g. "recorder 1 is
    PointHistory(every=10) in the checkpoint, EnergyHistory(every=5) now"."""
    if stored == now:
        return ""
    if stored is None or now is None or stored["type"] != now["type"]:
        keys = ["every"]
    else:
        keys = [k for k in sorted(set(stored) | set(now)) if stored.get(k) != now.get(k)]
    return f"{what} is {_label(stored, keys)} in the checkpoint, {_label(now, keys)} now"


def _driver_difference(stored: dict | None, driver: Driver | None) -> str:
    now = None if driver is None else describe(driver)
    if stored is not None and now is None:
        return (f"the checkpoint was written with a driver, {_label(stored, ['name', 'every'])}"
                f", and is resumed without one (without it the run would go on with the "
                f"matrices it started from, e.g. the uncracked stiffness: pass the same "
                f"driver=...)")
    if stored is None and now is not None:
        return (f"the checkpoint was written without a driver and is resumed with one, "
                f"{_label(now, ['name', 'every'])}")
    return plugin_difference("the driver", stored, now)


def _sorted_json(ds: list) -> list[str]:
    return sorted(json.dumps(d, sort_keys=True) for d in ds)


def _recorder_differences(stored: list, now: list) -> list[str]:
    names = [d["type"] for d in stored], [d["type"] for d in now]
    if len(stored) != len(now):
        return [f"the checkpoint has {len(stored)} recorders {names[0]}, this run "
                f"{len(now)} {names[1]}"]
    diffs = [plugin_difference(f"recorder {k}", a, b) for k, (a, b) in enumerate(zip(stored,
                                                                                      now))]
    diffs = [d for d in diffs if d]
    if diffs and _sorted_json(stored) == _sorted_json(now):
        diffs.append(f"the same recorders in another order: pass them as {names[0]}")
    return diffs


def check_resume(path: Path, manifest: dict, solver: Explicit, recorders: Sequence[Recorder],
                 driver: Driver | None, start: str, end: int) -> None:
    """CheckpointError unless the checkpoint's manifest matches this run:
    the problem, the start state, the driver, the recorders (in order, with
    their settings) and an end (step ``end``) not before the checkpoint."""
    now = solver.fingerprint()
    diffs = [f"{k} {v!r} in the checkpoint, {now.get(k)!r} now" if isinstance(v, float)
             else f"{k} differs" for k, v in manifest["problem"].items() if now.get(k) != v]
    if diffs:
        raise CheckpointError(f"checkpoint {path} belongs to another problem ("
                              f"{'; '.join(diffs)}); {_RESTART}")
    if manifest["start"] != start:
        raise CheckpointError(f"checkpoint {path} continues a run from another start state "
                              f"(u, v, a, step or t of state= differ); {_RESTART}")
    diffs = [_driver_difference(manifest["driver"], driver)]
    diffs += _recorder_differences(manifest["recorders"], [describe(r) for r in recorders])
    diffs = [d for d in diffs if d]
    if diffs:
        raise CheckpointError(f"checkpoint {path} was written by another set of recorders or "
                              f"driver: {'; '.join(diffs)}. Resume with the same ones, or "
                              f"pass resume=False to start over")
    if manifest["step"] > end:
        raise CheckpointError(
            f"checkpoint {path} is at step {manifest['step']} (t = {manifest['t']:.6g} s), past "
            f"the end of this run (step {end}, t = {end * solver.dt:.6g} s): ask for t_end >= "
            f"{manifest['t']:.6g} s (steps >= {manifest['step']}), or pass resume=False to "
            f"start over")


def _prefixed(data: dict, prefix: str) -> dict:
    return {key[len(prefix):]: val for key, val in data.items() if key.startswith(prefix)}


def load_checkpoint(path: Path, solver: Explicit, recorders: Sequence[Recorder],
                    driver: Driver | None = None, start: str = "",
                    end: int | None = None) -> State:
    """The state stored in ``path``, checked against this run
    (:func:`check_resume`; ``start`` as for :func:`save_checkpoint`,
    ``end`` the run's last step) before anything is restored; then the
    driver, then each recorder, is started on ``solver`` and given its
    stored state. CheckpointError naming what differs."""
    data, manifest = _read(path)
    step, t, work = data["scalars"]
    check_resume(path, manifest, solver, recorders, driver, start,
                 int(step) if end is None else end)
    st = State(int(step), float(t), data["u"].copy(), data["v"].copy(), data["a"].copy(),
               float(work), data["reactions"].copy())
    if driver is not None:
        driver.start(solver)
        driver.set_state(_prefixed(data, DRIVER))
    for k, rec in enumerate(recorders):
        rec.start(solver)
        rec.set_state(_prefixed(data, f"rec{k}_"))
    return st
