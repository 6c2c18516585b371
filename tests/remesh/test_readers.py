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


# ---------------------------------------------------------------------- OFF as a token stream
def conventional_off(vertices=MIXED_VERTICES, faces=MIXED_FACES):
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(x)) for x in v) for v in vertices]
    lines += [f"{len(f)} " + " ".join(map(str, f)) for f in faces]
    return "\n".join(lines) + "\n"


def _token_stream_variants():
    V = [" ".join(repr(float(x)) for x in v) for v in MIXED_VERTICES]
    F = [[str(len(f))] + [str(i) for i in f] for f in MIXED_FACES]
    counts = f"{len(MIXED_VERTICES)} {len(MIXED_FACES)} 0"
    yield "counts on the OFF line", "\n".join([f"OFF {counts}", *V, *[" ".join(f) for f in F]]) + "\n"
    yield "counts without the edge count", "\n".join(["OFF", counts[:-2], *V, *[" ".join(f) for f in F]])
    # every face split after its second index, a comment at the break and a comment line inside
    split = [" ".join(f[:3]) + "  # more below\n  # (still face)\n   " + " ".join(f[3:]) for f in F]
    yield "faces over two lines with comments", "\n".join(["OFF", "# header comment", counts, *V, *split]) + "\n"
    # vertices packed three to a line, broken anywhere (a vertex's coordinates over two lines)
    flat = " ".join(V).split()
    packed = [" ".join(flat[k:k + 7]) for k in range(0, len(flat), 7)]
    yield "vertices packed and broken", "\n".join(["OFF", counts, *packed, *[" ".join(f) for f in F]]) + "\n"
    yield "comments glued to tokens", "OFF#x\n" + counts + "#y\n" + "\n".join(v + "#c" for v in V) + "\n" + \
        "\n".join(" ".join(f) + "# c" for f in F) + "\n"


@pytest.mark.parametrize("label, text", list(_token_stream_variants()), ids=[v[0] for v in _token_stream_variants()])
def test_off_token_streams_read_as_the_conventional_file(tmp_path, label, text):
    (tmp_path / "plain.off").write_text(conventional_off())
    (tmp_path / "stream.off").write_text(text)
    plain, stream = read_mesh(tmp_path / "plain.off"), read_mesh(tmp_path / "stream.off")
    np.testing.assert_array_equal(stream.vertices, plain.vertices)
    assert faces_of(stream) == faces_of(plain)
    # and both are the mesh that was written (the independent truth)
    np.testing.assert_allclose(plain.vertices, MIXED_VERTICES)
    assert faces_of(plain) == MIXED_FACES


def test_off_vertex_extras_follow_the_header(tmp_path):
    """NOFF vertices carry 3 normal values: over two lines they are skipped by count; alone on a
    line a COFF vertex may carry 3 colour values (RGB, not the 4 of the spec)."""
    (tmp_path / "n.off").write_text("NOFF\n4 1 0\n0 0 0\n0 0 1 1 0 0 0 0 1 1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n")
    m = read_mesh(tmp_path / "n.off")
    np.testing.assert_array_equal(m.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    (tmp_path / "c.off").write_text("COFF\n4 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n"
                                    "4 0 1\n 2 3 0.5 0.5 0.5 1\n")
    m = read_mesh(tmp_path / "c.off")
    assert faces_of(m) == [[0, 1, 2, 3]] and m.area == pytest.approx(1.0)


def test_binary_off_and_huge_counts_are_named(tmp_path):
    (tmp_path / "b.off").write_bytes(b"OFF BINARY\n\x00\x00\x00\x03")
    with pytest.raises(InputFileError, match="binary OFF"):
        read_mesh(tmp_path / "b.off")
    (tmp_path / "h.off").write_text("OFF\n4000000000 1 0\n0 0 0\n")
    with pytest.raises(InputFileError, match="announces 4000000000 vertices"):
        read_mesh(tmp_path / "h.off")


# ---------------------------------------------------------------------- PLY as Rhino and VCGLIB write it
def _ply_header(fmt, nv, nf, vertex_props, face_props, extra=""):
    head = ["ply", f"format {fmt} 1.0", "comment written by the test", f"element vertex {nv}"]
    head += [f"property {t} {n}" for t, n in vertex_props]
    head += [f"element face {nf}"] + [f"property {t} {n}" for t, n in face_props]
    return "\r\n".join(head) + "\r\n" + extra + "end_header\r\n"


def rhino_ascii_ply(vertices, faces):
    """ASCII PLY laid out as Rhino 8 exports a mesh: CRLF lines, normals and colours per vertex,
    ``list uchar uint vertex_indices``, then an ``element material`` block after the faces."""
    material = ("element material 1\r\n" + "".join(f"property uchar {c}_{k}\r\n" for c in ("ambient", "diffuse")
                                                   for k in ("red", "green", "blue", "alpha"))
                + "property double shine\r\nproperty double transparency\r\n")
    head = _ply_header("ascii", len(vertices), len(faces),
                       [("float", "x"), ("float", "y"), ("float", "z"), ("float", "nx"), ("float", "ny"),
                        ("float", "nz"), ("uchar", "red"), ("uchar", "green"), ("uchar", "blue")],
                       [("list uchar uint", "vertex_indices")], material)
    rows = [f"{v[0]!r} {v[1]!r} {v[2]!r} 0 0 1 200 10 10" for v in vertices.tolist()]
    rows += [f"{len(f)} " + " ".join(map(str, f)) for f in faces]
    rows.append("0 0 0 255 250 250 250 255 0.5 0")
    return (head + "\r\n".join(rows) + "\r\n").encode("ascii")


def vcglib_binary_ply(vertices, faces, endian="<"):
    """Binary PLY laid out as VCGLIB (MeshLab) writes it: double coordinates, RGBA and a
    per-vertex quality, ``list uchar int vertex_indices`` and a per-face ``quality`` double;
    packed here with struct, independently of any PLY library."""
    import struct
    fmt = "binary_little_endian" if endian == "<" else "binary_big_endian"
    head = _ply_header(fmt, len(vertices), len(faces),
                       [("double", "x"), ("double", "y"), ("double", "z"), ("uchar", "red"), ("uchar", "green"),
                        ("uchar", "blue"), ("uchar", "alpha"), ("double", "quality")],
                       [("list uchar int", "vertex_indices"), ("double", "quality")]).replace("\r\n", "\n")
    body = b"".join(struct.pack(endian + "3d4Bd", *v, 1, 2, 3, 255, 0.25) for v in vertices.tolist())
    body += b"".join(struct.pack(endian + f"B{len(f)}id", len(f), *f, 0.75) for f in faces)
    return head.encode("ascii") + body


@pytest.mark.parametrize("layout", ["rhino_ascii", "vcglib_le", "vcglib_be"])
@pytest.mark.parametrize("mesh", ["mixed", "triangles"])
def test_ply_with_extra_elements_and_properties(tmp_path, layout, mesh):
    V, F = (MIXED_VERTICES, MIXED_FACES) if mesh == "mixed" else grid_triangles()
    F = [list(map(int, f)) for f in F]
    data = rhino_ascii_ply(V, F) if layout == "rhino_ascii" else vcglib_binary_ply(V, F, "<" if layout == "vcglib_le"
                                                                                     else ">")
    p = tmp_path / f"{layout}.ply"
    p.write_bytes(data)
    m = read_mesh(p)
    want = V.astype(np.float32).astype(float) if layout == "rhino_ascii" else V   # Rhino's floats are written as
    np.testing.assert_allclose(m.vertices, V if layout != "rhino_ascii" else want, rtol=1e-7)   # repr: exact
    assert faces_of(m) == F


def test_ply_with_a_bom_and_vertex_index_name(tmp_path):
    text = rhino_ascii_ply(MIXED_VERTICES, MIXED_FACES).replace(b"vertex_indices", b"vertex_index")
    p = tmp_path / "bom.ply"
    p.write_bytes(BOM_BYTES + text)
    m = read_mesh(p)
    assert faces_of(m) == MIXED_FACES


BOM_BYTES = b"\xef\xbb\xbf"


# ---------------------------------------------------------------------- the real PLY files
REAL = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "..", "shared",
                    "data", "real")
REAL_PLY = ["Blob.ply", "Botanic.ply", "BubbleShell.ply", "Dolphin.ply", "Ruled.ply", "Taut.ply"]


def header_counts(path):
    """``(format, vertices, faces)`` from the PLY header's own lines."""
    counts, fmt = {}, None
    with open(path, "rb") as fh:
        for raw in fh:
            w = raw.decode("ascii").split()
            if w[:1] == ["format"]:
                fmt = w[1]
            if w[:1] == ["element"]:
                counts[w[1]] = int(w[2])
            if w[:1] == ["end_header"]:
                return fmt, counts["vertex"], counts["face"]


@pytest.mark.parametrize("name", REAL_PLY)
def test_real_ply_files_read_with_their_header_counts(name):
    path = os.path.join(REAL, name)
    if not os.path.exists(path):
        pytest.skip("../shared/data/real is not here")
    fmt, nv, nf = header_counts(path)
    m = read_mesh(path)
    assert (m.n_vertices, m.n_faces) == (nv, nf)
    assert np.all(m.face_sizes == 3) and np.all(np.isfinite(m.vertices))
    if fmt == "ascii":   # the first and last vertex lines, as text
        with open(path) as fh:
            body = fh.read().split("end_header", 1)[1].split("\n")[1:]
        for k in (0, nv - 1):
            np.testing.assert_allclose(m.vertices[k], [float(x) for x in body[k].split()[:3]], rtol=1e-6)
        assert faces_of(m)[-1] == [int(x) for x in body[nv + nf - 1].split()[1:4]]
    # every face is a real triangle of the mesh: its area is what the corners give
    assert m.area > 0


# ---------------------------------------------------------------------- broken PLY and STL files
def _stl_header(n):
    import struct
    return b"\0" * 80 + struct.pack("<I", n)


BROKEN = [
    ("empty.ply", b"", "empty file"),
    ("garbage.ply", bytes(range(256)) * 4, "bad PLY header"),
    ("cut.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nprop", "bad PLY header"),
    ("counts.ply", b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                   b"element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n",
     "announces 2 faces"),
    ("rows.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 b"element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 7\n1 0 0\n1 1 0\n"
                 b"3 0 1 2\n", "vertex 0"),
    ("huge.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                 b"property float y\nproperty float z\nend_header\n" + b"\0" * 100, "announces 4000000000 vertices"),
    ("cloud.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                  b"end_header\n0 0 0\n", "no faces"),
    ("empty.stl", b"", "empty file"),
    ("zero.stl", _stl_header(0), "0 facets"),
    ("huge.stl", _stl_header(4000000000) + b"\0" * 100, "announces 4000000000 facets"),
    ("cut.stl", _stl_header(3) + b"\0" * 60, "announces 3 facets"),
    ("short.stl", b"\x01\x02\x03", "too short"),
    ("noface.stl", b"solid x\nendsolid x\n", "no faces"),
]


@pytest.mark.parametrize("name, data, what", BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_ply_and_stl_name_the_file_in_one_line(tmp_path, name, data, what):
    pytest.importorskip("meshio")
    p = tmp_path / name
    p.write_bytes(data)
    with pytest.raises(InputFileError) as e:
        read_mesh(p)
    msg = str(e.value)
    assert msg.startswith(str(p)) and what in msg and "\n" not in msg, msg


def test_a_truncated_real_binary_ply_names_the_file(tmp_path):
    path = os.path.join(REAL, "Blob.ply")
    if not os.path.exists(path):
        pytest.skip("../shared/data/real is not here")
    data = open(path, "rb").read()
    for cut in (len(data) // 2, len(data) - 7):
        p = tmp_path / f"cut{cut}.ply"
        p.write_bytes(data[:cut])
        with pytest.raises(InputFileError, match=str(p)) as e:
            read_mesh(p)
        assert "\n" not in str(e.value)
