"""Reading the meshes designers bring: OBJ, OFF, PLY and STL into a :class:`PolygonMesh`.

* **OBJ and OFF** are read by the small text parsers below (pure Python, so they also work in
  FreeCAD's Python): polygon faces of any sizes, in file order; a UTF-8 byte-order mark is
  skipped; OBJ's ``a/b/c`` corners, negative (relative) indices and ``\\`` line continuations are
  understood; everything else (``vt``, ``vn``, groups, materials, lines) is ignored.  meshio's
  readers are not used for these two formats because its OFF reader takes triangles only and its
  OBJ reader mishandles negative indices and cannot say on which line a file is broken.
* **PLY and STL** (binary or ASCII) go through `meshio <https://pypi.org/project/meshio/>`_, or
  `trimesh <https://pypi.org/project/trimesh/>`_ when meshio is missing.  meshio keeps PLY's
  polygons (its cell blocks, in file order); trimesh triangulates them.  STL's triangle soup is
  welded (bit-identical corners become one vertex).  Neither library is in FreeCAD's Python:
  there a PLY or STL file raises an error saying to install the ``remesh`` extra.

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
EXTRA = "pip install 'cyclidic-cad[remesh]'  (meshio and trimesh)"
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
        raise InputFileError(f"{path}:{where}{msg}", path=path, face=e.face, vertex=e.vertex) from None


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
def read_off(path, *, tol: Tolerance = DEFAULT_TOLERANCE) -> PolygonMesh:
    """OFF (also COFF, NOFF, CNOFF, STOFF headers; colours, normals and texture coordinates after
    the 3 coordinates are ignored): polygons of any size, 0-based indices."""
    path = os.fspath(path)
    it = ((ln, line.split()) for ln, line in _lines(path))
    it = ((ln, p) for ln, p in it if p)
    try:
        ln, head = next(it)
    except StopIteration:
        raise InputFileError(f"{path}: empty file", path=path) from None
    kw = head[0]
    if not kw.endswith("OFF") or kw.replace("ST", "").replace("C", "").replace("N", "").replace("4", "") != "OFF":
        raise InputFileError(f"{path}:{ln}: expected an OFF header line, got {' '.join(head)!r}", path=path)
    if "4" in kw:
        raise InputFileError(f"{path}:{ln}: 4-D OFF ({kw}) is not supported", path=path)
    counts = head[1:]
    if not counts:
        try:
            ln, counts = next(it)
        except StopIteration:
            raise InputFileError(f"{path}: no vertex/face counts after the header", path=path) from None
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (ValueError, IndexError):
        raise InputFileError(f"{path}:{ln}: expected 'vertices faces edges' counts, got {' '.join(counts)!r}",
                             path=path) from None
    verts = []
    for k in range(nv):
        try:
            ln, p = next(it)
        except StopIteration:
            raise InputFileError(f"{path}: the header announces {nv} vertices, the file ends after {k}", path=path,
                                 vertex=k) from None
        try:
            xyz = [float(x) for x in p[:3]]
        except ValueError:
            raise InputFileError(f"{path}:{ln}: bad coordinates for vertex {k}: {' '.join(p)!r}", path=path,
                                 vertex=k) from None
        if len(xyz) != 3:
            raise InputFileError(f"{path}:{ln}: vertex {k} needs 3 coordinates", path=path, vertex=k)
        if not all(math.isfinite(x) for x in xyz):
            raise InputFileError(f"{path}:{ln}: vertex {k} has a non-finite coordinate {xyz}", path=path, vertex=k)
        verts.append(xyz)
    faces, face_lines = [], []
    for k in range(nf):
        try:
            ln, p = next(it)
        except StopIteration:
            raise InputFileError(f"{path}: the header announces {nf} faces, the file ends after {k}", path=path,
                                 face=k) from None
        try:
            size = int(p[0])
            idx = [int(x) for x in p[1:1 + size]]
        except ValueError:
            raise InputFileError(f"{path}:{ln}: bad face {k}: {' '.join(p)!r}", path=path, face=k) from None
        if size < 3 or len(idx) != size:
            raise InputFileError(f"{path}:{ln}: face {k} announces {size} vertices and lists {len(idx)}; a face needs "
                                 "at least 3", path=path, face=k)
        bad = [i for i in idx if not 0 <= i < nv]
        if bad:
            raise InputFileError(f"{path}:{ln}: face {k} refers to vertex {bad[0]} (0-based) but the file has {nv} "
                                 "vertices", path=path, face=k)
        faces.append(idx)
        face_lines.append(ln)
    if not faces:
        raise InputFileError(f"{path}: no faces", path=path)
    return _build(path, verts, faces, face_lines, tol)


# ---------------------------------------------------------------------- PLY / STL
def _import(name):
    try:
        return __import__(name)
    except ImportError:
        return None


def _read_with_library(path, ext, tol):
    meshio, trimesh = _import("meshio"), None
    if meshio is None:
        trimesh = _import("trimesh")
        if trimesh is None:
            raise InputFileError(f"{path}: reading {ext} files needs meshio or trimesh, which are not installed in this "
                                 f"Python; {EXTRA}; or convert the file to OBJ or OFF", path=path, parameter="source")
    with open(path, "rb") as fh:
        head = fh.read(3)
    tmp = None
    src = path
    if head == BOM:                      # ASCII PLY/STL written with a BOM: the libraries choke on it
        with open(path, "rb") as fh:
            data = fh.read()[3:]
        fd, tmp = tempfile.mkstemp(suffix=ext, dir=os.path.dirname(os.path.abspath(path)))
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        src = tmp
    try:
        if meshio is not None:
            points, faces = _via_meshio(meshio, src, path)
        else:
            points, faces = _via_trimesh(trimesh, src, path)
    finally:
        if tmp is not None:
            os.unlink(tmp)
    if ext == ".stl":
        points, faces = _weld(points, faces)
    if not faces:
        raise InputFileError(f"{path}: no faces", path=path)
    bad = np.nonzero(~np.all(np.isfinite(points), axis=1))[0]
    if bad.size:
        raise InputFileError(f"{path}: vertex {bad[0]} has a non-finite coordinate {points[bad[0]].tolist()}",
                             path=path, vertex=bad[0])
    return _build(path, points, faces, None, tol)


def _via_meshio(meshio, src, path):
    import warnings
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = meshio.read(src)
    except Exception as e:  # meshio raises ReadError, ValueError, IndexError ... on broken files
        raise InputFileError(f"{path}: not a readable mesh file ({type(e).__name__}: {e})", path=path) from None
    faces = []
    for block in m.cells:
        if block.type in ("triangle", "quad") or block.type.startswith("polygon"):
            faces.extend(np.asarray(block.data, dtype=np.int64).tolist())
    return np.asarray(m.points, dtype=float)[:, :3], faces


def _via_trimesh(trimesh, src, path):
    try:
        m = trimesh.load(src, process=False, force="mesh")
    except Exception as e:
        raise InputFileError(f"{path}: not a readable mesh file ({type(e).__name__}: {e})", path=path) from None
    return np.asarray(m.vertices, dtype=float), np.asarray(m.faces, dtype=np.int64).tolist()


def _weld(points, faces):
    """Merge bit-identical vertices (STL stores every triangle's corners separately)."""
    P = np.ascontiguousarray(points, dtype=float)
    uniq, inv = np.unique(P, axis=0, return_inverse=True)
    inv = np.asarray(inv).ravel()
    return uniq, [[int(inv[i]) for i in f] for f in faces]
