"""The state of an explicit integration: what a step advances and a
checkpoint stores, and the checked initial vectors it starts from."""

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


def start_vector(x: ndarray | None, N: int, arg: str) -> ndarray:
    """An initial u or v: a float copy of ``x`` (N,), zeros if None;
    ValueError naming ``arg`` for another shape or non-finite entries."""
    if x is None:
        return np.zeros(N)
    x = np.array(x, dtype=float)
    if x.shape != (N,):
        raise ValueError(f"{arg} must have shape ({N},), got {x.shape}")
    bad = np.nonzero(~np.isfinite(x))[0]
    if bad.size:
        raise ValueError(f"{arg} must be finite; it is not at {bad.size} of its {N} DOFs "
                         f"({bad[:5].tolist()}{' ...' if bad.size > 5 else ''})")
    return x
