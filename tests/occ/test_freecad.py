"""FreeCAD 0.20 (another OCCT, 7.6) opens every exported STEP file as a valid shape with the same
faces: degree-2 rational B-splines with the core's poles (FreeCAD reads in millimetres)."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.occ import build_shell, export_step

from . import nets

FREECAD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
pytestmark = pytest.mark.skipif(FREECAD is None, reason="freecadcmd is not installed")

CASES = nets.STEP_CASES


def _design(name):
    sp = designs.build(name).spec
    return CyclidicNet(sp.mesh, sp.frame, sp.creases) if sp.frame is not None else CyclidicNet.natural(sp.mesh, sp.creases)


CASES.update({f"design_{n}": (lambda n=n: _design(n)) for n in designs.names()})


def test_freecad_opens_every_exported_step(tmp_path):
    files = {}
    for name, make in sorted(CASES.items()):
        net = make()
        res = build_shell(net)
        for unit, schema in (("m", "AP214"), ("mm", "AP242")):
            path = str(tmp_path / f"{name}_{unit}_{schema}.step")
            export_step(path, res, unit=unit, schema=schema)
            files[path] = (net, unit, res)
    out = tmp_path / "report.json"
    env = dict(os.environ, CYCLIDIC_STEP_FILES=json.dumps(sorted(files)), CYCLIDIC_STEP_REPORT=str(out))
    for key in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):  # FreeCAD's own Python, not ours
        env.pop(key, None)
    script = os.path.join(os.path.dirname(__file__), "freecad_check.py")
    proc = subprocess.run([FREECAD, script], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    report = json.loads(out.read_text())
    for path, (net, unit, res) in files.items():
        r = report[path]
        assert r["valid"] and not r["null"], path
        assert len(r["faces"]) == len(net.patches), path
        if net.mesh.is_closed:
            assert r["solids"] == 1, path
        to_mm = 1000.0 if unit == "m" else 1.0
        for i, f in enumerate(r["faces"]):
            assert f["type"] == "BSplineSurface" and (f["udegree"], f["vdegree"]) == (2, 2) and f["rational"]
            core = net.patches.nurbs(i)
            P = np.asarray(f["poles"]) / to_mm
            assert P.shape == core.points.shape
            assert np.abs(P - core.points).max() <= 1e-9 * np.abs(core.points).max(), (path, i)
            assert np.allclose(f["weights"], core.weights, rtol=1e-9, atol=0)
