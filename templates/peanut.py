"""An oblate spheroid (surface of revolution) inverted into the peanut of Fig. 4.

A surface of revolution inverted into a peanut (seed 000, Fig. 4): an oblate spheroid's
circular mesh and its natural net, mapped by a Moebius inversion about the spheroid's centre
(cyclidic_cad.mobius.invert_net); the equator becomes the waist, the caps the two lobes.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object).  The same design from the command line, with any parameter changed:

    cyclidic-cad build peanut --set equator=3.0
"""
import cadquery as cq

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc
from cyclidic_cad.occ import build_shell

equator = 3.0  # equatorial radius of the spheroid
thickness = 1.0  # polar half-axis of the spheroid (< equator)
latitude_deg = 86.0  # meridian from -latitude to +latitude (deg; the poles stay open)
power = 9.0  # inversion power k (the waist radius is k / equator)
faces_around = 16  # faces around the axis
faces_along = 16  # faces along the meridian
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)

design = designs.build("peanut", equator=equator,
                       thickness=thickness,
                       latitude_deg=latitude_deg,
                       power=power,
                       faces_around=faces_around,
                       faces_along=faces_along)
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
