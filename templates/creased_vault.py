"""A doubly curved pointed vault with a single crease along its crown (Fig. 7).

A doubly curved vault with a single crease (seed 000, Fig. 7): a moulding surface whose
pointed profile meets itself at the crown at crease_deg; the net carries that crease exactly
along the whole crown (constant angle along the polyline, a ridge).

CadQuery / CQ-editor script (cqgi style: the assignments below are the parameters, the result
is passed to show_object; the model is in metres and shown in CadQuery's millimetres, so
an export from CQ-editor has its real size).  The same design from the command line, with any parameter changed:

    cyclidic-cad build creased_vault --set span=16.0
"""
from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.integrations import cadquery as cqc

span = 16.0  # span of the pointed profile (m)
crease_deg = 30.0  # crease angle at the crown (deg, ridge)
sweep_deg = 70.0  # plan angle swept by the vault (deg)
inner_radius = 30.0  # rolling radius at the first end (m)
outer_radius = 45.0  # rolling radius at the last end (m)
faces_per_half = 3  # faces on each side of the crown
faces_along = 8  # faces along the vault
panels = 0  # panels per patch shown as solids (0: the surface and its creases only)


def _parameter_descriptions():  # read by cadquery.cqgi (CQ-editor's parameter panel); never called
    describe_parameter(span, 'span of the pointed profile (m)')  # noqa: F821
    describe_parameter(crease_deg, 'crease angle at the crown (deg, ridge)')  # noqa: F821
    describe_parameter(sweep_deg, 'plan angle swept by the vault (deg)')  # noqa: F821
    describe_parameter(inner_radius, 'rolling radius at the first end (m)')  # noqa: F821
    describe_parameter(outer_radius, 'rolling radius at the last end (m)')  # noqa: F821
    describe_parameter(faces_per_half, 'faces on each side of the crown')  # noqa: F821
    describe_parameter(faces_along, 'faces along the vault')  # noqa: F821
    describe_parameter(panels, 'panels per patch shown as solids (0: the surface and its creases only)')  # noqa: F821


design = designs.build("creased_vault", span=span,
                       crease_deg=crease_deg,
                       sweep_deg=sweep_deg,
                       inner_radius=inner_radius,
                       outer_radius=outer_radius,
                       faces_per_half=faces_per_half,
                       faces_along=faces_along)
net = CyclidicNet(design.spec.mesh, design.spec.frame, design.spec.creases)

if "show_object" not in globals():  # run as a plain script: print instead of showing
    show_object = cqc.print_object
for obj, name, options in cqc.preview(net, panels=panels, unit="m"):  # metres -> CadQuery's mm
    show_object(obj, name=name, options=options)
