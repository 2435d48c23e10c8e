"""Explicit runs, input at the start of a run: a prescribed displacement
holds u = amplitude · f(t) from t = 0 (f(0) ≠ 0 included), the initial
state puts the prescribed DOFs at their motions' values (a differing u0
or v0 is replaced, with a warning) and refuses non-finite ones, and names
that would make motions or histories ambiguous, a single object passed
for a list and a blow-up bound that is not positive are handled with a
message that says what to do."""

import warnings

import numpy as np
import pytest
import skfem

from skfem_efg import (
    Constant,
    Elastic,
    EnergyHistory,
    Explicit,
    Load,
    Model,
    Motion,
    PointHistory,
    ReactionHistory,
    Step,
    Support,
    Tabulated,
)
from skfem_efg.solvers.recorders import HistoryRecorder

STEEL = Elastic(200e9, 0.3, 8000.0, plane="strain")
MAT = Elastic(1.0, 0.3, 1.0)


@pytest.fixture(scope="module")
def bar():
    """The 8 × 4 cell bar [0, 2] × [0, 1] (steel, FE): model and its left
    and right x DOFs."""
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 1, 5))
    m = m.with_boundaries({"left": lambda x: x[0] == 0, "right": lambda x: x[0] == 2.0})
    fe = Model(m, STEEL)
    return fe, fe.dofs(facets="left", components="x"), fe.dofs(facets="right", components="x")


class DofHistory(HistoryRecorder):
    """u, v at some DOFs every step."""

    name = "dofs"

    def __init__(self, dofs, name=None):
        super().__init__(1, name)
        self.dofs = np.asarray(dofs)

    def record(self, solver, st):
        self._append(st.t, u=st.u[self.dofs], v=st.v[self.dofs])


# ------------------------------------------------- 1: u = amplitude · f(t)
@pytest.mark.parametrize("f", [1.0, Constant(1.0), Step(0.0), Step(0.0, -2.0)],
                         ids=["number", "Constant", "Step(0)", "Step(0, -2)"])
def test_a_constant_displacement_holds_from_t0(bar, f):
    """f constant from t = 0: u[L] = amplitude · f at t = 0 and at every
    step (exactly: the increments are 0), v[L] = 0."""
    fe, L, _ = bar
    s = Explicit.from_model(fe, motions=[Motion(L, "displacement", 1e-6, f, "push")])
    h = s.run(steps=20, recorders=[DofHistory(L)], progress=False).histories["dofs"]
    want = 1e-6 * (f if isinstance(f, float) else f(0.0))
    assert h["u"].shape == (21, L.size)
    assert np.all(h["u"] == want) and np.all(h["v"] == 0.0)


def test_a_displacement_starting_off_zero_follows_f(bar):
    """f(t) from 1 at t = 0 to 3 at t = 10 Δt, then held: u[L] equals
    amplitude · f(t) at every step to round-off; at t = 0 the prescribed
    displacement already strains the bar (reactions = (K u)[L])."""
    fe, L, _ = bar
    s = Explicit.from_model(fe, motions=[Support(L[:1], "pin")])  # only for dt
    f = Tabulated([0.0, 10 * s.dt], [1.0, 3.0])
    s = Explicit.from_model(fe, dt=s.dt, motions=[Motion(L, "displacement", 1e-6, f, "push")])
    st = s.initial_state()
    assert np.all(st.u[L] == 1e-6) and np.all(st.v[L] == 0.0)
    assert np.allclose(st.reactions, (s.K @ st.u)[L], rtol=1e-14, atol=0)
    h = s.run(steps=20, recorders=[DofHistory(L)], progress=False).histories["dofs"]
    want = 1e-6 * f(h["t"])
    assert abs(h["u"] - want[:, None]).max() <= 1e-15 * 3e-6


# ---------------------------------------------------- 2: the initial state
def test_u0_on_a_support_is_replaced_with_a_warning(bar):
    """u0 = 1e-6 everywhere: the support holds u = 0 (a warning names the
    DOF and the support), the other DOFs start from u0."""
    fe, L, R = bar
    s = Explicit.from_model(fe, motions=[Support(L, "clamp")])
    u0 = np.full(fe.N, 1e-6)
    with pytest.warns(UserWarning, match=rf"u0 is 1e-06 at DOF {L[0]} \({L.size} of the "
                                         rf"{L.size} DOFs of the support 'clamp'\), which "
                                         r"prescribes u = 0 there at t = 0"):
        st = s.initial_state(u0)
    assert np.all(st.u[L] == 0.0) and np.all(st.u[R] == 1e-6)
    h = s.run(steps=10, state=st, recorders=[DofHistory(L)], progress=False).histories["dofs"]
    assert np.all(h["u"] == 0.0)


def test_u0_v0_inconsistent_with_motions_are_replaced(bar):
    """A displacement starts at amplitude · f(0) at rest, a velocity at
    amplitude · f(0): a u0 or v0 that differs there warns and is replaced;
    one that agrees is kept without a warning."""
    fe, L, R = bar
    s = Explicit.from_model(fe, motions=[Motion(L, "displacement", 2e-6, 1.0, "push"),
                                         Motion(R, "velocity", 3.0, Constant(1.0), "pull")])
    u0, v0 = np.zeros(fe.N), np.zeros(fe.N)
    u0[L], v0[R] = 2e-6, 3.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st = s.initial_state(u0, v0)  # consistent: no warning
    assert np.all(st.u[L] == 2e-6) and np.all(st.v[R] == 3.0)
    with pytest.warns(UserWarning) as caught:
        st = s.initial_state(u0, np.ones(fe.N))
    assert [str(w.message).split(", which")[0] for w in caught] == [
        f"initial_state: v0 is 1 at DOF {L[0]} (5 of the 5 DOFs of the displacement motion "
        "'push')", f"initial_state: v0 is 1 at DOF {R[0]} (5 of the 5 DOFs of the velocity "
        "motion 'pull')"]
    assert str(caught[1].message).endswith("which prescribes v = 3 there at t = 0: the "
                                           "prescribed value is used")
    assert np.all(st.v[R] == 3.0) and np.all(st.v[L] == 0.0)
    with pytest.warns(UserWarning, match=r"u0 is 0 at DOF .* displacement motion 'push'"):
        st = s.initial_state(np.zeros(fe.N))
    assert np.all(st.u[L] == 2e-6)


@pytest.mark.parametrize("arg", ["u0", "v0"])
def test_non_finite_or_misshapen_start_vectors_are_refused(bar, arg):
    fe, L, _ = bar
    s = Explicit.from_model(fe, motions=[Support(L, "clamp")])
    x = np.zeros(fe.N)
    x[[3, 7]] = [np.nan, np.inf]
    with pytest.raises(ValueError, match=rf"{arg} must be finite; it is not at 2 of its "
                                         rf"{fe.N} DOFs \(\[3, 7\]\)"):
        s.initial_state(**{arg: x})
    with pytest.raises(ValueError, match=rf"{arg} must be finite; it is not at {fe.N} of "
                                         rf"its {fe.N} DOFs \(\[0, 1, 2, 3, 4\] \.\.\.\)"):
        s.initial_state(**{arg: np.full(fe.N, np.nan)})
    with pytest.raises(ValueError, match=rf"{arg} must have shape \({fe.N},\), got \(7,\)"):
        s.initial_state(**{arg: np.zeros(7)})


# ------------------------------------------------------- 3: motion names
def test_two_motions_of_one_name_are_refused(bar):
    fe, L, R = bar
    with pytest.raises(ValueError, match=r"2 motions or supports are named 'a' "
                                         r"\(motions\[0, 2\]\): give each its own name"):
        Explicit.from_model(fe, motions=[Support(L[:4], name="a"), Support(R, name="b"),
                                         Support(L[4:], name="a")])


def test_unnamed_supports_run_but_are_not_recorded_by_their_shared_name(bar):
    """Unnamed supports share "support": the integrator takes them, a
    ReactionHistory of "support" refuses (it could record only one)."""
    fe, L, R = bar
    s = Explicit.from_model(fe, motions=[Support(L), Support(R)])
    with pytest.raises(ValueError, match=r"2 motions or supports are named 'support' \(the "
                                         r"name of unnamed ones\): give the one to record"):
        s.run(steps=2, recorders=[ReactionHistory("support")], progress=False)


# ---------------------------------------------------- 4: history names
def test_recorders_of_one_history_name_are_refused(bar):
    fe, L, R = bar
    s = Explicit.from_model(fe, motions=[Support(L, "a"), Support(R, "b")])
    pts = np.array([[1.0], [0.5]])
    with pytest.raises(ValueError, match=r"recorders\[0\] \(PointHistory\) and recorders\[2\] "
                                         r"\(PointHistory\) all write the history 'points': "
                                         r"pass name=\.\.\."):
        s.run(steps=2, recorders=[PointHistory(fe, pts), EnergyHistory(),
                                  PointHistory(fe, 2 * pts)], progress=False)
    with pytest.raises(ValueError, match=r"recorders\[0\] \(ReactionHistory\) and "
                                         r"recorders\[1\] \(ReactionHistory\) all write the "
                                         r"history 'reaction a'"):
        s.run(steps=2, recorders=[ReactionHistory("a"), ReactionHistory("a", each=True)],
              progress=False)
    res = s.run(steps=2, recorders=[PointHistory(fe, pts), PointHistory(fe, 2 * pts, name="p2"),
                                    ReactionHistory("a"), ReactionHistory("a", name="a2")],
                progress=False)
    assert set(res.histories) == {"points", "p2", "reaction a", "a2"}


def test_a_recorder_named_as_the_driver_is_refused(bar):
    fe, L, _ = bar
    s = Explicit.from_model(fe, motions=[Support(L, "clamp")])

    class Nothing:  # a driver that does nothing
        name, every = "energy", 1

        def start(self, solver): pass
        def after_step(self, solver, st): pass
        def data(self): return {}
        def get_state(self): return {}
        def set_state(self, state): pass

    with pytest.raises(ValueError, match=r"the driver \(Nothing\) and recorders\[0\] "
                                         r"\(EnergyHistory\) all write the history 'energy'"):
        s.run(steps=2, recorders=[EnergyHistory()], driver=Nothing(), progress=False)


# ------------------------------------------- 5: one object, energy_tol
def test_a_single_load_motion_or_recorder_is_a_list_of_one(bar):
    fe, L, R = bar
    f = np.zeros(fe.N)
    f[R] = 1e3
    one = Explicit.from_model(fe, loads=Load(f, Step(0.0)), motions=Support(L, "clamp"),
                              threads="serial")
    lst = Explicit.from_model(fe, loads=[Load(f, Step(0.0))], motions=[Support(L, "clamp")],
                              threads="serial")
    a = one.run(steps=5, recorders=EnergyHistory(), progress=False)
    b = lst.run(steps=5, recorders=[EnergyHistory()], progress=False)
    assert np.array_equal(a.state.u, b.state.u) and np.any(a.state.u != 0)
    assert np.array_equal(a.histories["energy"]["work"], b.histories["energy"]["work"])


@pytest.mark.parametrize("kw, message", [
    (dict(loads=5), r"loads must be a list of Load objects, got int: pass a list"),
    (dict(motions="clamp"), r"motions must be a list of Motion objects, got str: pass a list"),
])
def test_a_load_or_motion_list_of_another_type_is_refused(bar, kw, message):
    fe, *_ = bar
    with pytest.raises(ValueError, match=message):
        Explicit.from_model(fe, **kw)


def test_recorders_of_another_type_are_refused(bar):
    fe, L, _ = bar
    s = Explicit.from_model(fe, motions=[Support(L, "clamp")])
    with pytest.raises(ValueError, match=r"recorders must be a list of Recorder objects, got "
                                         r"int: pass a list"):
        s.run(steps=2, recorders=3, progress=False)


@pytest.mark.parametrize("tol", [0.0, -1.0, np.nan])
def test_energy_tol_must_be_positive(bar, tol):
    fe, L, _ = bar
    with pytest.raises(ValueError, match=rf"energy_tol must be positive, got {tol}"):
        Explicit.from_model(fe, motions=[Support(L, "clamp")], energy_tol=tol)


def test_energy_tol_inf_turns_the_bound_off():
    """A 1-DOF spring run at 1.5 × its limit: energy_tol = 10 stops it, inf
    does not (only the non-finite check is left)."""
    kw = dict(dt=1.5, omega_max=2.0, force=True, energy_every=1, check_every=1000)
    with pytest.warns(UserWarning, match="exceeds"):
        s = Explicit([[4.0]], [1.0], **kw)
    with pytest.raises(RuntimeError, match="energy"):
        s.run(steps=30, state=s.initial_state([1.0]), progress=False)
    with pytest.warns(UserWarning, match="exceeds"):
        s = Explicit([[4.0]], [1.0], energy_tol=np.inf, **kw)
    assert abs(s.run(steps=30, state=s.initial_state([1.0]), progress=False).state.u[0]) > 1e6
