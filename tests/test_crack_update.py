"""Incremental crack updates: the patched stiffness and mass equal a full
rebuild to round-off."""

import numpy as np
import pytest
import skfem

from skfem_efg import Elastic, Model
from skfem_efg.assembly import Pattern
from skfem_efg.bases.discontinuity import Discontinuities
from skfem_efg.bases.efg import EFGBasis
from skfem_efg.bases.subsets import overwrite, subset, with_functions
from skfem_efg.geometry import Crack, Rectangle
from skfem_efg.model.cracks import crack_difference, unique_points
from skfem_efg.model.sieve import same_cell

MAT = Elastic(E=30e9, nu=0.2, rho=2400.0, plane="stress")


def _mesh(n=32):
    return skfem.MeshQuad.init_tensor(np.linspace(0, 1, n + 1), np.linspace(0, 0.5, n // 2 + 1))


def _efg(x):
    return (x[0] > 0.1) & (x[0] < 0.9)


def _check(model, cracks, K, m, **kw):
    """The update against a fresh build. Largest relative differences over
    this file's updates, measured 2026-12-17: the patched K 6.0e-16, the
    model's own parts 4.7e-16 (the cut part holds the cells round the tip
    too, in another order than a fresh build's: the same terms summed in
    another order), the lumped mass 8.3e-16 (docs/fracture.md); held at 1.5×."""
    K, m, cells = model.update_cracks(cracks, K, m)
    ref = Model(model.mesh, MAT, efg=_efg, cracks=cracks, **kw)
    Kr = ref.stiffness()
    scale = abs(Kr).max()
    assert abs(K - Kr).max() < 9e-16 * scale
    assert abs(model.stiffness() - Kr).max() < 7e-16 * scale  # the model's own parts
    if m is not None:
        mr = ref.mass()
        assert np.abs(m - mr).max() < 1.24e-15 * mr.max()
    assert 0 < cells.size < model.partition.cells(1).size
    return K, m, cells


@pytest.mark.parametrize("enrich", [None, "sqrt-r"])
def test_growing_edge_crack_straight_then_kinked(enrich):
    """An edge crack grows d/2 straight, then kinks twice (once through a
    node row): K and the lumped mass after each update equal the model
    built from scratch (measured ≤ 3e-16 relative)."""
    h = 1 / 32
    x0 = 0.5 + 0.3 * h
    path = [np.array([[x0, 0.0], [x0, 0.1]]),
            np.array([[x0, 0.0], [x0, 0.1 + 0.75 * h]]),
            np.array([[x0, 0.0], [x0, 0.1 + 0.75 * h], [x0 + 0.6 * h, 0.1 + 1.6 * h]]),
            np.array([[x0, 0.0], [x0, 0.1 + 0.75 * h], [x0 + 0.6 * h, 0.1 + 1.6 * h],
                      [x0 + 0.6 * h, 0.1 + 3 * h]])]
    kw = {"enrich": enrich}
    model = Model(_mesh(), MAT, efg=_efg, cracks=[Crack(path[0], tips="end", name="c")], **kw)
    K = model.stiffness()
    m = model.mass() if enrich is None else None  # √r rows can make row sums negative
    for pts in path[1:]:
        K, m, _ = _check(model, [Crack(pts, tips="end", name="c")], K, m, **kw)


def test_two_cracks_both_tips():
    """An interior crack growing at both ends next to a stationary edge
    crack: only the cells near the two moving tips are rebuilt."""
    a = Crack(np.array([[0.3, 0.0], [0.3, 0.12]]), tips="end", name="edge")
    b0 = Crack(np.array([[0.55, 0.25], [0.65, 0.25]]), tips="both", name="inner")
    b1 = Crack(np.array([[0.53, 0.26], [0.55, 0.25], [0.65, 0.25], [0.67, 0.24]]), tips="both",
               name="inner")
    model = Model(_mesh(), MAT, efg=_efg, cracks=[a, b0])
    K, m = model.stiffness(), model.mass()
    _, _, cells = _check(model, [a, b1], K, m)
    centre = model.mesh.p[:, model.mesh.t[:, cells]].mean(axis=1)
    assert np.all(centre[0] > 0.35)  # nothing near the edge crack


def test_update_without_the_model_pattern():
    """Without the model's CSR pattern (a K from elsewhere) the difference
    goes in through a sparse sum, with the same result."""
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    c1 = Crack(np.array([[0.5, 0.0], [0.5, 0.12]]), tips="end", name="c")
    model = Model(_mesh(), MAT, efg=_efg, cracks=[c0])
    K = model.stiffness()
    model.cache.pattern = None
    _check(model, [c1], K, None)


def test_update_errors():
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    model = Model(_mesh(), MAT, efg=_efg, cracks=[c0])
    with pytest.raises(ValueError, match="FE or interface"):
        model.update_cracks([Crack(np.array([[0.5, 0.0], [0.5, 0.1], [0.95, 0.1]]),
                                   tips="end", name="c")])
    assert model.cracks[0] is c0  # unchanged after the refusal
    plain = Model(_mesh(), MAT, efg=_efg)
    with pytest.raises(ValueError, match="built with cracks"):
        plain.update_cracks([c0])


def test_update_near_interface_cells():
    """A crack growing towards the interface column: the interface cells'
    EFG functions see it and are patched like the EFG cells (≤ 1e-13)."""
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    c1 = Crack(np.array([[0.5, 0.0], [0.5, 0.1], [0.2, 0.15]]), tips="end", name="c")
    model = Model(_mesh(), MAT, efg=_efg, cracks=[c0])
    K, m = model.stiffness(), model.mass()
    _, _, cells = _check(model, [c1], K, m)
    assert np.any(model.partition.kind[cells] == 2)  # interface cells were rebuilt


def test_hrz_lumping_with_fleming_enrichment():
    """Fleming's basis makes some row sums negative; cell-wise HRZ lumping
    keeps every entry positive, the total mass exact (ρ·area per component,
    to 1e-13), and it is patched by crack updates like the row sums."""
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    c1 = Crack(np.array([[0.5, 0.0], [0.5, 0.1], [0.52, 0.12]]), tips="end", name="c")
    kw = {"enrich": "fleming", "lumping": "hrz"}
    model = Model(_mesh(), MAT, efg=_efg, cracks=[c0], **kw)
    m = model.mass()
    assert m.min() > 0
    assert abs(m[0::2].sum() / (MAT.rho * 0.5) - 1) < 1e-13
    rowsum = Model(_mesh(), MAT, efg=_efg, cracks=[c0], enrich="fleming", lumping="rowsum")
    with pytest.raises(ValueError, match="not positive"):
        rowsum.mass()
    auto = Model(_mesh(), MAT, efg=_efg, cracks=[c0], enrich="fleming")  # lumping="auto"
    assert auto.options.lumping == "hrz" and np.array_equal(auto.mass(), m)
    _check(model, [c1], model.stiffness(), m, **kw)
    with pytest.raises(ValueError, match="lumping"):
        Model(_mesh(), MAT, efg=_efg, lumping="diagonal")


def test_lumping_auto_is_hrz_with_enrichment_and_rowsum_without():
    """The default lumping "auto" is "hrz" on enriched cracks and "rowsum"
    (the exact ∫ρφ_I) without; both stay selectable."""
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    plain = Model(_mesh(), MAT, efg=_efg, cracks=[c0])
    assert plain.options.efg.lumping == "auto" and plain.options.lumping == "rowsum"
    assert np.array_equal(plain.mass(), Model(_mesh(), MAT, efg=_efg, cracks=[c0],
                                              lumping="rowsum").mass())
    hrz = Model(_mesh(), MAT, efg=_efg, cracks=[c0], lumping="hrz")
    assert hrz.options.lumping == "hrz" and not np.array_equal(hrz.mass(), plain.mass())
    for enrich in ("sqrt-r", "fleming"):
        assert Model(_mesh(), MAT, efg=_efg, cracks=[c0],
                     enrich=enrich).options.lumping == "hrz"


def test_a_change_of_cells_goes_in_as_one_difference():
    """Pattern.add_change (BLAS pair integrals, one pass): the new cells
    alone give the row kernel's K, the old ones alone its negative, and a
    (new, old) pair of the same cells the difference, each to round-off."""
    c0 = Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")
    c1 = Crack(np.array([[0.5, 0.0], [0.5, 0.12]]), tips="end", name="c")
    a, b = (Model(_mesh(16), MAT, efg=_efg, cracks=[c]).efg for c in (c0, c1))
    assert np.array_equal(a.nbr, b.nbr) and not np.array_equal(a.dphi, b.dphi)
    D = np.ascontiguousarray(np.broadcast_to(MAT.D, (a.nelems, 3, 3)))
    pattern = Pattern([a.nbr], a.mesh.nvertices)

    def row_kernel(basis):
        out = np.zeros(pattern.dcols.size)
        pattern.add_stiffness(out, basis.dphi, basis.dx, basis.nbr, basis.nnb, D)
        return out

    Ka, Kb = row_kernel(a), row_kernel(b)
    scale = np.abs(Ka).max()
    for new, old, ref in (((b.dphi, b.dx), None, Kb), (None, (a.dphi, a.dx), -Ka),
                          ((b.dphi, b.dx), (a.dphi, a.dx), Kb - Ka)):
        data = np.zeros(pattern.dcols.size)
        pattern.add_change(data, a.nbr, a.nnb, D, new=new, old=old, chunk=5)
        assert np.abs(data - ref).max() < 9.9e-16 * scale  # measured 6.6e-16 (2026-12-17)


@pytest.mark.parametrize("kw", [{"criterion": "visibility"},
                                {"cavities": "slot"},
                                {"criterion": "visibility", "cavities": "slot"}])
def test_updates_with_visibility_and_a_cavity(kw):
    """Cells are rebuilt only where some weight changes (a pair test on the
    segments that differ): with the visibility criterion and next to a
    slender cavity (which cuts weights too) K and m still equal a fresh
    build after each of three advances."""
    kw = dict(kw)
    if kw.get("cavities") == "slot":
        # beside the path, 2/3 cell wide; nearer (1.5 cells from the crack)
        # the points between crack and slot see one column of nodes and
        # the MLS fit is refused there
        kw["cavities"] = [Rectangle(0.59, 0.05, 0.61, 0.2)]
    h = 1 / 32
    x0 = 0.5 + 0.3 * h
    pts = [np.array([x0, 0.0]), np.array([x0, 0.1])]
    model = Model(_mesh(), MAT, efg=_efg, cracks=[Crack(np.array(pts), tips="end", name="c")],
                  **kw)
    K, m = model.stiffness(), model.mass()
    for k in range(3):
        pts = pts + [pts[-1] + 0.7 * h * np.array([0.3 * (-1) ** k, 1.0])]
        K, m, _ = _check(model, [Crack(np.array(pts), tips="end", name="c")], K, m, **kw)


def test_changed_points_stay_near_the_growing_tip():
    """Where a grown crack differs: the new piece (and one sample before
    it), not its mouth. The samples of a polyline are no ring: the last
    (new) point once marked the first (the mouth) as a neighbour, and the
    cells round the mouth were rebuilt at every update."""
    h = 0.1
    old = [Crack(np.array([[0.5, 0.0], [0.5, 0.3]]), tips="end", name="c")]
    for pts in ([[0.5, 0.0], [0.5, 0.4]], [[0.5, 0.0], [0.5, 0.3], [0.55, 0.4]]):
        new = [Crack(np.array(pts), tips="end", name="c")]
        x = unique_points(crack_difference(old, new, 0.25 * h))
        assert x.size and x[1].min() >= 0.3 - 0.25 * h - 1e-12, x
        model = Model(_mesh(), MAT, efg=_efg, cracks=old)
        cells = model.affected_cells(model.discontinuities, Discontinuities(new))
        centres = model.mesh.p[:, model.mesh.t[:, cells]].mean(axis=1)
        reach = 2 * float(model.cloud.supp.max())
        assert centres[1].min() > 0.3 - reach - 0.25 * h


def test_recut_cells_are_overwritten_in_place():
    """Small straight advances re-cut the same cells: the cut part keeps its
    arrays (no copy of the whole part) and its cells carry the points,
    weights and functions of a fresh build's, bit for bit but for padding;
    K and m stay equal to a fresh build's."""
    h = 1 / 32
    x0 = 0.5 + 0.3 * h
    model = Model(_mesh(), MAT, efg=_efg,
                  cracks=[Crack(np.array([[x0, 0.0], [x0, 0.1]]), tips="end", name="c")])
    K, m = model.stiffness(), model.mass()
    kept = 0
    for k in range(1, 5):
        cut = model.efg_cut
        cracks = [Crack(np.array([[x0, 0.0], [x0, 0.1 + 0.1 * k * h]]), tips="end", name="c")]
        K, m, _ = _check(model, cracks, K, m)
        kept += model.efg_cut is cut
        fresh = Model(model.mesh, MAT, efg=_efg, cracks=cracks).efg_cut
        assert np.array_equal(model.efg_cut.tind, fresh.tind)
        assert all(same_cell(model.efg_cut, i, fresh, i) for i in range(fresh.nelems))
    assert kept >= 2


def test_with_functions_and_overwrite_check_their_input():
    model = Model(_mesh(16), MAT, efg=_efg,
                  cracks=[Crack(np.array([[0.5, 0.0], [0.5, 0.1]]), tips="end", name="c")])
    part = subset(model.efg, np.arange(3))
    w = int(part.nnb.max())
    same = with_functions(part, part.phi[:, :w], part.dphi[:, :, :w])
    assert np.array_equal(same.nbr, part.nbr[:, :w]) and same.Nbfun == 2 * w
    with pytest.raises(ValueError, match="do not fit"):
        with_functions(part, part.phi[:2], part.dphi[:, :2])
    with pytest.raises(ValueError, match="more than"):
        with_functions(part, part.phi[:, :w - 1], part.dphi[:, :, :w - 1])
    cut = model.efg_cut
    assert not overwrite(cut, np.arange(1), subset(cut, [1]))  # another cell
    assert not overwrite(cut, np.arange(1), part)  # the Gauss rule, not a cut rule


def test_a_failing_update_leaves_the_model_as_it_was(monkeypatch):
    """An update whose cut-cell evaluation fails (after the live cells were
    already rewritten) undoes its writes: the model's own K and cracks are
    those before it, and the next update equals a fresh build."""
    h = 1 / 32
    x0 = 0.5 + 0.3 * h
    first = [Crack(np.array([[x0, 0.0], [x0, 0.1]]), tips="end", name="c")]
    model = Model(_mesh(), MAT, efg=_efg, cracks=first)
    K, m = model.stiffness(), model.mass()
    grown = [Crack(np.array([[x0, 0.0], [x0, 0.1 + 0.75 * h]]), tips="end", name="c")]

    def fail(*a, **k):
        raise ValueError("MLS moment matrix is singular (test)")

    with monkeypatch.context() as mp:
        mp.setattr(EFGBasis, "on_cells", fail)
        with pytest.raises(ValueError, match="singular"):
            model.update_cracks(grown, K.copy(), m.copy())
    assert np.array_equal(model.cracks[0].points, first[0].points)
    assert abs(model.stiffness() - K).max() == 0.0
    assert np.array_equal(model.mass(), m)
    _check(model, grown, K, m)


def test_update_keeps_the_diffraction_power():
    """A crack update rebuilds the discontinuities with the model's λ."""
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 9), np.linspace(0, 1, 9))
    crack = Crack(np.array([[0.0, 0.5], [0.4, 0.5]]), tips="end")
    model = Model(mesh, Elastic(1.0, 0.3), efg=(None, None, None, None), cracks=[crack],
                  diffraction_power=3.0)
    grown = Crack(np.array([[0.0, 0.5], [0.4, 0.5], [0.55, 0.5]]), tips="end")
    model.update_cracks([grown])
    assert model.discontinuities.power == 3.0


def test_cells_a_tip_leaves_go_back_to_the_gauss_rule():
    """Cells round a tip get a rule of their own; when the tip moves on,
    those it leaves (uncut) return to their Gauss slot: after each advance
    the cut part and the live Gauss cells are those of a fresh build, and K
    and m equal it."""
    h = 1 / 32
    x0 = 0.5 + 0.3 * h
    pts = [np.array([x0, 0.0]), np.array([x0, 0.1 + 0.4 * h])]
    model = Model(_mesh(), MAT, efg=_efg, cracks=[Crack(np.array(pts), tips="end", name="c")])
    K, m = model.stiffness(), model.mass()
    for _ in range(3):
        pts = pts + [pts[-1] + np.array([0.0, 1.3 * h])]
        cracks = [Crack(np.array(pts), tips="end", name="c")]
        K, m, _ = _check(model, cracks, K, m)
        ref = Model(model.mesh, MAT, efg=_efg, cracks=cracks)
        assert set(model.efg_cut.tind) == set(ref.efg_cut.tind)
        assert set(model.efg.tind[model.cache.efg_live]) == set(ref.efg.tind[ref.cache.efg_live])
