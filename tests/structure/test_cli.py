"""``cyclidic-cad analyse`` and ``cyclidic-cad sweep`` (a local Dask cluster of 2 workers)."""
import json

import numpy as np
import pytest

from cyclidic_cad.cli import main

from tests.structure.conftest import need_ccx, need_gmsh


def _analysis(tmp_path, **change):
    d = {"model": "shell", "thickness": 0.05, "material": {"E": 3e10, "nu": 0.2, "density": 2500},
         "element_size": 0.6, "analyses": ["static", "buckling"], "buckling_modes": 2,
         "loads": [{"type": "gravity", "g": [0, 0, -9.81]}, {"type": "point", "vertex": 4, "force": [0, 0, -1000]}],
         "supports": [{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}]}
    d.update(change)
    p = tmp_path / "a.json"
    p.write_text(json.dumps(d))
    return str(p)


@need_ccx
@need_gmsh
def test_analyse_writes_the_summary(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["analyse", "four_patch_crease", _analysis(tmp_path), "--out", str(out), "-q"])
    assert rc == 0
    s = json.loads((out / "four_patch_crease.analysis.json").read_text())
    assert len(s["displacements"]) == 9 and len(s["buckling_factors"]) == 2
    R, L = np.array(s["reaction_sum"]), np.array(s["load_sum"])
    assert np.linalg.norm(R + L) <= 1e-6 * np.linalg.norm(L)
    # the supported grid sides do not move; the loaded centre vertex does
    assert s["displacements"][0] == [0.0, 0.0, 0.0]
    assert s["max_displacement"] >= np.linalg.norm(s["displacements"][4]) > 0
    assert (out / "four_patch_crease.vtu").exists() and (out / "four_patch_crease.analysis.png").exists()


def test_analyse_bad_input_exits_2(tmp_path, capsys):
    rc = main(["analyse", "four_patch_crease", _analysis(tmp_path, loads=[{"type": "snow"}]), "--out", str(tmp_path)])
    assert rc == 2
    assert "loads[0].type: unknown load type 'snow'" in capsys.readouterr().err
    rc = main(["analyse", "four_patch_crease",
               _analysis(tmp_path, loads=[{"type": "point", "vertex": 99, "force": [0, 0, 1]}]), "--out", str(tmp_path)])
    assert rc == 2
    assert "vertex 99" in capsys.readouterr().err


@need_ccx
@need_gmsh
def test_sweep_on_two_dask_workers_records_a_failing_point(tmp_path, capsys):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("dask.distributed")
    out = tmp_path / "sw"
    # R = 1.5 < r = 2 is no torus the template accepts: those points fail, the others run
    rc = main(["sweep", "four_patch_crease", "--set", "crease_deg=15,30", "--set", "R=4,1.5",
               "--analyse", _analysis(tmp_path, analyses=["static"]), "--out", str(out), "--workers", "2"])
    text = capsys.readouterr().out
    assert rc == 0, text
    df = pd.read_parquet(out / "four_patch_crease.sweep.parquet")
    assert len(df) == 4 and (out / "four_patch_crease.sweep.csv").exists() and (out / "four_patch_crease.sweep.png").exists()
    ok = df[df.status == "ok"]
    bad = df[df.status != "ok"]
    assert len(ok) == 2 and set(ok.R) == {4}
    assert len(bad) == 2 and set(bad.R) == {1.5} and bad.error.str.contains("r < R").all()
    # a larger crease angle is measured on the built net
    assert ok.sort_values("crease_deg").crease_angle_deg.tolist() == pytest.approx([15, 30])
    assert (ok.imbalance < 1e-6).all()
    assert "failed point" in text
