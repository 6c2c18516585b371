"""Design sweeps on Dask: every design point is one task (build the net, mesh, solve), run on a
local cluster of worker processes (default) or on an existing Dask scheduler.

A failing point is recorded (``status = "failed"``, ``error``) and the sweep goes on.  Results are
one row per point: the parameters, ``max_displacement``, ``max_vertical_deflection``,
``buckling_factor_1`` ..., ``imbalance``, timings, ``status``.  ``dask.distributed``, pandas,
pyarrow and matplotlib are imported here only when a sweep runs (the ``structure`` extra).

>>> grid_points({"R": parse_range("R", "10:12:3"), "crease_deg": parse_range("crease_deg", "20,30")})[:3]
[{'R': 10.0, 'crease_deg': 20}, {'R': 10.0, 'crease_deg': 30}, {'R': 11.0, 'crease_deg': 20}]
>>> len(grid_points({"R": [10.0, 11.0, 12.0], "crease_deg": [20, 30]}))
6
"""
from __future__ import annotations

import itertools
import math
import os
import sys
import time

import numpy as np

from .spec import StructureInputError

__all__ = ["parse_range", "grid_points", "run_sweep", "write_table", "plot_sweep", "DERIVED"]


def _marignane_crease(value, params):
    """``crease_deg`` of the Marignane hangar: the valley angle phi between neighbouring shells for
    the same span and rise; the cross-section arc of chord ``w`` meeting its neighbour at phi has
    sagitta ``w / 2 * tan(phi / 4)`` (0 deg is taken as a 1 mm wave: the template needs a torus)."""
    from .. import designs
    w = float(params.get("shell_width", designs.get("marignane_hangar").defaults()["shell_width"]))
    f = w / 2 * math.tan(math.radians(float(value)) / 4)
    return {"wave_depth": max(f, 1e-3)}


# template -> {derived parameter: function(value, other parameters) -> template parameters}
DERIVED = {"marignane_hangar": {"crease_deg": _marignane_crease}}


def parse_range(name: str, text: str) -> list:
    """``a:b:n`` (n values from a to b), ``v1,v2,...`` or one value."""
    text = str(text).strip()
    try:
        if text.count(":") == 2:
            a, b, n = text.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            return [float(x) for x in np.linspace(float(a), float(b), n)]
        return [_value(x) for x in text.split(",")]
    except ValueError:
        raise StructureInputError(f"--set {name}={text}: give a value, v1,v2,... or start:stop:count",
                                  parameter=name) from None


def _value(x):
    x = x.strip()
    try:
        return int(x)
    except ValueError:
        return float(x) if x.replace(".", "", 1).replace("e", "", 1).replace("-", "").replace("+", "").isdigit() \
            else x


def grid_points(ranges: dict) -> list:
    """Every combination of the ranges: a list of ``{name: value}``."""
    names = list(ranges)
    return [dict(zip(names, combo)) for combo in itertools.product(*(ranges[n] for n in names))]


def template_parameters(template: str, point: dict) -> dict:
    """The template's own parameters for a design point (derived ones converted)."""
    out = {k: v for k, v in point.items() if k not in DERIVED.get(template, {})}
    for k, fn in DERIVED.get(template, {}).items():
        if k in point:
            out.update(fn(point[k], out))
    return out


def run_sweep(task, points: list, *args, scheduler: str | None = None, workers: int = 2,
              threads_per_worker: int = 1, progress=None) -> list:
    """Run ``task(point, *args) -> dict`` for every point on Dask; returns the rows in point order.

    ``scheduler``: address of an existing Dask scheduler (``tcp://host:8786``); by default a
    ``LocalCluster`` of ``workers`` processes is started and closed.  ``progress``: a stream for one
    line per finished point.  An exception inside a task becomes a row with ``status = "failed"``.
    """
    from dask.distributed import Client, LocalCluster, as_completed
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
    rows = [None] * len(points)
    t0 = time.perf_counter()
    try:
        futures = {client.submit(_safe, task, p, *args, key=f"point-{i}-{os.getpid()}-{time.time_ns()}", pure=False): i
                   for i, p in enumerate(points)}
        done = 0
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # a worker died: still one row
                row = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
            rows[i] = {"point": i, **points[i], **row}
            done += 1
            if progress is not None:
                st = rows[i].get("status")
                progress.write(f"[{done}/{len(points)}] point {i} {points[i]}: {st}"
                               f"{'' if st == 'ok' else ': ' + str(rows[i].get('error'))}"
                               f" ({time.perf_counter() - t0:.1f} s)\n")
                progress.flush()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return rows


def _safe(task, point, *args):
    t0 = time.perf_counter()
    try:
        row = task(point, *args)
        row.setdefault("status", "ok")
    except Exception as exc:  # noqa: BLE001 - recorded per point
        row = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
    row["seconds"] = time.perf_counter() - t0
    return row


def write_table(rows: list, path_stem: str) -> dict:
    """``STEM.csv`` and ``STEM.parquet`` (pandas/pyarrow), atomically; returns the paths."""
    import pandas as pd
    from ..atomic import atomic_path
    df = pd.DataFrame(rows)
    out = {}
    with atomic_path(path_stem + ".csv") as tmp:
        df.to_csv(tmp, index=False)
    out["csv"] = path_stem + ".csv"
    with atomic_path(path_stem + ".parquet") as tmp:
        df.to_parquet(tmp, index=False)
    out["parquet"] = path_stem + ".parquet"
    return out


def plot_sweep(rows: list, x: str, path: str, columns=("max_vertical_deflection", "buckling_factor_1")) -> str:
    """One panel per column against ``x`` (failed points left out); PNG, atomically."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from ..atomic import atomic_path
    ok = [r for r in rows if r.get("status") == "ok"]
    cols = [c for c in columns if any(c in r and r[c] is not None for r in ok)]
    fig, axes = plt.subplots(1, max(1, len(cols)), figsize=(4.2 * max(1, len(cols)), 3.2), dpi=100)
    axes = np.atleast_1d(axes)
    for ax, c in zip(axes, cols):
        xs = [r[x] for r in ok if r.get(c) is not None]
        ys = [r[c] for r in ok if r.get(c) is not None]
        ax.plot(xs, ys, "o-")
        ax.set_xlabel(x)
        ax.set_ylabel(c)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use cyclidic-cad sweep")
