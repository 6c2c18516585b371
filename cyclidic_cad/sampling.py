"""Curvature-line sampling of cyclide patches.

A patch is parameterised by curvature lines, so any parameter grid ``(t_a, s_b)`` on it is a
circular net: its sub-quads are exactly circular (isosceles trapezoids on a torus, and their
Möbius images), the normals at the grid points satisfy ``n_j = H(v_j - v_i) n_i`` along every
grid edge, so neighbouring normal lines are coplanar (torsion-free nodes).

>>> import numpy as np
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.sampling import sample_grid
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6))
>>> g = sample_grid(net.patches, 4, 3)
>>> g.points.shape, g.normals.shape
((48, 5, 4, 3), (48, 5, 4, 3))
>>> bool(g.submesh(0).circularity_residuals().max() < 1e-12)
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh import QuadMesh
from .patches import PatchSet

__all__ = ["PatchGrid", "sample_grid"]


@dataclass(frozen=True)
class PatchGrid:
    """Samples of patches on parameter grids.

    ``t: (a,)``, ``s: (b,)`` parameters (shared by all patches, or per patch ``(k, a)``/``(k, b)``),
    ``points, normals: (k, a, b, 3)``; ``faces: (k,)`` the patch (net face) indices.
    """

    faces: np.ndarray
    t: np.ndarray
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray

    def submesh(self, i: int) -> QuadMesh:
        """The grid of patch ``i`` (position in ``faces``) as a :class:`QuadMesh`."""
        return QuadMesh.from_grid(self.points[i])

    def subquads(self) -> np.ndarray:
        """``(k, a-1, b-1, 4, 3)``: every grid cell's corners in the patch's orientation."""
        P = self.points
        return np.stack([P[:, :-1, :-1], P[:, 1:, :-1], P[:, 1:, 1:], P[:, :-1, 1:]], axis=3)


def sample_grid(patches: PatchSet, nu, nv=None, faces=None) -> PatchGrid:
    """Evaluate patches on a parameter grid.

    ``nu, nv``: numbers of cells (uniform parameters ``linspace(0, 1, n + 1)``), or explicit
    parameter arrays ``t: (a,)``, ``s: (b,)`` in ``[0, 1]``.  ``faces``: which patches (all by
    default).  Returns a :class:`PatchGrid` with points and unit normals.
    """
    nv = nu if nv is None else nv
    t = np.linspace(0.0, 1.0, int(nu) + 1) if np.ndim(nu) == 0 else np.asarray(nu, dtype=float)
    s = np.linspace(0.0, 1.0, int(nv) + 1) if np.ndim(nv) == 0 else np.asarray(nv, dtype=float)
    idx = np.arange(len(patches)) if faces is None else np.asarray(faces)
    P, Pu, Pv = patches.evaluate(t, s, idx, derivatives=1)
    n = np.cross(Pu, Pv)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return PatchGrid(idx, t, s, P, n)
