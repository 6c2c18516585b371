"""Cyclidic nets: frame transport, shared boundaries, G1, creases — on independent truths."""
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from cyclidic_cad import (Crease, CyclidicNet, Frame, FrameClosureError, FrameError, MeshError,
                          NonCircularFaceError, PatchError, QuadMesh, SingularPatchError, primitives)
from cyclidic_cad.patches import standard_form

from .geometry import random_rotation, torus_distance

T = np.linspace(0, 1, 6)


def test_natural_torus_net_is_the_torus():
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=12, nv=8))
    P = net.patches.evaluate(T, T)
    assert torus_distance(P, 3, 1).max() < 1e-13
    # product weights of a torus cut by meridians and parallels
    w = net.patches.weights
    assert np.abs(w[:, 1, 1] - w[:, 1, 0] * w[:, 0, 1]).max() < 1e-13


def test_natural_nets_on_sphere_cylinder_cone():
    s = CyclidicNet.natural(primitives.sphere(radius=2, nu=10, nv=5))
    assert np.abs(np.linalg.norm(s.patches.evaluate(T, T), axis=-1) - 2).max() < 1e-13
    c = CyclidicNet.natural(primitives.cylinder(radius=1.5, height=2, nu=9, nv=3))
    P = c.patches.evaluate(T, T)
    assert np.abs(np.hypot(P[..., 0], P[..., 1]) - 1.5).max() < 1e-13
    # rulings are straight: middle weight 1, middle point the chord midpoint
    Q = c.patches.homogeneous
    assert np.abs(Q[:, 0, 1, 3] - 1).max() < 1e-14
    k = CyclidicNet.natural(primitives.cone(r0=2, r1=0.5, height=2, nu=8, nv=4))
    P = k.patches.evaluate(T, T)
    assert np.abs(np.hypot(P[..., 0], P[..., 1]) - (2 - 0.75 * P[..., 2])).max() < 1e-13


def partial_torus(seed):
    rng = np.random.default_rng(seed)
    R = rng.uniform(2.0, 5.0)
    r = rng.uniform(0.5, 1.5)
    nu, nv = rng.integers(2, 6), rng.integers(2, 6)
    u0 = rng.uniform(0, 6)
    v0 = rng.uniform(0, 6)
    m = primitives.torus(R=R, r=r, nu=nu, nv=nv, u_range=(u0, u0 + rng.uniform(0.5, 2.0)),
                         v_range=(v0, v0 + rng.uniform(0.5, 2.0)))
    m_radii[id(m)] = (R, r)
    return m, rng


m_radii = {}


def _try_net(seed, crease=True):
    m, rng = partial_torus(seed)
    # the torus' own frame at a random corner, turned by a random rotation of up to 0.6 rad:
    # a generic cyclidic net through the torus' vertices (not the torus itself)
    f = int(rng.integers(m.n_faces))
    k = int(rng.integers(4))
    vert = int(m.faces[f, k])
    p = m.vertices[vert]
    R0, r0 = m_radii[id(m)]
    phi = np.arctan2(p[1], p[0])
    th = np.arctan2(p[2], np.hypot(p[0], p[1]) - R0)
    normal = np.array([np.cos(th) * np.cos(phi), np.cos(th) * np.sin(phi), np.sin(th)])
    nxt = m.vertices[m.faces[f, (k + 1) % 4]]
    chord = nxt - p
    along_u = np.array([-np.sin(phi), np.cos(phi), 0.0])
    along_v = np.array([-np.sin(th) * np.cos(phi), -np.sin(th) * np.sin(phi), np.cos(th)])
    t = along_u if abs(np.dot(chord, along_u)) > abs(np.dot(chord, along_v)) else along_v
    t = t * np.sign(np.dot(t, chord))
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ang = rng.uniform(0, 0.6)
    Rp = (np.cos(ang) * np.eye(3) + np.sin(ang) * np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]],
                                                              [-axis[1], axis[0], 0]])
          + (1 - np.cos(ang)) * np.outer(axis, axis))
    frame = Frame(f, vert, Rp @ normal, Rp @ t)
    creases = []
    g = m.grid
    if crease and g.rows >= 2:
        i = int(rng.integers(1, g.rows))  # an interior v-line of vertices (i, j)
        nv = g.cols + 1
        phi = rng.uniform(-0.8, 0.8)
        creases = [Crease([(i * nv + j, i * nv + j + 1) for j in range(g.cols)], phi)]
    try:
        net = CyclidicNet(m, frame, creases)
        net.patches
        return net
    except PatchError:
        return None


def random_net(seed, crease=True):
    net = _try_net(seed, crease)
    assume(net is not None)
    return net


def fixed_net(seed, crease=True):
    """A deterministic net for tests outside hypothesis: the first seed from ``seed`` that gives
    regular patches."""
    while True:
        net = _try_net(seed, crease)
        if net is not None:
            return net
        seed += 1


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(st.integers(0, 2**32 - 1))
def test_random_nets_share_boundaries_g1_and_exact_creases(seed):
    net = random_net(seed)
    mesh = net.mesh
    edges, ang = net.normal_jumps(samples=7)
    D = mesh.scale
    assert net.edge_point_mismatch < 1e-9 * D
    phi = net.edge_angle[edges]
    assert np.abs(ang - np.abs(phi)[:, None]).max() < 1e-9
    # the shared arc has the same end points, middle control point and normalised middle weight
    ps = net.patches
    X, sx = mesh.edge_faces[edges, 0], mesh.edge_sides[edges, 0]
    Y, sy = mesh.edge_faces[edges, 1], mesh.edge_sides[edges, 1]
    HX = ps.edge_homogeneous()[X, sx]
    HY = ps.edge_homogeneous()[Y, sy][:, ::-1]
    PX, PY = HX[..., :3] / HX[..., 3:], HY[..., :3] / HY[..., 3:]
    ok = np.all(np.isfinite(PX[:, 1]), axis=1)
    assert np.abs(PX[ok] - PY[ok]).max() < 1e-9 * D
    nx = HX[:, 1, 3] / np.sqrt(HX[:, 0, 3] * HX[:, 2, 3])
    ny = HY[:, 1, 3] / np.sqrt(HY[:, 0, 3] * HY[:, 2, 3])
    assert np.abs(nx - ny).max() < 1e-9


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(st.integers(0, 2**32 - 1))
def test_crease_axis_is_the_arc_tangent_and_sign_is_a_ridge(seed):
    net = random_net(seed)
    assume(len(net.crease_edges) and np.abs(net.edge_angle[net.crease_edges]).min() > 1e-2)
    mesh, ps = net.mesh, net.patches
    e = net.crease_edges
    X, sx = mesh.edge_faces[e, 0], mesh.edge_sides[e, 0]
    Y, sy = mesh.edge_faces[e, 1], mesh.edge_sides[e, 1]
    t = np.broadcast_to(np.linspace(0, 1, 5), (len(e), 5))
    rho = ps.shared_edge_ratio(X, sx, Y, sy)
    tau = t / (t + rho[:, None] * (1 - t))
    _, NX = ps.side_samples(X, sx, t)
    _, NY = ps.side_samples(Y, sy, 1 - tau)
    # tangent of the arc in X's direction, by finite differences of X's side
    P1, _ = ps.side_samples(X, sx, np.clip(t + 1e-6, 0, 1))
    P0, _ = ps.side_samples(X, sx, np.clip(t - 1e-6, 0, 1))
    tan = P1 - P0
    tan /= np.linalg.norm(tan, axis=-1, keepdims=True)
    ax = np.cross(NX, NY)
    s = np.linalg.norm(ax, axis=-1)
    sel = s > 1e-3
    axn = ax[sel] / s[sel][:, None]
    assert np.abs(np.abs(np.sum(axn * tan[sel], -1)) - 1).max() < 1e-6
    # n_Y = R(t, phi) n_X: sign of the rotation about the forward tangent is the sign of phi
    phi = net.edge_angle[e]
    signed = np.arctan2(np.sum(np.cross(NX, NY) * tan, -1), np.sum(NX * NY, -1))
    assert np.abs(signed - phi[:, None]).max() < 1e-5


def test_frames_are_orthonormal_and_right_handed():
    net = fixed_net(3, crease=True)
    F = net.corner_frames
    I = np.einsum("...ji,...jk->...ik", F, F)
    assert np.abs(I - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(F) - 1).max() < 1e-12


def test_tangents_at_a_shared_vertex_agree():
    net = fixed_net(11, crease=False)
    mesh = net.mesh
    cf = net.corner_frames
    # per vertex, all incident faces report the same normal on a smooth net
    normals = {}
    for f in range(mesh.n_faces):
        for k in range(4):
            normals.setdefault(int(mesh.faces[f, k]), []).append(cf[f, k, :, 2])
    worst = max(np.abs(np.array(v) - v[0]).max() for v in normals.values())
    assert worst < 1e-12


def test_closed_torus_transports_any_frame_back_to_itself():
    # every loop of faces on a circular torus grid has trivial holonomy, whatever the seed frame
    m = primitives.torus(R=3, r=1, nu=10, nv=8)
    rng = np.random.default_rng(5)
    for _ in range(5):
        F = random_rotation(rng)
        net = CyclidicNet(m, Frame(0, int(m.faces[0, 0]), F[:, 2], F[:, 0]))
        _, err = net.transport.closure_errors(net.seed_matrix)
        assert err.max() < 1e-12


def test_holonomy_detects_a_quad_off_its_circle():
    # move one vertex of a closed torus grid off its circles by 1e-6 of the size and accept the
    # faces with a loose circularity tolerance: the frame no longer closes, and the holonomy
    # grows linearly with the displacement (about 3.5 eps per the design note)
    from cyclidic_cad import Tolerance
    from cyclidic_cad.frames import Transport
    m = primitives.torus(R=3, r=1, nu=10, nv=8)
    errs = []
    for eps in (1e-6, 2e-6):
        v = m.vertices.copy()
        v[13] += eps * m.scale * np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
        bent = m.with_vertices(v)
        with pytest.raises(FrameClosureError) as ei:
            CyclidicNet.natural(bent, tol=Tolerance(circularity=1e-3))
        assert ei.value.edge is not None
        natural = CyclidicNet.natural(m)
        tr = Transport(bent, natural.frame.face, natural.frame.corner(m), np.zeros(m.n_edges))
        errs.append(tr.closure_errors(natural.seed_matrix)[1].max())
    assert 1e-7 < errs[0] < 1e-4
    assert errs[1] / errs[0] == pytest.approx(2.0, rel=0.05)


def test_crease_across_a_closed_loop_does_not_close():
    m = primitives.torus(R=3, r=1, nu=10, nv=8)
    nv = 8
    cr = Crease([(2 * nv + j, 2 * nv + (j + 1) % nv) for j in range(nv)], 0.2)  # a full meridian circle
    with pytest.raises(FrameClosureError):
        CyclidicNet.natural(m, [cr])


def test_valence_three_interior_vertex_is_refused():
    # the surface of a cube: six squares (circular), every vertex of valence 3, closed
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    f = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    with pytest.raises(MeshError, match="valence 3"):
        CyclidicNet(QuadMesh(v, f), Frame(0, 0, [0, 0, -1]))


def test_non_circular_face_is_named():
    m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1))
    v = m.vertices.copy()
    v[5] += [0, 0, 1e-4]
    with pytest.raises(NonCircularFaceError) as ei:
        CyclidicNet.natural(m.with_vertices(v))
    assert ei.value.face in set(np.nonzero((m.faces == 5).any(axis=1))[0].tolist())


def test_bad_frames_are_named():
    m = primitives.torus(R=3, r=1, nu=3, nv=3, u_range=(0, 1), v_range=(0, 1))
    with pytest.raises(FrameError, match="not a corner"):
        CyclidicNet(m, Frame(0, 15, [0, 0, 1]))
    with pytest.raises(FrameError, match="perpendicular"):
        CyclidicNet(m, Frame(0, 0, [0, 0, 1], [0, 0.5, 1]))
    with pytest.raises(FrameError):
        CyclidicNet(m, Frame(0, 0, [np.nan, 0, 1]))


def test_planar_spherical_and_w11_zero_patches():
    rng = np.random.default_rng(2)
    ang = np.array([0.3, 1.9, 3.3, 5.0])
    C, rad = np.array([1.0, 2.0, 0.5]), 2.0
    Rm = random_rotation(rng)
    q = C + rad * np.stack([np.cos(ang), np.sin(ang), np.zeros(4)], 1) @ Rm.T
    a = Rm[:, 2]
    mesh = QuadMesh(q, [[0, 1, 2, 3]])
    # planar: normal = the circle's axis
    net = CyclidicNet(mesh, Frame(0, 0, a))
    P = net.patches.evaluate(T, T)
    assert np.abs((P - C) @ a).max() < 1e-12
    assert np.abs(net.patches.points[0, 1, 1] - C).max() < 1e-12
    # spherical: the normal line at v0 meets the axis at S
    S = C + 1.3 * a
    net = CyclidicNet(mesh, Frame(0, 0, q[0] - S, np.cross(q[0] - S, rng.normal(size=3))))
    P = net.patches.evaluate(T, T)
    assert np.abs(np.linalg.norm(P - S, axis=-1) - np.linalg.norm(q[0] - S)).max() < 1e-12
    # n0 perpendicular to the axis: centre weight 0 exactly; split into positive-weight spans
    n = np.cross(a, q[0] - C)
    net = CyclidicNet(mesh, Frame(0, 0, n / np.linalg.norm(n)))
    assert abs(net.patches.weights[0, 1, 1]) < 1e-12
    assert tuple(net.patches.spans[0]) != (1, 1)
    nb = net.patches.nurbs(0)
    assert np.all(nb.weights > 0)
    uu, vv = np.meshgrid(T, T, indexing="ij")
    assert np.abs(nb.point_at(uu.ravel(), vv.ravel()) - net.patches.evaluate(T, T)[0].reshape(-1, 3)).max() < 1e-12


def test_major_arc_is_split_exactly_and_arc_through_infinity_refused():
    # square on the unit circle; a frame whose t1 points away from v1 gives a 270 degree arc
    q = np.array([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    mesh = QuadMesh(q, [[0, 1, 2, 3]])
    rng = np.random.default_rng(0)
    from cyclidic_cad.patches import PatchSet, cyclide_control_nets
    for _ in range(2000):
        F = random_rotation(rng)
        if np.dot(F[:, 0], q[1] - q[0]) >= 0:
            continue
        ps = PatchSet(*cyclide_control_nets(q[None], F[None, :, 0], F[None, :, 1]))
        if not ps.singular[0] and np.all(np.isfinite(ps.homogeneous)) and ps.spans[0, 0] > 0:
            break
    else:
        pytest.fail("no regular patch with a major arc found")
    net = CyclidicNet(mesh, Frame(0, 0, F[:, 2], F[:, 0]))
    ps = net.patches
    # the v = 0 boundary is a major arc: length / radius > pi (measured on samples)
    b = ps.evaluate(np.linspace(0, 1, 4001), [0.0])[0, :, 0]
    length = np.linalg.norm(np.diff(b, axis=0), axis=1).sum()
    c3, _, rad = __import__("cyclidic_cad").mesh.circumcircles(b[0], b[1000], b[2000])
    assert length / rad > np.pi
    assert ps.weights[0, 1, 0] < 0 and ps.spans[0, 0] >= 2
    nb = ps.nurbs(0)
    assert np.all(nb.weights > 0)
    uu, vv = np.meshgrid(T, T, indexing="ij")
    assert np.abs(nb.point_at(uu.ravel(), vv.ravel()) - ps.evaluate(T, T)[0].reshape(-1, 3)).max() < 1e-12
    # tangent exactly away from the next vertex: an arc through infinity
    t1 = -(q[1] - q[0]) / np.linalg.norm(q[1] - q[0])
    n = np.cross(t1, np.cross([0, 0, 1.0], t1))
    with pytest.raises(PatchError) as ei:
        CyclidicNet(mesh, Frame(0, 0, n, t1)).patches
    assert ei.value.face == 0


def test_singular_patch_is_refused_naming_the_face():
    from .test_patches import random_quad_and_frame
    from cyclidic_cad.patches import PatchSet, cyclide_control_nets
    for seed in range(4000):
        q, t1, t2, _ = random_quad_and_frame(seed, uniform_frame=True)
        ps = PatchSet(*cyclide_control_nets(q[None], t1[None], t2[None]))
        if ps.singular[0] and np.all(np.isfinite(ps.homogeneous)):
            break
    else:
        pytest.fail("no singular example found")
    # independent check of singularity: the v-derivative vanishes along a whole u = t* line
    e1, e2 = ps.e[0, 1], ps.e[0, 2]
    mesh = QuadMesh(q, [[0, 1, 2, 3]])
    with pytest.raises(SingularPatchError) as ei:
        CyclidicNet(mesh, Frame(0, 0, np.cross(t1, t2), t1)).patches
    assert ei.value.face == 0 and "face 0" in str(ei.value)
    assert e2 <= 0 or e1 <= -np.sqrt(e2) + 1e-12 or ps.f[0, 1] <= -np.sqrt(max(ps.f[0, 2], 0)) + 1e-12 \
        or ps.f[0, 2] <= 0


def test_patch_standard_form_is_unique():
    net = fixed_net(21, crease=False)
    Q = net.patches.homogeneous
    # rescale and reparametrise; standard_form must bring it back
    rho, sig, s = 1.7, 0.6, 3.0
    i = np.arange(3)
    Q2 = Q * (s * rho ** i[:, None] * sig ** i[None, :])[None, :, :, None]
    assert np.abs(standard_form(Q2) - Q).max() < 1e-12


def _fan(n_quads, centre):
    """A flat polygon of ``2 n_quads`` sides cut into ``n_quads`` quads around its centre: the
    centre is an interior vertex of valence ``n_quads``, all others are on the boundary."""
    a = np.linspace(0, 2 * np.pi, 2 * n_quads, endpoint=False)
    pts = np.vstack([[0.0, 0.0, 0.0], np.stack([np.cos(a), np.sin(a), 0 * a], 1)]) + centre
    faces = [[0, 1 + 2 * k, 1 + (2 * k + 1) % (2 * n_quads), 1 + (2 * k + 2) % (2 * n_quads)]
             for k in range(n_quads)]
    return pts, np.array(faces)


def test_every_irregular_interior_vertex_is_listed():
    # eight valence-3 fans and four valence-5 fans side by side: twelve irregular interior vertices,
    # the fan centres, whose indices are known by construction
    pts, faces, centres = [], [], []
    off = 0
    for i, k in enumerate([3, 5, 3, 3, 5, 3, 3, 5, 3, 3, 5, 3]):
        p, f = _fan(k, [3.0 * i, 0.0, 0.0])
        pts.append(p)
        faces.append(f + off)
        centres.append((off, k))
        off += len(p)
    mesh = QuadMesh(np.vstack(pts), np.vstack(faces))
    with pytest.raises(MeshError) as ei:
        CyclidicNet(mesh, Frame(0, 0, [0, 0, 1]))   # refused for topology before circularity
    e = ei.value
    msg = str(e)
    assert e.vertex == centres[0][0]
    np.testing.assert_array_equal(e.vertices, [c for c, _ in centres])
    assert msg.startswith("12 interior vertices are irregular (8 of valence 3, 4 of valence 5)")
    for c, k in centres[:10]:
        assert re.search(rf"(?<!\d){c} \(valence {k}\)", msg)
    for c, k in centres[10:]:
        assert not re.search(rf"(?<!\d){c} \(valence", msg)
    assert "and 2 more" in msg
