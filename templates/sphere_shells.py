"""Sails cut from spheres of one radius, ridges and valleys (Sydney Opera House).

Shells cut from spheres (the Sydney Opera House case, seed 000, section 4.3): each sail is
two halves on spheres of the same radius meeting at a ridge (a pointed arch); neighbouring
sails meet at valleys.  Every patch lies exactly on its sphere.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object; the model is in metres and shown in CadQuery's millimetres, so
an export from CQ-editor has its real size).  The same design from the command line, with any parameter changed:

    cyclidic-cad build sphere_shells --set sphere_radius=75.0
"""
from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc

sphere_radius = 75.0  # radius of every sphere (m)
ridge_height = 60.0  # height of each sail's ridge (m)
sail_length = 24.0  # length of one sail along the axis (m)
sails = 3  # number of sails
faces_per_half = 3  # faces across each spherical half
faces_around = 8  # faces around the axis
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)


def _parameter_descriptions():  # read by cadquery.cqgi (CQ-editor's parameter panel); never called
    describe_parameter(sphere_radius, 'radius of every sphere (m)')  # noqa: F821
    describe_parameter(ridge_height, "height of each sail's ridge (m)")  # noqa: F821
    describe_parameter(sail_length, 'length of one sail along the axis (m)')  # noqa: F821
    describe_parameter(sails, 'number of sails')  # noqa: F821
    describe_parameter(faces_per_half, 'faces across each spherical half')  # noqa: F821
    describe_parameter(faces_around, 'faces around the axis')  # noqa: F821
    describe_parameter(panels, 'panels per patch shown as solids (0: the surface and its creases only)')  # noqa: F821


design = designs.build("sphere_shells", sphere_radius=sphere_radius,
                       ridge_height=ridge_height,
                       sail_length=sail_length,
                       sails=sails,
                       faces_per_half=faces_per_half,
                       faces_around=faces_around)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels, unit="m"):  # metres -> CadQuery's mm
    show_object(obj, name=name, options=options)
