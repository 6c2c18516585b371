"""cyclidic_cad: fabrication-aware architectural geometry.

Circular quad meshes, generalized cyclidic nets with exact creases, and their Dupin-cyclide
patches as exact rational biquadratic NURBS.  This package (all but :mod:`cyclidic_cad.occ`) is
pure numpy/scipy: it imports no CAD kernel and runs inside FreeCAD's own Python.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=12, nv=8))
>>> len(net.patches)
96
"""
from .errors import (CreaseError, CyclidicInputError, DegenerateEdgeError, FrameClosureError, FrameError,
                     MeshError, NonCircularFaceError, PatchError, SingularPatchError)

#: the package's names and the modules that define them, imported on first use (PEP 562): a bare
#: ``import cyclidic_cad`` (the command line's first step, before its signal handlers are in
#: place) loads no numpy or scipy
_LAZY = {"primitives": "primitives", "Crease": "creases", "FairResult": "fairness", "fair": "fairness",
         "natural_frame": "fairness", "Frame": "frames", "GridInfo": "mesh", "QuadMesh": "mesh",
         "CyclidicNet": "net", "NurbsSurface": "patches", "PatchSet": "patches",
         "DEFAULT_TOLERANCE": "tolerance", "Tolerance": "tolerance"}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib
    m = importlib.import_module(f".{module}", __name__)
    value = m if name == module else getattr(m, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


__version__ = "0.1.0"

__all__ = [
    "primitives", "Crease", "CyclidicNet", "Frame", "FairResult", "fair", "natural_frame", "GridInfo", "QuadMesh",
    "NurbsSurface", "PatchSet", "Tolerance", "DEFAULT_TOLERANCE", "CyclidicInputError", "MeshError",
    "DegenerateEdgeError", "NonCircularFaceError", "FrameError", "FrameClosureError", "CreaseError", "PatchError",
    "SingularPatchError",
]
