"""Splitting a quad mesh along seam polylines into regions.

A *seam* is a polyline of mesh edges given as a vertex index path ``[v0, v1, ..., vk]`` (closed
when ``vk == v0``).  :func:`split_regions` checks every seam (each step is an interior mesh edge,
no edge is used twice, an open seam ends on the boundary, on another seam or at an irregular
vertex), cuts the face graph along the seam edges, and returns the regions: the connected pieces
of faces.  Every seam edge must have two different regions on its sides (a seam that does not
cut, a slit, is refused), and no region may keep an irregular vertex inside (a seam must run
through it: then it is a corner of each region that touches it).

Seam edges are grouped into *runs*: maximal chains of a seam that go straight through regular
(valence-4, interior) vertices that no other seam touches, between the same two regions.  On a
run the two sides' arcs coincide on every edge as soon as they coincide on one
(:mod:`cyclidic_cad.regions.build` explains why); that is what keeps the seam-matching
conditions few.

>>> from cyclidic_cad import primitives
>>> parse_seams("15,16,17;3,4")
((15, 16, 17), (3, 4))
>>> mesh = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))
>>> split = split_regions(mesh, [[15, 16, 17, 18, 19]])      # a whole curvature line
>>> split.n_regions, sorted(len(r.faces) for r in split.regions)
(2, [12, 12])
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..mesh import QuadMesh
from ..net import irregular_vertices

__all__ = ["SeamError", "Region", "RegionSplit", "split_regions", "parse_seams", "corner_conflicts"]


class SeamError(MeshError):
    """A seam that is not a polyline of interior mesh edges, ends inside the surface, does not
    cut the mesh apart, or leaves an irregular vertex inside a region."""


@dataclass(frozen=True)
class Region:
    """One region: ``faces (k,) int`` (indices into the input mesh, increasing) and ``mesh``, the
    sub-mesh of those faces on the input's vertex array (vertices of other regions are unused)."""

    index: int
    faces: np.ndarray
    mesh: QuadMesh

    def local(self, face: int) -> int:
        """Index in :attr:`mesh` of input face ``face`` (``ValueError`` if it is not in the region)."""
        i = int(np.searchsorted(self.faces, int(face)))
        if i >= len(self.faces) or self.faces[i] != int(face):
            raise ValueError(f"face {face} is not in region {self.index}")
        return i


@dataclass(frozen=True)
class RegionSplit:
    """The regions of a mesh cut along seams.

    Attributes
    ----------
    mesh: QuadMesh
        The input mesh.
    seams: tuple of tuple of int
        The seam vertex paths as given.
    labels: (m,) int
        Region of every face.
    regions: tuple of Region
        Ordered by their smallest face.
    edges: (s,) int
        Mesh edge index of every seam edge (in seam order).
    seam: (s,) int, step: (s,) int
        Which seam and which step of its path each seam edge is.
    faces, sides: (s, 2) int
        The face on each side of each seam edge (``mesh.edge_faces``: side 0 runs the edge from
        its lower to its higher vertex) and which side of that face the edge is.
    region_pair: (s, 2) int
        The regions of ``faces``.
    run: (s,) int
        The run each seam edge belongs to; ``run_first[r]`` is the run's first seam edge.
    """

    mesh: QuadMesh
    seams: tuple
    labels: np.ndarray
    regions: tuple
    edges: np.ndarray
    seam: np.ndarray
    step: np.ndarray
    faces: np.ndarray
    sides: np.ndarray
    region_pair: np.ndarray
    run: np.ndarray
    run_first: np.ndarray

    @property
    def n_regions(self) -> int:
        return len(self.regions)

    def vertex_pair(self, k: int) -> tuple[int, int]:
        """``(lo, hi)`` vertices of seam edge ``k``."""
        a, b = self.mesh.edges[self.edges[k]]
        return int(a), int(b)


def parse_seams(text: str) -> tuple:
    """``"v0,v1,...;w0,w1,..."`` → ``((v0, v1, ...), (w0, w1, ...))`` (``SeamError`` naming the
    piece that is not a list of integers)."""
    out = []
    for i, piece in enumerate(p for p in str(text).split(";") if p.strip()):
        try:
            out.append(tuple(int(x) for x in piece.split(",") if x.strip()))
        except ValueError:
            raise SeamError(f"seam {i} {piece.strip()!r} is not a comma-separated list of vertex indices",
                            parameter="seams") from None
    if not out:
        raise SeamError(f"no seam in {text!r}", parameter="seams")
    return tuple(out)


def split_regions(mesh: QuadMesh, seams) -> RegionSplit:
    """Cut ``mesh`` along ``seams`` (vertex index paths) into regions; see the module docstring
    for the rules (each violation raises :class:`SeamError` naming the seam, step, edge or
    vertex)."""
    if not isinstance(mesh, QuadMesh):
        raise TypeError("mesh must be a QuadMesh")
    paths = tuple(tuple(int(v) for v in s) for s in seams)
    if not paths:
        raise SeamError("no seams given", parameter="seams")
    n = mesh.n_vertices
    ef, es = mesh.edge_faces, mesh.edge_sides
    owner = np.full(mesh.n_edges, -1, dtype=np.int64)
    edges, seam_of, step_of = [], [], []
    for i, p in enumerate(paths):
        if len(p) < 2:
            raise SeamError(f"seam {i} has {len(p)} vertex: a seam needs at least two", parameter=f"seams[{i}]")
        for v in p:
            if not 0 <= v < n:
                raise SeamError(f"seam {i} refers to vertex {v} outside 0..{n - 1}", vertex=v if v >= 0 else None,
                                parameter=f"seams[{i}]")
        for j, (a, b) in enumerate(zip(p[:-1], p[1:])):
            try:
                e = mesh.edge_index(a, b)
            except MeshError:
                raise SeamError(f"seam {i}, step {j}: vertices {a} and {b} are not joined by a mesh edge",
                                edge=(a, b)) from None
            if np.any(ef[e] < 0):
                raise SeamError(f"seam {i}, step {j}: edge {a}-{b} is on the mesh boundary; a seam runs "
                                "between two faces", edge=(a, b))
            if owner[e] >= 0:
                raise SeamError(f"seam {i}, step {j}: edge {a}-{b} is already on seam {owner[e]}", edge=(a, b))
            owner[e] = i
            edges.append(e)
            seam_of.append(i)
            step_of.append(j)
    edges = np.array(edges, dtype=np.int64)
    seam_of = np.array(seam_of, dtype=np.int64)
    step_of = np.array(step_of, dtype=np.int64)
    # seam edges at each vertex
    count = np.bincount(mesh.edges[edges].reshape(-1), minlength=n)
    boundary = np.zeros(n, dtype=bool)
    boundary[mesh.boundary_vertices] = True
    irregular = np.zeros(n, dtype=bool)
    irregular[irregular_vertices(mesh)[0]] = True
    for i, p in enumerate(paths):
        if p[0] == p[-1] and len(p) > 2:
            continue                                   # closed seam
        for v in (p[0], p[-1]):
            if not (boundary[v] or irregular[v] or count[v] > 1):
                raise SeamError(f"seam {i} ends at interior vertex {v}, which is neither on the boundary, on "
                                "another seam nor irregular: a seam must cut through to one of them", vertex=v)
    # regions: faces joined across interior edges that are not seam edges
    labels = mesh.face_components(owner >= 0)
    n_regions = int(labels.max()) + 1
    faces = ef[edges]
    sides = es[edges]
    pair = labels[faces]
    same = np.nonzero(pair[:, 0] == pair[:, 1])[0]
    if same.size:
        k = int(same[0])
        a, b = mesh.edges[edges[k]]
        raise SeamError(f"seam {seam_of[k]}, step {step_of[k]}: edge {a}-{b} has region {pair[k, 0]} on both sides; "
                        "the seams do not cut the mesh apart there (a slit): continue the seam to the boundary or "
                        "another seam", edge=(a, b))
    regions = []
    for r in range(n_regions):
        fr = np.nonzero(labels == r)[0]
        sub = QuadMesh(mesh.vertices, mesh.faces[fr])
        bad, val = irregular_vertices(sub)
        if bad.size:
            raise SeamError(f"region {r} (faces {fr[:6].tolist()}{' ...' if len(fr) > 6 else ''}) keeps the "
                            f"irregular vertex {int(bad[0])} (valence {int(val[0])}) inside: run a seam through it",
                            vertex=int(bad[0]))
        regions.append(Region(r, fr, sub))
    run, run_first = _runs(mesh, paths, edges, seam_of, pair, count, boundary)
    for a in (labels, edges, seam_of, step_of, faces, sides, pair, run, run_first):
        a.setflags(write=False)
    return RegionSplit(mesh, paths, labels, tuple(regions), edges, seam_of, step_of, faces, sides, pair, run,
                       run_first)


def _runs(mesh, paths, edges, seam_of, pair, count, boundary):
    """Group consecutive seam edges into runs (see the module docstring)."""
    s = len(edges)
    run = np.full(s, -1, dtype=np.int64)
    valence = mesh.valence
    links = []                                          # (k, k+1) joined at a vertex
    for i, p in enumerate(paths):
        k = np.nonzero(seam_of == i)[0]
        closed = p[0] == p[-1] and len(p) > 2
        nxt = list(zip(k[:-1], k[1:], p[1:-1])) + ([(k[-1], k[0], p[0])] if closed else [])
        for a, b, v in nxt:
            ok = (valence[v] == 4 and not boundary[v] and count[v] == 2
                  and set(pair[a].tolist()) == set(pair[b].tolist()))
            # straight: the two edges share no face
            shared = set(mesh.edge_faces[edges[a]].tolist()) & set(mesh.edge_faces[edges[b]].tolist())
            if ok and not shared:
                links.append((a, b))
    # union-find over links
    parent = np.arange(s)

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in links:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(x) for x in range(s)])
    _, run = np.unique(roots, return_inverse=True)
    # first edge of each run: where no link comes in (a closed run: its smallest)
    incoming = np.zeros(s, dtype=bool)
    for a, b in links:
        incoming[b] = True
    nr = run.max() + 1
    run_first = np.full(nr, -1, dtype=np.int64)
    for k in range(s):
        if not incoming[k] and run_first[run[k]] < 0:
            run_first[run[k]] = k
    for r in range(nr):
        if run_first[r] < 0:
            run_first[r] = int(np.nonzero(run == r)[0][0])
    return run.astype(np.int64), run_first


def corner_conflicts(split: RegionSplit) -> list:
    """Interior vertices where exactly two seam edges meet and no frames can make the two sides'
    arcs meet: ``[(vertex, k0, k1), ...]`` with the two regions' face counts there.

    Inside a region the arcs at a vertex turn by a quarter turn from face to face, so a region
    with ``k`` faces at the vertex has its two seam arcs leave it at right angles (``k`` odd),
    opposite (``k = 2 mod 4``) or along the same direction (``k = 0 mod 4``).  Both regions must
    agree; a single seam through a vertex of odd valence never does (``1 + 2``, ``2 + 3``,
    ``1 + 4``): run a third seam through it.
    """
    mesh = split.mesh
    count = np.bincount(mesh.edges[split.edges].reshape(-1), minlength=mesh.n_vertices)
    boundary = np.zeros(mesh.n_vertices, dtype=bool)
    boundary[mesh.boundary_vertices] = True
    out = []
    for v in np.nonzero((count == 2) & ~boundary)[0].tolist():
        fs = np.nonzero(np.any(mesh.faces == v, axis=1))[0]
        labels, k = np.unique(split.labels[fs], return_counts=True)
        if len(labels) != 2:
            continue
        cls = [(int(x) % 2) if x % 2 else 2 + (int(x) % 4) // 2 for x in k]
        if cls[0] != cls[1]:
            out.append((int(v), int(k[0]), int(k[1])))
    return out
