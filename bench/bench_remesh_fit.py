"""Mesh -> surface benchmark: point_mesh_distance and fit_surface on ~100k-element meshes.

Baselines measured in the same run:
* distance: brute force (every point against every triangle, the same exact kernel) on a
  subset of the points, scaled to all points;
* fit: the plane-projection fit is the baseline of the LSCM fit (same mesh).

Run: ``python bench/bench_remesh_fit.py`` (prints a table, writes bench/results.json key "remesh_fit").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import best_of, record, table  # noqa: E402

from cyclidic_cad.remesh.distance import closest_point_on_triangles, point_mesh_distance  # noqa: E402
from cyclidic_cad.remesh.fit import fit_surface  # noqa: E402
from tests.remesh.fit_cases import Torus, grid_mesh  # noqa: E402


def main():
    rows, out = [], {}
    torus = Torus(3.0, 1.0)
    mesh = grid_mesh(torus, (0, 0), (0.25, 0.8), 224, quads=False, noise=0.02)     # 99,458 triangles
    V, T = mesh.vertices, mesh.triangles()
    h = mesh.mean_edge_length
    rng = np.random.default_rng(0)
    for name, spread in (("near (|offset| <= h)", 1.0), ("off (|offset| <= 5 h)", 5.0)):
        idx = rng.integers(0, len(V), 100_000)
        P = V[idx] + rng.uniform(-spread * h, spread * h, (100_000, 3))
        t_fast, (d, _, _) = best_of(lambda: point_mesh_distance(P, V, T), 1)
        sub = P[:200]
        A, B, C = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]

        def brute():
            return np.array([np.sqrt(((closest_point_on_triangles(p[None], A, B, C) - p) ** 2).sum(1)).min()
                             for p in sub])
        t_brute, db = best_of(brute, 1)
        assert np.allclose(db, d[:200], rtol=1e-9, atol=1e-12)
        t_brute_all = t_brute * len(P) / len(sub)
        rows.append([f"distance {name}", "100k pts x %d tris" % len(T), f"{t_fast:.2f} s",
                     f"brute force {t_brute_all:.0f} s (from 200 pts)", f"{t_brute_all / t_fast:.0f}x"])
        out[f"distance_{spread:g}h"] = {"seconds": t_fast, "brute_seconds_scaled": t_brute_all}
    for n in (100, 224):
        m = grid_mesh(torus, (0, 0), (0.25, 0.8), n, quads=False, noise=0.02)
        t_plane, f_plane = best_of(lambda: fit_surface(m, parametrization="plane"), 1)
        t_lscm, f_lscm = best_of(lambda: fit_surface(m, parametrization="lscm"), 1)
        hh = m.mean_edge_length
        for lab, t, f in (("plane", t_plane, f_plane), ("lscm", t_lscm, f_lscm)):
            rows.append([f"fit {lab}", f"{m.n_vertices} vertices, poles {f.surface.poles.shape[0]}x"
                         f"{f.surface.poles.shape[1]}", f"{t:.2f} s", "plane fit" if lab == "lscm" else "-",
                         f"{t / t_plane:.2f}x", ])
            out[f"fit_{lab}_{m.n_vertices}"] = {"seconds": t, "max_residual_h": f.fit_error.max / hh,
                                                "smoothing": f.smoothing}
    table(rows, ["what", "size", "time", "baseline", "ratio"])
    record("remesh_fit", out)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.1f} s")
