"""Forked worker processes that die quietly when their pool ends them.

A forked worker inherits its parent's signal handlers.  The command line installs handlers that
turn SIGTERM, SIGINT and SIGHUP into an exception (:func:`cyclidic_cad.cli.safety.handle_signals`,
so that a build cleans up after itself); inherited by a pool worker, that handler turned the
SIGTERM of ``Pool.terminate()`` (the end of every ``with Pool(...)`` block) into a traceback on
standard error whenever the worker was waiting for a task.  :func:`fork_pool` gives workers the
default action for SIGTERM and SIGHUP (end at once, silently) and ignores SIGINT in them (Ctrl-C
reaches the whole process group; the parent handles it and ends its pool).

>>> with fork_pool(1) as pool:
...     pool.map(abs, [-1, 2, -3])
[1, 2, 3]
"""
from __future__ import annotations

import signal

__all__ = ["fork_pool", "quiet_worker"]


def quiet_worker() -> None:
    """Pool initializer: the default action for SIGTERM and SIGHUP, SIGINT ignored."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def fork_pool(processes: int):
    """A ``multiprocessing`` pool of ``processes`` forked workers (copy-on-write: they see the
    parent's objects as they were at the fork) initialised by :func:`quiet_worker`."""
    import multiprocessing as mp
    return mp.get_context("fork").Pool(int(processes), initializer=quiet_worker)
