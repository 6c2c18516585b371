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


# ---------------------------------------------------------------------- issue 15: conventions
def _patch_net():
    from cyclidic_cad import CyclidicNet, primitives
    return CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(-0.3, 1.0)))


def test_cadquery_plugin_honours_location_combine_and_unit():
    net = closed = nets.closed_torus()
    base = cq.Workplane().cyclidicNet(net).val()
    moved = cq.Workplane(cq.Plane(origin=(10, 0, 0))).cyclidicNet(net).val()
    c0, c1 = base.Center(), moved.Center()
    assert abs((c1 - c0).x - 10) < 1e-9 and abs((c1 - c0).y) < 1e-9
    # combine=True fuses with the solid already on the stack, False keeps both
    box = cq.Workplane().box(8, 1, 1)                 # crosses the tube twice
    fused = box.cyclidicNet(closed, combine=True)
    assert len(fused.solids().vals()) == 1 and fused.val().Volume() < 8 + 2 * np.pi ** 2 * nets.R * nets.r ** 2 - 1
    kept = cq.Workplane().box(1, 1, 1).cyclidicNet(closed, combine=False)
    assert len(kept.vals()) == 1 and isinstance(kept.val(), cq.Solid)
    cut = cq.Workplane().box(20, 20, 1).cyclidicNet(closed, combine="cut")
    assert abs(cut.val().Volume() - (400 - closed_volume_in_box())) < 1e-6
    # unit="m": metres to CadQuery's millimetres
    mm = cq.Workplane().cyclidicNet(net, unit="m").val()
    assert abs(mm.Volume() - 1e9 * 2 * np.pi ** 2 * nets.R * nets.r ** 2) < 1e-3
    with pytest.raises(ValueError, match="unknown unit"):
        cq.Workplane().cyclidicNet(net, unit="furlong")
    # an open net is a shell: never combined; cutting with it is an error naming the parameter
    shell = cq.Workplane().box(1, 1, 1).cyclidicNet(_patch_net())
    assert isinstance(shell.vals()[-1], cq.Shell)
    with pytest.raises(ValueError, match="thickness="):
        cq.Workplane().box(1, 1, 1).cyclidicNet(_patch_net(), combine="cut")


def closed_volume_in_box():
    """The torus (R=3, r=1) inside the slab |z| <= 1/2 (the box of the test): its meridian
    disc cut to |z| <= 1/2, revolved (Pappus: 2 pi R * segment area)."""
    r, h = nets.r, 0.5
    area = 2 * (h * np.sqrt(r * r - h * h) + r * r * np.arcsin(h / r))   # disc between z = -h and h
    return 2 * np.pi * nets.R * area


def test_cadquery_thickness_gives_the_exact_slab():
    net = _patch_net()
    slab = cq.Workplane().cyclidicNet(net, thickness=0.2)
    s = slab.val()
    assert isinstance(s, cq.Solid) and s.isValid()
    u, v = (0, 1.2), (-0.3, 1.0)   # outward natural normals: tube radius 1 .. 1.2 (Pappus/Steiner)
    expect = (u[1] - u[0]) * (0.5 * (1.2 ** 2 - 1) * 3 * (v[1] - v[0]) + (1.2 ** 3 - 1) / 3 * (np.sin(v[1]) - np.sin(v[0])))
    assert abs(s.Volume() - expect) < 1e-9


def test_cadquery_metre_template_exported_reads_back_at_its_metre_size(tmp_path):
    """A template (metres) run through cqgi, its surface exported by CadQuery (mm), read back
    in metres: the bounding box of the design's own vertices."""
    import os
    from cadquery import cqgi
    from cyclidic_cad import designs
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, "templates", "creased_vault.py"), encoding="utf-8") as fh:
        model = cqgi.parse(fh.read())
    assert all(p.desc for p in model.metadata.parameters.values())   # every parameter described
    res = model.build(build_parameters={"faces_along": 3})
    assert res.success, res.exception
    surface = {r.options["name"]: r.shape for r in res.results}["surface"]
    path = str(tmp_path / "vault.step")
    cq.exporters.export(surface, path)
    back = cq.importers.importStep(path).val()       # CadQuery reads mm
    bb = back.BoundingBox()
    V = designs.build("creased_vault", faces_along=3).spec.mesh.vertices
    span = V.max(axis=0) - V.min(axis=0)          # metres; the arcs bulge by less than a span
    assert abs(bb.xlen / 1000 - span[0]) < 0.05 * span[0] and abs(bb.ylen / 1000 - span[1]) < 0.05 * span[1]
    assert bb.xlen / 1000 > 10                     # the 16 m vault arrives in metres, not 16 mm


def test_build123d_part_builder_algebra_open_net_and_crease_filter():
    net = nets.closed_torus()
    with bd.BuildPart() as bp:
        b3d.CyclidicPart(net)
    assert bp.part is not None and abs(bp.part.volume - 2 * np.pi ** 2 * nets.R * nets.r ** 2) < 1e-9
    # algebra mode: a Part, usable in Boolean expressions
    part = b3d.CyclidicPart(net) - bd.Box(20, 20, 1)
    assert abs(part.volume - (2 * np.pi ** 2 * nets.R * nets.r ** 2 - closed_volume_in_box())) < 1e-6
    # an open net: an error naming the parameter, not part=None
    with pytest.raises(b3d.OpenNetError, match="thickness=") as err:
        with bd.BuildPart():
            b3d.CyclidicPart(_patch_net())
    assert err.value.parameter == "thickness"
    with bd.BuildPart() as slab:
        b3d.CyclidicPart(_patch_net(), thickness=0.2)
    assert slab.part.is_valid and slab.part.volume > 0
    # the crease filter works on the shape held, also after a move
    creased = nets.creased_random()
    held = b3d.shape(creased).moved(bd.Location((5, 0, 0)))
    found = b3d.creases(held)
    assert len(found) == len(creased.crease_edges)
    assert len(held.edges().filter_by(b3d.is_crease)) == len(creased.crease_edges)
    res = build_shell(creased)
    assert len(b3d.creases(b3d.shell(res), res, polyline=0)) == len(creased.crease_edges)
