"""Checkpoints of an explicit run: one ``.npz`` file, written atomically.

It holds the state (u, v, a, reactions, step, t, work), the signature of
the problem (matrices, step, loads, motions: a checkpoint only resumes the
problem it was written for), each recorder's state under ``rec{k}_`` and
the driver's under ``driver_`` (with a ``driver`` entry naming its type).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..files import write_atomically
from .errors import CheckpointError
from .state import State

if TYPE_CHECKING:
    from .explicit import Explicit
    from .protocols import Driver, Recorder

DRIVER = "driver_"


def problem_signature(solver: Explicit) -> str:
    """SHA-256 (hex) of everything that defines the run of an
    :class:`~skfem_efg.solvers.explicit.Explicit` solver: K, m, dt, β₁,
    the loads and the motions."""
    h = hashlib.sha256()
    for arr in (solver.K.indptr, solver.K.indices, solver.K.data, solver.m):
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update(np.array([solver.dt, solver.beta1]).tobytes())
    for ld in solver.loads:
        h.update(ld.vector.tobytes())
        h.update(repr((type(ld.f).__name__, ld.f.times.tolist(), ld.f.values.tolist(),
                       ld.f.after)).encode())
    for mo in solver.motions:
        h.update(mo.dofs.tobytes())
        h.update(np.asarray(mo.amplitude).tobytes())
        h.update(repr((mo.kind, type(mo.f).__name__, mo.f.times.tolist(),
                       mo.f.values.tolist(), mo.f.after)).encode())
    return h.hexdigest()


def save_checkpoint(path: Path, solver: Explicit, st: State, recorders: Sequence[Recorder],
                    driver: Driver | None = None) -> None:
    """Write the checkpoint of ``solver`` at state ``st`` to ``path``."""
    arrays = {"u": st.u, "v": st.v, "a": st.a, "reactions": st.reactions,
              "scalars": np.array([st.step, st.t, st.work]),
              "signature": np.array(solver.signature())}
    for k, rec in enumerate(recorders):
        for key, val in rec.get_state().items():
            arrays[f"rec{k}_{key}"] = val
    if driver is not None:
        arrays["driver"] = np.array(type(driver).__name__)
        for key, val in driver.get_state().items():
            arrays[DRIVER + key] = val

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:  # a file object: savez adds no suffix
            np.savez(fh, **arrays)

    write_atomically(path, write)


def _read(path: Path) -> dict:
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} is corrupt or not a checkpoint: "
                              f"{err}") from None
    need = {"u", "v", "a", "reactions", "scalars", "signature"}
    if not need <= set(data):
        raise CheckpointError(f"checkpoint {path} lacks {sorted(need - set(data))}")
    return data


def _prefixed(data: dict, prefix: str) -> dict:
    return {key[len(prefix):]: val for key, val in data.items() if key.startswith(prefix)}


def load_checkpoint(path: Path, solver: Explicit, recorders: Sequence[Recorder],
                    driver: Driver | None = None) -> State:
    """The state stored in ``path``; the driver, then each recorder, is
    started on ``solver`` and given its stored state. CheckpointError for
    a corrupt file or one of another problem."""
    data = _read(path)
    if str(data["signature"]) != solver.signature():
        raise CheckpointError(f"checkpoint {path} belongs to another problem (matrices, time "
                              f"step, loads or motions differ); delete it or pass resume=False")
    stored = str(data["driver"]) if "driver" in data else None
    if (driver is None) != (stored is None):
        raise CheckpointError(f"checkpoint {path} was written "
                              + (f"with a {stored} driver and is resumed without one"
                                 if stored else "without a driver and is resumed with one"))
    step, t, work = data["scalars"]
    st = State(int(step), float(t), data["u"].copy(), data["v"].copy(), data["a"].copy(),
               float(work), data["reactions"].copy())
    if driver is not None:
        driver.start(solver)
        driver.set_state(_prefixed(data, DRIVER))
    for k, rec in enumerate(recorders):
        rec.start(solver)
        rec.set_state(_prefixed(data, f"rec{k}_"))
    return st
