import json
import os

import numpy as np
import pytest

from cyclidic_cad import Crease, CyclidicInputError, Frame, primitives
from cyclidic_cad.mesh_io import SCHEMA_PATH, read_json, read_obj, read_source, write_json, write_obj


def test_obj_round_trip_is_exact(tmp_path):
    m = primitives.torus(R=3.123456789, r=1 / 3, nu=7, nv=5)
    p = tmp_path / "t.obj"
    write_obj(m, p)
    m2 = read_obj(p)
    assert np.array_equal(m2.vertices, m.vertices) and np.array_equal(m2.faces, m.faces)
    assert sorted(os.listdir(tmp_path)) == ["t.obj"]


def test_json_round_trip_is_exact(tmp_path):
    m = primitives.torus(nu=4, nv=4, u_range=(0, 1.7), v_range=(0, 1.7))
    fr = Frame(1, int(m.faces[1, 2]), [0.1, 0.2, 0.9], None)
    cr = [Crease([(5, 6), (6, 7)], 0.123)]
    p = tmp_path / "n.json"
    write_json(p, m, fr, cr, unit="mm")
    s = read_json(p)
    assert np.array_equal(s.mesh.vertices, m.vertices) and np.array_equal(s.mesh.faces, m.faces)
    assert s.frame == fr and s.unit == "mm"
    assert s.creases[0].edges == ((5, 6), (6, 7)) and s.creases[0].angle == pytest.approx(0.123, abs=1e-15)


def write(tmp_path, text):
    p = tmp_path / "in.json"
    p.write_text(text)
    return p


def test_json_errors_name_the_place(tmp_path):
    with pytest.raises(CyclidicInputError, match=r"in.json:1:\d+: malformed JSON"):
        read_json(write(tmp_path, '{"vertices": [[0,0,0]], '))
    with pytest.raises(CyclidicInputError, match="missing field 'faces'"):
        read_json(write(tmp_path, '{"vertices": [[0,0,0]]}'))
    with pytest.raises(CyclidicInputError) as ei:
        read_json(write(tmp_path, '{"vertices": [[0,0,0],[1,0,0],[1,1,NaN],[0,1,0]], "faces": [[0,1,2,3]]}'))
    assert ei.value.vertex == 2 and "non-finite" in str(ei.value)
    with pytest.raises(CyclidicInputError, match=r"faces\[0\] must be a list of 4"):
        read_json(write(tmp_path, '{"vertices": [[0,0,0],[1,0,0],[1,1,0]], "faces": [[0,1,2]]}'))
    with pytest.raises(CyclidicInputError, match="unknown field"):
        read_json(write(tmp_path, '{"vertices": [[0,0,0]], "faces": [[0,0,0,0]], "colour": 1}'))
    with pytest.raises(CyclidicInputError, match="'unit' must be one of"):
        read_json(write(tmp_path, '{"vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "faces": [[0,1,2,3]],'
                                  ' "unit": "ft"}'))
    with pytest.raises(CyclidicInputError, match="no such file"):
        read_source(tmp_path / "missing.json")
    with pytest.raises(CyclidicInputError, match="unknown input format"):
        read_source(write(tmp_path, "x").with_suffix(".stl"))


def test_obj_errors_name_the_line(tmp_path):
    p = tmp_path / "a.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n")
    with pytest.raises(CyclidicInputError, match=r"a.obj:4: face 1 has 3 vertices"):
        read_obj(p)


def test_schema_is_valid_and_accepts_what_we_write(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.load(open(SCHEMA_PATH))
    jsonschema.Draft202012Validator.check_schema(schema)
    m = primitives.torus(nu=3, nv=3, u_range=(0, 1), v_range=(0, 1))
    p = tmp_path / "n.json"
    write_json(p, m, Frame(0, 0, [0, 0, 1], [1, 0, 0]), [Crease([(4, 5)], 0.1)])
    jsonschema.validate(json.load(open(p)), schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"vertices": [[0, 0]], "faces": [[0, 1, 2, 3]]}, schema)
