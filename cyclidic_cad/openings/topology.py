"""n-sided openings: remove the faces around irregular vertices, keep the loop around the hole.

A curvature-line net has 90° corners, so every interior vertex of a cyclidic net has valence 4.
Around an irregular vertex (valence 3, 5, ...) the faces of its star are removed: what is left
is a mesh with an *opening* whose boundary is a closed loop of mesh edges (for the star of a
valence-``n`` vertex: ``2n`` edges, an ``n``-gon whose sides are two edges each).  Stars that
touch (adjacent irregular vertices) merge into one opening.

Each :class:`Opening` records

* ``loop: (L,) int`` — the loop's vertices, in the direction of the removed faces' orientation
  (so the remaining faces run each loop edge the other way),
* ``ring_faces: (K,) int`` and ``ring_sides: (K,) int`` — the closed chain of remaining faces
  around the opening: face ``ring_faces[j]`` is crossed by its side ``ring_sides[j]`` to reach
  ``ring_faces[j + 1]`` (cyclically); the frame of the net is carried around the opening along
  this chain (:mod:`cyclidic_cad.openings.holonomy`),
* ``corners: (n,) int`` — the loop vertices where the loop turns (the ``n`` corners of the
  ``n``-gon): at those the two loop edges are sides of one removed face.

>>> from cyclidic_cad.openings.testmeshes import cube_sphere_dome
>>> mesh = cube_sphere_dome(4)
>>> res = make_openings(mesh)
>>> [(o.valence, len(o.loop), len(o.corners)) for o in res.openings]
[(3, 6, 3), (3, 6, 3), (3, 6, 3), (3, 6, 3)]
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import CyclidicInputError, MeshError
from ..mesh import QuadMesh
from ..net import irregular_vertices

__all__ = ["Opening", "OpeningSet", "OpeningError", "make_openings", "irregular_advice"]


class OpeningError(MeshError):
    """An opening that cannot be made: a star touching the mesh boundary, a removed region whose
    boundary is not one simple loop, or a vertex that is not interior."""


@dataclass(frozen=True)
class Opening:
    """One n-sided opening (see the module docstring).

    Attributes
    ----------
    centres: (c,) int
        The irregular vertices whose stars were removed to make it.
    valence: int
        Valence of the (first) centre in the input mesh.
    removed_faces: (r,) int
        Indices, in the *input* mesh, of the faces removed.
    loop: (L,) int
        Vertex indices of the closed boundary loop (indices are those of the input mesh: the
        vertices are not renumbered).
    corners: (n,) int
        The loop vertices where the loop turns (the n-gon's corners), in loop order.
    ring_faces: (K,) int
        Closed chain of faces of the *opened* mesh around the opening.
    ring_sides: (K,) int
        Side of ``ring_faces[j]`` crossed to reach ``ring_faces[(j + 1) % K]``.
    """

    centres: np.ndarray
    valence: int
    removed_faces: np.ndarray
    loop: np.ndarray
    corners: np.ndarray
    ring_faces: np.ndarray
    ring_sides: np.ndarray

    @property
    def n_sides(self) -> int:
        return int(len(self.corners))


@dataclass
class OpeningSet:
    """The opened mesh and its openings.

    Attributes
    ----------
    mesh: QuadMesh
        The input mesh without the removed faces (same vertex array: the removed centres become
        unused vertices, which every part of the library ignores).
    openings: list[Opening]
    face_map: (m',) int
        For each face of ``mesh``, its index in the input mesh.
    """

    mesh: QuadMesh
    openings: list
    face_map: np.ndarray
    input_mesh: QuadMesh = field(repr=False, default=None)


def _vertex_list(mesh, vertices):
    if vertices is None:
        bad, _ = irregular_vertices(mesh)
        return bad
    v = np.asarray(vertices).reshape(-1)
    if v.size and not np.issubdtype(v.dtype, np.integer):
        raise OpeningError("opening vertices must be vertex indices", parameter="vertices")
    out = v[(v < 0) | (v >= mesh.n_vertices)]
    if out.size:
        raise OpeningError(f"vertex {int(out[0])} is not a vertex of the mesh (0..{mesh.n_vertices - 1})",
                           vertex=int(out[0]))
    bnd = np.intersect1d(v, mesh.boundary_vertices)
    if bnd.size:
        raise OpeningError(f"vertex {int(bnd[0])} is on the mesh boundary: an opening needs an interior vertex",
                           vertex=int(bnd[0]))
    return np.unique(v)


def make_openings(mesh: QuadMesh, vertices=None) -> OpeningSet:
    """Remove the star of every irregular interior vertex (or of the given ``vertices: (k,) int``)
    and describe the openings left behind.

    Raises :class:`OpeningError` (naming the vertex) when a star reaches the mesh boundary, when
    merged stars enclose something other than a disk, or when a loop vertex is on the boundary.
    """
    centres = _vertex_list(mesh, vertices)
    if not len(centres):
        return OpeningSet(mesh, [], np.arange(mesh.n_faces), mesh)
    faces = mesh.faces
    remove = np.isin(faces, centres).any(axis=1)
    rem_ids = np.nonzero(remove)[0]
    # connected components of the removed region (through shared edges)
    ef = mesh.edge_faces
    inner = mesh.interior_edges
    both = remove[ef[inner, 0]] & remove[ef[inner, 1]]
    a, b = ef[inner[both], 0], ef[inner[both], 1]
    m = mesh.n_faces
    g = coo_matrix((np.ones(2 * len(a)), (np.r_[a, b], np.r_[b, a])), shape=(m, m)).tocsr()
    _, lab = connected_components(g, directed=False)
    keep = np.nonzero(~remove)[0]
    if not len(keep):
        raise OpeningError("removing the stars of the irregular vertices leaves no face", vertex=int(centres[0]))
    new_index = np.full(m, -1, dtype=np.int64)
    new_index[keep] = np.arange(len(keep))
    opened = QuadMesh(mesh.vertices, faces[keep])
    valence = mesh.valence
    openings = []
    for comp in np.unique(lab[rem_ids]):
        fs = rem_ids[lab[rem_ids] == comp]
        cs = centres[np.isin(centres, faces[fs].reshape(-1))]
        # directed boundary half-edges of the removed region, in the removed faces' orientation
        nxt = {}
        for f in fs:
            for k in range(4):
                e = mesh.face_edges[f, k]
                other = ef[e, 1] if ef[e, 0] == f else ef[e, 0]
                if other >= 0 and remove[other]:
                    continue
                if other < 0:
                    raise OpeningError(
                        f"the faces around vertex {int(cs[0])} reach the mesh boundary (edge "
                        f"{int(faces[f, k])}-{int(faces[f, (k + 1) % 4])}): make the opening further inside, or use "
                        "regions", vertex=int(cs[0]))
                s, t = int(faces[f, k]), int(faces[f, (k + 1) % 4])
                if s in nxt:
                    raise OpeningError(f"the opening around vertex {int(cs[0])} pinches at vertex {s}: its boundary "
                                       "is not one simple loop", vertex=s)
                nxt[s] = (t, int(f))
        start = min(nxt)
        loop, owner = [start], [nxt[start][1]]
        while True:
            t = nxt[loop[-1]][0]
            if t == start:
                break
            if t in loop or t not in nxt:
                raise OpeningError(f"the opening around vertex {int(cs[0])} has a boundary that is not one simple "
                                   f"loop (at vertex {t})", vertex=t)
            loop.append(t)
            owner.append(nxt[t][1])
        if len(loop) != len(nxt):
            raise OpeningError(f"the faces removed around vertex {int(cs[0])} enclose more than a disk (their boundary "
                               "has several loops)", vertex=int(cs[0]))
        loop = np.array(loop, dtype=np.int64)
        # corners: both loop edges at the vertex belong to one removed face
        L = len(loop)
        own = np.array(owner)
        corners = loop[[i for i in range(L) if own[i] == own[i - 1]]]
        bset = set(opened.boundary_vertices.tolist())
        ring_f, ring_s = _ring_chain(opened, loop, bset, cs)
        openings.append(Opening(centres=cs, valence=int(valence[cs[0]]), removed_faces=np.sort(fs), loop=loop,
                                corners=corners, ring_faces=ring_f, ring_sides=ring_s))
    return OpeningSet(opened, openings, keep, mesh)


def _face_with_edge(mesh, a, b):
    e = mesh.edge_index(a, b)
    f = mesh.edge_faces[e]
    f = f[f >= 0]
    if len(f) != 1:
        raise OpeningError(f"edge {a}-{b} of an opening's loop is not a boundary edge of the opened mesh", edge=(a, b))
    return int(f[0])


def _ring_chain(mesh: QuadMesh, loop, boundary, centres):
    """Closed chain of faces around the loop: at each loop vertex, the fan of faces from the face
    on the incoming loop edge to the face on the outgoing one."""
    L = len(loop)
    fe, ef, adj, faces = mesh.face_edges, mesh.edge_faces, mesh.face_adjacency, mesh.faces
    chain_f, chain_s = [], []
    for i in range(L):
        w, wp, wn = int(loop[i]), int(loop[i - 1]), int(loop[(i + 1) % L])
        f = _face_with_edge(mesh, wp, w)
        target = _face_with_edge(mesh, w, wn)
        came = mesh.edge_index(wp, w)
        steps = 0
        while f != target:
            k = int(np.nonzero(faces[f] == w)[0][0])
            sides = [k, (k - 1) % 4]            # the two sides of f at w
            s = sides[0] if fe[f, sides[0]] != came else sides[1]
            g = int(adj[f, s])
            if g < 0:
                raise OpeningError(f"loop vertex {w} of the opening around vertex {int(centres[0])} is on the mesh "
                                   "boundary: make the opening further inside", vertex=w)
            chain_f.append(f)
            chain_s.append(s)
            came = int(fe[f, s])
            f = g
            steps += 1
            if steps > 64:
                raise OpeningError(f"the faces around loop vertex {w} do not form a fan", vertex=w)
    if not chain_f:
        raise OpeningError(f"the opening around vertex {int(centres[0])} has no ring of faces", vertex=int(centres[0]))
    return np.array(chain_f, dtype=np.int64), np.array(chain_s, dtype=np.int64)


def irregular_advice(mesh: QuadMesh, vertices) -> str:
    """Which option applies to the irregular interior ``vertices: (k,) int`` of ``mesh``: one
    sentence for error messages (openings when every star stays inside the mesh, otherwise the
    vertex whose star reaches the boundary; principal remeshing always)."""
    try:
        ops = make_openings(mesh, vertices)
        sides = sorted({o.n_sides for o in ops.openings})
        return (f"options: openings (cyclidic_cad.openings.build_openings(mesh): {len(ops.openings)} openings with "
                f"{'/'.join(map(str, sides))} sides, the frame closed around each, caps) or principal remeshing "
                "(cyclidic_cad.remesh) for a layout without irregular vertices")
    except CyclidicInputError as err:
        return (f"options: openings do not apply as they stand ({err}); "
                "use principal remeshing (cyclidic_cad.remesh) for a layout without irregular vertices")
