"""``--openings`` on the command line (issue 11): a cube-sphere dome with four valence-3 vertices.

Truths: the caps in the re-read STEP file are spheres that contain their boundary edges and are
tangent to the net's faces along them (Joachimsthal: a cap sharing curvature-line arcs that
meet orthogonally at the corners is G1 with the net), measured here with OCCT's own projection on
the file's faces; the net's faces next to the openings meet G1; the report's closure residuals
are those of the net as built.
"""
import importlib.util

import numpy as np
import pytest

from cyclidic_cad.mesh_io import write_obj
from cyclidic_cad.openings.testmeshes import cube_sphere_dome

from .helpers import report, run

pytestmark = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")


@pytest.fixture(scope="module")
def dome_obj(tmp_path_factory):
    d = tmp_path_factory.mktemp("openings_cli")
    path = d / "dome.obj"
    write_obj(cube_sphere_dome(4), str(path))
    return d, path


@pytest.fixture(scope="module")
def built(dome_obj):
    d, path = dome_obj
    out = d / "out"
    status, so, se = run("build", path, "--openings", "auto", "--caps", "sphere", "--panels", "none",
                         "--format", "step", "--out", out)
    return out, status, so, se


def test_build_exit0_and_report(built):
    out, status, so, se = built
    assert status == 0, se
    assert "openings: 4 openings" in so
    rep = report(out, "dome")
    o = rep["openings"]
    assert o["count"] == 4 and o["sides"] == [3, 3, 3, 3]
    assert sorted(c[0] for c in o["centres"]) == [0, 4, 20, 24]       # the cube's top corners
    assert len(o["closure_residuals"]) == 4 and max(o["closure_residuals"]) <= 1e-10
    assert max(o["cap_gaps"]) <= 1e-9 and o["capped_shell_valid"] is True
    assert rep["step_valid"] is True


def _faces(shape):
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    ex, out = TopExp_Explorer(shape, TopAbs_FACE), []
    while ex.More():
        out.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    return out


def _edge_points(face, k=5):
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    ex, pts = TopExp_Explorer(face, TopAbs_EDGE), []
    while ex.More():
        c = BRepAdaptor_Curve(TopoDS.Edge_s(ex.Current()))
        for t in np.linspace(c.FirstParameter(), c.LastParameter(), k)[1:-1]:
            p = c.Value(float(t))
            pts.append([p.X(), p.Y(), p.Z()])
        ex.Next()
    return np.array(pts)


def _nearest_normal(faces, p):
    """Distance of ``p`` from the nearest face and that face's unit normal there (OCCT projection)."""
    from OCP.BRep import BRep_Tool
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.GeomLProp import GeomLProp_SLProps
    from OCP.gp import gp_Pnt
    best = (np.inf, None)
    for f in faces:
        s = BRep_Tool.Surface_s(f)
        pr = GeomAPI_ProjectPointOnSurf(gp_Pnt(*p), s)
        if not pr.NbPoints():
            continue
        d = pr.LowerDistance()
        if d < best[0]:
            u, v = pr.LowerDistanceParameters()
            props = GeomLProp_SLProps(s, u, v, 1, 1e-9)
            n = props.Normal()
            best = (d, np.array([n.X(), n.Y(), n.Z()]))
    return best


def test_step_caps_are_spheres_tangent_to_the_net(built):
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.GeomAbs import GeomAbs_Sphere
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    from cyclidic_cad.occ import read_step
    out, status, _, se = built
    assert status == 0, se
    back = read_step(str(out / "dome.step"))
    assert set(back.groups) == {"surface", "caps"}
    caps = [f for _, s in back.groups["caps"] for f in _faces(s)]
    surface = [f for _, s in back.groups["surface"] for f in _faces(s)]
    assert len(caps) == 4 and len(surface) == 36
    worst_d, worst_angle = 0.0, 0.0
    for cap in caps:
        assert BRepCheck_Analyzer(cap).IsValid()
        a = BRepAdaptor_Surface(cap)
        assert a.GetType() == GeomAbs_Sphere
        sph = a.Sphere()
        c = sph.Location()
        centre, radius = np.array([c.X(), c.Y(), c.Z()]), sph.Radius()
        pts = _edge_points(cap)
        assert len(pts) >= 6 * 3                           # a 3-sided opening: 6 boundary arcs
        # the boundary edges lie on the cap's sphere
        worst_d = max(worst_d, float(np.abs(np.linalg.norm(pts - centre, axis=1) - radius).max()))
        for p in pts:
            d, n = _nearest_normal(surface, p)
            assert d < 1e-9                                # a net face passes through the cap's edge
            radial = (p - centre) / np.linalg.norm(p - centre)
            worst_angle = max(worst_angle, float(np.arcsin(min(1.0, np.linalg.norm(np.cross(radial, n))))))
    assert worst_d < 1e-9
    assert worst_angle < 1e-6                              # G1: the net touches the cap along the loop


def test_check_says_which_option_applies(dome_obj):
    d, path = dome_obj
    status, so, se = run("check", path)
    assert status == 2
    assert "--openings auto" in so and "--openings auto" in se


def test_check_with_openings(dome_obj):
    d, path = dome_obj
    status, so, se = run("check", path, "--openings", "auto", "--caps", "none")
    assert status == 0, se
    lines = [ln for ln in so.splitlines() if ln.strip().startswith("opening ")]
    assert len(lines) == 4 and all("3-sided" in ln for ln in lines)
    res = [float(ln.split("closure residual ")[1].split(",")[0]) for ln in lines]
    assert max(res) <= 1e-10
    assert so.rstrip().endswith("ok")
    # nothing is capped, so no "cap gap" is reported as if there were caps
    assert "no caps (the openings stay open)" in so and "sphere caps, largest gap" not in so


@pytest.mark.parametrize("value, where", [("0,x", "openings"), ("-1", "openings"), ("9999", "vertex 9999")])
def test_bad_openings_exit_2(dome_obj, value, where):
    d, path = dome_obj
    status, so, se = run("check", path, "--openings", value)
    assert status == 2 and where in se, se


def test_openings_on_a_template_exit_2(tmp_path):
    status, _, se = run("build", "marignane_hangar", "--openings", "auto", "--out", tmp_path / "o")
    assert status == 2 and "--openings applies to quad meshes" in se


def test_a_plain_build_remeshes_irregular_vertices_instead_of_refusing(dome_obj, tmp_path):
    """Without --openings a quad mesh with irregular vertices is remeshed along the surface's
    curvature lines (its own topology does not matter to the new quads), and says why; with
    --remesh never it is refused naming them, as before."""
    d, path = dome_obj
    status, so, se = run("build", path, "--out", tmp_path / "a", "--min-coverage", "0", "--panels", "none",
                         "--format", "png", "--no-step-check")
    assert status == 0, se
    rem = report(tmp_path / "a", "dome")["remeshed"]
    assert "irregular" in rem["reason"] and "valence 3" in rem["reason"]
    assert rem["method"] == "cross field" and rem["faces"] > 20
    status, so, se = run("build", path, "--out", tmp_path / "b", "--remesh", "never")
    assert status == 2 and "irregular" in se and "--openings auto" in se
