"""Blocks of explicit steps: one kernel call advances a state by many steps.

Python runs once a block, not once a step: the prescribed motions' and the
loads' values at the block's step times are tabulated first (the time
functions evaluated as a step would, at t₀ + Δt + Δt + …, summed in the
same order), then :func:`~.kernels.steps_kernel` does the steps,
prescribed DOFs, reactions and external work included. A step of the
seed's beam spends about 0.2 ms in Python outside its kernel when it runs
one step a call (most of it cache misses after the kernel has streamed K),
as much as a tenth of the step.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

from .kernel_choice import KernelChoice

if TYPE_CHECKING:
    from .explicit import Explicit
    from .state import State

#: kernel codes of the motion kinds (:mod:`.kernels`)
KIND_CODES = {"displacement": 0, "velocity": 1, "acceleration": 2}


class Stepper:
    """The motion and load tables of one integrator and its kernel call.

    Per prescribed DOF (in ``solver.prescribed`` order) the motion's kind,
    amplitude and index; per block the step times and the motions' and
    loads' values at them."""

    def __init__(self, solver: Explicit, choice: KernelChoice):
        self.solver = solver
        self.choice = choice
        motions = solver.motions
        sizes = [mo.dofs.size for mo in motions]
        self.kind = np.repeat(np.array([KIND_CODES[mo.kind] for mo in motions], dtype=np.int64),
                              sizes) if motions else np.zeros(0, dtype=np.int64)
        self.amp = (np.concatenate([np.broadcast_to(np.asarray(mo.amplitude, dtype=float),
                                                    mo.dofs.shape) for mo in motions])
                    if motions else np.zeros(0))
        self.motion = (np.repeat(np.arange(len(motions), dtype=np.int64), sizes)
                       if motions else np.zeros(0, dtype=np.int64))
        self.out = np.zeros(3)  # work (J), contact sweeps, steps with contact
        #: the last block: its first step's number − 1, the step end times
        #: and the reactions (steps, n_prescribed)
        self.block: tuple[int, list, ndarray] = (0, [], np.zeros((0, self.kind.size)))

    def tables(self, t0: float, n: int) -> tuple[list, ndarray, ndarray, ndarray]:
        """Step times [t₀ … t_n] and, per step j, the motions' displacement
        increments and end values (n, n_motions) and the load values
        (n + 1, n_load_DOFs)."""
        s = self.solver
        dt = s.dt
        times = [float(t0)]
        for _ in range(n):
            times.append(times[-1] + dt)
        nm = len(s.motions)
        inc = np.zeros((n, max(nm, 1)))
        val = np.zeros((n, max(nm, 1)))
        for i, mo in enumerate(s.motions):
            f = mo.f
            if mo.kind == "displacement":
                fv = [f(t) for t in times]
                inc[:, i] = [fv[j + 1] - fv[j] for j in range(n)]
            elif mo.kind == "velocity":
                inc[:, i] = [f.integral(times[j], times[j + 1]) for j in range(n)]
                val[:, i] = [f(t) for t in times[1:]]
            else:
                val[:, i] = [f(t) for t in times[1:]]
        if s.loads:
            factors = np.array([[ld.f(t) for ld in s.loads] for t in times])
            fls = factors @ s.load_matrix
        else:
            fls = np.zeros((n + 1, 0))
        return times, inc, val, fls

    def advance(self, st: State, n: int, kernel: Callable | None = None) -> int:
        """Advance ``st`` by up to ``n`` steps in place (one call of the
        kernel choice's kernel, or of ``kernel``, untimed: a benchmark's);
        returns the steps done: fewer when u or v turned non-finite at a
        check (``check_every``), the state then the one at that check."""
        s = self.solver
        times, inc, val, fls = self.tables(st.t, n)
        reactions = np.array(st.reactions, dtype=float)
        self.out[0] = st.work
        rows = np.empty((n, reactions.size))
        timed = kernel is None
        kernel = self.choice.kernel() if timed else kernel
        t0 = time.perf_counter()
        done = kernel(s.indptr_u, s.indices_u, s.K.data, st.u, st.v, st.a, s.load_buffer, s.minv,
                      s.dt, s.beta1, s.prescribed, self.kind, self.amp, self.motion, inc, val,
                      s.mP, reactions, s.load_support, fls, s.check_every, st.step, self.out,
                      rows, s.contact_arrays)
        if timed:
            self.choice.took(time.perf_counter() - t0, done)
        st.work = float(self.out[0])
        st.reactions = reactions
        st.t = times[done]
        self.block = (st.step, times[1:done + 1], rows[:done])
        st.step += done
        return done
