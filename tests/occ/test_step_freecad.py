"""FreeCAD 0.20 (OCCT 7.6) opens a lean fabrication STEP file (no parameter curves, layers
written as text): every solid valid, one per part, planar beams and panels still planar."""
import json
import os
import shutil
import subprocess

import pytest

from cyclidic_cad.fabrication import FabricationSpec, fabricate
from cyclidic_cad.occ import build_shell
from cyclidic_cad.occ import solids as S

from tests.fabrication.nets import nets

FREECAD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
pytestmark = pytest.mark.skipif(FREECAD is None, reason="freecadcmd is not installed")

SCRIPT = r'''
import json, os
import Part
shape = Part.Shape()
shape.read(os.environ["STEP_FILE"])
out = {"valid": bool(shape.isValid()), "solids": len(shape.Solids),
       "invalid_solids": sum(not s.isValid() for s in shape.Solids),
       "faces": len(shape.Faces), "surfaces": sorted({type(f.Surface).__name__ for f in shape.Faces}),
       "max_edge_tolerance": max(e.Tolerance for e in shape.Edges)}
# the product tree: groups (App::Part) holding the named parts; merge off (docs/freecad.md)
import FreeCAD, Import
FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Import").SetBool("UseLinkGroup", False)
FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Document").SetBool("DuplicateLabels", True)
doc = FreeCAD.newDocument("d")
Import.insert(os.environ["STEP_FILE"], doc.Name, merge=False, useLinkGroup=False)
out["groups"] = {}
for g in doc.Objects:
    if g.TypeId == "App::Part" and g.InList and not g.InList[0].InList:
        leaves = [c for c in g.Group if hasattr(c, "Shape") and not c.Shape.isNull()]
        out["groups"][g.Label] = {"names": [c.Label for c in leaves],
                                  "valid_solids": sum(len(c.Shape.Solids) for c in leaves if c.Shape.isValid())}
with open(os.environ["STEP_REPORT"], "w") as fh:
    json.dump(out, fh)
'''


def test_freecad_opens_a_lean_fabrication_file(tmp_path):
    net = nets()["crease"]
    m = fabricate(net, FabricationSpec(counts=2, members=True, nodes="net", beam_height=0.05, beam_width=0.01))
    model = S.fabrication_model(m, "pavilion", surface=build_shell(net))
    path = S.export_fabrication_step(tmp_path / "fab.step", m, "pavilion", surface=build_shell(net))
    text = open(path, encoding="utf-8").read()
    assert "PCURVE" not in text and "PRESENTATION_LAYER_ASSIGNMENT" in text
    solids = sum(len(g.shapes) for g in model.groups if g.name in ("panels", "beams", "members", "nodes"))
    faces = sum(len(S.face_types(s)) for g in model.groups for s in g.shapes)
    (tmp_path / "check.py").write_text(SCRIPT)
    env = dict(os.environ, STEP_FILE=str(path), STEP_REPORT=str(tmp_path / "r.json"))
    for key in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):  # FreeCAD's own Python, not ours
        env.pop(key, None)
    proc = subprocess.run([FREECAD, str(tmp_path / "check.py")], env=env, cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert (tmp_path / "r.json").exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["valid"] and r["invalid_solids"] == 0
    assert r["solids"] == solids + (1 if net.mesh.is_closed else 0) and r["faces"] == faces
    assert "BSplineSurface" in r["surfaces"] and "Plane" in r["surfaces"]
    assert r["max_edge_tolerance"] <= 1e-6
    # panels, beams, members and nodes are written from their descriptions
    # (cyclidic_cad.exchange.step_records, .step_members): FreeCAD 0.20 (OCCT 7.6) reads them as
    # groups of named, valid solids
    for g in ("panels", "beams", "members", "nodes"):
        want = list(getattr(m, g).names)
        assert r["groups"][g]["names"] == want and r["groups"][g]["valid_solids"] == len(want)
