"""Regions on a mesh made by other people: COMPAS's ``tubemesh`` (a vault; MIT, tests/data/real/SOURCES.md),
circularized, cut along a straight mesh polyline from boundary to boundary.

Truths: with the frame carried across, each side's arcs are the other's (the net of the whole mesh
has no crease there), so every seam edge is shared; a crease angle given for the seam is kept
along it (measured on the OCCT faces); the shell is valid with one edge per seam arc."""
import os

import numpy as np
import pytest

from cyclidic_cad.optimize import circularize
from cyclidic_cad.regions import build_regions
from cyclidic_cad.remesh.readers import read_mesh

PATH = os.path.join(os.path.dirname(__file__), os.pardir, "data", "real", "compas", "tubemesh.obj")


def straight_seam(mesh):
    """The longest straight edge path (through the opposite edge at every vertex) between two boundary vertices."""
    bv = set(mesh.boundary_vertices.tolist())
    nb = {}
    for a, b in mesh.edges.tolist():
        nb.setdefault(a, []).append(b)
        nb.setdefault(b, []).append(a)
    faces = [set(f) for f in mesh.faces.tolist()]

    def straight_on(prev, v):
        shared = [f for f in faces if prev in f and v in f]
        cand = [w for w in nb[v] if w != prev and not any(w in f for f in shared)]
        return cand[0] if len(cand) == 1 else None

    best = None
    for s in sorted(bv):
        for w in nb[s]:
            if w in bv:
                continue
            path = [s, w]
            while path[-1] not in bv:
                nxt = straight_on(path[-2], path[-1])
                if nxt is None or nxt in path:
                    path = None
                    break
                path.append(nxt)
            if path and (best is None or len(path) > len(best)):
                best = path
    return best


@pytest.fixture(scope="module")
def tube():
    r = circularize(read_mesh(PATH).to_quadmesh())
    assert r.converged
    return r.mesh, straight_seam(r.mesh)


def test_tubemesh_split_with_the_frame_carried_shares_every_seam_edge(tube):
    from cyclidic_cad.occ.regions import build_regions_shell
    mesh, seam = tube
    assert len(seam) - 1 >= 10
    res = build_regions(mesh, [seam])
    assert res.split.n_regions == 2
    assert np.all(res.shared) and np.max(res.gap) <= 1e-9 * mesh.scale
    sh = build_regions_shell(res)
    assert sh.is_valid() and len(sh.seam_edges) == len(seam) - 1 and not sh.gap_edges
    assert max(abs(e.angle) for e in sh.seam_edges) <= 1e-8          # no crease: G1 across the seam


def test_tubemesh_seam_crease_angle_is_kept_along_the_seam(tube):
    from cyclidic_cad.occ.regions import build_regions_shell
    mesh, seam = tube
    res = build_regions(mesh, [seam], seam_angles=[np.radians(20.0)])
    assert np.all(res.shared)
    sh = build_regions_shell(res)
    assert sh.is_valid()
    assert np.allclose([abs(e.angle) for e in sh.seam_edges], np.radians(20.0), atol=1e-8)
