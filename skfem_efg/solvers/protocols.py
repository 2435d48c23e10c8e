"""What plugs into :meth:`Explicit.run <skfem_efg.solvers.explicit.Explicit.run>`.

A :class:`Recorder` observes: it reads the solver and the state and keeps
a history, and never changes either. A :class:`Driver` acts: every
``every`` steps it may change the solver's matrices (through
``solver.update_matrices``), as the crack-growth driver does. A run takes
any number of recorders and at most one driver; the driver acts first
after a step, so the recorders of that step see its changes.

Both keep their state for checkpoints: ``get_state()`` returns a dict of
arrays, ``set_state(dict)`` restores it (after ``start(solver)``), and a
resumed run continues bit-identically. An optional ``settings()`` returns
a dict of JSON values (numbers, strings, lists) with whatever else changes
its results; a checkpoint stores it with the type, ``name`` and ``every``,
and a resume where any differs refuses (:mod:`.checkpoint`).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from numpy import ndarray

if TYPE_CHECKING:
    from .explicit import Explicit
    from .state import State


@runtime_checkable
class Recorder(Protocol):
    """Observes a run: ``record`` every ``every`` steps and at the last one.

    Attributes: ``name`` (its key in ``Result.histories``), ``every``
    (steps). ``data()`` returns its history (dict of arrays, first axis =
    time). A recorder that reads only the reactions may set
    ``from_reactions = True`` and define ``record_reactions(times (n,),
    reactions (n, n_prescribed))``: a run then gives it the rows of its
    steps after each block of steps instead of stopping the step kernel at
    them (:class:`~.recorders.ReactionHistory` does).
    """

    name: str
    every: int

    def start(self, solver: Explicit) -> None:
        """Called once before the first step (not on resume)."""

    def record(self, solver: Explicit, state: State) -> None:
        """Read ``state`` (and ``solver``); change neither."""

    def data(self) -> dict[str, ndarray]:
        """The history so far."""

    def get_state(self) -> dict[str, ndarray]:
        """Arrays a checkpoint stores."""

    def set_state(self, state: dict[str, ndarray]) -> None:
        """Restore :meth:`get_state`'s arrays."""


@runtime_checkable
class Driver(Protocol):
    """Changes the problem during a run: ``after_step`` every ``every``
    steps, before the recorders; it may call ``solver.update_matrices``.

    Attributes: ``name`` (the key of ``data()`` in ``Result.histories``),
    ``every`` (steps).
    """

    name: str
    every: int

    def start(self, solver: Explicit) -> None:
        """Called once before the first step and before a resume's
        :meth:`set_state`."""

    def after_step(self, solver: Explicit, state: State) -> None:
        """Act after a step whose number is a multiple of ``every``."""

    def data(self) -> dict[str, ndarray]:
        """Its history (dict of arrays)."""

    def get_state(self) -> dict[str, ndarray]:
        """Arrays a checkpoint stores (including any matrices it changed)."""

    def set_state(self, state: dict[str, ndarray]) -> None:
        """Restore :meth:`get_state`'s arrays (and the solver's matrices)."""


def _missing(obj, protocol) -> list[str]:
    methods = [n for n, v in vars(protocol).items() if callable(v) and not n.startswith("_")]
    return ([n for n in ("name", "every") if not hasattr(obj, n)]
            + [n for n in methods if not callable(getattr(obj, n, None))])


def check_plugins(recorders: Iterable[Recorder] | Recorder,
                  driver: Driver | None) -> list[Recorder]:
    """The recorders as a list (one recorder: a list of one), each a
    :class:`Recorder`, and ``driver`` a :class:`Driver` (or None);
    TypeError otherwise, naming ``driver=`` for a driver passed among the
    recorders; ValueError when two of them have one name (the key of their
    histories)."""
    if isinstance(recorders, (Recorder, Driver)):
        recorders = [recorders]
    elif isinstance(recorders, (str, bytes, dict)) or not isinstance(recorders, Iterable):
        raise ValueError(f"recorders must be a list of Recorder objects, got "
                         f"{type(recorders).__name__}: pass a list")
    recorders = list(recorders)
    for rec in recorders:
        if isinstance(rec, Driver) and not isinstance(rec, Recorder):
            raise TypeError(f"{type(rec).__name__} is a Driver (it changes the solver's "
                            f"matrices): pass it as driver=..., not among the recorders")
        if not isinstance(rec, Recorder):
            raise TypeError(f"{type(rec).__name__} is not a Recorder: it lacks "
                            f"{', '.join(_missing(rec, Recorder))}")
    if driver is not None and not isinstance(driver, Driver):
        raise TypeError(f"{type(driver).__name__} is not a Driver: it lacks "
                        f"{', '.join(_missing(driver, Driver))}")
    check_history_names(recorders, driver)
    return recorders


def check_history_names(recorders: list[Recorder], driver: Driver | None) -> None:
    """ValueError naming the recorders (and the driver) that share a
    ``name``: each would overwrite the other's history."""
    plugins = ([] if driver is None else [("the driver", driver)]) + [
        (f"recorders[{i}]", rec) for i, rec in enumerate(recorders)]
    names = [p.name for _, p in plugins]
    for name in dict.fromkeys(names):
        same = [f"{where} ({type(p).__name__})" for where, p in plugins if p.name == name]
        if len(same) > 1:
            raise ValueError(f"{' and '.join(same)} all write the history {name!r}: "
                             f"pass name=... to give each its own")
