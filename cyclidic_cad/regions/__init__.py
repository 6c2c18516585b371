"""Nets of several regions split along seams (issue 11, item 5).

>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.regions import build_regions
>>> mesh = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))
>>> res = build_regions(mesh, [[15, 16, 17, 18, 19]])      # one seam along a curvature line
>>> res.split.n_regions, bool(res.shared.all())
(2, True)
"""
from .build import FRAME_RULES, RegionsResult, build_regions
from .combined import RegionsNotSharedError, combined_net, seam_crease_angles, seam_creases
from .gaps import arc_gap, arc_point, combined_patches, point_arc_distance, seam_tangents
from .matching import CutTransport, RegionTree, SeamMatchingConstraint, region_tree
from .seams import Region, RegionSplit, SeamError, corner_conflicts, parse_seams, split_regions

__all__ = ["build_regions", "RegionsResult", "FRAME_RULES", "split_regions", "RegionSplit", "Region", "SeamError",
           "parse_seams", "corner_conflicts", "arc_gap", "arc_point", "point_arc_distance", "seam_tangents",
           "combined_patches", "combined_net", "seam_creases", "seam_crease_angles", "RegionsNotSharedError",
           "SeamMatchingConstraint", "CutTransport", "RegionTree", "region_tree"]
