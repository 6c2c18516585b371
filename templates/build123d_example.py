"""A build123d example: a creased cyclidic net, from the core API to a named STEP file.

A torus grid (curvature lines of the torus, so every quad is circular) carries one crease along a
meridian; the net is built with the core API (:class:`cyclidic_cad.CyclidicNet`, one frame, one
:class:`cyclidic_cad.Crease`), turned into build123d objects with
:mod:`cyclidic_cad.integrations.build123d`, and written with build123d's own ``export_step``
(names and colours of the surface and crease groups kept).  Panels from the fabrication layer are
added as a third group.

Run it as a script (``python templates/build123d_example.py [OUT.step]``), or in an editor with
an ``ocp_vscode`` / CQ-editor ``show_object``.
"""
import math
import sys

import build123d as bd

from cyclidic_cad import Crease, CyclidicNet, primitives
from cyclidic_cad.fabrication import FabricationSpec, fabricate
from cyclidic_cad.integrations import build123d as b3d
from cyclidic_cad.occ import build_shell
from cyclidic_cad.occ.solids import planar_solids

R = 6.0  # torus major radius
r = 2.5  # torus minor radius
faces_u = 6  # faces along the parallels
faces_v = 4  # faces along the meridians
crease_deg = 20.0  # crease angle along the middle meridian (positive = ridge)
panels = 2  # panels per patch


def _parameter_descriptions():  # read by cadquery.cqgi-style tools; never called
    describe_parameter(R, 'torus major radius')  # noqa: F821
    describe_parameter(r, 'torus minor radius')  # noqa: F821
    describe_parameter(faces_u, 'faces along the parallels')  # noqa: F821
    describe_parameter(faces_v, 'faces along the meridians')  # noqa: F821
    describe_parameter(crease_deg, 'crease angle along the middle meridian (positive = ridge)')  # noqa: F821
    describe_parameter(panels, 'panels per patch')  # noqa: F821


mesh = primitives.torus(R=R, r=r, nu=faces_u, nv=faces_v, u_range=(0.0, 1.6), v_range=(-0.2, 1.4))
nv = faces_v + 1
mid = faces_u // 2  # the meridian u = mid, from boundary to boundary
crease = Crease.degrees([(mid * nv + j, mid * nv + j + 1) for j in range(faces_v)], crease_deg)
net = CyclidicNet.natural(mesh, [crease])  # the torus' own frame on the seed side
netshape = build_shell(net)

surface = b3d.shell(netshape)  # a build123d.Shell with shared edges and C0 crease edges
crease_edges = b3d.crease_edges(netshape)  # [(build123d.Edge, polyline, measured angle)]
fab = fabricate(net, FabricationSpec(counts=panels, beams="none"))
panel_parts = [bd.Solid(s) for s in planar_solids(fab.panels)]
for part, name in zip(panel_parts, fab.panels.names):
    part.label = name

model = b3d.compound(netshape, name="build123d_example")
model = bd.Compound(children=list(model.children) + [bd.Compound(children=panel_parts, label="panels")],
                    label="build123d_example")

if "show_object" in globals():
    show_object(model, name="build123d_example")  # noqa: F821 - provided by the viewer
elif __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "build123d_example.step"
    bd.export_step(model, out, unit=bd.Unit.M)  # the model is in metres: say so in the file
    measured = [math.degrees(a) for _, _, a in crease_edges]
    print(f"{out}: {len(surface.faces())} faces, {len(crease_edges)} crease edges at "
          f"{min(measured):.6g}..{max(measured):.6g} deg, {len(panel_parts)} panels, "
          f"area {surface.area:.6g}, valid {surface.is_valid}")
