"""Benchmark: a ~20,000-element shell model of the Marignane hangar meshed (gmsh on the exact OCCT
faces) and solved (CalculiX, linear static, self-weight), stages timed; baseline in the same run: the
same model at about 1/10 of the elements.  Ratios: time per element of the large model over the
baseline's (1.0 = linear scaling).

Run: ``python bench/bench_structure.py`` (prints a table, merges key "structure" into bench/results.json).
"""
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _results import record, table  # noqa: E402

from cyclidic_cad import CyclidicNet, designs  # noqa: E402
from cyclidic_cad.occ.fem_mesh import shell_mesh  # noqa: E402
from cyclidic_cad.structure import AnalysisSpec, Gravity, Material, Support, solve  # noqa: E402


def run(h):
    t0 = time.perf_counter()
    spec_net = designs.build("marignane_hangar").spec
    net = CyclidicNet(spec_net.mesh, spec_net.frame, spec_net.creases)
    t_net = time.perf_counter() - t0
    spec = AnalysisSpec(Material(3e10, 0.2, 2500.0), thickness=0.08, element_size=h, loads=[Gravity()],
                        supports=[Support.fixing(["ux", "uy", "uz"], grid=["u_min", "u_max"])])
    model = shell_mesh(net, h)
    res = solve(model, spec, net.mesh, threads=int(os.environ.get("CCX_THREADS", "1")))
    T = {"net": t_net, **res.timings}
    T["total"] = sum(T.values())
    return model.n_elements, T, res


def main():
    target = int(os.environ.get("BENCH_ELEMENTS", "20000"))
    h_base = 3.0 * math.sqrt(1440 / (target / 10))   # 1440 elements at h = 3 m
    nb, Tb, rb = run(h_base)
    # elements grow like 1 / h^2, in steps (whole elements per chain of patch sides): refine h until there
    # are at least `target` elements (meshing only; the timed run follows)
    h_big = h_base * math.sqrt(nb / target)
    s = designs.build("marignane_hangar").spec
    net = CyclidicNet(s.mesh, s.frame, s.creases)
    for _ in range(6):
        n = shell_mesh(net, h_big).n_elements
        if n >= target:
            break
        h_big *= 0.97 * math.sqrt(n / target)
    n, T, r = run(h_big)
    stages = [k for k in T if k in Tb]
    rows = [[k, f"{Tb[k]:.3f}", f"{T[k]:.3f}", f"{(T[k] / n) / (Tb[k] / nb):.2f}" if Tb[k] > 0 else "-"]
            for k in stages]
    print(f"baseline {nb} elements (h = {h_base:.3g} m), large {n} elements (h = {h_big:.3g} m)")
    table(rows, ["stage", "baseline s", "large s", "per-element ratio"])
    print(f"max displacement {r.max_displacement:.4g} m (baseline {rb.max_displacement:.4g} m), "
          f"imbalance {r.imbalance:.2g}")
    record("structure", {"baseline_elements": nb, "elements": n, "baseline_s": Tb, "large_s": T,
                         "per_element_ratio": {k: (T[k] / n) / (Tb[k] / nb) for k in stages if Tb[k] > 0},
                         "max_displacement": r.max_displacement, "baseline_max_displacement": rb.max_displacement,
                         "imbalance": r.imbalance})


if __name__ == "__main__":
    main()
