"""Real meshes made by other people (``tests/data/real``, see SOURCES.md) through openings and shrinking.

Truths: the combinatorics counted from the files (valences in SOURCES.md), circularity by an
independent least-squares circle fit, the distances of the boundary arcs' points from one sphere.
"""
import os

import numpy as np
import pytest

from cyclidic_cad.openings import OpeningError, ShrinkError, build_openings, make_openings, shrink_openings
from cyclidic_cad.optimize import catmull_clark
from cyclidic_cad.remesh.readers import read_mesh



def _circle_fit_residual(q):
    """``(m,)``: largest distance of a quad's corners from its least-squares circle, over the radius."""
    out = np.empty(len(q))
    for i, p in enumerate(q):
        g = p.mean(axis=0)
        _, _, vt = np.linalg.svd(p - g)
        xy = np.stack([(p - g) @ vt[0], (p - g) @ vt[1]], axis=1)
        sol = np.linalg.lstsq(np.c_[xy, np.ones(4)], (xy ** 2).sum(axis=1), rcond=None)[0]
        c = sol[:2] / 2
        R = np.sqrt(sol[2] + c @ c)
        out[i] = max(np.abs(np.linalg.norm(xy - c, axis=1) - R).max(), np.abs((p - g) @ vt[2]).max()) / R
    return out

REAL = os.path.join(os.path.dirname(__file__), os.pardir, "data", "real", "cgal")


def _quads(name):
    return read_mesh(os.path.join(REAL, name)).to_quadmesh()


@pytest.mark.parametrize("name", ["cross_quad.off", "3torus.off"])
def test_raw_closed_meshes_cannot_be_opened(name):
    """Every face of these closed meshes touches an irregular vertex: no face would be left."""
    m = _quads(name)
    irregular = np.nonzero(m.valence != 4)[0]
    touches = np.isin(m.faces, irregular).any(axis=1)
    assert touches.all()                                   # the reason, counted independently
    with pytest.raises(OpeningError, match="leaves no face"):
        make_openings(m)


def test_cross_quad_after_one_catmull_clark_step_merges_stars():
    """After one step the valence-3 and -5 vertices are two edges apart: their stars touch and merge
    into regions that are not disks (named)."""
    with pytest.raises(OpeningError, match="enclose more than a disk"):
        make_openings(catmull_clark(_quads("cross_quad.off")))


@pytest.fixture(scope="module")
def cross2():
    m = catmull_clark(catmull_clark(_quads("cross_quad.off")))
    r = build_openings(m)
    assert r.converged, r.message
    return m, r


def test_cross_quad_twice_subdivided_builds_with_openings(cross2):
    m, r = cross2
    ops = r.openings.openings
    assert sorted(o.n_sides for o in ops) == [3] * 16 + [5] * 8      # 16 valence-3, 8 valence-5 (SOURCES.md)
    assert r.closure.max() <= 1e-10 and r.net.closure_error <= 1e-10
    assert _circle_fit_residual(r.net.mesh.quads).max() <= 1e-10
    assert len(r.strips) == 30 and np.abs(r.strips).max() <= 1e-10


def test_cross_quad_openings_are_not_on_spheres_so_shrinking_refuses(cross2):
    """Without cap rows the loops' arcs are not on one sphere (measured here): shrinking, which lays
    its rings on the cap sphere, refuses and names the opening."""
    m, r = cross2
    fs, ss = _loop_sides(r.net.mesh, r.openings.openings[0])
    P = r.net.patches.side_samples(fs, ss, np.tile(np.linspace(0, 1, 9), (len(fs), 1)))[0].reshape(-1, 3)
    M = np.c_[P, np.ones(len(P))]
    sol = np.linalg.lstsq(M, -(P ** 2).sum(axis=1), rcond=None)[0]
    c = -sol[:3] / 2
    rad = np.sqrt(c @ c - sol[3])
    assert np.abs(np.linalg.norm(P - c, axis=1) - rad).max() > 1e-4
    with pytest.raises(ShrinkError, match=r"opening at vertex \d+: its boundary arcs are .* off one sphere"):
        shrink_openings(r, max_opening=0.2)


def _loop_sides(mesh, o):
    from cyclidic_cad.openings.caps import loop_sides
    return loop_sides(mesh, o)
