"""Shrinking the openings (issue 11 item 3): refinement along curvature lines and rings on the cap spheres.

Truths used: circularity by an independent least-squares circle fit (SVD plane, algebraic circle
in it); the refined faces' patches lie on the *original* net's patches (closest-point search on
the original patches, scipy); the ring faces' patches lie on the original cap sphere (distance
from its centre); the opening size as the largest distance between two loop vertices; the ring
count from the combinatorics (a ring from ``k`` to ``k - 2`` edges per side of an ``n``-gon has
``n (k - 1)`` quads); valence 4 everywhere inside (CyclidicNet accepts the mesh).
"""
import importlib.util

import numpy as np
import pytest
from scipy.optimize import least_squares

from cyclidic_cad.errors import CyclidicInputError
from cyclidic_cad.openings import ShrinkError, shrink_openings
from cyclidic_cad.openings.caps import fit_cap
from cyclidic_cad.openings.shrink import ring_rings


def _circle_fit_residual(q):
    """``(m,)``: largest distance of a quad's corners from its least-squares circle, over the radius."""
    out = np.empty(len(q))
    for i, p in enumerate(q):
        g = p.mean(axis=0)
        _, _, vt = np.linalg.svd(p - g)
        off = np.abs((p - g) @ vt[2])
        xy = np.stack([(p - g) @ vt[0], (p - g) @ vt[1]], axis=1)
        M = np.c_[xy, np.ones(4)]
        sol = np.linalg.lstsq(M, (xy ** 2).sum(axis=1), rcond=None)[0]
        c = sol[:2] / 2
        R = np.sqrt(sol[2] + c @ c)
        out[i] = max(np.abs(np.linalg.norm(xy - c, axis=1) - R).max(), off.max()) / R
    return out


def _size(mesh, loop):
    P = mesh.vertices[loop]
    return float(np.linalg.norm(P[:, None] - P[None], axis=-1).max())


@pytest.fixture(scope="module")
def dome_shrunk(dome_sphere):
    before = max(_size(dome_sphere.net.mesh, o.loop) for o in dome_sphere.openings.openings)
    L = 0.34 * before
    return dome_sphere, shrink_openings(dome_sphere, max_opening=L), L


def test_dome_openings_no_larger_than_asked(dome_shrunk):
    r, s, L = dome_shrunk
    assert s.refinement == 3
    for o0, o, p in zip(r.openings.openings, s.openings.openings, s.per_opening):
        assert _size(s.net.mesh, o.loop) <= L < _size(r.net.mesh, o0.loop)
        assert p.size_after == pytest.approx(_size(s.net.mesh, o.loop), abs=0)
        assert p.sides_before == (2, 2, 2) and p.sides_after == (2, 2, 2) and p.rings == 2
    # 4 openings, each 3 sides: rings 6 -> 4 -> 2 edges per side: 3 (5 + 3) quads each
    assert len(s.ring_faces) == 4 * 3 * (5 + 3)


def test_dome_closure_and_circularity(dome_shrunk):
    r, s, _ = dome_shrunk
    assert s.net.closure_error <= 1e-10                    # every interior edge of the new net
    assert np.all(s.closure <= 1e-10) and len(s.closure) == 4
    assert _circle_fit_residual(s.net.mesh.quads).max() <= 1e-10
    # no irregular vertex inside: every new vertex (the corners too) has valence 4
    inner = np.setdiff1d(np.unique(s.net.mesh.faces), s.net.mesh.boundary_vertices)
    assert np.all(s.net.mesh.valence[inner] == 4)


def test_refined_patches_are_the_original_surface(dome_shrunk):
    """The refinement is exact: points of the new patches outside the rings lie on the original
    patches (closest point found independently of the layout's parameters)."""
    r, s, _ = dome_shrunk
    old = r.net.patches
    grid = np.linspace(0, 1, 11)
    Pold = old.evaluate(grid, grid).reshape(len(old), -1, 3)
    keep = np.setdiff1d(np.arange(s.net.mesh.n_faces), s.ring_faces)
    pts = s.net.patches.evaluate([0.3, 0.7], [0.4], faces=keep).reshape(-1, 3)
    worst = 0.0
    for p in pts:
        d = np.linalg.norm(Pold - p, axis=-1)
        f, k = np.unravel_index(np.argmin(d), d.shape)
        x0 = [grid[k // 11], grid[k % 11]]
        fit = least_squares(lambda x: old.evaluate([x[0]], [x[1]], faces=[f]).reshape(3) - p, x0,
                            bounds=([-0.05, -0.05], [1.05, 1.05]), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        worst = max(worst, float(np.linalg.norm(fit.fun)))
    assert worst <= 1e-10


def test_rings_lie_on_the_original_cap_spheres_and_caps_close_exactly(dome_shrunk):
    r, s, _ = dome_shrunk
    ps = s.net.patches
    t = np.linspace(0, 1, 5)
    for o, cap0, cap, rf in zip(s.openings.openings, r.caps, s.caps, s.opening_ring_faces):
        c0, r0 = np.asarray(cap0.centre), cap0.radius
        P = ps.evaluate(t, t, faces=rf)
        assert np.abs(np.linalg.norm(P - c0, axis=-1) - r0).max() <= 1e-9
        # the new loop's arcs are on the same sphere: the cap closing it is the original one
        g = fit_cap(s.net, o, "sphere")
        assert g.gap <= 1e-10 and cap.gap <= 1e-10
        assert np.abs(g.centre - c0).max() <= 1e-8 and abs(g.radius - r0) <= 1e-8
    assert sum(len(o.loop) for o in s.openings.openings) == 4 * 6


def test_strip_closure_kept_and_new_closed_strips_reported(dome_shrunk):
    """The dome's closed bottom strip is cut into more faces but its parameters still come back;
    the closed strips through the rings (new) are measured and reported, not closed."""
    from cyclidic_cad.fabrication import PanelLayoutError, panel_layout
    from cyclidic_cad.openings import closed_strips, strip_closures
    r, s, _ = dome_shrunk
    strips = closed_strips(s.net.mesh)
    through = np.array([np.isin(fs, s.ring_faces).any() for fs, _ in strips])
    clos = strip_closures(s.net, strips)
    assert (~through).sum() == 1 and np.abs(clos[~through]).max() <= 1e-10
    assert through.any() and np.array_equal(np.sort(np.abs(clos)), np.sort(np.abs(s.strips)))
    assert "closed strips" in s.message
    with pytest.raises(PanelLayoutError, match="closes on itself"):
        panel_layout(s.net, counts=2)


@pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")
def test_shrunk_dome_shell_with_caps(dome_shrunk):
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp
    from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape
    from cyclidic_cad.occ import build_shell
    from cyclidic_cad.occ.caps import cap_shell
    _, s, _ = dome_shrunk
    ns = build_shell(s.net)
    cs = cap_shell(ns, s.openings.openings, s.caps)
    assert BRepCheck_Analyzer(cs.shell).IsValid()
    anc = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(cs.shell, TopAbs_EDGE, TopAbs_FACE, anc)
    for o, es in zip(s.openings.openings, cs.cap_edges):
        assert len(es) == len(o.loop) == 6
        for e in es:
            assert anc.FindFromKey(ns.edges_by_mesh_edge[e]).Size() == 2


def test_shrunk_dome_fabrication_invariants(dome_shrunk):
    from cyclidic_cad.fabrication import FabricationSpec, fabricate
    from cyclidic_cad.fabrication.caps import cap_parts
    _, s, _ = dome_shrunk
    fab = fabricate(s.net, FabricationSpec(counts=1, members=False, beams="all", nodes="net"))
    lay = fab.layout
    pm = lay.mesh
    q = pm.quads
    n = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    plan = np.abs(np.einsum("ij,ij->i", q[:, 3] - q[:, 0], n)) / np.linalg.norm(q.max(1) - q.min(1), axis=1)
    assert plan.max() <= 1e-10
    E, a = pm.edges, lay.edge_axes
    c = np.cross(pm.vertices[E[:, 1]] - pm.vertices[E[:, 0]], a[:, 0])
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    assert np.abs(np.einsum("ij,ij->i", c, a[:, 1])).max() <= 1e-10          # torsion-free nodes
    inner = (pm.edge_faces >= 0).all(axis=1)
    assert np.array_equal(~inner, np.isin(lay.edge_net_edge, s.net.mesh.boundary_edges))   # watertight
    cp = cap_parts(fab, s.openings.openings, s.caps)
    for i, cap in enumerate(s.caps):
        base = cp.panels.vertices[cp.panel_opening == i, :3]
        assert np.abs(np.linalg.norm(base - cap.centre, axis=2) - cap.radius).max() <= 1e-9


def test_nothing_to_do_when_already_small(dome_sphere):
    s = shrink_openings(dome_sphere, max_opening=10.0)
    assert s.refinement == 1 and s.net is dome_sphere.net and len(s.ring_faces) == 0


def test_errors_name_the_problem(dome_open, dome_sphere):
    with pytest.raises(ShrinkError, match=r"opening at vertex \d+: its boundary arcs are .* off one sphere"):
        shrink_openings(dome_open, max_opening=0.2)
    with pytest.raises(CyclidicInputError, match="max_opening must be a positive length"):
        shrink_openings(dome_sphere, max_opening=0.0)
    from cyclidic_cad.openings import build_openings
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    with pytest.raises(CyclidicInputError, match="needs caps='sphere'"):
        build_openings(cube_sphere_dome(4), max_opening=0.2)
    with pytest.raises(ValueError, match="side 0 has 2 edges; a ring needs at least 4"):
        ring_rings(np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1]], float), [0, 2, 4, 6], 1)


def test_rings_in_a_square_are_concyclic():
    """A square loop with 6 edges per side: 2 rings of concyclic quads (determinant truth)."""
    t = np.linspace(0, 1, 7)[:-1]
    W = np.concatenate([np.c_[t, 0 * t], np.c_[1 + 0 * t, t], np.c_[1 - t, 1 + 0 * t], np.c_[0 * t, 1 - t]])
    pts, Q, inner, ic = ring_rings(W, [0, 6, 12, 18], 2)
    X = np.concatenate([W, pts])
    assert len(Q) == 4 * (5 + 3) and len(inner) == 8 and len(ic) == 4
    q = X[Q]
    M = np.concatenate([q, (q * q).sum(-1, keepdims=True), np.ones(q.shape[:2] + (1,))], axis=-1)
    assert np.abs(np.linalg.det(M)).max() <= 1e-14
    # the last loop is a square of side 1/3 (2 edges per side) inside the first
    P = X[inner]
    assert np.ptp(P[:, 0]) == pytest.approx(1 / 3, abs=1e-12) and np.ptp(P[:, 1]) == pytest.approx(1 / 3, abs=1e-12)


def test_torus_corner_one_ring():
    """The valence-3 corner on a torus: the opening halves with one ring (r = 2); closure, circularity
    and the cap sphere as on the dome."""
    from cyclidic_cad.openings import build_openings
    from cyclidic_cad.openings.testmeshes import torus_corner3
    r = build_openings(torus_corner3(3), caps="sphere")
    assert r.converged, r.message
    (o0,) = r.openings.openings
    before = _size(r.net.mesh, o0.loop)
    s = shrink_openings(r, max_opening=0.6 * before)
    (o,) = s.openings.openings
    assert s.refinement == 2 and len(s.ring_faces) == 3 * 3
    assert _size(s.net.mesh, o.loop) <= 0.6 * before
    assert s.closure[0] <= 1e-10 and s.net.closure_error <= 1e-10
    assert _circle_fit_residual(s.net.mesh.quads).max() <= 1e-10
    c0 = r.caps[0]
    P = s.net.patches.evaluate(np.linspace(0, 1, 5), np.linspace(0, 1, 5), faces=s.ring_faces)
    assert np.abs(np.linalg.norm(P - c0.centre, axis=-1) - c0.radius).max() <= 1e-9
    assert s.caps[0].gap <= 1e-10
    # two rings (r = 3) fold on this wavy loop: refused, naming the opening and the ring
    with pytest.raises(ShrinkError, match=r"opening at vertex 0: no 2 rings of circular quads on its cap sphere: "
                                          r"\d+ of the 24 ring quads fold or collapse \(the first in ring \d\)"):
        shrink_openings(r, max_opening=0.45 * before)
    # through build_openings(max_opening=): the same result, reported
    b = build_openings(torus_corner3(3), caps="sphere", max_opening=0.6 * before)
    assert b.converged and b.shrink is not None and b.net.mesh.n_faces == s.net.mesh.n_faces
    assert "shrink: refinement 2 (1 rings)" in b.message


def _right_angled_ngon(n, k):
    """A plane ``n``-gon whose sides are circular arcs meeting at right angles (each arc turns by
    ``(360 - 90 n) / n`` degrees: convex for 3, concave for 5), ``k`` points per side."""
    turn = np.radians(360.0 - 90.0 * n) / n
    A = np.stack([np.cos(2 * np.pi * np.arange(n) / n), np.sin(2 * np.pi * np.arange(n) / n)], 1)
    pts, tangents = [], []
    for j in range(n):
        a, b = A[j], A[(j + 1) % n]
        c = np.linalg.norm(b - a)
        R = c / (2 * np.sin(abs(turn) / 2))
        nrm = np.array([-(b - a)[1], (b - a)[0]]) / c
        O = (a + b) / 2 + np.sign(turn) * np.sqrt(R * R - c * c / 4) * nrm
        a0 = np.arctan2(*(a - O)[::-1])
        for i in range(k):
            t = a0 + turn * i / k
            pts.append(O + R * np.array([np.cos(t), np.sin(t)]))
        te = [np.array([-np.sin(x), np.cos(x)]) * np.sign(turn) for x in (a0, a0 + turn)]
        tangents.append(te)
    # the arcs meet at right angles (the construction's truth)
    for j in range(n):
        assert abs(tangents[j - 1][1] @ tangents[j][0]) < 1e-12
    return np.array(pts)


@pytest.mark.parametrize("n", [3, 5])
@pytest.mark.parametrize("rings", [1, 2, 3])
def test_rings_in_right_angled_ngons(n, rings):
    """Regular right-angled n-gons (the picture of a regular opening on its cap sphere after the
    stereographic projection): the rings' quads are concyclic (determinant), convex, and the
    inner loop is an n-gon with 2 edges per side, inside the first."""
    k = 2 * (rings + 1)
    W = _right_angled_ngon(n, k)
    pts, Q, inner, ic = ring_rings(W, np.arange(n) * k, rings)
    X = np.concatenate([W, pts])
    assert len(Q) == n * sum(2 * (rings + 1 - i) - 1 for i in range(rings))
    q = X[Q]
    h = np.linalg.norm(np.roll(q, -1, axis=1) - q, axis=-1).mean(axis=1)
    M = np.concatenate([q, (q * q).sum(-1, keepdims=True), np.ones(q.shape[:2] + (1,))], axis=-1)
    assert (np.abs(np.linalg.det(M)) / h ** 4).max() <= 1e-10
    d = np.roll(q, -1, axis=1) - q
    turn = d[..., 0] * np.roll(d, -1, axis=1)[..., 1] - d[..., 1] * np.roll(d, -1, axis=1)[..., 0]
    assert np.all(turn > 0) or np.all(turn < 0)              # every quad convex, all the same way
    assert len(inner) == 2 * n and len(ic) == n
    assert np.linalg.norm(X[inner], axis=1).max() < np.linalg.norm(W, axis=1).min()


def test_collapsed_ring_quads_are_refused():
    """A loop whose side doubles back makes ring quads with coinciding corners: refused as a fold
    (the sine test of a zero-length side is not a number, and counts as bad)."""
    W = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [4, 1], [4, 2], [4, 3], [4, 4], [3, 4], [2, 4], [1, 4],
                  [0, 4], [0, 3], [0, 2], [0, 1]], float)
    W[5:8] = W[5]                                        # three points of one side on top of each other
    with pytest.raises(ValueError, match="fold or collapse"):
        ring_rings(W, [0, 4, 8, 12], 1, max_iter=0)
