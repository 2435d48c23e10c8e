"""Explicit Newmark time integration with a lumped mass (seed §2.4, S2.39–S2.43).

With β₂ = 0 (seed notation; Newmark β = 0) and γ = β₁ ∈ [½, 1):

    u_{n+1} = u_n + Δt v_n + ½Δt² a_n
    a_{n+1} = M⁻¹ (F_{n+1} − K u_{n+1})
    v_{n+1} = v_n + Δt [(1 − β₁) a_n + β₁ a_{n+1}]

β₁ = ½ is the central-difference method (no damping); β₁ > ½ damps high
frequencies (the seed uses 0.99). The undamped stability limit is
Δt ≤ Ω/ω_max with Ω = √(2/β₁) (2 at β₁ = ½), ω_max² the largest eigenvalue
of M⁻¹K over the free DOFs (:mod:`.stepsize`).

Loads are (vector, time function) pairs (:mod:`.loads`); prescribed
motions (displacement, velocity or acceleration, with zero-displacement
supports as a special case) act on nodal DOFs, which must be FE nodes (``Model.dofs`` checks),
and record their reaction forces R = M a + K u − F.

One step is one CSR product fused with the update (:mod:`.kernels`, numba),
so a step costs about one sparse matrix–vector product. A run takes
recorders and one driver (:mod:`.protocols`) and writes checkpoints
(:mod:`.checkpoint`).
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix, spmatrix

from .checkpoint import (
    checkpoint_path,
    load_checkpoint,
    problem_fingerprint,
    problem_signature,
    save_checkpoint,
    state_fingerprint,
)
from .contact import Contact, no_contact
from .errors import BlowUpError, LumpedMassError, TimeStepError
from .kernel_choice import KernelChoice
from .loads import (
    Load,
    Motion,
    Support,
    as_list,
    check_load,
    check_motion,
    check_motion_names,
    prescribe_start,
)
from .protocols import Driver, Recorder, check_plugins
from .state import State, start_vector
from .stepping import Stepper
from .stepsize import courant_dt, estimate_omega_max, stable_limit
from .watch import Progress, Watch

if TYPE_CHECKING:
    from ..model import Model

__all__ = ["PARALLEL_NNZ", "BlowUpError", "Explicit", "Load", "LumpedMassError", "Motion",
           "Result", "State", "Support", "TimeStepError", "courant_dt", "estimate_omega_max",
           "stable_limit"]

#: stiffness entries from which a run with ``threads="auto"`` times the
#: parallel step kernel against the serial one and keeps the faster (below it
#: one thread always: waking threads costs more than such a product; from
#: 1.8e5 entries two threads already win idle, 0.35 against 0.53 ms; see
#: benchmarks/explicit_step.py and :mod:`.kernel_choice`)
PARALLEL_NNZ = 50_000
#: about the longest kernel call of a run (s): the progress bar's refresh
BLOCK_SECONDS = 0.2


def _checked_matrices(K, m, N: int | None = None) -> tuple[csr_matrix, ndarray]:
    """K as sorted float CSR and m as a float array, of shapes (N, N) and (N,)
    (N = K's size unless given) and finite; ValueError otherwise."""
    K = csr_matrix(K, dtype=float)
    K.sort_indices()
    m = np.asarray(m, dtype=float)
    n = K.shape[0] if N is None else N
    if K.shape != (n, n) or m.shape != (n,):
        want = "(N, N) and (N,)" if N is None else f"({N}, {N}) and ({N},)"
        raise ValueError(f"K is {K.shape} and m is {m.shape}: expected {want}")
    if not np.all(np.isfinite(K.data)) or not np.all(np.isfinite(m)):
        raise ValueError("K or m has non-finite entries")
    return K, m


class Explicit:
    """Explicit Newmark integrator on a lumped mass.

    Parameters
    ----------
    K : (N, N) stiffness (N/m); m : (N,) lumped mass (kg; ``Model.mass()``).
    dt : time step (s); None takes ``safety`` × the stability limit. A given
        dt above the limit raises :class:`TimeStepError` unless ``force=True``.
    beta1 : Newmark γ in [0.5, 1).
    loads, motions : :class:`Load` and :class:`Motion` lists (or a single
        one); the motions' names distinct (unnamed ones may share theirs).
    omega_max : largest frequency (rad/s) of M⁻¹K, if known (else
        estimated by Lanczos).
    check_every : steps between non-finite checks (in the step kernel; a run
        also checks, and keeps a last-good copy, after every kernel call).
    energy_every : steps between energy evaluations and balance checks.
    energy_tol : a run stops when kinetic + strain energy exceeds
        ``energy_tol`` × (|external work| + initial energy) (a blow-up);
        > 0, inf turns the check off.
    threads : "auto" (time the one-thread and the all-thread step kernels on
        the run's own steps and keep the faster, again when the machine's
        load changes; :mod:`.kernel_choice`), "serial" or "parallel". The
        kernels give bit-identical results.
    contact : :class:`~.contact.Contact` points of crack faces (a kinematic
        constraint on their normal gap at every step; the step limit does
        not change); None: the faces pass through each other.

    Examples
    --------
    A 1-DOF oscillator, k = 4 N/m, m = 1 kg (ω = 2 rad/s), from u = 1 m:

    >>> from skfem_efg import Explicit
    >>> s = Explicit([[4.0]], [1.0], dt=0.01, omega_max=2.0)
    >>> round(float(s.run(steps=100, state=s.initial_state([1.0])).state.u[0]), 3)  # cos 2
    -0.416
    """

    def __init__(self, K: spmatrix | ndarray, m: ndarray, dt: float | None = None,
                 beta1: float = 0.5, loads: Sequence[Load] | Load = (),
                 motions: Sequence[Motion] | Motion = (),
                 omega_max: float | None = None, safety: float = 0.9, force: bool = False,
                 check_every: int = 10, energy_every: int = 100, energy_tol: float = 10.0,
                 threads: str = "auto", contact: Contact | None = None):
        # the numba boundary: the step kernels load with the first integrator,
        # so importing this module (or a static, pure-FE run) never imports numba
        from . import kernels

        K, m = _checked_matrices(K, m)
        self.kernel_choice = KernelChoice(kernels.steps_serial, kernels.steps_parallel, K.nnz,
                                          threads, min_nnz=PARALLEL_NNZ)
        N = K.shape[0]
        if not (0.5 <= beta1 < 1.0):
            raise ValueError(f"beta1 must lie in [0.5, 1), got {beta1}")
        for name, val in (("check_every", check_every), ("energy_every", energy_every)):
            if int(val) != val or val < 1:
                raise ValueError(f"{name} must be a positive integer, got {val}")
        if not energy_tol > 0:  # NaN too: it would turn the blow-up check off
            raise ValueError(f"energy_tol must be positive, got {energy_tol}")
        self.N = N
        self.beta1 = float(beta1)
        self.loads = [check_load(ld, N) for ld in as_list(loads, Load, "loads")]
        self.motions = [check_motion(mo, N) for mo in as_list(motions, Motion, "motions")]
        self.check_every = int(check_every)
        self.energy_every = int(energy_every)
        self.energy_tol = float(energy_tol)
        active = (np.diff(K.indptr) > 0) | (m != 0)
        bad = np.nonzero(active & ~(m > 0))[0]
        if bad.size:
            raise LumpedMassError(bad, m[bad])
        self.prescribed = (np.concatenate([mo.dofs for mo in self.motions])
                           if self.motions else np.zeros(0, dtype=np.int64))
        if np.unique(self.prescribed).size != self.prescribed.size:
            raise ValueError("a DOF is prescribed by two motions")
        check_motion_names(self.motions)
        free = np.ones(N, dtype=bool)
        free[self.prescribed] = False
        free &= active
        self.free = np.nonzero(free)[0]
        self.minv = np.zeros(N)
        self.minv[self.prescribed] = 1.0  # a holds the residual there (reactions)
        self.contact = None
        self._set_matrices(K, m)
        self.omega_max = (estimate_omega_max(K, m, self.free) if omega_max is None
                          else float(omega_max))
        self._set_contact(contact)
        self.dt_limit = stable_limit(self.omega_max, self.beta1)
        self.dt = self._time_step(safety * self.dt_limit if dt is None else dt, force)
        self.load_support = (np.unique(np.concatenate([np.nonzero(ld.vector)[0]
                                                        for ld in self.loads]))
                              if self.loads else np.zeros(0, dtype=np.int64))
        self.load_matrix = (np.array([ld.vector[self.load_support] for ld in self.loads])
                             if self.loads else np.zeros((0, 0)))
        self.load_buffer = np.zeros(N)  # F: nonzero on the load support only
        self.stepper = Stepper(self, self.kernel_choice)

    # ------------------------------------------------------------------
    def _set_contact(self, contact: Contact | None) -> None:
        """Take the contact points (None: none; :mod:`.contact`)."""
        if contact is not None and contact.B.shape[1] != self.N:
            raise ValueError(f"the contact gap operator has {contact.B.shape[1]} columns, "
                             f"the problem {self.N} DOFs")
        self.contact = contact
        if contact is None:
            self.contact_arrays = no_contact(self.N)
        else:
            free_minv = np.zeros(self.N)
            free_minv[self.free] = self.minv[self.free]
            self.contact_arrays = contact.kernel_arrays(free_minv)

    def contact_forces(self) -> ndarray:
        """(n,) the contact forces λ (N per unit thickness, ≥ 0) of the last
        step at each contact point (0 where open); empty without contact."""
        return self.contact_arrays[9].copy()

    def update_contact(self, contact: Contact) -> None:
        """New contact points (a crack grew); the step limit is unchanged."""
        if self.contact is None:
            raise ValueError("this integrator was built without contact")
        self._set_contact(contact)

    def _set_matrices(self, K: csr_matrix, m: ndarray) -> None:
        self.K = K
        # unsigned views: numba then skips negative-index wraparound in the
        # inner loop (2.3× faster rows; CSR indices are never negative)
        udt = np.uint32 if K.indices.dtype == np.int32 else np.uint64
        self.indptr_u = K.indptr.astype(K.indices.dtype, copy=False).view(udt)
        self.indices_u = K.indices.view(udt)
        self.m = m
        self.minv[self.free] = 1.0 / m[self.free]
        self.mP = m[self.prescribed]
        if self.contact is not None:  # A = B M⁻¹Bᵀ follows the mass
            self._set_contact(self.contact)

    def _time_step(self, dt: float, force: bool) -> float:
        """``dt`` checked against the stability limit (TimeStepError; a
        warning with ``force``)."""
        if not (np.isfinite(dt) and dt > 0):
            raise TimeStepError(dt, self.dt_limit)
        if dt > self.dt_limit:
            err = TimeStepError(dt, self.dt_limit, self.omega_max, self.beta1)
            if not force:
                raise err
            warnings.warn(err.reason, stacklevel=3)
        return float(dt)

    @classmethod
    def from_model(cls, model: Model, **kw) -> Explicit:
        """An integrator on ``model.stiffness()`` and ``model.mass()``."""
        return cls(model.stiffness(), model.mass(lumped=True), **kw)

    # ------------------------------------------------------------------
    def initial_state(self, u0: ndarray | None = None, v0: ndarray | None = None) -> State:
        """State at t = 0 from u0 (m) and v0 (m/s), (N,) and finite (default
        0), with the motions' DOFs at their values at t = 0 (a displacement's
        u = amplitude · f(0) at rest; a u0 or v0 that differs there is
        replaced, with a warning: :func:`~.loads.prescribe_start`) and
        a₀ = M⁻¹(F₀ − K u₀) on free DOFs."""
        u, v = start_vector(u0, self.N, "u0"), start_vector(v0, self.N, "v0")
        a = np.zeros(self.N)
        prescribe_start(self.motions, u, v, a, u0 is not None, v0 is not None)
        f = self.force_at(0.0)
        r = f - self.K @ u
        a[self.free] = r[self.free] / self.m[self.free]
        st = State(0, 0.0, u, v, a, 0.0, np.zeros(self.prescribed.size))
        st.reactions = self._reactions(st.a, r)
        return st

    def force_at(self, t: float) -> ndarray:
        """The external force vector F(t), (N,)."""
        f = np.zeros(self.N)
        f[self.load_support] = self._load_values(t)
        return f

    def _reactions(self, a: ndarray, resid: ndarray) -> ndarray:
        P = self.prescribed
        return self.m[P] * a[P] - resid[P]

    def energies(self, st: State) -> dict:
        """Kinetic ½vᵀMv, strain ½uᵀKu, external work, and their balance."""
        T = 0.5 * float(np.dot(self.m * st.v, st.v))
        W = 0.5 * float(np.dot(st.u, self.K @ st.u))
        return {"kinetic": T, "strain": W, "work": st.work, "balance": T + W - st.work}

    # ------------------------------------------------------------------
    def _load_values(self, t: float) -> ndarray:
        """F(t) on the load support (the DOFs any load touches)."""
        if not self.loads:
            return np.zeros(0)
        factors = np.array([ld.f(t) for ld in self.loads])
        return factors @ self.load_matrix

    def step(self, st: State) -> None:
        """Advance ``st`` by one step in place."""
        self.stepper.advance(st, 1)

    # ------------------------------------------------------------------
    def update_matrices(self, K: spmatrix | ndarray, m: ndarray) -> None:
        """Replace K and the lumped mass (a crack grew): same DOFs, same step
        and loads. The checkpoint signature stays that of the initial
        problem (the driver that changed K stores its own state). The time
        step is kept: a crack softens K locally, though new cut cells can
        raise ω_max a little; the blow-up checks stay on."""
        self.fingerprint()  # freeze it on the initial matrices
        K, m = _checked_matrices(K, m, self.N)
        bad = self.free[~(m[self.free] > 0)]
        if bad.size:
            raise LumpedMassError(bad)
        self._set_matrices(K, m)

    def update_masses(self, dofs: ndarray) -> None:
        """The lumped mass ``self.m`` was changed in place at ``dofs`` (and
        K's values in ``self.K.data``, same pattern), e.g. by a gradual
        crack release: 1/m there is refreshed; m must stay positive and
        finite on free DOFs."""
        dofs = np.asarray(dofs, dtype=np.int64)
        if not dofs.size:
            return
        free = np.intersect1d(dofs, self.free, assume_unique=True)
        m = self.m[free]
        ok = np.isfinite(m) & (m > 0)
        if not ok.all():
            raise LumpedMassError(free[~ok], m[~ok])
        self.minv[free] = 1.0 / m
        self.mP = self.m[self.prescribed]
        if self.contact is not None:
            self._set_contact(self.contact)

    def fingerprint(self) -> dict:
        """What defines the run, part by part (hashes of K, m, loads and
        motions; dt and β₁): a checkpoint only resumes the same problem and
        names the parts that differ. Computed once, on the initial
        matrices (:func:`~.checkpoint.problem_fingerprint`)."""
        if getattr(self, "_fingerprint", None) is None:
            self._fingerprint = problem_fingerprint(self)
        return self._fingerprint

    def signature(self) -> str:
        """Hash of :meth:`fingerprint` (matrices, step, loads, motions)."""
        return problem_signature(self)

    def run(self, t_end: float | None = None, steps: int | None = None,
            state: State | None = None, recorders: Sequence[Recorder] | Recorder = (),
            driver: Driver | None = None, checkpoint: str | Path | None = None,
            checkpoint_every: int = 1000, resume: bool = True,
            progress: bool | None = None) -> Result:
        """Integrate to ``t_end`` (s) or for ``steps`` steps from the start.

        recorders : :class:`~.protocols.Recorder` objects (or one), with
            distinct names (their histories' keys); each records every
            ``every`` steps and at the last one.
        driver : a :class:`~.protocols.Driver` (e.g.
            :class:`~skfem_efg.fracture.growth.CrackGrowth`): called every
            ``every`` steps, before the recorders; it may replace K and m
            (:meth:`update_matrices`). TypeError when it is passed among
            the recorders.
        checkpoint : file written atomically every ``checkpoint_every``
            steps and at the end (its folder is made, and checked writable,
            before the first step); with ``resume`` an existing one is
            continued, bit-identically to an uninterrupted run. It resumes
            only the run that wrote it: the same problem, start state,
            driver and recorders (types, names, settings, order), an end not
            before it and every array matching its checksum; else
            :class:`~.errors.CheckpointError` saying what differs
            (:mod:`.checkpoint`).
        progress : tqdm bar (simulated time, ETA); default: when stderr is a
            terminal.

        Returns the final state, the histories by name (the driver's too)
        and where the time went (``Result.timing``; printed after the bar).
        """
        steps = self._steps(t_end, steps)
        if checkpoint_every < 1:
            raise ValueError("checkpoint_every must be a positive integer")
        recorders = check_plugins(recorders, driver)
        path = None if checkpoint is None else checkpoint_path(checkpoint)
        self.fingerprint()  # frozen on the matrices the run starts from
        st, start = self._begin(state, path if resume else None, recorders, driver, steps)
        watch = Watch(self, st, steps)
        bar = Progress(steps, st.step, sys.stderr.isatty() if progress is None else progress)
        clock, first = time.perf_counter, st.step
        spent = np.zeros(5)  # steps, checks, driver, recorders, checkpoints (s)
        try:
            while st.step < steps:
                t0 = clock()
                want = self._block(st.step, steps, checkpoint_every if path else 0, driver,
                                   recorders, spent[0] / max(st.step - first, 1))
                done = self.stepper.advance(st, want)
                t1 = clock()
                n = st.step
                watch.check(st, stopped=done < want)
                saving = path is not None and (n % checkpoint_every == 0 or n == steps)
                t2 = clock()
                if driver is not None and n % driver.every == 0:
                    driver.after_step(self, st)
                t3 = clock()
                for rec in recorders:
                    if getattr(rec, "from_reactions", False):
                        _record_reactions(rec, self.stepper.block)
                    elif n % rec.every == 0:
                        rec.record(self, st)
                t4 = clock()
                if saving:
                    save_checkpoint(path, self, st, recorders, driver, start)
                spent += (t1 - t0, t2 - t1, t3 - t2, t4 - t3, clock() - t4)
                bar.show(st)
        finally:
            bar.close()
        timing = {"steps_run": st.step - first, **dict(zip(TIMING, spent.tolist())),
                  "kernel": self.kernel_choice.summary()}
        if bar.on:
            print(timing_line(timing), file=sys.stderr)
        if st.step == steps:  # the last step, off a recorder's cadence: recorded after the
            for rec in recorders:  # checkpoint, so a longer resumed run does not keep it
                if steps % rec.every:
                    rec.record(self, st)
        histories = {} if driver is None else {driver.name: driver.data()}
        histories.update((rec.name, rec.data()) for rec in recorders)
        return Result(st, histories, self, timing)

    def _block(self, step: int, steps: int, checkpoint_every: int, driver: Driver | None,
               recorders: Sequence[Recorder], step_time: float) -> int:
        """Steps of the next kernel call: up to the next step at which the
        driver, a recorder, a checkpoint or the energy check acts, the
        run's end, or about ``BLOCK_SECONDS`` of steps (``step_time`` s
        each, for the progress bar); while the kernel choice probes, its
        block at most."""
        every = [self.energy_every,
                 *(r.every for r in recorders if not getattr(r, "from_reactions", False))]
        if driver is not None:
            every.append(driver.every)
        if checkpoint_every:
            every.append(checkpoint_every)
        n = min(steps, *(step - step % e + e for e in every)) - step
        cap = BLOCK_SECONDS / step_time if step_time > 0 else 1
        if self.kernel_choice.probing:
            cap = min(cap, self.kernel_choice.block_steps())
        return int(max(1, min(n, cap)))

    def _steps(self, t_end: float | None, steps: int | None) -> int:
        """The number of steps of a run to ``t_end`` or of ``steps``."""
        if (t_end is None) == (steps is None):
            raise ValueError("give t_end or steps")
        if steps is None:
            if not (np.isfinite(t_end) and t_end > 0):
                raise ValueError(f"duration must be positive, got {t_end}")
            steps = int(np.ceil(t_end / self.dt - 1e-9))
        if int(steps) != steps or steps < 1:
            raise ValueError(f"number of steps must be a positive integer, got {steps}")
        return steps

    def _begin(self, state: State | None, path: Path | None, recorders: list,
               driver: Driver | None, steps: int) -> tuple[State, str]:
        """The state to go on from and the fingerprint of the run's start:
        the checkpoint's at ``path`` when there is one (of this run, not past
        step ``steps``), else ``state`` (default the initial state), the
        driver and the recorders started (and recorded) at step 0."""
        st = self.initial_state() if state is None else state.copy()
        start = state_fingerprint(st)
        if path is not None and path.exists():
            return load_checkpoint(path, self, recorders, driver, start, steps), start
        if st.step == 0:
            if driver is not None:
                driver.start(self)
            for rec in recorders:
                rec.start(self)
                rec.record(self, st)
        return st, start


def _record_reactions(rec: Recorder, block: tuple) -> None:
    """Give a recorder that reads only the reactions the steps of the last
    block at which it records (``from_reactions``)."""
    first, times, rows = block
    j = np.nonzero((first + 1 + np.arange(len(times))) % rec.every == 0)[0]
    if j.size:
        rec.record_reactions(np.asarray(times)[j], rows[j])


@dataclass
class Result:
    """Final state, histories (by recorder or driver name), the solver and
    the run's time split: ``timing`` (s per part of :data:`TIMING`, the
    steps run and the step kernel's choice; :func:`timing_line`)."""

    state: State
    histories: dict
    solver: Explicit
    timing: dict = field(default_factory=dict)


#: the parts of a run's time split (s): the step itself (kernel and
#: prescribed motions), the blow-up checks, the driver (crack growth:
#: SIFs and updates), the recorders, the checkpoints
TIMING = ("steps", "checks", "driver", "recorders", "checkpoints")


def timing_line(timing: dict) -> str:
    """One line: the run's time split and the step kernel kept."""
    n = max(timing["steps_run"], 1)
    k = timing["kernel"]
    total = sum(timing[p] for p in TIMING)
    parts = ", ".join(f"{p} {timing[p]:.2f} s" for p in TIMING if timing[p] >= 0.005)
    return (f"{timing['steps_run']} steps in {total:.2f} s ({1e3 * timing['steps'] / n:.3f} ms "
            f"a step, {k['kernel']} kernel, {k['probes']} probes): {parts}")
