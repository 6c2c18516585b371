"""Principal remeshing: from any smooth surface or mesh to a cyclidic net along curvature lines.

Pure numpy/scipy (it runs inside FreeCAD's Python); readers of CAD files live in
:mod:`cyclidic_cad.occ` and the workbench.

>>> import numpy as np
>>> from cyclidic_cad.remesh import FunctionSurface, remesh
>>> s = FunctionSurface(lambda u, v: np.stack([u, v, 0.3 * u * v], -1), ((-1, 1), (-1, 1)), name="hypar")
>>> r = remesh(s, target=0.25)
>>> r.report()["singular_patches"], r.deviation.max_relative < 0.005
(0, True)
"""
from .surface import BSplineSurface, ExtendedSurface, FunctionSurface, Surface, SurfaceError
from .mesher import PrincipalMesh, RemeshError, principal_mesh
from .deviation import Deviation, deviation
from .frame import fit_frame
from .api import RemeshResult, as_surface, remesh
from .polymesh import PolygonMesh
from .readers import read_mesh
from .fit import FitError, FittedSurface, fit_surface
from .distance import point_mesh_distance

__all__ = ["Surface", "FunctionSurface", "BSplineSurface", "ExtendedSurface", "SurfaceError", "PrincipalMesh", "RemeshError",
           "principal_mesh", "Deviation", "deviation", "fit_frame", "RemeshResult", "as_surface", "remesh", "PolygonMesh",
           "read_mesh", "fit_surface", "FittedSurface", "FitError", "point_mesh_distance"]
