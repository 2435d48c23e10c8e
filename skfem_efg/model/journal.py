"""An undo journal for in-place changes of bases and attributes.

Each change is recorded *before* it is made: :meth:`UndoJournal.cells`
keeps a copy of some cells of a basis (their weights and shape functions),
:meth:`UndoJournal.attribute` the current value of an attribute.
:meth:`UndoJournal.undo` replays the records in reverse order, so the
objects end as they were when the journal was opened.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from numpy import ndarray


@dataclass(frozen=True)
class CellsRecord:
    """Cells at positions ``pos`` of ``basis`` as they were (``saved``: their
    ``subset`` copy); ``live`` (optional bool mask) gets ``was_live`` back
    at ``pos``."""

    basis: Any
    pos: ndarray
    saved: Any
    live: ndarray | None = None
    was_live: bool = True

    def restore(self) -> None:
        b, pos, saved = self.basis, self.pos, self.saved
        b.dx[pos] = saved.dx
        w = saved.mls.phi.shape[1]
        b.mls.phi[pos, :w] = saved.mls.phi
        b.mls.dphi[:, pos, :w] = saved.mls.dphi
        if self.live is not None:
            self.live[pos] = self.was_live


@dataclass(frozen=True)
class AttributeRecord:
    """``obj.name`` as it was (``value``)."""

    obj: Any
    name: str
    value: Any

    def restore(self) -> None:
        setattr(self.obj, self.name, self.value)


class UndoJournal:
    """Records of in-place changes, replayed in reverse by :meth:`undo`."""

    def __init__(self) -> None:
        self.records: list = []

    def cells(self, basis: Any, pos: ndarray, saved: Any, live: ndarray | None = None,
              was_live: bool = True) -> None:
        """Record cells ``pos`` of ``basis`` (``saved``: their copy, taken now;
        ``live[pos]`` is ``was_live`` now)."""
        self.records.append(CellsRecord(basis, pos, saved, live, was_live))

    def attribute(self, obj: Any, name: str) -> None:
        """Record the current value of ``obj.name``."""
        self.records.append(AttributeRecord(obj, name, getattr(obj, name)))

    def undo(self) -> None:
        """Restore every record, the last first, and forget them."""
        for record in reversed(self.records):
            record.restore()
        self.records = []
