"""Frictionless crack-face contact (solvers.contact, fracture.contact): a
closed crack transmits the uncracked plate's stress and reads K_I ≈ 0, a
wave closes and reopens it, the energy balances, the step limit is the
one without contact, a growing closed crack kinks on K_II alone; bad
input."""

import warnings

import numpy as np
import pytest
import skfem
from conftest import assert_growth_resumes
from scipy.sparse import csr_matrix

from skfem_efg import Elastic, Model
from skfem_efg.fracture.contact import face_contact, touching_faces
from skfem_efg.fracture.growth import CrackGrowth
from skfem_efg.fracture.interaction import stress_intensity
from skfem_efg.geometry import Crack
from skfem_efg.solvers.contact import Contact
from skfem_efg.solvers.errors import TimeStepError
from skfem_efg.solvers.explicit import Explicit, Load
from skfem_efg.solvers.timefunctions import RampHold, Tabulated

UNIT = Elastic(E=1.0, nu=0.3, rho=1.0, plane="strain")
#: points away from the tips: on the crack line 0.3 beyond each tip, and
#: 0.5 above and below the crack's middle
AWAY = np.array([[0.3, 1.7, 1.0, 1.0], [1.0, 1.0, 0.5, 1.5]])


def _plate(crack=((0.6, 1.0), (1.4, 1.0)), n=40):
    """A 2 × 2 pure-EFG plate (plane strain, E = ρ = 1), n × (n + 1) cells
    (the crack between node rows), an interior crack; (model, the unit
    traction vector pulling top and bottom apart)."""
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 2, n + 1), np.linspace(0, 2, n + 2))
    mesh = mesh.with_boundaries({"top": lambda x: np.isclose(x[1], 2.0),
                                 "bottom": lambda x: np.isclose(x[1], 0.0)})
    cracks = [Crack(np.array(crack, dtype=float), tips="both", name="c")] if crack else []
    model = Model(mesh, UNIT, efg=lambda x: np.ones(x.shape[1], dtype=bool), cracks=cracks)
    return model, model.traction("top", [0.0, 1.0]) + model.traction("bottom", [0.0, -1.0])


def _run(crack=((0.6, 1.0), (1.4, 1.0)), contact=True, sign=-1.0, beta1=0.99, t_end=6.0):
    model, f = _plate(crack)
    c = face_contact(model) if contact and crack else None
    s = Explicit.from_model(model, beta1=beta1, loads=[Load(sign * f, RampHold(3.0))],
                            contact=c)
    return model, s, s.run(t_end=t_end, progress=False).state


def _K(model, s, st):
    return np.array([stress_intensity(model, st.u, model.cracks[0], w, 0.2, velocity=st.v,
                                      acceleration=st.a, faces=touching_faces(s))[0]
                     for w in ("start", "end")])


def test_a_crack_closed_by_compression_transmits_the_plate_s_stress():
    """Compression ramped over 3 time units, read at 6: with contact σ_yy at
    the four points away from the tips is within 2 % of the uncracked
    plate's (measured 2026-12-25: 0.36 %), |K_I| ≤ 1 % of the open crack's
    under the same tension (0.40 %) and the faces overlap by at most
    3.2e-6 of the open crack's largest opening (2.1e-6, measured at 10
    points per spacing); without contact σ_yy is 26–54 % off, K_I = −K_I
    of the open crack and the faces overlap by 10 % of that opening."""
    ref_model, _, ref = _run(crack=None)
    s_ref = ref_model.stress(ref.u, AWAY)[1]
    om, os_, ost = _run(sign=1.0, contact=False)
    K_open = _K(om, os_, ost)
    opening = face_contact(om).gaps(ost.u).max()
    model, s, st = _run()
    rel = model.stress(st.u, AWAY)[1] / s_ref - 1
    assert np.abs(rel).max() < 0.02, rel
    K = _K(model, s, st)
    assert np.all(np.abs(K / K_open) < 0.01), K / K_open
    overlap = -face_contact(model, per_spacing=10).gaps(st.u).min()
    assert overlap < 3.2e-6 * opening, overlap / opening
    free, sf, stf = _run(contact=False)
    assert np.abs(free.stress(stf.u, AWAY)[1] / s_ref - 1).max() > 0.2
    assert np.all(_K(free, sf, stf) / K_open < -0.9)
    assert -face_contact(free).gaps(stf.u).min() > 0.05 * opening


def test_a_notch_closes_by_its_width_before_its_faces_touch():
    """The compressed crack as a notch whose faces stand w apart at rest
    (``openings``): with w twice the overlap the faces reach without
    contact, nothing touches and the run is the one without contact to the
    bit; with w half that overlap, the faces close by w and stop there
    (every gap, its rest opening included, ≥ −1e-6 of the rest opening)."""
    model, f = _plate()
    free = face_contact(model)
    _, _, stf = _run(contact=False)
    rest = face_contact(model, openings={"c": (1.0, 10.0)}).opening  # ∫N_I ds a face node
    overlap = float(np.max(-free.gaps(stf.u) / rest))  # the deepest overlap, as a distance
    assert overlap > 0
    for w, touch in ((2 * overlap, False), (0.5 * overlap, True)):
        c = face_contact(model, openings={"c": (w, 10.0)})
        np.testing.assert_allclose(c.opening, w * rest, rtol=1e-14)
        s = Explicit.from_model(model, beta1=0.99, loads=[Load(-f, RampHold(3.0))], contact=c)
        st = s.run(t_end=6.0, progress=False).state
        if not touch:
            assert np.array_equal(st.u, stf.u)
        else:
            g = c.gaps(st.u)
            assert g.min() > -1e-6 * w * rest.max(), g.min()
            assert np.min(c.B @ st.u / rest) < -0.99 * w  # closed by the width


def test_bad_notch_openings():
    model, _ = _plate()
    with pytest.raises(ValueError, match="crack 'd', which is not among"):
        face_contact(model, openings={"d": (1e-3, 0.1)})
    with pytest.raises(ValueError, match="crack 'c'.*width must be ≥ 0"):
        face_contact(model, openings={"c": (-1e-3, 0.1)})
    with pytest.raises(ValueError, match="crack 'c'.*length"):
        face_contact(model, openings={"c": (1e-3, 0.0)})
    with pytest.raises(ValueError, match="crack 'c' must be \\(width, length\\)"):
        face_contact(model, openings={"c": 1e-3})


def test_a_wave_closes_the_crack_and_its_rebound_reopens_it():
    """Compression ramped on, held, released at t = 2.5 (β₁ = 0.5, no
    numerical damping): at t ≈ 0.7 the faces touch at most contact points,
    overlapping by < 1e-6 of the open crack's opening scale (measured: a
    few 1e-9 absolute); after the release the plate rebounds and the crack
    opens (every force 0, gaps > 0 by t = 5); the energy balance stays
    within 1 % of the external work throughout (measured ≤ 0.3 %)."""
    model, f = _plate()
    c = face_contact(model)
    load = Tabulated([0.0, 1.0, 2.0, 2.5], [0.0, -1.0, -1.0, 0.0])
    s = Explicit.from_model(model, beta1=0.5, loads=[Load(f, load)], contact=c)
    fine = face_contact(model, per_spacing=10)
    st, closed_early, open_late, worst = s.initial_state(), 0, None, 0.0
    while st.t < 6.0:
        st = s.run(steps=st.step + 10, state=st, progress=False).state
        g, lam = fine.gaps(st.u), s.contact_forces()
        e = s.energies(st)
        worst = max(worst, abs(e["balance"]) / max(abs(e["work"]), 1e-300))
        if 0.6 < st.t < 0.8:
            closed_early = max(closed_early, int((lam > 0).sum()))
            assert g.min() > -1e-7, g.min()
        if st.t > 5.0:
            open_late = (g.min() > 0 and not (lam > 0).any()) if open_late is None \
                else open_late and g.min() > 0 and not (lam > 0).any()
    assert closed_early > c.n // 2
    assert open_late
    assert worst < 0.01, worst


def test_energy_balances_with_contact():
    """The compression run without numerical damping (β₁ = 0.5): kinetic +
    strain energy − external work is 0.04 % of the work with contact
    (measured 2026-12-24), asserted within 1 %."""
    _, s, st = _run(beta1=0.5)
    e = s.energies(st)
    assert abs(e["balance"]) < 0.01 * e["work"], e


def test_the_step_limit_is_the_one_without_contact():
    """The kinematic contact adds no stiffness: the limit is that of K and
    m; 0.99 of it runs the closed crack stably, 1.01 of it is refused."""
    model, f = _plate()
    load = [Load(-f, RampHold(3.0))]
    bare = Explicit.from_model(model, beta1=0.5, loads=load)
    c = face_contact(model)
    s = Explicit(model.stiffness(), model.mass(lumped=True), dt=0.99 * bare.dt_limit,
                 beta1=0.5, loads=load, contact=c, omega_max=bare.omega_max)
    assert s.dt_limit == bare.dt_limit
    st = s.run(t_end=8.0, progress=False).state
    assert np.all(np.isfinite(st.u)) and (s.contact_forces() > 0).any()
    with pytest.raises(TimeStepError):
        Explicit(model.stiffness(), model.mass(lumped=True), dt=1.01 * bare.dt_limit,
                 beta1=0.5, loads=load, contact=c, omega_max=bare.omega_max)


def test_a_closed_crack_grows_on_k_ii_alone():
    """A 45° crack under compression: with contact its faces stay closed
    (K_I ≈ 0: −0.002 against K_II = −0.113 when it starts, measured
    2026-12-24), it is judged on K_II alone and both tips kink by the pure
    mode II angle 70.53° (within 0.1°), the faces overlapping by < 1e-9
    after growth; without contact K_I reads −0.33, the tips kink by 98°
    and the faces overlap by 0.04."""
    def grow(contact):
        model, f = _plate(crack=((0.77, 0.77), (1.23, 1.23)))
        s = Explicit.from_model(model, beta1=0.99, loads=[Load(-f, RampHold(3.0))],
                                contact=face_contact(model) if contact else None)
        g = CrackGrowth(model, 0.15, speed=0.2 * UNIT.c_R, n_c=4, L_n=4, d=0.15,
                        segment=10.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tips stop at the growth's end
            st = s.run(t_end=4.0, driver=g, progress=False).state
        p = g.paths()["c"]
        d0 = np.array([1.0, 1.0]) / np.sqrt(2)
        angles = [np.degrees(np.arctan2(b[0] * e[1] - b[1] * e[0], b @ e))
                  for b, e in ((d0, p[-1] - p[-2]), (-d0, p[0] - p[1]))]
        gap = face_contact(model).gaps(st.u).min()
        return np.array(angles), gap, res_ki(g)

    def res_ki(g):
        h = g.data()
        k0 = np.argmax(h["running"][:, 1] > 0)
        return h["KI"][k0 - 1], h["KII"][k0 - 1]

    angles, gap, (KI, KII) = grow(True)
    assert np.all(np.abs(angles - 70.53) < 0.1), angles
    assert np.all(np.abs(KI) < 0.05 * np.abs(KII)), (KI, KII)
    assert gap > -1e-9, gap
    angles, gap, _ = grow(False)
    assert np.all(np.abs(angles - 70.53) > 10), angles
    assert gap < -0.01


def test_an_advance_joins_contact_when_its_release_completes():
    """While an advance is released gradually its new faces are still partly
    bonded: the contact points are those of the crack before the advance
    (measured through the new functions), and the advance's faces join
    them when the release completes; released at once they join at once.
    (Contact on faces still being released drove a linear-basis beam to
    blow up: docs/fracture.md.)"""
    def grow(steps, release="gradual"):
        model, f = _plate(crack=((0.77, 0.77), (1.23, 1.23)))
        s = Explicit.from_model(model, beta1=0.99, loads=[Load(-f, RampHold(3.0))],
                                contact=face_contact(model))
        g = CrackGrowth(model, 0.12, speed=0.2 * UNIT.c_R, n_c=4, L_n=4, d=0.15,
                        segment=10.0, release=release)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s.run(steps=steps, driver=g, progress=False)
        return model, s

    model, _ = grow(99)  # the crack of the advance at step 96 (the tips run)
    before = model.cracks[0]
    model, s = grow(102)  # advanced at 100, released over 100 … 104
    assert not np.array_equal(model.cracks[0].points[[0, -1]], before.points[[0, -1]])
    want = face_contact(model, [before])
    np.testing.assert_array_equal(s.contact.points, want.points)
    assert s.contact.n < face_contact(model).n
    model, s = grow(100, release="sudden")
    np.testing.assert_array_equal(s.contact.points, face_contact(model).points)


def test_bad_contact_input():
    model, f = _plate()
    c = face_contact(model)
    with pytest.raises(ValueError, match="columns"):
        Explicit(model.stiffness()[:10, :10], np.ones(10), dt=1e-3, omega_max=1.0, contact=c)
    with pytest.raises(ValueError, match="tol"):
        Contact(c.B, tol=0.0)
    with pytest.raises(ValueError, match="sweeps"):
        Contact(c.B, sweeps=0)
    s = Explicit.from_model(model, beta1=0.5)
    with pytest.raises(ValueError, match="without contact"):
        s.update_contact(c)
    mixed = Model(model.mesh, UNIT, efg=lambda x: x[0] > 1.0,
                  cracks=[Crack(np.array([[1.2, 1.0], [1.8, 1.0]]), tips="both", name="c")])
    with pytest.raises(ValueError, match="needs cracks"):
        face_contact(mixed, cracks=[])
    fe = Model(model.mesh, UNIT, efg=lambda x: x[0] > 1.0)
    with pytest.raises(ValueError, match="outside the EFG part"):
        face_contact(fe, cracks=[Crack(np.array([[0.2, 1.0], [0.6, 1.0]]), name="d")])


def test_the_faces_term_on_a_uniform_field():
    """u_y = −0.8 y/E' across the closed crack (a uniform compression; every
    gap 0 to round-off): without the faces' term K_I reads −0.34, −0.48,
    −0.59 for d = 2h, 4h, 6h; with it |K_I| ≤ 0.0012 (measured
    2026-12-24: 1.2e-3, 2.5e-5, 3.6e-4), asserted ≤ 0.002."""
    model, _ = _plate()
    c = face_contact(model)
    u = np.zeros(model.N)
    u[1::2] = -0.8 * model.mesh.p[1] / UNIT.E_prime
    assert np.abs(c.gaps(u)).max() < 1e-8
    faces = c.closed_pieces(np.ones(c.n))
    for d, plain in ((0.1, -0.34), (0.2, -0.48), (0.3, -0.59)):
        K0 = stress_intensity(model, u, model.cracks[0], "end", d)[0]
        K = stress_intensity(model, u, model.cracks[0], "end", d, faces=faces)[0]
        assert abs(K0 - plain) < 0.01 and abs(K) < 0.002, (d, K0, K)


def test_checkpoint_resumes_a_growing_crack_with_contact(tmp_path):
    """The 45° crack under compression, killed after 300 steps (growing, its
    faces closed), resumed to 420: state and K history equal an
    uninterrupted run bitwise (the contact points follow the restored
    cracks)."""
    def run(steps, path=None):
        model, f = _plate(crack=((0.77, 0.77), (1.23, 1.23)))
        s = Explicit.from_model(model, beta1=0.99, loads=[Load(-f, RampHold(3.0))],
                                contact=face_contact(model))
        g = CrackGrowth(model, 0.12, speed=0.2 * UNIT.c_R, n_c=4, L_n=4, d=0.15,
                        segment=10.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = s.run(steps=steps, driver=g, checkpoint=path, checkpoint_every=100,
                        progress=False)
        return res, g

    _, g_ref = assert_growth_resumes(run, 420, 300, tmp_path / "grow.npz")
    assert g_ref.tips[1].length > 0


@pytest.mark.parametrize("solver, cracks, what", [
    ({"type": "static", "contact": True}, True, "explicit runs only"),
    ({"type": "explicit", "t_end": 1.0, "contact": True}, False, "no cracks"),
])
def test_bad_contact_keys_of_a_scene(solver, cracks, what):
    from skfem_efg.scenes.schema import SceneError, validate

    scene = {"mesh": {"x": [0, 1, 2], "y": [0, 1]}, "material": {"E": 1.0, "nu": 0.3},
             "partition": {"efg": "all"}, "solver": solver}
    if cracks:
        scene["cracks"] = [{"points": [[0, 0.5], [1, 0.5]], "tips": "end"}]
    with pytest.raises(SceneError) as err:
        validate(scene)
    assert any(p == "solver.contact" and what in msg for p, msg in err.value.errors), \
        err.value.errors


@pytest.mark.parametrize("release", ["sudden", "gradual"])
def test_new_faces_that_read_overlapping_are_not_pushed_apart_at_once(release, monkeypatch):
    """At a crack update the new contact points can read as overlapping
    (through the new functions a field bonded an instant before, here by
    5.6e-9 m² where the faces before were open by 1e-11 on the full beam).
    Pushed apart in one step, that overlap is an impulse that pumps energy
    in: the quick beam on the linear basis (row sums) with the
    stress-driven speed at γ = 0.734 blew up at about 1.03 ms, released at
    once or gradually. Settled (the overlap allowed and taken away over the
    next n_c steps) it runs to the end and its notch crack grows; without
    the settling the energy watch stops it."""
    from skfem_efg.fracture import faces
    from skfem_efg.problems import beam
    from skfem_efg.solvers.errors import BlowUpError

    kw = dict(nx=38, ny=13, model_options={"enrich": None, "lumping": "auto"}, contact=True,
              release=release)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = beam.run(0.734, "stress", **kw)
        assert r["grew"] == "notch"
        monkeypatch.setattr(faces, "settled", lambda contact, u, steps: contact)
        with pytest.raises(BlowUpError):
            beam.run(0.734, "stress", **kw)


def test_an_allowed_overlap_goes_linearly_over_its_steps():
    """Contact.settle (an overlap the faces may keep) drops by settle_drop
    each step in the step kernel, to zero and no further, and the gap the
    kernel enforces includes it: one point, a unit mass pressed in."""
    from skfem_efg.solvers.kernels import contact_correct

    c = Contact(csr_matrix([[1.0]]), settle=[0.4], settle_drop=[0.1])
    arrays = c.kernel_arrays(np.ones(1))
    seen = []
    for _ in range(6):
        u, v, a = np.array([-0.5]), np.zeros(1), np.zeros(1)
        contact_correct(u, v, a, 1.0, 0.5, arrays)
        seen.append((c.settle[0], a[0]))
    assert np.allclose([s for s, _ in seen], [0.3, 0.2, 0.1, 0.0, 0.0, 0.0])
    # the correction closes the predicted gap −0.5 + settle to zero: a = (0.5 − settle)/c
    assert np.allclose([a for _, a in seen], [(0.5 - s) / 1.0 for s in (0.4, 0.3, 0.2, 0.1, 0.0,
                                                                         0.0)])
    with pytest.raises(ValueError, match="settle"):
        Contact(csr_matrix([[1.0]]), settle=[-1.0])
