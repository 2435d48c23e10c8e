"""Parameter studies: local process pool, a real Dask LocalCluster, failing
runs, dying workers and resuming a killed study."""

import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from skfem_efg.studies import grid, read_table, run_id, run_study

ROOT = Path(__file__).resolve().parents[1]


# --- tiny scenes (top level: picklable) --------------------------------------

def square_scene(params, folder):
    """y = x²; writes out.txt; ``fail`` raises, ``sleep`` waits [s],
    ``markers`` (a folder) gets one file per execution."""
    if params.get("markers"):
        (Path(params["markers"]) / f"{params['x']}-{uuid.uuid4().hex}").touch()
    time.sleep(params.get("sleep", 0.0))
    if params.get("fail"):
        raise RuntimeError(f"boom at x = {params['x']}")
    if params.get("nan"):
        return {"y": float("nan")}
    (folder / "out.txt").write_text(str(params["x"]))
    return {"y": params["x"] ** 2}


def dying_scene(params, folder):
    """Kills its worker process for x = 2 (a segfault, say)."""
    if params["x"] == 2:
        os._exit(3)
    time.sleep(0.1)
    return {"y": params["x"] ** 2}


def read_csv(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def markers(folder):
    counts = {}
    for p in Path(folder).iterdir():
        x = int(p.name.split("-")[0])
        counts[x] = counts.get(x, 0) + 1
    return counts


# --- parameters ---------------------------------------------------------------

def test_grid_order_and_stable_ids():
    g = grid(nx=[10, 20], enrich=[None, "fleming"])
    assert g == [{"nx": 10, "enrich": None}, {"nx": 10, "enrich": "fleming"},
                 {"nx": 20, "enrich": None}, {"nx": 20, "enrich": "fleming"}]
    # SHA-256 of the canonical JSON (sorted keys, no spaces), first 12 hex digits
    expected = hashlib.sha256(b'{"enrich":"fleming","nx":10}').hexdigest()[:12]
    assert run_id({"nx": 10, "enrich": "fleming"}) == expected
    assert run_id({"enrich": "fleming", "nx": 10}) == expected
    import numpy as np

    assert run_id({"nx": np.int64(10), "enrich": "fleming"}) == expected
    assert run_id({"nx": 10.0, "enrich": "fleming"}) != expected
    code = "from skfem_efg.studies import run_id; print(run_id({'nx': 10, 'enrich': 'fleming'}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == expected  # no per-process salt


def test_bad_parameters_are_named(tmp_path):
    with pytest.raises(TypeError, match="parameter 'x'"):
        run_study(square_scene, [{"x": [1, 2]}], tmp_path, progress=False)
    with pytest.raises(ValueError, match="reserved"):
        run_study(square_scene, [{"status": 1}], tmp_path, progress=False)
    with pytest.raises(ValueError, match="identical"):
        run_study(square_scene, [{"x": 1}, {"x": 2}, {"x": 1}], tmp_path, progress=False)
    with pytest.raises(TypeError, match="grid axis 'x'"):
        run_study(square_scene, {"x": 3}, tmp_path, progress=False)
    with pytest.raises(TypeError, match="Executor"):
        run_study(square_scene, [{"x": 1}], tmp_path, executor=object(), progress=False)


# --- local process pool -------------------------------------------------------

def test_local_pool_failures_recorded_and_rerun_skips(tmp_path):
    params = [{"x": 1}, {"x": 2, "fail": True}, {"x": 3}, {"x": 4}]
    res = run_study(square_scene, params, tmp_path, max_workers=2, progress=False)
    assert (res.ran, res.skipped, res.failed) == (4, 0, 1)
    rows = read_csv(tmp_path / "results.csv")
    assert [r["run_id"] for r in rows] == [run_id(p) for p in params]
    assert list(rows[0])[:5] == ["run_id", "status", "x", "fail", "y"]
    assert [r["status"] for r in rows] == ["ok", "failed", "ok", "ok"]
    assert [r["y"] for r in rows] == ["1", "", "9", "16"]
    bad = rows[1]
    assert bad["error_type"] == "RuntimeError" and bad["error_message"] == "boom at x = 2"
    tb = (tmp_path / bad["traceback"]).read_text()
    assert "square_scene" in tb and "RuntimeError: boom at x = 2" in tb
    for r in rows[::2]:
        assert float(r["run_time_s"]) >= 0 and r["artefacts"] == "out.txt"
        assert (tmp_path / r["folder"] / "out.txt").read_text() == r["x"]
    assert res.params == ["x", "fail"] and res.metrics == ["y"]
    assert res.column("y") == [1, None, 9, 16]
    assert read_table(tmp_path) == sorted(res.rows, key=lambda r: r["run_id"])
    assert not list(tmp_path.rglob(".*"))  # no temporary files left behind

    again = run_study(square_scene, params, tmp_path, max_workers=2, progress=False)
    assert (again.ran, again.skipped, again.failed) == (1, 3, 1)  # the failed one retried
    kept = run_study(square_scene, params, tmp_path, max_workers=2, progress=False,
                     retry_failed=False)
    assert (kept.ran, kept.skipped, kept.failed) == (0, 4, 1)
    forced = run_study(square_scene, params, tmp_path, max_workers=2, progress=False,
                       force=True)
    assert (forced.ran, forced.skipped) == (4, 0)
    with pytest.raises(ValueError, match="holds a study of scene"):
        run_study(dying_scene, params, tmp_path, progress=False)


def test_bad_metrics_fail_the_run(tmp_path):
    """A NaN metric is an error of that run, not a silent table entry."""
    res = run_study(square_scene, [{"x": 1, "nan": True}, {"x": 2}], tmp_path, max_workers=1,
                    progress=False)
    bad, ok = res.rows
    assert bad["status"] == "failed" and bad["error_message"].startswith("metric 'y' is nan")
    assert ok["y"] == 4


def test_dying_worker_fails_only_its_run(tmp_path):
    """x = 2 kills its worker process: it is recorded as failed after being
    retried alone; the runs that shared the pool with it all finish."""
    res = run_study(dying_scene, grid(x=[1, 2, 3, 4, 5]), tmp_path, max_workers=2,
                    progress=False)
    status = dict(zip(res.column("x"), res.column("status")))
    assert status == {1: "ok", 2: "failed", 3: "ok", 4: "ok", 5: "ok"}
    bad = res.select(x=2)[0]
    assert bad["error_type"] == "BrokenProcessPool" and "2 attempt(s)" in bad["error_message"]
    assert res.column("y") == [1, None, 9, 16, 25]


def test_resume_after_kill(tmp_path):
    """A study process (and its workers) killed mid-study, then started
    again: finished runs are not repeated (one marker each), all finish."""
    study, mk = tmp_path / "study", tmp_path / "markers"
    mk.mkdir()
    n = 10
    code = (f"import sys; sys.path.insert(0, {str(ROOT / 'tests')!r})\n"
            "from test_studies import square_scene\n"
            "from skfem_efg.studies import grid, run_study\n"
            "if __name__ == '__main__':\n"
            f"    run_study(square_scene, grid(x=range({n}), sleep=[0.25], markers=[{str(mk)!r}]),"
            f" {str(study)!r}, max_workers=2, progress=False)\n")
    script = tmp_path / "study.py"
    script.write_text(code)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, str(script)], env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while len(list(study.glob("runs/*/result.json"))) < 3:
            assert proc.poll() is None, "the study ended before it was killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the study and its worker processes
        proc.wait()
    done = {p.parent.name for p in study.glob("runs/*/result.json")}
    assert 3 <= len(done) < n
    before = markers(mk)
    subprocess.run([sys.executable, str(script)], env=env, check=True, timeout=60)
    after = markers(mk)
    rows = read_csv(study / "results.csv")
    assert len(rows) == n and all(r["status"] == "ok" for r in rows)
    for r in rows:
        x = int(r["x"])
        if r["run_id"] in done:
            assert after[x] == before[x] == 1, x  # finished before the kill: not repeated
        else:
            assert after[x] == before.get(x, 0) + 1, x  # run once more after the kill


def test_parquet_table(tmp_path):
    """results.parquet (docs/studies.md) holds the same rows as the CSV,
    failures included. pyarrow is in the test extra: a missing pyarrow
    fails here instead of skipping."""
    import pyarrow.parquet as pq

    res = run_study(square_scene, [{"x": 1}, {"x": 2, "fail": True}], tmp_path,
                    max_workers=1, progress=False)
    table = pq.read_table(res.parquet).to_pylist()
    assert [r["y"] for r in table] == [1, None]
    assert table[1]["error_type"] == "RuntimeError"


def test_studies_do_not_import_dask():
    code = ("import sys\nfrom skfem_efg.studies import run_study\n"
            "assert 'distributed' not in sys.modules and 'dask' not in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True)


# --- Dask ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def client():
    import cloudpickle
    import distributed  # in the test extra: a missing dask fails, not skips

    # workers need not import this test module: ship its scenes by value
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as c:
        yield c
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_dask_cantilever_study(client, tmp_path):
    """The Timoshenko scene on the 12×3 grid through two Dask workers: Q4
    23.1 % and EFG 1.16e-2 energy error, the anchors of REFERENCES §8 (an
    independent script; measured 2026-12-17: 0.23113 and 1.1587e-2, 0.056 %
    and 0.11 % from them, held at 1.5× that); nx = 0 fails with the scene's
    ValueError and is recorded."""
    from skfem_efg.problems.timoshenko import cantilever_scene

    params = [{"method": "FE", "nx": 12}, {"method": "EFG", "nx": 12},
              {"method": "FE", "nx": 0}]
    res = run_study(cantilever_scene, params, tmp_path, executor=client, progress=False)
    ok = {r["method"]: r["energy_error"] for r in res.ok()}
    assert ok["FE"] == pytest.approx(0.231, rel=1.5 * 5.6e-4)
    assert ok["EFG"] == pytest.approx(1.16e-2, rel=1.5 * 1.1e-3)
    bad = res.select(nx=0)[0]
    assert bad["status"] == "failed" and bad["error_type"] == "ValueError"
    assert "at least one cell" in bad["error_message"]
    assert all((tmp_path / r["folder"] / "u.npy").exists() for r in res.ok())
    record = json.loads((tmp_path / res.rows[0]["folder"] / "result.json").read_text())
    assert record["params"] == params[0] and record["status"] == "ok"


def test_dask_runs_on_both_workers_and_resumes(client, tmp_path):
    mk = tmp_path / "markers"
    mk.mkdir()
    params = grid(x=range(6), sleep=[0.3], markers=[str(mk)])
    params[4]["fail"] = True
    res = run_study(square_scene, params, tmp_path / "s", executor=client, progress=False)
    worker_pids = set(client.run(os.getpid).values())
    assert set(res.column("pid")) == worker_pids and len(worker_pids) == 2
    assert res.failed == 1 and res.select(x=4)[0]["error_type"] == "RuntimeError"
    again = run_study(square_scene, params, tmp_path / "s", executor=client, progress=False)
    assert (again.ran, again.skipped) == (1, 5)
    assert markers(mk) == {0: 1, 1: 1, 2: 1, 3: 1, 4: 2, 5: 1}


def test_fracture_metrics():
    """A path (0, 0) → (1, 0) → (1, 1): length 2, chord at 45°; a K_I
    history 4t(1 − t) sampled on 101 points peaks at t = 0.5 with 1."""
    import numpy as np

    from skfem_efg.problems.metrics import crack_path_metrics, fracture_metrics

    t = np.linspace(0, 1, 101)
    m = fracture_metrics(t, 4 * t * (1 - t), [[0, 0], [1, 0], [1, 1]], initiation_time=0.3)
    assert m == pytest.approx({"peak_K_I": 1.0, "t_peak_K_I": 0.5, "initiation_time": 0.3,
                               "crack_length": 2.0, "crack_angle_deg": 45.0})
    assert crack_path_metrics([[0.5, 0.0]]) == {"crack_length": 0.0, "crack_angle_deg": None}
    with pytest.raises(ValueError, match="non-finite"):
        fracture_metrics(t, t * np.nan, [[0, 0]])
    with pytest.raises(ValueError, match=r"\(m, 2\)"):
        crack_path_metrics([0, 1])


@pytest.fixture(scope="module")
def sent_study(tmp_path_factory):
    """The built-in SENT scene by its short name: Fleming basis, 10 cells
    across W, d = 3Δx, and a run with an unknown parameter."""
    root = tmp_path_factory.mktemp("sent")
    res = run_study("sent", [{"nx": 10, "enrich": "fleming", "d": 3.0}, {"nx": 10, "foo": 1}],
                    root, max_workers=1, progress=False)
    return res, root


def test_sent_scene_by_name(sent_study):
    """The built-in SENT scene by its short name: its columns are what
    docs/studies.md says; F against Tada's published F(0.5) = 2.8291
    (0.5 % for a/W ≤ 0.6) within 1.5 %, 1.5× the measured −1.0 % at 10
    cells (verification: Tada is independent of this code); an unknown
    parameter fails that run only."""
    import numpy as np

    from skfem_efg.problems.edge_crack import F_STAR, tada_sent_factor

    res, root = sent_study
    ok, bad = res.rows
    assert ok["F"] == pytest.approx(ok["K_I"] / np.sqrt(np.pi * 0.5), rel=1e-12)
    # Tada's polynomial at a/W = 0.5, evaluated by hand: 1.122 − 0.231/2 + 10.55/4
    # − 21.71/8 + 30.382/16
    assert tada_sent_factor(0.5) == pytest.approx(2.829125, rel=1e-12) == ok["F_tada"]
    assert ok["error_tada"] == pytest.approx(ok["F"] / ok["F_tada"] - 1, rel=1e-12)
    assert abs(ok["error_tada"]) < 0.015, ok["error_tada"]
    assert ok["error_ref"] == pytest.approx(ok["F"] / F_STAR - 1, rel=1e-12)
    assert abs(ok["K_II"]) < 1e-2 * ok["K_I"]  # mode I by symmetry
    assert ok["nodes"] == 242 and ok["artefacts"] == "displacement.vtu"
    import meshio

    u = meshio.read(root / ok["folder"] / "displacement.vtu").point_data["u"]
    assert u.shape == (242, 3) and np.all(np.isfinite(u))
    assert bad["status"] == "failed" and "unknown parameters ['foo']" in bad["error_message"]
    with pytest.raises(ValueError, match="unknown scene"):
        run_study("nope", [{"x": 1}], root / "x", progress=False)


def test_sent_scene_F_regression_guard(sent_study):
    """Regression guard (value recorded 2026-12-17 from this code, not an
    independent reference): F = 2.8006 for the Fleming basis at 10 cells,
    d = 3Δx (−1.0 % against Tada, −0.85 % against F* = 2.8246). It guards
    the SENT scene's discretisation (basis, J-domain, quadrature) against
    unintended change at 3.6e-4 relative (abs 1e-3); the verification is
    the Tada bound in test_sent_scene_by_name. Update it on a deliberate
    change, with the new value and date."""
    ok = sent_study[0].rows[0]
    assert ok["F"] == pytest.approx(2.8006, abs=1e-3)


def test_one_process_per_study_folder(tmp_path):
    import fcntl

    tmp_path.joinpath("runs").mkdir()
    with open(tmp_path / "study.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a running study holds it
        with pytest.raises(RuntimeError, match="another process"):
            run_study(square_scene, [{"x": 1}], tmp_path, progress=False)
    res = run_study(square_scene, [{"x": 1}], tmp_path, max_workers=1, progress=False)
    assert res.rows[0]["y"] == 1


def test_beam_scene_in_a_study(tmp_path):
    """The seed's beam as a study scene (quick size, two γ on the local
    pool): metrics per crack, the SIF history and paths as artefacts."""
    import csv

    from skfem_efg.studies import grid, run_study

    quick = dict(nx=38, ny=13, dt_factor=0.1, n_c=100, L_n=500)
    res = run_study("beam", grid(gamma=[0.672, 0.705], **{k: [v] for k, v in quick.items()}),
                    tmp_path / "study", max_workers=2, progress=False)
    assert res.failed == 0 and len(res.rows) == 2
    for row in res.rows:
        assert row["grew"] == "notch"
        assert row["notch_crack_length"] > 0.02 and row["notch_initiation_time"] > 0
        assert 3.5e3 < row["peak_load_N"] < 6.5e3
    with open(tmp_path / "study" / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert {"notch_peak_K_I", "midspan_peak_K_I", "time_updates_s"} <= set(table[0])


#: docs/studies.md, table studies-sent-series (measured 2026-12-24): F/F* − 1
#: and F/F_Tada − 1 of each run of examples/parameter_study.py's full study.
SENT_SERIES = {
    ("d", 0.5): (-0.0436, -0.0451), ("d", 1.0): (-0.0032, -0.0048),
    ("d", 1.5): (-0.0268, -0.0283), ("d", 3.0): (-0.0350, -0.0366),
    ("dmax", 2.0): (-0.0188, -0.0204), ("dmax", 2.5): (-0.0172, -0.0187),
    ("dmax", 4.5): (-0.0385, -0.0400),
    ("enrich", "sqrt-r"): (-0.0324, -0.0340), ("enrich", "fleming"): (-0.0044, -0.0060),
    ("nx", 10): (-0.0677, -0.0692), ("nx", 40): (-0.0084, -0.0099),
    ("nx", 60): (-0.0016, -0.0031),
}


@pytest.mark.slow
def test_sent_series_of_the_study_page(tmp_path):
    """Every K error of docs/studies.md's table (the example's twelve runs
    around Sim-03; values in SENT_SERIES, measured 2026-12-24) at 1.5× what
    it measures, against F* = 2.8246 (converged FE, REFERENCES §7) and
    Tada's published F(0.5) = 2.8291 (both independent of this code): e.g.
    Sim-03 −2.68 % / −2.83 %, Fleming −0.44 % / −0.60 %, 60 cells −0.16 % /
    −0.31 %. The page's prose: the linear basis's error falls with the node
    density (10 → 20 → 40 → 60 cells) and Fleming is within 0.60 % of both
    references on the 20-cell grid (held at 0.90 %)."""
    from skfem_efg.problems.edge_crack import sent_scene

    sys.path.insert(0, str(ROOT / "examples"))
    try:
        from parameter_study import series
    finally:
        sys.path.pop(0)
    ref, groups = series(quick=False)
    key = {"d": "d", "dmax": "dmax", "basis": "enrich", "nx": "nx"}
    got = {}
    for name, sets in groups.items():
        for p in sets:
            k = (key[name], p[key[name]])
            if k in SENT_SERIES and k not in got:
                folder = tmp_path / str(len(got))
                folder.mkdir()
                got[k] = sent_scene(p, folder)
    assert set(got) == set(SENT_SERIES)
    for k, (e_ref, e_tada) in SENT_SERIES.items():
        assert abs(got[k]["error_ref"]) <= 1.5 * abs(e_ref), (k, got[k]["error_ref"])
        assert abs(got[k]["error_tada"]) <= 1.5 * abs(e_tada), (k, got[k]["error_tada"])
    linear = [abs(got[("nx", 10)]["error_ref"]), abs(got[("d", 1.5)]["error_ref"]),
              abs(got[("nx", 40)]["error_ref"]), abs(got[("nx", 60)]["error_ref"])]
    assert linear == sorted(linear, reverse=True)
    fl = got[("enrich", "fleming")]
    assert max(abs(fl["error_ref"]), abs(fl["error_tada"])) <= 1.5 * 0.0060
