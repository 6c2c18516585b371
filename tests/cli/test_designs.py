"""The built-in designs are what they claim, measured on the nets they build."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.errors import CyclidicInputError
from cyclidic_cad.sampling import sample_grid


def _net(res):
    s = res.spec
    return CyclidicNet(s.mesh, s.frame, s.creases)


def _crease_arc_points(net):
    """Points on the crease arcs, sampled on the patches."""
    mesh = net.mesh
    ce = net.crease_edges
    t = np.broadcast_to(np.linspace(0, 1, 33), (len(ce), 33))
    P, _ = net.patches.side_samples(mesh.edge_faces[ce, 0], mesh.edge_sides[ce, 0], t)
    return P.reshape(-1, 3)


def test_marignane_span_rise_and_tori():
    res = designs.build("marignane_hangar")
    net = _net(res)
    P = _crease_arc_points(net)
    # the valley (crease) circles spring at z = 0, 101.5 m apart, and rise 20 m
    assert P[:, 0].max() - P[:, 0].min() == pytest.approx(101.5, abs=1e-9)
    assert P[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert P[:, 2].max() == pytest.approx(20.0, abs=1e-9)
    # six shells side by side, each on its own torus, creased (valleys: negative) where they meet
    assert len(net.creases) == 5
    assert all(c.angle < 0 for c in net.creases)
    g = sample_grid(net.patches, 5, 5)
    assert res.surface_distance(g.points, g.faces).max() < 1e-9 * net.mesh.scale
    assert net.mesh.vertices[:, 1].max() == pytest.approx(60.0)


def test_marignane_parameters_change_the_measured_shape():
    net = _net(designs.build("marignane_hangar", span="80", rise="12.5", shells="2", faces_along="6"))
    P = _crease_arc_points(net)
    assert P[:, 0].max() - P[:, 0].min() == pytest.approx(80.0, abs=1e-9)
    assert P[:, 2].max() - P[:, 2].min() == pytest.approx(12.5, abs=1e-9)


def test_sphere_shells_lie_on_spheres_of_one_radius():
    res = designs.build("sphere_shells")
    net = _net(res)
    g = sample_grid(net.patches, 5, 5)
    assert res.surface_distance(g.points, g.faces).max() < 1e-9 * net.mesh.scale
    # independent check: every patch point is 75 m from one of the sphere centres on the x axis
    centres = np.array(res.claims["sphere_centres_x"])
    P = g.points.reshape(-1, 3)
    d = np.abs(np.linalg.norm(P[:, None, :] - np.stack([centres, 0 * centres, 0 * centres], 1)[None], axis=2) - 75.0)
    assert d.min(axis=1).max() < 1e-9 * 75
    # ridges (positive) inside the sails, valleys (negative) between them
    angles = [c.angle for c in net.creases]
    assert [a > 0 for a in angles] == [True, False, True, False, True]
    assert net.mesh.vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)


def test_peanut_is_an_inverted_spheroid_with_a_waist():
    res = designs.build("peanut")
    net = _net(res)
    V = net.mesh.vertices
    # the mesh vertices lie exactly on the inverted spheroid
    assert res.surface_distance(V[None], np.array([0])).max() < 1e-12 * net.mesh.scale
    # patches follow it closely (a cyclidic net through an ellipse's points, not the ellipse)
    g = sample_grid(net.patches, 4, 4)
    assert res.surface_distance(g.points, g.faces).max() < 2e-3 * net.mesh.scale
    # lying along x: a waist at x = 0 between two lobes
    r = np.hypot(V[:, 1], V[:, 2])
    waist = r[np.abs(V[:, 0]) < 1e-9]
    assert waist == pytest.approx(np.full_like(waist, 3.0), rel=1e-12)  # power / equator
    left, right = r[V[:, 0] < -1.0].max(), r[V[:, 0] > 1.0].max()
    assert left == pytest.approx(right, rel=1e-12) and left > 1.4 * waist.max()


def test_four_patch_crease_seed_side_on_torus_other_side_not():
    res = designs.build("four_patch_crease", crease_deg=30)
    net = _net(res)
    g = sample_grid(net.patches, 6, 6)
    d = res.surface_distance(g.points, g.faces)
    assert d[:2].max() < 1e-12          # faces 0 and 1, the seed side, on the torus
    assert d[2:].max() > 1e-3           # across the crease the patches leave it
    _, ang = net.normal_jumps()
    assert np.degrees(ang[net.crease_of_edge[net.mesh.interior_edges] >= 0]) == pytest.approx(30.0, abs=1e-9)
    flat = _net(designs.build("four_patch_crease", crease_deg=1e-9))
    assert res.spec.mesh.n_faces == 4 and flat.patches is not None


def test_creased_vault_single_crease_along_the_crown():
    for deg in (20.0, 45.0):
        net = _net(designs.build("creased_vault", crease_deg=deg))
        assert len(net.creases) == 1
        e, ang = net.normal_jumps()
        on = net.crease_of_edge[e] >= 0
        assert np.degrees(ang[on]) == pytest.approx(deg, abs=1e-9)
        assert ang[~on].max() < 1e-9
        # the crease runs the whole vault: boundary to boundary
        V = net.mesh.vertices
        ends = set(np.unique(net.mesh.edges[net.crease_edges]).tolist()) & set(net.mesh.boundary_vertices.tolist())
        assert len(ends) == 2
        # doubly curved: the crown line is not straight and not in one vertical plane
        crown = V[np.unique(net.mesh.edges[net.crease_edges])]
        c = crown - crown.mean(axis=0)
        assert np.linalg.svd(c, compute_uv=False)[1] > 1.0


@pytest.mark.parametrize("name,key,value", [
    ("marignane_hangar", "rise", "60"), ("marignane_hangar", "faces_along", "5"), ("peanut", "thickness", "4"),
    ("sphere_shells", "sail_length", "80"), ("four_patch_crease", "nope", "1"), ("peanut", "power", "abc"),
    ("creased_vault", "crease_deg", "nan"), ("sphere_shells", "sails", "0"), ("creased_vault", "outer_radius", "7"),
    ("creased_vault", "inner_radius", "2")])
def test_bad_parameters_name_the_parameter(name, key, value):
    with pytest.raises(CyclidicInputError) as exc:
        designs.build(name, **{key: value})
    assert exc.value.parameter == key
