"""Sails cut from spheres of one radius, ridges and valleys (Sydney Opera House).

Shells cut from spheres (the Sydney Opera House case, seed 000, section 4.3): each sail is
two halves on spheres of the same radius meeting at a ridge (a pointed arch); neighbouring
sails meet at valleys.  Every patch lies exactly on its sphere.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object).  The same design from the command line, with any parameter changed:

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

design = designs.build("sphere_shells", sphere_radius=sphere_radius,
                       ridge_height=ridge_height,
                       sail_length=sail_length,
                       sails=sails,
                       faces_per_half=faces_per_half,
                       faces_around=faces_around)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels):
    show_object(obj, name=name, options=options)
