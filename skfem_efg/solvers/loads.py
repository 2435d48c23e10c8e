"""What acts on an explicit run: external loads (force vector × time
function) and prescribed motions on DOFs (displacement, velocity or
acceleration; a support is a zero displacement), and the motions' values
at t = 0."""

from __future__ import annotations

import warnings
from collections.abc import Iterable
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
    "velocity" or "acceleration". A prescribed displacement is
    u = amplitude · f(t) from t = 0 on (the initial state puts the DOFs
    there, at rest; a run continues from its state's displacement by the
    increments of f); a prescribed velocity starts from the DOFs' initial
    displacement, integrated exactly over each step.
    """

    dofs: ndarray
    kind: str = "velocity"
    amplitude: float | ndarray = 1.0
    f: TimeFunction | float = 1.0
    name: str = "motion"


def Support(dofs: ndarray, name: str = "support") -> Motion:
    """Zero displacement on DOFs (a fixed support), with its reactions."""
    return Motion(dofs, "displacement", 0.0, 1.0, name)


#: the names of motions and supports made without one: several may share
#: them (but a :class:`~.recorders.ReactionHistory` cannot pick one by it)
DEFAULT_NAMES = ("motion", "support")


def as_list(items, cls: type, arg: str) -> list:
    """``items`` as a list; a single ``cls`` object is a list of one.
    ValueError naming ``arg`` when it is neither one nor a sequence."""
    if isinstance(items, cls):
        return [items]
    if isinstance(items, (str, bytes, dict)) or not isinstance(items, Iterable):
        raise ValueError(f"{arg} must be a list of {cls.__name__} objects, got "
                         f"{type(items).__name__}: pass a list")
    return list(items)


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


def check_motion_names(motions: list[Motion]) -> None:
    """ValueError naming a name that two motions or supports share (a
    :class:`~.recorders.ReactionHistory` finds its motion by name), unless
    it is one of :data:`DEFAULT_NAMES`."""
    names = [mo.name for mo in motions]
    for name in dict.fromkeys(names):
        where = [i for i, n in enumerate(names) if n == name]
        if len(where) > 1 and name not in DEFAULT_NAMES:
            raise ValueError(f"motions: {len(where)} motions or supports are named {name!r} "
                             f"(motions{where}): give each its own name=...")


def prescribe_start(motions: list[Motion], u: ndarray, v: ndarray, a: ndarray,
                    u_given: bool = True, v_given: bool = True) -> None:
    """Put the motions' DOFs of u, v, a (N,) at their values at t = 0, in
    place (motions from :func:`check_motion`): a displacement's
    u = amplitude · f(0) at rest (v = 0), a velocity's v = amplitude · f(0),
    an acceleration's a = amplitude · f(0). A given u or v (``u_given``,
    ``v_given``) that differs there is replaced, with a UserWarning
    naming the DOF and the motion."""
    for mo in motions:
        val = mo.amplitude * mo.f(0.0)
        if mo.kind == "displacement":
            _replace(u, mo, val + 0.0, "u0", u_given)  # + 0.0: no -0.0 from amplitude < 0
            _replace(v, mo, np.zeros(mo.dofs.size), "v0", v_given)
        elif mo.kind == "velocity":
            _replace(v, mo, val, "v0", v_given)
        else:
            a[mo.dofs] = val


def _replace(x: ndarray, mo: Motion, want: ndarray, arg: str, given: bool) -> None:
    """x[mo.dofs] = want where they differ (warning if ``given``)."""
    bad = np.nonzero(x[mo.dofs] != want)[0]
    if not bad.size:
        return
    if given:
        k, dof = bad[0], mo.dofs[bad[0]]
        what = ("support" if mo.kind == "displacement" and not np.any(mo.amplitude)
                else f"{mo.kind} motion")
        warnings.warn(f"initial_state: {arg} is {x[dof]:.6g} at DOF {dof} ({bad.size} of the "
                      f"{mo.dofs.size} DOFs of the {what} {mo.name!r}), which prescribes "
                      f"{arg[0]} = {want[k]:.6g} there at t = 0: the prescribed value is used",
                      UserWarning, stacklevel=4)
    x[mo.dofs[bad]] = want[bad]
