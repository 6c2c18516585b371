"""Caps in the OCCT shell: exact spheres sharing the ring's arc edges, valid shell, STEP group."""
import importlib.util

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")


@pytest.fixture(scope="module")
def capped(dome_sphere):
    from cyclidic_cad.occ import build_shell
    from cyclidic_cad.occ.caps import cap_shell
    r = dome_sphere
    ns = build_shell(r.net)
    return r, ns, cap_shell(ns, r.openings.openings, r.caps)


def test_shell_valid_and_cap_edges_shared(capped):
    from OCP.BRep import BRep_Tool
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp
    from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape
    r, ns, cs = capped
    assert BRepCheck_Analyzer(cs.shell).IsValid()
    anc = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(cs.shell, TopAbs_EDGE, TopAbs_FACE, anc)
    for o, es, face, cap in zip(r.openings.openings, cs.cap_edges, cs.cap_faces, r.caps):
        assert len(es) == len(o.loop)
        for e in es:                         # the very same TopoDS_Edge: ring face and cap
            assert anc.FindFromKey(ns.edges_by_mesh_edge[e]).Size() == 2
        # the cap's surface is the exact sphere of the cap
        s = BRep_Tool.Surface_s(face)
        c, rad = s.Location(), s.Radius()
        assert np.allclose([c.X(), c.Y(), c.Z()], cap.centre, atol=1e-14) and abs(rad - cap.radius) < 1e-14


def test_cap_is_the_small_piece_of_its_sphere(capped):
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    r, ns, cs = capped
    for o, face, cap in zip(r.openings.openings, cs.cap_faces, r.caps):
        p = GProp_GProps()
        BRepGProp.SurfaceProperties_s(face, p)
        # independent bounds: the area of the flat fan over the loop's vertices (below), and the
        # same fan lifted radially (a bit above, the hole is small)
        v = r.net.mesh.vertices[o.loop]
        g = v.mean(axis=0)
        flat = sum(0.5 * np.linalg.norm(np.cross(a - g, b - g)) for a, b in zip(v, np.roll(v, -1, axis=0)))
        assert flat < p.Mass() < 1.5 * flat


def test_step_has_caps_group(capped, tmp_path):
    from cyclidic_cad.occ import Model, export_step, read_step
    r, ns, cs = capped
    path = tmp_path / "dome.step"
    export_step(str(path), Model("dome", cs.groups()), unit="m")
    back = read_step(str(path))
    assert set(back.groups) == {"surface", "caps"}
    assert len(back.groups["caps"]) == 4


def test_cap_with_gap_is_refused(dome_open):
    from cyclidic_cad.occ import build_shell
    from cyclidic_cad.occ.caps import cap_shell
    r = dome_open                                    # caps only fitted: they miss the arcs
    assert min(c.gap for c in r.caps) > 1e-6
    with pytest.raises(ValueError, match="misses its boundary arcs"):
        cap_shell(build_shell(r.net), r.openings.openings, r.caps)
