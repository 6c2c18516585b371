"""Fabrication model: curvature-line panels, node axes, offsets, beams, curved members, nodes.

Pure numpy (runs in FreeCAD's Python).  Every solid is described kernel-neutrally: planar
solids as vertex loops with their exact planes, curved members as a rectangle revolved about
the circle's axis with the exact plane/cone/cylinder of each face.  :mod:`cyclidic_cad.occ.solids`
turns these into OpenCascade solids.
"""
from .layout import PanelLayout, PanelLayoutError, arc_angle_parameters, panel_layout

__all__ = ["PanelLayout", "PanelLayoutError", "arc_angle_parameters", "panel_layout"]
