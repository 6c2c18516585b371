"""Mesh diagnosis: corner angles and folded quads on constructed quads, every irregular vertex,
polylines off the principal directions on grids turned by a known angle, singular patches of a
circularized turned grid, and no problem on principal (torus) grids."""
import json

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, QuadMesh, SingularPatchError, primitives
from cyclidic_cad.analysis import corner_angles, diagnose, folded_quads
from cyclidic_cad.optimize import circularize

from .surfaces import quad_grid, rotated_grid, torus


def test_corner_angles_and_folds_of_constructed_quads():
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    rhombus = [[0, 0, 0], [1, 0, 0], [1.5, np.sqrt(3) / 2, 0], [0.5, np.sqrt(3) / 2, 0]]   # 60 / 120
    bowtie = [[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]]
    dart = [[0, 0, 0], [2, 0, 0], [0.5, 0.5, 0], [0, 2, 0]]                               # reflex at 2
    skew = [[0, 0, 0], [1, 0, 0.3], [1, 1, 0], [0, 1, 0.3]]                                # hypar quad
    flat_corner = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]]                             # 180 at 1
    q = np.array([square, rhombus, bowtie, dart, skew, flat_corner], dtype=float)
    ang = np.degrees(corner_angles(q))
    np.testing.assert_allclose(ang[0], 90)
    np.testing.assert_allclose(ang[1], [60, 120, 60, 120])
    np.testing.assert_allclose(ang[5, 1], 180)
    np.testing.assert_array_equal(folded_quads(q), [False, False, True, True, False, False])
    # turned around, or reversed, the verdict is the same
    R = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))[0]
    np.testing.assert_array_equal(folded_quads(q @ R.T + 5.0), folded_quads(q))
    np.testing.assert_array_equal(folded_quads(q[:, ::-1]), folded_quads(q))


def test_principal_torus_grid_is_fine():
    d = diagnose(primitives.torus(R=3, r=1, nu=24, nv=12, u_range=(0, 2.5), v_range=(-1.2, 1.2)))
    assert d.ok and d.problems == []
    assert d.circular and len(d.folded) == 0 and len(d.irregular) == 0
    assert d.median_deviation_deg < 0.5
    assert d.singular is not None and len(d.singular) == 0 and len(d.infinite) == 0
    # arcs of a 24 x 12 grid over 2.5 and 2.4 rad: 2.5/24 and 2.4/12 rad
    assert d.max_arc_angle_deg == pytest.approx(np.degrees(2.4 / 12), rel=1e-6)
    json.dumps(d.as_dict())


def test_grid_turned_off_the_curvature_lines_is_told_to_remesh():
    n = 12
    U, V = rotated_grid(n, np.radians(30), (1.0, 0.5), (0.4, 1.2))
    X, _, _ = torus(U, V)
    m = quad_grid(X, n)
    d = diagnose(m)
    assert not d.ok and not d.circular
    assert abs(d.median_deviation_deg - 30) < 6
    assert d.median_twist_deg > 2.0
    line = next(p for p in d.problems if "not circular" in p)
    assert f"{d.median_deviation_deg:.1f} deg (median" in line
    assert "remesh along curvature lines (cyclidic-cad remesh)" in line
    rep = d.as_dict()
    assert rep["ok"] is False and rep["median_principal_deviation_deg"] == pytest.approx(d.median_deviation_deg)
    json.dumps(rep)


def test_circularized_turned_grid_has_singular_patches_and_the_cause_is_named():
    n = 12
    U, V = rotated_grid(n, np.radians(40), (1.0, 0.5), (0.5, 1.5))
    X, _, _ = torus(U, V)
    before = diagnose(quad_grid(X, n))
    res = circularize(quad_grid(X, n))
    assert res.converged, res.message
    d = diagnose(res.mesh)
    assert d.circular and len(d.singular) > 0
    # the net itself refuses the same face
    with pytest.raises(SingularPatchError) as ei:
        CyclidicNet.natural(res.mesh).patches
    assert ei.value.face == d.singular[0]
    line = next(p for p in d.problems if "singular cyclide patches" in p)
    assert f"{len(d.singular)} faces" in line and str(int(d.singular[0])) in line
    # the input's misalignment is what the diagnosis of the input names
    assert before.median_deviation_deg > 30 and any("cyclidic-cad remesh" in p for p in before.problems)


def test_every_irregular_vertex_is_reported():
    # the surface of a cube, each side a 3 x 3 grid: closed, its eight corners (known by
    # position) have valence 3, every other vertex 4
    k = 3
    pts, faces, index = [], [], {}

    def vid(p):
        key = tuple(np.round(p, 9))
        if key not in index:
            index[key] = len(pts)
            pts.append(p)
        return index[key]

    s = np.linspace(-1, 1, k + 1)
    for axis in range(3):
        for sign in (-1, 1):
            for i in range(k):
                for j in range(k):
                    quad = []
                    for a, b in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)):
                        p = np.zeros(3)
                        p[axis] = sign
                        p[(axis + 1) % 3], p[(axis + 2) % 3] = s[a], s[b]
                        quad.append(vid(p))
                    faces.append(quad if sign > 0 else quad[::-1])
    mesh = QuadMesh(np.array(pts), np.array(faces))
    corners = sorted(i for i, p in enumerate(pts) if np.all(np.abs(p) == 1))
    d = diagnose(mesh)
    np.testing.assert_array_equal(d.irregular, corners)
    np.testing.assert_array_equal(d.irregular_valence, 3)
    line = d.problems[0]
    assert line.startswith("8 interior vertices are irregular (8 of valence 3)")
    assert all(f"{c} (valence 3)" in line for c in corners)
    assert d.singular is None                           # no net is tried on such a topology
    assert d.as_dict()["irregular_vertices"] == [[c, 3] for c in corners]


def test_bow_ties_of_a_circularized_twisted_grid():
    n, tw = 5, 2.5
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    m = QuadMesh.from_grid(np.stack([x, y * np.cos(tw * x), y * np.sin(tw * x)], -1))
    res = circularize(m)
    d = diagnose(res.mesh)
    np.testing.assert_array_equal(d.folded, res.folded_faces)
    assert len(d.folded) > 0
    assert any(p.startswith(f"{len(d.folded)} faces are bow-ties") for p in d.problems)
