"""The state of an explicit integration: what a step advances and a
checkpoint stores."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy import ndarray


@dataclass
class State:
    """Integration state: step, time t (s), u, v, a (N,), external work W (J),
    and the reactions (n_prescribed,) of the prescribed DOFs (N)."""

    step: int
    t: float
    u: ndarray
    v: ndarray
    a: ndarray
    work: float = 0.0
    reactions: ndarray = field(default_factory=lambda: np.zeros(0))

    def copy(self) -> State:
        """A deep copy (the arrays copied)."""
        return State(self.step, self.t, self.u.copy(), self.v.copy(), self.a.copy(),
                     self.work, self.reactions.copy())
