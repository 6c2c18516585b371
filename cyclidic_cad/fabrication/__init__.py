"""Fabrication model: curvature-line panels, node axes, offsets, beams, curved members, nodes.

Pure numpy (runs in FreeCAD's Python).  Every solid is described kernel-neutrally: planar
solids as vertex loops with their exact planes, curved members as a rectangle revolved about
the circle's axis with the exact plane/cone/cylinder of each face, nodes as cylinders.
:mod:`cyclidic_cad.occ.solids` turns these into OpenCascade solids and STEP groups.
"""
from .layout import PanelLayout, PanelLayoutError, arc_angle_parameters, panel_layout
from .model import BEAM_FAMILIES, COLORS, FabricationModel, FabricationReport, FabricationSpec, fabricate
from .solids import (BEAM_FACES, PANEL_FACES, FabricationError, MemberSet, NodeSet, PlanarSolids, beam_solids,
                     member_set, panel_solids, polyhedron_volumes)

__all__ = ["PanelLayout", "PanelLayoutError", "arc_angle_parameters", "panel_layout", "BEAM_FAMILIES", "COLORS",
           "FabricationModel", "FabricationReport", "FabricationSpec", "fabricate", "BEAM_FACES", "PANEL_FACES",
           "FabricationError", "MemberSet", "NodeSet", "PlanarSolids", "beam_solids", "member_set", "panel_solids",
           "polyhedron_volumes"]
