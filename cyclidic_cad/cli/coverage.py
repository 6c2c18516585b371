"""How much of its input a build's net covers (issue 23, "honest coverage").

A designer's mesh or CAD face remeshed along its curvature lines often gives a net on a strip of
it: the lines stop at umbilics, end in a staircase inside an outline they meet at an angle, or
the file holds many faces of which one is built.  :func:`measure` says how much of the *input's
area* the net covers, for every kind of source:

* ``"remeshed"``: the share of the region the quads cover (``notes["remeshed"]["coverage"]``,
  measured by the remesher on the surface it traced), times the face's share of the whole CAD
  file's area (every face's area from OCCT, :func:`cyclidic_cad.occ.areas.file_faces`) when the
  input is one face of a file; the input's area is the file's faces' area, the input mesh's area
  (its own triangles, not the fitted surface's) or the surface region's;
* ``"openings"``: the input quad mesh less the faces removed around its irregular vertices,
  unless caps were made (caps cover their openings);
* ``"regions"``: the input faces that lie in a region (all of them when the seams split it);
* ``"template"``, ``"json net"``, ``"circular mesh"``, ``"circularized mesh"``: the net is the
  input (1.0); the area is the net's (templates, JSON nets) or the input mesh's.

:func:`check` refuses (exit 2, before any long step) a build covering less than
``--min-coverage`` (default 0.9), saying how much is covered, where the net stops and why, and
which option builds it anyway.  :func:`underlay` is the input's tessellation that the picture
draws in grey behind the net, so that what is missing shows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["Coverage", "CoverageError", "DEFAULT_MIN_COVERAGE", "measure", "check", "underlay", "net_area",
           "quad_areas", "min_coverage_value", "report_phrase"]

#: below this share of the input's area a build is refused unless ``--min-coverage`` says otherwise
DEFAULT_MIN_COVERAGE = 0.9


class CoverageError(CyclidicInputError):
    """The net covers less of the input's area than ``--min-coverage`` asks."""


@dataclass
class Coverage:
    """``fraction`` of the input's area covered by the net; ``input_area`` and ``covered_area`` in
    the source's units squared; ``overhang``: the share of the net's quads outside the input's
    outline (remeshed with ``--boundary cover``), else None; ``source``: how it was measured;
    ``face``: for one face of a CAD file, ``{"index", "faces", "face_area", "face_share",
    "face_coverage"}``; ``stops``: where the net stops (umbilic stop points in model coordinates,
    the uncovered shares along the outline and farther in)."""

    fraction: float
    input_area: float
    covered_area: float
    source: str
    overhang: float | None = None
    face: dict | None = None
    stops: dict = field(default_factory=dict)

    def as_dict(self, factor: float = 1.0) -> dict:
        """JSON-able, areas scaled by ``factor ** 2`` (``factor``: model -> output unit)."""
        k = factor * factor
        d = {"fraction": self.fraction, "input_area": self.input_area * k, "covered_area": self.covered_area * k,
             "overhang": self.overhang, "source": self.source}
        if self.face is not None:
            d["face"] = {**self.face, "face_area": self.face["face_area"] * k}
        if self.stops:
            st = dict(self.stops)
            if "umbilics" in st:
                st["umbilics"] = [[x * factor for x in p] for p in st["umbilics"]]
            if "edge" in st:
                st["edge"] = st["edge"] * factor
            d["stops"] = st
        return d

    def phrase(self) -> str:
        """``"covers 81.2 % of the input's area (face 0 of 30)"``."""
        return report_phrase(self.as_dict())


def _pct(x: float) -> str:
    p = 100.0 * x
    return f"{p:.1f} %" if p >= 0.1 or p == 0 else f"{p:.2g} %"


def min_coverage_value(text) -> float:
    """``--min-coverage F``: a fraction in [0, 1] (``CyclidicInputError`` naming the option)."""
    try:
        f = float(text)
    except (TypeError, ValueError):
        f = float("nan")
    if not (math.isfinite(f) and 0.0 <= f <= 1.0):
        raise CyclidicInputError(f"--min-coverage must be a fraction of the input's area in [0, 1] (0.9 = 90 %), "
                                 f"got {text!r}", parameter="min-coverage")
    return f


# ---------------------------------------------------------------------- areas
def quad_areas(vertices, faces) -> np.ndarray:
    """``(m,)`` area of quads ``faces: (m, 4)`` on ``vertices: (n, 3)``, each the four triangles
    from its centroid (independent of a diagonal choice; exact for planar quads)."""
    q = np.asarray(vertices, dtype=float)[np.asarray(faces)]
    c = q.mean(axis=1, keepdims=True)
    return 0.5 * np.linalg.norm(np.cross(q - c, np.roll(q, -1, axis=1) - c), axis=2).sum(axis=1)


def net_area(net, n: int = 8) -> float:
    """Area of the net's patches: each sampled on an ``n x n`` grid of cells (two triangles
    each; the error falls as ``n ** -2``)."""
    t = np.linspace(0.0, 1.0, n + 1)
    total = 0.0
    m = len(net.patches)
    for a in range(0, m, 4096):
        P = net.patches.evaluate(t, t, faces=np.arange(a, min(a + 4096, m)))      # (k, n+1, n+1, 3)
        p00, p10, p11, p01 = P[:, :-1, :-1], P[:, 1:, :-1], P[:, 1:, 1:], P[:, :-1, 1:]
        total += 0.5 * float(np.linalg.norm(np.cross(p10 - p00, p11 - p00), axis=-1).sum()
                             + np.linalg.norm(np.cross(p11 - p00, p01 - p00), axis=-1).sum())
    return total


# ---------------------------------------------------------------------- measuring
def measure(src, net=None) -> Coverage:
    """The :class:`Coverage` of the net built from ``src`` (a
    :class:`~cyclidic_cad.cli.pipeline.Source`); ``net`` (the net as built, in the source's
    units) gives the area of templates and JSON nets (their fraction is 1 without it)."""
    if src.remesh is not None:
        return _remeshed(src)
    if src.openings is not None:
        return _openings(src)
    if src.regions is not None:
        return _regions(src)
    mesh = getattr(src, "input_mesh", None)
    if src.kind in ("template", "json") or mesh is None:
        a = net_area(net) if net is not None else float("nan")
        return Coverage(1.0, a, a, "template" if src.kind == "template" else "json net")
    a = float(quad_areas(mesh.vertices, mesh.faces).sum())
    return Coverage(1.0, a, a, "circularized mesh" if "circularized" in src.notes else "circular mesh")


def _openings(src) -> Coverage:
    res = src.openings
    mesh = getattr(src, "input_mesh", None) or res.openings.input_mesh
    A = quad_areas(mesh.vertices, mesh.faces)
    removed = np.unique(np.concatenate([np.asarray(o.removed_faces, dtype=np.int64) for o in res.openings.openings]
                                       or [np.zeros(0, np.int64)]))
    capped = src.notes.get("openings", {}).get("caps", "sphere") != "none"
    total = float(A.sum())
    covered = total if capped else total - float(A[removed].sum())
    return Coverage(covered / total if total > 0 else 1.0, total, covered, "openings",
                    stops={"removed_faces": int(len(removed)), "capped": bool(capped)})


def _regions(src) -> Coverage:
    sp = src.regions.split
    A = quad_areas(sp.mesh.vertices, sp.mesh.faces)
    total = float(A.sum())
    covered = float(A[np.asarray(sp.labels) >= 0].sum())
    return Coverage(covered / total if total > 0 else 1.0, total, covered, "regions")


def _remeshed(src) -> Coverage:
    r = src.remesh
    rep = src.notes.get("remeshed") or r.report()
    face_cov = float(rep["coverage"])
    overhang = rep.get("overhang")
    faces = getattr(src, "cad_faces", None)
    face = None
    if faces:
        i = int(src.cad_face)
        total = float(sum(f.area for f in faces))
        fa = float(faces[i].area)
        face = {"index": i, "faces": len(faces), "face_area": fa, "face_share": fa / total if total > 0 else 1.0,
                "face_coverage": face_cov}
    elif r.fitted is not None:
        total = fa = float(r.fitted.mesh.area)
    else:
        total = fa = float(r.surface.area())
    covered = face_cov * fa
    stops = _stops(r)
    return Coverage(covered / total if total > 0 else 0.0, total, covered, "remeshed",
                    None if overhang is None else float(overhang), face, stops)


def _stops(r, n: int = 90) -> dict:
    """Where the remeshed net stops: its umbilic stop points (model coordinates) and the shares of
    the region's area left uncovered within 1.5 target edges of the outline (the staircase) and
    farther in, on an ``n x n`` midpoint sample of the region (the remesher's own rule)."""
    from scipy.spatial import cKDTree
    pm = r.principal
    surf = r.surface
    umb = np.asarray(pm.umbilics, dtype=float).reshape(-1, 2)
    out = {"umbilics": surf.points(umb[:, 0], umb[:, 1]).tolist() if len(umb) else [], "edge": float(pm.target)}
    from ..remesh.mesher import coverage_samples
    faces = np.asarray(pm.mesh.faces)
    p, d, w, covered = coverage_samples(surf, np.asarray(pm.uv), faces, n)
    if not len(p) or not len(faces):
        return out
    b = np.asarray(surf.boundary(), dtype=float)
    seg = np.concatenate([np.linspace(b[k], b[(k + 1) % len(b)], 24, endpoint=False) for k in range(len(b))])
    B = surf.points(seg[:, 0], seg[:, 1])
    X = d[~covered, 0]
    W = w.sum()
    if len(X):
        dist, _ = cKDTree(B).query(X)
        edge = dist <= 1.5 * pm.target
        out["uncovered_near_outline"] = float(w[~covered][edge].sum() / W)
        out["uncovered_inside"] = float(w[~covered][~edge].sum() / W)
    else:
        out["uncovered_near_outline"] = out["uncovered_inside"] = 0.0
    return out


def report_phrase(c: dict) -> str:
    """``"covers 81.2 % of the input's area (face 0 of 30)"`` from a report's ``coverage`` entry."""
    face = c.get("face")
    where = f" (face {face['index']} of {face['faces']})" if face else ""
    return f"covers {_pct(c['fraction'])} of the input's area{where}"


# ---------------------------------------------------------------------- refusing
def _fmt_point(p) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in p) + ")"


def check(cov: Coverage, min_coverage: float, src=None, factor: float = 1.0, unit: str = "m") -> None:
    """Raise :class:`CoverageError` (exit 2) when ``cov.fraction < min_coverage``: how much is
    covered, where the net stops and why, and the ``--min-coverage`` that builds it anyway."""
    if not (cov.fraction < min_coverage):
        return
    k = factor * factor
    whole = f", all {cov.face['faces']} faces of the file" if cov.face is not None else ""
    parts = [f"the net covers only {_pct(cov.fraction)} of the input's area ({cov.covered_area * k:.4g} of "
             f"{cov.input_area * k:.4g} {unit}²{whole}), below --min-coverage {min_coverage:g}"]
    if cov.face is not None:
        f = cov.face
        parts.append(f"a build makes one net of one face (--face I) and face {f['index']} is "
                     f"{_pct(f['face_share'])} of the file's {f['faces']} faces' area; the net covers "
                     f"{_pct(f['face_coverage'])} of that face")
    st = cov.stops
    if cov.source == "remeshed":
        lost = 1.0 - (cov.face["face_coverage"] if cov.face is not None else cov.fraction)
        near, inside = st.get("uncovered_near_outline"), st.get("uncovered_inside")
        if near is not None:
            what = "of the face" if cov.face is not None else "of the input"
            parts.append(f"{_pct(lost)} {what} is not covered: {_pct(near)} within 1.5 edges "
                         f"({1.5 * st['edge'] * factor:.3g} {unit}) of the outline, where the quads end in a "
                         f"staircase inside it (the curvature lines meet it at an angle), {_pct(inside)} farther in, "
                         "where the curvature lines stop or run off")
        umb = st.get("umbilics") or []
        if umb:
            shown = ", ".join(_fmt_point(np.asarray(p) * factor) for p in umb[:4])
            field = src is not None and src.notes.get("remeshed", {}).get("method") == "cross field"
            if field:   # the cross field's singular points: the net is cut open from each to the outline
                parts.append(f"the principal cross field has {len(umb)} singularities (umbilics, where a quad mesh "
                             f"along curvature lines needs irregular vertices), at {shown}"
                             + (" ..." if len(umb) > 4 else "") + f" ({unit}); the net is cut open from each to "
                             "the outline and leaves out the quads along the cuts")
            else:
                parts.append(f"{len(umb)} curvature lines stop at umbilics (a net cannot cross one), at {shown}"
                             + (" ..." if len(umb) > 4 else "") + f" ({unit})")
        boundary = (src.notes.get("remeshed", {}).get("boundary") if src is not None else None)
        trimmed = src is not None and getattr(src.remesh.surface, "outline", None) is not None
        if boundary == "inside" and trimmed and near is not None and near >= inside:
            parts.append("--outline input (the default) covers the outline and trims the net exactly at it")
    elif cov.source == "openings":
        parts.append(f"{st.get('removed_faces', 0)} faces around the irregular vertices were removed and --caps none "
                     "leaves the openings open (--caps sphere fills them)")
    floor = math.floor(cov.fraction * 100) / 100
    parts.append("nothing was written; " + (f"--min-coverage {floor:.2f} builds this net as it is"
                                            if floor > 0 else "--min-coverage 0 builds this net as it is"))
    raise CoverageError("; ".join(parts), parameter="min-coverage")


# ---------------------------------------------------------------------- picture
def underlay(src, n: int = 64):
    """``(k, 4, 3)`` quads (triangles as quads with a repeated corner) of the input where the net
    may not cover it, for the picture to draw in grey behind the net, in the source's units; None
    when the net is the input (templates, JSON nets, meshes built as they are, capped openings)."""
    if src.remesh is not None:
        faces = getattr(src, "cad_faces", None)
        if faces and src.path is not None:   # every face of the file, tessellated by OCCT
            if any(f.triangles is None for f in faces):
                from ..occ.areas import file_faces
                faces = src.cad_faces = file_faces(src.path, unit="m", triangles=True)
            T = np.concatenate([f.triangles for f in faces if len(f.triangles)] or [np.zeros((0, 3, 3))])
            return T[:, [0, 1, 2, 2]]
        r = src.remesh
        if r.fitted is not None:
            pmsh = r.fitted.mesh
            return np.asarray(pmsh.vertices, dtype=float)[pmsh.triangles()][:, [0, 1, 2, 2]]
        s = r.surface
        u, v, ins = s.sample(n + 1)
        P = s.points(u.ravel(), v.ravel()).reshape(n + 1, n + 1, 3)
        keep = ins[:-1, :-1] | ins[1:, :-1] | ins[1:, 1:] | ins[:-1, 1:]
        q = np.stack([P[:-1, :-1], P[1:, :-1], P[1:, 1:], P[:-1, 1:]], axis=2)
        return q[keep]
    if src.openings is not None and src.notes.get("openings", {}).get("caps") == "none":
        mesh = getattr(src, "input_mesh", None) or src.openings.openings.input_mesh
        removed = np.unique(np.concatenate([np.asarray(o.removed_faces, dtype=np.int64)
                                            for o in src.openings.openings.openings] or [np.zeros(0, np.int64)]))
        return np.asarray(mesh.vertices, dtype=float)[np.asarray(mesh.faces)[removed]]
    return None
