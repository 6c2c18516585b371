"""read_mesh: files written by meshio and trimesh themselves (tests/remesh/data, made by
make_data.py), hand-written OFF and OBJ with mixed polygons, BOMs and broken files."""
import os

import numpy as np
import pytest

from cyclidic_cad.mesh_io import InputFileError
from cyclidic_cad.remesh import readers
from cyclidic_cad.remesh.readers import read_mesh

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")

# a 3 x 2 patch: quads, two triangles and a pentagon, one boundary loop (a disk)
MIXED_VERTICES = np.array([[0, 0, 0], [1, 0, 0.1], [2, 0, 0], [3, 0, 0.2],
                           [0, 1, 0], [1, 1, 0.3], [2, 1, 0], [3, 1, 0.1],
                           [0, 2, 0.1], [1, 2, 0], [2, 2, 0.2], [3, 2, 0], [2.5, 2.5, 0.1]], float)
MIXED_FACES = [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7], [2, 7, 6], [4, 5, 9, 8], [5, 6, 10, 9],
               [6, 7, 11, 12, 10]]


def grid_triangles(n=5):
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0.2 * (x * y).ravel()], 1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return V, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def faces_of(m):
    return [f.tolist() for f in m.faces]


# ---------------------------------------------------------------------- library-written files
@pytest.mark.parametrize("name", ["mixed_meshio.ply", "mixed_meshio_binary.ply", "mixed_meshio.obj"])
def test_meshio_written_polygons_survive(name):
    pytest.importorskip("meshio")
    m = read_mesh(os.path.join(DATA, name))
    np.testing.assert_allclose(m.vertices, MIXED_VERTICES)
    assert faces_of(m) == MIXED_FACES
    assert m.is_disk and m.name == name


@pytest.mark.parametrize("name", ["grid_trimesh.stl", "grid_meshio_ascii.stl", "grid_trimesh.ply"])
def test_triangle_files_are_welded_into_a_disk(name):
    pytest.importorskip("meshio")
    V, T = grid_triangles()
    m = read_mesh(os.path.join(DATA, name))
    assert m.n_vertices == len(V) and m.n_faces == len(T) and m.is_disk
    # the same triangles, vertex for vertex (up to STL's float32 and the welded numbering)
    got = np.sort(np.round(m.vertices[m.triangles()], 5).reshape(len(T), -1), axis=0)
    want = np.sort(np.round(V[T].astype(np.float32).astype(float), 5).reshape(len(T), -1), axis=0)
    np.testing.assert_allclose(np.sort(got.reshape(-1, 9), axis=0), np.sort(want.reshape(-1, 9), axis=0),
                               atol=1e-5)
    assert m.area == pytest.approx(sum(0.5 * np.linalg.norm(np.cross(V[b] - V[a], V[c] - V[a])) for a, b, c in T),
                                   rel=1e-5)


def test_trimesh_reads_when_meshio_is_missing(monkeypatch):
    pytest.importorskip("trimesh")
    real = readers._import
    monkeypatch.setattr(readers, "_import", lambda name: None if name == "meshio" else real(name))
    m = read_mesh(os.path.join(DATA, "grid_trimesh.stl"))
    assert m.is_disk and m.n_faces == 32


def test_missing_libraries_name_the_extra(monkeypatch):
    monkeypatch.setattr(readers, "_import", lambda name: None)
    with pytest.raises(InputFileError, match=r"remesh") as e:
        read_mesh(os.path.join(DATA, "grid_trimesh.stl"))
    assert "grid_trimesh.stl" in str(e.value)
    # OBJ and OFF need no library
    assert read_mesh(os.path.join(DATA, "mixed_meshio.obj")).n_faces == len(MIXED_FACES)


# ---------------------------------------------------------------------- hand-written OFF / OBJ
def off_text():
    lines = ["OFF", "# a comment line", f"{len(MIXED_VERTICES)} {len(MIXED_FACES)} 0"]
    lines += [" ".join(repr(float(x)) for x in v) for v in MIXED_VERTICES]
    lines += [f"{len(f)} " + " ".join(map(str, f)) + ("  255 0 0" if len(f) == 5 else "") for f in MIXED_FACES]
    return "\n".join(lines) + "\n"


def test_hand_written_off_with_mixed_polygons_and_bom(tmp_path):
    for bom in (b"", b"\xef\xbb\xbf"):
        p = tmp_path / f"mixed{len(bom)}.off"
        p.write_bytes(bom + off_text().encode())
        m = read_mesh(p)
        np.testing.assert_allclose(m.vertices, MIXED_VERTICES)
        assert faces_of(m) == MIXED_FACES
        assert m.face_sizes.tolist() == [4, 4, 3, 3, 4, 4, 5]


def test_off_header_with_counts_and_colours(tmp_path):
    p = tmp_path / "c.off"
    p.write_text("COFF 4 1 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n1 1 0 1 0 0 1\n0 1 0 1 0 0 1\n4 0 1 2 3\n")
    m = read_mesh(p)
    assert m.n_faces == 1 and m.area == pytest.approx(1.0)


def test_obj_with_bom_negative_indices_slashes_and_continuation(tmp_path):
    text = ("\ufeff# OBJ by hand\nmtllib x.mtl\no roof\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/1 3/1/1 \\\n 4/1/1\n"
            "v 2 0.5 0\n"
            "f -4 -1 -3\n")                           # vertices 2, 5, 3 (1-based)
    p = tmp_path / "hand.obj"
    p.write_text(text, encoding="utf-8")
    m = read_mesh(p)
    assert faces_of(m) == [[0, 1, 2, 3], [1, 4, 2]]
    assert m.is_disk


@pytest.mark.parametrize("text, line, what", [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 12\n", 5, "vertex 12 (as written, 1-based)"),
    ("v 0 0 0\nv 1 0 x\n", 2, "bad vertex line"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "face 1 has 2 vertices"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 2\n", 5, "face 2 (vertices 3 2 2 as written) uses a vertex twice"),
    ("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", 4, "face 1 (vertices 1 2 3 as written) has zero area"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -7\n", 4, "relative index -7"),
    ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "non-finite"),
])
def test_broken_obj_names_file_line_and_face(tmp_path, text, line, what):
    p = tmp_path / "broken.obj"
    p.write_text(text)
    with pytest.raises(InputFileError) as e:
        read_mesh(p)
    assert f"{p}:{line}:" in str(e.value) and what in str(e.value)
    assert e.value.path == str(p)


@pytest.mark.parametrize("text, what", [
    ("PLY\n3 1 0\n", "expected an OFF header"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n", "announces 3 vertices"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "face 0 refers to vertex 5"),
    ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "announces 2 faces"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "announces 4 vertices and lists 3"),
])
def test_broken_off(tmp_path, text, what):
    p = tmp_path / "broken.off"
    p.write_text(text)
    with pytest.raises(InputFileError, match=str(p)) as e:
        read_mesh(p)
    assert what in str(e.value)


def test_broken_binary_files_and_unknown_suffix(tmp_path):
    pytest.importorskip("meshio")
    p = tmp_path / "junk.ply"
    p.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(InputFileError, match="junk.ply"):
        read_mesh(p)
    q = tmp_path / "a.dxf"
    q.write_text("0\n")
    with pytest.raises(InputFileError, match="unknown mesh format"):
        read_mesh(q)
    with pytest.raises(InputFileError, match="no such file"):
        read_mesh(tmp_path / "missing.obj")
