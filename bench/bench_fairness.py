"""Fairness benchmark (issue 13): the global fair() against the BFGS it replaced.

For each net, from 4 random starting frames: energy reached and time per call of ``fair()``
(scan + Newton, 3 degrees of freedom) and of the baseline measured in the same run
(``_fair_bfgs_baseline``: the previous fair(), BFGS with finite differences on two angles from 6
starts), against a brute-force reference (40,000 random rotations, exact energy, the best one
polished by Nelder–Mead).  Targets: <= 50 ms for a 20 x 20 net, <= 1 s for 10,000 patches.

Run: ``python bench/bench_fairness.py`` (prints a table, writes bench/results.json key "fairness").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402

from cyclidic_cad import CyclidicNet, Frame, primitives  # noqa: E402
from cyclidic_cad.fairness import FairnessEnergy, _fair_bfgs_baseline, fair  # noqa: E402
from cyclidic_cad.mobius import invert_mesh  # noqa: E402


def random_rotations(n, rng):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def reference_optimum(net, n=40000, seed=0):
    """Brute force: exact energy of ``n`` random seed rotations (arcs < 180 deg), the best
    polished by Nelder–Mead on the rotation vector."""
    from scipy.optimize import minimize
    from scipy.spatial.transform import Rotation
    mesh = net.mesh
    E = FairnessEnergy(mesh, net.transport, net.frame.face, net.frame.corner(mesh))
    Rs = random_rotations(n, np.random.default_rng(seed))
    best, bestR = np.inf, None
    for i in range(0, n, 2000):
        c = np.einsum("ei,kij,ej->ke", E.g, Rs[i:i + 2000], E.b)
        a = np.arccos(np.clip(c, -1, 1))
        e = np.where(c.min(axis=1) > 0, (4 * a * np.sin(a) / E.d).sum(axis=1), np.inf)
        j = int(np.argmin(e))
        if e[j] < best:
            best, bestR = e[j], Rs[i + j]

    def f(v):
        R = Rotation.from_rotvec(v).as_matrix() @ bestR
        c = np.einsum("ei,ij,ej->e", E.g, R, E.b)
        return E.energy_of_seed(R) if c.min() > 0 else np.inf
    r = minimize(f, np.zeros(3), method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
    return float(min(best, r.fun))


def random_starts(mesh, k, seed):
    rng = np.random.default_rng(seed)
    Rs = random_rotations(k, rng)
    return [CyclidicNet(mesh, Frame(0, int(mesh.faces[0, 0]), R[:, 2], R[:, 0])) for R in Rs]


def timed(fn, net):
    t = time.perf_counter()
    res = fn(net)
    return time.perf_counter() - t, res


def main():
    cases = [
        ("torus patch 20x20", primitives.torus(R=3, r=1, nu=20, nv=20, u_range=(0, 2.0), v_range=(0.2, 2.2)), True),
        ("inverted torus 12x10", invert_mesh(primitives.torus(R=3, r=1, nu=12, nv=10, u_range=(0, 2.0),
                                                              v_range=(0.2, 2.2)), (5, 1, 0.5), 4.0), True),
        ("cone frustum 10x6", primitives.cone(1.0, 0.5, 1.0, nu=10, nv=6, u_range=(0, 2.0)), True),
        ("torus patch 100x100 (10,000 patches)",
         primitives.torus(R=3, r=1, nu=100, nv=100, u_range=(0, 2.0), v_range=(0.2, 2.2)), False),
    ]
    rows, out = [], {}
    for name, mesh, with_ref in cases:
        starts = random_starts(mesh, 4 if with_ref else 2, seed=1)
        fair(starts[0])  # warm-up (imports, caches)
        new = [timed(fair, s) for s in starts]
        base = [timed(_fair_bfgs_baseline, s) for s in starts[: 4 if with_ref else 1]]
        ref = reference_optimum(starts[0]) if with_ref else float("nan")
        e_new = np.array([r.energy_after for _, r in new])
        e_base = np.array([r.energy_after for _, r in base])
        t_new = float(np.median([t for t, _ in new]))
        t_base = float(np.median([t for t, _ in base]))
        scan = float(np.median([r.timings["scan"] for _, r in new]))
        polish = float(np.median([r.timings["polish"] for _, r in new]))
        spread = float(e_new.max() / e_new.min() - 1)
        rows.append([name, f"{ref:.6g}", f"{e_new.min():.6g}..{e_new.max():.6g}", f"{spread:.1e}",
                     f"{t_new * 1e3:.0f} ms (scan {scan * 1e3:.0f}, polish {polish * 1e3:.0f})",
                     f"{e_base.max():.6g}", f"{t_base * 1e3:.0f} ms", f"{t_base / t_new:.1f}x"])
        out[name] = {"faces": mesh.n_faces, "reference_optimum": ref, "fair_energies": e_new.tolist(),
                     "fair_spread": spread, "fair_s": t_new, "scan_s": scan, "polish_s": polish,
                     "fair_iterations": [r.iterations for _, r in new], "rival_gap": new[0][1].rival_gap,
                     "baseline_energies": e_base.tolist(), "baseline_s": t_base, "speedup": t_base / t_new,
                     "fair_vs_reference": float(e_new.max() / ref - 1) if with_ref else None,
                     "baseline_vs_reference": float(e_base.max() / ref) if with_ref else None}
    table(rows, ["net", "brute-force optimum", "fair() from random starts", "spread", "fair() time / call",
                 "baseline worst", "baseline time", "speedup"])
    small, big = out["torus patch 20x20"], out["torus patch 100x100 (10,000 patches)"]
    targets = {"20x20_le_50ms": small["fair_s"] <= 0.05, "10k_le_1s": big["fair_s"] <= 1.0}
    print("targets:", targets)
    record("fairness", {"cases": out, "targets_met": targets})


if __name__ == "__main__":
    main()
