"""Esquillan's Marignane hangars: torus shells, 101.5 m span, 20 m rise, creased valleys.

Esquillan's Marignane hangars (1949-52): a juxtaposition of torus-shaped shells spanning
101.5 m with a 20 m rise (seed 000, section 5.3).  One circular mesh: a revolution grid whose
meridian is a chain of circular arcs, one per shell; the shells meet at valley creases whose
angle the design computes exactly, so every patch lies on its shell's torus.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object; the model is in metres and shown in CadQuery's millimetres, so
an export from CQ-editor has its real size).  The same design from the command line, with any parameter changed:

    cyclidic-cad build marignane_hangar --set span=101.5
"""
from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc

span = 101.5  # span of the valley arcs between springings (m)
rise = 20.0  # rise of the valley arcs (m)
shells = 6  # number of juxtaposed shells
shell_width = 10.0  # width of one shell (m)
wave_depth = 1.2  # sagitta of a shell's cross-section above its valleys (m)
faces_across = 3  # mesh faces across one shell
faces_along = 8  # mesh faces along the span (even)
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)


def _parameter_descriptions():  # read by cadquery.cqgi (CQ-editor's parameter panel); never called
    describe_parameter(span, 'span of the valley arcs between springings (m)')  # noqa: F821
    describe_parameter(rise, 'rise of the valley arcs (m)')  # noqa: F821
    describe_parameter(shells, 'number of juxtaposed shells')  # noqa: F821
    describe_parameter(shell_width, 'width of one shell (m)')  # noqa: F821
    describe_parameter(wave_depth, "sagitta of a shell's cross-section above its valleys (m)")  # noqa: F821
    describe_parameter(faces_across, 'mesh faces across one shell')  # noqa: F821
    describe_parameter(faces_along, 'mesh faces along the span (even)')  # noqa: F821
    describe_parameter(panels, 'panels per patch shown as solids (0: the surface and its creases only)')  # noqa: F821


design = designs.build("marignane_hangar", span=span,
                       rise=rise,
                       shells=shells,
                       shell_width=shell_width,
                       wave_depth=wave_depth,
                       faces_across=faces_across,
                       faces_along=faces_along)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels, unit="m"):  # metres -> CadQuery's mm
    show_object(obj, name=name, options=options)
