"""Clash check of a fabrication model with OCCT Booleans.

Candidate pairs come from the core's box index (:func:`cyclidic_cad.fabrication.clashes.candidate_pairs`);
pairs that a face plane provably separates are cleared without a Boolean
(:func:`~cyclidic_cad.fabrication.clashes.separated`); every other pair gets
``BRepAlgoAPI_Common`` and the volume of the result.  ``exact=True`` runs the Boolean on every
candidate pair.  :func:`contact_area` measures the common face area of two touching solids
(coplanar faces with opposite normals, ``BRepAlgoAPI_Common`` of the two faces).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepGProp import BRepGProp
from OCP.GeomAbs import GeomAbs_Plane
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from ..fabrication.clashes import candidate_pairs, separated, solid_index
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from . import solids as S

__all__ = ["ClashReport", "check_clashes", "common_volume", "contact_area", "model_shapes"]


@dataclass
class ClashReport:
    """``overlaps``: ``[(name_a, name_b, volume)]`` of the pairs whose common volume exceeds
    ``min_volume``; ``total_volume`` their sum; counts of the solids, candidate pairs (boxes
    meet), pairs cleared by a separating face plane, and Booleans run; ``seconds`` per stage."""

    solids: int
    candidate_pairs: int
    separated_pairs: int
    boolean_pairs: int
    overlapping_pairs: int
    total_volume: float
    max_volume: float
    min_volume: float
    overlaps: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)

    def as_dict(self, limit: int = 20) -> dict:
        d = asdict(self)
        d["overlaps"] = [list(x) for x in self.overlaps[:limit]]
        return d


def common_volume(a, b) -> float:
    """Volume of the OCCT Boolean common of two shapes."""
    op = BRepAlgoAPI_Common(a, b)
    return S.volume(op.Shape()) if op.IsDone() else float("nan")


def _faces(shape):
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        yield TopoDS.Face_s(ex.Current())
        ex.Next()


def _plane_of(face):
    ad = BRepAdaptor_Surface(face)
    if ad.GetType() != GeomAbs_Plane:
        return None
    pl = ad.Plane()
    n, p = pl.Axis().Direction(), pl.Location()
    n = np.array([n.X(), n.Y(), n.Z()])
    if face.Orientation() == TopAbs_REVERSED:
        n = -n
    return n, float(n @ np.array([p.X(), p.Y(), p.Z()]))


def _area(shape) -> float:
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(shape, props)
    return float(props.Mass())


def _diagonal(*shapes) -> float:
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    b = Bnd_Box()
    for sh in shapes:
        BRepBndLib.Add_s(sh, b)
    x = np.array(b.Get())
    return float(np.linalg.norm(x[3:] - x[:3]))


def contact_area(a, b, tol: Tolerance = DEFAULT_TOLERANCE) -> float:
    """Area where planar solids ``a`` and ``b`` touch: the Boolean common of every pair of
    their faces lying in one plane with opposite outward normals (``tol.clash_coplanar`` on
    the normals, ``tol.clash_separation`` times the two solids' diagonal on the planes)."""
    fa = [(f, _plane_of(f)) for f in _faces(a)]
    fb = [(f, _plane_of(f)) for f in _faces(b)]
    dist = tol.clash_separation * _diagonal(a, b)
    total = 0.0
    for f, pa in fa:
        if pa is None:
            continue
        for g, pb in fb:
            if pb is None:
                continue
            if pa[0] @ pb[0] < -1 + tol.clash_coplanar and abs(pa[1] + pb[1]) <= dist:
                op = BRepAlgoAPI_Common(f, g)
                if op.IsDone():
                    total += _area(op.Shape())
    return total


def model_shapes(model, index=None) -> list:
    """OCCT shapes of every solid, in the order of :func:`~cyclidic_cad.fabrication.clashes.solid_index`."""
    out = []
    out += S.planar_solids(model.panels)
    out += S.planar_solids(model.beams)
    out += S.member_solids(model.members)
    out += S.node_solids(model.nodes)
    return out


def check_clashes(model, min_volume: float = 1e-9, exact: bool = False, eps: float | None = None,
                  tol: Tolerance | None = None) -> ClashReport:
    """Overlapping pairs of solids of a :class:`~cyclidic_cad.fabrication.FabricationModel`.

    ``min_volume``: common volumes up to this (model units cubed; the issue's bar is 1e-9 m^3)
    count as touching.  ``eps``: distance within which a face plane still separates (default
    ``tol.clash_separation`` times the model's size; ``tol`` defaults to the model's).
    """
    t = {}
    t0 = time.perf_counter()
    tol = tol if tol is not None else getattr(model, "tol", DEFAULT_TOLERANCE)
    idx = solid_index(model)
    scale = float(np.ptp(np.r_[idx.lo, idx.hi], axis=0).max()) if len(idx) else 1.0
    eps = tol.clash_separation * scale if eps is None else eps
    pairs = candidate_pairs(idx.lo, idx.hi, pad=eps)
    t["index"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sep = np.zeros(len(pairs), bool) if exact else separated(model, idx, pairs, eps)
    t["separating_planes"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    todo = pairs[~sep]
    shapes = {}

    def shape(i):
        if i not in shapes:
            k, j = idx.kind[i], int(idx.local[i])
            shapes[i] = (S.planar_solid(model.panels, j) if k == "panels" else
                         S.planar_solid(model.beams, j) if k == "beams" else
                         S.member_solid(model.members, j) if k == "members" else S.node_solid(model.nodes, j))
        return shapes[i]

    overlaps = []
    for i, j in todo.tolist():
        v = common_volume(shape(i), shape(j))
        if not v <= min_volume:
            overlaps.append((idx.names[i], idx.names[j], float(v)))
    t["booleans"] = time.perf_counter() - t0
    vols = [o[2] for o in overlaps]
    return ClashReport(solids=len(idx), candidate_pairs=int(len(pairs)), separated_pairs=int(sep.sum()),
                       boolean_pairs=int(len(todo)), overlapping_pairs=len(overlaps),
                       total_volume=float(np.nansum(vols)) if vols else 0.0,
                       max_volume=float(np.nanmax(vols)) if vols else 0.0, min_volume=float(min_volume),
                       overlaps=sorted(overlaps, key=lambda o: -o[2]), seconds=t)
