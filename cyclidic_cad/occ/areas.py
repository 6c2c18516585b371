"""The faces of a CAD file as areas and triangles: what a build's coverage is measured against.

``cyclidic-cad build x.step`` remeshes one face of the file (``--face``); its coverage is the
share of the *whole file's* area the net covers, and the picture draws every face of the file in
grey behind the net.  :func:`file_faces` reads each face's area (OCCT's
``BRepGProp::SurfaceProperties``, through :func:`cyclidic_cad.occ.surfaces.read_faces`) and, on
request, a tessellation of it (``BRepMesh_IncrementalMesh``).

Lengths as in :func:`~cyclidic_cad.occ.surfaces.read_faces`: STEP and IGES coordinates in
``unit`` (``"mm"`` or ``"m"``), areas in ``unit`` squared; BREP as it is.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

__all__ = ["FileFace", "file_faces", "face_index"]


@dataclass
class FileFace:
    """One face of a CAD file: ``index`` (file order), ``name`` (or None), ``area`` and, if asked,
    ``triangles: (k, 3, 3) float`` (its tessellation, placed as in the file)."""

    index: int
    name: str | None
    area: float
    triangles: np.ndarray = field(default=None, repr=False)


def _triangles(face, deflection: float) -> np.ndarray:
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopLoc import TopLoc_Location
    BRepMesh_IncrementalMesh(face, deflection, False, 0.3, True)
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face, loc)
    if tri is None:
        return np.zeros((0, 3, 3))
    trsf = loc.Transformation()
    P = np.array([[p.X(), p.Y(), p.Z()] for p in (tri.Node(i).Transformed(trsf)
                                                  for i in range(1, tri.NbNodes() + 1))], dtype=float)
    T = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)], dtype=np.int64).reshape(-1, 3)
    return P[T - 1] if len(T) else np.zeros((0, 3, 3))


def file_faces(path, unit: str = "mm", triangles: bool = False, deflection: float | None = None) -> list:
    """``list[FileFace]``: every face of the STEP/IGES/BREP file ``path`` (the order and indices of
    :func:`~cyclidic_cad.occ.surfaces.read_faces`, which ``--face`` uses) with its area; with
    ``triangles``, a tessellation of each face to ``deflection`` (default: 1/100 of the largest
    face's size, estimated from its area)."""
    from .surfaces import read_faces
    infos = read_faces(path, unit)
    out = [FileFace(f.index, f.name, float(f.area)) for f in infos]
    if triangles and infos:
        d = deflection if deflection is not None else max(np.sqrt(max(f.area for f in out)), 1e-300) / 100
        for f, info in zip(out, infos):
            f.triangles = _triangles(info.shape, d)
    return out


def face_index(faces: list, face) -> int:
    """The index in ``faces`` (a :func:`file_faces` list) of ``face``, an index (negative from the
    end) or a name, chosen the way :func:`~cyclidic_cad.occ.surfaces.read_surface` chooses it
    (an exact name first, then ignoring case); ``ValueError`` if there is none."""
    n = len(faces)
    if isinstance(face, (int, np.integer)) and not isinstance(face, bool):
        if -n <= int(face) < n:
            return int(face) % n
        raise ValueError(f"no face {face} among {n}")
    hits = [f.index for f in faces if f.name == face] or \
        [f.index for f in faces if f.name and isinstance(face, str) and f.name.casefold() == face.casefold()]
    if not hits:
        raise ValueError(f"no face named {face!r} in {os.fspath(getattr(faces, 'path', ''))}")
    return hits[0]
