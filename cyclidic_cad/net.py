"""Generalized cyclidic nets: a circular mesh, one frame, optional creases → cyclide patches.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> mesh = primitives.torus(R=3.0, r=1.0, nu=8, nv=6, u_range=(0, 1.5), v_range=(0.3, 1.8))
>>> net = CyclidicNet.natural(mesh)          # the torus' own frame
>>> net.patches.weights.shape
(48, 3, 3)
"""
from __future__ import annotations

import numpy as np

from .creases import edge_angles
from .errors import MeshError
from .frames import Frame, Transport, corner_frames
from .mesh import QuadMesh
from .patches import PatchSet, cyclide_control_nets
from .tolerance import DEFAULT_TOLERANCE, Tolerance
from .values import Immutable, freeze, memo
from .vectors import dot

__all__ = ["CyclidicNet", "irregular_vertices", "irregular_message"]


def irregular_vertices(mesh: QuadMesh) -> tuple[np.ndarray, np.ndarray]:
    """Interior vertices whose valence is not 4 (a cyclidic net allows none).

    Returns ``(vertices (k,) int, valences (k,) int)`` in increasing vertex order; vertices on
    the boundary and vertices no face uses are not counted.
    """
    interior = np.ones(mesh.n_vertices, dtype=bool)
    interior[mesh.boundary_vertices] = False
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[mesh.faces.reshape(-1)] = True
    bad = np.nonzero(interior & used & (mesh.valence != 4))[0]
    return bad, mesh.valence[bad]


def irregular_message(vertices, valences, shown: int = 10) -> str:
    """One line naming the irregular interior vertices: their count, the first ``shown`` with
    their valences, and how many of each valence there are."""
    vertices, valences = np.asarray(vertices), np.asarray(valences)
    k = len(vertices)
    listed = ", ".join(f"{int(v)} (valence {int(d)})" for v, d in zip(vertices[:shown], valences[:shown]))
    more = f", ... and {k - shown} more" if k > shown else ""
    kinds = ", ".join(f"{int(c)} of valence {int(d)}" for d, c in zip(*np.unique(valences, return_counts=True)))
    head = (f"interior vertex {listed} is irregular" if k == 1
            else f"{k} interior vertices are irregular ({kinds}): {listed}{more}")
    return head + "; every interior vertex of a cyclidic net must have valence 4"


def _crease_corners(creases, irregular) -> np.ndarray:
    """``(k,) int``: the irregular interior vertices that a crease edge touches.  Such a vertex is a
    corner of the creases (e.g. where three seams of :mod:`cyclidic_cad.regions` meet): the net
    accepts it, and whether the frame carried round it comes back to itself is decided by the
    frame closure check, as everywhere else."""
    touched = np.array(sorted({int(v) for c in creases for e in c.edges for v in e}), dtype=np.int64)
    return np.asarray(irregular, dtype=np.int64)[np.isin(irregular, touched)]


class CyclidicNet(Immutable):
    """A generalized cyclidic net.

    Parameters
    ----------
    mesh:
        A circular quad mesh (checked: every face circular to ``tol.circularity``, no degenerate
        edge, interior vertices of valence 4, consistent orientation).  An irregular interior
        vertex that a crease touches is a corner of the creases (where the seams of
        :mod:`cyclidic_cad.regions` meet): it is accepted, and the frame closure check decides.
    frame:
        The one :class:`~cyclidic_cad.frames.Frame` (normal + tangent at a vertex of a face).
    creases:
        :class:`~cyclidic_cad.creases.Crease` polylines with their angles.
    tol:
        The :class:`~cyclidic_cad.tolerance.Tolerance` used for every check.

    Attributes
    ----------
    frames: (m, 3, 3) float
        Corner-0 frame ``[t1 | t2 | n0]`` of every face.
    edge_angle: (e,) float
        Crease angle of every mesh edge (0 where smooth).
    crease_of_edge: (e,) int
        Index of the crease polyline an edge belongs to, -1 where none.
    edge_point_mismatch: float
        Largest coordinate difference between the two patches' points of a shared arc (9
        samples per edge).

    A net is an immutable value (:mod:`cyclidic_cad.values`): it is defined by ``mesh``,
    ``frame``, ``creases`` and ``tol``, none of which can be set; :meth:`with_frame`,
    :meth:`with_creases` and :meth:`with_mesh` return changed nets.  Everything else (frames,
    patches, crease data, normal jumps) is derived from those four: the arrays are read-only and
    what is computed on first use (``patches``, ``corner_frames``, ...) is kept in a private memo,
    never set as an attribute, so it cannot go stale.  ``==`` compares the four inputs exactly
    (equal meshes, frames, creases in order, tolerances); ``hash`` agrees.
    """

    _changed_copy = "use net.with_frame(...), net.with_creases(...) or net.with_mesh(...)"

    def __init__(self, mesh: QuadMesh, frame: Frame, creases=(), tol: Tolerance = DEFAULT_TOLERANCE):
        if not isinstance(mesh, QuadMesh):
            raise TypeError("mesh must be a QuadMesh")
        creases = tuple(creases)
        self._set(mesh=mesh, frame=frame, creases=creases, tol=tol)
        mesh.validate(tol)
        bad, val = irregular_vertices(mesh)
        corners = _crease_corners(creases, bad)
        keep = ~np.isin(bad, corners)
        bad, val = bad[keep], val[keep]
        if bad.size:
            # topology first: no vertex motion (circularize) can repair it
            from .openings.topology import irregular_advice   # which option applies (issue 11)
            err = MeshError(irregular_message(bad, val) + "; " + irregular_advice(mesh, bad), vertex=bad[0])
            err.vertices = bad
            raise err
        mesh.validate(tol, circular=True)
        edge_angle, crease_of_edge = freeze(edge_angles(mesh, creases, tol, corners=corners))
        seed_matrix = freeze(frame.matrix(mesh, tol))
        transport = Transport(mesh, frame.face, frame.corner(mesh), edge_angle)
        closure_error = transport.check_closure(seed_matrix, tol)
        self._set(edge_angle=edge_angle, crease_of_edge=crease_of_edge, seed_matrix=seed_matrix,
                  transport=transport, closure_error=closure_error, frames=freeze(transport.frames(seed_matrix)))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def natural(cls, mesh: QuadMesh, creases=(), tol: Tolerance = DEFAULT_TOLERANCE, face: int = 0) -> "CyclidicNet":
        """The net whose frame at corner 0 of ``face`` is the one a smooth surface through the
        mesh would have: normal from the quad's discrete normal at that corner, projected so that
        it is consistent with the arcs (for a torus, sphere or surface of revolution grid this is
        the primitive's own normal).  Use :func:`cyclidic_cad.fairness.fair` for the fairest."""
        from .fairness import natural_frame
        return cls(mesh, natural_frame(mesh, face), creases, tol)

    def with_frame(self, frame: Frame) -> "CyclidicNet":
        """The net of the same mesh, creases and tolerance with another frame."""
        return CyclidicNet(self.mesh, frame, self.creases, self.tol)

    def with_creases(self, creases) -> "CyclidicNet":
        """The net of the same mesh, frame and tolerance with other creases."""
        return CyclidicNet(self.mesh, self.frame, creases, self.tol)

    def with_mesh(self, mesh: QuadMesh) -> "CyclidicNet":
        """The net of another mesh (e.g. ``net.mesh.with_vertices(...)``) with the same frame,
        creases and tolerance."""
        return CyclidicNet(mesh, self.frame, self.creases, self.tol)

    def with_tolerance(self, tol: Tolerance) -> "CyclidicNet":
        """The same net checked with another :class:`~cyclidic_cad.tolerance.Tolerance`."""
        return CyclidicNet(self.mesh, self.frame, self.creases, tol)

    # ------------------------------------------------------------------ value semantics
    def __eq__(self, other):
        if not isinstance(other, CyclidicNet):
            return NotImplemented
        return self is other or (self.frame == other.frame and self.creases == other.creases
                                 and self.tol == other.tol and self.mesh == other.mesh)

    def __hash__(self):
        return hash((self.mesh, self.frame, self.creases, self.tol))

    def isclose(self, other: "CyclidicNet", tol: Tolerance | None = None) -> bool:
        """The same net up to rounding, however it was defined: meshes close
        (:meth:`QuadMesh.isclose`), every face's corner-0 frame within ``tol.frame`` (matrix
        infinity norm) and every edge's crease angle within ``tol.angle`` (``tol``: this net's).
        Nets with different but equivalent frames (e.g. the default tangent given explicitly)
        are close though not ``==``."""
        tol = self.tol if tol is None else tol
        if not isinstance(other, CyclidicNet) or not self.mesh.isclose(other.mesh, tol):
            return False
        return bool(np.abs(self.frames - other.frames).max(initial=0.0) <= tol.frame
                    and np.abs(self.edge_angle - other.edge_angle).max(initial=0.0) <= tol.angle)

    def __repr__(self) -> str:
        c = len(self.creases)
        return (f"CyclidicNet({self.mesh.n_faces} patches, frame at face {self.frame.face} vertex {self.frame.vertex}"
                + (f", {c} crease{'s' if c != 1 else ''}" if c else "") + ")")

    # ------------------------------------------------------------------ derived geometry
    @property
    def t1(self) -> np.ndarray:
        """``(m, 3)``: tangent at corner 0 of the arc towards corner 1."""
        return self.frames[:, :, 0]

    @property
    def t2(self) -> np.ndarray:
        """``(m, 3)``: tangent at corner 0 of the arc towards corner 3."""
        return self.frames[:, :, 1]

    @property
    def n0(self) -> np.ndarray:
        """``(m, 3)``: normal at corner 0."""
        return self.frames[:, :, 2]

    @memo
    def corner_frames(self) -> np.ndarray:
        """``(m, 4, 3, 3)``: ``[Tn | Tp | n]`` at every corner of every face."""
        return corner_frames(self.mesh.quads, self.frames)

    @property
    def corner_normals(self) -> np.ndarray:
        """``(m, 4, 3)``: the patch normal at each corner (differs across a crease)."""
        return self.corner_frames[..., 2]

    @memo
    def patches(self) -> PatchSet:
        """The exact cyclide patches (checked: no singular patch, positive weights reachable)."""
        Q, e, f = cyclide_control_nets(self.mesh.quads, self.t1, self.t2)
        return PatchSet(Q, e, f, self.tol).check()

    @memo
    def crease_edges(self) -> np.ndarray:
        """``(k,) int``: indices of the mesh edges on creases."""
        return np.nonzero(self.crease_of_edge >= 0)[0]

    def edge_tangents(self) -> np.ndarray:
        """``(e, 3)``: unit tangent of every edge's arc at its first vertex ``edges[:, 0]``,
        pointing along the arc towards ``edges[:, 1]``."""
        mesh = self.mesh
        ef, es = mesh.edge_faces, mesh.edge_sides
        use0 = ef[:, 0] >= 0
        cf = self.corner_frames
        out = np.empty((mesh.n_edges, 3))
        # side 0 face runs lo -> hi: Tn at corner s; side 1 face runs hi -> lo: Tp at corner s+1
        i0 = np.nonzero(use0)[0]
        out[i0] = cf[ef[i0, 0], es[i0, 0], :, 0]
        i1 = np.nonzero(~use0)[0]
        out[i1] = cf[ef[i1, 1], (es[i1, 1] + 1) % 4, :, 1]
        return out

    def arc_angles(self) -> np.ndarray:
        """``(e,)``: angle of every edge's arc (radians)."""
        t = self.edge_tangents()
        v = self.mesh.vertices
        c = v[self.mesh.edges[:, 1]] - v[self.mesh.edges[:, 0]]
        return 2.0 * np.arctan2(np.linalg.norm(np.cross(t, c), axis=1), dot(t, c))

    def normal_jumps(self, samples: int = 9) -> tuple[np.ndarray, np.ndarray]:
        """Measured angle between the two patches' normals along every interior edge.

        Returns ``(edges (k,) int, angles (k, samples) float)``: on a smooth edge all zero (G1),
        on a crease edge ``|phi|`` at every point (the crease is constant along the edge).
        Each side is evaluated in its own parametrisation; the same point of the shared arc is
        found through the exact Möbius reparametrisation between the two sides
        (:meth:`PatchSet.shared_edge_ratio`), and the points are checked to coincide.
        """
        inner, ang, _ = self._edge_samples(int(samples))
        return inner, ang

    def edge_point_mismatch_at(self, samples: int = 9) -> float:
        """:attr:`edge_point_mismatch` measured at ``samples`` points per edge (the same
        evaluations as :meth:`normal_jumps` with that count)."""
        return self._edge_samples(int(samples))[2]

    def _edge_samples(self, samples: int):
        """``(edges (k,), angles (k, samples), point mismatch)`` of :meth:`normal_jumps`, kept in
        the private memo per sample count (read-only arrays)."""
        key = ("_edge_samples", samples)
        got = self._memo.get(key)
        if got is None:
            got = self._memo[key] = freeze(self._measure_edges(samples))
        return got

    def _measure_edges(self, samples: int):
        mesh = self.mesh
        inner = mesh.interior_edges
        ps = self.patches
        X, sx = mesh.edge_faces[inner, 0], mesh.edge_sides[inner, 0]
        Y, sy = mesh.edge_faces[inner, 1], mesh.edge_sides[inner, 1]
        t = np.broadcast_to(np.linspace(0.0, 1.0, samples), (len(inner), samples))
        rho = ps.shared_edge_ratio(X, sx, Y, sy)
        tau = t / (t + rho[:, None] * (1.0 - t))      # Y's parameter, Y's side reversed
        PX, NX = ps.side_samples(X, sx, t)
        PY, NY = ps.side_samples(Y, sy, 1.0 - tau)
        ang = np.arctan2(np.linalg.norm(np.cross(NX, NY), axis=-1), np.einsum("ijk,ijk->ij", NX, NY))
        mismatch = float(np.abs(PX - PY).max()) if len(inner) else 0.0
        return inner, ang, mismatch

    @memo
    def edge_point_mismatch(self) -> float:
        """Largest coordinate difference between the two patches' evaluations of the same
        points of every interior arc (9 samples per edge; 0 for an exact net up to rounding)."""
        return self._edge_samples(9)[2]
