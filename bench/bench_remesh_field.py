"""Whole-roof remeshing benchmark: a roof of about 2,000 triangles, remeshed through its principal
cross field, against the curvature-line tracer on the same input in the same run (issue 23).

Stages timed: fit (the smooth B-spline of the mesh), cross field (one sparse solve), the
parametrisation on the grid cut open from the singularities, the lattice quads, the polish onto the
curvature lines, circularize, net.  Irregular vertices are not made (the mesh is cut open from each
singularity to the outline instead), so there is no openings stage to time.  The ratio is the cross
field's fit..net time over the tracer's on the same input, with the coverage of each: the tracer is
often faster per run but covers a strip.

Inputs: z = 2x^2 + y^2 over a 6 x 4.5 rectangle as 2,048 triangles (two umbilics inside; made here),
and, when ``../shared/data/real`` is present, the gridshell roofs Botanic.ply (1,691 triangles) and
Dolphin.ply (1,400), made by other people.

Run: ``python bench/bench_remesh_field.py`` (prints a table, writes bench/results.json key
"remesh_field").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402

from cyclidic_cad.remesh import PolygonMesh, RemeshError, fit_surface, read_mesh, remesh  # noqa: E402

REAL = os.path.join(os.path.dirname(os.path.dirname(HERE)), "shared", "data", "real")


def paraboloid_roof(nx=33, ny=33):
    """2 (nx - 1)(ny - 1) triangles of z = (2x^2 + y^2) / 5 on [-3, 3] x [-2.25, 2.25]."""
    x, y = np.meshgrid(np.linspace(-3, 3, nx), np.linspace(-2.25, 2.25, ny), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), (2 * x * x + y * y).ravel() / 5], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    T = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return PolygonMesh(V, list(T), name="paraboloid roof")


def run(mesh, method):
    t0 = time.perf_counter()
    fitted = fit_surface(mesh)
    t_fit = time.perf_counter() - t0
    try:
        r = remesh(fitted.surface, mesh.mean_edge_length, method=method)
    except RemeshError as exc:
        return {"error": str(exc)[:120], "fit_s": t_fit}
    T = dict(r.timings)
    core = t_fit + T["principal_mesh"] + T["circularize"] + T["net"]
    return {"faces": int(r.mesh.n_faces), "coverage": r.principal.coverage, "fit_s": t_fit, "core_s": core,
            "timings_s": T, "field_timings_s": r.principal.notes.get("timings_s"),
            "singularities": r.principal.notes.get("singularities"), "deviation": r.deviation.max_relative}


def main():
    inputs = [paraboloid_roof()]
    for name in ("Botanic.ply", "Dolphin.ply"):
        path = os.path.join(REAL, name)
        if os.path.exists(path):
            inputs.append(read_mesh(path))
    rows, rec = [], {}
    for mesh in inputs:
        f = run(mesh, "field")
        t = run(mesh, "trace")
        name = f"{mesh.name} ({mesh.n_faces} triangles)"
        for label, res in (("cross field", f), ("traced lines", t)):
            if "error" in res:
                rows.append([name, label, "refused", "", res["error"]])
                continue
            st = res["field_timings_s"] or {}
            stages = ", ".join(f"{k} {v:.2f}" for k, v in st.items()) if st else \
                f"trace {res['timings_s']['principal_mesh']:.2f}"
            rows.append([name, label, f"{res['core_s']:.2f} s", f"{res['faces']} faces, coverage {res['coverage']:.3f}",
                         f"fit {res['fit_s']:.2f}, {stages}, circularize {res['timings_s']['circularize']:.2f}, "
                         f"net {res['timings_s']['net']:.2f}"])
        if "error" not in f and "error" not in t:
            rows.append([name, "ratio", f"{f['core_s'] / t['core_s']:.2f}x the tracer's time",
                         f"{f['coverage'] / max(t['coverage'], 1e-9):.2f}x its coverage", ""])
        rec[mesh.name] = {"field": f, "trace": t}
    table(rows, ["input", "method", "fit..net", "result", "stages (s)"])
    record("remesh_field", rec)


if __name__ == "__main__":
    main()
