"""A run's watchers: the blow-up checks (non-finite values, the energy
bound) and the progress bar."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from .errors import BlowUpError

if TYPE_CHECKING:
    from .explicit import Explicit
    from .state import State


class Watch:
    """The blow-up checks of a run: non-finite u or v every ``check_every``
    steps (in the kernel) and after every block of steps (so before each
    checkpoint: never save NaN); the energy bound every ``energy_every``
    steps and at the end. Keeps the state after the last block that passed
    as the last good state for :class:`BlowUpError`."""

    def __init__(self, solver: Explicit, st: State, steps: int):
        e0 = solver.energies(st)
        self.scale = abs(e0["kinetic"]) + abs(e0["strain"])
        self.good = st.copy()
        self.solver = solver
        self.steps = steps

    def check(self, st: State, stopped: bool) -> None:
        """After a block of steps: u and v finite (``stopped``: the kernel
        found them not at a check), the energy bound at its steps and at
        the end; the state is then the last good one."""
        s, n = self.solver, st.step
        last = n == self.steps
        if stopped or not (np.all(np.isfinite(st.u)) and np.all(np.isfinite(st.v))):
            raise BlowUpError(
                f"non-finite displacement or velocity at step {n} (t = {st.t:.6g} s)"
                f"; the last good state is step {self.good.step}", n, st.t, self.good)
        if n % s.energy_every == 0 or last:
            en = s.energies(st)
            bound = s.energy_tol * (abs(st.work) + self.scale) + 1e-300
            if en["kinetic"] + en["strain"] > bound:
                raise BlowUpError(
                    f"energy {en['kinetic'] + en['strain']:.4g} exceeds {bound:.4g} "
                    f"({s.energy_tol:g} × (|external work| + initial energy)) at step "
                    f"{n} (t = {st.t:.6g} s); the last good state is step {self.good.step}",
                    n, st.t, self.good)
        self.good = st.copy()


class Progress:
    """A tqdm bar over the steps, redrawn at most every 0.2 s."""

    def __init__(self, steps: int, initial: int, on: bool):
        self.on = on
        self.steps = steps
        self.bar = tqdm(total=steps, initial=initial, disable=not on, unit="step",
                        dynamic_ncols=True)
        self.last = time.perf_counter()

    def show(self, st: State) -> None:
        now = time.perf_counter()
        if self.on and (now - self.last > 0.2 or st.step == self.steps):
            self.bar.n = st.step
            self.bar.set_postfix_str(f"t = {st.t:.4g} s", refresh=True)
            self.last = now

    def close(self) -> None:
        self.bar.close()


