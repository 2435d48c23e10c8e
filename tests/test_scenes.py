"""Scene files and the command line: built-in scenes run (small) and match
their references; bad input names the key, exits non-zero, writes
nothing."""

import csv
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import write_scene

from skfem_efg import Elastic
from skfem_efg.cli import main
from skfem_efg.scenes import builtin
from skfem_efg.scenes.schema import SceneError, validate
from skfem_efg.scenes.tomlfile import loads

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", builtin.names())
def test_builtin_scenes_round_trip(name):
    """Each built-in scene is valid and reads back from its TOML unchanged."""
    data = builtin.scene(name)
    text = builtin.toml(name)
    assert text.startswith("# skfem_efg scene")
    assert loads(text) == data
    assert validate(loads(text)) == validate(data)


def read_csv(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_sent_scene_against_tada(tmp_path, capsys):
    """The SENT scene (a/W = 0.5, 20 cells across, Fleming): K_I against
    Tada's published F(0.5) = 2.8291 (independent; the converged F* is
    0.16 % below the polynomial). README and docs/gallery.md: −0.30 %;
    measured 2026-12-24 −0.304 %, held at 1.5× that."""
    path = write_scene(tmp_path, "sent")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    (rep,) = read_csv(tmp_path / "out" / "report.csv")
    assert rep["reference_name"] == "Tada"
    assert float(rep["reference"]) == pytest.approx(np.sqrt(np.pi / 2) * 2.8291, rel=1e-5)
    assert abs(float(rep["relative_error"])) <= 1.5 * 3.04e-3
    log = capsys.readouterr().out
    # regression guard, not verification: the line docs/index.md quotes, as
    # printed on 2026-12-17 (the Tada bound above is the verification)
    assert "K_I: 3.53499 (Tada 3.54578, -0.304%)" in log
    guide = (ROOT / "docs" / "index.md").read_text()
    assert "run sent.toml                  # K_I: 3.53499 (Tada 3.54578, -0.304%)" in guide


def test_sent_scene_at_40_cells_against_tada(tmp_path, capsys):
    """docs/gallery.md: the SENT scene with 40 cells across (the guide's
    ``--set geometry.nx=40 --set geometry.ny=81``) is −0.15 % from Tada;
    measured 2026-12-24 −0.146 %, held at 1.5× that."""
    path = write_scene(tmp_path, "sent")
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--no-progress",
                 "--set", "geometry.nx=40", "--set", "geometry.ny=81"]) == 0
    (rep,) = read_csv(tmp_path / "out" / "report.csv")
    assert abs(float(rep["relative_error"])) <= 1.5 * 1.46e-3
    root = ET.parse(tmp_path / "out" / "sent.pvd").getroot()
    parts = [d.get("part") for d in root.iter("DataSet")]
    assert parts == ["0", "1"]  # the body and the crack


def test_timoshenko_scene(tmp_path):
    """The cantilever scene: reactions balance the end shear exactly
    (Σ R_y = −∫t_y = 1000, Σ R_x = 0 to round-off); the tip deflection
    is within 1.5 % of Timoshenko's (measured +1.0 %: Q4 ends, and u_x
    clamped on the wall where Timoshenko's solution lets it warp)."""
    path = write_scene(tmp_path, "timoshenko")
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "-q"]) == 0
    r = {row["name"]: row for row in read_csv(tmp_path / "out" / "reactions.csv")}
    assert float(r["pin"]["R_y"]) == pytest.approx(1000.0, rel=1e-9)
    assert abs(float(r["wall"]["R_x"])) < 1e-9 * 1000
    (rep,) = read_csv(tmp_path / "out" / "report.csv")
    assert abs(float(rep["relative_error"])) < 0.015


def test_wave_scene_small(tmp_path):
    """The wave scene on a 60×4 grid: the piston reaction equals ρ c_d v₀ A
    after the start (measured +0.013 % on 2026-12-17, held at 1.5×), the
    bar ahead of the front is at
    rest (|σ_xx| < 5 % of the plateau; measured 1.5 %), VTU files are
    time-stamped, histories and charts written."""
    path = write_scene(tmp_path, "wave_in_a_bar")
    out = tmp_path / "out"
    code = main(["run", str(path), "-o", str(out), "-q", "--set", "geometry.nx=60",
                 "--set", "geometry.ny=4", "--set", "output.vtu_every=30"])
    assert code == 0
    steel = Elastic(200e9, 0.3, 8000.0, plane="strain")
    plateau = steel.rho * steel.c_d * 1.0
    rows = read_csv(out / "reactions.csv")
    t = np.array([float(r["t"]) for r in rows])
    F = np.array([float(r["piston_x"]) for r in rows])
    assert F[t > 0.3 * t[-1]].mean() / (plateau * 0.008) == pytest.approx(1.0, abs=1.5 * 1.3e-4)
    hist = read_csv(out / "history.csv")
    assert abs(float(hist[-1]["sigma_xx[2]"])) < 0.05 * plateau
    root = ET.parse(out / "wave_in_a_bar.pvd").getroot()
    times = [float(d.get("timestep")) for d in root.iter("DataSet")]
    assert len(times) == 4 and np.all(np.diff(times) > 0)  # steps 0, 30, 60, 87
    for f in ("energy.csv", "energy.png", "reactions.png"):
        assert (out / f).stat().st_size > 0
    assert not list(out.glob(".*"))


def bad(tmp_path, capsys, edit, *extra, name="sent"):
    path = write_scene(tmp_path, name, edit)
    out = tmp_path / "out"
    code = main(["run", str(path), "-o", str(out), "-q", *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    assert not out.exists() or not list(out.iterdir())
    return err


def test_unknown_keys_and_wrong_types(tmp_path, capsys):
    def edit(d):
        d["geometry"]["nxx"] = 3
        d["materials"][0]["E"] = "stiff"
        d["loads"][1]["edge"] = "rigth"
        d["solver"]["tpye"] = "static"

    err = bad(tmp_path, capsys, edit)
    assert "4 error(s)" in err
    assert "geometry.nxx: unknown key in geometry (did you mean 'nx'?)" in err
    assert "materials[0].E: must be a number, got a string ('stiff')" in err
    assert "loads[1].edge: unknown ['rigth']; choose from ['left', 'right', 'bottom', 'top']" \
        in err
    assert "solver.tpye: unknown key in solver (did you mean 'type'?)" in err


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(growth={"criterion": "hoop"}),
     "growth.criterion: unknown key in growth"),
    (lambda d: d["materials"][0].update(nu=0.7),
     "materials[0]: Poisson's ratio nu must lie in (-1, 0.5), got 0.7"),
    (lambda d: d["geometry"].pop("nx"), "geometry.nx: is required"),
    (lambda d: d.update(materials={"E": 1.0, "nu": 0.3}),
     "materials: must be an array of tables ([[materials]]), got one table ([materials])"),
    (lambda d: d["supports"].append({"name": "top", "edge": "top", "components": "y",
                                     "kind": "velocity"}),
     "supports[2].kind: unknown key in supports[2]"),
    (lambda d: d["partition"].update(efg="none"),
     "partition.efg: cracks and cavities need EFG cells around them"),
    (lambda d: d["cracks"][0].update(points=[[0.0, 0.0], [0.5, 1.5]]),
     "partition: crack 'edge' leaves the body"),
    (lambda d: d["cracks"][0].update(points=[[0.0, 0.0], [0.5, 0.0], [0.3, 0.0]]),
     "cracks[0].points: crack 'edge' folds back on itself at vertex 1 (0.5, 0.0)"),
    (lambda d: d["partition"].update(efg={"y0": 5.0, "y1": 6.0}),
     "partition: efg: the region (None, None, 5.0, 6.0) selects no cells"),
    (lambda d: d["report"][0].update(crack="other"),
     "report[0].crack: no crack named 'other'; there are ['edge']"),
    (lambda d: (d["loads"][0].update(type="point", value=[0.0, 1.0], box={"x0": 0.9}),
                d["loads"][0].pop("edge")),
     "loads[0].point: a point load needs point = [x, y]"),
    (lambda d: d["materials"][0].update(region={"x0": 0.5}),
     "materials[0].region: selects 410 of the 820 cells: a single material covers every cell"),
    (lambda d: d["loads"][0].update(time={"type": "step", "t0": 1e-3}),
     "loads[0].time: a static solve takes constant loads"),
    (lambda d: d["loads"][0].update(box={"x0": 2.0}),
     "loads[0]: give exactly one of edge, box, point (got ['edge', 'box'])"),
    (lambda d: d["partition"].update(lumping="diagonal"),
     "partition.lumping: must be one of ['auto', 'rowsum', 'hrz'], got 'diagonal'"),
    (lambda d: d["partition"].update(fe_boxes=[{"x0": 0.4, "x1": 0.6, "y0": -0.1, "y1": 0.1}]),
     "partition.fe_boxes[0]: selects no boundary facet"),
    (lambda d: d["partition"].update(fe_boxes=[{"x0": 0.6, "x1": 0.4}]),
     "partition.fe_boxes[0]: needs x0 < x1, got 0.6 and 0.4"),
    (lambda d: d["partition"].update(fe_edges="boundary", fe_boxes=[{"y0": 1.0}]),
     "partition.fe_boxes: fe_edges = \"boundary\" takes the whole boundary already"),
    (lambda d: d["output"].update(history={"sifs": ["edge"]}),
     "output.history.sifs: applies to explicit runs"),
    (lambda d: d["output"].update(history={"sifs": ["edgy"]}),
     "output.history.sifs[0]: no crack named 'edgy'; there are ['edge']"),
    (lambda d: d["output"].update(history={"sifs": ["edge:start"]}),
     "output.history.sifs[0]: crack 'edge' has tips = 'end': no start"),
    (lambda d: d["output"].update(history={"sif_d": 0.1}),
     "output.history.sif_d: applies to output.history.sifs"),
])
def test_scene_errors_name_the_key(tmp_path, capsys, edit, message):
    assert message in bad(tmp_path, capsys, edit)


def test_check_catches_a_folding_crack(tmp_path, capsys):
    """``--check`` builds the crack polylines: a fold is refused before any build."""
    path = write_scene(tmp_path, "sent", lambda d: d["cracks"][0].update(
        points=[[0.0, 0.0], [0.5, 0.0], [0.3, 0.0]]))
    assert main(["run", str(path), "--check"]) == 2
    assert "cracks[0].points: crack 'edge' folds back" in capsys.readouterr().err


def test_explicit_scene_errors(tmp_path, capsys):
    def edit(d):
        d["solver"]["beta1"] = 1.2
        d["motions"][0]["kind"] = "velocity"
        d["output"]["history"]["reactions"] = ["piston", "anvil"]

    err = bad(tmp_path, capsys, edit, name="wave_in_a_bar")
    assert "solver.beta1: must lie in [0.5, 1), got 1.2" in err
    assert "output.history.reactions[1]: no support or motion named 'anvil'" in err


def test_toml_syntax_error_and_missing_file(tmp_path, capsys):
    p = tmp_path / "x.toml"
    p.write_text("[geometry\nnx = 3\n")
    assert main(["run", str(p)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "none.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    path = write_scene(tmp_path, "sent")
    assert main(["run", str(path), "-o", str(blocker / "out")]) == 2
    err = capsys.readouterr().err
    assert "cannot write to the output folder" in err and "Traceback" not in err


def test_render_without_pyvista(tmp_path):
    """A scene asking for a render without pyvista: exit 2 with the install
    hint, before any work, nothing written."""
    path = write_scene(tmp_path, "sent", lambda d: d["output"].update(
        render=[{"component": "sigma_yy"}]))
    code = ("import sys; sys.modules['pyvista'] = None\n"
            "from skfem_efg.cli import main\n"
            f"sys.exit(main(['run', r'{path}', '-o', r'{tmp_path / 'out'}']))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 2
    assert 'pip install "skfem_efg[viz]"' in out.stderr and "Traceback" not in out.stderr
    assert not list((tmp_path / "out").iterdir())


def test_scenes_command(tmp_path, capsys):
    assert main(["scenes"]) == 0
    listing = capsys.readouterr().out
    assert all(n in listing for n in builtin.names())
    target = tmp_path / "w.toml"
    assert main(["scenes", "timoshenko", "-o", str(target)]) == 0
    assert loads(target.read_text()) == builtin.scene("timoshenko")
    assert main(["scenes", "timoshenko", "-o", str(target)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["scenes", "timoshenko", "-o", str(target), "--force"]) == 0
    assert main(["scenes", "nosuch"]) == 2
    assert "there are" in capsys.readouterr().err
    assert main(["run", str(target), "--check"]) == 0
    assert "valid scene 'timoshenko' (static)" in capsys.readouterr().out


def test_python_m_and_overrides(tmp_path):
    out = subprocess.run([sys.executable, "-m", "skfem_efg", "--version"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("skfem_efg ")
    from skfem_efg.scenes.overrides import UserError, apply_override

    d = builtin.scene("sent")
    apply_override(d, "geometry.nx = 10")
    apply_override(d, "loads[1].value=[0, -2.5]")
    apply_override(d, "output.folder=elsewhere")
    assert d["geometry"]["nx"] == 10 and d["loads"][1]["value"] == [0, -2.5]
    assert d["output"]["folder"] == "elsewhere"
    with pytest.raises(UserError, match=r"loads has 2 entries, no \[5\]"):
        apply_override(d, "loads[5].value=1")


def test_schema_error_lists_everything():
    with pytest.raises(SceneError) as info:
        validate({"geometry": {"x": [1.0, 0.0], "y": [0, 1], "nx": 0, "ny": 2}})
    keys = [k for k, _ in info.value.errors]
    assert "geometry.nx" in keys and "materials" in keys


def test_custom_scene_features(tmp_path):
    """Graded grid, two materials (one the rest), pressure on a box, a
    parabolic traction, a point support: the reactions balance the loads
    exactly (p·L·t + the shear's mean × height), the grading and the
    materials are as asked."""
    import meshio

    from skfem_efg.scenes.run import run_scene

    scene = validate({
        "scene": {"name": "plate"},
        "geometry": {"x": [0.0, 2.0], "y": [0.0, 1.0], "nx": 12, "ny": 6, "x_ratio": 3.0},
        "materials": [{"E": 2e9, "nu": 0.25, "thickness": 0.1},
                      {"E": 1e9, "nu": 0.25, "thickness": 0.1,
                       "region": {"x0": 1.0}}],
        "loads": [{"name": "p", "type": "pressure", "box": {"y0": 0.999}, "value": 3e5},
                  {"name": "shear", "edge": "right", "value": [0.0, 2e5],
                   "profile": "parabolic"}],
        "supports": [{"name": "base", "edge": "bottom", "components": "y"},
                     {"name": "pin", "point": [0.0, 0.0], "components": "x"}],
        "output": {"history": {"reactions": ["base", "pin"]}},
    })
    res = run_scene(scene, folder=tmp_path, echo=None)
    r = {row["name"]: row for row in read_csv(tmp_path / "reactions.csv")}
    # pressure 3e5 on the top (2 m × 0.1 m) pushes down, the shear 2e5 (mean)
    # on the right (1 m × 0.1 m) pulls up: the base carries the difference
    assert float(r["base"]["R_y"]) == pytest.approx(3e5 * 0.2 - 2e5 * 0.1, rel=1e-10)
    assert abs(float(r["pin"]["R_x"])) < 1e-6
    m = meshio.read(tmp_path / "plate.vtu")
    xs = np.unique(np.round(m.points[:, 0], 12))
    w = np.diff(xs)
    assert w[-1] / w[0] == pytest.approx(3.0, rel=1e-9)
    cx = m.points[m.cells_dict["quad"], 0].mean(axis=1)
    assert np.array_equal(m.cell_data["material"][0], (cx > 1.0).astype(int))
    assert res.model.materials[1].E == 1e9


def test_explicit_scene_with_render_frames(tmp_path):
    """An explicit scene asking for frames every 40 steps and a final render:
    PNG files of the requested size (frames at steps 0, 40, 80 and the
    last)."""
    import matplotlib.image as mpimg
    import pyvista  # noqa: F401  (in the test extra: a missing pyvista fails, not skips)

    path = write_scene(tmp_path, "wave_in_a_bar", lambda d: d["output"].update(
        vtu=False, history={}, render=[{"component": "sigma_xx", "every": 40, "width": 320,
                                        "height": 80, "scale": 0.0, "range": [-5e7, 0.0],
                                        "file": "bar.png"}]))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "-q", "--set", "geometry.nx=40",
                 "--set", "geometry.ny=4"]) == 0
    frames = sorted(out.glob("bar_*.png"))
    assert [f.name for f in frames] == [f"bar_{k:04d}.png" for k in range(4)]
    for f in [*frames, out / "bar.png"]:
        assert mpimg.imread(f).shape[:2] == (80, 320)


def test_time_step_above_the_limit(tmp_path, capsys):
    err = bad(tmp_path, capsys, lambda d: d["solver"].update(dt=1e-6), "--set",
              "geometry.nx=20", "--set", "geometry.ny=2", name="wave_in_a_bar")
    assert "solver.dt: time step 1e-06 s exceeds the stability limit" in err
    assert "force=True" not in err


def _growing(d):
    """The SENT scene as an explicit run with crack growth."""
    d["partition"].pop("enrich", None)  # Fleming's basis is unstable at kinks (docs/index.md)
    d["solver"] = {"type": "explicit", "t_end": 2.5, "beta1": 0.99}
    for ld in d["loads"]:
        ld["time"] = {"type": "step"}
    d.pop("report", None)
    d["output"]["vtu_every"] = 50
    d["growth"] = {"K_Ic": 0.5, "speed": 0.2, "n_c": 10, "L_n": 20, "d": 0.1, "sif_every": 10}


def _small_growing(enrich):
    """An edit: the growing SENT scene at 10 × 21 cells with ``enrich``, no VTU or plots."""
    def edit(d):
        _growing(d)
        d["partition"]["enrich"] = enrich
        d["geometry"].update(nx=10, ny=21)
        d["output"].update(vtu=False, plots=False)

    return edit


def test_growth_table_grows_the_crack(tmp_path, capsys):
    """A [growth] table: the edge crack of the SENT scene grows under a
    tension step; sif.csv, cracks.csv, their charts and a VTU series whose
    last crack file holds the longer crack are written."""
    import meshio

    path = write_scene(tmp_path, "sent", _growing)
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out)]) == 0
    log = capsys.readouterr().out
    assert "crack edge (end tip): grew" in log
    rows = (out / "cracks.csv").read_text().splitlines()[1:]
    tip_x = max(float(r.split(",")[2]) for r in rows)
    assert tip_x > 0.55  # from 0.5
    assert (out / "sif.csv").read_text().count("\n") > 5
    for png in ("sif.png", "speed.png", "cracks.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    last = sorted(out.glob("*crack*.vtu"))[-1]
    assert meshio.read(last).points[:, 0].max() > 0.55


@pytest.mark.parametrize("edit, message", [
    (lambda d: (_growing(d), d["growth"].pop("K_Ic")), "growth.K_Ic: is required"),
    (lambda d: (_growing(d), d["growth"].update(L_n=15)), "growth.L_n: must be a multiple of n_c"),
    (lambda d: (_growing(d), d["growth"].update(speed="fast")), "growth.speed: must be a "
                                                                 "positive speed"),
    (lambda d: (_growing(d), d.update(solver={"type": "static"})), "growth: crack growth needs "
                                                                    "an explicit run"),
    (lambda d: (_growing(d), d["growth"].update(speed=10.0)), "growth: crack speed 10"),
    (lambda d: (_growing(d), d["output"].update(history={"sifs": ["edge"]})),
     "output.history.sifs: with [growth] the SIFs of every tip are recorded already"),
])
def test_growth_table_errors(tmp_path, capsys, edit, message):
    assert message in bad(tmp_path, capsys, edit)


def _fleming_rowsum(d):
    """The SENT scene, explicit, with Fleming's basis and row-sum lumping."""
    d["solver"] = {"type": "explicit", "t_end": 0.5, "beta1": 0.99}
    d.pop("report", None)
    d["partition"]["lumping"] = "rowsum"


def test_non_positive_row_sum_masses_name_the_lumping_key(tmp_path, capsys, monkeypatch):
    """Row sums of enriched functions can be non-positive (the Fleming
    basis with its branch cut off a kinked crack made 10 of them so; here
    forced): the error names partition.lumping before the run (the default
    "auto" is "hrz" there, whose masses stay positive)."""
    from skfem_efg import Model

    mass = Model.mass

    def negative(self, lumped=True):
        m = mass(self, lumped)
        if lumped:
            m = m.copy()
            m[np.argmax(m)] = -1.0
        return m

    monkeypatch.setattr(Model, "mass", negative)
    err = bad(tmp_path, capsys, _fleming_rowsum)
    assert "partition.lumping:" in err and "lumped mass" in err
    assert 'lumping = "hrz"' in err


def test_row_sum_masses_gone_non_positive_after_a_crack_update_are_a_run_failure(
        tmp_path, capsys, monkeypatch):
    """With row sums chosen, a crack update that makes a Fleming mass
    non-positive (here forced) fails the run (exit 1, not an input error),
    naming partition.lumping."""
    from skfem_efg.solvers.errors import LumpedMassError
    from skfem_efg.solvers.explicit import Explicit

    def update(self, *args, **kwargs):
        raise LumpedMassError(np.array([7]), np.array([-0.1]))

    monkeypatch.setattr(Explicit, "update_matrices", update)

    def edit(d):
        _fleming_rowsum(d)
        _growing(d)
        d["partition"].update(enrich="fleming", lumping="rowsum")
        d["geometry"].update(nx=10, ny=21)
        d["output"].update(vtu=False, plots=False)

    path = write_scene(tmp_path, "sent", edit)
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "the run failed" in err and "Traceback" not in err
    assert "partition.lumping: after a crack update: lumped mass must be positive" in err


def test_enriched_growth_runs_with_the_default_lumping(tmp_path, capsys):
    """√r enrichment with the default lumping ("auto" = "hrz"): the crack
    grows and the run ends."""
    edit = _small_growing("sqrt")
    path = write_scene(tmp_path, "sent", edit)
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 0
    assert "crack edge (end tip): grew 0.32" in capsys.readouterr().out


def test_fleming_growth_runs_past_the_kinks(tmp_path, capsys):
    """Fleming's θ follows the kinked crack (its branch cut is the crack):
    the growing SENT scene with enrich = "fleming" runs to its end (it
    blew up at step 83 while the branch cut lay along the last segment)."""
    edit = _small_growing("fleming")
    path = write_scene(tmp_path, "sent", edit)
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 0
    assert "the run failed" not in capsys.readouterr().err
    with open(tmp_path / "out" / "cracks.csv") as fh:
        tip = [row for row in csv.DictReader(fh)]
    assert len(tip) >= 4  # kinked twice: the mouth, the notch tip and two new vertices
    assert float(tip[-1]["x"]) > 0.65  # measured 0.693 (from 0.5)


def test_a_blow_up_of_fleming_growth_names_the_enrich_key(tmp_path, capsys, monkeypatch):
    """A blow-up of a growing scene with Fleming's basis (exit 1) names
    partition.enrich, solver.dt_factor and the bases that grow."""
    from skfem_efg.solvers.errors import BlowUpError
    from skfem_efg.solvers.explicit import Explicit

    edit = _small_growing("fleming")
    def blow_up(self, *args, **kwargs):
        raise BlowUpError("energy 1e77 exceeds 1e35", 83, 2.5, None)

    monkeypatch.setattr(Explicit, "run", blow_up)
    path = write_scene(tmp_path, "sent", edit)
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "the run failed: energy" in err
    assert 'partition.enrich = "fleming": the step is kept' in err
    assert 'grow cracks with enrich = "sqrt" or "none"' in err


def test_a_zero_reference_reports_the_difference(tmp_path, capsys):
    """A [[report]] with reference = 0: no relative error, the difference is
    printed and written (a format error after the solve before)."""
    path = write_scene(tmp_path, "sent", lambda d: d["report"][0].update(reference=0.0))
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 0
    assert "K_I: 3.53499 (Tada 0, difference +3.53499)" in capsys.readouterr().out
    rows = list(csv.DictReader(open(tmp_path / "out" / "report.csv")))
    assert float(rows[0]["reference"]) == 0.0 and rows[0]["relative_error"] == ""
