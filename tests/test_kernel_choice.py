"""The explicit step's kernel choice: one thread or all, by timing the run's
own steps (solvers/kernel_choice.py)."""

import numpy as np
import pytest
import skfem
from scipy.sparse import diags

from skfem_efg import Elastic, Explicit, Load, Model, Step, Support
from skfem_efg.solvers import explicit
from skfem_efg.solvers.kernel_choice import KernelChoice


def _feed(choice: KernelChoice, times, n: int) -> int:
    """Make ``n`` kernel calls as a run does (a probe's block, else one
    step), each step's time ``times[kernel]`` (a number, or a callable of
    the kernel's step count so far); returns the steps run."""
    done = 0
    for _ in range(n):
        k = "serial" if choice.kernel() == "S" else "parallel"
        steps = choice.block_steps() if choice.probing else 1
        t = times[k]
        if callable(t):
            seconds = sum(t() for _ in range(steps))
        else:
            seconds = t * steps
        choice.took(seconds, steps)
        done += steps
    return done


def _until_probe(choice: KernelChoice, times) -> int:
    """Steps run until the next probe ends."""
    before, done = choice.probes, 0
    while choice.probes == before:
        done += _feed(choice, times, 1)
    return done


def _choice(**kw) -> KernelChoice:
    return KernelChoice("S", "P", nnz=10**7, block=1.0, rounds=2, **kw)


def test_fixed_modes_and_small_systems_never_probe():
    """serial/parallel stay put whatever the times; auto below min_nnz is
    serial without a probe."""
    for mode, want in (("serial", "S"), ("parallel", "P")):
        c = KernelChoice("S", "P", nnz=10**7, mode=mode)
        _feed(c, {"serial": 9.0, "parallel": 9.0}, 100)
        assert c.kernel() == want and c.probes == 0
    c = KernelChoice("S", "P", nnz=10, min_nnz=100)
    _feed(c, {"serial": 9.0, "parallel": 1e-9}, 100)
    assert c.kernel() == "S" and c.probes == 0


def test_auto_keeps_the_faster_and_follows_the_load():
    """Idle the parallel kernel is faster: auto takes it. A busy process
    then makes it 4× slower: within a window of steps auto probes and
    goes back to one thread; when the load goes the next probe (after the
    interval) returns to the parallel kernel. Equal times keep one thread
    (the margin)."""
    c = _choice(interval=1.0)
    _until_probe(c, {"serial": 1.0, "parallel": 0.5})
    assert c.kernel() == "P" and c.probes == 1
    # slowed: the window (2 × rounds × block = 4 s) is 2 steps of 2 s
    assert _until_probe(c, {"serial": 1.0, "parallel": 2.0}) == 2 + 2 + 2
    assert c.kernel() == "S" and c.probes == 2 and c.switches == 1
    _until_probe(c, {"serial": 1.0, "parallel": 0.5})
    assert c.kernel() == "P" and c.probes == 3 and c.switches == 2
    assert c.summary()["means"] == {"serial": 1.0, "parallel": 0.5}
    tie = _choice()
    _until_probe(tie, {"serial": 1.0, "parallel": 0.99})
    assert tie.kernel() == "S"


def test_auto_probes_less_often_while_the_choice_stands():
    """The interval between probes doubles while the choice stands (the
    cost of timing the slower kernel falls), up to max_interval."""
    c = KernelChoice("S", "P", nnz=10**7, block=0.01, rounds=1, interval=1.0,
                     max_interval=4.0)
    times = {"serial": 0.125, "parallel": 0.25}
    assert _until_probe(c, times) == 2 + 2  # the uncounted first steps, then a block each
    counts = [_until_probe(c, times) for _ in range(4)]
    # the interval's steps of the chosen kernel (1, 2, 4, 4 s at 0.125 s),
    # then the probe's block of each (one step: 0.01 s is less than a step)
    assert counts == [8 + 2, 16 + 2, 32 + 2, 32 + 2], counts
    assert c.switches == 0 and c.kernel() == "S"


def test_a_probe_of_the_slower_kernel_stops_early():
    """Probing the other kernel stops once it is clearly slower: after its
    first block when over ``slow`` × the kernel in use, after two when
    over it by the margin, else after every round, so a loaded machine
    pays few slow steps a probe."""
    for parallel, steps in ((2.0, 2 + 2), (1.2, 2 + 4), (1.02, 2 + 6)):
        c = KernelChoice("S", "P", nnz=10**7, block=1.0, rounds=3)
        assert (_until_probe(c, {"serial": 1.0, "parallel": parallel}), c.kernel()) == \
            (steps, "S"), parallel


def test_a_kernel_with_rare_long_steps_is_judged_by_its_mean():
    """On a shared machine a parallel step now and then waits for a core:
    one step in eight taking 10× as long makes the kernel slower on average
    (1.06 against 1.0) though most of its steps are twice as fast. Blocks
    of steps carry those waits in their share (the probe's mean 0.95, not
    faster by the margin): auto keeps one thread.
    Probed on single steps (blocks shorter than a step) the same kernel
    looks twice as fast and is taken; with the waits gone, blocks take it
    too."""
    def spiky():
        count = iter(range(10**6))
        return {"serial": 1.0, "parallel": lambda: 5.0 if next(count) % 8 == 7 else 0.5}

    c = KernelChoice("S", "P", nnz=10**7, block=4.0, rounds=3)
    _until_probe(c, spiky())
    assert c.kernel() == "S" and c.means["parallel"] > 0.9
    single = KernelChoice("S", "P", nnz=10**7, block=1e-9, rounds=3)
    _until_probe(single, spiky())
    assert single.kernel() == "P" and single.means["parallel"] == 0.5  # fooled
    c = KernelChoice("S", "P", nnz=10**7, block=4.0, rounds=3)
    _until_probe(c, {"serial": 1.0, "parallel": 0.5})
    assert c.kernel() == "P"


def test_probe_blocks_last_about_the_block_time():
    """A probe block is about ``block`` s of the kernel's last measured
    step, one step while it has none; a run's block never exceeds it."""
    c = KernelChoice("S", "P", nnz=10**7, block=0.01, rounds=2)
    assert c.block_steps() == 1  # the uncounted first step
    c.took(1e-4)
    c.took(1e-3)  # the two first steps measured
    assert c.probing and c.block_steps() == 100  # 0.01 s of 1e-4 s steps
    c.took(0.01, 100)
    assert c.block_steps() == 10


def test_bad_mode_is_refused():
    with pytest.raises(ValueError, match="threads must be one of"):
        KernelChoice("S", "P", nnz=1, mode="two")
    with pytest.raises(ValueError, match="threads must be one of"):
        Explicit([[4.0]], [1.0], dt=0.01, omega_max=2.0, threads="all")
    with pytest.raises(ValueError, match="rounds"):
        KernelChoice("S", "P", nnz=1, rounds=0)
    with pytest.raises(ValueError, match="block"):
        KernelChoice("S", "P", nnz=1, block=0.0)


def test_runs_are_bit_identical_whatever_the_kernel(monkeypatch):
    """A hybrid strip run 300 steps on one thread, on all, and with auto
    probing from the first step (PARALLEL_NNZ = 0, blocks of one step):
    the same u, v, a and reactions bit for bit, so a run that switches
    kernels under a changing load gives the answer of any other."""
    monkeypatch.setattr(explicit, "PARALLEL_NNZ", 0)
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 3, 31), np.linspace(0, 1, 11))
    model = Model(m, Elastic(1e9, 0.25, 1000.0), efg=(1.0, 2.0, None, None))
    left = model.dofs(facets=lambda x: np.isclose(x[0], 0))
    top = model.traction(lambda x: np.isclose(x[1], 1.0), (0.0, -1e5))
    K, mass = model.stiffness(), model.mass()
    base = Explicit(K, mass, loads=[Load(top, Step(0.0))], motions=[Support(left, "clamp")])
    out = {}
    for mode in ("serial", "parallel", "auto"):
        s = Explicit(K, mass, dt=base.dt, omega_max=base.omega_max, threads=mode,
                     loads=[Load(top, Step(0.0))], motions=[Support(left, "clamp")])
        s.kernel_choice.block = 1e-9  # every probe block one step: probes from the start
        st = s.run(steps=300).state
        out[mode] = (st.u, st.v, st.a, st.reactions)
        if mode == "auto":
            assert s.kernel_choice.probes >= 1
    for mode in ("parallel", "auto"):
        for a, b in zip(out["serial"], out[mode]):
            assert np.array_equal(a, b), mode


def test_a_run_reports_its_time_split(capsys):
    """Result.timing splits the run's time into the step, the checks, the
    driver, the recorders and the checkpoints (together within the run's
    wall time) and names the kernel kept; with the progress bar on the same
    split is printed after it."""
    import time

    from skfem_efg.solvers.explicit import TIMING

    n = 20_000  # a chain of springs
    K = diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr")
    s = Explicit(K, np.ones(n), dt=0.5, omega_max=2.0, threads="serial")
    s.run(steps=5)  # load the kernel
    t0 = time.perf_counter()
    r = s.run(steps=2000, progress=True)
    wall = time.perf_counter() - t0
    t = r.timing
    assert t["steps_run"] == 2000 and t["kernel"]["kernel"] == "serial"
    assert all(t[p] >= 0 for p in TIMING) and sum(t[p] for p in TIMING) <= wall
    assert t["steps"] > 0 and t["checks"] > 0  # shares are a benchmark's, not a test's:
    # on a loaded machine the checks' Python can take as long as the steps
    err = capsys.readouterr().err
    assert "2000 steps in" in err and "serial kernel" in err
