"""The panel layout's vectorised assembly and strip walks (issue 17) give the same layout, value
for value, as the face-by-face loops they replaced (kept below, verbatim, as the reference)."""
import math

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.fabrication import layout as L
from cyclidic_cad.fabrication.layout import (PanelLayoutError, QuadMesh, _dir_params, _evaluate, _side_params,
                                             arc_angle_parameters)
from cyclidic_cad.tolerance import DEFAULT_TOLERANCE

from .nets import nets


# ------------------------------------------------- the previous implementation (reference)
def _propagate_loop(net, strip_of_edge, counts, tol):
    """Per-face iso-line parameters ``U[f], V[f]`` carried along every strip."""
    mesh = net.mesh
    ps = net.patches
    fe, adj = mesh.face_edges, mesh.face_adjacency
    m = mesh.n_faces
    ef, es = mesh.edge_faces, mesh.edge_sides
    ew = ps.edge_weights()
    P = [[None, None] for _ in range(m)]
    ns = len(counts)
    worst = 0.0
    # faces (and direction) of every strip
    members = [[] for _ in range(ns)]
    for f in range(m):
        for d in (0, 1):
            members[strip_of_edge[fe[f, d]]].append((f, d))
    for s in range(ns):
        mem = members[s]
        if not mem:
            continue
        n = int(counts[s])
        # order the strip: walk from an end (a face with a boundary side) if there is one
        start, leave = mem[0], mem[0][1] + 2
        for f, d in mem:
            if adj[f, d] < 0:
                start, leave = (f, d), d + 2
                break
            if adj[f, d + 2] < 0:
                start, leave = (f, d), d
                break
        chain, seen = [start], {start}
        while True:
            f, d = chain[-1]
            e = fe[f, leave]
            own = ef[e, 0] == f and es[e, 0] == leave
            g, gs = (ef[e, 1], es[e, 1]) if own else (ef[e, 0], es[e, 0])
            if g < 0 or (int(g), int(gs % 2)) in seen:
                break
            chain.append((int(g), int(gs % 2)))
            seen.add(chain[-1])
            leave = int((gs + 2) % 4)
        if len(seen) != len(mem):
            raise PanelLayoutError(f"strip {s} is not a simple chain of faces (it branches); the mesh is not a "
                                   "quad grid along it", face=mem[0][0])
        # reference: the longest boundary arc across the strip (where the panels are largest),
        # cut into equal arc angles; everything else follows from it
        quads = mesh.quads
        best, fr, dr, sr = -1.0, None, None, None
        for f, d in chain:
            for side in (d, d + 2):
                L = float(np.linalg.norm(quads[f, (side + 1) % 4] - quads[f, side]))
                if L > best * (1 + 1e-12):
                    best, fr, dr, sr = L, f, d, side
        P[fr][dr] = _dir_params(arc_angle_parameters(ew[fr, sr], n), sr)
        # carry both ways
        for direction in (dr, dr + 2):
            f, d, side = fr, dr, direction
            while True:
                e = fe[f, side]
                if ef[e, 0] == f and es[e, 0] == side:
                    g, gs = ef[e, 1], es[e, 1]
                else:
                    g, gs = ef[e, 0], es[e, 0]
                if g < 0:
                    break
                t = _side_params(P[f][d], side)
                rho = ps.shared_edge_ratio([f], [side], [g], [gs])[0]
                tau = t / (t + rho * (1.0 - t))
                tau[0], tau[-1] = 0.0, 1.0
                tg = (1.0 - tau)[::-1]
                gd = int(gs % 2)
                new = _dir_params(tg, gs)
                if P[g][gd] is not None:
                    err = float(np.abs(new - P[g][gd]).max())
                    worst = max(worst, err)
                    if err > tol.circularity:
                        faces = sorted({ff for ff, _ in mem})
                        raise PanelLayoutError(
                            f"strip {s} (faces {faces[:12]}{' ...' if len(faces) > 12 else ''}) closes on itself, but "
                            f"its curvature-line parameters do not come back (mismatch {err:.3g} at face {g}): no "
                            "watertight curvature-line layout with more than one panel across this strip exists; "
                            "use count 1 for it", face=int(g))
                    break
                P[g][gd] = new
                f, d, side = int(g), gd, int((gs + 2) % 4)
    return P, worst


def _assemble_loop(net, strip_of_edge, counts, P, tol):
    mesh = net.mesh
    m = mesh.n_faces
    fv, fe = mesh.faces, mesh.face_edges
    E = mesh.edges
    ps = net.patches
    ecount = counts[strip_of_edge]
    nV = mesh.n_vertices
    ebase = nV + np.r_[0, np.cumsum(ecount - 1)[:-1]]
    nE_pts = int(np.sum(ecount - 1))
    fc = np.array([[len(P[f][0]) - 1, len(P[f][1]) - 1] for f in range(m)], dtype=np.int64)
    fint = (fc[:, 0] - 1) * (fc[:, 1] - 1)
    fbase = nV + nE_pts + np.r_[0, np.cumsum(fint)[:-1]]
    total = nV + nE_pts + int(fint.sum())
    V = np.zeros((total, 3))
    grid_ids = [None] * m
    grid_pts = [None] * m
    grid_nrm = [None] * m
    # evaluate grouped by (nu, nv)
    keys = fc[:, 0] * 100003 + fc[:, 1]
    for k in np.unique(keys):
        fs = np.nonzero(keys == k)[0]
        T = np.stack([P[f][0] for f in fs])
        S = np.stack([P[f][1] for f in fs])
        pts, nrm = _evaluate(ps.homogeneous[fs], T, S)
        for i, f in enumerate(fs):
            grid_pts[f] = pts[i]
            grid_nrm[f] = nrm[i]
    for f in range(m):
        nu, nv = fc[f]
        ids = np.empty((nu + 1, nv + 1), dtype=np.int64)
        ids[1:nu, 1:nv] = fbase[f] + np.arange((nu - 1) * (nv - 1)).reshape(nu - 1, nv - 1)
        ids[0, 0], ids[nu, 0], ids[nu, nv], ids[0, nv] = fv[f]
        for side in range(4):
            e = fe[f, side]
            n_along = nu if side % 2 == 0 else nv
            pos = np.arange(1, n_along)  # position along the side from corner side -> side+1
            forward = fv[f, side] == E[e, 0]
            k = pos - 1 if forward else n_along - 1 - pos
            gid = ebase[e] + k
            if side == 0:
                ids[pos, 0] = gid
            elif side == 1:
                ids[nu, pos] = gid
            elif side == 2:
                ids[nu - pos, nv] = gid
            else:
                ids[0, nv - pos] = gid
        grid_ids[f] = ids
        V[ids.reshape(-1)] = grid_pts[f].reshape(-1, 3)
    seam = 0.0
    for f in range(m):
        seam = max(seam, float(np.abs(V[grid_ids[f].reshape(-1)] - grid_pts[f].reshape(-1, 3)).max()))
    # panels
    panels, pp, cells, cax = [], [], [], []
    for f in range(m):
        ids = grid_ids[f]
        nu, nv = fc[f]
        i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        i, j = i.reshape(-1), j.reshape(-1)
        panels.append(np.stack([ids[i, j], ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]], axis=1))
        n = grid_nrm[f]
        cax.append(np.stack([n[i, j], n[i + 1, j], n[i + 1, j + 1], n[i, j + 1]], axis=1))
        pp.append(np.full(len(i), f))
        cells.append(np.stack([i, j], axis=1))
    faces = np.concatenate(panels)
    used = np.zeros(total, dtype=bool)
    used[faces.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    V = V[used]
    faces = remap[faces]
    grid_ids = [remap[g] for g in grid_ids]
    pmesh = QuadMesh(V, faces)
    return (pmesh, np.concatenate(pp), np.concatenate(cells), np.concatenate(cax), grid_ids, fc, seam)



# ------------------------------------------------------------------------------- tests
def _cases():
    out = {name: (net, c) for name, net in nets().items() for c in ((3, 2), 1)}
    cone = primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=9, nv=7, u_range=(0.0, 1.5 * math.pi))
    out["cone 9x7"] = (CyclidicNet.natural(cone), 2)
    out["cone 9x7 mixed"] = (CyclidicNet.natural(cone), {0: 3, 2: 4, 5: 2})
    return out


CASES = _cases()


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize("name", sorted(CASES, key=str))
def test_same_parameters_and_mesh_as_the_face_loops(name):
    net, counts = CASES[name]
    tol = DEFAULT_TOLERANCE
    strip_of_edge = L._strips(net)
    c = L._strip_counts(net, strip_of_edge, counts)
    P_new, worst_new = L._propagate(net, strip_of_edge, c, tol)
    P_old, worst_old = _propagate_loop(net, strip_of_edge, c, tol)
    assert worst_new == worst_old
    assert all(_same(a, b) for a, b in zip(P_new, P_old))
    new = L._assemble(net, strip_of_edge, c, P_new, tol)
    old = _assemble_loop(net, strip_of_edge, c, P_old, tol)
    (pm_n, *rest_n), (pm_o, *rest_o) = new, old
    assert np.array_equal(pm_n.vertices, pm_o.vertices) and np.array_equal(pm_n.faces, pm_o.faces)
    for a, b in zip(rest_n, rest_o):
        assert _same(a, b)
    # and the public result is a watertight planar layout (an invariant, not a comparison)
    lay = L.panel_layout(net, counts)
    assert lay.mesh.planarity_residuals().max() < 1e-9
    assert lay.seam_gap < 1e-12 * net.mesh.scale


def test_closing_strip_that_does_not_come_back_is_still_refused(monkeypatch):
    """Fault injection (as in test_layout.py): one shared edge of a closed torus reparametrised
    1 % off; both implementations refuse the strip with the same message."""
    from cyclidic_cad.patches import PatchSet
    net = CyclidicNet.natural(primitives.torus(nu=6, nv=4))
    orig = PatchSet.shared_edge_ratio

    def skewed(self, X, sx, Y, sy):
        rho = orig(self, X, sx, Y, sy)
        return rho * np.where((np.asarray(X) == 0) & (np.asarray(sx) == 1), 1.01, 1.0)

    monkeypatch.setattr(PatchSet, "shared_edge_ratio", skewed)
    errors = []
    for fn in (L._propagate, _propagate_loop):
        strip_of_edge = L._strips(net)
        c = L._strip_counts(net, strip_of_edge, 3)
        with pytest.raises(PanelLayoutError, match="closes on itself") as info:
            fn(net, strip_of_edge, c, DEFAULT_TOLERANCE)
        errors.append(str(info.value))
    assert errors[0] == errors[1]
