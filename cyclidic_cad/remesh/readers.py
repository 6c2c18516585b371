"""Reading the meshes designers bring: OBJ, OFF, PLY and STL into a :class:`PolygonMesh`.

* **OBJ and OFF** are read by the small text parsers below (pure Python, so they also work in
  FreeCAD's Python): polygon faces of any sizes, in file order; a UTF-8 byte-order mark is
  skipped; OBJ's ``a/b/c`` corners, negative (relative) indices and ``\\`` line continuations are
  understood; everything else (``vt``, ``vn``, groups, materials, lines) is ignored.  meshio's
  readers are not used for these two formats because its OFF reader takes triangles only and its
  OBJ reader mishandles negative indices and cannot say on which line a file is broken.
* **OFF** is a stream of tokens (Geomview's definition): counts on the header line or after it,
  vertices and faces over several lines, ``#`` comments anywhere (:func:`read_off`).
* **PLY** (binary or ASCII) goes through `plyfile <https://pypi.org/project/plyfile/>`_, which
  reads whatever elements and properties a writer adds (Rhino's ``element material``, VCGLIB's
  per-face ``quality``) and keeps polygons; meshio, tried first before, fails on VCGLIB's binary
  files.  Without plyfile, meshio or trimesh (which triangulates) read it.
* **STL** (binary or ASCII) goes through `meshio <https://pypi.org/project/meshio/>`_, or
  `trimesh <https://pypi.org/project/trimesh/>`_ when meshio is missing; its triangle soup is
  welded (bit-identical corners become one vertex).  None of these libraries is in FreeCAD's
  Python: there a PLY or STL file raises an error saying to install the ``remesh`` extra.
* A PLY header's counts and a binary STL's facet count are checked against the file's size
  before any array is allocated.

Every broken file raises :class:`cyclidic_cad.mesh_io.InputFileError` naming the file and, for
the text parsers, the line, and the face or vertex as the user wrote it (OBJ: 1-based);
a face that makes no mesh (an index out of range, a vertex used twice, zero area) names the face.

>>> import os, tempfile
>>> d = tempfile.mkdtemp(); p = os.path.join(d, "two.off")
>>> _ = open(p, "w").write("OFF\\n5 2 0\\n0 0 0\\n1 0 0\\n1 1 0\\n0 1 0\\n2 .5 0\\n4 0 1 2 3\\n3 1 4 2\\n")
>>> m = read_mesh(p)
>>> m.face_sizes.tolist(), m.is_disk
([4, 3], True)
"""
from __future__ import annotations

import math
import os
import tempfile

import numpy as np

from ..errors import MeshError
from ..mesh_io import InputFileError, _check_file
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .polymesh import PolygonMesh

__all__ = ["read_mesh", "read_obj_polygons", "read_off", "MESH_SUFFIXES", "EXTRA"]

MESH_SUFFIXES = (".obj", ".off", ".ply", ".stl")
EXTRA = "pip install 'cyclidic-cad[remesh]'  (plyfile, meshio and trimesh)"
BOM = b"\xef\xbb\xbf"


def read_mesh(path, *, tol: Tolerance = DEFAULT_TOLERANCE) -> PolygonMesh:
    """Read ``.obj``, ``.off``, ``.ply`` or ``.stl`` (by suffix, case-insensitive) into a
    :class:`PolygonMesh` named after the file."""
    path = os.fspath(path)
    _check_file(path, "mesh file")   # a directory, FIFO or device is named as such, not as missing
    ext = os.path.splitext(path)[1].lower()
    if ext == ".obj":
        return read_obj_polygons(path, tol=tol)
    if ext == ".off":
        return read_off(path, tol=tol)
    if ext in (".ply", ".stl"):
        return _read_with_library(path, ext, tol)
    raise InputFileError(f"{path}: unknown mesh format {ext!r}; readable: {', '.join(MESH_SUFFIXES)}", path=path,
                         parameter="source")


# ---------------------------------------------------------------------- helpers
def _lines(path):
    """``(line number, text)`` with the BOM removed, comments stripped and ``\\`` continuations
    joined (reported at the line they start on)."""
    with open(path, "rb") as fh:
        data = fh.read()
    if data.startswith(BOM):
        data = data[len(BOM):]
    text = data.decode("utf-8", errors="replace")
    pending, start = "", 0
    for ln, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].rstrip()
        if line.endswith("\\"):
            if not pending:
                start = ln
            pending += line[:-1] + " "
            continue
        if pending:
            yield start, pending + line
            pending = ""
        else:
            yield ln, line
    if pending:
        yield start, pending


def _build(path, verts, faces, face_lines, tol, written=None):
    """The PolygonMesh, with mesh errors turned into file errors naming the line (and, for OBJ,
    the face and its indices as written: ``written`` holds them, 1-based)."""
    try:
        return PolygonMesh(np.array(verts, dtype=float).reshape(-1, 3), faces, tol=tol, name=os.path.basename(path))
    except MeshError as e:
        where = ""
        if e.face is not None and face_lines is not None and e.face < len(face_lines):
            where = f"{face_lines[e.face]}: "
        msg = str(e).split(": ", 1)[-1]
        if written is not None and e.face is not None:
            reason = "uses a vertex twice" if "twice" in msg else "has zero area" if "zero area" in msg else msg
            msg = f"face {e.face + 1} (vertices {' '.join(map(str, written[e.face]))} as written) {reason}"
        raise InputFileError(f"{path}:{where or ' '}{msg}", path=path, face=e.face, vertex=e.vertex) from None


# ---------------------------------------------------------------------- OBJ
def read_obj_polygons(path, *, tol: Tolerance = DEFAULT_TOLERANCE) -> PolygonMesh:
    """OBJ ``v`` and ``f`` records (polygons of any size, file order)."""
    path = os.fspath(path)
    verts, faces, face_lines, raw = [], [], [], []
    for ln, line in _lines(path):
        parts = line.split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            try:
                xyz = [float(x) for x in parts[1:4]]
            except ValueError:
                raise InputFileError(f"{path}:{ln}: bad vertex line {line.strip()!r}", path=path,
                                     vertex=len(verts)) from None
            if len(xyz) != 3:
                raise InputFileError(f"{path}:{ln}: vertex {len(verts) + 1} needs 3 coordinates, got {len(xyz)}",
                                     path=path, vertex=len(verts))
            if not all(math.isfinite(x) for x in xyz):
                raise InputFileError(f"{path}:{ln}: vertex {len(verts) + 1} has a non-finite coordinate {xyz}",
                                     path=path, vertex=len(verts))
            verts.append(xyz)
        elif tag == "f":
            try:
                written = [int(p.split("/")[0]) for p in parts[1:]]
            except ValueError:
                raise InputFileError(f"{path}:{ln}: bad face line {line.strip()!r}", path=path,
                                     face=len(faces)) from None
            if len(written) < 3:
                raise InputFileError(f"{path}:{ln}: face {len(faces) + 1} has {len(written)} vertices; a face needs "
                                     "at least 3", path=path, face=len(faces))
            n = len(verts)
            idx = []
            for w in written:
                if w == 0:
                    raise InputFileError(f"{path}:{ln}: face {len(faces) + 1} uses vertex index 0; OBJ indices start "
                                         "at 1", path=path, face=len(faces))
                idx.append(w - 1 if w > 0 else n + w)       # negative: relative to the vertices so far
                if w < 0 and n + w < 0:
                    raise InputFileError(f"{path}:{ln}: face {len(faces) + 1} uses relative index {w} but only {n} "
                                         "vertices precede it", path=path, face=len(faces))
            faces.append(idx)
            raw.append(written)
            face_lines.append(ln)
    if not faces:
        raise InputFileError(f"{path}: no faces found (no 'f' lines)", path=path)
    n = len(verts)
    for k, (idx, written) in enumerate(zip(faces, raw)):
        for i, w in zip(idx, written):
            if i >= n:
                raise InputFileError(f"{path}:{face_lines[k]}: face {k + 1} refers to vertex {w} (as written, 1-based) "
                                     f"but the file has {n} vertices", path=path, face=k)
    return _build(path, verts, faces, face_lines, tol, written=raw)


# ---------------------------------------------------------------------- OFF
def _off_tokens(path):
    """``(tokens, line numbers)`` of an OFF file: whitespace-separated words, ``#`` comments
    dropped wherever they start."""
    toks, lines = [], []
    for ln, line in _lines(path):
        for t in line.split():
            toks.append(t)
            lines.append(ln)
    return toks, lines


def read_off(path, *, tol: Tolerance = DEFAULT_TOLERANCE) -> PolygonMesh:
    """OFF (also COFF, NOFF, CNOFF, STOFF headers) read as the stream of tokens it is (Geomview's
    definition): the counts on the header line or after it, a vertex's values or a face's indices
    may run over several lines, ``#`` comments anywhere.  A vertex is 3 coordinates, then 3
    normal (N), 4 colour (C) and 2 texture (ST) values, as the header says; a COFF vertex alone
    on its line may have a colour of 3 values (as many writers put there) instead of 4.  A face is its size and indices; what follows the last index on its line (a colour)
    is skipped.  Polygons of any size, 0-based indices."""
    path = os.fspath(path)
    toks, lines = _off_tokens(path)
    if not toks:
        raise InputFileError(f"{path}: empty file", path=path)
    n = len(toks)
    kw = toks[0]
    if not kw.endswith("OFF") or kw.replace("ST", "").replace("C", "").replace("N", "").replace("4", "") != "OFF":
        head = " ".join(t for t, ln in zip(toks[:8], lines) if ln == lines[0])
        raise InputFileError(f"{path}:{lines[0]}: expected an OFF header line, got {head!r}", path=path)
    if "4" in kw:
        raise InputFileError(f"{path}:{lines[0]}: 4-D OFF ({kw}) is not supported", path=path)
    if n > 1 and toks[1].upper() == "BINARY":
        raise InputFileError(f"{path}:{lines[0]}: binary OFF is not supported; write it as text OFF, OBJ or PLY",
                             path=path)
    if n < 3:
        raise InputFileError(f"{path}: no vertex/face counts after the header", path=path)
    try:
        nv, nf = int(toks[1]), int(toks[2])
        if nv < 0 or nf < 0:
            raise ValueError
    except ValueError:
        raise InputFileError(f"{path}:{lines[1]}: expected 'vertices faces edges' counts, got "
                             f"{' '.join(toks[1:4])!r}", path=path) from None
    i = 3
    # the edge count: on the counts' line (or alone on the next line); OFF writers that leave it
    # out are read too
    if i < n and (lines[i] == lines[2] or (lines.count(lines[i]) == 1 and toks[i].isdigit())):
        i += 1
    if nv > n or nf > n:
        raise InputFileError(f"{path}:{lines[1]}: the header announces {nv} vertices and {nf} faces, more than the "
                             f"{n} values in the file", path=path)

    stride = 3 + 3 * ("N" in kw) + 4 * ("C" in kw) + 2 * ("ST" in kw)

    def rest_of_line(j):
        """The index of the first token after the line of token ``j - 1``."""
        last = lines[j - 1]
        while j < n and lines[j] == last:
            j += 1
        return j

    verts = np.empty((nv, 3))
    for k in range(nv):
        if i + 3 > n:
            raise InputFileError(f"{path}: the header announces {nv} vertices, the file ends after {k}", path=path,
                                 vertex=k)
        try:
            xyz = [float(x) for x in toks[i:i + 3]]
        except ValueError:
            raise InputFileError(f"{path}:{lines[i]}: bad coordinates for vertex {k}: {' '.join(toks[i:i + 3])!r}",
                                 path=path, vertex=k) from None
        if not all(math.isfinite(x) for x in xyz):
            raise InputFileError(f"{path}:{lines[i]}: vertex {k} has a non-finite coordinate {xyz}", path=path,
                                 vertex=k)
        verts[k] = xyz
        on_line = rest_of_line(i + 1) - i
        if (i == 0 or lines[i - 1] != lines[i]) and (on_line == stride or "C" in kw and 3 <= on_line <= stride):
            i += on_line                     # a vertex line (a colour of 3 or 4 values)
        else:
            i += stride                      # vertices running over lines, or several on one line

    faces, face_lines = [], []
    for k in range(nf):
        if i >= n:
            raise InputFileError(f"{path}: the header announces {nf} faces, the file ends after {k}", path=path,
                                 face=k)
        ln = lines[i]
        try:
            size = int(toks[i])
        except ValueError:
            raise InputFileError(f"{path}:{ln}: bad face {k}: {toks[i]!r} is not a vertex count", path=path,
                                 face=k) from None
        try:
            idx = [int(x) for x in toks[i + 1:i + 1 + max(size, 0)]]
        except ValueError:
            raise InputFileError(f"{path}:{ln}: bad face {k}: {' '.join(toks[i:i + 1 + min(size, 12)])!r}",
                                 path=path, face=k) from None
        if size < 3 or len(idx) != size:
            raise InputFileError(f"{path}:{ln}: face {k} announces {size} vertices and lists {len(idx)}; a face needs "
                                 "at least 3", path=path, face=k)
        bad = [j for j in idx if not 0 <= j < nv]
        if bad:
            raise InputFileError(f"{path}:{ln}: face {k} refers to vertex {bad[0]} (0-based) but the file has {nv} "
                                 "vertices", path=path, face=k)
        faces.append(idx)
        face_lines.append(ln)
        i = rest_of_line(i + 1 + size)
    if not faces:
        raise InputFileError(f"{path}: no faces", path=path)
    if i < n:
        raise InputFileError(f"{path}:{lines[i]}: the file goes on after the {nf} faces its header announces "
                             f"({' '.join(toks[i:i + 6])!r}...): a count is wrong, or a face is extra", path=path)
    return _build(path, verts, faces, face_lines, tol)


# ---------------------------------------------------------------------- PLY / STL
def _import(name):
    try:
        return __import__(name)
    except ImportError:
        return None


def _one_line(exc, limit=200) -> str:
    """A library's exception as one short line (numpy's messages run over several)."""
    text = " ".join(str(exc).split())
    return (text[:limit] + " ...") if len(text) > limit else text


def _read_with_library(path, ext, tol):
    with open(path, "rb") as fh:
        data = fh.read()
    if data.startswith(BOM):             # ASCII PLY/STL written with a BOM: the libraries choke on it
        data = data[len(BOM):]
    if not data:
        raise InputFileError(f"{path}: empty file, not {'a PLY' if ext == '.ply' else 'an STL'} file", path=path,
                             parameter="source")
    if ext == ".ply":
        points, faces = _read_ply(path, data)
    else:
        points, faces = _read_stl(path, data)
    if len(faces) == 0:
        raise InputFileError(f"{path}: no faces", path=path)
    bad = np.nonzero(~np.all(np.isfinite(points), axis=1))[0]
    if bad.size:
        raise InputFileError(f"{path}: vertex {bad[0]} has a non-finite coordinate {points[bad[0]].tolist()}",
                             path=path, vertex=bad[0])
    return _build(path, points, faces, None, tol)


def _libraries(path, ext, names):
    mods = [(n, _import(n)) for n in names]
    mods = [(n, m) for n, m in mods if m is not None]
    if not mods:
        raise InputFileError(f"{path}: reading {ext} files needs {' or '.join(names)}, which "
                             f"{'is' if len(names) == 1 else 'are'} not installed in this Python; {EXTRA}; or convert "
                             "the file to OBJ or OFF", path=path, parameter="source")
    return mods[0]


def _with_source(path, data, ext, read):
    """``read(src)`` on the file itself, or on a temporary copy of ``data`` when the file's bytes
    were changed (a BOM dropped)."""
    with open(path, "rb") as fh:
        same = fh.read(len(BOM)) != BOM
    if same:
        return read(path)
    fd, tmp = tempfile.mkstemp(suffix=ext)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        return read(tmp)
    finally:
        os.unlink(tmp)


# ------------------------------------------------------------ PLY
#: bytes of PLY's scalar types
_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
              "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}


def _ply_header(path, data):
    """A lenient look at a PLY header: ``(format, header bytes, [(element, count, row bytes or None
    when the row holds a list, [(property, type, list count type or None)])])``, or ``None`` when
    it cannot be parsed (the reader then names the bad header line).  Refuses a header whose
    counts cannot fit in the file (a binary row takes at least its fixed-size properties' bytes,
    an ASCII row at least 2 bytes a property) before a library allocates arrays for them."""
    end = data.find(b"end_header", 0, 1 << 20)
    if end < 0:
        return None
    nl = data.find(b"\n", end)
    head = nl + 1 if nl >= 0 else len(data)
    body = len(data) - head
    fmt, elements = "", []
    for line in data[:end].decode("latin-1").splitlines():
        w = line.split()
        if len(w) >= 2 and w[0] == "format":
            fmt = w[1]
        elif len(w) == 3 and w[0] == "element":
            try:
                elements.append((w[1], int(w[2]), []))
            except ValueError:
                return None
        elif w and w[0] == "property" and elements:
            if len(w) == 5 and w[1] == "list":
                elements[-1][2].append((w[4], w[3], w[2]))
            elif len(w) == 3:
                elements[-1][2].append((w[2], w[1], None))
            else:
                return None
    binary = fmt.startswith("binary")
    out, need = [], 0
    for name, count, props in elements:
        sizes = [_PLY_SIZES.get(c or t) for _, t, c in props]
        if None in sizes:
            return None
        least = sum(sizes) if binary else 2 * len(props)
        need += count * max(least, 1)
        if need - (0 if binary else 1) > body:      # the last ASCII row may lack its newline
            what = {"vertex": "vertices", "face": "faces"}.get(name, f"'{name}' elements")
            raise InputFileError(f"{path}: the PLY header announces {count} {what}, which take at least "
                                 f"{need} bytes, but the file has {body} bytes after its header (truncated, or the "
                                 "counts are wrong)", path=path, parameter="source")
        out.append((name, count, None if any(c for _, _, c in props) else sum(sizes), props))
    return fmt, head, out


def _ply_list_length(data, header, key):
    """The length of the first face's ``key`` list in a binary PLY whose rows before it have
    fixed sizes (``None`` otherwise): reading with that length known lets plyfile map the faces
    as one array instead of parsing them row by row (0.03 s instead of 3.4 s for 400 000
    triangles); a file whose faces differ in size is then read row by row."""
    fmt, offset, elements = header
    if not fmt.startswith("binary"):
        return None
    order = "<" if fmt == "binary_little_endian" else ">"
    for name, count, row, props in elements:
        if name == "face":
            for prop, ptype, ctype in props:
                if prop == key:
                    dt = np.dtype(order + {1: "u1", 2: "u2", 4: "u4"}[_PLY_SIZES[ctype]])
                    if count == 0 or offset + dt.itemsize > len(data):
                        return None
                    return int(np.frombuffer(data[offset:offset + dt.itemsize], dtype=dt)[0])
                if ctype is not None:      # another list before the indices: its size varies
                    return None
                offset += _PLY_SIZES[ptype]
            return None
        if row is None:
            return None
        offset += count * row
    return None


def _read_ply(path, data):
    name, lib = _libraries(path, ".ply", ("plyfile", "meshio", "trimesh"))
    header = _ply_header(path, data)
    if name != "plyfile":
        return _with_source(path, data, ".ply", lambda src: (_via_meshio if name == "meshio" else _via_trimesh)(
            lib, src, path))
    import io
    ply = None
    face_props = next((props for n, _, _, props in header[2] if n == "face"), []) if header else []
    lists = [p for p, _, c in face_props if c is not None]
    key = next((k for k in ("vertex_indices", "vertex_index") if k in lists), lists[0] if len(lists) == 1 else None)
    with open(path, "rb") as fh:
        as_is = fh.read(len(BOM)) != BOM     # the offsets in data are the file's own (no BOM dropped)
    k = _ply_list_length(data, header, key) if header and key and as_is else None
    if k is not None:
        try:
            ply = lib.PlyData.read(path, known_list_len={"face": {key: k}})
            ply["face"].data[key]          # the faces as one (m, k) array
        except Exception:  # noqa: BLE001 - faces of several sizes, or a broken file: read again row by row
            ply = None
    if ply is None:
        try:
            ply = lib.PlyData.read(io.BytesIO(data))
        except lib.PlyHeaderParseError as e:
            where = f"{path}:{e.line}" if e.line else path
            raise InputFileError(f"{where}: bad PLY header: {_one_line(e.message)}", path=path,
                                 parameter="source") from None
        except lib.PlyElementParseError as e:
            what = f"{e.element.name} {e.row}" if e.element is not None and e.row is not None else "data"
            prop = f", property {e.prop.name!r}" if e.prop is not None else ""
            raise InputFileError(f"{path}: PLY {what}{prop}: {_one_line(e.message)} (the header's counts or "
                                 "property types do not match the data)", path=path, parameter="source") from None
        except (ValueError, TypeError, IndexError, KeyError, EOFError, UnicodeDecodeError, OverflowError) as e:
            raise InputFileError(f"{path}: not a readable PLY file ({type(e).__name__}: {_one_line(e)})", path=path,
                                 parameter="source") from None
    names = [el.name for el in ply.elements]
    if "vertex" not in names:
        raise InputFileError(f"{path}: the PLY header has no 'element vertex' (elements: {', '.join(names) or 'none'})",
                             path=path, parameter="source")
    vert = ply["vertex"].data
    missing = [c for c in "xyz" if c not in (vert.dtype.names or ())]
    if missing:
        raise InputFileError(f"{path}: the PLY vertices have no {'/'.join(missing)} property", path=path,
                             parameter="source")
    points = np.stack([np.asarray(vert[c], dtype=float) for c in "xyz"], axis=1).reshape(-1, 3)
    if "face" not in names:
        raise InputFileError(f"{path}: no faces (the PLY header has no 'element face': a point cloud?)", path=path,
                             parameter="source")
    face = ply["face"]
    lists = [p.name for p in face.properties if isinstance(p, lib.PlyListProperty)]
    key = next((k for k in ("vertex_indices", "vertex_index") if k in lists), lists[0] if len(lists) == 1 else None)
    if key is None:
        raise InputFileError(f"{path}: the PLY faces have no 'vertex_indices' list property (lists: "
                             f"{', '.join(lists) or 'none'})", path=path, parameter="source")
    rows = face.data[key]
    if len(rows) == 0:
        return points, []
    if rows.dtype != object and rows.ndim == 2:
        return points, np.asarray(rows, dtype=np.int64)
    sizes = np.fromiter((len(r) for r in rows), dtype=np.int64, count=len(rows))
    if np.all(sizes == sizes[0]) and sizes[0] >= 3:
        faces = np.stack([np.asarray(r) for r in rows]).astype(np.int64)
    else:
        faces = [np.asarray(r, dtype=np.int64) for r in rows]
    return points, faces


# ------------------------------------------------------------ STL
def _stl_size_check(path, data):
    """Binary STL is an 80-byte header, a facet count and 50 bytes a facet: refuse a file whose
    size does not match its count (truncated, or not STL) unless it reads as ASCII STL."""
    ascii_ = data[:5].lower() == b"solid"
    if len(data) >= 84:
        n = int(np.frombuffer(data[80:84], dtype="<u4")[0])
        if len(data) == 84 + 50 * n:
            return n
    else:
        n = None
    if ascii_:
        return None
    if n is None:
        raise InputFileError(f"{path}: {len(data)} bytes is too short for a binary STL file (an 80-byte header "
                             "and a facet count) and the file does not start with 'solid' (ASCII STL)", path=path,
                             parameter="source")
    raise InputFileError(f"{path}: the binary STL header announces {n} facets ({84 + 50 * n} bytes) but the file has "
                         f"{len(data)} bytes (truncated, or not an STL file)", path=path, parameter="source")


def _read_stl(path, data):
    name, lib = _libraries(path, ".stl", ("meshio", "trimesh"))
    n = _stl_size_check(path, data)
    if n == 0:
        raise InputFileError(f"{path}: no faces (the binary STL has 0 facets)", path=path)
    reader = _via_meshio if name == "meshio" else _via_trimesh
    points, faces = _with_source(path, data, ".stl", lambda src: reader(lib, src, path, "STL"))
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(faces) == 0:
        raise InputFileError(f"{path}: no faces (no facets in the STL file)", path=path)
    return _weld(points, faces)


def _via_meshio(meshio, src, path, kind="PLY"):
    import contextlib
    import io
    import warnings
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):   # meshio prints its complaints
            warnings.simplefilter("ignore")
            m = meshio.read(src)
    except Exception as e:  # meshio raises ReadError, ValueError, IndexError ... on broken files
        raise InputFileError(f"{path}: not a readable {kind} file ({type(e).__name__}: {_one_line(e)})",
                             path=path) from None
    faces = []
    for block in m.cells:
        if block.type in ("triangle", "quad") or block.type.startswith("polygon"):
            faces.extend(np.asarray(block.data, dtype=np.int64).tolist())
    points = np.asarray(m.points, dtype=float)
    return (points.reshape(len(points), -1)[:, :3] if points.size else np.empty((0, 3))), faces


def _via_trimesh(trimesh, src, path, kind="PLY"):
    try:
        m = trimesh.load(src, process=False, force="mesh")
    except Exception as e:
        raise InputFileError(f"{path}: not a readable {kind} file ({type(e).__name__}: {_one_line(e)})",
                             path=path) from None
    return np.asarray(m.vertices, dtype=float).reshape(-1, 3), np.asarray(m.faces, dtype=np.int64).tolist()


def _weld(points, faces):
    """Merge bit-identical vertices (STL stores every triangle's corners separately)."""
    P = np.ascontiguousarray(points, dtype=float)
    uniq, inv = np.unique(P, axis=0, return_inverse=True)
    inv = np.asarray(inv).ravel()
    return uniq, [[int(inv[i]) for i in f] for f in faces]
