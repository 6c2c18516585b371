"""An oblate spheroid (surface of revolution) inverted into the peanut of Fig. 4.

A surface of revolution inverted into a peanut (seed 000, Fig. 4): an oblate spheroid's
circular mesh and its natural net, mapped by a Moebius inversion about the spheroid's centre
(cyclidic_cad.mobius.invert_net); the equator becomes the waist, the caps the two lobes.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object; the model is in metres and shown in CadQuery's millimetres, so
an export from CQ-editor has its real size).  The same design from the command line, with any parameter changed:

    cyclidic-cad build peanut --set equator=3.0
"""
from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc

equator = 3.0  # equatorial radius of the spheroid
thickness = 1.0  # polar half-axis of the spheroid (< equator)
latitude_deg = 86.0  # meridian from -latitude to +latitude (deg; the poles stay open)
power = 9.0  # inversion power k (the waist radius is k / equator)
faces_around = 16  # faces around the axis
faces_along = 16  # faces along the meridian
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)


def _parameter_descriptions():  # read by cadquery.cqgi (CQ-editor's parameter panel); never called
    describe_parameter(equator, 'equatorial radius of the spheroid')  # noqa: F821
    describe_parameter(thickness, 'polar half-axis of the spheroid (< equator)')  # noqa: F821
    describe_parameter(latitude_deg, 'meridian from -latitude to +latitude (deg; the poles stay open)')  # noqa: F821
    describe_parameter(power, 'inversion power k (the waist radius is k / equator)')  # noqa: F821
    describe_parameter(faces_around, 'faces around the axis')  # noqa: F821
    describe_parameter(faces_along, 'faces along the meridian')  # noqa: F821
    describe_parameter(panels, 'panels per patch shown as solids (0: the surface and its creases only)')  # noqa: F821


design = designs.build("peanut", equator=equator,
                       thickness=thickness,
                       latitude_deg=latitude_deg,
                       power=power,
                       faces_around=faces_around,
                       faces_along=faces_along)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels, unit="m"):  # metres -> CadQuery's mm
    show_object(obj, name=name, options=options)
