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

    In ``auto`` a probe runs blocks of about ``block`` s of steps on the
    kernel in use and on the other, alternating, ``rounds`` of each (the
    run's first probe starts with one uncounted step of each: it may load
    the kernel). Blocks, not single steps: on a shared machine a parallel
    step now and then waits milliseconds for a core, and only a block's
    mean carries that cost in its share. The mean step times decide, the
    other kernel taking over only when faster by ``margin`` (a run starts
    on one thread); the other's blocks stop early once it is clearly
    slower (its mean over ``slow`` × the kernel in use's, or over it by
    ``margin`` after two blocks). The run then keeps that kernel and
    probes again after ``interval`` s of steps (the interval doubles up to
    ``max_interval`` while the choice stands, and starts again when it
    flips), or at once when its steps over the last ``2 × rounds`` blocks'
    worth of time take over ``slow`` × the time measured for the choice.
    Below ``min_nnz`` stiffness entries the serial kernel is kept without
    probing (waking threads costs more than such a product).
    """

    def __init__(self, serial: Callable, parallel: Callable, nnz: int, mode: str = "auto",
                 min_nnz: int = 0, block: float = 0.01, rounds: int = 3,
                 interval: float = 0.5, max_interval: float = 30.0, slow: float = 1.5,
                 margin: float = 0.05):
        if mode not in MODES:
            raise ValueError(f"threads must be one of {MODES}, got {mode!r}")
        if int(rounds) != rounds or rounds < 1:
            raise ValueError(f"rounds must be a positive integer, got {rounds}")
        if not block > 0:
            raise ValueError(f"block must be a positive time in s, got {block}")
        self._kernels = {"serial": serial, "parallel": parallel}
        self.mode = mode
        self.block = float(block)
        self.rounds = int(rounds)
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
        self._queue: list[tuple[str, bool]] = []  # (kernel, counted) a block
        self._spent: dict[str, list] = {}  # kernel: [s, steps, blocks] counted
        self._estimate = {"serial": np.inf, "parallel": np.inf}  # s a step
        self._recent = [0.0, 0]  # seconds, steps since the last look
        self._ref = np.inf
        self._interval = self.interval0
        self._since = 0.0
        if self._auto:
            self._start_probe()

    # ------------------------------------------------------------------
    def kernel(self) -> Callable:
        """The kernel for the next call."""
        return self._kernels[self._queue[0][0] if self._queue else self.choice]

    @property
    def probing(self) -> bool:
        """Whether a probe is on (then a run calls the kernel for
        :meth:`block_steps` steps at most)."""
        return bool(self._queue)

    def block_steps(self) -> int:
        """Steps of the next probe block: about ``block`` s of the kernel's
        last measured steps (one while it has none, or for the uncounted
        first step)."""
        if not self._queue:
            return 1
        name, counted = self._queue[0]
        est = self._estimate[name]
        if not counted or not np.isfinite(est) or est <= 0:
            return 1
        return int(max(1, min(1_000_000, round(self.block / est))))

    def took(self, seconds: float, steps: int = 1) -> None:
        """Record the time of the ``steps`` steps just run on :meth:`kernel`'s
        kernel."""
        if not self._auto or steps < 1:
            return
        if self._queue:
            name, counted = self._queue.pop(0)
            self._estimate[name] = seconds / steps
            if counted:
                acc = self._spent.setdefault(name, [0.0, 0, 0])
                acc[0] += seconds
                acc[1] += steps
                acc[2] += 1
            if not self._queue or (counted and name != self.choice and self._clearly_slower()):
                self._queue = []
                self._decide()
            return
        self._estimate[self.choice] = seconds / steps
        self._since += seconds
        self._recent[0] += seconds
        self._recent[1] += steps
        if self._recent[0] < 2 * self.rounds * self.block:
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
    def _other(self) -> str:
        return "parallel" if self.choice == "serial" else "serial"

    def _mean(self, name: str) -> float:
        acc = self._spent.get(name)
        return acc[0] / acc[1] if acc and acc[1] else np.inf

    def _start_probe(self) -> None:
        cur, other = self.choice, self._other()
        warm = [(cur, False), (other, False)] if self.probes == 0 else []
        self._queue = warm + [(cur, True), (other, True)] * self.rounds
        self._spent = {}

    def _clearly_slower(self) -> bool:
        """The other kernel, just probed, is past saving against the one in
        use: its mean over ``slow`` × that of the one in use, or over it by
        ``margin`` after two blocks (under load a parallel step can cost
        several one-thread steps)."""
        other, ref = self._mean(self._other()), self._mean(self.choice)
        if other > self.slow * ref:
            return True
        return self._spent[self._other()][2] >= 2 and other > (1 + self.margin) * ref

    def _decide(self) -> None:
        mean = {k: self._mean(k) for k in ("serial", "parallel")}
        other = self._other()
        new = other if mean[other] < (1 - self.margin) * mean[self.choice] else self.choice
        if self.probes and new != self.choice:
            self.switches += 1
            self._interval = self.interval0
        elif self.probes:
            self._interval = min(2 * self._interval, self.max_interval)
        self.choice, self.means, self._ref = new, mean, mean[new]
        self.probes += 1
        self._since, self._recent = 0.0, [0.0, 0]
