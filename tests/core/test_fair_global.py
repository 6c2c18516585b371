"""fair() finds the global minimum from any start: checked against a brute-force scan written
here (its own energy from the transported corner frames, random rotations refined by scipy's
Nelder–Mead), and against the surfaces whose nets these are (the patches lie on them)."""
import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from cyclidic_cad import Crease, CyclidicNet, Frame, fair, primitives
from cyclidic_cad.errors import CyclidicInputError
from cyclidic_cad.fairness import fairness_energy
from cyclidic_cad.frames import corner_frames
from cyclidic_cad.mobius import invert_mesh
from cyclidic_cad.sampling import sample_grid


# ---------------------------------------------------------------------------- independent truth
def brute_energies(mesh, transport, Rs):
    """``(k,)`` sum over edges of 4 alpha sin(alpha) / d for seed corner frames ``Rs: (k, 3, 3)``,
    from the corner frames (each face side's arc tangent against its chord), ``inf`` where an
    arc reaches 180 degrees."""
    q = mesh.quads
    F0 = np.einsum("mij,kjl,mln->kmin", transport.A, Rs, transport.B)
    cf = corner_frames(np.tile(q, (len(Rs), 1, 1)), F0.reshape(-1, 3, 3)).reshape(len(Rs), mesh.n_faces, 4, 3, 3)
    chord = np.roll(q, -1, axis=1) - q  # (m, 4, 3) side k: corner k -> k+1
    d = np.linalg.norm(chord, axis=-1)
    cos = np.einsum("kmfi,mfi->kmf", cf[..., 0], chord) / d
    alpha = np.arccos(np.clip(cos, -1, 1))
    count = np.bincount(mesh.face_edges.ravel(), minlength=mesh.n_edges)[mesh.face_edges]  # faces per edge
    e = (4 * alpha * np.sin(alpha) / d / count).reshape(len(Rs), -1).sum(axis=1)
    return np.where(alpha.reshape(len(Rs), -1).max(axis=1) < np.pi / 2, e, np.inf)


def net_energy(net):
    return float(brute_energies(net.mesh, net.transport, net.seed_matrix[None])[0])


def brute_force_best(net, n=20000, refine=4, seed=0):
    """Lowest energy over ``n`` uniform random rotations of the seed frame, the ``refine`` best
    (at least 0.3 rad apart) polished by Nelder–Mead on the rotation vector."""
    mesh, tr = net.mesh, net.transport
    Rs = Rotation.random(n, random_state=seed).as_matrix()
    e = np.concatenate([brute_energies(mesh, tr, Rs[i:i + 2000]) for i in range(0, n, 2000)])
    best = []
    for i in np.argsort(e):
        if not np.isfinite(e[i]) or len(best) >= refine:
            break
        if all(np.arccos(np.clip((np.trace(Rs[i].T @ Rs[j]) - 1) / 2, -1, 1)) > 0.3 for j in best):
            best.append(i)
    out = np.inf
    for i in best:
        R0 = Rs[i]

        def f(v, R0=R0):
            return brute_energies(mesh, tr, (Rotation.from_rotvec(v).as_matrix() @ R0)[None])[0]
        r = minimize(f, np.zeros(3), method="Nelder-Mead",
                     options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 4000, "initial_simplex": 0.05 * np.vstack([np.zeros(3), np.eye(3)])})
        out = min(out, r.fun)
    return out


def random_frame_nets(mesh, k, seed, creases=()):
    """``k`` nets of ``mesh`` with uniformly random frames at random faces and corners."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < k:
        f = int(rng.integers(mesh.n_faces))
        v = int(mesh.faces[f, rng.integers(4)])
        R = Rotation.random(random_state=int(rng.integers(1 << 31))).as_matrix()
        out.append(CyclidicNet(mesh, Frame(f, v, R[:, 2], R[:, 0]), creases))
    return out


def random_circular_mesh(seed):
    """A reflection sweep of a random profile through random planes: every quad is an isosceles
    trapezoid, so circular, and nothing else about it is special."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, 5)
    prof = np.stack([0.03 * rng.normal(size=5), 1.6 * t + 0.05 * rng.normal(size=5),
                     0.5 * np.sin(2 * t + rng.normal()) + 0.05 * rng.normal(size=5)], axis=1)
    planes = []
    for i in range(5):
        n = np.array([1.0, 0.04 * rng.normal(), 0.1 * rng.normal()])
        planes.append(((0.2 + 0.4 * i + 0.03 * rng.normal(), 0, 0), n))
    return primitives.reflection_sweep(prof, planes)


def _crease_torus():
    m = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.8), v_range=(-0.7, 1.3))
    nv = m.grid.cols + 1
    return m, [Crease([(3 * nv + j, 3 * nv + j + 1) for j in range(m.grid.cols)], 0.35)]


MESHES = {
    "torus": lambda: (primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.5), v_range=(0.2, 1.9)), []),
    "closed torus": lambda: (primitives.torus(R=3, r=1.2, nu=8, nv=6), []),
    "cone": lambda: (primitives.cone(1.0, 0.5, 1.2, nu=6, nv=4, u_range=(0, 2.0)), []),
    "cylinder": lambda: (primitives.cylinder(1.0, 1.5, nu=6, nv=3, u_range=(0, 2.2)), []),
    "sphere": lambda: (primitives.sphere(1.0, nu=6, nv=4, u_range=(0, 2.0), latitude_range=(-0.8, 0.9)), []),
    "inverted torus": lambda: (invert_mesh(primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.2),
                                                            v_range=(0.2, 1.5)), (5, 1, 0.5), 4.0), []),
    "creased torus": _crease_torus,
    # random meshes of the generator whose frames can keep every arc below 180 degrees
    # (seeds 6, 8, 9, 10 have no such frame: see test_no_admissible_frame_keeps_the_start)
    "random 3": lambda: (random_circular_mesh(3), []),
    "random 4": lambda: (random_circular_mesh(4), []),
    "random 5": lambda: (random_circular_mesh(5), []),
    "random 11": lambda: (random_circular_mesh(11), []),
}


@pytest.mark.parametrize("name", sorted(MESHES))
def test_same_minimum_from_ten_random_frames_never_above_brute_force(name):
    mesh, creases = MESHES[name]()
    starts = random_frame_nets(mesh, 10, seed=len(name), creases=creases)
    results = [fair(s) for s in starts]
    energies = np.array([r.energy_after for r in results])
    # the reported energy is the net's own (independent formula, any seed face)
    for r in results:
        assert net_energy(r.net) == pytest.approx(r.energy_after, rel=1e-9)
        assert r.net.arc_angles().max() < np.pi
        r.net.patches  # regular patches: no singular one
        assert r.dof == 3 and r.split_patches == 0
    assert energies.max() <= energies.min() * (1 + 1e-3)
    best = brute_force_best(starts[0])
    assert np.isfinite(best)
    assert energies.max() <= best * (1 + 1e-9)
    # and fair() starts where it is told: never worse than an admissible start
    for s, r in zip(starts, results):
        if s.arc_angles().max() < np.pi:
            assert r.energy_after <= r.energy_before * (1 + 1e-12)


# ---------------------------------------------------------------------------- the surface's own frame
def _on_torus(P, R, r):
    return np.abs(np.hypot(np.hypot(P[..., 0], P[..., 1]) - R, P[..., 2]) - r).max()


def _surface(surface, sym):
    """A patch net of one cyclide and the distance of points to it; ``sym``: even counts,
    symmetric about the patch's middle (then the bending optimum is the surface's own frame)."""
    n, k = (6, 4) if sym else (7, 5)
    if surface == "torus":
        mesh = primitives.torus(R=3, r=1, nu=n, nv=k, u_range=(0, 1.5), v_range=(-0.7, 0.7) if sym else (0.2, 2.4))
        return mesh, lambda P: _on_torus(P, 3, 1)
    if surface == "cone":
        mesh = primitives.cone(1.0, 0.4, 1.5, nu=n, nv=k, u_range=(0, 2.5))
        return mesh, lambda P: np.abs(np.hypot(P[..., 0], P[..., 1]) - (1.0 - 0.6 * P[..., 2] / 1.5)).max()
    if surface == "cylinder":
        mesh = primitives.cylinder(1.3, 2.0, nu=n, nv=k, u_range=(0, 2.5))
        return mesh, lambda P: np.abs(np.hypot(P[..., 0], P[..., 1]) - 1.3).max()
    mesh = primitives.sphere(2.0, nu=n, nv=k, u_range=(0, 2.5), latitude_range=(-0.8, 0.8) if sym else (-0.9, 1.0))
    return mesh, lambda P: np.abs(np.linalg.norm(P, axis=-1) - 2.0).max()


@pytest.mark.parametrize("surface", ["torus", "cone", "cylinder", "sphere"])
def test_fair_recovers_the_cyclide_of_a_symmetric_patch_net(surface):
    mesh, dist = _surface(surface, sym=True)
    for start in random_frame_nets(mesh, 3, seed=7):
        res = fair(start)
        grid = sample_grid(res.net.patches, 5, 5)
        assert dist(grid.points) < 1e-9 * mesh.scale


@pytest.mark.parametrize("surface", ["torus", "cone", "cylinder", "sphere"])
def test_on_any_patch_net_variation_recovers_the_cyclide_and_bending_may_beat_it(surface):
    mesh, dist = _surface(surface, sym=False)
    own = CyclidicNet.natural(mesh)
    assert dist(sample_grid(own.patches, 5, 5).points) < 1e-9 * mesh.scale  # the surface's own net
    for start in random_frame_nets(mesh, 2, seed=5):
        res = fair(start, functional="variation")
        assert dist(sample_grid(res.net.patches, 5, 5).points) < 1e-9 * mesh.scale
        # the bending optimum of an asymmetric patch is another net, fairer than the surface's
        bent = fair(start)
        assert bent.energy_after < net_energy(own) * (1 - 1e-3)
        assert dist(sample_grid(bent.net.patches, 5, 5).points) > 1e-4 * mesh.scale


def test_curvature_variation_recovers_an_inverted_torus_and_vanishes_there():
    c, k = np.array([5.0, 1.0, 0.5]), 4.0
    mesh = invert_mesh(primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.5), v_range=(0.2, 1.9)), c, k)
    for start in random_frame_nets(mesh, 3, seed=3):
        res = fair(start, functional="variation")
        assert res.functional == "variation"
        assert res.energy_after <= 1e-12 * res.energy_before
        P = res.net.patches.evaluate(np.linspace(0, 1, 4), np.linspace(0, 1, 4))
        back = c + k * (P - c) / np.sum((P - c) ** 2, axis=-1, keepdims=True)  # the inversion is an involution
        assert _on_torus(back, 3, 1) < 1e-9
    # away from the cyclide's frame the curvature jumps
    assert fairness_energy(start, "variation") > 1e-3


def test_willmore_energy_converges_to_the_torus_patch_integral():
    # integral of ((k1 - k2) / 2)^2 dA over u in [0, du], v in [v0, v1] of a torus:
    # du R^2 / (4 r) * integral dv / (R + r cos v)
    R, r, du, v0, v1 = 3.0, 1.0, 1.2, -0.5, 1.0
    v = np.linspace(v0, v1, 200001)
    exact = du * R ** 2 / (4 * r) * np.trapezoid(1 / (R + r * np.cos(v)), v) if hasattr(np, "trapezoid") else \
        du * R ** 2 / (4 * r) * np.trapz(1 / (R + r * np.cos(v)), v)
    errs = []
    for n in (8, 16, 32):
        net = CyclidicNet.natural(primitives.torus(R, r, nu=n, nv=n, u_range=(0, du), v_range=(v0, v1)))
        errs.append(abs(fairness_energy(net, "willmore") / exact - 1))
    assert errs[2] < 0.01 and errs[2] < errs[1] < errs[0]


def test_willmore_and_bending_searches_are_global_too():
    mesh, _ = MESHES["random 3"]()
    a, b = random_frame_nets(mesh, 2, seed=11)
    ra, rb = fair(a, functional="willmore"), fair(b, functional="willmore")
    assert ra.energy_after == pytest.approx(rb.energy_after, rel=1e-6)
    assert fairness_energy(ra.net, "willmore") == pytest.approx(ra.energy_after, rel=1e-9)
    # no rotation near the result does better (the minimum is a minimum)
    for w in Rotation.random(50, random_state=2).as_rotvec() * 1e-3:
        R = ra.seed_matrix @ Rotation.from_rotvec(w).as_matrix()
        assert fairness_energy(ra.net, "willmore", R) >= ra.energy_after * (1 - 1e-12)


# ---------------------------------------------------------------------------- options and closure
def test_two_angle_variant_keeps_the_chord_rule_and_is_never_better_than_three():
    mesh = primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.5), v_range=(0.2, 1.9))
    start = CyclidicNet(mesh, Frame(4, int(mesh.faces[4, 1]), [0.3, -0.4, 1.0]))  # chord rule tangent
    r2, r3 = fair(start, include_tangent=False), fair(start)
    assert r2.dof == 2 and len(r2.x) == 2
    assert r3.energy_after <= r2.energy_after * (1 + 1e-12)
    # the tangent is the start's tangent (the chord) projected onto the new tangent plane
    F = r2.net.seed_matrix
    t0 = start.seed_matrix[:, 0]
    proj = t0 - (t0 @ F[:, 2]) * F[:, 2]
    assert np.allclose(F[:, 0], proj / np.linalg.norm(proj), atol=1e-12)
    # a two-angle brute force over the sphere of normals never beats it
    n = np.random.default_rng(0).normal(size=(20000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    t = t0 - (n @ t0)[:, None] * n
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    Rs = np.stack([t, np.cross(n, t), n], axis=2)
    assert r2.energy_after <= brute_energies(mesh, start.transport, Rs).min() * (1 + 1e-9)


def test_frames_that_must_close_stay_closed():
    # 7 quads around: the frame only closes up on a lower-dimensional set of rotations
    mesh = primitives.torus(R=3, r=1, nu=7, nv=4, u_range=(0, 2 * np.pi), v_range=(0.1, 1.9))
    starts = [CyclidicNet.natural(mesh, face=f) for f in (0, 9, 20)]
    with pytest.raises(Exception):
        CyclidicNet(mesh, Frame(0, 0, [0.2, 0.5, 1.0]))  # a generic frame does not close
    res = [fair(s) for s in starts]
    for r in res:
        assert r.net.closure_error < 1e-9  # checked by CyclidicNet itself, too
        assert r.energy_after <= r.energy_before * (1 + 1e-12)
        assert net_energy(r.net) == pytest.approx(r.energy_after, rel=1e-9)
    e = [r.energy_after for r in res]
    assert max(e) <= min(e) * (1 + 1e-3)
    # the closing set is a curve: sample it by rotating the natural frame about the closing
    # axis... independently: every closing frame near the result is not better
    r = res[0]
    closing = []
    for w in Rotation.random(400, random_state=5).as_rotvec() * 0.05:
        R = r.seed_matrix @ Rotation.from_rotvec(w).as_matrix()
        if r.net.transport.closure_errors(R)[1].max() < 1e-9:
            closing.append(R)
    for R in closing:
        assert brute_energies(mesh, r.net.transport, R[None])[0] >= r.energy_after * (1 - 1e-12)


def test_arc_limit_is_a_constraint_not_a_penalty():
    mesh = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.5), v_range=(0.2, 1.6))
    for lim in (np.pi / 2, 2.0):
        res = fair(CyclidicNet.natural(mesh), max_arc_angle=lim)
        assert res.net.arc_angles().max() < lim
    # an unconstrained optimiser would run into arcs through infinity (alpha sin alpha -> 0)
    res = fair(random_frame_nets(mesh, 1, seed=1)[0])
    assert res.net.arc_angles().max() < np.pi


def test_result_reports_how_it_was_found():
    mesh, creases = _crease_torus()
    res = fair(random_frame_nets(mesh, 1, seed=4, creases=creases)[0])
    assert res.method == "scan+newton" and res.scanned >= 1000 and 0 < res.admissible
    assert res.minima[0] == pytest.approx(res.energy_after)
    assert np.all(np.diff(res.minima) >= 0)
    assert res.scan_best >= res.energy_after * (1 - 1e-12)
    if np.isfinite(res.rival_energy):
        assert res.rival_gap == pytest.approx(res.rival_energy / res.energy_after - 1)
        assert res.rival_angle > 1e-3
    assert set(res.timings) == {"setup", "scan", "polish", "choice"}


def test_bad_options_are_named():
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.5), v_range=(0.2, 1.6)))
    with pytest.raises(CyclidicInputError) as e:
        fair(net, functional="elastica")
    assert e.value.parameter == "functional"
    with pytest.raises(CyclidicInputError) as e:
        fair(net, max_arc_angle=7.0)
    assert e.value.parameter == "max_arc_angle"


def test_no_admissible_frame_keeps_the_start():
    mesh = random_circular_mesh(8)
    start = random_frame_nets(mesh, 1, seed=1)[0]
    assert not np.isfinite(brute_force_best(start, n=20000, refine=1))  # no frame keeps all arcs < 180 deg
    res = fair(start)
    assert "start frame kept" in res.message
    assert res.energy_after == res.energy_before
    assert np.allclose(res.net.seed_matrix, start.seed_matrix)
