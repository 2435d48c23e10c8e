"""Which explicit step kernel a run uses: one thread or all, chosen by timing
the run's own steps.

Whether numba's threads help a step depends on the machine's load, not only
on the size of K: idle, two threads share the memory bandwidth of a large
product; with another busy process every parallel region waits for a time
slice and the step can take several times as long as on one thread. So a
run measures both kernels on its own steps (the two give bit-identical
results: the same operations in the same order), keeps the faster and
measures again from time to time and whenever its steps slow down.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["MODES", "KernelChoice"]

MODES = ("auto", "serial", "parallel")


class KernelChoice:
    """The step kernel of one run: ``serial`` or ``parallel`` always, or
    ``auto`` (time both, keep the faster).

    In ``auto``, ``probe`` steps run on the kernel in use, then on the other
    (the first of each block is not counted: it may load the kernel; the
    other's block stops early once it is clearly slower: each counted step
    over ``slow`` × the first's mean, or three over it by ``margin``);
    the mean step times decide, the other kernel taking over only
    when faster by ``margin`` (a run starts on one thread). The run then
    keeps that kernel and probes again after ``interval`` s of steps (the
    interval doubles up to ``max_interval`` while the choice stands, and
    starts again when it flips), or at once when the mean of the last
    ``probe`` steps exceeds ``slow`` × the time measured for the choice.
    Below ``min_nnz`` stiffness entries the serial kernel is kept without
    probing (waking threads costs more than such a product).
    """

    def __init__(self, serial: Callable, parallel: Callable, nnz: int, mode: str = "auto",
                 min_nnz: int = 0, probe: int = 12, interval: float = 0.5,
                 max_interval: float = 30.0, slow: float = 1.5, margin: float = 0.05):
        if mode not in MODES:
            raise ValueError(f"threads must be one of {MODES}, got {mode!r}")
        if int(probe) != probe or probe < 3:
            raise ValueError(f"probe must be an integer ≥ 3, got {probe}")
        self._kernels = {"serial": serial, "parallel": parallel}
        self.mode = mode
        self.probe = int(probe)
        self.interval0 = float(interval)
        self.max_interval = float(max_interval)
        self.slow = float(slow)
        self.margin = float(margin)
        self.probes = 0  # completed probes
        self.switches = 0
        self.means: dict[str, float] = {}
        fixed = mode if mode != "auto" else ("serial" if nnz < min_nnz else None)
        self.choice = fixed or "serial"
        self._auto = fixed is None
        self._queue: list[str] = []
        self._samples: dict[str, list[float]] = {"serial": [], "parallel": []}
        self._recent = [0.0, 0]  # seconds, steps since the last look
        self._ref = np.inf
        self._interval = self.interval0
        self._since = 0.0
        if self._auto:
            self._start_probe()

    # ------------------------------------------------------------------
    def kernel(self) -> Callable:
        """The kernel for the next step."""
        return self._kernels[self._queue[0] if self._queue else self.choice]

    @property
    def probing(self) -> bool:
        """Whether a probe is on (then a run times single steps)."""
        return bool(self._queue)

    def took(self, seconds: float, steps: int = 1) -> None:
        """Record the time of the ``steps`` steps just run on :meth:`kernel`'s
        kernel (one step while :attr:`probing`)."""
        if not self._auto or steps < 1:
            return
        if self._queue:
            name = self._queue.pop(0)
            self._samples[name].append(seconds / steps)
            if not self._queue or (name != self.choice and self._clearly_slower(name)):
                self._queue = []
                self._decide()
            return
        self._since += seconds
        self._recent[0] += seconds
        self._recent[1] += steps
        if self._recent[1] < self.probe:
            return
        slowed = self._recent[0] / self._recent[1] > self.slow * self._ref
        self._recent = [0.0, 0]
        if slowed or self._since >= self._interval:
            self._start_probe()

    def summary(self) -> dict:
        """The kernel in use, the probes made, the switches between kernels
        and the last probe's mean step times (s) per kernel."""
        return {"mode": self.mode, "kernel": self.choice, "probes": self.probes,
                "switches": self.switches, "means": dict(self.means)}

    # ------------------------------------------------------------------
    def _start_probe(self) -> None:
        other = "parallel" if self.choice == "serial" else "serial"
        self._queue = [self.choice] * self.probe + [other] * self.probe
        self._samples = {"serial": [], "parallel": []}

    def _clearly_slower(self, name: str) -> bool:
        """The kernel being probed against the one in use is past saving:
        every counted step of it over ``slow`` × the other's mean, or
        the mean of three counted steps over it by ``margin`` (under load
        a parallel step can cost several one-thread steps)."""
        own = self._samples[name][1:]
        ref = float(np.mean(self._samples[self.choice][1:]))
        if not own:
            return False
        if min(own) > self.slow * ref:
            return True
        return len(own) >= 3 and float(np.mean(own)) > (1 + self.margin) * ref

    def _decide(self) -> None:
        mean = {k: float(np.mean(v[1:])) if len(v) > 1 else np.inf
               for k, v in self._samples.items()}
        other = "parallel" if self.choice == "serial" else "serial"
        new = other if mean[other] < (1 - self.margin) * mean[self.choice] else self.choice
        if self.probes and new != self.choice:
            self.switches += 1
            self._interval = self.interval0
        elif self.probes:
            self._interval = min(2 * self._interval, self.max_interval)
        self.choice, self.means, self._ref = new, mean, mean[new]
        self.probes += 1
        self._since, self._recent = 0.0, [0.0, 0]
