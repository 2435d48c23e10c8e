"""Recorders of time histories for :class:`~skfem_efg.solvers.explicit.Explicit`.

Each is a :class:`~skfem_efg.solvers.protocols.Recorder`: ``name`` and
``every`` (steps), ``start(solver)``, ``record(solver, state)``, ``data()``
(dict of arrays, first axis = time), ``get_state``/``set_state`` for
checkpoints and ``settings()`` (what a checkpoint compares on resume).
:class:`HistoryRecorder` implements all but ``record`` for recorders that
append one row of values per record.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

from ..partition import as_points

if TYPE_CHECKING:
    from ..model import Model
    from .explicit import Explicit
    from .state import State

QUANTITIES = ("u", "v", "a", "sigma")


class HistoryRecorder:
    """Base of the recorders that append rows: times ``t`` and named rows,
    stacked by :meth:`data`. A subclass defines ``record(solver, state)``
    calling :meth:`_append`.

    every : steps between records; name : the history's key (default the
    class's ``name``).
    """

    name = "recorder"

    def __init__(self, every: int = 1, name: str | None = None):
        if int(every) != every or every < 1:
            raise ValueError(f"every must be a positive integer, got {every}")
        self.every = int(every)
        if name is not None:
            self.name = name
        self._t: list = []
        self._rows: dict = {}

    def start(self, solver: Explicit) -> None:
        """Forget the rows (a new run)."""
        self._t, self._rows = [], {}

    def _append(self, t: float, **values) -> None:
        self._t.append(t)
        for key, val in values.items():
            self._rows.setdefault(key, []).append(np.asarray(val, dtype=float))

    def data(self) -> dict:
        """``t`` (n,) and each value's rows stacked (n, ...)."""
        out = {"t": np.array(self._t)}
        for key, rows in self._rows.items():
            out[key] = np.array(rows)
        return out

    def settings(self) -> dict:
        """What a checkpoint compares on resume besides the type, ``name``
        and ``every`` (none here; subclasses add theirs)."""
        return {}

    def get_state(self) -> dict:
        """The rows as arrays (for a checkpoint)."""
        return self.data()

    def set_state(self, state: dict) -> None:
        """Restore :meth:`get_state`'s rows."""
        self._t = list(np.asarray(state.get("t", [])))
        self._rows = {k: list(v) for k, v in state.items() if k != "t"}


class PointHistory(HistoryRecorder):
    """u, v, a (2, n) and σ (3, n, Voigt) at points of a :class:`Model`."""

    name = "points"

    def __init__(self, model: Model, points: ndarray, quantities: tuple[str, ...] = ("u",),
                 every: int = 1, name: str | None = None):
        super().__init__(every, name)
        bad = [q for q in quantities if q not in QUANTITIES]
        if bad:
            raise ValueError(f"unknown quantities {bad}; choose from {QUANTITIES}")
        x = as_points(points)
        cells = model.find_cells(x)
        self.points = x
        self.quantities = tuple(quantities)
        self.P = model.probes_at(x, cells)
        if "sigma" in quantities:
            Px, Py = model.gradient_probes(x, cells)
            n = x.shape[1]
            D = np.array([m.D for m in model.materials])[model.cell_material[cells]]
            # σ = D [∂u_x/∂x, ∂u_y/∂y, ∂u_x/∂y + ∂u_y/∂x]
            self._S = (Px, Py, D, n)

    def settings(self) -> dict:
        """The points and the quantities (for a checkpoint)."""
        return {"points": self.points.tolist(), "quantities": list(self.quantities)}

    def record(self, solver: Explicit, st: State) -> None:
        """Append the quantities at the points."""
        vals = {}
        for q in self.quantities:
            if q == "sigma":
                Px, Py, D, n = self._S
                gx, gy = (Px @ st.u).reshape(2, n), (Py @ st.u).reshape(2, n)
                eps = np.array([gx[0], gy[1], gy[0] + gx[1]])
                vals[q] = np.einsum("nij,jn->in", D, eps)
            else:
                vals[q] = (self.P @ getattr(st, q)).reshape(2, -1)
        self._append(st.t, **vals)


class ReactionHistory(HistoryRecorder):
    """Sum of the reaction forces (x, y) of one motion or support (N per
    unit thickness); with ``each`` also every DOF's reaction, ``each``
    (n_records, n_dofs) in the motion's DOF order (one support node from
    another)."""

    name = "reactions"
    #: records from the step kernel's reactions (a run need not stop at its steps)
    from_reactions = True

    def __init__(self, motion: str, every: int = 1, name: str | None = None,
                 each: bool = False):
        super().__init__(every, name or f"reaction {motion}")
        self.motion = motion
        self.each = bool(each)

    def settings(self) -> dict:
        """The motion's name and ``each`` (for a checkpoint)."""
        return {"motion": self.motion, "each": self.each}

    def start(self, solver: Explicit) -> None:
        """Find the motion's reactions in the solver (ValueError: no such
        motion, or several: unnamed ones share a name)."""
        super().start(solver)
        same = sum(mo.name == self.motion for mo in solver.motions)
        if same > 1:
            raise ValueError(f"{same} motions or supports are named {self.motion!r} (the "
                             f"name of unnamed ones): give the one to record a name=...")
        o = 0
        for mo in solver.motions:
            if mo.name == self.motion:
                self._slice = slice(o, o + mo.dofs.size)
                self._comp = mo.dofs % 2
                return
            o += mo.dofs.size
        raise ValueError(f"no motion or support named {self.motion!r}; there are "
                         f"{[mo.name for mo in solver.motions]}")

    def record(self, solver: Explicit, st: State) -> None:
        """Append the summed reaction (x, y)."""
        self._add(st.t, st.reactions)

    def record_reactions(self, times: ndarray, reactions: ndarray) -> None:
        """Append the records of steps ending at ``times`` (n,) from the
        reactions of all prescribed DOFs at them (n, n_prescribed)."""
        for t, r in zip(times.tolist(), reactions):
            self._add(t, r)

    def _add(self, t: float, reactions: ndarray) -> None:
        r = reactions[self._slice]
        force = np.array([r[self._comp == 0].sum(), r[self._comp == 1].sum()])
        if self.each:
            self._append(t, force=force, each=r.copy())
        else:
            self._append(t, force=force)


class EnergyHistory(HistoryRecorder):
    """Kinetic and strain energy, external work and the balance
    T + W − W_ext."""

    name = "energy"

    def record(self, solver: Explicit, st: State) -> None:
        """Append the energies."""
        e = solver.energies(st)
        self._append(st.t, **e)
