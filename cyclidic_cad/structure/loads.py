"""Consistent nodal forces of the loads on a shell or beam model.

Every load is turned into nodal forces here (surface loads by 3 x 3 Gauss quadrature with the
8-node shape functions, line loads by 3-point Gauss on the 3-node element edges), so the total
applied load is known exactly and the solver's reactions can be checked against it.

The self-weight of a 2 m steel beam of 0.1 x 0.05 m (785 N at g = 10) goes to its end, middle and
end nodes in the proportions 1/6, 2/3, 1/6 (Simpson's rule, exact for the quadratic element):

>>> import numpy as np
>>> from cyclidic_cad.structure import AnalysisSpec, BeamModel
>>> beam = BeamModel(nodes=np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), elements=np.array([[0, 1, 2]]),
...                  section=np.array([[0.1, 0.05]]), axis_normal=np.array([[0.0, 0, 1]]),
...                  element_kind=np.array([0]), vertex_nodes=np.array([0, 2]),
...                  edge_segments=[np.array([[0, 1, 2]])], panel_quads=np.zeros((0, 4), dtype=int))
>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "loads": [{"type": "gravity", "g": [0, 0, -10]}],
...     "supports": [{"vertices": [0], "fix": ["ux", "uy", "uz", "rx", "ry", "rz"]}]})
>>> F = nodal_forces(beam, spec, None)
>>> (F[:, 2] / F[:, 2].sum()).round(12).tolist(), round(float(F[:, 2].sum()), 9)
([0.166666666667, 0.666666666667, 0.166666666667], -785.0)
"""
from __future__ import annotations

import numpy as np

from .model import GAUSS3, BeamModel, ShellMesh, quad8_shape
from .spec import AnalysisSpec, AreaLoad, Gravity, LineLoad, PointLoad, Pressure

__all__ = ["nodal_forces", "line3_shape"]


def line3_shape(xi):
    """Quadratic line shape functions, nodes (start, middle, end): ``xi (k,)`` -> ``L (k, 3), dL (k, 3)``."""
    xi = np.asarray(xi, float)
    L = np.stack([0.5 * xi * (xi - 1), 1 - xi * xi, 0.5 * xi * (xi + 1)], axis=1)
    dL = np.stack([xi - 0.5, -2 * xi, xi + 0.5], axis=1)
    return L, dL


def nodal_forces(model, spec: AnalysisSpec, mesh) -> np.ndarray:
    """``(n, 3)`` nodal forces of all of ``spec.loads`` on ``model`` (a :class:`ShellMesh` or a
    :class:`BeamModel`); ``mesh`` is the net's QuadMesh (for edge indices)."""
    F = np.zeros((model.n_nodes, 3))
    for load in spec.loads:
        if isinstance(load, PointLoad):
            F[model.vertex_nodes[load.vertex]] += load.force
        elif isinstance(load, LineLoad):
            _line(model, load, mesh, F)
        elif isinstance(model, ShellMesh):
            _shell_surface(model, spec, load, F)
        else:
            _beam_surface(model, spec, load, F)
    return F


def _shell_surface(m: ShellMesh, spec, load, F):
    N, x, w, n = m.gauss()
    if isinstance(load, Gravity):
        q = np.broadcast_to(spec.material.density * spec.thickness * np.asarray(load.g), n.shape)
    elif isinstance(load, Pressure):
        q = load.value * n
    elif isinstance(load, AreaLoad):
        q = np.broadcast_to(np.asarray(load.force, float), n.shape)
    else:  # pragma: no cover - the spec parser refuses other types
        raise TypeError(load)
    fe = np.einsum("qa,mq,mqi->mai", N, w, q)          # (m, 8, 3)
    np.add.at(F, m.elements, fe)


def _beam_surface(m: BeamModel, spec, load, F):
    if isinstance(load, Gravity):
        A = m.section[:, 0] * m.section[:, 1]
        _beam_distributed(m, spec.material.density * A[:, None] * np.asarray(load.g)[None, :], F)
        return
    # panels carry surface loads to their corners (a quarter each of the panel's resultant)
    P = m.nodes[m.panel_quads]                         # (p, 4, 3)
    d1, d2 = P[:, 2] - P[:, 0], P[:, 3] - P[:, 1]
    c = 0.5 * np.cross(d1, d2)                         # area vector of a planar quad
    area = np.linalg.norm(c, axis=1)
    if isinstance(load, Pressure):
        f = load.value * c
    else:
        f = area[:, None] * np.asarray(load.force, float)[None, :]
    np.add.at(F, m.panel_quads, np.repeat(0.25 * f[:, None, :], 4, axis=1))


def _beam_distributed(m: BeamModel, q, F):
    """Force per length ``q (m, 3)`` on every element."""
    g, wg = GAUSS3
    L, dL = line3_shape(g)
    X = m.nodes[m.elements]                            # (m, 3, 3)
    J = np.linalg.norm(np.einsum("qa,mai->mqi", dL, X), axis=-1)   # (m, q)
    fe = np.einsum("qa,mq,q,mi->mai", L, J, wg, q)
    np.add.at(F, m.elements, fe)


def _line(model, load: LineLoad, mesh, F):
    g, wg = GAUSS3
    L, dL = line3_shape(g)
    f0 = np.asarray(load.force, float)
    for a, b in load.edges:
        e = mesh.edge_index(a, b)
        seg = model.edge_segments[e]
        if not len(seg):
            raise ValueError(f"no model nodes along edge {a}-{b}")
        X = model.nodes[seg]                           # (k, 3, 3)
        dx = np.einsum("qa,kai->kqi", dL, X)
        J = np.linalg.norm(dx, axis=-1)
        q = np.broadcast_to(f0, dx.shape).copy()
        if load.conormal:
            q += load.conormal * _conormals(model, seg, dx / J[..., None])
        fe = np.einsum("qa,kq,q,kqi->kai", L, J, wg, q)
        np.add.at(F, seg, fe)


def _conormals(model, seg, t):
    """Unit outward conormals ``(k, 3, 3)`` at the Gauss points of boundary segments ``seg (k, 3)``."""
    if not isinstance(model, ShellMesh):
        raise ValueError("a conormal line load needs a shell model")
    el = model.elements
    out = np.empty_like(t)
    g = GAUSS3[0]
    for i, (s0, mid, s1) in enumerate(seg.tolist()):
        rows, cols = np.nonzero(el[:, 4:] == mid)
        k = rows[0]
        side = cols[0]                                  # mid-side node of side corner side -> side+1
        conn = el[k]
        forward = conn[side] == s0
        # natural coordinates along that side, Gauss points running s0 -> s1
        s = g if forward else -g
        xi, eta = {0: (s, -np.ones(3)), 1: (np.ones(3), s), 2: (-s, np.ones(3)), 3: (-np.ones(3), -s)}[side]
        _, dx, de = quad8_shape(xi, eta)
        Xe = model.nodes[conn]
        n = np.cross(dx @ Xe, de @ Xe)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        c = np.cross(t[i], n)
        inward = Xe.mean(axis=0) - model.nodes[mid]
        if np.dot(c.sum(axis=0), inward) > 0:
            c = -c
        out[i] = c / np.linalg.norm(c, axis=1, keepdims=True)
    return out
