"""cadquery and build123d objects: usable with those libraries."""
import build123d as bd
import cadquery as cq
import numpy as np
import pytest

from cyclidic_cad.integrations import build123d as b3d
from cyclidic_cad.integrations import cadquery as cqc
from cyclidic_cad.occ import build_shell, read_step

from . import nets


def test_cadquery_objects():
    res = build_shell(nets.creased_random())
    sh = cqc.shell(res)
    assert isinstance(sh, cq.Shell) and sh.isValid() and len(sh.Faces()) == len(res.faces)
    assert isinstance(cqc.shape(res), cq.Shell)
    creases = cqc.crease_edges(res)
    assert len(creases) == len(res.net.crease_edges)
    assert all(isinstance(e, cq.Edge) and pid == 0 and abs(a - 0.3) < 1e-9 for e, pid, a in creases)
    with pytest.raises(ValueError, match="not closed"):
        cqc.solid(res)
    from_mesh = cq.Workplane().cyclidicNet(nets.partial_torus(), creases=[nets.column_crease(nets.partial_torus(), 2, 0.2)])
    assert isinstance(from_mesh.val(), cq.Shell) and len(from_mesh.edges(cqc.CreaseSelector()).vals()) == 6
    invoked = cq.Workplane().invoke(lambda w: cqc.cyclidic_net(w, res))
    assert invoked.val().wrapped.IsSame(res.shape)
    solid = cqc.solid(nets.closed_torus())
    assert isinstance(solid, cq.Solid) and abs(solid.Volume() - 2 * np.pi ** 2 * nets.R * nets.r ** 2) < 1e-9


def test_workplane_plugin_and_crease_selector_fillet():
    net, volume = nets.lens()
    wp = cq.Workplane().cyclidicNet(net)
    assert isinstance(wp.val(), cq.Solid) and len(wp.faces().vals()) == len(net.patches)
    creases = wp.edges(cqc.CreaseSelector())
    assert len(creases.vals()) == len(net.crease_edges)  # the C0 edges, found on the shape alone
    res = build_shell(net)
    ring = cq.Workplane().add(cqc.shape(res)).edges(cqc.CreaseSelector(res, polyline=1))
    assert len(ring.vals()) == net.mesh.grid.rows and all(
        any(e.wrapped.IsSame(c.edge) for c in res.crease_edges if c.polyline == 1) for e in ring.vals())
    assert len(wp.edges(cqc.CreaseSelector(res, polyline=0)).vals()) == 0  # another build: other edges
    filleted = wp.edges(cqc.CreaseSelector()).fillet(0.05)
    s = filleted.val()
    assert s.isValid() and len(s.Faces()) > len(net.patches)
    # ridges: the fillet removes a little material
    assert volume - 0.01 < s.Volume() < volume - 1e-5


def test_cadquery_assembly_and_its_step(tmp_path):
    res = build_shell(nets.two_creases_random())
    assy = cqc.assembly(res, name="vault")
    assert assy.name == "vault" and set(assy.children[i].name for i in range(2)) == {"surface", "creases"}
    path = str(tmp_path / "a.step")
    assy.export(path)
    back = read_step(path, unit="mm")
    assert len(back.faces()) == len(res.faces)


def test_build123d_objects_and_export_step(tmp_path):
    res = build_shell(nets.creased_random())
    sh = b3d.shell(res)
    assert isinstance(sh, bd.Shell) and sh.is_valid and len(sh.faces()) == len(res.faces)
    solid = b3d.shape(nets.closed_torus())
    assert isinstance(solid, bd.Solid) and abs(solid.volume - 2 * np.pi ** 2 * nets.R * nets.r ** 2) < 1e-9
    comp = b3d.compound(res, name="vault")
    assert isinstance(comp, bd.Compound) and comp.label == "vault"
    assert [c.label for c in comp.children] == ["surface", "creases"]
    path = tmp_path / "b.step"
    assert bd.export_step(comp, str(path))
    back = read_step(path, unit="mm")
    assert len(back.faces()) == len(res.faces)
    text = path.read_text()
    assert "PRODUCT('surface'" in text and "PRODUCT('crease 0 (17.1887 deg)'" in text
    edges = b3d.crease_edges(res)
    assert all(isinstance(e, bd.Edge) for e, _, _ in edges) and len(edges) == len(res.net.crease_edges)
