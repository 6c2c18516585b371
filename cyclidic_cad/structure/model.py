"""The finite-element model handed to the solver: nodes, shell or beam elements, and the maps
from the net (vertices, edges, faces) to the model's nodes.

Pure numpy.  Shell models come from :func:`cyclidic_cad.occ.fem_mesh.shell_mesh` (gmsh on the
exact OCCT faces); gridshell models from :func:`cyclidic_cad.structure.gridshell.gridshell_model`.
Node and element indices are 0-based here; the deck writer adds 1.

The 8-node shape functions sum to 1 and are 1 at their own node (mid-side node 5 at
``(1, 0)``); the 3-point Gauss rule integrates ``x^4`` over ``[-1, 1]`` exactly:

>>> import numpy as np
>>> N, dN_dxi, dN_deta = quad8_shape(np.array([0.0, 1.0]), np.array([0.0, 0.0]))
>>> N.sum(axis=1).tolist(), int(np.argmax(N[1])), round(float(N[1].max()), 12)
([1.0, 1.0], 5, 1.0)
>>> x, w = GAUSS3
>>> round(float(np.sum(w * x ** 4)), 12) == 2 / 5
True
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ShellMesh", "BeamModel", "quad8_shape", "GAUSS3"]

# 3-point Gauss rule on [-1, 1]
_g = np.sqrt(0.6)
GAUSS3 = (np.array([-_g, 0.0, _g]), np.array([5.0, 8.0, 5.0]) / 9.0)

# natural coordinates of the 8 nodes of a serendipity quad (corners, then mid-sides 0-1, 1-2, 2-3, 3-0)
_XI = np.array([-1, 1, 1, -1, 0, 1, 0, -1], float)
_ETA = np.array([-1, -1, 1, 1, -1, 0, 1, 0], float)


def quad8_shape(xi, eta):
    """Shape functions of the 8-node serendipity quad (node order as gmsh, Abaqus and CalculiX).

    ``xi, eta: (k,)`` -> ``N (k, 8), dN/dxi (k, 8), dN/deta (k, 8)``.
    """
    xi = np.asarray(xi, float)[:, None]
    eta = np.asarray(eta, float)[:, None]
    X, E = _XI[None, :], _ETA[None, :]
    N = np.empty((xi.shape[0], 8))
    dx = np.empty_like(N)
    de = np.empty_like(N)
    c = slice(0, 4)
    N[:, c] = 0.25 * (1 + xi * X[:, c]) * (1 + eta * E[:, c]) * (xi * X[:, c] + eta * E[:, c] - 1)
    dx[:, c] = 0.25 * X[:, c] * (1 + eta * E[:, c]) * (2 * xi * X[:, c] + eta * E[:, c])
    de[:, c] = 0.25 * E[:, c] * (1 + xi * X[:, c]) * (xi * X[:, c] + 2 * eta * E[:, c])
    for k in (4, 6):  # xi_k = 0
        N[:, k] = 0.5 * (1 - xi[:, 0] ** 2) * (1 + eta[:, 0] * E[0, k])
        dx[:, k] = -xi[:, 0] * (1 + eta[:, 0] * E[0, k])
        de[:, k] = 0.5 * (1 - xi[:, 0] ** 2) * E[0, k]
    for k in (5, 7):  # eta_k = 0
        N[:, k] = 0.5 * (1 + xi[:, 0] * X[0, k]) * (1 - eta[:, 0] ** 2)
        dx[:, k] = 0.5 * X[0, k] * (1 - eta[:, 0] ** 2)
        de[:, k] = -(1 + xi[:, 0] * X[0, k]) * eta[:, 0]
    return N, dx, de


@dataclass
class ShellMesh:
    """Second-order shell mesh of a net.

    Attributes
    ----------
    nodes: (n, 3) float
    elements: (m, 8) int
        8-node quads (CalculiX ``S8R``), corners counter-clockwise seen from the side the net's
        normals point to (so the element normal is the net's normal).
    element_face: (m,) int
        The net face (patch) each element lies on.
    vertex_nodes: (nv,) int
        The node at each net vertex (-1 for a vertex used by no face).
    edge_segments: list of (k, 3) int
        For every net edge ``e`` (``mesh.edges[e]``, running from its lower to its higher vertex),
        the element edges along it in order: ``(start, middle, end)`` node triples.
    """

    nodes: np.ndarray
    elements: np.ndarray
    element_face: np.ndarray
    vertex_nodes: np.ndarray
    edge_segments: list
    timings: dict = field(default_factory=dict)

    kind = "shell"

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    def edge_nodes(self, e: int) -> np.ndarray:
        """Every node on net edge ``e`` in order from its lower to its higher vertex: ``(2k+1,) int``."""
        s = self.edge_segments[e]
        return np.concatenate([s[:, :2].ravel(), s[-1:, 2]])

    def gauss(self):
        """Points, weights (area elements) and unit normals of a 3 x 3 Gauss rule on every element:
        ``N (9, 8)`` shape functions, ``x (m, 9, 3)``, ``w (m, 9)``, ``n (m, 9, 3)``."""
        g, wg = GAUSS3
        xi, eta = np.meshgrid(g, g, indexing="ij")
        N, dx, de = quad8_shape(xi.ravel(), eta.ravel())
        X = self.nodes[self.elements]                      # (m, 8, 3)
        x = np.einsum("qa,mai->mqi", N, X)
        a = np.einsum("qa,mai->mqi", dx, X)
        b = np.einsum("qa,mai->mqi", de, X)
        c = np.cross(a, b)
        J = np.linalg.norm(c, axis=-1)
        w = J * np.outer(wg, wg).ravel()[None, :]
        return N, x, w, c / J[..., None]

    def area(self) -> float:
        """Area of the meshed surface (3 x 3 Gauss points on the isoparametric elements)."""
        return float(self.gauss()[2].sum())


@dataclass
class BeamModel:
    """Frame (gridshell) model: 3-node beams (CalculiX ``B32``) with rectangular sections.

    Attributes
    ----------
    nodes: (n, 3) float
    elements: (m, 3) int
        End, middle, end.
    section: (m, 2) float
        Rectangle ``(height, width)``: ``height`` along ``axis_normal``, ``width`` across it.
    axis_normal: (m, 3) float
        Unit direction of the section's height (the node axis, in the beam's torsion-free central plane).
    element_kind: (m,) int
        0 = straight beam, 1 = curved member (chain of elements along an arc).
    vertex_nodes: (nv,) int
        The node at each net vertex (-1 when none).
    edge_segments: list of (k, 3) int
        For each net edge (lower to higher vertex), the element node triples along it ((0, 3) when none).
    panel_quads: (p, 4) int
        Nodes at the corners of every panel (panels carry load only).
    """

    nodes: np.ndarray
    elements: np.ndarray
    section: np.ndarray
    axis_normal: np.ndarray
    element_kind: np.ndarray
    vertex_nodes: np.ndarray
    edge_segments: list
    panel_quads: np.ndarray
    timings: dict = field(default_factory=dict)

    kind = "gridshell"

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    def edge_nodes(self, e: int) -> np.ndarray:
        s = self.edge_segments[e]
        if not len(s):
            return np.zeros(0, int)
        return np.concatenate([s[:, :2].ravel(), s[-1:, 2]])

    def lengths(self) -> np.ndarray:
        """Element lengths ``(m,)`` (polyline through the three nodes)."""
        X = self.nodes[self.elements]
        return np.linalg.norm(X[:, 1] - X[:, 0], axis=1) + np.linalg.norm(X[:, 2] - X[:, 1], axis=1)
