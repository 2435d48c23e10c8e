"""Stress-intensity histories of stationary crack tips during an explicit run."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..solvers.recorders import HistoryRecorder
from .contact import touching_faces
from .interaction import as_crack, model_crack, stress_intensity

if TYPE_CHECKING:
    from ..geometry import Crack
    from ..model import Model
    from ..solvers.explicit import Explicit
    from ..solvers.state import State


class SIFHistory(HistoryRecorder):
    """K_I, K_II (Pa√m) of crack tips every ``every`` steps from the dynamic
    interaction integral (inertia terms from the state's u̇, ü). The tips
    must stay where they are: a crack that a driver grows is refused at the
    first record after it moved (the driver records K at its running tips).

    tips : list of (crack, which) pairs; d : J-domain half side (m), None
    for :func:`~skfem_efg.fracture.interaction.default_domain` at each
    tip. Arrays ``KI``, ``KII`` of shape (n_times, n_tips).
    """

    name = "sif"

    def __init__(self, model: Model, tips: Sequence[tuple[Crack, str]], d: float | None = None,
                 every: int = 1, name: str | None = None):
        super().__init__(every, name)
        self.model = model
        if isinstance(tips, tuple) and len(tips) == 2 and isinstance(tips[1], str):
            tips = [tips]  # one (crack, which) pair
        tips = list(tips)
        if not all(isinstance(t, (tuple, list)) and len(t) == 2 for t in tips):
            raise ValueError(f"tips must be (crack, which) pairs, e.g. [(crack, 'end')], got "
                             f"{tips!r}")
        self.tips = [(as_crack(model, c, "tips"), str(w)) for c, w in tips]
        if not self.tips:
            raise ValueError("SIFHistory needs at least one (crack, which) tip")
        self.d = d

    def settings(self) -> dict:
        """The tips (crack name, which) and d (for a checkpoint)."""
        return {"tips": [[c.name, w] for c, w in self.tips], "d": self.d}

    def record(self, solver: Explicit, state: State) -> None:
        """Append K_I, K_II of each tip."""
        KI, KII = [], []
        for crack, which in self.tips:
            try:
                model_crack(self.model, crack)
            except ValueError as err:
                raise ValueError(f"SIFHistory records tips that do not move: {err}; with a "
                                 f"CrackGrowth driver, Result.histories['growth'] holds K at "
                                 f"the running tips") from None
            k1, k2 = stress_intensity(self.model, state.u, crack, which, self.d,
                                      velocity=state.v, acceleration=state.a,
                                      faces=touching_faces(solver))
            KI.append(k1)
            KII.append(k2)
        self._append(state.t, KI=KI, KII=KII)
