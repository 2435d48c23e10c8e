"""What acts on an explicit run: external loads (force vector × time
function) and prescribed motions on DOFs (displacement, velocity or
acceleration; a support is a zero displacement)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy import ndarray

from .timefunctions import TimeFunction, as_time_function

KINDS = ("displacement", "velocity", "acceleration")


@dataclass
class Load:
    """External force vector (N,), in N, times a time function."""

    vector: ndarray
    f: TimeFunction | float = 1.0
    name: str = "load"


@dataclass
class Motion:
    """Prescribed motion on DOFs: u, v or a = amplitude · f(t).

    dofs : DOF indices (FE nodes, e.g. from ``Model.dofs``); amplitude : a
    number or one per DOF (m, m/s or m/s²); kind : "displacement",
    "velocity" or "acceleration". A prescribed displacement or velocity
    starts from the DOFs' current displacement, integrated exactly over
    each step.
    """

    dofs: ndarray
    kind: str = "velocity"
    amplitude: float | ndarray = 1.0
    f: TimeFunction | float = 1.0
    name: str = "motion"


def Support(dofs: ndarray, name: str = "support") -> Motion:
    """Zero displacement on DOFs (a fixed support), with its reactions."""
    return Motion(dofs, "displacement", 0.0, 1.0, name)


def check_load(ld: Load, N: int) -> Load:
    """``ld`` with a float (N,) vector and a TimeFunction; ValueError naming it."""
    vec = np.asarray(ld.vector, dtype=float)
    if vec.shape != (N,):
        raise ValueError(f"load {ld.name!r}: vector must have shape ({N},), got {vec.shape}")
    if not np.all(np.isfinite(vec)):
        raise ValueError(f"load {ld.name!r}: non-finite entries")
    return Load(vec, as_time_function(ld.f), ld.name)


def check_motion(mo: Motion, N: int) -> Motion:
    """``mo`` with int64 DOFs in [0, N), one amplitude per DOF and a
    TimeFunction; ValueError naming it."""
    if mo.kind not in KINDS:
        raise ValueError(f"motion {mo.name!r}: kind must be one of {KINDS}, got {mo.kind!r}")
    dofs = np.asarray(mo.dofs, dtype=np.int64).ravel()
    if dofs.size == 0:
        raise ValueError(f"motion {mo.name!r}: no DOFs")
    if dofs.min() < 0 or dofs.max() >= N:
        raise ValueError(f"motion {mo.name!r}: DOFs out of range [0, {N})")
    amp = np.broadcast_to(np.asarray(mo.amplitude, dtype=float), dofs.shape).copy()
    if not np.all(np.isfinite(amp)):
        raise ValueError(f"motion {mo.name!r}: non-finite amplitude")
    return Motion(dofs, mo.kind, amp, as_time_function(mo.f), mo.name)
