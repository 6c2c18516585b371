"""Sails cut from spheres of one radius, ridges and valleys (Sydney Opera House).

Shells cut from spheres (the Sydney Opera House case, seed 000, section 4.3): each sail is
two halves on spheres of the same radius meeting at a ridge (a pointed arch); neighbouring
sails meet at valleys.  Every patch lies exactly on its sphere.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object).  The same design from the command line, with any parameter changed:

    cyclidic-cad build sphere_shells --set sphere_radius=75.0
"""
import cadquery as cq

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc
from cyclidic_cad.occ import build_shell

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
spec = design.spec
net = CyclidicNet(spec.mesh, spec.frame, spec.creases)
netshape = build_shell(net)
surface = cqc.shell(netshape)
creases = [edge for edge, _, _ in cqc.crease_edges(netshape)]

if "show_object" not in globals():  # run as a plain script: describe instead of showing
    def show_object(obj, name=None, options=None):
        print(f"{name}: {type(obj).__name__} valid={obj.isValid()}")

show_object(surface, name="surface", options={"color": (200, 200, 196)})
if creases:
    show_object(cq.Compound.makeCompound(creases), name="creases", options={"color": (214, 40, 28)})
if panels:
    from cyclidic_cad.fabrication import FabricationSpec, fabricate
    from cyclidic_cad.occ.solids import planar_solids
    fab = fabricate(net, FabricationSpec(counts=panels, beams="none"))
    show_object(cq.Compound.makeCompound([cq.Solid(s) for s in planar_solids(fab.panels)]), name="panels",
                options={"color": (140, 190, 230), "alpha": 0.2})
