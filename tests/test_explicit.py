"""Explicit Newmark dynamics: waves, energy, stability, reactions, checkpoints."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import skfem

from skfem_efg import Elastic, Model
from skfem_efg.solvers.explicit import (
    BlowUpError,
    Explicit,
    Load,
    Motion,
    Support,
    courant_dt,
    estimate_omega_max,
)
from skfem_efg.solvers.recorders import (
    EnergyHistory,
    HistoryRecorder,
    PointHistory,
    ReactionHistory,
)
from skfem_efg.solvers.timefunctions import RampHold, Step, Tabulated, Triangle

STEEL = Elastic(200e9, 0.3, 8000.0, plane="strain")
L, H, NX, NY = 0.2, 0.008, 200, 8
LAYOUTS = {"FE": None, "EFG": (None, None, None, None), "FE|EFG|FE": (0.05, 0.15, None, None)}


def strip(efg, beta1, ramp="linear"):
    """REFERENCES §7: a strip with rollers on its long sides, a velocity
    step v₀ = 1 m/s at x = 0 (EFG edges become interface rows)."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, L, NX + 1), np.linspace(0, H, NY + 1))
    model = Model(m, STEEL, efg=efg, fe_edges="boundary" if efg is not None else None,
                  ramp=ramp)
    rollers = model.dofs(facets=lambda x: np.isclose(x[1], 0) | np.isclose(x[1], H),
                         components="y")
    piston = model.dofs(facets=lambda x: np.isclose(x[0], 0), components="x")
    solver = Explicit.from_model(model, beta1=beta1, motions=[
        Motion(piston, "velocity", 1.0, Step(0.0), "piston"), Support(rollers, "rollers")])
    xs = np.linspace(0.0005, L - 0.0005, 800)
    rec = PointHistory(model, np.array([xs, np.full_like(xs, H / 2)]), ("sigma",),
                       every=10**9, name="line")
    res = solver.run(0.12 / STEEL.c_d, recorders=[rec, ReactionHistory("piston", every=5)])
    plateau = -STEEL.rho * STEEL.c_d * 1.0
    s = res.histories["line"]["sigma"][-1][0] / plateau
    return xs, s, res


@pytest.fixture(scope="module")
def waves():
    return {(name, b): strip(efg, b) for name, efg in LAYOUTS.items() for b in (0.5, 0.99)}


def front_lag(xs, s, t):
    """Distance (in node spacings) from c_d t back to the first point where
    σ_xx has fallen below half the plateau (the "front")."""
    return (STEEL.c_d * t - xs[np.argmax(s < 0.5)]) / (L / NX)


#: Measured 2026-12-17 (docs/index.md, table wave-front): front lag
#: (half-amplitude point behind c_d t) in cells and plateau error, per layout
#: and β₁. The tests hold each at 1.5× its measured value.
MEASURED = {
    ("FE", 0.99): (0.195, -0.00140), ("FE|EFG|FE", 0.99): (0.459, 0.00020),
    ("EFG", 0.99): (0.529, -0.00154),
    ("FE", 0.5): (0.550, -0.00057), ("FE|EFG|FE", 0.5): (1.561, 0.00726),
    ("EFG", 0.5): (1.834, 0.00818),
}
#: docs/index.md: "plateaus within 0.15 %" (β₁ = 0.99, every layout)
PLATEAU_DOC = 0.0015


def behind_front(xs, res):
    return (xs > 0.01) & (xs < STEEL.c_d * res.state.t - 0.01)


@pytest.mark.parametrize("name", list(LAYOUTS))
@pytest.mark.parametrize("beta1", [0.99, 0.5])
def test_p_wave_front_and_plateau(waves, name, beta1):
    """Front lag and mean plateau error behind the front at 1.5× what they
    measure (2026-12-17, MEASURED: β₁ = 0.99 lags 0.20 h FE, 0.46 h hybrid,
    0.53 h EFG, plateaus −0.14 %, +0.02 %, −0.15 %; β₁ = 0.5 lags 0.55 h,
    1.56 h, 1.83 h, plateaus −0.06 %, +0.73 %, +0.82 %), and the guide's
    "plateaus within 0.15 %" at β₁ = 0.99 at 1.5× (0.225 %)."""
    xs, s, res = waves[(name, beta1)]
    lag, plateau = MEASURED[(name, beta1)]
    err = s[behind_front(xs, res)].mean() - 1
    assert abs(err) <= 1.5 * max(abs(plateau), 1e-4), err
    assert front_lag(xs, s, res.state.t) <= 1.5 * lag
    if beta1 == 0.99:
        assert abs(err) <= 1.5 * PLATEAU_DOC


def test_undamped_efg_keeps_high_frequency_noise(waves):
    """docs/index.md: with β₁ = 0.5 the EFG plateau carries ±27 % pointwise
    noise (measured 26.7 % on 2026-12-17) and the front sits 1.8 h behind
    (1.83 h); with β₁ = 0.99 the noise is 7.7 % (the Gibbs overshoot of
    the front). Held at 1.5× both ways: the claim is that the noise is
    there."""
    xs, s, res = waves[("EFG", 0.5)]
    noise = abs(s[behind_front(xs, res)] - 1).max()
    assert 0.267 / 1.5 <= noise <= 1.5 * 0.267, noise
    assert 1.834 / 1.5 <= front_lag(xs, s, res.state.t) <= 1.5 * 1.834
    xs, s, res = waves[("EFG", 0.99)]
    assert abs(s[behind_front(xs, res)] - 1).max() <= 1.5 * 0.077


def test_spurious_reflection_at_interfaces(waves):
    """The hybrid minus the pure-FE stress in the first FE region (where only
    a wave reflected at the FE/EFG interface x = 0.05 can make them differ),
    after the front has crossed the interface, held at 1.5× what it
    measures (2026-12-17): 0.104 % pointwise with β₁ = 0.99 (docs/index.md:
    0.10 %); with β₁ = 0.5 the undamped high-frequency part reflects 32.5 %
    pointwise, and its 10-h average, 2.79 %, is what is bounded (at 3 %,
    1.08×)."""
    for beta1, tol, width in ((0.99, 1.5 * 0.00104, 0.0), (0.5, 0.03, 10 * L / NX)):
        xs, s_fe, _ = waves[("FE", beta1)]
        window = max(1, int(round(width / (xs[1] - xs[0]))))
        _, s_hy, _ = waves[("FE|EFG|FE", beta1)]
        d = np.convolve(s_hy - s_fe, np.ones(window) / window, mode="valid")
        x = np.convolve(xs, np.ones(window) / window, mode="valid")
        sel = (x > 0.002) & (x < 0.045)  # the first FE region: reflected waves only
        assert abs(d[sel]).max() < tol, (beta1, abs(d[sel]).max())


@pytest.mark.parametrize("name", ["FE", "EFG"])
def test_piston_reaction_is_rho_cd_v0_area(waves, name):
    """The piston reaction after the start equals ρ c_d v₀ A (docs/index.md
    and docs/gallery.md: within 2e-5): measured 2026-12-17 +2e-13 (FE) and
    +1.9e-5 (EFG), held at 1.5× the larger, 2.9e-5."""
    _, _, res = waves[(name, 0.99)]
    h = res.histories["reaction piston"]
    late = h["t"] > 0.3 * res.state.t
    force = h["force"][late, 0].mean()
    assert force == pytest.approx(STEEL.rho * STEEL.c_d * 1.0 * H, rel=1.5 * 1.9e-5)


def cantilever(efg=(1.0, 3.0, None, None)):
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 4, 21), np.linspace(0, 1, 6))
    model = Model(m, Elastic(1.0, 0.3, 1.0), efg=efg)
    clamp = model.dofs(facets=lambda x: np.isclose(x[0], 0))
    K = model.stiffness()
    tip = model.traction(lambda x: np.isclose(x[0], 4), (0.0, -1e-3))
    u0 = model.solve(K, tip, D=clamp)  # released from its static deflection
    return model, clamp, u0, tip


@pytest.mark.parametrize("efg", [None, (1.0, 3.0, None, None)])
def test_energy_is_conserved_without_damping(efg):
    model, clamp, u0, _ = cantilever(efg)
    s = Explicit.from_model(model, beta1=0.5, motions=[Support(clamp, "clamp")])
    res = s.run(steps=10_000, state=s.initial_state(u0=u0), recorders=[EnergyHistory(every=5)])
    e = res.histories["energy"]
    total = e["kinetic"] + e["strain"]
    assert abs(total - total[0]).max() < 1e-3 * total[0]  # measured 2.2e-4
    assert abs(e["work"]).max() < 1e-12 * total[0]  # a fixed support does no work


def test_damping_makes_energy_decay_monotonically():
    model, clamp, u0, _ = cantilever()
    s = Explicit.from_model(model, beta1=0.99, motions=[Support(clamp, "clamp")])
    res = s.run(steps=3000, state=s.initial_state(u0=u0), recorders=[EnergyHistory(every=10)])
    e = res.histories["energy"]
    total = e["kinetic"] + e["strain"]
    assert np.all(np.diff(total) <= 1e-14 * total[0])
    assert total[-1] < 0.95 * total[0]  # measured 0.894 (mostly the first mode)


def test_energy_balance_with_load_and_prescribed_motion():
    """Work of a ramped traction and of a prescribed velocity equals the
    kinetic + strain energy (β₁ = 0.5), to the time-discretisation error."""
    model, clamp, _, tip = cantilever()
    top = model.dofs(nodes=[model.mesh.nvertices - 1], components="x")
    s = Explicit.from_model(model, beta1=0.5, loads=[Load(tip, RampHold(20.0), "tip")],
                            motions=[Support(clamp, "clamp"),
                                     Motion(top, "velocity", 1e-4, Triangle(30.0), "pull")])
    res = s.run(steps=2000, recorders=[EnergyHistory(every=10)])
    e = res.histories["energy"]
    assert abs(e["balance"]).max() < 5e-3 * abs(e["work"]).max()


def test_stability_limit_is_enforced_and_real():
    model, clamp, u0, _ = cantilever()
    K, m = model.stiffness(), model.mass()
    s = Explicit(K, m, motions=[Support(clamp)])
    wb = estimate_omega_max(K, m, s.free, bound=True)
    assert s.omega_max <= wb * (1 + 1e-9)  # Gershgorin bounds Lanczos
    for beta1, omega in ((0.5, 2.0), (0.99, np.sqrt(2 / 0.99))):
        lim = Explicit(K, m, beta1=beta1, motions=[Support(clamp)]).dt_limit
        assert lim == pytest.approx(omega / s.omega_max, rel=1e-12)
    with pytest.raises(ValueError, match="exceeds the stability limit"):
        Explicit(K, m, dt=1.01 * s.dt_limit, motions=[Support(clamp)])
    # 0.99 of the limit runs stably; 1.01 (forced) blows up and says where
    ok = Explicit(K, m, dt=0.99 * s.dt_limit, motions=[Support(clamp)])
    res = ok.run(steps=20_000, state=ok.initial_state(u0=u0))
    assert np.all(np.isfinite(res.state.u))
    with pytest.warns(UserWarning, match="exceeds"):
        bad = Explicit(K, m, dt=1.01 * s.dt_limit, motions=[Support(clamp)], force=True)
    with pytest.raises(BlowUpError, match="step") as info:
        bad.run(steps=50_000, state=bad.initial_state(u0=u0))
    err = info.value
    assert 0 < err.state.step < err.step and np.all(np.isfinite(err.state.u))


def test_courant_rule():
    model, *_ = cantilever(None)
    assert courant_dt(model, 0.5) == pytest.approx(0.5 * 0.2 / model.materials[0].c_d)


def scenario():
    """A small deterministic run for the checkpoint tests."""
    model, clamp, _, tip = cantilever()
    s = Explicit.from_model(model, beta1=0.99, loads=[Load(tip, RampHold(5.0), "tip")],
                            motions=[Support(clamp, "clamp")])
    recs = [EnergyHistory(every=7), ReactionHistory("clamp", every=3),
            PointHistory(model, np.array([[2.0, 3.5], [0.5, 0.5]]), ("u", "v", "sigma"),
                         every=5)]
    return s, recs


class Crash(HistoryRecorder):
    """A recorder that ends the process at step ``at`` (None: never); a
    resume passes it too (a checkpoint resumes only its own recorder set)."""

    def __init__(self, at: int | None = None):
        super().__init__(name="crash")
        self.at = at

    def record(self, solver, st):
        if st.step == self.at:
            os._exit(3)


def test_checkpoint_resume_is_bit_identical(tmp_path):
    s, recs = scenario()
    ref = s.run(steps=300, recorders=recs)
    path = tmp_path / "run.npz"
    code = ("import sys\n"
            f"sys.path.insert(0, {str(Path(__file__).parent)!r})\n"
            "from test_explicit import Crash, scenario\n"
            "s, recs = scenario()\n"
            f"s.run(steps=300, recorders=[*recs, Crash(130)], checkpoint={str(path)!r},"
            " checkpoint_every=50)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 3, out.stderr  # killed part way
    assert path.exists() and not list(tmp_path.glob(".*"))  # no half-written file
    s2, recs2 = scenario()
    res = s2.run(steps=300, recorders=[*recs2, Crash()], checkpoint=path, checkpoint_every=50)
    for a in ("u", "v", "a", "reactions"):
        assert np.array_equal(getattr(res.state, a), getattr(ref.state, a))
    assert res.state.work == ref.state.work
    for name, hist in ref.histories.items():
        for key, val in hist.items():
            assert np.array_equal(res.histories[name][key], val), (name, key)


def test_checkpoint_of_another_problem_or_corrupt_is_refused(tmp_path):
    s, recs = scenario()
    path = tmp_path / "run.npz"
    s.run(steps=20, recorders=recs, checkpoint=path, checkpoint_every=10)
    model, clamp, _, tip = cantilever()
    other = Explicit.from_model(model, beta1=0.5, motions=[Support(clamp, "clamp")])
    with pytest.raises(ValueError, match="another problem"):
        other.run(steps=30, checkpoint=path)
    path.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="corrupt"):
        s.run(steps=30, recorders=recs, checkpoint=path)


def test_time_functions():
    r = RampHold(2.0, 3.0)
    assert r(1.0) == 1.5 and r(5.0) == 3.0 and r.integral(1.0, 3.0) == pytest.approx(5.25)
    t = Triangle(1.0, -250.0)
    assert t(0.0) == -250.0 and t(0.5) == -125.0 and t(2.0) == 0.0
    assert t.integral(0.0, 2.0) == pytest.approx(-125.0)
    st = Step(0.5, 2.0)
    assert st(0.49) == 0.0 and st(0.5) == 2.0 and st.integral(0.0, 1.0) == pytest.approx(1.0)
    tab = Tabulated([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    assert tab(1.5) == 0.5 and tab.integral(-1.0, 3.0) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="increase"):
        Tabulated([0.0, 0.0], [1.0, 2.0])


def test_prescribed_velocity_integrates_exactly():
    """A ramp-then-hold velocity on a free rigid block: the displacement is
    the exact integral, the reaction is m·a."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 3))
    model = Model(m, Elastic(1.0, 0.3, 2.0))
    dofs = np.arange(0, model.N, 2)  # every x-DOF: rigid translation
    s = Explicit.from_model(model, dt=0.01, motions=[Motion(dofs, "velocity", 3.0,
                                                           RampHold(0.5), "drive")])
    res = s.run(t_end=1.0, recorders=[ReactionHistory("drive")])
    assert res.state.u[0] == pytest.approx(3.0 * (0.25 + 0.5), rel=1e-12)
    f = res.histories["reaction drive"]["force"][:, 0]
    t = res.histories["reaction drive"]["t"]
    ramp = (t > 0.02) & (t < 0.48)
    assert f[ramp] == pytest.approx(2.0 * 1.0 * 3.0 / 0.5, rel=1e-9)  # total mass × a


@pytest.mark.parametrize("kwargs, word", [
    (dict(beta1=0.3), "beta1"),
    (dict(beta1=1.0), "beta1"),
    (dict(dt=-1.0), "positive"),
    (dict(dt=0.0), "positive"),
    (dict(loads=[Load(np.zeros(5))]), "shape"),
    (dict(motions=[Motion([10**6], "velocity")]), "out of range"),
    (dict(motions=[Motion([0], "jerk")]), "kind"),
    (dict(motions=[Motion([0], "velocity", 1.0, lambda t: t)]), "TimeFunction"),
    (dict(motions=[Support([0]), Support([0, 1])]), "two motions"),
    (dict(check_every=0), "positive integer"),
])
def test_bad_input(kwargs, word):
    model, clamp, _, _ = cantilever(None)
    with pytest.raises(ValueError, match=word):
        Explicit.from_model(model, **kwargs)


def test_bad_run_arguments_and_mass():
    model, clamp, _, _ = cantilever(None)
    s = Explicit.from_model(model, motions=[Support(clamp)])
    for kw in (dict(t_end=-1.0), dict(steps=0), dict(), dict(t_end=1.0, steps=3)):
        with pytest.raises(ValueError):
            s.run(**kw)
    m = model.mass()
    m[4] = 0.0
    with pytest.raises(ValueError, match="lumped mass"):
        Explicit(model.stiffness(), m)


def test_motion_on_efg_edge_needs_an_interface_row():
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 2, 11), np.linspace(0, 1, 6))
    model = Model(m, STEEL, efg=(None, 1.0, None, None))
    with pytest.raises(ValueError, match="fe_edges"):
        model.dofs(facets=lambda x: np.isclose(x[0], 0))


def test_progress_bar_shows_simulated_time(capsys):
    model, clamp, u0, _ = cantilever(None)
    s = Explicit.from_model(model, motions=[Support(clamp)])
    s.run(steps=50, progress=True)
    err = capsys.readouterr().err
    assert "t = " in err and "50/50" in err
    s.run(steps=50)  # default: silent when stderr is not a terminal
    assert capsys.readouterr().err == ""


def test_errors_are_typed():
    """A too-large or non-positive time step is a TimeStepError, a zero mass
    where DOFs move a LumpedMassError, a checkpoint of another problem a
    CheckpointError: ValueErrors carrying their numbers."""
    from skfem_efg.solvers.errors import CheckpointError, LumpedMassError, TimeStepError

    model, clamp, _, _ = cantilever(None)
    K, m = model.stiffness(), model.mass()
    s = Explicit(K, m, motions=[Support(clamp)])
    with pytest.raises(TimeStepError, match="force=True") as info:
        Explicit(K, m, dt=2 * s.dt_limit, motions=[Support(clamp)], omega_max=s.omega_max)
    assert info.value.dt == 2 * s.dt_limit and info.value.limit == s.dt_limit
    assert "force" not in info.value.reason and "exceeds" in info.value.reason
    with pytest.raises(TimeStepError, match="must be positive"):
        Explicit(K, m, dt=-1.0, motions=[Support(clamp)], omega_max=s.omega_max)
    m[4] = 0.0
    with pytest.raises(LumpedMassError) as info:
        Explicit(K, m, omega_max=s.omega_max)
    assert 4 in info.value.dofs.tolist()
    assert issubclass(CheckpointError, ValueError)


def test_recorders_and_driver_are_checked(tmp_path):
    """Something without the Recorder methods is refused by name; a
    checkpoint written with a driver does not resume without one."""
    s, recs = scenario()
    with pytest.raises(TypeError, match="not a Recorder: it lacks .*record"):
        s.run(steps=3, recorders=[object()])

    class Nothing:  # a driver that changes nothing
        name, every = "nothing", 5

        def start(self, solver):
            self.calls = []

        def after_step(self, solver, st):
            self.calls.append(st.step)

        def data(self):
            return {"steps": np.array(self.calls)}

        def get_state(self):
            return {"steps": np.array(self.calls)}

        def set_state(self, state):
            self.calls = state["steps"].tolist()

    path = tmp_path / "run.npz"
    d = Nothing()
    res = s.run(steps=20, recorders=recs, driver=d, checkpoint=path, checkpoint_every=10)
    assert res.histories["nothing"]["steps"].tolist() == [5, 10, 15, 20]
    s2, recs2 = scenario()
    with pytest.raises(ValueError, match="resumed without one"):
        s2.run(steps=30, recorders=recs2, checkpoint=path)
    res = s2.run(steps=30, recorders=recs2, driver=Nothing(), checkpoint=path)
    assert res.histories["nothing"]["steps"].tolist() == [5, 10, 15, 20, 25, 30]


def test_explicit_doctest():
    """The Explicit docstring example runs."""
    import doctest

    import skfem_efg.solvers.explicit as mod

    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(mod.Explicit, "Explicit", globs={}):
        runner.run(test)
    assert runner.failures == 0 and runner.tries >= 3


def test_static_pure_fe_scene_does_not_load_numba(tmp_path):
    """The scene runner loads the explicit kernels only for an explicit run."""
    code = ("import sys\n"
            "from skfem_efg.scenes import builtin\n"
            "from skfem_efg.scenes.run import run_scene\n"
            "from skfem_efg.scenes.schema import validate\n"
            "d = builtin.scene('timoshenko')\n"
            "d.pop('partition')\n"
            "d['output'].update(render=[], plots=False)\n"
            f"run_scene(validate(d, 't'), 't', folder={str(tmp_path)!r}, echo=None)\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
