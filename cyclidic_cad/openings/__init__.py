"""n-sided openings around irregular vertices, frame closure around them, and caps.

A cyclidic net needs valence 4 at every interior vertex (a curvature-line parametrisation has
90° corners).  Around an irregular vertex this package removes the star, which leaves an
``n``-sided opening bounded by a loop of mesh edges
(:func:`~cyclidic_cad.openings.topology.make_openings`); adds to the circular optimisation the
condition that the frame carried around the opening comes back to itself
(:class:`~cyclidic_cad.openings.holonomy.HolonomyConstraint`, 9 rows / 3 independent per
opening); closes each opening by a sphere or a plane containing its boundary arcs
(:mod:`cyclidic_cad.openings.caps`); and optionally shrinks the openings to a panel's size by
refinement along curvature lines and rings of circular quads on the cap spheres
(:mod:`cyclidic_cad.openings.shrink`).  :func:`build_openings` does it all.

Pure numpy/scipy.  See ``docs/openings.md``.

>>> from cyclidic_cad.openings.testmeshes import cube_sphere_dome
>>> res = make_openings(cube_sphere_dome(4))                 # its four valence-3 corners
>>> len(res.openings), [len(o.loop) for o in res.openings], res.mesh.n_faces
(4, [6, 6, 6, 6], 36)
"""
from .build import OpeningsResult, build_openings, closure_residuals, seed_frame, strip_closures
from .caps import CAP_KINDS, Cap, CapConstraint, fit_cap, loop_sides
from .holonomy import Crossings, HolonomyConstraint, loop_factors, rotation_angle_axis, seed_path
from .shrink import OpeningShrink, ShrinkError, ShrinkResult, opening_size, shrink_openings
from .strips import StripClosureConstraint, closed_strips, strip_parameter_closure
from .topology import Opening, OpeningError, OpeningSet, irregular_advice, make_openings

__all__ = ["build_openings", "OpeningsResult", "closure_residuals", "seed_frame", "make_openings", "Opening",
           "OpeningSet", "OpeningError", "irregular_advice", "HolonomyConstraint", "Crossings", "loop_factors", "seed_path",
           "rotation_angle_axis", "Cap", "CapConstraint", "fit_cap", "loop_sides", "CAP_KINDS", "closed_strips",
           "StripClosureConstraint", "strip_parameter_closure", "strip_closures", "shrink_openings", "ShrinkResult",
           "ShrinkError", "OpeningShrink", "opening_size"]
