"""Meshes and seams of the regions tests, and the dome build (seconds: built once per session)."""
import numpy as np
import pytest


def torus_patch():
    """A 6 x 4 torus grid (7 x 5 points, vertex (i, j) = 5 i + j); row i = 3 is a parallel."""
    from cyclidic_cad import primitives
    return primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))


TORUS_SEAM = [[15, 16, 17, 18, 19]]


def band():
    """A torus band closed in u (12 x 3 faces, vertex (i, j) = 4 i + j) and two meridian seams:
    two regions, joined along both seams (a cycle the frame is carried round)."""
    from cyclidic_cad import primitives
    m = primitives.torus(R=3, r=1, nu=12, nv=3, v_range=(0.3, 1.5))
    return m, [[j for j in range(4)], [24 + j for j in range(4)]]


def dome_seams(mesh):
    """The cube-sphere dome's top square (closed seam through the four valence-3 vertices) and
    the four vertical cube edges from each of them down to the rim: five disk regions, every
    irregular vertex a corner of three of them."""
    from cyclidic_cad.net import irregular_vertices
    V = mesh.vertices
    C = V / np.abs(V).max(axis=1)[:, None]            # back on the cube
    top = [i for i in range(len(V)) if np.isclose(C[i, 2], 1)
           and (np.isclose(abs(C[i, 0]), 1) or np.isclose(abs(C[i, 1]), 1))]
    loop = [top[i] for i in np.argsort(np.arctan2(C[top, 1], C[top, 0]))]
    seams = [loop + loop[:1]]
    for c in irregular_vertices(mesh)[0]:
        col = [i for i in range(len(V)) if np.isclose(C[i, 0], C[c, 0]) and np.isclose(C[i, 1], C[c, 1])]
        seams.append(sorted(col, key=lambda i: -C[i, 2]))
    return seams


@pytest.fixture(scope="session")
def dome_regions():
    """The cube-sphere dome (n = 4) split at its valence-3 vertices and circularized with seam
    matching; the frame crosses the top seam with a 90 degree crease."""
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    from cyclidic_cad.regions import build_regions
    mesh = cube_sphere_dome(4)
    seams = dome_seams(mesh)
    res = build_regions(mesh, seams, seam_angles=[np.pi / 2] + [0.0] * 4, match_seams=True)
    assert res.converged, res.message
    return mesh, seams, res


def straight_path(mesh, start, nxt):
    """The mesh polyline from ``start`` through ``nxt`` continued straight (to the edge sharing no
    face with the last one) until it reaches the boundary."""
    bnd = set(mesh.boundary_vertices.tolist())
    path = [int(start), int(nxt)]
    while path[-1] not in bnd:
        p, v = path[-2], path[-1]
        nb = set(mesh.edges[(mesh.edges == v).any(axis=1)].reshape(-1).tolist()) - {v}
        near = set(mesh.faces[np.any(mesh.faces == p, axis=1) & np.any(mesh.faces == v, axis=1)].reshape(-1).tolist())
        (w,) = nb - near
        path.append(w)
    return path


def saddle_rays():
    """The valence-5 saddle and its five rays from the centre to the rim, counter-clockwise."""
    from cyclidic_cad.net import irregular_vertices
    from cyclidic_cad.openings.testmeshes import saddle_valence5
    mesh = saddle_valence5(3)
    c = int(irregular_vertices(mesh)[0][0])
    V = mesh.vertices
    nb = sorted(set(mesh.edges[(mesh.edges == c).any(axis=1)].reshape(-1).tolist()) - {c},
                key=lambda w: np.arctan2(V[w, 1], V[w, 0]))
    return mesh, c, [straight_path(mesh, c, w) for w in nb]
