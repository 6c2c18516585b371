"""Clash-check benchmark (issue 12): 10,000 panels and 20,000 beams (closed torus net of 100
patches with 10 x 10 panels each, straight beams on every panel edge, no members).

Stages: boxes and candidate pairs from the box index (sweep along x), separating face planes
(numpy), OCCT Boolean common on the pairs left.  Baselines measured in the same run: the
all-pairs box test on a subset (the index's speed-up on it), and the Boolean on every candidate
pair of a sample (what the separating planes save).

Run: ``python bench/bench_clashes.py [--quick]`` (prints a table, writes bench/results.json
key "clashes").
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
from cyclidic_cad.fabrication import FabricationModel, FabricationSpec, panel_layout  # noqa: E402
from cyclidic_cad.fabrication.clashes import candidate_pairs, separated, solid_index  # noqa: E402


def main(quick: bool = False):
    from cyclidic_cad.occ.clashes import check_clashes, common_volume
    from cyclidic_cad.occ import solids as S

    n = 5 if quick else 10
    net = CyclidicNet.natural(primitives.torus(R=30.0, r=10.0, nu=10, nv=10))
    lay = panel_layout(net, counts=n)
    spec = FabricationSpec(panel_thickness=0.03, beams="all", beam_height=0.25, beam_width=0.06, members=False)
    fm = FabricationModel(lay, spec)
    t_index, (idx, pairs) = best_of(lambda: (lambda i: (i, candidate_pairs(i.lo, i.hi, pad=1e-9 * 80)))(
        solid_index(fm)), 3)
    # baseline: all pairs of boxes on a subset, against the index on the same subset
    sub = np.random.default_rng(0).choice(len(idx), size=min(3000, len(idx)), replace=False)
    lo, hi = idx.lo[sub], idx.hi[sub]

    def all_pairs():
        meet = np.all((lo[:, None] <= hi[None]) & (lo[None] <= hi[:, None]), axis=2)
        return np.argwhere(np.triu(meet, 1))

    t_all, ap = best_of(all_pairs, 3)
    t_sub, sp = best_of(lambda: candidate_pairs(lo, hi), 3)
    assert len(ap) == len(sp)
    t_sep, sep = best_of(lambda: separated(fm, idx, pairs, 1e-9 * 80), 1)
    # Booleans on every candidate pair of a sample: the cost the separating planes avoid
    sample = pairs[np.random.default_rng(1).choice(len(pairs), size=min(300, len(pairs)), replace=False)]

    def shape(i):
        k, j = idx.kind[i], int(idx.local[i])
        return S.planar_solid(fm.panels if k == "panels" else fm.beams, j)

    t0 = time.perf_counter()
    for i, j in sample.tolist():
        common_volume(shape(i), shape(j))
    t_bool = (time.perf_counter() - t0) / len(sample)
    t0 = time.perf_counter()
    rep = check_clashes(fm)
    t_check = time.perf_counter() - t0
    res = {
        "panels": len(fm.panels), "beams": len(fm.beams), "solids": len(idx), "candidate_pairs": int(len(pairs)),
        "separated_pairs": int(sep.sum()), "boolean_pairs": rep.boolean_pairs,
        "overlapping_pairs": rep.overlapping_pairs, "total_overlap_volume": rep.total_volume,
        "index_s": t_index, "separating_planes_s": t_sep, "check_clashes_s": t_check,
        "boolean_per_pair_s": t_bool, "all_booleans_estimate_s": t_bool * len(pairs),
        "subset_solids": int(len(sub)), "subset_all_pairs_s": t_all, "subset_index_s": t_sub,
        "index_speedup_on_subset": t_all / t_sub, "check_speedup_vs_all_booleans": t_bool * len(pairs) / t_check,
    }
    rows = [[k, f"{v:.4g}" if isinstance(v, float) else v] for k, v in res.items()]
    table(rows, ["quantity", "value"])
    if not quick:
        record("clashes", res)
    return res


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
