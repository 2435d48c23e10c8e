"""The seed's scenes as built-in scene files reproduce their problem
modules (which the example scripts run) number for number.

Each test writes the quick variant with ``skfem-efg scenes NAME --quick
-o f.toml``, runs it with ``skfem-efg run f.toml``, reads what the run
wrote (sif.csv, cracks.csv, reactions.csv, summary.json) and compares it
with the problem function at the example script's ``--quick`` settings:
SIF histories, crack paths and reactions to 1e-12 (measured: equal to
the last bit; the CSV files hold every float's repr).
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from skfem_efg.cli import main
from skfem_efg.scenes import builtin, seed_scenes
from skfem_efg.scenes.schema import validate
from skfem_efg.scenes.tomlfile import loads


def _run_quick(name: str, tmp_path, capsys) -> dict:
    """Write NAME's quick variant as TOML and run it; the run's files."""
    toml = tmp_path / f"{name}.toml"
    assert main(["scenes", name, "--quick", "-o", str(toml)]) == 0
    assert loads(toml.read_text()) == builtin.scene(name, quick=True)
    out = tmp_path / "out"
    assert main(["run", str(toml), "-o", str(out), "--no-progress"]) == 0
    assert "steps to t =" in capsys.readouterr().out
    files = {"summary": json.loads((out / "summary.json").read_text()), "folder": out}
    for stem in ("sif", "cracks", "reactions"):
        path = out / f"{stem}.csv"
        if path.exists():
            with path.open() as f:
                rows = list(csv.reader(f))
            files[stem] = (rows[0], rows[1:])
    return files


def _column(table, name: str) -> np.ndarray:
    head, rows = table
    k = head.index(name)
    return np.array([float(r[k]) for r in rows])


def _path(table, crack: str) -> np.ndarray:
    head, rows = table
    return np.array([[float(r[2]), float(r[3])] for r in rows if r[0] == crack])


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=0.0, equal_nan=True)


def test_beam_scene_reproduces_the_beam(tmp_path, capsys):
    """beam --quick = problems.beam.run at examples/beam_crack_growth.py
    --quick (38 × 13 nodes, Δt = h/(10 c_d), n_c = 100, L_n = 500; ¾-in notch,
    Fleming, gradual release, no contact): the notch crack grows 63.7 mm and
    the midspan crack not; peak load 4536 N."""
    from skfem_efg.problems import beam

    f = _run_quick("beam", tmp_path, capsys)
    r = beam.run(nx=38, ny=13, dt_factor=0.1, n_c=100, L_n=500)
    for k, (crack, which) in enumerate(r["tips"]):
        for q in ("KI", "KII", "speed", "x", "y"):
            _close(_column(f["sif"], f"{crack}_{which}_{q}"), r["sif"][q][:, k])
        _close(_path(f["cracks"], crack), r["paths"][crack])
        assert f["summary"]["growth"]["tips"][f"{crack}_{which}"]["grew_m"] == pytest.approx(
            r["grown"][crack], rel=1e-12, abs=0.0)
    _close(_column(f["reactions"], "load_y"), r["load"]["force"][:, 1])
    total = _column(f["reactions"], "left support_y") + _column(f["reactions"],
                                                                "right support_y")
    np.testing.assert_allclose(total, r["supports"]["force"][:, 1], rtol=1e-12,
                               atol=1e-9 * r["peak_load"])
    assert f["summary"]["peak_reaction_N"]["load"][1] == pytest.approx(r["peak_load"], rel=1e-12)
    assert r["grew"] == "notch"
    assert (f["folder"] / "beam.pvd").exists() and (f["folder"] / "sif.png").exists()


def test_kalthoff_scene_reproduces_the_plate(tmp_path, capsys):
    """kalthoff --quick = problems.kalthoff.run(n=31, t_end=60 µs) (the
    example's --quick): SIF history and path; the chord from the notch tip
    at 72.3° (measured 2026-12-25, the defaults: gradual release)."""
    from skfem_efg.problems import kalthoff

    f = _run_quick("kalthoff", tmp_path, capsys)
    r = kalthoff.run(n=31, t_end=60e-6)
    for q in ("KI", "KII", "speed", "x", "y"):
        _close(_column(f["sif"], f"notch_end_{q}"), r["sif"][q][:, 0])
    path = _path(f["cracks"], "notch")
    _close(path, r["path"])
    chord = path[-1] - [kalthoff.NOTCH_LENGTH, kalthoff.NOTCH_Y]
    assert np.degrees(np.arctan2(chord[1], chord[0])) == pytest.approx(r["angle"], abs=1e-10)
    assert 70 < r["angle"] < 85


def test_shear_wall_scan_scene_reproduces_the_scan(tmp_path, capsys):
    """shear_wall_scan --quick = problems.shear_wall.precrack_scan at the
    example's --quick (pre-cracks at 0, 5.5 and 20.5 cm, to 0.2 ms): K_I of
    each, and the bottom one ("0cm", seed: the bottom surface) first."""
    from skfem_efg.problems import shear_wall as sw

    f = _run_quick("shear_wall_scan", tmp_path, capsys)
    r = sw.precrack_scan(heights=(0.0, 0.055, 0.205), t_end=0.2e-3)
    for k, name in enumerate(r["names"]):
        _close(_column(f["sif"], f"{name}_end_KI") / sw.K_IC, r["KI_over_KIc"][:, k])
        got = f["summary"]["sifs"]["tips"][f"{name}_end"]["reaches_K_Ic_s"]
        assert got == pytest.approx(r["first"][name], rel=1e-12)
    assert f["summary"]["sifs"]["first_to_reach_K_Ic"] == "0cm_end" == f"{r['order'][0]}_end"


def test_shear_wall_scene_reproduces_experiment_one(tmp_path, capsys):
    """shear_wall --quick = problems.shear_wall.run(t_end=0.2 ms) (the
    example's --quick growth): SIFs and paths of the vertical crack and
    both tips of the horizontal one."""
    from skfem_efg.problems import shear_wall as sw

    f = _run_quick("shear_wall", tmp_path, capsys)
    r = sw.run(t_end=0.2e-3)
    for k, (crack, which) in enumerate(r["tips"]):
        for q in ("KI", "KII", "x", "y"):
            _close(_column(f["sif"], f"{crack}_{which}_{q}"), r["sif"][q][:, k])
    for crack in ("vertical", "horizontal"):
        _close(_path(f["cracks"], crack), r["paths"][crack])
    assert r["grown"]["vertical end"] > 0.05  # the bottom crack runs up the mid-plane


def test_freund_scene_reproduces_the_plate(tmp_path, capsys):
    """freund --quick = problems.freund.freund_plate(h=0.2, d = 3h): K_I at
    every record, and within 0.45 % of Freund's exact K_I from c_d(t − t₀) =
    5d to the window's end (measured 2026-12-25: 0.30 %)."""
    from skfem_efg.problems import freund

    f = _run_quick("freund", tmp_path, capsys)
    r = freund.freund_plate(h=0.2, d_factors=(3.0,))
    KI = _column(f["sif"], "c_end_KI")
    _close(KI, r["KI"][:, 0])
    assert freund.worst_errors(r, (5 * 0.6,))[0] < 0.0045


def test_experiment_two_scenes_run(tmp_path, capsys):
    """Experiment II (seed S7.3, no script): the quick scan puts the bottom
    pre-crack first; the quick growth run grows the vertical crack 50 mm
    off the mid-plane and the horizontal one at 55 mm."""
    f = _run_quick("shear_wall_2_scan", tmp_path, capsys)
    assert f["summary"]["sifs"]["first_to_reach_K_Ic"] == "0cm_end"
    g = _run_quick("shear_wall_2", tmp_path / "growth", capsys)["summary"]["growth"]["tips"]
    assert g["vertical_end"]["grew_m"] > 0.05 and g["horizontal_start"]["grew_m"] > 0.05


@pytest.mark.parametrize("name", list(seed_scenes.SCENES))
def test_seed_scenes_validate_full_and_quick(name):
    """Both variants are valid scenes, the quick one smaller or shorter."""
    full, quick = (validate(builtin.scene(name, q)) for q in (False, True))
    size = [s["geometry"]["nx"] * s["geometry"]["ny"] for s in (full, quick)]
    assert size[1] < size[0] or quick["solver"]["t_end"] < full["solver"]["t_end"]


def test_quick_flag_errors(tmp_path, capsys):
    """--quick on a scene without a variant, or on a file, is refused."""
    assert main(["scenes", "sent", "--quick"]) == 2
    assert "no quick variant" in capsys.readouterr().err
    toml = tmp_path / "t.toml"
    assert main(["scenes", "timoshenko", "-o", str(toml)]) == 0
    assert main(["run", str(toml), "--quick"]) == 2
    assert "picks a built-in scene's quick variant" in capsys.readouterr().err
    listing = (main(["scenes"]), capsys.readouterr().out)[1]
    assert "beam" in listing and "(--quick)" in listing
