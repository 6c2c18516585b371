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


#: the signals a worker takes the default action for (SIGINT: ignored)
_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP", "SIGINT") if hasattr(signal, n))


def quiet_worker() -> None:
    """Pool initializer: the default action for SIGTERM and SIGHUP, SIGINT ignored, then the
    signals :func:`fork_pool` blocked unblocked (one that arrived meanwhile acts now)."""
    for s in _SIGNALS:
        signal.signal(s, signal.SIG_IGN if s == signal.SIGINT else signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)


def fork_pool(processes: int):
    """A ``multiprocessing`` pool of ``processes`` forked workers (copy-on-write: they see the
    parent's objects as they were at the fork) initialised by :func:`quiet_worker`.

    The pool is made with the termination signals blocked in this thread, so that its workers
    and its handler threads (which fork the workers that replace dead ones) start with them
    blocked: a signal that reaches a worker before its initializer has run waits for it instead
    of meeting the parent's handler.  This thread's mask is restored at once."""
    import multiprocessing as mp
    if not hasattr(signal, "pthread_sigmask"):
        return mp.get_context("fork").Pool(int(processes), initializer=quiet_worker)
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        return mp.get_context("fork").Pool(int(processes), initializer=quiet_worker)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
