"""Fabrication around openings and caps (issue 11).

Truths used: planarity as the determinant of four points, torsion as the triple product of an
edge and its two node axes, watertightness as panel edges shared by exactly two panels except
on the net's boundary, points on the cap sphere by their distance from its centre, and the
curved cap panel's volume against the spherical-shell closed form ``Omega (r1^3 - r0^3) / 3``
with the solid angle ``Omega`` from Gauss-Bonnet on the exact boundary circles (circumcircles
computed here).
"""
import importlib.util

import numpy as np
import pytest

from cyclidic_cad.fabrication import FabricationSpec, PanelLayoutError, fabricate, panel_layout
from cyclidic_cad.fabrication.caps import cap_parts, loop_panel_vertices


def _det_planarity(q):
    """``(k,)``: distance of the 4th corner from the plane of the first three, over the diameter."""
    n = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    d = np.abs(np.einsum("ij,ij->i", q[:, 3] - q[:, 0], n))
    return d / np.linalg.norm(q.max(axis=1) - q.min(axis=1), axis=1)


def _torsion(p0, p1, a0, a1):
    """Angle between ``a1`` and the plane through the edge ``p0 p1`` and ``a0``."""
    c = np.cross(p1 - p0, a0)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    return np.arcsin(np.clip(np.abs(np.einsum("ij,ij->i", c, a1)), 0, 1))


def test_without_strip_closure_only_one_panel_fits():
    """The dome's bottom row goes round all four openings: without its parameter closure in the
    optimisation a layout with two panels across it is not watertight (refused, named)."""
    from cyclidic_cad.openings import build_openings
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    r = build_openings(cube_sphere_dome(4), strip_closure=False)
    assert r.converged and len(r.strips) == 0
    with pytest.raises(PanelLayoutError, match="closes on itself"):
        panel_layout(r.net, counts=2)


def test_fabrication_around_openings_keeps_invariants(dome_open):
    r = dome_open
    assert len(r.strips) == 1 and abs(r.strips[0]) < 1e-12
    fab = fabricate(r.net, FabricationSpec(counts=2, members=True, beams="all", nodes="net"))
    lay = fab.layout
    pm = lay.mesh
    assert _det_planarity(pm.quads).max() <= 1e-12
    E = pm.edges
    a = lay.edge_axes
    assert _torsion(pm.vertices[E[:, 0]], pm.vertices[E[:, 1]], a[:, 0], a[:, 1]).max() <= 1e-12
    # watertight: every panel edge is shared by two panels, except the ones on the net's boundary
    # (the openings' loops and the dome's rim), and those cover each boundary arc with 2 chords
    inner = (pm.edge_faces >= 0).all(axis=1)
    on_net_boundary = np.isin(lay.edge_net_edge, r.net.mesh.boundary_edges)
    assert np.array_equal(~inner, on_net_boundary)
    assert np.count_nonzero(~inner) == 2 * len(r.net.mesh.boundary_edges)
    # the panels' corners coincide with the patches' grid points (no gap between neighbours)
    assert lay.seam_gap <= 1e-12
    # every panel vertex on an opening's loop is on the net's loop arcs: the loops are closed chains
    for o in r.openings.openings:
        ring = loop_panel_vertices(lay, o)
        assert len(ring) == 2 * len(o.loop)
        # every second one is a net vertex of the loop, in the loop's order
        assert np.abs(pm.vertices[ring[::2]] - r.net.mesh.vertices[o.loop]).max() <= 1e-14
        for x, y in zip(ring, np.roll(ring, -1)):
            e = pm.edge_index(int(x), int(y))
            assert not inner[e]
    assert fab.beams is not None and len(fab.beams) and (fab.beams.volumes() > 0).all()


@pytest.fixture(scope="module")
def capped_fab(dome_sphere):
    r = dome_sphere
    fab = fabricate(r.net, FabricationSpec(counts=2, members=False, beams="none", nodes="none"))
    return r, fab


def test_planar_cap_panels(capped_fab):
    r, fab = capped_fab
    cp = cap_parts(fab, r.openings.openings, r.caps)
    lay = fab.layout
    pm = lay.mesh
    ps = cp.panels
    assert len(ps) == sum(2 * len(o.loop) for o in r.openings.openings)
    V = ps.vertices                                  # (k, 6, 3): base triangle, top triangle
    for i, (o, cap) in enumerate(zip(r.openings.openings, r.caps)):
        own = cp.panel_opening == i
        c = np.asarray(cap.centre)
        base = V[own, :3]
        # base corners on the cap sphere (the loop's panel vertices and the pole)
        assert np.abs(np.linalg.norm(base - c, axis=2) - cap.radius).max() <= 1e-9
        # side faces are planar (radial: through the centre), top/bottom parallel
        for s in range(3):
            q = V[own][:, [s, (s + 1) % 3, 3 + (s + 1) % 3, 3 + s]]
            assert _det_planarity(q).max() <= 1e-12
        nb = np.cross(V[own, 1] - V[own, 0], V[own, 2] - V[own, 0])
        nt = np.cross(V[own, 4] - V[own, 3], V[own, 5] - V[own, 3])
        assert (np.linalg.norm(np.cross(nb, nt), axis=1) / np.linalg.norm(nb, axis=1) / np.linalg.norm(nt, axis=1)).max() <= 1e-12
        # torsion-free: radial axes along every cap panel edge
        ax = cp.panel_axes[own]
        for s in range(3):
            t = _torsion(base[:, s], base[:, (s + 1) % 3], ax[:, s], ax[:, (s + 1) % 3])
            assert t.max() <= 1e-12
        # watertight with the net's panels: the fan's outer edges are the layout's loop chords,
        # each once; its spokes are shared by two cap panels
        ring = cp.loops[i]
        idx = {tuple(np.round(pm.vertices[v], 12)): int(v) for v in ring}
        outer = set()
        spokes = {}
        for tri in base:
            ids = [idx.get(tuple(np.round(p, 12)), -1) for p in tri]
            on = [k for k in range(3) if ids[k] >= 0]
            assert len(on) == 2
            outer.add(frozenset(ids[k] for k in on))
            for k in on:
                spokes[ids[k]] = spokes.get(ids[k], 0) + 1
        chords = {frozenset((int(a), int(b))) for a, b in zip(ring, np.roll(ring, -1))}
        assert outer == chords and set(spokes.values()) == {2}
        for ch in chords:
            assert not (pm.edge_faces[pm.edge_index(*ch)] >= 0).all()   # a boundary edge of the net's panels
    # the net's node axes at the loop equal the cap's radial axes (up to the optimisation's residual)
    assert cp.axis_mismatch <= 1e-9
    assert (ps.volumes() > 0).all()


def _circle(a, m, b):
    """Centre, radius and unit plane normal (a -> m -> b counter-clockwise) of three points."""
    ab, am = b - a, m - a
    n = np.cross(am, ab)
    centre = a + (np.cross(n, am) * (ab @ ab) + np.cross(ab, n) * (am @ am)) / (2 * (n @ n))
    return centre, np.linalg.norm(a - centre), n / np.linalg.norm(n)


def _solid_angle(arcs, c):
    """Gauss-Bonnet: the solid angle of the sphere region bounded by circular arcs ``(L, 3, 3)``."""
    turning = 0.0
    tangents = []
    for a, m, b in arcs:
        q, rho, nrm = _circle(a, m, b)
        ua, ub = (a - q) / rho, (b - q) / rho
        ta, tb = np.cross(nrm, ua), np.cross(nrm, ub)
        theta = np.arctan2(np.cross(ua, ub) @ nrm, ua @ ub) % (2 * np.pi)
        N = (a - c) / np.linalg.norm(a - c)
        kg = ((q - a) / rho ** 2) @ np.cross(N, ta)
        turning += kg * rho * theta
        tangents.append((a, ta, tb))
    for i, (b_pt, _, tb) in enumerate(tangents):
        nxt_a, nxt_t, _ = tangents[(i + 1) % len(tangents)]
        N = (nxt_a - c) / np.linalg.norm(nxt_a - c)
        turning += np.arctan2(np.cross(tb, nxt_t) @ N, tb @ nxt_t)
    return 2 * np.pi - abs(turning)


@pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")
def test_curved_cap_panel_solid(capped_fab):
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    from cyclidic_cad.occ.caps import cap_panel_solid
    r, fab = capped_fab
    cp = cap_parts(fab, r.openings.openings, r.caps, kind="curved")
    assert cp.panels is None and len(cp.shells) == 4
    # the arcs are those of the net's boundary: on the cap sphere
    for sh, cap in zip(cp.shells, r.caps):
        assert np.abs(np.linalg.norm(sh.arcs - sh.centre, axis=2) - cap.radius).max() <= 1e-9
        S = cap_panel_solid(sh)
        assert BRepCheck_Analyzer(S).IsValid()
        p = GProp_GProps()
        BRepGProp.VolumeProperties_s(S, p)
        r0, r1 = sh.radii
        assert abs(r1 - r0 - fab.spec.panel_thickness) < 1e-12
        omega = _solid_angle(sh.arcs, sh.centre)
        assert 0 < omega < 0.5                       # a small cap, not the rest of the sphere
        exact = omega * (r1 ** 3 - r0 ** 3) / 3.0
        assert abs(p.Mass() - exact) <= 1e-6 * exact
