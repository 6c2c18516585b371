"""Hostile names in STEP: OCCT's reader gives them back intact with no message on the text, the
layers are entities OCCT serialised itself, and names its reader cannot read back are refused
before anything is written.  Also opened by FreeCAD 0.20 (OCCT 7.6)."""
import json
import os
import shutil
import subprocess

import pytest
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.STEPControl import STEPControl_Reader

from cyclidic_cad.occ import Group, Model, build_shell, export_step
from cyclidic_cad.occ import step as ST

from . import nets

HOSTILE = ['quote\'s "double"', "(paren) (x", "comma, and, more", "back\\slash \\\\ two", "é ✓ 中文 😀",
           "new\nline", "tab\tand  spaces", "'leading", "trailing'", "semi;colon # $ * = .E+00 .0000000000000000",
           "it's ok (really)", "0.E+00"]


def _reread(path):
    r = STEPControl_Reader()
    assert r.ReadFile(str(path)) == 1  # IFSelect_RetDone
    return ST.reader_messages(r.StepModel())


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_names_come_back_intact(tmp_path, name):
    res = build_shell(nets.creased_random())
    model = Model(name, res.groups())
    model.add(f"g {name}", [BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape(), BRepPrimAPI_MakeBox(2.0, 2.0, 3.0).Shape()],
              names=[f"part {name}", f"{name} 2"], layer=f"layer {name}")
    path = export_step(tmp_path / "h.step", model)
    assert _reread(path) == []                     # OCCT's reader: no syntax message, nothing unresolved
    back = ST.read_step(path)                      # XCAF: root, groups, parts by name
    assert back.name == name
    assert [n for n, _ in back.groups[f"g {name}"]] == [f"part {name}", f"{name} 2"]
    c = ST.check_step(path, groups=("surface",), expect_names=ST.step_product_names(model))
    assert c.ok and c.syntax == [] and c.names_missing == [] and c.names_unexpected == []


def test_layers_are_occt_entities_with_hostile_names(tmp_path):
    from OCP.StepVisual import StepVisual_PresentationLayerAssignment
    model = Model("m", [Group("a", [BRepPrimAPI_MakeBox(1.0, 1.0, 1.0).Shape()], layer="lé, (x) 'q'"),
                        Group("b", [BRepPrimAPI_MakeBox(2.0, 1.0, 1.0).Shape()], layer="b\\c")])
    path = export_step(tmp_path / "l.step", model)
    r = STEPControl_Reader()
    r.ReadFile(str(path))
    layers = {p.Name().ToCString(): p.NbAssignedItems()
              for p in ST._typed(r.StepModel(), StepVisual_PresentationLayerAssignment)}
    assert layers == {"lé, (x) 'q'": 1, "b\\c": 1}
    assert ST.reader_messages(r.StepModel()) == []


@pytest.mark.parametrize("name", ["a',b", "x')", "cr\rlf", "esc\\X2\\00E9\\X0\\"])
def test_names_occts_reader_misreads_are_refused(tmp_path, name):
    res = build_shell(nets.creased_random())
    with pytest.raises(ValueError, match="cannot be written to STEP"):
        export_step(tmp_path / "r.step", Model(name, res.groups()))
    with pytest.raises(ValueError, match="cannot be written to STEP"):
        export_step(tmp_path / "r.step", Model("ok", [Group("g", [BRepPrimAPI_MakeBox(1.0, 1.0, 1.0).Shape()],
                                                            names=[name])]))
    assert not (tmp_path / "r.step").exists() and os.listdir(tmp_path) == []


def test_occts_reader_does_misread_an_apostrophe_before_a_comma(tmp_path):
    """Why the refusal: the text OCCT's writer would make for "a',b" ('a'',b', correct ISO
    10303-21) is reported by OCCT's own reader as a syntax error."""
    res = build_shell(nets.creased_random())
    path = export_step(tmp_path / "x.step", Model("aQQb", res.groups()))
    text = open(path, encoding="utf-8").read()
    assert text.count("'aQQb'") >= 1
    open(path, "w", encoding="utf-8").write(text.replace("'aQQb'", "'a'',b'"))
    assert any("syntax" in m.lower() for m in _reread(path))


FREECAD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")

FC_SCRIPT = r'''
import json, os
import FreeCAD, Import
FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Import").SetBool("ReadShapeCompoundMode", False)
doc = FreeCAD.newDocument("d")
Import.insert(os.environ["STEP_FILE"], "d")
shapes = [o.Shape for o in doc.Objects if hasattr(o, "Shape") and not o.Shape.isNull()]
json.dump({"labels": sorted({o.Label for o in doc.Objects}), "valid": bool(shapes) and all(s.isValid() for s in shapes),
           "faces": sum(len(s.Faces) for s in shapes)}, open(os.environ["STEP_REPORT"], "w"))
'''


@pytest.mark.skipif(FREECAD is None, reason="freecadcmd is not installed")
def test_freecad_reads_a_hostile_root_name(tmp_path):
    name = "q\"(x), 'y' é 中 a\\b\nz"
    from cyclidic_cad import CyclidicNet, primitives
    net = CyclidicNet.natural(primitives.torus(nu=4, nv=4))  # one solid: FreeCAD 0.20's compound merge crashes
    path = export_step(tmp_path / "h.step", Model(name, build_shell(net).groups()[:1]))
    (tmp_path / "fc.py").write_text(FC_SCRIPT)
    env = dict(os.environ, STEP_FILE=str(path), STEP_REPORT=str(tmp_path / "r.json"))
    for key in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
        env.pop(key, None)
    proc = subprocess.run([FREECAD, str(tmp_path / "fc.py")], env=env, cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert (tmp_path / "r.json").exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    r = json.loads((tmp_path / "r.json").read_text())
    assert name in r["labels"] and r["valid"] and r["faces"] >= net.mesh.n_faces
