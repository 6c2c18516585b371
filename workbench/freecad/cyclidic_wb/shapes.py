"""Core objects -> FreeCAD ``Part`` shapes (App side only: no GUI, no OCP).

Every cyclide patch becomes one face on an exact ``Part.BSplineSurface`` (rational, degree 2 in
both directions, the weights of :meth:`cyclidic_cad.PatchSet.nurbs`).  :func:`net_shell` makes
each patch the face of its whole surface (whose sides are the exact rational quadratic arcs of
the mesh edges, with exact p-curves) and sews them: both neighbours of an edge then share one
``Part.Edge``.  :func:`shared_edge_shell` is the construction by shared edges (one ``Part.Edge``
per mesh edge bounding both faces, no sewing); ``Part.Face(surface, wire)`` leaves the p-curves
of a non-planar surface to be computed, and ``Shape.fix`` (ShapeFix) adds them by projection and
sets the same-parameter flags without replacing the shared edges: exact but about 4x slower, it
is the fallback where sewing does not give the mesh's topology.
"""
from __future__ import annotations

import numpy as np

import FreeCAD
import Part

__all__ = ["vec", "bspline_surface", "bspline_curve", "side_curves", "net_shell", "shared_edge_shell", "mesh_shell",
           "edge_vertex_pairs", "face_normal_angles", "crease_angles_measured"]

#: working precision handed to ShapeFix (FreeCAD's model unit is the mm)
FIX_PRECISION = 1e-9
FIX_MAX_TOLERANCE = 1e-6


def vec(p) -> "FreeCAD.Vector":
    return FreeCAD.Vector(float(p[0]), float(p[1]), float(p[2]))


def bspline_surface(ns) -> "Part.BSplineSurface":
    """``ns``: a :class:`cyclidic_cad.NurbsSurface` -> rational ``Part.BSplineSurface``."""
    nu, nv = ns.points.shape[:2]
    poles = [[vec(ns.points[a, b]) for b in range(nv)] for a in range(nu)]
    weights = [[float(ns.weights[a, b]) for b in range(nv)] for a in range(nu)]
    s = Part.BSplineSurface()
    s.buildFromPolesMultsKnots(poles, [int(m) for m in ns.u_mults], [int(m) for m in ns.v_mults],
                               [float(k) for k in ns.u_knots], [float(k) for k in ns.v_knots],
                               False, False, int(ns.u_degree), int(ns.v_degree), weights)
    return s


def bspline_curve(points, weights, knots, mults, degree: int = 2) -> "Part.BSplineCurve":
    """``points: (n, 3)``, ``weights: (n,)`` (> 0) -> rational ``Part.BSplineCurve``."""
    c = Part.BSplineCurve()
    c.buildFromPolesMultsKnots([vec(p) for p in points], [int(m) for m in mults], [float(k) for k in knots],
                               False, int(degree), [float(w) for w in weights])
    return c


def side_curves(ns):
    """The four boundary curves of a NURBS patch, side ``k`` from corner ``k`` to ``k + 1``
    (side 0 = ``v = 0``, 1 = ``u = 1``, 2 = ``v = 1`` reversed, 3 = ``u = 0`` reversed), each as
    ``(points (n, 3), weights (n,), knots, mults)``: exactly the patch's own boundary."""
    P, W = ns.points, ns.weights
    rev = lambda k: (1.0 - np.asarray(k, dtype=float))[::-1]  # noqa: E731
    return [
        (P[:, 0], W[:, 0], ns.u_knots, ns.u_mults),
        (P[-1, :], W[-1, :], ns.v_knots, ns.v_mults),
        (P[::-1, -1], W[::-1, -1], rev(ns.u_knots), np.asarray(ns.u_mults)[::-1]),
        (P[0, ::-1], W[0, ::-1], rev(ns.v_knots), np.asarray(ns.v_mults)[::-1]),
    ]


def net_shell(net, fix: bool = True):
    """The net's patches as one ``Part.Shell`` with shared edges.

    Returns ``(shell, faces, edges)``: ``faces[f]`` the face of patch ``f``, ``edges[e]`` the
    ``Part.Edge`` of mesh edge ``e`` (its curve runs from ``mesh.edges[e, 0]`` to
    ``mesh.edges[e, 1]``, or the other way where the shell's edge does), both as they sit in
    the shell.

    Every patch is first the face of its whole B-spline surface (its four sides are the
    surface's boundary iso-curves with exact p-curves, nothing to compute), and the faces are
    sewn (``Shape.sewShape``, at :data:`SEW_TOLERANCE` of the mesh's size, far below any
    edge) into one shell whose neighbouring faces share their edges.  If the sewn shell does
    not have exactly one edge per mesh edge and one face per patch, or is not valid, the
    shell is built the exact slow way (:func:`shared_edge_shell` and ``Shape.fix``, which
    computes the p-curves by projection); ``fix=False`` returns that shell unfixed.
    """
    mesh = net.mesh
    ps = net.patches
    nurbs = [ps.nurbs(i) for i in range(len(ps))]
    shell = faces = None
    if fix:
        shell, faces = _sewn_shell(nurbs, mesh)
    if shell is None:
        shell = shared_edge_shell(mesh, nurbs)
        if fix:
            shell.fix(FIX_PRECISION, FIX_PRECISION, FIX_MAX_TOLERANCE)
        faces = list(shell.Faces)
    return shell, faces, _match_edges(shell, mesh)


#: sewing tolerance of :func:`net_shell`, relative to the mesh's size (``mesh.scale``)
SEW_TOLERANCE = 1e-7


def _sewn_shell(nurbs, mesh):
    """``(shell, faces)`` sewn from the patches' whole-surface faces, ``faces[f]`` that of patch
    ``f``; ``(None, None)`` if the sewing did not give the mesh's topology."""
    from scipy.spatial import cKDTree
    natural = [bspline_surface(ns).toShape() for ns in nurbs]
    shape = Part.makeCompound(natural)
    shape.sewShape(SEW_TOLERANCE * max(float(mesh.scale), 1.0))
    shells = shape.Shells
    if len(shells) != 1:
        return None, None
    shell = shells[0]
    sewn = shell.Faces
    if len(sewn) != mesh.n_faces or len(shell.Edges) != mesh.n_edges:
        return None, None
    # which sewn face is which patch: the points at the middle of their parameter ranges
    def mids(fs):
        out = []
        for f in fs:
            u0, u1, v0, v1 = f.ParameterRange
            p = f.valueAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))
            out.append((p.x, p.y, p.z))
        return np.array(out)
    dist, idx = cKDTree(mids(sewn)).query(mids(natural))
    if len(set(idx.tolist())) != len(natural) or dist.max() > SEW_TOLERANCE * max(float(mesh.scale), 1.0):
        return None, None
    return shell, [sewn[i] for i in idx]


def shared_edge_shell(mesh, nurbs):
    """The patches ``nurbs`` as one unfixed ``Part.Shell``: one ``Part.Edge`` per mesh edge
    (the exact rational arc) used by both neighbouring faces, each face its B-spline surface
    bounded by a wire of those edges (no p-curves yet: ``Shape.fix`` adds them)."""
    ef, es = mesh.edge_faces, mesh.edge_sides
    edges = []
    for e in range(mesh.n_edges):
        # the face that runs the edge lo -> hi if there is one, else the other, reversed
        if ef[e, 0] >= 0:
            pts, w, k, m = side_curves(nurbs[ef[e, 0]])[es[e, 0]]
        else:
            pts, w, k, m = side_curves(nurbs[ef[e, 1]])[es[e, 1]]
            pts, w, k, m = pts[::-1], w[::-1], (1.0 - np.asarray(k))[::-1], np.asarray(m)[::-1]
        edges.append(bspline_curve(pts, w, k, m).toShape())
    faces = []
    for f in range(mesh.n_faces):
        wire = Part.Wire([edges[e] for e in mesh.face_edges[f]])
        faces.append(Part.Face(bspline_surface(nurbs[f]), wire))
    return Part.Shell(faces)


def mesh_shell(mesh):
    """A circular (hence planar-quad) mesh as a shell of planar faces with shared straight edges.

    One ``Part.Vertex`` per mesh vertex and one ``Part.Edge`` per mesh edge, shared by the
    faces on both sides; each face's wire starts on an edge it runs in the edge's own direction
    (so the wire keeps the face's corner order) and bounds the plane through the quad's centroid
    normal to its diagonals' cross product (``Part.Face(Part.Plane, [wire])``: no plane search,
    no orientation search).  A quad whose corners are farther than a tenth of OCCT's confusion
    tolerance from that plane gets ``Part.Face(wire)`` instead (the plane OCCT fits)."""
    X = np.asarray(mesh.vertices, dtype=float)
    F = np.asarray(mesh.faces)
    E = np.asarray(mesh.edges)
    Q = X[F]                                                        # (m, 4, 3)
    nrm = np.cross(Q[:, 2] - Q[:, 0], Q[:, 3] - Q[:, 1])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    cen = Q.mean(axis=1)
    off = np.abs(np.einsum("mvi,mi->mv", Q - cen[:, None], nrm)).max(axis=1)
    flat = (off <= 0.1 * Part.Precision.confusion()).tolist()
    vs = [Part.Vertex(x, y, z) for x, y, z in X.tolist()]
    es = [Part.Edge(vs[a], vs[b]) for a, b in E.tolist()]
    lo = E[:, 0]
    faces = []
    for f, (loop, fe) in enumerate(zip(F.tolist(), mesh.face_edges.tolist())):
        n = len(loop)
        start = next((i for i in range(n) if lo[fe[i]] == loop[i]), 0)
        wire = Part.Wire([es[fe[(start + i) % n]] for i in range(n)])
        if flat[f]:
            c, m = cen[f], nrm[f]
            faces.append(Part.Face(Part.Plane(vec(c), vec(m)), [wire]))
        else:
            faces.append(Part.Face(wire))
    return Part.Shell(faces)


def edge_vertex_pairs(shape, vertices, tol: float):
    """For each edge of ``shape``: the mesh vertex indices ``(a, b)`` (a < b) of its ends, or
    ``None`` where an end is farther than ``tol`` from every vertex.  ``vertices: (n, 3)``."""
    from scipy.spatial import cKDTree
    V = np.asarray(vertices, dtype=float)
    ends = []
    for ed in shape.Edges:
        vs = ed.Vertexes
        ends.append((vs[0].X, vs[0].Y, vs[0].Z, vs[-1].X, vs[-1].Y, vs[-1].Z))
    if not ends:
        return []
    d, i = cKDTree(V).query(np.array(ends, dtype=float).reshape(-1, 3))
    ok = (d <= tol).reshape(-1, 2)
    i = i.reshape(-1, 2)
    return [(int(min(a, b)), int(max(a, b))) if g.all() and a != b else None for (a, b), g in zip(i.tolist(), ok)]


def _match_edges(shell, mesh):
    pairs = edge_vertex_pairs(shell, mesh.vertices, 1e-7 * max(mesh.scale, 1.0))
    shape_edges = shell.Edges
    out = [None] * mesh.n_edges
    for i, pr in enumerate(pairs):
        if pr is not None:
            e = mesh.edge_index(*pr)
            out[e] = shape_edges[i]
    return out


def face_normal_angles(shell, edge, samples: int = 9):
    """Angles (radians) between the normals of the two faces of ``shell`` that share ``edge``,
    at ``samples`` points along it, measured on the FreeCAD faces (orientation included).
    Returns ``(angles (samples,), signed (samples,))``; ``signed`` is positive where the
    turn from the first face's normal to the second's is right-handed about the edge's tangent."""
    faces = shell.ancestorsOfType(edge, Part.Face)
    if len(faces) != 2:
        raise ValueError(f"edge has {len(faces)} faces in the shell, expected 2")
    a, b = faces
    t0, t1 = edge.ParameterRange
    ang, sgn = [], []
    for t in np.linspace(t0, t1, samples):
        p = edge.valueAt(float(t))
        tan = edge.tangentAt(float(t))
        na = a.normalAt(*a.Surface.parameter(p))
        nb = b.normalAt(*b.Surface.parameter(p))
        cr = na.cross(nb)
        ang.append(float(np.arctan2(cr.Length, na.dot(nb))))
        sgn.append(float(np.arctan2(cr.dot(tan) / max(tan.Length, 1e-300), na.dot(nb))))
    return np.array(ang), np.array(sgn)


def crease_angles_measured(shell, edges, samples: int = 9):
    """``(k,)`` worst-case (max over samples) unsigned normal angle across each edge in ``edges``."""
    return np.array([face_normal_angles(shell, ed, samples)[0].max() for ed in edges])
