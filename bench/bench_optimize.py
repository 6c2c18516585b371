"""Optimisation benchmark (issue 7): circular meshes of 1,000 and 10,000 vertices, and planarity
against libigl's ``planarize_quad_mesh`` on the same meshes in the same run.

Targets: 10,000 vertices circular in under 20 s; planarity at least as fast as libigl at equal
closeness.

Cases (all noise is Gaussian, per coordinate, in mean edge lengths, fixed seed):

* ``patch``: an open torus patch (u in [0, 3], v in [-2, 2]) with 3 % noise: a circular mesh
  that lost its circularity.  32 x 32 = 1,024 and 101 x 101 = 10,201 vertices.
* ``dome``: a height field ``z = 1 - 0.3 (x^2 + y^2) + 0.1 x y^2`` on a coarse grid refined by
  Catmull–Clark (a designer's freeform mesh that never was circular): 1,089 and 10,201 vertices.
* ``torus``: a closed torus with 3 % noise (1,024 and 10,000 vertices).  Closed strips of faces make the
  circularity constraints rank-deficient at the solution (one dependency per closed strip), so
  the last iterations converge linearly: it is the slow case, reported as such.

Planarity: ``planarize(target=1e-6, tangential=1)`` (closeness to the input *points*, like
libigl's) against ``igl.planarize_quad_mesh(V, F, maxIter, threshold=1e-6)``, which stops when its
max planarity (the same measure as ``QuadMesh.planarity_residuals``) is below the threshold.
libigl does not reach 1e-6 within any affordable number of iterations (its local/global
iteration converges linearly), so we report what it reaches in ``maxIter`` iterations, its time,
and our time to reach *that same planarity* and 1e-6; closeness is the mean and max vertex
displacement in mean edge lengths.  libigl's displacement grows towards the planar solution's as
it iterates, so closeness is compared only where libigl got below 1e-4 (1,024 vertices, 1000
iterations): the target is met when we reach 1e-6 in less time than libigl took, with a mean
displacement within 5 % of libigl's.  At 10,000 vertices libigl gets 30 iterations (about 3 s
each): only the time to equal planarity is compared there.

Each measurement runs in a fresh process so that peak memory (``ru_maxrss`` of that process,
minus its resident size before the run) belongs to that run only.

Run: ``python bench/bench_optimize.py [--quick]`` (prints tables, writes bench/results.json key
"optimize").
"""
import multiprocessing as mp
import os
import resource
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402


def make_mesh(kind, size):
    from cyclidic_cad import QuadMesh, primitives
    from cyclidic_cad.optimize import subdivide
    if kind == "patch":
        m = primitives.torus(R=3, r=1, nu=size - 1, nv=size - 1, u_range=(0, 3.0), v_range=(-2.0, 2.0))
    elif kind == "torus":
        m = primitives.torus(R=3, r=1, nu=size, nv=size)
    elif kind == "dome":
        n = size  # coarse grid n x n points, refined twice: 4 (n - 1) + 1 per side
        x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
        z = 1.0 - 0.3 * (x * x + y * y) + 0.1 * x * y * y
        return subdivide(QuadMesh.from_grid(np.stack([x, y, z], -1)), 2)
    else:
        raise ValueError(kind)
    L = m.edge_lengths().mean()
    rng = np.random.default_rng(7)
    return m.with_vertices(m.vertices + 0.03 * L * rng.normal(size=m.vertices.shape))


def _rss_kb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _run_ours(kind, size, mode, kwargs, q):
    from cyclidic_cad.optimize import optimize
    mesh = make_mesh(kind, size)
    rss0 = _rss_kb()
    t = time.perf_counter()
    res = optimize(mesh, mode, **kwargs)
    dt = time.perf_counter() - t
    L = res.mean_edge
    q.put(dict(vertices=mesh.n_vertices, faces=mesh.n_faces, time_s=dt, iterations=res.iterations,
               factorizations=res.history[-1]["factorizations"] if res.history else 0,
               converged=bool(res.converged), input_residual=float(
                   (mesh.circularity_residuals() if mode == "circular" else mesh.planarity_residuals()).max()),
               final_residual=res.max_residual, mean_disp=float(res.displacements.mean() / L),
               max_disp=float(res.displacements.max() / L), peak_mem_mb=(_rss_kb() - rss0) / 1024.0))


def _run_igl(kind, size, max_iter, q):
    import igl
    mesh = make_mesh(kind, size)
    V = np.ascontiguousarray(mesh.vertices)
    F = np.ascontiguousarray(mesh.faces)
    rss0 = _rss_kb()
    t = time.perf_counter()
    Vo = igl.planarize_quad_mesh(V, F, max_iter, 1e-6)
    dt = time.perf_counter() - t
    L = mesh.edge_lengths().mean()
    d = np.linalg.norm(Vo - V, axis=1) / L
    q.put(dict(time_s=dt, iterations=max_iter, final_residual=float(igl.quad_planarity(Vo, F).max()),
               mean_disp=float(d.mean()), max_disp=float(d.max()), peak_mem_mb=(_rss_kb() - rss0) / 1024.0))


def isolated(fn, *args):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=fn, args=args + (q,))
    p.start()
    out = q.get()
    p.join()
    return out


def main(quick=False):
    try:
        import igl  # noqa: F401
        have_igl = hasattr(igl, "planarize_quad_mesh")
    except ImportError:
        have_igl = False

    # ------------------------------------------------------------ circular
    cases = [("patch", 32), ("dome", 9), ("torus", 32), ("patch", 101), ("dome", 26), ("torus", 100)]
    if quick:
        cases = cases[:3]
    circ = {}
    rows = []
    for kind, size in cases:
        r = isolated(_run_ours, kind, size, "circular", {})
        circ[f"{kind}_{r['vertices']}"] = r
        rows.append([kind, r["vertices"], f"{r['time_s']:.2f}", r["iterations"], r["factorizations"],
                     "yes" if r["converged"] else "NO", f"{r['input_residual']:.1e}", f"{r['final_residual']:.1e}",
                     f"{r['mean_disp']:.3f}", f"{r['max_disp']:.3f}", f"{r['peak_mem_mb']:.0f}"])
    print("\ncircularize (default options; residual = QuadMesh.circularity_residuals, relative)")
    table(rows, ["mesh", "vertices", "time s", "iter", "LU", "conv", "input res", "final res", "mean disp",
                 "max disp", "peak MB"])
    big = [v for k, v in circ.items() if v["vertices"] >= 10_000]
    target_circ = bool(big) and all(v["converged"] and v["time_s"] < 20.0 for v in big)

    # ------------------------------------------------------------ planar vs libigl
    planar = {}
    rows = []
    plan_cases = [("patch", 32, 100 if quick else 1000)] + ([] if quick else [("patch", 101, 30)])
    ratio_ok = []
    for kind, size, igl_iter in plan_cases:
        entry = {}
        if have_igl:
            gi = isolated(_run_igl, kind, size, igl_iter)
            entry["libigl"] = gi
            same = isolated(_run_ours, kind, size, "planar", dict(tangential=1.0, target=max(gi["final_residual"], 1e-12)))
            entry["ours_at_libigl_planarity"] = same
        ours = isolated(_run_ours, kind, size, "planar", dict(tangential=1.0, target=1e-6))
        entry["ours_1e-6"] = ours
        n = ours["vertices"]
        if have_igl:
            entry["speedup_at_equal_planarity"] = gi["time_s"] / same["time_s"]
            entry["speedup_ours_1e-6_vs_libigl"] = gi["time_s"] / ours["time_s"]
            entry["closeness_ratio_ours_1e-6_vs_libigl"] = ours["mean_disp"] / gi["mean_disp"]
            # closeness is only comparable once libigl has (nearly) converged: its displacement
            # grows towards the planar solution's as it iterates
            if gi["final_residual"] <= 1e-4:
                entry["equal_closeness_comparison"] = True
                ratio_ok.append(ours["time_s"] <= gi["time_s"] and ours["mean_disp"] <= 1.05 * gi["mean_disp"])
            else:
                entry["equal_closeness_comparison"] = False
            rows.append([n, f"libigl planarize_quad_mesh ({igl_iter} it)", f"{gi['time_s']:.2f}",
                         f"{gi['final_residual']:.1e}", f"{gi['mean_disp']:.4f}", f"{gi['max_disp']:.4f}"])
            rows.append([n, "ours, to libigl's planarity", f"{same['time_s']:.2f}", f"{same['final_residual']:.1e}",
                         f"{same['mean_disp']:.4f}", f"{same['max_disp']:.4f}"])
        rows.append([n, "ours, to 1e-6", f"{ours['time_s']:.2f}", f"{ours['final_residual']:.1e}",
                     f"{ours['mean_disp']:.4f}", f"{ours['max_disp']:.4f}"])
        planar[f"{kind}_{n}"] = entry
    print("\nplanarity (3 % noise torus patch; displacement in mean edges)")
    table(rows, ["vertices", "method", "time s", "max planarity", "mean disp", "max disp"])
    if have_igl:
        for k, e in planar.items():
            print(f"  {k}: libigl {e['libigl']['time_s']:.2f} s to {e['libigl']['final_residual']:.1e}; ours "
                  f"{e['ours_at_libigl_planarity']['time_s']:.2f} s to the same, {e['ours_1e-6']['time_s']:.2f} s "
                  f"to 1e-6 -> speed-up {e['speedup_at_equal_planarity']:.0f}x")
    else:
        print("  libigl (pip install libigl) not available: no baseline")

    data = dict(circular=circ, planar=planar, baseline="libigl.planarize_quad_mesh" if have_igl else None,
                target_circular_10k_under_20s=target_circ,
                target_planar_at_least_libigl=bool(ratio_ok) and all(ratio_ok), quick=quick)
    record("optimize", data)
    print(f"\ntargets: 10k circular < 20 s: {target_circ}; planar at least as fast as libigl at equal closeness: "
          f"{data['target_planar_at_least_libigl']}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
