"""From a designer's rough quad mesh to a circular (planar, conical) mesh.

* :func:`circularize`, :func:`planarize`, :func:`conicalize` (all :func:`optimize`) move the
  vertices as little as possible and fairly until the constraint holds, and return an
  :class:`OptimizeResult` that says whether it converged and where it did not.
* :func:`catmull_clark`, :func:`subdivide`, :func:`refine_and_optimize`: refine a coarse design
  mesh, then optimise it again (seed ``001_*`` §3.4).

Pure numpy/scipy (runs in FreeCAD's Python).

A torus mesh shaken by 1 cm is circular again after :func:`circularize`:

>>> import numpy as np
>>> from cyclidic_cad import QuadMesh, primitives
>>> m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(0.2, 1.4))
>>> noisy = QuadMesh(m.vertices + 0.01 * np.random.default_rng(0).standard_normal(m.vertices.shape), m.faces)
>>> bool(noisy.circularity_residuals().max() > 1e-2)
True
>>> res = circularize(noisy)
>>> res.converged, bool(res.mesh.circularity_residuals().max() < 1e-9)
(True, True)
"""
from .api import (MODES, ConvergenceError, OptimizeResult, circularize, conical_residuals, conicalize, optimize,
                  planarize)
from .stencils import fairness_operator, vertex_rings
from .subdivision import catmull_clark, refine_and_optimize, subdivide

__all__ = ["optimize", "circularize", "planarize", "conicalize", "OptimizeResult", "ConvergenceError", "MODES",
           "conical_residuals", "catmull_clark", "subdivide", "refine_and_optimize", "vertex_rings",
           "fairness_operator"]
