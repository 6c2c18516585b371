"""Fabrication model: curvature-line panels, node axes, offsets, beams, curved members, nodes.

Pure numpy (runs in FreeCAD's Python).  Every solid is described kernel-neutrally: planar
solids as vertex loops with their exact planes, curved members as a rectangle revolved about
the circle's axis with the exact plane/cone/cylinder of each face, nodes as cylinders.
:mod:`cyclidic_cad.occ.solids` turns these into OpenCascade solids and STEP groups.

>>> from cyclidic_cad import CyclidicNet, primitives
>>> net = CyclidicNet.natural(primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1)))
>>> model = fabricate(net, FabricationSpec(counts=2, members=True))
>>> len(model.panels), len(model.members), bool((model.panels.volumes() > 0).all())
(16, 12, True)
"""
from .layout import PanelLayout, PanelLayoutError, arc_angle_parameters, panel_layout
from .model import BEAM_FAMILIES, COLORS, FabricationModel, FabricationReport, FabricationSpec, fabricate
from .solids import (BEAM_FACES, PANEL_FACES, FabricationError, MemberSet, NodeSet, PlanarSolids, beam_solids,
                     member_set, panel_solids, polyhedron_volumes)

__all__ = ["PanelLayout", "PanelLayoutError", "arc_angle_parameters", "panel_layout", "BEAM_FAMILIES", "COLORS",
           "FabricationModel", "FabricationReport", "FabricationSpec", "fabricate", "BEAM_FACES", "PANEL_FACES",
           "FabricationError", "MemberSet", "NodeSet", "PlanarSolids", "beam_solids", "member_set", "panel_solids",
           "polyhedron_volumes"]
