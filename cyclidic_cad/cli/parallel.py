"""Per-solid stages over a process pool (issue 17): which solids a build checks, and checking them.

OCCT shapes do not pickle cheaply, so the workers never receive shapes: ``jobs - 1`` workers are
forked from the build (sharing its fabrication model, copy-on-write) and rebuild each solid they
check from its numpy description with the same deterministic builder
(:mod:`cyclidic_cad.occ.solids`), then run ``BRepCheck_Analyzer`` on it; the build's process
checks its share of the chunks on the shapes it built.  The result (the sorted list of invalid solids) does not depend
on the number of workers.  The check only concerns the OCCT solids a build makes for BREP, GLB
and STL files: the STEP file is written from the descriptions (:mod:`cyclidic_cad.exchange.step_records`)
and its solids are checked by re-reading it (:mod:`cyclidic_cad.cli.stepcheck`).

Which solids are checked (:func:`solid_sample`): every solid with ``--full-check``; otherwise in
each group every :data:`PLANAR_STRIDE`-th panel or beam (flat faces from one routine, whose
planarity and closure the fabrication model measured in numpy) and every
:data:`CURVED_STRIDE`-th member or node, counted from the first, and always the last.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import CyclidicInputError
from ..workers import fork_pool

__all__ = ["jobs_count", "solid_sample", "check_solids", "start_check_solids", "PendingCheck", "PLANAR_STRIDE",
           "CURVED_STRIDE"]

PLANAR_STRIDE = 16
CURVED_STRIDE = 4
#: fewer solids than this are checked in the build's own process (no pool)
MIN_PARALLEL = 256


def jobs_count(jobs) -> int:
    """Worker processes for ``--jobs`` (None: every core this process may run on)."""
    if jobs is None:
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except (AttributeError, OSError):
            return max(1, os.cpu_count() or 1)
    if int(jobs) < 1:
        raise CyclidicInputError(f"--jobs must be at least 1, got {jobs}", parameter="jobs")
    return int(jobs)


def solid_sample(n: int, group: str, full: bool = False) -> np.ndarray:
    """Indices ``0..n-1`` of the solids of ``group`` the build checks (see the module docstring)."""
    if full or n == 0:
        return np.arange(n)
    stride = PLANAR_STRIDE if group in ("panels", "beams") else CURVED_STRIDE
    return np.union1d(np.arange(0, n, stride), [n - 1])


_WORK: dict = {}


def _check_chunk(task):
    group, idx = task
    from ..occ.solids import is_valid
    obj, fn = _WORK[group]
    return group, [int(i) for i in idx if not is_valid(fn(obj, int(i)))], len(idx)


def check_solids(items, jobs: int = 1, full: bool = False, shapes: dict | None = None, progress=None) -> dict:
    """Check the solids of ``items: [(group, description, builder)]`` (``builder(description, i)``
    -> shape) picked by :func:`solid_sample`.  ``shapes``: ``{group: [built shapes]}``, checked
    directly when the work stays in this process (``jobs == 1`` or little to do).  Returns
    ``{"checked": int, "total": int, "invalid": [(group, index), ...] (sorted), "full": bool,
    "jobs": int}``."""
    from ..occ.solids import is_valid
    picks = [(g, obj, fn, solid_sample(len(obj), g, full)) for g, obj, fn in items]
    checked = int(sum(len(p) for *_, p in picks))
    invalid = []
    workers = jobs if checked >= MIN_PARALLEL else 1

    def here(tasks):  # in this process: the built shapes when given
        for g, idx in tasks:
            obj, fn = next((o, f) for gg, o, f, _ in picks if gg == g)
            built = (shapes or {}).get(g)
            for i in idx:
                if not is_valid(built[i] if built is not None else fn(obj, int(i))):
                    invalid.append((g, int(i)))
            if progress is not None:
                progress.advance(len(idx))
    tasks = [(g, chunk) for g, _, _, idx in picks for chunk in np.array_split(idx, max(1, len(idx) // 64))
             if len(chunk)]
    if workers <= 1:
        here(tasks)
    else:
        # this process checks every jobs-th chunk itself (no rebuild), jobs - 1 forked workers the rest
        mine, theirs = tasks[::workers], [t for k, t in enumerate(tasks) if k % workers]
        _WORK.clear()
        _WORK.update({g: (obj, fn) for g, obj, fn, _ in picks})
        try:
            with fork_pool(workers - 1) as pool:
                pending = pool.map_async(_check_chunk, theirs, chunksize=1)
                here(mine)
                for g, bad, n in pending.get():
                    invalid += [(g, i) for i in bad]
                    if progress is not None:
                        progress.advance(n)
        finally:
            _WORK.clear()
        order = {g: k for k, (g, *_rest) in enumerate(picks)}
        invalid.sort(key=lambda gi: (order[gi[0]], gi[1]))
    return {"checked": checked, "total": int(sum(len(o) for _, o, _ in items)), "invalid": invalid,
            "full": bool(full), "jobs": int(workers)}


class PendingCheck:
    """A solid check under way in forked workers while the build goes on (:func:`start_check_solids`);
    :meth:`result` waits for it and gives what :func:`check_solids` gives, :meth:`kill` stops it."""

    def __init__(self, result=None, pool=None, pending=None, picks=None, meta=None):
        self._result, self._pool, self._pending, self._picks, self._meta = result, pool, pending, picks, meta

    def result(self) -> dict:
        if self._result is None:
            try:
                invalid = [(g, i) for g, bad, _ in self._pending.get() for i in bad]
            finally:
                self.kill()
            order = {g: k for k, (g, *_rest) in enumerate(self._picks)}
            invalid.sort(key=lambda gi: (order[gi[0]], gi[1]))
            self._result = {**self._meta, "invalid": invalid}
        return self._result

    def kill(self):
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None
            _WORK.clear()


def start_check_solids(items, jobs: int = 1, full: bool = False, shapes: dict | None = None) -> PendingCheck:
    """:func:`check_solids` in the background: with ``jobs >= 2`` (and at least
    :data:`MIN_PARALLEL` solids to check) ``jobs - 1`` forked workers check every sampled solid
    (rebuilt from its description) while this process goes on, e.g. writing the STEP file; else the
    check runs here and now.  The result (sorted invalid solids) is the serial one."""
    picks = [(g, obj, fn, solid_sample(len(obj), g, full)) for g, obj, fn in items]
    checked = int(sum(len(p) for *_, p in picks))
    if jobs <= 1 or checked < MIN_PARALLEL:
        return PendingCheck(result=check_solids(items, 1, full, shapes))
    tasks = [(g, chunk) for g, _, _, idx in picks for chunk in np.array_split(idx, max(1, len(idx) // 64))
             if len(chunk)]
    _WORK.clear()
    _WORK.update({g: (obj, fn) for g, obj, fn, _ in picks})
    pool = fork_pool(jobs - 1)
    meta = {"checked": checked, "total": int(sum(len(o) for _, o, _ in items)), "full": bool(full),
            "jobs": int(jobs), "background": True}
    pending = pool.map_async(_check_chunk, tasks, chunksize=1)
    pool.close()  # the workers exit when the check is done, not when the build collects it
    return PendingCheck(pool=pool, pending=pending, picks=picks, meta=meta)
