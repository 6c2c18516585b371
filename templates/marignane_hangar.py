"""Esquillan's Marignane hangars: torus shells, 101.5 m span, 20 m rise, creased valleys.

Esquillan's Marignane hangars (1949-52): a juxtaposition of torus-shaped shells spanning
101.5 m with a 20 m rise (seed 000, section 5.3).  One circular mesh: a revolution grid whose
meridian is a chain of circular arcs, one per shell; the shells meet at valley creases whose
angle the design computes exactly, so every patch lies on its shell's torus.

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object).  The same design from the command line, with any parameter changed:

    cyclidic-cad build marignane_hangar --set span=101.5
"""
import cadquery as cq

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc
from cyclidic_cad.occ import build_shell

span = 101.5  # span of the valley arcs between springings (m)
rise = 20.0  # rise of the valley arcs (m)
shells = 6  # number of juxtaposed shells
shell_width = 10.0  # width of one shell (m)
wave_depth = 1.2  # sagitta of a shell's cross-section above its valleys (m)
faces_across = 3  # mesh faces across one shell
faces_along = 8  # mesh faces along the span (even)
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)

design = designs.build("marignane_hangar", span=span,
                       rise=rise,
                       shells=shells,
                       shell_width=shell_width,
                       wave_depth=wave_depth,
                       faces_across=faces_across,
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
