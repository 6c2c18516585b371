"""Core benchmark: a cyclidic net and its exact patches on a 100 x 100 torus grid.

Target (issue 2): 10,000 patches in under 0.2 s on one core.  Baseline measured in the same run:
the scalar closed-form construction of ``reference.py``, one face at a time.

Run: ``python bench/bench_core.py`` (prints a table, writes bench/results.json key "core").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import best_of, record, table  # noqa: E402
from reference import patch_closed_form  # noqa: E402

from cyclidic_cad import CyclidicNet, fair, primitives  # noqa: E402
from cyclidic_cad.fairness import FairnessEnergy  # noqa: E402


def main():
    mesh = primitives.torus(R=3, r=1, nu=100, nv=100)
    m = mesh.n_faces

    def build():
        net = CyclidicNet.natural(mesh)
        return net, net.patches

    t_net, (net, ps) = best_of(build, 5)

    def patches_only():
        from cyclidic_cad.patches import PatchSet, cyclide_control_nets
        return PatchSet(*cyclide_control_nets(mesh.quads, net.t1, net.t2))

    t_patch, _ = best_of(patches_only, 5)
    # baseline: per-face scalar closed forms (a sample of faces, scaled to all)
    sample = np.arange(0, m, 10)
    q, t1, t2 = mesh.quads, net.t1, net.t2
    t0 = time.perf_counter()
    ref = [patch_closed_form(q[i], t1[i], t2[i]) for i in sample]
    t_ref = (time.perf_counter() - t0) * m / len(sample)
    err = max(np.abs(ref[k][1] - ps.weights[i]).max() for k, i in enumerate(sample))
    E = FairnessEnergy(mesh, net.transport, net.frame.face, net.frame.corner(mesh))
    t_energy, _ = best_of(lambda: E.energy_of_seed(net.seed_matrix), 20)
    small = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=10, nv=8, u_range=(0, 2), v_range=(0, 2)))
    t_fair, res = best_of(lambda: fair(small), 1)
    rows = [
        ["net + patches, 10,000 faces (validate, transport, control nets)", f"{t_net * 1e3:.1f} ms",
         f"{t_net / m * 1e6:.2f} us/patch", "target < 200 ms"],
        ["control nets only (vectorised)", f"{t_patch * 1e3:.1f} ms", f"{t_patch / m * 1e6:.2f} us/patch", ""],
        ["baseline: scalar closed forms, per face", f"{t_ref * 1e3:.0f} ms", f"{t_ref / m * 1e6:.1f} us/patch",
         f"ratio {t_ref / t_patch:.0f}x"],
        ["fairness energy, 20,000 edges", f"{t_energy * 1e6:.0f} us", "", ""],
        [f"fair(): 80-face net, {res.iterations} BFGS iterations", f"{t_fair * 1e3:.0f} ms",
         f"F {res.energy_before:.4g} -> {res.energy_after:.4g}", ""],
    ]
    table(rows, ["step", "time", "per item", "note"])
    print(f"closed forms vs homogeneous rule, weights: max diff {err:.2e}")
    record("core", {"faces": m, "net_and_patches_s": t_net, "control_nets_s": t_patch,
                    "baseline_scalar_s": t_ref, "speedup_vs_scalar": t_ref / t_patch,
                    "target_met": t_net < 0.2, "energy_eval_s": t_energy, "fair_s": t_fair,
                    "fair_iterations": res.iterations, "closed_form_weight_diff": float(err)})


if __name__ == "__main__":
    main()
