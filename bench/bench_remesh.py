"""Principal remeshing benchmark: remesh + circularize + net of a result of about 10,000 faces.

Target (issue 10): <= 30 s on this machine, with the stages timed.  Baseline measured in the
same run: building the natural net of a 100 x 100 torus grid (10,000 patches) from an exactly
circular mesh, i.e. what the net alone costs; the ratio says how much the remeshing adds.

Two inputs: Enneper's surface given as a Python callable parametrised 25 deg off its curvature
lines (derivatives by finite differences), and the same region as a bicubic B-spline surface
(exact derivatives), the kind of surface a STEP face gives.

Run: ``python bench/bench_remesh.py`` (prints a table, writes bench/results.json key "remesh").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import best_of, record, table  # noqa: E402

from cyclidic_cad import CyclidicNet, primitives  # noqa: E402
from cyclidic_cad.remesh import BSplineSurface, FunctionSurface, remesh  # noqa: E402


def enneper(u, v, alpha=np.radians(25)):
    a = np.cos(alpha) * u - np.sin(alpha) * v
    b = np.sin(alpha) * u + np.cos(alpha) * v
    return np.stack([a - a ** 3 / 3 + a * b ** 2, b - b ** 3 / 3 + b * a ** 2, a ** 2 - b ** 2], -1)


def bspline_of(f, dom, n=24):
    """A clamped bicubic B-spline interpolating ``f`` on an ``n x n`` grid (scipy)."""
    from scipy.interpolate import make_interp_spline
    u = np.linspace(*dom[0], n)
    v = np.linspace(*dom[1], n)
    U, V = np.meshgrid(u, v, indexing="ij")
    P = f(U.ravel(), V.ravel()).reshape(n, n, 3)
    su = make_interp_spline(u, P, k=3, axis=0)
    C = su.c                                                  # (n, n, 3) along u
    sv = make_interp_spline(v, C, k=3, axis=1)
    return BSplineSurface(sv.c, su.t, sv.t, 3, 3, name="enneper B-spline")


def main():
    dom = ((-0.7, 0.7), (-0.7, 0.7))
    target = 0.0135
    rows, rec = [], {}
    base_mesh = primitives.torus(R=3, r=1, nu=100, nv=100)
    t_base, _ = best_of(lambda: CyclidicNet.natural(base_mesh).patches, 3)
    rows.append(["baseline: natural net of a 100x100 torus (10,000 patches)", f"{t_base:.2f} s", "", "1.0x"])
    for label, surf in (("callable", FunctionSurface(enneper, dom, name="enneper")),
                        ("B-spline", bspline_of(enneper, dom))):
        t0 = time.perf_counter()
        r = remesh(surf, target=target)
        wall = time.perf_counter() - t0
        T = r.timings
        core = T["principal_mesh"] + T["circularize"] + T["net"]
        rows.append([f"{label}: remesh + circularize + net, {r.mesh.n_faces} faces",
                     f"{core:.2f} s", f"trace {T['principal_mesh']:.2f} s, circularize {T['circularize']:.2f} s, "
                     f"net {T['net']:.2f} s", f"{core / t_base:.0f}x baseline"])
        rows.append([f"{label}: deviation (both ways)", f"{T['deviation']:.2f} s",
                     f"max {r.deviation.max_relative:.2e} of size", ""])
        rec[label] = {"faces": int(r.mesh.n_faces), "remesh_circularize_net_s": core, "wall_s": wall,
                      "timings_s": dict(T), "deviation_max_relative": r.deviation.max_relative,
                      "coverage": r.principal.coverage, "target_met": core <= 30.0,
                      "ratio_to_baseline": core / t_base}
    table(rows, ["step", "time", "stages", "note"])
    record("remesh", {"baseline_net_10k_s": t_base, **rec})


if __name__ == "__main__":
    main()
