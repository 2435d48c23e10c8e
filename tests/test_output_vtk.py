"""VTU/PVD output: fields evaluated from the approximations, read back with
meshio and pyvista; recorder series, changing cracks, checkpoints, bad
input."""

import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest
from conftest import grid

from skfem_efg import Elastic, Explicit, Model, Support
from skfem_efg.files import OutputFolderError
from skfem_efg.output.vtk import NodalFields, VTKSeries, write_state

MAT = Elastic(2.0, 0.25, 3.0, plane="strain")
SOFT = Elastic(1.0, 0.25, 3.0, plane="strain")
EPS = np.array([2e-3, 3e-3, -0.5e-3])  # ε_xx, ε_yy, γ_xy of the linear field


def linear(x):
    return np.array([1e-3 + 2e-3 * x[0] - 1e-3 * x[1], -2e-3 + 0.5e-3 * x[0] + 3e-3 * x[1]])


def pvd_entries(path):
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), int(d.get("part")), d.get("file"))
            for d in root.find("Collection").findall("DataSet")]


@pytest.fixture(scope="module")
def hybrid():
    m = grid(12, 6, L=3.0, H=1.5)
    model = Model(m, [(MAT, (None, 2.0, None, None)), (SOFT, (2.0, None, None, None))],
                  efg=(1.0, 2.0, None, None))
    return model


def test_linear_field_exact_in_every_region(hybrid, tmp_path):
    """DOFs = a linear field at every node: FE, EFG (linear consistency of
    MLS) and interface cells reproduce it, so the written u is the field and
    σ = D ε exactly (measured: u to 1.7e-18, σ to 6e-16 relative)."""
    model = hybrid
    u = linear(model.mesh.p).T.ravel()
    pvd = write_state(tmp_path / "patch.pvd", model, u)
    assert pvd_entries(pvd) == [(0.0, 0, "patch.vtu")]
    m = meshio.read(tmp_path / "patch.vtu")
    x = m.points[:, :2].T
    assert abs(m.points[:, 2]).max() == 0
    assert abs(m.point_data["u"][:, :2].T - linear(x)).max() < 1e-15
    assert set(m.point_data) == {"u", "sigma_xx", "sigma_yy", "sigma_xy", "von_mises"}
    region = m.cell_data["region"][0]
    material = m.cell_data["material"][0]
    assert set(np.unique(region)) == {0, 1, 2}
    assert np.array_equal(region, model.partition.kind)
    assert np.array_equal(material, model.cell_material)
    # σ at vertices whose cells are all of one material
    t = m.cells_dict["quad"]
    mats = np.full((len(x[0]), 2), -1)
    for k in range(4):
        mats[t[:, k], 0] = np.maximum(mats[t[:, k], 0], material)
        mats[t[:, k], 1] = np.where(mats[t[:, k], 1] < 0, material,
                                    np.minimum(mats[t[:, k], 1], material))
    for k, mat in enumerate((MAT, SOFT)):
        sel = (mats[:, 0] == k) & (mats[:, 1] == k)
        s = mat.D @ EPS
        for c, key in enumerate(("sigma_xx", "sigma_yy", "sigma_xy")):
            assert abs(m.point_data[key][sel] - s[c]).max() < 1e-13 * abs(s).max()
        szz = mat.nu * (s[0] + s[1])
        vm = np.sqrt(0.5 * ((s[0] - s[1]) ** 2 + (s[1] - szz) ** 2 + (szz - s[0]) ** 2)
                     + 3 * s[2] ** 2)
        assert m.point_data["von_mises"][sel] == pytest.approx(vm, rel=1e-12)


def test_nodal_values_not_raw_parameters(hybrid, tmp_path):
    """A quadratic field: at EFG nodes the written u is the MLS value
    (= Model.nodal_values), which differs from the nodal parameter; at FE
    nodes both agree; σ equals Model.stress at nodes inside EFG cells."""
    model = hybrid
    p = model.mesh.p
    u = np.array([p[0] ** 2, p[0] * p[1]]).T.ravel() * 1e-3
    write_state(tmp_path / "q", model, u)
    m = meshio.read(tmp_path / "q.vtu")
    nv = model.nodal_values(u)
    assert abs(m.point_data["u"][:, :2].T - nv).max() < 1e-15
    efg = ~model.partition.fe_node
    raw = u.reshape(-1, 2).T
    assert abs(nv[:, efg] - raw[:, efg]).max() > 1e-5
    assert np.array_equal(nv[:, ~efg], raw[:, ~efg])
    inner = np.nonzero((p[0] > 1.3) & (p[0] < 1.7))[0]  # vertices of EFG cells only
    s = model.stress(u, p[:, inner])
    assert abs(m.point_data["sigma_xx"][inner] - s[0]).max() < 1e-12 * abs(s).max()


def test_read_back_with_pyvista(hybrid, tmp_path):
    """pyvista reads the VTU and the PVD (a multiblock with the body)."""
    import pyvista as pv  # in the test extra: a missing pyvista fails, not skips
    model = hybrid
    u = linear(model.mesh.p).T.ravel()
    write_state(tmp_path / "s.pvd", model, u, time=2.5)
    grid_ = pv.read(tmp_path / "s.vtu")
    assert grid_.n_cells == model.mesh.nelements and grid_.n_points == model.mesh.nvertices
    assert np.allclose(grid_.point_data["u"][:, :2].T, linear(grid_.points[:, :2].T),
                       atol=1e-15)
    reader = pv.get_reader(tmp_path / "s.pvd")
    assert reader.time_values == [2.5]
    block = reader.read()
    assert block[0].n_cells == model.mesh.nelements
    assert set(np.unique(block[0].cell_data["region"])) == {0, 1, 2}


def small_run(tmp_path, cracks=None, steps=12, checkpoint=None, every=4):
    m = grid(8, 2, L=2.0, H=0.5)
    model = Model(m, MAT)
    left = model.dofs(nodes=lambda x: np.isclose(x[0], 0))
    solver = Explicit.from_model(model, motions=[Support(left, "left")])
    u0 = np.zeros(model.N)
    u0[0::2] = 1e-3 * m.p[0]
    rec = VTKSeries(model, tmp_path / "run", every=every, name="bar", cracks=cracks)
    res = solver.run(steps=steps, state=solver.initial_state(u0), recorders=[rec],
                     checkpoint=checkpoint, checkpoint_every=5)
    return model, solver, rec, res


def test_series_with_growing_cracks(tmp_path):
    """The writer takes the crack list at every write (a callable here): the
    crack files follow it; PVD time stamps rise; u matches the state."""
    from skfem_efg.geometry import Crack

    path = [[0.5, 0.0], [0.5, 0.1]]

    def cracks():
        path.append([0.5, path[-1][1] + 0.05])
        return [Crack(np.array(path), tips="end", name="grows")]

    model, solver, rec, res = small_run(tmp_path, cracks=cracks)
    entries = pvd_entries(rec.pvd)
    body = [e for e in entries if e[1] == 0]
    crk = [e for e in entries if e[1] == 1]
    assert len(body) == len(crk) == 4  # steps 0, 4, 8, 12
    times = [e[0] for e in body]
    assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(res.state.t)
    assert [e[0] for e in crk] == times
    npts = [len(meshio.read(tmp_path / "run" / f).points) for _, _, f in crk]
    assert npts == [3, 4, 5, 6]
    last = meshio.read(tmp_path / "run" / crk[-1][2])
    assert last.cells_dict["line"].shape == (5, 2)
    assert last.point_data["tip"].tolist() == [0, 0, 0, 0, 0, 1]
    b = meshio.read(tmp_path / "run" / body[-1][2])
    assert abs(b.point_data["u"][:, :2].T - model.nodal_values(res.state.u)).max() == 0
    assert abs(b.point_data["v"][:, :2].T - model.nodal_values(res.state.v)).max() == 0
    assert abs(b.point_data["a"][:, :2].T - model.nodal_values(res.state.a)).max() == 0
    assert np.array_equal(res.histories["vtk bar"]["step"], [0, 4, 8, 12])
    assert not list((tmp_path / "run").glob(".*"))


def test_series_resumes_from_checkpoint(tmp_path):
    """A run stopped at step 6 and resumed to 12 writes the same PVD as an
    uninterrupted run."""
    ck = tmp_path / "ck.npz"
    small_run(tmp_path / "a", steps=6, checkpoint=ck, every=2)
    small_run(tmp_path / "a", steps=12, checkpoint=ck, every=2)
    small_run(tmp_path / "b", steps=12, every=2)
    a = pvd_entries(tmp_path / "a" / "run" / "bar.pvd")
    b = pvd_entries(tmp_path / "b" / "run" / "bar.pvd")
    assert len(a) == 7 and a == b
    ua = meshio.read(tmp_path / "a" / "run" / a[-1][2]).point_data["u"]
    ub = meshio.read(tmp_path / "b" / "run" / b[-1][2]).point_data["u"]
    assert np.array_equal(ua, ub)


def test_cavity_and_crack_files(tmp_path):
    """A plate with a hole and a crack: cells with a vertex in the hole are
    left out, the hole outline and the crack polyline have their own parts."""
    from skfem_efg.geometry import Circle, Crack

    m = grid(10, 10, L=1.0, H=1.0)
    hole = Circle(0.6, 0.5, 0.1)
    crack = Crack(np.array([[0.0, 0.45], [0.35, 0.45]]), tips="end")
    model = Model(m, MAT, efg=(None, 0.85, 0.25, 0.75), cracks=[crack], cavities=[hole])
    u = linear(m.p).T.ravel()
    nf = NodalFields(model)
    inside = hole.contains(m.p)
    assert not inside[nf.vertices].any() and inside.any()
    pvd = write_state(tmp_path / "hole.pvd", model, u)
    assert [e[1:] for e in pvd_entries(pvd)] == [(0, "hole.vtu"), (1, "hole_cracks.vtu"),
                                                (2, "hole_cavities.vtu")]
    body = meshio.read(tmp_path / "hole.vtu")
    assert len(body.cells_dict["quad"]) == nf.cells.size < m.nelements
    cav = meshio.read(tmp_path / "hole_cavities.vtu")
    r = np.hypot(cav.points[:, 0] - 0.6, cav.points[:, 1] - 0.5)
    assert r == pytest.approx(0.1, rel=1e-12)
    assert len(cav.cells_dict["line"]) == len(cav.points)  # a closed loop
    crk = meshio.read(tmp_path / "hole_cracks.vtu")
    assert np.array_equal(crk.points[:, :2], crack.points)


def test_bad_output_folder_and_no_partial_files(hybrid, tmp_path):
    model = hybrid
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OutputFolderError, match="cannot write to the output folder"):
        write_state(blocker / "sub" / "s.pvd", model, np.zeros(model.N))
    with pytest.raises(OutputFolderError, match="file"):
        VTKSeries(model, blocker, every=1)
    bad = np.zeros(model.N)
    bad[7] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        write_state(tmp_path / "nan.pvd", model, bad)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
    with pytest.raises(ValueError, match="shape"):
        write_state(tmp_path / "w.pvd", model, np.zeros(3))


def test_pure_fe_output_does_not_load_numba(tmp_path):
    """Writing a pure-FE state (VTU, PVD) and a chart loads no MLS code."""
    import subprocess
    import sys

    code = ("import sys, numpy as np, skfem\n"
            "from skfem_efg import Elastic, Model\n"
            "from skfem_efg.output.vtk import write_state\n"
            "from skfem_efg.output import plots\n"
            "m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 1, 3))\n"
            "model = Model(m, Elastic(1.0, 0.3))\n"
            f"write_state(r'{tmp_path / 's.pvd'}', model, np.ones(model.N))\n"
            f"plots.crack_paths(model, path=r'{tmp_path / 'c.png'}')\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "s.vtu").exists() and (tmp_path / "c.png").exists()


def test_series_follows_a_replaced_model(tmp_path):
    """With a model factory, a model replaced during the run (as a growth
    driver may do) is the one written: here its material is twice as
    stiff, so σ doubles for the same u."""
    m = grid(8, 2, L=2.0, H=0.5)
    models = [Model(m, MAT)]
    stiff = Model(m, Elastic(2 * MAT.E, MAT.nu, MAT.rho, plane="strain"))
    left = models[0].dofs(nodes=lambda x: np.isclose(x[0], 0))
    solver = Explicit.from_model(models[0], motions=[Support(left, "left")])
    u0 = np.zeros(models[0].N)
    u0[0::2] = 1e-3 * m.p[0]
    rec = VTKSeries(lambda: models[-1], tmp_path, every=5, name="swap")

    class Swap:  # a driver that replaces the model after step 5
        name, every = "swap", 1

        def start(self, solver): pass
        def data(self): return {}
        def get_state(self): return {}
        def set_state(self, state): pass

        def after_step(self, solver, st):
            if st.step == 6:
                models.append(stiff)

    res = solver.run(steps=10, state=solver.initial_state(u0), recorders=[rec],
                     driver=Swap())
    files = [f for _, part, f in pvd_entries(rec.pvd) if part == 0]
    last = meshio.read(tmp_path / files[-1])
    s_soft = NodalFields(models[0]).stress(res.state.u)[0]
    assert np.allclose(last.point_data["sigma_xx"], 2 * s_soft[0], rtol=1e-12, atol=0)
