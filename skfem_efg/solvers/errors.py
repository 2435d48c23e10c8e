"""Typed errors of the solvers, so callers branch on the type, not on the text.

Each is a :class:`ValueError` (bad input) or :class:`RuntimeError` (a run
that diverged), so ``except ValueError`` keeps catching the input errors.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

if TYPE_CHECKING:
    from .state import State

#: what a too-large time step error adds to its reason
FORCE_HINT = "; pass force=True to run anyway"


class TimeStepError(ValueError):
    """A time step that is not positive or exceeds the stability limit.

    Parameters
    ----------
    dt : the time step asked for (s).
    limit : the stability limit Ω/ω_max (s).
    omega_max : the largest circular frequency ω_max (rad/s).
    beta1 : Newmark γ (Ω = √(2/β₁)).

    ``reason`` is the message without the ``force=True`` hint (the text a
    forced run warns with).
    """

    def __init__(self, dt: float, limit: float, omega_max: float = np.nan,
                 beta1: float = 0.5):
        self.dt = dt
        self.limit = limit
        self.exceeds = bool(np.isfinite(dt) and dt > 0)
        if self.exceeds:
            self.reason = (f"time step {dt:.6g} s exceeds the stability limit {limit:.6g} s "
                           f"(Ω/ω_max with Ω = {np.sqrt(2 / beta1):.4f}, ω_max = "
                           f"{omega_max:.6g} rad/s)")
        else:
            self.reason = f"time step must be positive, got {dt}"
        super().__init__(self.reason + (FORCE_HINT if self.exceeds else ""))


class LumpedMassError(ValueError):
    """A lumped mass that is not positive at DOFs that move.

    ``dofs`` : the offending DOF indices; ``values`` : their masses, when
    the message shows them.
    """

    def __init__(self, dofs: ndarray, values: ndarray | None = None):
        self.dofs = np.asarray(dofs)
        self.values = values
        msg = (f"lumped mass must be positive at DOFs that move; not at DOFs "
               f"{self.dofs[:10].tolist()}")
        if values is not None:
            msg += f" (values {np.asarray(values)[:5].tolist()})"
        super().__init__(msg)


class CheckpointError(ValueError):
    """A checkpoint that is corrupt, incomplete or of another problem."""


class BlowUpError(RuntimeError):
    """The integration diverged; ``state`` holds the last good state."""

    def __init__(self, message: str, step: int, t: float, state: State):
        super().__init__(message)
        self.step = step
        self.t = t
        self.state = state
