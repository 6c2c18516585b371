"""The OCCT shell of regions: shared seam arcs as one C0 edge, gaps as two free edges, STEP groups."""
import importlib.util

import numpy as np
import pytest

from cyclidic_cad import Frame
from cyclidic_cad.regions import build_regions

from .conftest import TORUS_SEAM, torus_patch

pytestmark = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")


def _ancestors(shape):
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp
    from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape
    anc = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, anc)
    return anc


def _shared_c0(sh, seam):
    """The seam edge is one edge of two faces of the shell, with C0 continuity between them."""
    from OCP.BRep import BRep_Tool
    from OCP.GeomAbs import GeomAbs_C0
    sp = sh.result.split
    X, Y = sp.faces[seam.k]
    anc = _ancestors(sh.shape)
    assert anc.FindFromKey(seam.edge).Size() == 2
    assert BRep_Tool.Continuity_s(seam.edge, sh.faces[X], sh.faces[Y]) == GeomAbs_C0
    assert sh.edges_by_mesh_edge[sp.edges[seam.k]].IsSame(seam.edge)


def test_torus_regions_one_shell_with_shared_seam():
    from cyclidic_cad.occ.regions import build_regions_shell
    res = build_regions(torus_patch(), TORUS_SEAM)
    sh = build_regions_shell(res)
    assert sh.is_valid() and len(sh.shells) == 1
    assert len(sh.seam_edges) == 4 and not sh.gap_edges
    for s in sh.seam_edges:
        _shared_c0(sh, s)
        assert abs(s.angle) < 1e-9                       # measured on the OCCT faces: smooth


def test_gap_edges_are_free_and_measured_by_occt():
    from OCP.BRep import BRep_Tool
    from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
    from cyclidic_cad.occ.regions import build_regions_shell
    res = build_regions(torus_patch(), TORUS_SEAM, frames=[None, Frame(20, 25, [0.3, 0.2, 1.0])])
    sh = build_regions_shell(res)
    assert sh.is_valid()
    assert len(sh.shells) == 2 and len(sh.gap_edges) == 4 and not sh.seam_edges
    anc = _ancestors(sh.shape)
    for g in sh.gap_edges:
        e0, e1 = g.edges
        assert not e0.IsSame(e1)
        assert anc.FindFromKey(e0).Size() == 1 and anc.FindFromKey(e1).Size() == 1
        # both free edges end at the same two vertices (the seam's mesh vertices)
        from OCP.TopExp import TopExp
        v = [TopExp.FirstVertex_s(e, True) for e in (e0, e1)] + [TopExp.LastVertex_s(e, True) for e in (e0, e1)]
        assert v[0].IsSame(v[3]) and v[1].IsSame(v[2])
        # OCCT's distance from the points of one curve to the other, maximised over samples
        c0, c1 = BRep_Tool.Curve_s(e0, 0.0, 1.0), BRep_Tool.Curve_s(e1, 0.0, 1.0)
        d = 0.0
        for c, other in ((c0, c1), (c1, c0)):
            for t in np.linspace(0, 1, 401):
                pr = GeomAPI_ProjectPointOnCurve(c.Value(float(t)), other)
                d = max(d, pr.LowerDistance())
        assert g.gap == pytest.approx(d, rel=1e-4)


def test_dome_regions_shell_and_step(dome_regions, tmp_path):
    from cyclidic_cad.occ import Model, export_step, read_step
    from cyclidic_cad.occ.regions import build_regions_shell
    mesh, seams, res = dome_regions
    sh = build_regions_shell(res)
    assert sh.is_valid() and len(sh.shells) == 1
    assert len(sh.seam_edges) == 24 and not sh.gap_edges
    for s in sh.seam_edges:
        _shared_c0(sh, s)
        assert abs(abs(np.degrees(s.angle)) - 90) < 1e-6  # the crease, measured on the OCCT faces
    # free edges: the rim only (the seams are all shared)
    anc = _ancestors(sh.shape)
    free = sum(anc.FindFromIndex(i).Size() == 1 for i in range(1, anc.Extent() + 1))
    assert free == len(mesh.boundary_edges)
    path = export_step(tmp_path / "dome_regions.step", Model("dome", sh.groups()), unit="m")
    back = read_step(path)
    assert sorted(back.groups) == sorted([f"region {r}" for r in range(5)] + ["seams"])
    faces = {g: sum(1 for _ in _faces(s)) for g, parts in back.groups.items() for _, s in parts}
    assert [faces[f"region {r}"] for r in range(5)] == [len(r.faces) for r in res.split.regions]


def _faces(shape):
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        yield ex.Current()
        ex.Next()
