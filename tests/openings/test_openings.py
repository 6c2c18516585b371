"""Openings around irregular vertices: topology, frame closure, caps.

Truths used: the quarter turn of the combinatorial factor (a property of the valence), circles
computed here from three corners (not the library's residuals), G1 continuity and shared arcs
measured on the patches, and spheres checked point by point on the exact boundary arcs.
"""
import numpy as np
import pytest

from cyclidic_cad import CyclidicNet
from cyclidic_cad.errors import FrameClosureError
from cyclidic_cad.openings import (OpeningError, build_openings, loop_factors, make_openings, seed_frame)
from cyclidic_cad.openings.testmeshes import cube_sphere_dome, saddle_valence5, sector_disk, torus_corner3
from cyclidic_cad.optimize import circularize

CASES = {"dome": lambda: cube_sphere_dome(4), "saddle5": lambda: saddle_valence5(3),
         "torus3": lambda: torus_corner3(3)}


def _circle_residual(q):
    """Distance of q[3] from the circle through q[0..2], relative to its radius (own formula)."""
    a, b, c, d = q
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    centre = a + (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2 * (n @ n))
    r = np.linalg.norm(a - centre)
    nh = n / np.linalg.norm(n)
    h = (d - centre) @ nh
    rho = np.linalg.norm(d - centre - h * nh)
    return np.hypot(h, rho - r) / r


@pytest.fixture(scope="module", params=sorted(CASES))
def built(request):
    mesh = CASES[request.param]()
    return request.param, mesh, build_openings(mesh)


def test_openings_topology():
    mesh = cube_sphere_dome(4)
    ops = make_openings(mesh)
    assert len(ops.openings) == 4
    bnd = {tuple(e) for e in ops.mesh.edges[ops.mesh.boundary_edges].tolist()}
    for o in ops.openings:
        assert o.valence == 3 and len(o.loop) == 6 and o.n_sides == 3
        # the removed faces are exactly those at the centre
        assert set(o.removed_faces) == set(np.nonzero((mesh.faces == o.centres[0]).any(axis=1))[0])
        # every loop edge is a boundary edge of the opened mesh
        for a, b in zip(o.loop, np.roll(o.loop, -1)):
            assert (min(a, b), max(a, b)) in bnd
        # the ring chain is closed and consecutive faces share an edge through which it crosses
        f = ops.mesh.faces
        for j, (x, s) in enumerate(zip(o.ring_faces, o.ring_sides)):
            y = o.ring_faces[(j + 1) % len(o.ring_faces)]
            edge = {int(f[x, s]), int(f[x, (s + 1) % 4])}
            assert edge <= set(f[y].tolist())


def test_combinatorial_quarter_turn():
    for mesh in (cube_sphere_dome(4), saddle_valence5(3)):
        ops = make_openings(mesh)
        for o in ops.openings:
            _, B = loop_factors(ops.mesh, o)
            assert np.allclose(B @ [0, 0, 1], [0, 0, 1])
            assert abs(np.trace(B) - 1.0) < 1e-15          # rotation by 90 degrees about the normal
            assert abs(np.linalg.det(B) - 1.0) < 1e-15


def test_star_reaching_boundary_is_refused():
    mesh = sector_disk(5, k=1)
    with pytest.raises(OpeningError) as e:
        make_openings(mesh)
    assert e.value.vertex == 0


def test_without_closure_the_net_does_not_close():
    ops = make_openings(cube_sphere_dome(4))
    res = circularize(ops.mesh)
    assert res.converged
    with pytest.raises(FrameClosureError):
        CyclidicNet(res.mesh, seed_frame(res.mesh, int(ops.openings[0].ring_faces[0])))


def test_build_closes_and_is_circular(built):
    name, mesh, res = built
    assert res.converged, res.message
    net = res.net
    assert np.all(res.closure <= 1e-10)
    # the net's own check over every interior edge passed; re-check every face's circle here
    for q in net.mesh.quads:
        assert _circle_residual(q) < 1e-9
    # G1 across every interior edge (including the ones closing the rings) and shared arcs
    edges, ang = net.normal_jumps(7)
    assert ang.max() < 1e-7
    assert net.edge_point_mismatch < 1e-9 * net.mesh.scale
    # the net lives on the opened mesh: no irregular interior vertex is left
    inner = np.setdiff1d(np.unique(net.mesh.faces), net.mesh.boundary_vertices)
    assert np.all(net.mesh.valence[inner] == 4)


def test_sphere_caps_on_dome():
    mesh = cube_sphere_dome(4)
    res = build_openings(mesh, caps="sphere")
    assert res.converged, res.message
    assert np.all(res.closure <= 1e-10)
    ps = res.net.patches
    t = np.broadcast_to(np.linspace(0, 1, 33), (1, 33))
    for o, cap in zip(res.openings.openings, res.caps):
        assert cap.kind == "sphere"
        for f, s in zip(cap.faces, cap.sides):
            P, N = ps.side_samples([f], [s], t)
            d = np.linalg.norm(P[0] - cap.centre, axis=1) - cap.radius
            assert np.abs(d).max() < 1e-10 * cap.radius
            # Joachimsthal: the net is tangent to the cap sphere along the boundary
            radial = (P[0] - cap.centre) / np.linalg.norm(P[0] - cap.centre, axis=1)[:, None]
            assert np.abs(np.abs(np.einsum("ij,ij->i", radial, N[0])) - 1).max() < 1e-8


def test_valence_error_lists_vertices_and_says_which_option_applies():
    from cyclidic_cad.errors import MeshError
    mesh = cube_sphere_dome(4)
    with pytest.raises(MeshError) as e:
        CyclidicNet(mesh, seed_frame(mesh, 0))
    msg = str(e.value)
    assert msg.startswith("4 interior vertices are irregular (4 of valence 3): 0 (valence 3), 4 (valence 3), "
                          "20 (valence 3), 24 (valence 3)")
    assert "build_openings" in msg and "4 openings with 3 sides" in msg
    small = sector_disk(5, k=1)            # the star is the whole mesh: openings do not apply
    with pytest.raises(MeshError) as e:
        CyclidicNet(small, seed_frame(small, 0))
    assert "openings do not apply" in str(e.value) and "remesh" in str(e.value)
