"""cyclidic_cad: fabrication-aware architectural geometry.

Circular quad meshes, generalized cyclidic nets with exact creases, and their Dupin-cyclide
patches as exact rational biquadratic NURBS.  This package (all but :mod:`cyclidic_cad.occ`) is
pure numpy/scipy: it imports no CAD kernel and runs inside FreeCAD's own Python.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=12, nv=8))
>>> len(net.patches)
96
"""
from . import primitives
from .creases import Crease
from .errors import (CreaseError, CyclidicInputError, DegenerateEdgeError, FrameClosureError, FrameError,
                     MeshError, NonCircularFaceError, PatchError, SingularPatchError)
from .fairness import FairResult, fair, natural_frame
from .frames import Frame
from .mesh import GridInfo, QuadMesh
from .net import CyclidicNet
from .patches import NurbsSurface, PatchSet
from .tolerance import DEFAULT_TOLERANCE, Tolerance

__version__ = "0.1.0"

__all__ = [
    "primitives", "Crease", "CyclidicNet", "Frame", "FairResult", "fair", "natural_frame", "GridInfo", "QuadMesh",
    "NurbsSurface", "PatchSet", "Tolerance", "DEFAULT_TOLERANCE", "CyclidicInputError", "MeshError",
    "DegenerateEdgeError", "NonCircularFaceError", "FrameError", "FrameClosureError", "CreaseError", "PatchError",
    "SingularPatchError",
]
