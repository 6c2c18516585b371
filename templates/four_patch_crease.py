"""The four-patch generalized cyclidic net of Fig. 6 (one crease).

The four-patch generalized cyclidic net of seed 000, Fig. 6: a 3 x 3 circular mesh on a
torus with one crease through its middle vertex.  The seed side stays on the torus; across
the crease the frame turns by crease_deg (positive = ridge).

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object; the model is in metres and shown in CadQuery's millimetres, so
an export from CQ-editor has its real size).  The same design from the command line, with any parameter changed:

    cyclidic-cad build four_patch_crease --set crease_deg=30.0
"""
from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc

crease_deg = 30.0  # crease angle (deg; positive = ridge)
R = 4.0  # torus major radius
r = 2.0  # torus minor radius
u_extent = 0.9  # angle covered along the parallels (rad)
v_extent = 1.2  # angle covered along the meridians (rad)
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)


def _parameter_descriptions():  # read by cadquery.cqgi (CQ-editor's parameter panel); never called
    describe_parameter(crease_deg, 'crease angle (deg; positive = ridge)')  # noqa: F821
    describe_parameter(R, 'torus major radius')  # noqa: F821
    describe_parameter(r, 'torus minor radius')  # noqa: F821
    describe_parameter(u_extent, 'angle covered along the parallels (rad)')  # noqa: F821
    describe_parameter(v_extent, 'angle covered along the meridians (rad)')  # noqa: F821
    describe_parameter(panels, 'panels per patch shown as solids (0: the surface and its creases only)')  # noqa: F821


design = designs.build("four_patch_crease", crease_deg=crease_deg,
                       R=R,
                       r=r,
                       u_extent=u_extent,
                       v_extent=v_extent)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels, unit="m"):  # metres -> CadQuery's mm
    show_object(obj, name=name, options=options)
