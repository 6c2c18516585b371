"""What is wrong with a quad mesh as the input of a cyclidic net, where, and what to do.

:func:`diagnose` measures, without moving anything: corner angles, bow-tie (self-crossing or
folded) quads, every irregular interior vertex, how far the mesh polylines run from the principal
curvature directions, circularity, and — on a circular mesh — whether the natural net has
singular patches.  Its :class:`MeshDiagnosis` says it in numbers and in sentences.

>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.analysis import diagnose
>>> d = diagnose(primitives.torus(R=3, r=1, nu=24, nv=12))
>>> d.ok, d.problems
(True, [])
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError
from ..mesh import QuadMesh
from ..net import CyclidicNet, irregular_message, irregular_vertices
from ..patches import PatchSet, cyclide_control_nets
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .curvature import Curvature, edge_deviation, principal_curvatures

__all__ = ["MeshDiagnosis", "diagnose", "corner_angles", "corner_turns", "folded_quads", "name_some"]

REMESH = "remesh along curvature lines (cyclidic-cad remesh)"


def corner_angles(quads) -> np.ndarray:
    """``(m, 4) float`` radians: the angle at every corner of ``quads (m, 4, 3)`` between its two
    sides (in ``[0, pi]``, measured in space)."""
    q = np.asarray(quads, dtype=float)
    nxt = np.roll(q, -1, axis=1) - q
    prv = np.roll(q, 1, axis=1) - q
    return np.arctan2(np.linalg.norm(np.cross(nxt, prv), axis=-1), np.einsum("ijk,ijk->ij", nxt, prv))


def corner_turns(quads) -> np.ndarray:
    """``(m, 4) float``: signed sine of the turn at every corner of ``quads (m, 4, 3)``, seen
    along the normal of the quad's best-fit plane — all of one sign for a convex quad, two and two
    for a self-crossing one (bow-tie), three and one for a non-convex dart."""
    q = np.asarray(quads, dtype=float)
    d = q - q.mean(axis=1, keepdims=True)
    normal = np.linalg.svd(d)[2][:, 2]                                   # (m, 3)
    e = np.roll(q, -1, axis=1) - q                                       # side k: corner k -> k+1
    p = np.roll(e, 1, axis=1)                                            # side k-1
    cr = np.einsum("ijk,ik->ij", np.cross(p, e), normal)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = cr / (np.linalg.norm(p, axis=-1) * np.linalg.norm(e, axis=-1))
    return np.where(np.isfinite(t), t, 0.0)


def folded_quads(quads, tol: Tolerance = DEFAULT_TOLERANCE) -> np.ndarray:
    """``(m,) bool``: bow-tie (self-crossing) or folded (non-convex) quads among ``quads (m, 4, 3)``:
    corners turning both ways by more than ``tol.fold`` (see :func:`corner_turns`).  A circular
    quad in the right cyclic order is convex, so on a circular mesh this finds exactly the quads
    whose corners lie on their circle in crossing order."""
    t = corner_turns(quads)
    return (t.max(axis=1) > tol.fold) & (t.min(axis=1) < -tol.fold)


def name_some(indices, shown: int = 8) -> str:
    """``'3, 7, 12'`` or ``'3, 7, 12, ... (40 in all)'``: the first few of ``indices``."""
    idx = [int(i) for i in np.asarray(indices).reshape(-1)]
    head = ", ".join(str(i) for i in idx[:shown])
    return head + (f", ... ({len(idx)} in all)" if len(idx) > shown else "")


@dataclass
class MeshDiagnosis:
    """Everything :func:`diagnose` measured (angles in degrees, indices into the mesh).

    Attributes
    ----------
    corner_angles_deg: (m, 4) float
        Angle at every face corner.
    corner_deviation_deg: (m,) float
        Worst ``|angle - 90|`` of each face.
    folded: (k,) int
        Bow-tie (self-crossing) or folded (non-convex) faces.
    irregular, irregular_valence: (k,) int
        Interior vertices whose valence is not 4, and their valences.
    curvature: Curvature
        Principal curvatures and directions at the vertices.
    umbilics: (k,) int
        Vertices where the principal directions are undefined (``tol.umbilic``).
    edge_deviation_deg: (e,) float
        Angle between each edge and the nearest principal direction (``nan`` between umbilics).
    face_deviation_deg: (m,) float
        Worst edge deviation of each face (``nan`` where all its edges are ``nan``).
    median_deviation_deg:
        Median edge deviation over the mesh (``nan`` if the surface is all umbilic).
    edge_twist_deg: (e,) float
        Normal twist along each edge, ``(k1 - k2) / 2 * |sin 2 theta| * length`` (geodesic
        torsion times length, ``theta`` the edge deviation, ``k`` averaged over its ends): how
        much the edge fights circularity (0 along curvature lines).
    median_twist_deg:
        Its median over the mesh.
    circularity: (m,) float
        :meth:`QuadMesh.circularity_residuals`.
    non_circular: (k,) int
        Faces above ``tol.circularity``, worst first.
    singular: (k,) int or None
        Faces whose natural-frame cyclide patch is singular, ``None`` if no net was built.
    infinite: (k,) int or None
        Faces whose patch passes through infinity (no positive-weight split), ``None`` likewise.
    max_arc_angle_deg:
        Largest arc angle of the natural net's edges (``nan`` if no net was built).
    net_error:
        Why the natural net could not be built (the exception's message), or ``None``.
    problems:
        Human-readable lines naming faces and vertices (first few indices and counts) and saying
        what to do; empty when the mesh is fit for a cyclidic net.
    notes:
        Information that is no problem (umbilic vertices ...).
    """

    n_vertices: int
    n_faces: int
    corner_angles_deg: np.ndarray
    corner_deviation_deg: np.ndarray
    folded: np.ndarray
    irregular: np.ndarray
    irregular_valence: np.ndarray
    curvature: Curvature = field(repr=False)
    umbilics: np.ndarray
    edge_deviation_deg: np.ndarray
    face_deviation_deg: np.ndarray
    median_deviation_deg: float
    edge_twist_deg: np.ndarray
    median_twist_deg: float
    circularity: np.ndarray
    non_circular: np.ndarray
    singular: np.ndarray | None
    infinite: np.ndarray | None
    max_arc_angle_deg: float
    net_error: str | None
    problems: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """No problem found: the mesh gives a cyclidic net without singular patches."""
        return not self.problems

    @property
    def circular(self) -> bool:
        return len(self.non_circular) == 0

    @property
    def max_corner_deviation_deg(self) -> float:
        return float(np.max(self.corner_deviation_deg)) if self.n_faces else 0.0

    def as_dict(self) -> dict:
        """A JSON-ready summary: counts, complete index lists of the bad faces and vertices, the
        worst and median angles, the problem lines (no per-face arrays)."""
        def ints(a):
            return None if a is None else [int(x) for x in a]

        def num(x):
            return None if x is None or not np.isfinite(x) else round(float(x), 6)

        fd = self.face_deviation_deg
        return {
            "ok": self.ok,
            "vertices": self.n_vertices,
            "faces": self.n_faces,
            "circular": self.circular,
            "max_circularity_residual": num(np.max(self.circularity)) if self.n_faces else 0.0,
            "non_circular_faces": ints(self.non_circular),
            "folded_faces": ints(self.folded),
            "irregular_vertices": [[int(v), int(k)] for v, k in zip(self.irregular, self.irregular_valence)],
            "max_corner_deviation_deg": num(self.max_corner_deviation_deg),
            "worst_corner_face": int(np.argmax(self.corner_deviation_deg)) if self.n_faces else None,
            "median_principal_deviation_deg": num(self.median_deviation_deg),
            "max_principal_deviation_deg": num(np.nanmax(fd)) if np.any(np.isfinite(fd)) else None,
            "median_twist_deg": num(self.median_twist_deg),
            "umbilic_vertices": len(self.umbilics),
            "singular_faces": ints(self.singular),
            "infinite_faces": ints(self.infinite),
            "max_arc_angle_deg": num(self.max_arc_angle_deg),
            "net_error": self.net_error,
            "problems": list(self.problems),
            "notes": list(self.notes),
        }


def diagnose(mesh: QuadMesh, *, tol: Tolerance = DEFAULT_TOLERANCE, creases=(),
             curvature: Curvature | None = None) -> MeshDiagnosis:
    """Diagnose ``mesh`` as the input of a cyclidic net (nothing is moved or optimised).

    Parameters
    ----------
    tol:
        ``tol.circularity`` (circular faces), ``tol.fold`` (bow-ties), ``tol.umbilic``,
        ``tol.principal_angle`` (polylines off the principal directions), ``tol.corner_angle``.
    creases:
        :class:`~cyclidic_cad.Crease` polylines for the trial net.
    curvature:
        Precomputed :func:`principal_curvatures` of the mesh (computed otherwise).

    Returns
    -------
    MeshDiagnosis
        Raises only for a malformed mesh (``MeshError`` from the mesh itself); everything else
        — non-circular faces, irregular vertices, a net that cannot be built — is reported.
    """
    if not isinstance(mesh, QuadMesh):
        raise TypeError("mesh must be a QuadMesh")
    mesh.validate(tol)
    q = mesh.quads
    ang = np.degrees(corner_angles(q))
    cdev = np.abs(ang - 90.0).max(axis=1)
    folded = np.nonzero(folded_quads(q, tol))[0]
    irr, irr_val = irregular_vertices(mesh)
    curv = principal_curvatures(mesh.vertices, mesh.faces, tol=tol) if curvature is None else curvature
    edev = np.degrees(edge_deviation(curv, mesh.vertices, mesh.edges))
    fe = edev[mesh.face_edges]
    with np.errstate(invalid="ignore"):
        fdev = np.where(np.isfinite(fe).any(axis=1), np.nanmax(np.where(np.isfinite(fe), fe, -np.inf), axis=1),
                        np.nan)
    finite = np.isfinite(edev)
    median = float(np.median(edev[finite])) if finite.any() else float("nan")
    e = mesh.edges
    aniso = 0.5 * (curv.anisotropy[e[:, 0]] + curv.anisotropy[e[:, 1]])
    twist = np.degrees(0.5 * aniso * np.abs(np.sin(2.0 * np.radians(edev))) * mesh.edge_lengths())
    median_twist = float(np.median(twist[finite])) if finite.any() else float("nan")
    res = mesh.circularity_residuals()
    nonc = np.nonzero(~(res <= tol.circularity))[0]
    nonc = nonc[np.argsort(-np.where(np.isfinite(res[nonc]), res[nonc], np.inf), kind="stable")]

    singular = infinite = None
    arc_max = float("nan")
    net_error = None
    if len(nonc) == 0 and len(folded) == 0 and len(irr) == 0:
        try:
            net = CyclidicNet.natural(mesh, creases, tol)
            ps = PatchSet(*cyclide_control_nets(mesh.quads, net.t1, net.t2), tol)
            finite_p = np.all(np.isfinite(ps.homogeneous.reshape(len(ps), -1)), axis=1)
            singular = np.nonzero(ps.singular & finite_p)[0]
            infinite = np.nonzero(~finite_p | ((ps.spans[:, 0] == 0) & ~ps.singular))[0]
            arc_max = float(np.degrees(np.nanmax(net.arc_angles())))
        except CyclidicInputError as exc:
            net_error = str(exc)

    angled = np.isfinite(median) and median > np.degrees(tol.principal_angle)
    off = angled and median_twist > np.degrees(tol.twist)
    worst_dev = int(np.nanargmax(fdev)) if np.any(np.isfinite(fdev)) else None
    why = (f"the mesh polylines run {median:.1f} deg (median; worst face {worst_dev}: {fdev[worst_dev]:.1f} deg) "
           f"off the principal curvature directions (normal twist {median_twist:.1f} deg per edge)" if angled else "")
    problems, notes = [], []
    if angled and not off:
        notes.append(f"{why}, but the surface is nearly umbilic for that edge length (twist below "
                     f"{np.degrees(tol.twist):.1f} deg): circularizing only has to move the vertices a little")
    if len(irr):
        problems.append(irregular_message(irr, irr_val) + ": no cyclidic net exists on this topology; "
                        + ("remesh with a regular quad layout" if not off else REMESH))
    if len(folded):
        problems.append(f"{len(folded)} faces are bow-ties (self-crossing or folded quads): faces "
                        f"{name_some(folded)}; no cyclide patch spans them"
                        + (f"; {why}: {REMESH}" if off else ""))
    if len(nonc):
        w = int(nonc[0])
        line = (f"{len(nonc)} faces are not circular (residual > {tol.circularity:.1e}): worst face {w} "
                f"({res[w]:.2e}), faces {name_some(nonc)}")
        if off:
            line += (f"; {why}, so circularizing has to move the vertices far (corners off 90 deg, strongly bent arcs): "
                     f"{REMESH} rather than circularize")
        else:
            line += "; circularize it first (cyclidic-cad circularize)"
        problems.append(line)
    elif off:
        problems.append(f"{why}: {REMESH}")
    bad_corner = np.nonzero(cdev > np.degrees(tol.corner_angle))[0]
    if len(bad_corner):
        w = int(bad_corner[np.argmax(cdev[bad_corner])])
        problems.append(f"{len(bad_corner)} faces have a corner more than {np.degrees(tol.corner_angle):.0f} deg from "
                        f"90 deg: worst face {w} ({ang[w].round(1).tolist()} deg), faces "
                        f"{name_some(bad_corner[np.argsort(-cdev[bad_corner], kind='stable')])}; the net's arcs bend "
                        "strongly there" + (f"; {why}: {REMESH}" if off else ""))
    if net_error is not None:
        problems.append(f"the natural cyclidic net cannot be built: {net_error}")
    if singular is not None and len(singular):
        problems.append(f"{len(singular)} faces give singular cyclide patches (a curvature circle collapses to a point)"
                        f" with the natural frame: faces {name_some(singular)}; "
                        + (f"cause: {why}: {REMESH}" if off else "choose another frame (fair) or subdivide the mesh"))
    if infinite is not None and len(infinite):
        problems.append(f"{len(infinite)} faces give cyclide patches through infinity with the natural frame: faces "
                        f"{name_some(infinite)}; " + (f"cause: {why}: {REMESH}" if off
                                                      else "choose another frame (fair) or subdivide the mesh"))
    umb = curv.umbilics
    umb = umb[np.isin(umb, np.unique(mesh.faces))]
    if len(umb):
        notes.append(f"{len(umb)} umbilic vertices (principal directions undefined, left out of the deviation): "
                     f"{name_some(umb)}")
    return MeshDiagnosis(
        n_vertices=mesh.n_vertices, n_faces=mesh.n_faces, corner_angles_deg=ang, corner_deviation_deg=cdev,
        folded=folded, irregular=irr, irregular_valence=irr_val, curvature=curv, umbilics=umb,
        edge_deviation_deg=edev, face_deviation_deg=fdev, median_deviation_deg=median, edge_twist_deg=twist,
        median_twist_deg=median_twist, circularity=res,
        non_circular=nonc, singular=singular, infinite=infinite, max_arc_angle_deg=arc_max, net_error=net_error,
        problems=problems, notes=notes)
