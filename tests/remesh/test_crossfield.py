"""The principal cross field and the quad mesh along it, against closed forms.

Truths used (none of them from the library's own output):
- the umbilics of z = 2x^2 + y^2 are at (+-1/4, 0) (k_x = 4/W^3 = k_y = 2/W at W^2 = 2) and each
  is a Darbouxian umbilic of index +1/2 (lemon or monstar; the line field turns half a turn);
- the monkey saddle z = x^3 - 3xy^2 has one umbilic, at the origin, a star of index -1/2;
- the triaxial ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 has umbilics at
  x^2 = a^2 (a^2 - b^2)/(a^2 - c^2), y = 0, each of index +1/2;
- on a plane or a sphere every direction is principal: any orthogonal grid is a principal net, so
  the mesh must be right-angled (to its chords' turn) and cover the region up to its outline;
- the torus's curvature lines are its meridians and parallels.
"""
import numpy as np
import pytest

from cyclidic_cad.remesh import FunctionSurface, remesh
from cyclidic_cad.remesh.crossfield import principal_cross_field
from cyclidic_cad.remesh.fieldmesh import field_mesh, field_parametrization
from cyclidic_cad.remesh.surface import points_in_polygon

from . import surfaces as S
from .test_principal_remesh import _true_directions


def _paraboloid():
    return FunctionSurface(lambda x, y: np.stack([x, y, 2 * x * x + y * y], -1), ((-0.6, 0.6), (-0.45, 0.45)),
                           name="paraboloid")


def _indices_near(cf, point, radius):
    d = np.hypot(cf.singularities[:, 0] - point[0], cf.singularities[:, 1] - point[1])
    return float(cf.singularity_index[d < radius].sum()), int((d < radius).sum())


def test_torus_field_follows_meridians_and_parallels():
    f, _, dom, _ = S.case("torus")
    cf = principal_cross_field(FunctionSurface(f, dom), target=0.1)
    g = cf.grid
    # closed-form directions at every node (d/da, d/db of the torus's own parameters)
    t = _true_directions("torus", g.uv)
    d = cf.directions()
    c = np.abs(np.einsum("kdi,ki->kd", t, d)).max(axis=1)
    assert np.degrees(np.arccos(np.minimum(c, 1))).max() < 1.0
    assert len(cf.singularities) == 0


def test_singularities_sit_at_the_umbilics_of_an_elliptic_paraboloid():
    cf = principal_cross_field(_paraboloid(), target=0.05)
    for x in (0.25, -0.25):
        index, count = _indices_near(cf, (x, 0.0), 0.05)
        assert index == pytest.approx(0.5) and count >= 2       # a half turn, as quarter-turn singularities
    far = np.minimum(np.hypot(cf.singularities[:, 0] - 0.25, cf.singularities[:, 1]),
                     np.hypot(cf.singularities[:, 0] + 0.25, cf.singularities[:, 1]))
    assert far.max() < 0.05                                     # and nowhere else


def test_the_monkey_saddle_has_a_star():
    s = FunctionSurface(lambda x, y: np.stack([x, y, 0.3 * (x ** 3 - 3 * x * y * y)], -1), ((-1, 1), (-1, 1)))
    cf = principal_cross_field(s, target=0.08)
    index, _ = _indices_near(cf, (0.0, 0.0), 0.1)
    assert index == pytest.approx(-0.5)
    assert np.hypot(cf.singularities[:, 0], cf.singularities[:, 1]).max() < 0.1


def test_an_ellipsoid_umbilic_has_index_one_half():
    a, b, c = 3.0, 2.0, 1.0
    xu = a * np.sqrt((a * a - b * b) / (a * a - c * c))
    g, _, _ = S.ellipsoid_graph(a, b, c)
    s = FunctionSurface(lambda x, y: np.stack([x, y, g(x, y)], -1), ((xu - 0.6, xu + 0.3), (-0.45, 0.45)))
    cf = principal_cross_field(s, target=0.04)
    index, _ = _indices_near(cf, (xu, 0.0), 0.06)
    assert index == pytest.approx(0.5)
    assert np.hypot(cf.singularities[:, 0] - xu, cf.singularities[:, 1]).max() < 0.06


def test_a_square_plate_gets_a_grid_along_its_sides():
    plane = FunctionSurface(lambda x, y: np.stack([x, y, 0 * x], -1), ((-1, 1), (-1, 1)))
    cf = principal_cross_field(plane, target=0.1)
    assert cf.notes["outline_weight"] == 1.0 and len(cf.singularities) == 0
    # one of the four directions along x everywhere (the basis is x_u = e_x)
    assert np.degrees(np.abs(np.mod(cf.angle + np.pi / 4, np.pi / 2) - np.pi / 4)).max() < 1e-6
    pm = field_mesh(plane, 0.1)
    e = pm.mesh.vertices[pm.mesh.edges[:, 1]] - pm.mesh.vertices[pm.mesh.edges[:, 0]]
    assert np.degrees(np.arctan2(np.abs(e[:, :2]).min(1), np.abs(e[:, :2]).max(1))).max() < 1e-6
    assert pm.coverage > 0.99 * (1.8 / 2.0) ** 2        # everything but a staircase of less than a quad


def _covered_inside(pm, outline, inset):
    """Share of the points of a fine grid at least ``inset`` inside ``outline`` (parameter
    plane) that lie in a quad's parameter polygon."""
    lo, hi = outline.min(0), outline.max(0)
    u, v = np.meshgrid(np.linspace(lo[0], hi[0], 160), np.linspace(lo[1], hi[1], 160), indexing="ij")
    p = np.stack([u.ravel(), v.ravel()], -1)
    p = p[points_in_polygon(p, outline)]
    a, b = outline, np.roll(outline, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("pki,ki->pk", p[:, None] - a, ab) / np.einsum("ki,ki->k", ab, ab), 0, 1)
    dist = np.linalg.norm(p[:, None] - (a + t[..., None] * ab), axis=2).min(1)
    p = p[dist >= inset]
    quads = pm.uv[pm.mesh.faces]
    covered = np.zeros(len(p), dtype=bool)
    for q in quads:
        e = np.roll(q, -1, axis=0) - q
        r = p[:, None, :] - q
        cr = e[:, 0] * r[..., 1] - e[:, 1] * r[..., 0]
        covered |= np.all(cr >= 0, axis=1) | np.all(cr <= 0, axis=1)
    return covered.mean()


@pytest.mark.parametrize("surface", ["plane", "sphere"])
def test_plane_and_sphere_with_a_curved_outline_are_covered_by_a_right_angled_grid(surface):
    t = np.linspace(0, 2 * np.pi, 240, endpoint=False)
    outline = np.stack([1.5 * np.cos(t), 0.8 * np.sin(t) + 0.1 * np.cos(3 * t)], 1)
    f = (lambda x, y: np.stack([x, y, 0 * x], -1)) if surface == "plane" else \
        (lambda x, y: np.stack([x, y, np.sqrt(9 - x * x - y * y)], -1))
    s = FunctionSurface(f, ((-1.6, 1.6), (-1.0, 1.0)), outline=outline, name=surface)
    r = remesh(s, 0.1)
    pm = r.principal
    assert pm.notes["method"] == "cross field" and pm.notes["singularities"] == 0
    assert pm.max_corner_error_deg < 0.5                 # every orthogonal grid is principal here
    assert not r.net.patches.singular.any() and r.deviation.max_relative < 1e-3
    # the whole region, up to the staircase of one quad along the outline (graph slope < 0.6)
    assert _covered_inside(pm, outline, 1.5 * 0.1) > 0.99


@pytest.mark.parametrize("case", ["paraboloid", "monkey"])
def test_nets_across_umbilics(case):
    if case == "paraboloid":
        s, h, umb = _paraboloid(), 0.05, np.array([[0.25, 0.0], [-0.25, 0.0]])
    else:
        s = FunctionSurface(lambda x, y: np.stack([x, y, 0.3 * (x ** 3 - 3 * x * y * y)], -1), ((-1, 1), (-1, 1)),
                            name="monkey saddle")
        h, umb = 0.08, np.array([[0.0, 0.0]])
    r = remesh(s, h)
    pm = r.principal
    assert pm.notes["method"] == "cross field"
    assert not r.net.patches.singular.any()
    assert r.deviation.max_relative <= 0.005
    # the mesh is cut open only from the umbilics: its singular points lie at them
    d = np.min([np.hypot(pm.umbilics[:, 0] - x, pm.umbilics[:, 1] - y) for x, y in umb], axis=0)
    assert len(pm.umbilics) and d.max() < 0.05
    # along curvature lines away from the umbilics: edges at right angles to the other family
    c = pm.uv[pm.mesh.faces].mean(axis=1)
    away = np.min([np.hypot(c[:, 0] - x, c[:, 1] - y) for x, y in umb], axis=0) > 6 * h
    assert pm.corner_errors_deg[away].max() < 5.0
    assert pm.notes["polish"]["max_after_deg"] < 1e-3


def test_polished_lines_are_the_curvature_lines():
    """Catenoid (no umbilic): every edge of the field's mesh within 0.01 deg of the closed-form
    curvature lines, and the net within 1e-6 of the size from the surface."""
    f, _, dom, _ = S.case("catenoid")
    s = FunctionSurface(f, dom, name="catenoid")
    pm = field_mesh(s, 0.04)
    g, centre, alpha, _, _ = S.CASES["catenoid"]
    _, ab = S.rotated(g, alpha, centre)
    e = pm.mesh.edges
    mid = 0.5 * (pm.uv[e[:, 0]] + pm.uv[e[:, 1]])
    a, b = ab(mid[:, 0], mid[:, 1])
    k = 1e-6
    dd = np.stack([(g(a + k, b) - g(a - k, b)), (g(a, b + k) - g(a, b - k))], 1)
    dd /= np.linalg.norm(dd, axis=2, keepdims=True)
    ch = pm.mesh.vertices[e[:, 1]] - pm.mesh.vertices[e[:, 0]]
    ch /= np.linalg.norm(ch, axis=1, keepdims=True)
    c = np.abs(np.einsum("kdi,ki->kd", dd, ch)).max(axis=1)
    assert np.degrees(np.arccos(np.minimum(c, 1))).max() < 0.01
    r = remesh(s, 0.04, method="field")
    assert r.deviation.max_relative < 1e-6


def test_cuts_run_from_the_singularities_to_the_boundary():
    cf = principal_cross_field(_paraboloid(), target=0.05)
    par = field_parametrization(cf, 0.05)
    from cyclidic_cad.remesh.fieldmesh import _Topology
    g = cf.grid
    topo = _Topology(g.triangles, np.ones(len(g.triangles), bool), len(g.uv))
    assert len(par.cuts) >= 2
    for k, c in enumerate(par.cuts):
        assert c[0] in par.singular_nodes                          # from a singularity ...
        earlier = set(np.concatenate(par.cuts[:k]).tolist()) if k else set()
        assert topo.boundary_node[c[-1]] or c[-1] in earlier       # ... to the boundary or an earlier cut
        assert len(set(c.tolist())) == len(c)                      # a simple path


def test_bad_input_is_named():
    s = _paraboloid()
    from cyclidic_cad.remesh import RemeshError
    with pytest.raises(RemeshError, match="target"):
        field_mesh(s, -1.0)
    with pytest.raises(RemeshError, match="boundary"):
        field_mesh(s, 0.1, boundary="outside")
    with pytest.raises(RemeshError, match="method"):
        remesh(s, 0.1, method="magic")
