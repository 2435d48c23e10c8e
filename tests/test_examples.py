"""Examples are tests: the example scripts run (the README and guide code blocks:
tests/test_docs_snippets.py)."""

import csv
import importlib
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _example(name: str):
    """The example script examples/<name>.py as a module."""
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


def test_timoshenko_example(tmp_path):
    ex = _example("timoshenko_cantilever")
    rows = ex.main(["--quick", "--out", str(tmp_path)])
    assert {r.kind for r in rows} == {"FE", "hybrid", "EFG"}
    with open(tmp_path / "errors.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 6 and all(np.isfinite(float(r["energy_error"])) for r in table)
    assert (tmp_path / "error_vs_time.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import meshio

    m = meshio.read(tmp_path / "cantilever_hybrid.vtu")
    u, ue = m.point_data["u"], m.point_data["u_exact"]
    assert np.all(np.isfinite(u)) and abs(u - ue).max() < 2e-1 * abs(ue).max()
    assert set(np.unique(m.cell_data["region"][0])) == {0, 1, 2}
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_pure_fe_and_import_do_not_load_numba():
    """A pure-FE run never imports numba or the MLS code; its Q4 energy error
    on 12×3 is REFERENCES §8's 23.1 % (an independent script; measured
    0.23113 on 2026-12-17, 0.056 % from the anchor, held at 1.5× that)."""
    code = ("import sys, skfem_efg\n"
            "from skfem_efg.problems.timoshenko import solve_fe\n"
            "r = solve_fe(12, 3)\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n"
            "assert 'skfem_efg.mls' not in sys.modules\n"
            "print(r.energy_error)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert float(out.stdout) == pytest.approx(0.231, rel=1.5 * 5.6e-4)


def test_wave_example(tmp_path):
    ex = _example("wave_in_a_bar")
    results = ex.main(["--quick", "--out", str(tmp_path)])
    assert set(results) == {"FE", "FE|EFG|FE", "EFG"}
    for png in ("wave_profiles.png", "wave_energy.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    # the off-screen render of the hybrid bar, at its requested size; pyvista is
    # in the test extra, so a missing render fails here instead of passing silently
    import matplotlib.image as mpimg

    img = mpimg.imread(tmp_path / "wave_hybrid.png")
    assert img.shape[:2] == (260, 1600) and img[..., :3].std() > 0.05
    import xml.etree.ElementTree as ET

    import meshio

    pvd = ET.parse(tmp_path / "hybrid" / "wave.pvd").getroot()
    sets = pvd.find("Collection").findall("DataSet")
    times = [float(d.get("timestep")) for d in sets]
    assert len(sets) >= 10 and np.all(np.diff(times) > 0)
    last = meshio.read(tmp_path / "hybrid" / sets[-1].get("file"))
    assert np.all(np.isfinite(last.point_data["sigma_xx"]))
    assert set(np.unique(last.cell_data["region"][0])) == {0, 1, 2}
    assert not list((tmp_path / "hybrid").glob(".*"))


@pytest.fixture(scope="module")
def parameter_study(tmp_path_factory):
    """The quick SENT study of examples/parameter_study.py (12 runs on 2
    local workers) and its output folder."""
    out = tmp_path_factory.mktemp("parameter_study")
    ex = _example("parameter_study")
    res, _ = ex.main(["--quick", "--out", str(out)])
    return ex, res, out


def test_parameter_study_regression_guard(parameter_study):
    """Regression guard (values recorded from this code, first in the
    example's test, re-recorded 2026-12-17 with the tip rule; not an
    independent reference): at 10 cells, d = 1.5Δx, the linear basis gives
    F −6.79 % and the Fleming basis −1.45 % against the converged F* = 2.8246.
    It guards the example's two reference rows (basis, J-domain,
    quadrature) against unintended change at ±0.2 % of F; what the SENT
    numbers are worth is verified against Tada in test_studies.py
    (test_sent_scene_by_name) and docs/benchmarks.md."""
    _, res, _ = parameter_study
    ref = res.select(nx=10, d=1.5, dmax=3.5, enrich=None)[0]
    fleming = res.select(nx=10, d=1.5, dmax=3.5, enrich="fleming")[0]
    assert ref["error_ref"] == pytest.approx(-0.0679, abs=2e-3)
    assert fleming["error_ref"] == pytest.approx(-0.0145, abs=2e-3)


def test_parameter_study_example(parameter_study):
    """Quick SENT study (12 runs on 2 local workers): every run ok, the
    tidy table and the plots are written, a rerun computes nothing, and
    ``--dask`` (a LocalCluster) gives identical K_I."""
    ex, res, tmp_path = parameter_study
    assert len(res.rows) == 12 and res.failed == 0
    with open(tmp_path / "study" / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 12 and {"K_I", "F", "error_tada", "run_time_s"} <= set(table[0])
    for png in ("sif_per_parameter.png", "time_normalised.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    again, _ = ex.main(["--quick", "--out", str(tmp_path)])
    assert (again.ran, again.skipped) == (0, 12)
    import distributed  # noqa: F401  (in the test extra: the --dask check is not optional)
    dask, _ = ex.main(["--quick", "--dask", "--out", str(tmp_path / "dask")])
    assert dask.failed == 0 and dask.column("K_I") == res.column("K_I")  # same numbers


#: measured 2026-12-17: (K_I, K_II) / infinite-plate − 1 per tip, by cell size
INCLINED = {0.1: {"start": (0.01354, 0.01017), "end": (0.01124, 0.00730)},
            0.05: {"start": (0.01309, 0.00969), "end": (0.01191, 0.00932)}}


def _inclined_held(ks, exact, measured):
    for tip, (KI, KII) in ks.items():
        mI, mII = measured[tip]
        assert abs(KI / exact[0] - 1) <= 1.5 * mI, (tip, KI / exact[0] - 1)
        assert abs(KII / exact[1] - 1) <= 1.5 * mII, (tip, KII / exact[1] - 1)


def test_inclined_crack_output_example(tmp_path):
    """The output example at the quick size (h = 0.1a): K at both tips
    against the infinite-plate values (Griffith, REFERENCES §7) at 1.5×
    what they measure (2026-12-17: K_I +1.35 / +1.12 %, K_II +1.02 /
    +0.73 %; INCLINED), and its files."""
    ex = _example("inclined_crack_output")
    model, ks, exact = ex.main(["--quick", "--out", str(tmp_path)])
    _inclined_held(ks, exact, INCLINED[0.1])
    import meshio

    crack = meshio.read(tmp_path / "plate_cracks.vtu")
    assert crack.cells_dict["line"].shape == (1, 2)
    body = meshio.read(tmp_path / "plate.vtu")
    assert np.all(np.isfinite(body.point_data["von_mises"]))
    assert (tmp_path / "plate_crack.png").read_bytes()[:4] == b"\x89PNG"
    assert not list(tmp_path.glob(".*"))


def test_inclined_crack_at_the_gallery_size():
    """docs/gallery.md: at the example's own size (h = 0.05a) K_I within
    1.3 % and K_II within 1.0 % of the infinite-plate values; measured
    2026-12-17 K_I +1.31 / +1.19 %, K_II +0.97 / +0.93 % (start / end
    tip), each held at 1.5× that."""
    ex = _example("inclined_crack_output")
    _, _, _, ks, exact = ex.solve(0.05)
    _inclined_held(ks, exact, INCLINED[0.05])
    # "the finite plate alone adds ≈ 0.6 %": Tada's width correction
    # √sec(πa/2b) of a centre crack 2a in a plate of width 2b = 20a
    assert np.sqrt(1 / np.cos(np.pi / 20)) - 1 == pytest.approx(0.006, abs=5e-4)


def test_beam_crack_growth_example(tmp_path):
    """The README's main example at --quick size: the notch crack grows
    (γ = 0.672), and it writes the chart, the summary and a VTU/PVD series
    whose last frame carries the grown crack."""
    ex = _example("beam_crack_growth")
    summary = ex.main(["--quick", "--out", str(tmp_path)])
    assert summary["grew"] == "notch"
    assert (tmp_path / "beam.png").read_bytes()[:4] == b"\x89PNG"
    import json

    import meshio

    assert json.loads((tmp_path / "beam.json").read_text())["grew"] == "notch"
    pvd = (tmp_path / "vtk" / "beam.pvd").read_text()
    files = re.findall(r'file="([^"]+)"', pvd)
    assert len(files) >= 20
    last_cracks = [f for f in files if "crack" in f][-1]
    cr = meshio.read(tmp_path / "vtk" / last_cracks)
    assert cr.points[:, 1].max() > 0.04  # the notch crack has grown past 40 mm
    body = meshio.read(tmp_path / "vtk" / [f for f in files if "crack" not in f][-1])
    assert np.all(np.isfinite(body.point_data["u"]))


def test_kalthoff_example(tmp_path):
    """The Kalthoff example at --quick size (31², 60 µs) writes its chart."""
    ex = _example("kalthoff_plate")
    summary = ex.main(["--quick", "--out", str(tmp_path)])
    assert summary["length_mm"] > 10
    assert (tmp_path / "kalthoff_31.png").read_bytes()[:4] == b"\x89PNG"


def test_shear_wall_example(tmp_path):
    """The shear-wall example at --quick size writes its charts; the bottom
    crack reaches K_Ic first."""
    ex = _example("shear_wall")
    summary = ex.main(["--quick", "--out", str(tmp_path)])
    assert summary["first"] == "0cm"
    for png in ("precrack_scan.png", "experiment1.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"


def test_beam_parameter_study_example(tmp_path):
    """The seed's parameter study on its beam at reduced size (13 runs on two
    local workers): every run finishes, the notch crack grows in each, and
    the chart is written; a rerun computes nothing."""
    ex = _example("beam_parameter_study")
    res = ex.main(["--out", str(tmp_path)])
    assert res.failed == 0 and len(res.rows) == 13
    assert all(r["grew"] == "notch" for r in res.rows)
    assert (tmp_path / "beam_study.png").read_bytes()[:4] == b"\x89PNG"
    again = ex.main(["--out", str(tmp_path)])
    assert again.ran == 0
