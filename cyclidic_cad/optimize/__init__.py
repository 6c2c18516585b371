"""From a designer's rough quad mesh to a circular (planar, conical) mesh.

* :func:`circularize`, :func:`planarize`, :func:`conicalize` (all :func:`optimize`) move the
  vertices as little as possible and fairly until the constraint holds, and return an
  :class:`OptimizeResult` that says whether it converged and where it did not.
* :func:`catmull_clark`, :func:`subdivide`, :func:`refine_and_optimize`: refine a coarse design
  mesh, then optimise it again (seed ``001_*`` §3.4).

Pure numpy/scipy (runs in FreeCAD's Python).
"""
from .api import (MODES, ConvergenceError, OptimizeResult, circularize, conical_residuals, conicalize, optimize,
                  planarize)
from .stencils import fairness_operator, vertex_rings
from .subdivision import catmull_clark, refine_and_optimize, subdivide

__all__ = ["optimize", "circularize", "planarize", "conicalize", "OptimizeResult", "ConvergenceError", "MODES",
           "conical_residuals", "catmull_clark", "subdivide", "refine_and_optimize", "vertex_rings",
           "fairness_operator"]
