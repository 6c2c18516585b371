"""A doubly curved pointed vault with a single crease along its crown (Fig. 7).

A doubly curved vault with a single crease (seed 000, Fig. 7): a moulding surface whose
pointed profile meets itself at the crown at crease_deg; the net carries that crease exactly
along the whole crown (constant angle along the polyline, a ridge).

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object).  The same design from the command line, with any parameter changed:

    cyclidic-cad build creased_vault --set span=16.0
"""
import cadquery as cq

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc
from cyclidic_cad.occ import build_shell

span = 16.0  # span of the pointed profile (m)
crease_deg = 30.0  # crease angle at the crown (deg, ridge)
sweep_deg = 70.0  # plan angle swept by the vault (deg)
inner_radius = 30.0  # rolling radius at the first end (m)
outer_radius = 45.0  # rolling radius at the last end (m)
faces_per_half = 3  # faces on each side of the crown
faces_along = 8  # faces along the vault
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)

design = designs.build("creased_vault", span=span,
                       crease_deg=crease_deg,
                       sweep_deg=sweep_deg,
                       inner_radius=inner_radius,
                       outer_radius=outer_radius,
                       faces_per_half=faces_per_half,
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
