"""Honest diagnostics of quad meshes: principal curvature directions, corner angles, folded quads,
irregular vertices, and what a cyclidic net on the mesh will run into.

* :func:`principal_curvatures` (:mod:`.curvature`): ``k1, k2`` and their directions at the
  vertices of any polygon mesh, from local height-function fits; umbilic vertices flagged.
* :func:`diagnose` (:mod:`.quads`): a :class:`MeshDiagnosis` of a :class:`~cyclidic_cad.QuadMesh`
  — bow-tie quads, corner angles, irregular vertices, how far the polylines run from the
  principal directions, whether the net will have singular patches, and what to do about it.

Pure numpy/scipy (runs in FreeCAD's Python).

>>> from cyclidic_cad import primitives
>>> d = diagnose(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(0.2, 1.4)))
>>> d.ok, d.n_faces, len(d.folded), len(d.irregular)
(True, 12, 0, 0)
"""
from .curvature import Curvature, edge_deviation, principal_curvatures
from .quads import MeshDiagnosis, corner_angles, corner_turns, diagnose, folded_quads

__all__ = ["Curvature", "principal_curvatures", "edge_deviation", "MeshDiagnosis", "diagnose", "corner_angles",
           "corner_turns", "folded_quads"]
