"""Second-order quad shell meshes of a net's exact OCCT faces, made by gmsh.

The net's shell (:func:`cyclidic_cad.occ.build_shell`, one ``TopoDS_Face`` per patch sharing one
``TopoDS_Edge`` per mesh edge) is written as BREP and read by gmsh's own OpenCascade kernel, so
gmsh meshes the exact cyclide patches.  Every patch is a four-sided face: it is meshed as a
transfinite (structured) grid of 8-node quads whose node counts follow the element size on each
chain of opposite patch sides, so every mesh edge, and so every crease, is a line of element
edges: the creases stay sharp in the model.  Mid-side nodes lie on the exact surface.

gmsh is imported here only (``pip install gmsh``): the core (:mod:`cyclidic_cad.structure`)
takes the resulting :class:`~cyclidic_cad.structure.model.ShellMesh` and never imports gmsh.

>>> from cyclidic_cad import CyclidicNet, primitives
>>> from cyclidic_cad.occ.fem_mesh import shell_mesh
>>> net = CyclidicNet.natural(primitives.cylinder(radius=1, height=1, nu=2, nv=2, u_range=(0, 1)))
>>> m = shell_mesh(net, element_size=0.25)
>>> m.elements.shape[1], m.n_elements
(8, 16)
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
import threading
import time

import numpy as np

from ..atomic import writer_error
from ..errors import CyclidicInputError
from ..structure.model import ShellMesh

__all__ = ["shell_mesh", "build_model", "analyse", "MeshingError", "gmsh_available", "check_size", "ccx_memory"]

_LOCK = threading.Lock()  # gmsh keeps one global model per process


class MeshingError(CyclidicInputError):
    """gmsh could not mesh the net (the message names the face)."""


def gmsh_available() -> bool:
    try:
        import gmsh  # noqa: F401
    except Exception:  # pragma: no cover - depends on the machine
        return False
    return True


def _edge_classes(mesh):
    """Chains of opposite patch sides (sides 0/2 and 1/3 of every face): union-find over edges."""
    parent = np.arange(mesh.n_edges)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for fe in mesh.face_edges:
        for a, b in ((fe[0], fe[2]), (fe[1], fe[3])):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[ra] = rb
    return np.array([find(e) for e in range(mesh.n_edges)])


#: CalculiX's peak memory for a shell model of :data:`CCX_REFERENCE_ELEMENTS` 8-node shells (the
#: hangar template at element_size 0.6 m: 3.05 GB peak resident size; at 1 m, 8,640 elements:
#: 1.2 GB), and how it grows with the element count (between those two points as n**1.07; the
#: sparse solver's fill-in grows faster on larger meshes: 1.2 is taken, erring towards refusing)
CCX_REFERENCE_ELEMENTS, CCX_REFERENCE_BYTES, CCX_MEMORY_EXPONENT = 20736, 3.05e9, 1.2


def ccx_memory(n_elements: int) -> float:
    """About how many bytes CalculiX needs for a static shell model of ``n_elements`` 8-node shells."""
    return CCX_REFERENCE_BYTES * (max(int(n_elements), 1) / CCX_REFERENCE_ELEMENTS) ** CCX_MEMORY_EXPONENT


def _n_elements(mesh, n_el) -> int:
    fe = np.asarray(mesh.face_edges)
    return int((n_el[fe[:, 0]].astype(np.int64) * n_el[fe[:, 1]]).sum())


def check_size(mesh, n_el, h: float, memory: float | None = None) -> int:
    """The pre-flight of a shell mesh: the element count that ``n_el`` elements per mesh edge give
    (known before gmsh meshes anything), refused with :class:`MeshingError` when CalculiX would need
    more than :data:`cyclidic_cad.structure.solve.MEMORY_SHARE` of ``memory`` (default: this
    machine's) for it — naming the count, the memory and the smallest element size that fits."""
    from ..structure.solve import MEMORY_SHARE, machine_memory
    n = _n_elements(mesh, n_el)
    memory = machine_memory() if memory is None else memory
    if memory is None:
        return n
    limit = MEMORY_SHARE * memory
    need = ccx_memory(n)
    if need > limit:
        fits = CCX_REFERENCE_ELEMENTS * (limit / CCX_REFERENCE_BYTES) ** (1 / CCX_MEMORY_EXPONENT)
        h_min = h * math.sqrt(n / fits)
        raise MeshingError(f"element_size {h:g} m makes {n:,} shell elements, for which CalculiX would need about "
                           f"{need / 1e9:,.3g} GB ({memory / 1e9:.3g} GB in this machine): use an element_size of at "
                           f"least {h_min:.3g} m", parameter="element_size")
    return n


def shell_mesh(net, element_size: float, shape=None, verbose: bool = False) -> ShellMesh:
    """Mesh ``net``'s exact faces with 8-node quads of size about ``element_size``.

    ``shape``: an already built :class:`~cyclidic_cad.occ.shells.NetShape` (default: built
    here).  Each chain of opposite patch sides gets ``ceil(longest arc / element_size)``
    elements.  Returns a :class:`ShellMesh` whose elements face the net's normals.
    """
    if not (isinstance(element_size, (int, float)) and math.isfinite(element_size) and element_size > 0):
        raise CyclidicInputError(f"element_size must be a positive number, got {element_size!r}",
                                 parameter="element_size")
    try:
        import gmsh
    except ImportError as exc:  # pragma: no cover - depends on the machine
        raise ImportError("meshing a shell needs gmsh: pip install gmsh (the 'structure' extra)") from exc
    from OCP.BRepTools import BRepTools
    from .shells import build_shell

    T = {}
    t0 = time.perf_counter()
    mesh = net.mesh
    res = shape if shape is not None else build_shell(net, solid=False)
    T["shell"] = time.perf_counter() - t0
    with _LOCK:
        init = False
        try:
            tmp = tempfile.mkdtemp(prefix="cyclidic_gmsh_")
            try:
                path = os.path.join(tmp, "net.brep")
                if not BRepTools.Write_s(res.shell, path):
                    raise writer_error(path, "OCCT")
                gmsh.initialize(readConfigFiles=False, interruptible=False)
                init = True
                gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
                gmsh.option.setNumber("General.NumThreads", 1)
                gmsh.model.add("net")
                t1 = time.perf_counter()
                gmsh.model.occ.importShapes(path, highestDimOnly=False)
                gmsh.model.occ.synchronize()
                T["import"] = time.perf_counter() - t1
            finally:  # gmsh holds the shape now: nothing of the run stays on disk while it meshes
                shutil.rmtree(tmp, ignore_errors=True)
            t1 = time.perf_counter()
            out = _mesh_in_gmsh(gmsh, net, element_size, T)
            T["mesh"] = time.perf_counter() - t1
        finally:
            if init:
                gmsh.finalize()
    out.timings = T
    return out


def _match_points(gmsh, mesh):
    """gmsh point tag -> net vertex, nearest vertex (and every vertex matched exactly once)."""
    from scipy.spatial import cKDTree
    used = np.unique(mesh.faces)
    tree = cKDTree(mesh.vertices[used])
    tags, pts = [], []
    for dim, tag in gmsh.model.getEntities(0):
        tags.append(tag)
        pts.append(gmsh.model.getValue(0, tag, []))
    d, i = tree.query(np.array(pts))
    vert = used[i]
    if len(set(vert.tolist())) != len(tags) or len(tags) != len(used):
        raise MeshingError(f"gmsh read {len(tags)} points for the net's {len(used)} vertices: the BREP topology "
                           "was not kept")
    return dict(zip(tags, vert.tolist()))


def _mesh_in_gmsh(gmsh, net, h, T):
    mesh = net.mesh
    pv = _match_points(gmsh, mesh)
    vp = {v: t for t, v in pv.items()}
    # curves -> net edges through their end points
    curve_edge = {}
    curve_dir = {}
    for _, c in gmsh.model.getEntities(1):
        b = gmsh.model.getBoundary([(1, c)], oriented=True, combined=False)
        a0, a1 = pv[abs(b[0][1])], pv[abs(b[1][1])]
        try:
            e = mesh.edge_index(a0, a1)
        except Exception:
            raise MeshingError(f"gmsh curve {c} joins vertices {a0} and {a1}, which no mesh edge joins",
                               edge=(a0, a1)) from None
        if e in curve_edge.values():
            # two net edges between the same vertices (a closed ring of 2 faces): not supported here
            raise MeshingError(f"mesh edge {a0}-{a1} is met twice by gmsh", edge=(a0, a1))
        curve_edge[c] = e
        curve_dir[c] = a0 < a1
    if len(curve_edge) != mesh.n_edges:
        raise MeshingError(f"gmsh read {len(curve_edge)} curves for the net's {mesh.n_edges} edges")
    edge_curve = {e: c for c, e in curve_edge.items()}
    # node counts per chain of opposite sides
    cls = _edge_classes(mesh)
    length = np.zeros(mesh.n_edges)
    for c, e in curve_edge.items():
        lo, hi = gmsh.model.getParametrizationBounds(1, c)
        t = np.linspace(lo[0], hi[0], 17)
        x = np.reshape(gmsh.model.getValue(1, c, t.tolist()), (-1, 3))
        length[e] = np.linalg.norm(np.diff(x, axis=0), axis=1).sum()
    n_el = np.ones(mesh.n_edges, int)
    for k in np.unique(cls):
        sel = cls == k
        n_el[sel] = max(1, int(math.ceil(length[sel].max() / h - 1e-9)))
    check_size(mesh, n_el, h)
    for c, e in curve_edge.items():
        gmsh.model.mesh.setTransfiniteCurve(c, int(n_el[e]) + 1)
    # surfaces -> net faces through their boundary curves
    surf_face = {}
    face_of_edges = {tuple(sorted(fe)): f for f, fe in enumerate(mesh.face_edges.tolist())}
    for _, s in gmsh.model.getEntities(2):
        b = gmsh.model.getBoundary([(2, s)], oriented=False, combined=False)
        key = tuple(sorted(curve_edge[abs(t)] for _, t in b))
        f = face_of_edges.get(key)
        if f is None:
            raise MeshingError(f"gmsh surface {s} is bounded by curves that bound no net face")
        surf_face[s] = f
        corners = [vp[int(v)] for v in mesh.faces[f]]
        gmsh.model.mesh.setTransfiniteSurface(s, "Left", corners)
        gmsh.model.mesh.setRecombine(2, s)
    gmsh.option.setNumber("Mesh.ElementOrder", 2)
    gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1)
    try:
        gmsh.model.mesh.generate(2)
    except Exception as exc:
        why = str(exc).strip() or "gmsh stopped without saying why (out of memory?)"
        raise MeshingError(f"gmsh could not mesh the net into {_n_elements(mesh, n_el):,} elements: {why}",
                           parameter="element_size") from None
    tags, coords, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(tags)
    tags = tags[order]
    nodes = coords.reshape(-1, 3)[order]
    index = np.full(int(tags.max()) + 1, -1, int)
    index[tags] = np.arange(len(tags))
    elements, eface = [], []
    for s, f in surf_face.items():
        types, _, enodes = gmsh.model.mesh.getElements(2, s)
        for ty, en in zip(types, enodes):
            if ty != 16:  # 8-node quad
                raise MeshingError(f"gmsh made elements of type {ty} on net face {f} (8-node quads expected)", face=f)
            conn = index[np.asarray(en, np.int64).reshape(-1, 8)]
            elements.append(conn)
            eface.append(np.full(len(conn), f))
    elements = np.concatenate(elements)
    eface = np.concatenate(eface)
    # drop nodes used by no element (gmsh keeps none, but be sure), renumber
    used = np.unique(elements)
    remap = np.full(len(nodes), -1, int)
    remap[used] = np.arange(len(used))
    nodes = nodes[used]
    elements = remap[elements]
    # vertex nodes
    vertex_nodes = np.full(mesh.n_vertices, -1, int)
    for t, v in pv.items():
        nt, _, _ = gmsh.model.mesh.getNodes(0, t)
        vertex_nodes[v] = remap[index[int(nt[0])]]
    # edge segments: gmsh line3 elements on each curve, ordered from the lower vertex
    segments = [None] * mesh.n_edges
    for e in range(mesh.n_edges):
        c = edge_curve[e]
        types, _, enodes = gmsh.model.mesh.getElements(1, c)
        seg = remap[index[np.asarray(enodes[0], np.int64).reshape(-1, 3)]]  # (start, end, middle)
        seg = seg[:, [0, 2, 1]]
        lo = vertex_nodes[mesh.edges[e, 0]]
        segments[e] = _chain(seg, lo, e)
    # orient elements along the net's normals
    elements = _orient(net, nodes, elements, eface)
    return ShellMesh(nodes, elements, eface, vertex_nodes, segments)


def _chain(seg, start, e):
    """Order 3-node segments into a chain from node ``start``."""
    out = []
    left = {i: s for i, s in enumerate(seg.tolist())}
    cur = start
    while left:
        for i, s in list(left.items()):
            if s[0] == cur:
                out.append(s)
                cur = s[2]
                del left[i]
                break
            if s[2] == cur:
                out.append(s[::-1])
                cur = s[0]
                del left[i]
                break
        else:
            raise MeshingError(f"the element edges along mesh edge {e} do not form a chain")
    return np.array(out, int).reshape(-1, 3)


def _orient(net, nodes, elements, eface):
    """Flip elements whose normal (at the centre) points against the net's normal there."""
    from ..structure.model import quad8_shape
    N, dx, de = quad8_shape([0.0], [0.0])
    X = nodes[elements]
    c = np.einsum("a,mai->mi", N[0], X)
    n = np.cross(np.einsum("a,mai->mi", dx[0], X), np.einsum("a,mai->mi", de[0], X))
    # the net's normal nearest the element centre, from a sampled grid on its patch
    t = np.linspace(0, 1, 9)
    m = net.mesh.n_faces
    P = np.asarray(net.patches.evaluate(t, t)).reshape(m, -1, 3)
    Nn = np.asarray(net.patches.normals(t, t)).reshape(m, -1, 3)
    sign = _net_normal_sign(net)
    d2 = ((P[eface] - c[:, None, :]) ** 2).sum(-1)
    j = np.argmin(d2, axis=1)
    ref = Nn[eface, j] * sign[eface, None]
    flip = (n * ref).sum(-1) < 0
    out = elements.copy()
    # reverse the corner order 0,1,2,3 -> 0,3,2,1 (mid-sides 4,5,6,7 -> 7,6,5,4)
    out[flip] = elements[flip][:, [0, 3, 2, 1, 7, 6, 5, 4]]
    return out


def _net_normal_sign(net):
    """+1 where the patch normal ``Pu x Pv`` agrees with the net's corner normal, else -1: ``(m,)``."""
    Nc = np.asarray(net.patches.normals([0.0], [0.0])).reshape(net.mesh.n_faces, 3)
    return np.where((Nc * net.corner_normals[:, 0]).sum(-1) >= 0, 1.0, -1.0)


def build_model(net, spec, shape=None):
    """The finite-element model ``spec.model`` asks for: a :class:`ShellMesh` (gmsh on the exact
    faces, ``spec.element_size``) or a :class:`~cyclidic_cad.structure.model.BeamModel` (the
    fabrication layout's beams and members, ``spec.section``)."""
    spec = spec.resolved(net.mesh)
    spec.check(net.mesh)
    if spec.model == "gridshell":
        from ..structure.gridshell import gridshell_model
        return gridshell_model(net, spec)
    return shell_mesh(net, spec.element_size, shape=shape)


def analyse(net, spec, ccx: str | None = None, threads: int = 1, keep: str | None = None, shape=None):
    """Build the model of ``net`` and solve it with CalculiX: a
    :class:`~cyclidic_cad.structure.solve.StructureResult`.

    >>> # from cyclidic_cad.structure import AnalysisSpec, Material, Gravity, Support
    >>> # res = analyse(net, AnalysisSpec(Material(3e10, 0.2, 2500), thickness=0.08, element_size=0.5,
    >>> #               loads=[Gravity()], supports=[Support.fixing(["ux", "uy", "uz"], edges=[(0, 1)])]))
    """
    from ..structure.solve import solve
    t0 = time.perf_counter()
    model = build_model(net, spec, shape=shape)
    t_model = time.perf_counter() - t0
    res = solve(model, spec, net.mesh, ccx=ccx, threads=threads, keep=keep)
    res.timings = {"model": t_model, **res.timings}
    return res
