"""Principal remeshing: from any smooth surface or mesh to a quad mesh along curvature lines.

Pure numpy/scipy (it runs inside FreeCAD's Python); readers of CAD files live in
:mod:`cyclidic_cad.occ` and the workbench.
"""
from .surface import BSplineSurface, FunctionSurface, Surface, SurfaceError

__all__ = ["Surface", "FunctionSurface", "BSplineSurface", "SurfaceError"]
