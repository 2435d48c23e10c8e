"""Resources known before a build: memory, points in the body, step count,
output volume, render size; and what a failed run leaves behind
(docs/robustness.md, the scene-file table)."""

import math
import warnings

import numpy as np
import pytest
import skfem
from conftest import write_scene

from skfem_efg import Elastic, Model
from skfem_efg.cli import main
from skfem_efg.files import write_atomically
from skfem_efg.model import resources
from skfem_efg.model.resources import ResourceError, estimate
from skfem_efg.output import render
from skfem_efg.scenes import builtin, limits
from skfem_efg.scenes.run import FAILED, run_scene
from skfem_efg.scenes.schema import MAX_RENDER_SIDE, validate


def refused(tmp_path, capsys, edit, *extra, name="sent"):
    """--check and a run both exit 2 without a traceback, the run writing nothing."""
    path = write_scene(tmp_path, name, edit)
    assert main(["run", str(path), "--check", *extra]) == 2
    err = capsys.readouterr().err
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "-q", *extra]) == 2
    assert capsys.readouterr().err == err
    assert "Traceback" not in err
    assert not out.exists() or not list(out.iterdir())
    return err


@pytest.mark.parametrize("n", [100_000, 3000])
def test_a_grid_too_big_for_the_memory_is_refused_by_check(tmp_path, capsys, n):
    err = refused(tmp_path, capsys, lambda d: d["geometry"].update(nx=n, ny=n))
    assert "geometry.nx, geometry.ny: the model needs about" in err
    assert " TB (" in err and "GB available; use a coarser grid" in err


def test_a_grid_with_10_billion_cells_per_side(tmp_path, capsys):
    err = refused(tmp_path, capsys, lambda d: d["geometry"].update(nx=10**10))
    assert "geometry.nx: 10000000000 cells along one side are more than 1e+07: the model " \
           "cannot fit in memory" in err


def test_a_graded_grid_too_big_names_its_keys(tmp_path, capsys):
    def edit(d):
        g = d["geometry"]
        d["geometry"] = {"x_nodes": np.linspace(*g["x"], 3001).tolist(),
                         "y_nodes": np.linspace(*g["y"], 3001).tolist()}

    err = refused(tmp_path, capsys, edit)
    assert "geometry.x_nodes, geometry.y_nodes: the model needs about" in err


def test_render_larger_than_the_limit(tmp_path, capsys):
    err = refused(tmp_path, capsys, lambda d: d["output"].update(
        render=[{"width": 60000, "height": 60000}]))
    assert "output.render[0].width: must be at most 8192, got 60000" in err
    assert "output.render[0].height: must be at most 8192, got 60000" in err
    assert MAX_RENDER_SIDE == render.MAX_SIDE


def test_render_api_refuses_a_huge_window():
    import pyvista  # noqa: F401  (in the test extra: a missing pyvista fails, not skips)
    m = Model(skfem.MeshQuad.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 3)),
              Elastic(1.0, 0.3))
    with pytest.raises(ValueError, match="window_size must be at most 8192×8192 pixels"):
        render.render("x.png", m, np.zeros(m.N), window_size=(60000, 60000))


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["report"][0].update(type="displacement", point=[2.0, 0.5]),
     "report[0].point: [2.0, 0.5] lies outside the body [0, 1] × [-1, 1]"),
    (lambda d: d["output"].update(history={"points": [[0.5, 0.5], [0.5, -3.0]]}),
     "output.history.points[1]: [0.5, -3.0] lies outside the body [0, 1] × [-1, 1]"),
    (lambda d: d["loads"].append({"type": "point", "point": [1.5, 0.0], "value": [0.0, 1.0]}),
     "loads[2].point: [1.5, 0.0] lies outside the body [0, 1] × [-1, 1]"),
    (lambda d: d["report"][0].update(d=0.9),
     "report[0].d: the J-domain of half side 0.9 around the end tip [0.5, 0.0] leaves the "
     "body [0, 1] × [-1, 1]; use a smaller d"),
])
def test_points_outside_the_body_are_refused_by_check(tmp_path, capsys, edit, message):
    assert message in refused(tmp_path, capsys, edit)


def test_t_end_far_too_long_is_refused_before_running(tmp_path, capsys):
    err = refused(tmp_path, capsys, lambda d: d["solver"].update(t_end=1e3),
                  name="wave_in_a_bar")
    assert "solver.t_end: t_end = 1000 s takes 1.61e+09 steps at least, above " \
           "solver.max_steps = 1e+08: shorten t_end or raise max_steps" in err
    err = refused(tmp_path, capsys, lambda d: d["solver"].update(t_end=1e3, dt=1e-8),
                  name="wave_in_a_bar")
    assert "solver.t_end: t_end = 1000 s takes 1e+11 steps, above" in err


def test_the_exact_step_count_is_checked_after_the_time_step(tmp_path, capsys):
    """The lower bound of --check lets 87 steps through; max_steps = 50
    refuses them once the stable step is known, before any file."""
    path = write_scene(tmp_path, "wave_in_a_bar", lambda d: d["solver"].update(max_steps=50))
    out = tmp_path / "out2"
    code = main(["run", str(path), "-o", str(out), "-q", "--set", "geometry.nx=60",
                 "--set", "geometry.ny=4"])
    err = capsys.readouterr().err
    assert code == 2
    assert "solver.t_end: t_end = 2.06854e-05 s takes 87 steps (dt = " in err
    assert "above solver.max_steps = 50" in err
    assert not list(out.iterdir())


def test_check_reports_memory_steps_and_output(tmp_path, capsys):
    path = write_scene(tmp_path, "wave_in_a_bar")
    assert main(["run", str(path), "--check"]) == 0
    out = capsys.readouterr().out
    assert "memory: about" in out and "DOFs)" in out
    assert "explicit run: at least" in out and "steps, output about" in out


def test_a_long_run_is_announced_with_a_warning(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "STEPS_WARN", 10)
    monkeypatch.setattr(limits, "OUTPUT_WARN", 1e3)
    data = builtin.scene("wave_in_a_bar")
    data["geometry"].update(nx=60, ny=4)
    data["output"].update(vtu_every=1000, plots=False)
    lines = []
    with pytest.warns(UserWarning, match=r"a long run: 87 steps, about .* GB of output"):
        run_scene(validate(data), folder=tmp_path / "out", echo=lines.append)
    assert any("87 steps" in s and "ETA about" in s and "output about" in s for s in lines)


def test_estimate_against_measured_peaks():
    """The constants reproduce the measured peak-RSS increments of
    docs/robustness.md (table robustness-resources, measured 2026-12-17 in
    fresh processes; static: build + stiffness + direct solve; solve=False:
    build + stiffness, MB from the table's estimate / ratio) within the
    factor 1.5 the page states (measured ratios 0.69 … 1.19)."""
    measured = [  # nodes, FE cells, EFG cells, efg_gauss, dmax, solve, measured MB
        (10251, 10000, 0, 4, 3.5, True, 89), (40501, 40000, 0, 4, 3.5, True, 409),
        (160401, 160000, 0, 4, 3.5, True, 1835), (90601, 90000, 0, 4, 3.5, True, 1033),
        (2425, 1536, 768, 4, 3.5, True, 73), (9457, 6144, 3072, 4, 3.5, True, 354),
        (37249, 24576, 12288, 4, 3.5, True, 1914), (9457, 6144, 3072, 6, 3.5, True, 456),
        (637, 0, 576, 4, 3.5, True, 41),
        (2425, 0, 2304, 4, 3.5, True, 179), (9457, 0, 9216, 4, 3.5, True, 1505),
        (2425, 0, 2304, 2, 3.5, True, 134), (2425, 0, 2304, 4, 2.0, True, 85),
        (40501, 40000, 0, 4, 3.5, False, 179), (9457, 6144, 3072, 4, 3.5, False, 145),
        (2425, 0, 2304, 4, 3.5, False, 97), (9457, 0, 9216, 4, 3.5, False, 394),
    ]
    for nodes, fe, efg, g, dmax, solve, mb in measured:
        est = estimate(nodes, fe, efg, g, dmax, solve=solve)
        assert 1 / 1.5 < est.bytes / (mb * 1e6) < 1.5, (nodes, fe, efg, g, dmax, solve)
        assert est.dofs == 2 * nodes


def test_model_refuses_before_allocating(monkeypatch):
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 41), np.linspace(0, 1, 41))
    monkeypatch.setattr(resources, "available_memory", lambda: 10**6)
    with pytest.raises(ResourceError, match=r"Model: the model needs about .* MB \(720 FE, "
                                            r"880 EFG/interface cells, 3362 DOFs\) and the "
                                            r"machine has 1 MB available; pass "
                                            r"check_memory=False"):
        Model(mesh, Elastic(1.0, 0.3), efg=(0.25, 0.75, None, None))
    m = Model(mesh, Elastic(1.0, 0.3), check_memory=False)
    assert m.N == 3362


def test_available_memory_reads_the_machine():
    free = resources.available_memory()
    assert free is None or free > 0
    assert math.isfinite(estimate(10, 9).bytes)


def test_a_run_failing_after_writing_marks_its_folder(tmp_path, capsys, monkeypatch):
    """A failure after files were written leaves FAILED.txt naming the error
    and those files; the next complete run removes it."""
    path = write_scene(tmp_path, "sent")
    out = tmp_path / "out"
    from skfem_efg.scenes import run as run_module

    def fail(*args, **kw):
        raise RuntimeError("disk full")

    monkeypatch.setattr(run_module, "write_csv", fail)
    assert main(["run", str(path), "-o", str(out), "-q"]) == 1
    assert "the run failed: disk full" in capsys.readouterr().err
    text = (out / FAILED).read_text()
    assert text.startswith("this run failed: RuntimeError: disk full")
    assert "  sent.pvd\n" in text and "  sent.vtu\n" in text
    monkeypatch.undo()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["run", str(path), "-o", str(out), "-q"]) == 0
    assert not (out / FAILED).exists()
    assert not list(out.glob(".*"))


def test_a_failed_write_leaves_no_temporary_file(tmp_path):
    """write_atomically (every PNG, VTU and CSV) removes its temporary file
    when the writer fails, e.g. a render that raises mid-screenshot."""
    def half(tmp):
        with open(tmp, "wb") as fh:
            fh.write(b"\x89PNG")
        raise MemoryError("std::bad_alloc")

    with pytest.raises(MemoryError):
        write_atomically(tmp_path / "render.png", half)
    assert not list(tmp_path.iterdir())


def test_stable_step_of_lumped_q4_and_efg_cells():
    """docs/robustness.md: the stable step of lumped Q4 and EFG cells is
    about 1.0 and 2.2 h/c_d (the lower bound of the step count uses them).
    Measured 2026-12-17 on a 20 × 20 grid of the unit square: 0.998 (Q4)
    and 2.15 (EFG, d_max 3.5) h/c_d; held between 1/1.5 and 1.5×."""
    from skfem_efg import Explicit

    mat = Elastic(1.0, 0.3, 1.0)
    m = skfem.MeshQuad.init_tensor(np.linspace(0, 1, 21), np.linspace(0, 1, 21))
    for efg, want in ((None, 0.998), ((None, None, None, None), 2.15)):
        got = Explicit.from_model(Model(m, mat, efg=efg)).dt_limit * 20 * mat.c_d
        assert want / 1.5 < got < 1.5 * want, (efg, got)
