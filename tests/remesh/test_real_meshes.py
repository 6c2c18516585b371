"""Principal remeshing of meshes made by other people (tests/data/real, see SOURCES.md there).

* COMPAS ``hypar.obj`` lies exactly on z = 0.24 (x - 2.5)(y - 2.5) + 1.5 (checked to 1.8e-15 when
  it was collected): the remeshed net is measured against that closed form.
* COMPAS ``tubemesh.obj``, a vault free of umbilics: it builds; measured against the mesh itself.
* COMPAS ``quadmesh_planar.obj``, a nearly umbilic vault: refused by the traced lines with the
  reason, meshed across its umbilics by the principal cross field.
* From ``../shared/data/real`` (skipped where absent): a pillow-shaped equilibrium roof with six
  singularities of its principal field, a CMC tube (two boundary loops: cut open into a disk), a
  gridshell roof as binary PLY; each measured against the input mesh itself.
"""
import os

import numpy as np
import pytest

from cyclidic_cad.remesh import FunctionSurface, RemeshError, principal_mesh, read_mesh, remesh

from . import surfaces as S

DATA = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "real", "compas")


def test_compas_hypar_remeshes_onto_its_closed_form():
    m = read_mesh(os.path.join(DATA, "hypar.obj"))
    r = remesh(m, target=m.mean_edge_length / 2)
    assert not r.net.patches.singular.any()
    f = lambda x, y: 0.24 * (x - 2.5) * (y - 2.5) + 1.5
    g = np.linspace(0, 1, 5)
    P = r.net.patches.evaluate(g, g).reshape(-1, 3)
    size = float(np.linalg.norm(np.ptp(m.vertices, axis=0)))
    assert np.abs(P[:, 2] - f(P[:, 0], P[:, 1])).max() < 2e-3 * size
    # the mesh's polylines follow the closed form's principal directions
    _, grad, hess = S.hypar_graph(0.24)
    pm = r.principal
    e = pm.mesh.edges
    V = pm.mesh.vertices
    mid = 0.5 * (V[e[:, 0]] + V[e[:, 1]]) - [2.5, 2.5, 0]
    chord = (V[e[:, 1]] - V[e[:, 0]]) / np.linalg.norm(V[e[:, 1]] - V[e[:, 0]], axis=1, keepdims=True)
    d = S.graph_directions(grad, hess, mid[:, 0], mid[:, 1])
    c = np.abs(np.einsum("kdi,ki->kd", d, chord)).max(axis=1)
    assert np.degrees(np.arccos(np.minimum(c, 1))).max() < 1.0
    assert r.deviation.max_relative < 5e-3


def test_compas_tubemesh_builds_and_stays_near_the_mesh():
    m = read_mesh(os.path.join(DATA, "tubemesh.obj"))
    r = remesh(m, target=m.mean_edge_length)
    rep = r.report()
    assert rep["singular_patches"] == 0 and rep["umbilic_stops"] == 0
    assert rep["coverage"] > 0.6
    assert r.mesh.circularity_residuals().max() < 1e-9
    # deviation is measured against the input mesh (exact point-triangle distances)
    assert r.deviation.max_relative < 0.02
    assert rep["fit"]["parametrization"] in ("plane", "lscm", "harmonic")


def test_a_nearly_umbilic_vault_traced_is_refused_and_the_cross_field_meshes_across_its_umbilics():
    m = read_mesh(os.path.join(DATA, "quadmesh_planar.obj"))
    with pytest.raises(RemeshError, match="umbilic"):
        remesh(m, target=m.mean_edge_length, method="trace")
    r = remesh(m, target=m.mean_edge_length)
    pm = r.principal
    assert pm.notes["method"] == "cross field" and pm.notes["singularities"] >= 1
    assert not r.net.patches.singular.any() and r.deviation.max_relative < 0.02
    # still a strip of the vault (the mesh is cut open from each singularity): said, not hidden
    assert 0.2 < pm.coverage < 0.9


def test_lines_stop_at_the_umbilics_of_an_elliptic_paraboloid():
    """z = 2 x^2 + y^2 has umbilics exactly at (+-1/4, 0) (k_x = 4/W^3 = k_y = 2/W at W^2 = 2)."""
    s = FunctionSurface(lambda x, y: np.stack([x, y, 2 * x * x + y * y], -1), ((-0.6, 0.6), (-0.45, 0.45)))
    pm = principal_mesh(s, target=0.05)
    x = pm.umbilics
    assert len(x) >= 1                 # some line ran into an umbilic region ...
    # ... and every line that stopped for an umbilic stopped next to one of the two
    assert np.minimum(np.hypot(x[:, 0] - 0.25, x[:, 1]), np.hypot(x[:, 0] + 0.25, x[:, 1])).max() < 0.05
    assert pm.coverage < 0.9           # the net leaves the umbilic regions out, and says so


def test_cover_reaches_over_the_outline():
    """``boundary="cover"``: quads reaching into the region are kept, so more of the mesh is
    covered; the overhanging share is reported and is zero for ``"inside"``."""
    m = read_mesh(os.path.join(DATA, "tubemesh.obj"))
    inside = remesh(m, target=m.mean_edge_length)
    cover = remesh(m, target=m.mean_edge_length, boundary="cover")
    assert inside.principal.notes["overhang"] == 0.0
    assert cover.principal.coverage > inside.principal.coverage + 0.1
    assert 0 < cover.principal.notes["overhang"] < 0.3
    assert cover.report()["singular_patches"] == 0


SHARED = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "..", "shared",
                      "data", "real")


@pytest.mark.parametrize("name,least", [("M2_eq_quad2_orthoEqu.obj", 0.75), ("cmc1.obj", 0.8), ("Dolphin.ply", 0.65)])
def test_whole_roofs_made_by_other_people(name, least):
    """Before the cross field these were a strip of 20 % (the pillow), refused ("2 boundary loops",
    the tube) or unreadable (the binary PLY); now the net covers most of each and stays within 1 %
    of the input mesh's size from it (exact point-triangle distances, both ways)."""
    path = os.path.join(SHARED, name)
    if not os.path.exists(path):
        pytest.skip("../shared/data/real is not here")
    m = read_mesh(path)
    r = remesh(m, target=m.mean_edge_length)
    rep = r.report()
    assert rep["method"] == "cross field" and rep["singular_patches"] == 0
    assert rep["coverage"] >= least
    assert r.deviation.max_relative < 0.01
    assert r.mesh.circularity_residuals().max() < 1e-9
