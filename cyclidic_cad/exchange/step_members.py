"""STEP records of the curved members and the node cylinders (issue 17): each member a
:class:`~cyclidic_cad.fabrication.solids.MemberSet` rectangle revolved about its boundary circle's
axis, written as an AP214 ``MANIFOLD_SOLID_BREP`` on its exact surfaces without a kernel.

A revolved member has eight vertices (the profile at its start and its end), eight ``LINE`` edges
(the two profiles), four ``CIRCLE`` arcs (the profile corners revolved, from angle 0 at the start
to the member's angle) and six faces: the two meridian ``PLANE`` s at its ends and the four
surfaces the profile's sides sweep, a ``CYLINDRICAL_SURFACE``, a ``CONICAL_SURFACE`` (semi-angle
positive: the axis is reversed where the radius shrinks along it) or a ``PLANE`` perpendicular to
the axis, as :attr:`MemberSet.surfaces` classifies them.  A straight boundary arc gives a prism of
six planes.  Each face's bound runs counter-clockwise about the outward normal and its
``same_sense`` says whether that normal is the surface's; both are decided from the exact
geometry at the face's middle.  No parameter curves are written (readers compute them on
elementary surfaces, as for OCCT's lean files).

The parts are added in the order of the members (:func:`member_part_records`), with the same
product structure and style as the planar parts (:func:`~cyclidic_cad.exchange.step_records.part_records`).

A member of a torus net, on the torus's parallel circles and meridians:

>>> from cyclidic_cad import CyclidicNet, primitives
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> fab = fabricate(CyclidicNet.natural(primitives.torus(nu=4, nv=4)), FabricationSpec(counts=1, members=True))
>>> rec = StepRecords(first=1)
>>> w, write = member_breps(rec, fab.members)
>>> brep = write(0)
>>> text = "".join(w.out)
>>> text.count("ADVANCED_FACE"), text.count("CIRCLE("), text.count("EDGE_CURVE"), brep == rec.next - 1
(6, 4, 12, True)
"""
from __future__ import annotations

import numpy as np

from ..fabrication.solids import rotate_about
from ..vectors import unit
from .step_records import PlanarPartIds, StepContext, StepRecords, _reals, group_records, part_records, real

__all__ = ["member_part_records", "member_breps", "node_part_records"]


def _newell(P):
    """Normals ``(..., 3)`` (not normalised) of polygons ``P (..., n, 3)`` by Newell's rule."""
    return 0.5 * np.cross(P, np.roll(P, -1, axis=-2)).sum(axis=-2)


class _Writer:
    """Records of one group's member solids: ids from ``rec``, text in ``out``."""

    def __init__(self, rec: StepRecords):
        self.rec = rec
        self.out: list = []

    def add(self, body: str) -> int:
        i = self.rec.next
        self.rec.next += 1
        self.out.append("#%d=%s;\n" % (i, body))
        return i

    def point(self, xyz) -> int:
        return self.add("CARTESIAN_POINT('',(%s,%s,%s))" % xyz)

    def direction(self, xyz) -> int:
        return self.add("DIRECTION('',(%s,%s,%s))" % xyz)

    def line_edge(self, cp_a, vp_a, vp_b, d) -> int:
        dr = self.direction(d)
        vec = self.add("VECTOR('',#%d,1.)" % dr)
        ln = self.add("LINE('',#%d,#%d)" % (cp_a, vec))
        return self.add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vp_a, vp_b, ln))

    def face(self, parts, surface: int, loop_forward: bool, same_sense: bool) -> int:
        oes = [self.add("ORIENTED_EDGE('',*,*,#%d,%s)" % (e, ".T." if f else ".F.")) for e, f in parts]
        loop = self.add("EDGE_LOOP('',(%s))" % ",".join("#%d" % o for o in oes))
        bound = self.add("FACE_OUTER_BOUND('',#%d,%s)" % (loop, ".T." if loop_forward else ".F."))
        return self.add("ADVANCED_FACE('',(#%d),#%d,%s)" % (bound, surface, ".T." if same_sense else ".F."))

    def solid(self, faces) -> int:
        shell = self.add("CLOSED_SHELL('',(%s))" % ",".join("#%d" % f for f in faces))
        return self.add("MANIFOLD_SOLID_BREP('',#%d)" % shell)


def _triples(a) -> list:
    """``(..., 3)`` floats -> nested lists of ``(x, y, z)`` STEP real strings."""
    a = np.asarray(a, dtype=float)
    flat = _reals(a.reshape(-1, 3))
    t = [tuple(flat[i:i + 3]) for i in range(0, len(flat), 3)]
    n = int(np.prod(a.shape[1:-1])) if a.ndim > 2 else 1
    return [t[i:i + n] for i in range(0, len(t), n)] if a.ndim > 2 else t


_PRISM_LOOPS = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


class _Prisms:
    """The geometry of the prisms (straight members) ``idx``, computed for all at once."""

    def __init__(self, members, idx):
        P = np.asarray(members.profile, dtype=float)[idx]
        V = np.concatenate([P, P + np.asarray(members.extrusion, dtype=float)[idx][:, None]], axis=1)
        centre = V.mean(axis=1)
        loops = np.array(_PRISM_LOOPS)
        F = V[:, loops]                                     # (k, 6, 4, 3)
        n = unit(_newell(F))
        flip = np.einsum("kfi,kfi->kf", n, F.mean(axis=2) - centre[:, None]) < 0
        self.flip = flip
        n = np.where(flip[..., None], -n, n)
        edges = sorted({(min(a, b), max(a, b)) for lp in _PRISM_LOOPS for a, b in zip(lp, lp[1:] + lp[:1])})
        self.edges = edges
        E = np.array(edges)
        D = unit(V[:, E[:, 1]] - V[:, E[:, 0]])
        # the reference direction of each face plane: its first edge in the (possibly reversed) loop
        first = np.where(flip, loops[None, :, 3], loops[None, :, 0])
        second = np.where(flip, loops[None, :, 2], loops[None, :, 1])
        R = unit(np.take_along_axis(V, second[..., None], 1) - np.take_along_axis(V, first[..., None], 1))
        self.first = first.tolist()
        self.V, self.D, self.N, self.R = _triples(V), _triples(D), _triples(n), _triples(R)
        self.flip = flip.tolist()

    def write(self, w: _Writer, i: int) -> int:
        vs = []
        for xyz in self.V[i]:
            cp = w.point(xyz)
            vs.append((cp, w.add("VERTEX_POINT('',#%d)" % cp)))
        ec = {}
        for e, (a, b) in enumerate(self.edges):
            ec[(a, b)] = w.line_edge(vs[a][0], vs[a][1], vs[b][1], self.D[i][e])
        faces = []
        for f, loop in enumerate(_PRISM_LOOPS):
            order = loop[::-1] if self.flip[i][f] else loop
            parts = [(ec[(min(a, b), max(a, b))], a < b) for a, b in zip(order, order[1:] + order[:1])]
            ax = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (vs[self.first[i][f]][0], w.direction(self.N[i][f]),
                                                                w.direction(self.R[i][f])))
            faces.append(w.face(parts, w.add("PLANE('',#%d)" % ax), True, True))
        return w.solid(faces)


class _Revolved:
    """The geometry of the revolved members ``idx``, computed for all at once (see the module
    docstring); member ``k`` of ``idx`` is written by :meth:`write`."""

    def __init__(self, members, idx):
        P = np.asarray(members.profile, dtype=float)[idx]
        C = np.asarray(members.axis_point, dtype=float)[idx]
        A = unit(np.asarray(members.axis_dir, dtype=float)[idx])
        th = np.asarray(members.angle, dtype=float)[idx]
        neg = th < 0          # the same revolution about the reversed axis: arcs in the positive sense
        A = np.where(neg[:, None], -A, A)
        th = np.abs(th)
        Q = rotate_about(P, C[:, None], A[:, None], th[:, None, None])
        rel = P - C[:, None]
        z = np.einsum("kni,ki->kn", rel, A)
        radial = rel - z[..., None] * A[:, None]
        r = np.linalg.norm(radial, axis=2)
        self.bad = np.nonzero(~(r > 0).all(axis=1))[0]
        r = np.where(r > 0, r, 1.0)
        X = radial[:, 0] / r[:, :1]
        Y = np.cross(A, X)
        eps = float(getattr(members, "eps", 1e-9))
        k1 = [1, 2, 3, 0]
        Dstart = unit(P[:, k1] - P)
        Dend = unit(Q[:, k1] - Q)
        centres = C[:, None] + z[..., None] * A[:, None]
        out_s, out_e = -Y, np.cos(th)[:, None] * Y - np.sin(th)[:, None] * X
        fw_s = np.einsum("ki,ki->k", _newell(P), out_s) > 0
        fw_e = np.einsum("ki,ki->k", _newell(Q), out_e) > 0
        half = 0.5 * th[:, None, None]

        def turn(x):   # points (k, n, 3) turned halfway about each member's axis
            return rotate_about(x, C[:, None], A[:, None], half)
        rho = turn((C + X)[:, None])[:, 0] - C
        mid = 0.5 * (P + P[:, k1])
        centroid = P.mean(axis=1, keepdims=True)
        out = turn(mid) - turn(centroid)
        dz, dr = z[:, k1] - z, r[:, k1] - r
        ln = np.hypot(dz, dr)
        kind = np.where(np.abs(dz) <= eps * ln, 0, np.where(np.abs(dr) <= eps * ln, 1, 2))   # plane, cylinder, cone
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha = np.where(kind == 2, np.arctan(dr / np.where(dz == 0, 1.0, dz)), 0.0)
        axis = np.where((alpha < 0)[..., None], -A[:, None], A[:, None])
        normal = np.where((kind == 0)[..., None], A[:, None],
                          np.where((kind == 1)[..., None], rho[:, None],
                                   rho[:, None] - np.tan(np.abs(alpha))[..., None] * axis))
        u_dir = np.cross(A, rho)
        v_dir = turn(P[:, k1]) - turn(P)
        self.loop_fw = (np.einsum("kji,kji->kj", np.cross(u_dir[:, None], v_dir), out) > 0).tolist()
        self.same = (np.einsum("kji,kji->kj", normal, out) > 0).tolist()
        self.kind = kind.tolist()
        self.cone_flip = (alpha < 0).tolist()
        self.fw_s, self.fw_e = fw_s.tolist(), fw_e.tolist()
        self.P, self.Q, self.Ds, self.De = _triples(P), _triples(Q), _triples(Dstart), _triples(Dend)
        self.centres = _triples(centres)
        self.A, self.mA, self.X = _triples(A), _triples(-A), _triples(X)
        self.out_s, self.out_e = _triples(out_s), _triples(out_e)
        self.r, self.alpha = [_reals(x) for x in r], [_reals(np.abs(x)) for x in alpha]

    def write(self, w: _Writer, i: int) -> int:
        vP, vQ = [], []
        for pts, vs in ((self.P[i], vP), (self.Q[i], vQ)):
            for xyz in pts:
                cp = w.point(xyz)
                vs.append((cp, w.add("VERTEX_POINT('',#%d)" % cp)))
        start = [w.line_edge(vP[j][0], vP[j][1], vP[(j + 1) % 4][1], self.Ds[i][j]) for j in range(4)]
        end = [w.line_edge(vQ[j][0], vQ[j][1], vQ[(j + 1) % 4][1], self.De[i][j]) for j in range(4)]
        dA, dX = w.direction(self.A[i]), w.direction(self.X[i])
        cps, axes, arcs = [], [], []
        for k in range(4):
            cp = w.point(self.centres[i][k])
            ax = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (cp, dA, dX))
            circ = w.add("CIRCLE('',#%d,%s)" % (ax, self.r[i][k]))
            arcs.append(w.add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vP[k][1], vQ[k][1], circ)))
            cps.append(cp)
            axes.append(ax)
        faces = []
        for vs, edges, outd, fw, d in ((vP, start, self.out_s[i], self.fw_s[i], self.Ds[i][0]),
                                       (vQ, end, self.out_e[i], self.fw_e[i], self.De[i][0])):
            ax = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (vs[0][0], w.direction(outd), w.direction(d)))
            faces.append(w.face([(e, True) for e in edges], w.add("PLANE('',#%d)" % ax), fw, True))
        dmA = None
        for j in range(4):
            k = (j + 1) % 4
            kind = self.kind[i][j]
            if kind == 0:
                surface = w.add("PLANE('',#%d)" % axes[j])
            elif kind == 1:
                surface = w.add("CYLINDRICAL_SURFACE('',#%d,%s)" % (axes[j], self.r[i][j]))
            else:
                ax = axes[j]
                if self.cone_flip[i][j]:   # the radius shrinks along the axis: reverse it
                    if dmA is None:
                        dmA = w.direction(self.mA[i])
                    ax = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (cps[j], dmA, dX))
                surface = w.add("CONICAL_SURFACE('',#%d,%s,%s)" % (ax, self.r[i][j], self.alpha[i][j]))
            parts = [(arcs[j], True), (end[j], True), (arcs[k], False), (start[j], False)]
            faces.append(w.face(parts, surface, self.loop_fw[i][j], self.same[i][j]))
        return w.solid(faces)


def member_breps(rec: StepRecords, members, names=None) -> tuple:
    """Records of every member of a :class:`~cyclidic_cad.fabrication.solids.MemberSet`, in
    order: ``(writer, write)`` where ``write(i)`` adds member ``i``'s B-rep and returns its
    ``MANIFOLD_SOLID_BREP`` id.  Raises ``ValueError`` naming the first member with a non-finite
    coordinate or a profile corner on its axis."""
    names = list(members.names if names is None else names)
    prof = np.asarray(members.profile, dtype=float)
    bad = np.nonzero(~np.isfinite(prof).all(axis=(1, 2)))[0]
    if bad.size:
        raise ValueError(f"member {int(bad[0])} ({names[bad[0]]}) has a non-finite coordinate")
    straight = np.asarray(members.angle) == 0.0
    pi, ri = np.nonzero(straight)[0], np.nonzero(~straight)[0]
    prisms = _Prisms(members, pi) if len(pi) else None
    revolved = _Revolved(members, ri) if len(ri) else None
    if revolved is not None and len(revolved.bad):
        m = int(ri[revolved.bad[0]])
        raise ValueError(f"member {m} ({names[m]}) has a profile corner on its axis")
    where = {}
    where.update({int(m): (prisms, k) for k, m in enumerate(pi)})
    where.update({int(m): (revolved, k) for k, m in enumerate(ri)})
    w = _Writer(rec)

    def write(i: int) -> int:
        obj, k = where[i]
        return obj.write(w, k)
    return w, write


def member_part_records(rec: StepRecords, ctx: StepContext, group: str, members, names=None,
                        color=(0.5, 0.5, 0.5), occurrence_start: int = 1) -> PlanarPartIds:
    """Add the group assembly ``group`` and one named, coloured part per member of ``members`` (a
    :class:`~cyclidic_cad.fabrication.solids.MemberSet`), in their order; ids as
    :func:`~cyclidic_cad.exchange.step_records.planar_part_records` returns them."""
    names = list(members.names if names is None else names)
    if len(names) != len(members):
        raise ValueError(f"group {group!r}: {len(names)} names for {len(members)} members")
    gids = group_records(rec, ctx, group, color, occurrence_start)
    w, write = member_breps(rec, members, names)
    breps, styled, products = [], [], []
    for i, name in enumerate(names):
        brep = write(i)
        mark = rec.mark()
        products.append(part_records(rec, ctx, gids, name, occurrence_start + 1 + i, brep))
        rec.tag_since(mark, ("solid", group, i), before="".join(w.out))   # the B-rep and its part: one run
        w.out.clear()
        breps.append(brep)
        styled.append(rec.next - 1)
    return PlanarPartIds(np.array(breps, dtype=int), np.array(styled, dtype=int), np.array(products, dtype=int),
                         gids[0], gids[1])


def node_part_records(rec: StepRecords, ctx: StepContext, group: str, nodes, names=None,
                      color=(0.5, 0.5, 0.5), occurrence_start: int = 1) -> PlanarPartIds:
    """Add the group assembly ``group`` and one named, coloured part per cylinder of ``nodes``
    (a :class:`~cyclidic_cad.fabrication.solids.NodeSet`), in their order.  A cylinder is three
    faces as OCCT makes it: the ``CYLINDRICAL_SURFACE`` bounded by its two full ``CIRCLE`` edges
    and the straight seam (used once each way), and the two ``PLANE`` discs; ids as
    :func:`~cyclidic_cad.exchange.step_records.planar_part_records` returns them."""
    names = list(nodes.names if names is None else names)
    k = len(nodes)
    if len(names) != k:
        raise ValueError(f"group {group!r}: {len(names)} names for {k} nodes")
    B = np.asarray(nodes.base, dtype=float).reshape(k, 3)
    A = unit(np.asarray(nodes.axis, dtype=float).reshape(k, 3))
    H = nodes.heights()
    r = float(nodes.radius)
    bad = np.nonzero(~(np.isfinite(B).all(axis=1) & np.isfinite(A).all(axis=1) & (H > 0)))[0]
    if bad.size or not r > 0:
        i = int(bad[0]) if bad.size else 0
        raise ValueError(f"node {i} ({names[i]}) has a non-finite or empty cylinder")
    # a reference direction perpendicular to each axis (OCCT's gp_Ax2 choice does not matter)
    helper = np.where((np.abs(A[:, 2]) < 0.9)[:, None], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    X = unit(np.cross(helper, A))
    T = B + H[:, None] * A
    vb, vt = B + r * X, T + r * X
    trip = {key: _triples(v) for key, v in (("B", B), ("T", T), ("A", A), ("X", X), ("vb", vb), ("vt", vt))}
    rs = real(r)
    gids = group_records(rec, ctx, group, color, occurrence_start)
    w = _Writer(rec)
    breps, styled, products = [], [], []
    for i, name in enumerate(names):
        dA, dX = w.direction(trip["A"][i]), w.direction(trip["X"][i])
        cb, ct = w.point(trip["B"][i]), w.point(trip["T"][i])
        axb = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (cb, dA, dX))
        axt = w.add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (ct, dA, dX))
        pb, pt = w.point(trip["vb"][i]), w.point(trip["vt"][i])
        vpb, vpt = w.add("VERTEX_POINT('',#%d)" % pb), w.add("VERTEX_POINT('',#%d)" % pt)
        eb = w.add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vpb, vpb, w.add("CIRCLE('',#%d,%s)" % (axb, rs))))
        et = w.add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vpt, vpt, w.add("CIRCLE('',#%d,%s)" % (axt, rs))))
        vec = w.add("VECTOR('',#%d,1.)" % dA)
        es = w.add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vpb, vpt, w.add("LINE('',#%d,#%d)" % (pb, vec))))
        side = w.add("CYLINDRICAL_SURFACE('',#%d,%s)" % (axb, rs))
        faces = [w.face([(eb, True), (es, True), (et, False), (es, False)], side, True, True),
                 w.face([(eb, False)], w.add("PLANE('',#%d)" % axb), True, False),   # normal -A
                 w.face([(et, True)], w.add("PLANE('',#%d)" % axt), True, True)]
        brep = w.solid(faces)
        mark = rec.mark()
        products.append(part_records(rec, ctx, gids, name, occurrence_start + 1 + i, brep))
        rec.tag_since(mark, ("solid", group, i), before="".join(w.out))
        w.out.clear()
        breps.append(brep)
        styled.append(rec.next - 1)
    return PlanarPartIds(np.array(breps, dtype=int), np.array(styled, dtype=int), np.array(products, dtype=int),
                         gids[0], gids[1])
