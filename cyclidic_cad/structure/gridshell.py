"""Gridshell model of a net's fabrication layout: beams and curved members as 3-node beam elements.

* Straight beams on the panel edges inside the patches: one ``B32R`` element each, rectangular
  section ``height x width``, the height along the beam's torsion-free central plane (the plane
  through the edge and both node axes, :attr:`PanelLayout.edge_axes`).
* Curved members on the patch boundary arcs (the net's edges): each arc between two panel
  vertices is a chain of ``member_elements`` elements with nodes on the exact circle; their height
  follows the surface normal, which turns about the circle's axis along a curvature line.
* Panels carry load only: pressure and area loads go to the panel corners.

Pure numpy (the layout comes from :func:`cyclidic_cad.fabrication.panel_layout`).

A cylinder net of 2 x 1 patches with one panel per patch has no straight beams: its 7 edges are
curved (or straight) members of 4 elements each, with a node at every net vertex:

>>> from cyclidic_cad import CyclidicNet, primitives
>>> from cyclidic_cad.structure import AnalysisSpec
>>> net = CyclidicNet.natural(primitives.cylinder(radius=3, height=2, nu=2, nv=1, u_range=(0, 1.0)))
>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "section": {"height": 0.1, "width": 0.05, "panel_counts": 1}, "loads": [{"type": "gravity"}],
...     "supports": [{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}]})
>>> model = gridshell_model(net, spec)
>>> net.mesh.n_edges, model.n_elements, sorted(set(model.element_kind.tolist())), bool((model.vertex_nodes >= 0).all())
(7, 28, [1], True)
"""
from __future__ import annotations

import time

import numpy as np

from ..fabrication import panel_layout
from .model import BeamModel
from .spec import AnalysisSpec, StructureInputError

__all__ = ["gridshell_model"]


def _circle(a, m, b):
    """Centre, unit axis and radius of the circle through ``a, m, b (3,)``; ``None`` when they are collinear."""
    u, v = m - a, b - a
    w = np.cross(u, v)
    ww = float(w @ w)
    if ww <= (1e-12 * (u @ u) * (v @ v)):
        return None
    c = a + (np.cross(w, u) * (v @ v) + np.cross(v, w) * (u @ u)) / (2 * ww)
    return c, w / np.sqrt(ww), float(np.linalg.norm(a - c))


def _rotate(x, axis, ang):
    """Rotate vectors ``x (k, 3)`` about unit ``axis`` by angles ``ang (k,)`` (Rodrigues)."""
    c, s = np.cos(ang)[:, None], np.sin(ang)[:, None]
    return x * c + np.cross(axis, x) * s + axis * (x @ axis)[:, None] * (1 - c)


def _side_middle(net, e):
    """A point of net edge ``e``'s arc (the middle of its primary face's side)."""
    mesh = net.mesh
    f, k = mesh.edge_faces[e, 0], mesh.edge_sides[e, 0]
    if f < 0:
        f, k = mesh.edge_faces[e, 1], mesh.edge_sides[e, 1]
    t, s = {0: (0.5, 0.0), 1: (1.0, 0.5), 2: (0.5, 1.0), 3: (0.0, 0.5)}[int(k)]
    return net.patches.evaluate([t], [s], faces=[f])[0, 0, 0]


def gridshell_model(net, spec: AnalysisSpec, layout=None) -> BeamModel:
    """The beam model of ``net``'s panel layout (``spec.section``: dimensions, panel counts)."""
    from scipy.spatial import cKDTree
    t0 = time.perf_counter()
    sec = spec.section
    lay = layout if layout is not None else panel_layout(net, counts=max(1, sec.panel_counts))
    pm = lay.mesh
    P = pm.vertices
    E = pm.edges
    ne = lay.edge_net_edge
    mh = sec.member_height or sec.height
    mw = sec.member_width or sec.width
    nodes = [P]
    n_next = len(P)
    elements, section, normal, kind = [], [], [], []
    # element chains along every net edge, keyed by net edge
    per_edge: dict = {}
    axes = lay.edge_axes                                  # (E, 2, 3)
    circles = {}
    for k, (a, b) in enumerate(E.tolist()):
        e = int(ne[k])
        on_net = e >= 0
        if not on_net and sec.beams == "none":
            continue
        if on_net and sec.members:
            if e not in circles:
                va, vb = net.mesh.edges[e]
                circles[e] = _circle(net.mesh.vertices[va], _side_middle(net, e), net.mesh.vertices[vb])
            circ = circles[e]
            n_el = max(1, int(sec.member_elements))
            s = np.linspace(0.0, 1.0, 2 * n_el + 1)
            if circ is None:
                pts = P[a][None, :] + s[:, None] * (P[b] - P[a])[None, :]
                nrm = (1 - s)[:, None] * axes[k, 0] + s[:, None] * axes[k, 1]
            else:
                c, ax, r = circ
                ra, rb = P[a] - c, P[b] - c
                ang = np.arctan2(np.cross(ra, rb) @ ax, ra @ rb)
                pts = c + _rotate(np.repeat(ra[None, :], len(s), 0), ax, s * ang)
                nrm = _rotate(np.repeat(axes[k, 0][None, :], len(s), 0), ax, s * ang)
            ids = np.concatenate([[a], n_next + np.arange(len(s) - 2), [b]])
            nodes.append(pts[1:-1])
            n_next += len(s) - 2
            for j in range(n_el):
                tri = ids[2 * j:2 * j + 3]
                elements.append(tri)
                kind.append(1)
                section.append((mh, mw))
                normal.append(nrm[2 * j + 1])
            per_edge.setdefault(e, []).append(np.array([ids[2 * j:2 * j + 3] for j in range(n_el)]))
        else:
            mid = 0.5 * (P[a] + P[b])
            nodes.append(mid[None, :])
            tri = np.array([a, n_next, b])
            n_next += 1
            elements.append(tri)
            kind.append(0)
            section.append((sec.height, sec.width))
            normal.append(axes[k].mean(axis=0))
            if on_net:
                per_edge.setdefault(e, []).append(tri[None, :])
    if not elements:
        raise StructureInputError("the gridshell has no beams and no members (section.beams = 'none' and "
                                  "section.members = false)", parameter="section")
    X = np.concatenate(nodes)
    el = np.array(elements, int)
    nrm = np.array(normal, float)
    t = X[el[:, 2]] - X[el[:, 0]]
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    nrm -= (nrm * t).sum(1, keepdims=True) * t            # in the central plane, across the beam
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    # net vertices -> panel vertices (the layout keeps the net's vertices as panel corners)
    used = np.unique(net.mesh.faces)
    d, idx = cKDTree(P).query(net.mesh.vertices[used])
    vertex_nodes = np.full(net.mesh.n_vertices, -1, int)
    vertex_nodes[used] = idx
    segments = []
    for e in range(net.mesh.n_edges):
        parts = per_edge.get(e)
        if not parts:
            segments.append(np.zeros((0, 3), int))
            continue
        segs = np.concatenate(parts)
        segments.append(_chain(segs, int(vertex_nodes[net.mesh.edges[e, 0]])))
    model = BeamModel(X, el, np.array(section, float), nrm, np.array(kind, int), vertex_nodes, segments,
                      pm.faces.copy())
    model.timings = {"layout": time.perf_counter() - t0}
    return model


def _chain(seg, start):
    out, left, cur = [], list(map(list, seg)), start
    while left:
        for i, s in enumerate(left):
            if s[0] == cur or s[2] == cur:
                s = s if s[0] == cur else s[::-1]
                out.append(s)
                cur = s[2]
                del left[i]
                break
        else:
            break
    return np.array(out, int).reshape(-1, 3)
