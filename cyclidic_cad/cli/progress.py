"""A dependency-free progress bar on stderr, shown only when stderr is a terminal.

>>> import io
>>> from cyclidic_cad.cli.progress import Progress
>>> with Progress("solids", 10, stream=io.StringIO()) as bar:   # not a terminal: silent
...     for i in range(10):
...         bar.advance()
"""
from __future__ import annotations

import sys
import time

__all__ = ["Progress", "status", "iterations"]


class Progress:
    """``with Progress(label, total) as bar: ... bar.advance()``; redraws at most 20 times a
    second with ``\\r``; clears its line at the end."""

    def __init__(self, label: str, total: int, stream=None, enabled: bool | None = None, width: int = 30):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = (hasattr(self.stream, "isatty") and self.stream.isatty()) if enabled is None else enabled
        self.label, self.total, self.width = label, max(int(total), 1), width
        self.done = 0
        self._last = 0.0
        self._t0 = time.perf_counter()

    def __enter__(self):
        self._draw(force=True)
        return self

    def advance(self, n: int = 1):
        self.done += n
        self._draw()

    def _draw(self, force=False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.05 and self.done < self.total:
            return
        self._last = now
        frac = min(self.done / self.total, 1.0)
        fill = int(round(frac * self.width))
        bar = "#" * fill + "." * (self.width - fill)
        self.stream.write(f"\r{self.label:<14s} [{bar}] {100 * frac:5.1f}% {self.done}/{self.total} "
                          f"{now - self._t0:6.1f}s")
        self.stream.flush()

    def __exit__(self, *exc):
        if self.enabled:
            self.stream.write("\r" + " " * (self.width + 60) + "\r")
            self.stream.flush()
        return False


class status:
    """``with status("writing STEP"):`` — a one-line note while a step without sub-steps runs."""

    def __init__(self, label: str, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label = label

    def __enter__(self):
        self._width = len(self.label) + 8
        if self.enabled:
            self.stream.write(f"\r{self.label} ...")
            self.stream.flush()
        return self

    def update(self, text: str) -> None:
        """Show ``label: text`` on the line instead (a long step's progress)."""
        if self.enabled:
            line = f"{self.label}: {text}"
            self.stream.write("\r" + line.ljust(self._width))
            self._width = max(self._width, len(line))
            self.stream.flush()

    def __exit__(self, *exc):
        if self.enabled:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
        return False


def iterations(it: int, budget: int, residual: float, seconds: float) -> str:
    """An iterative solver's progress with a time estimate (the budget's upper bound at the
    average time per iteration so far).

    >>> iterations(12, 300, 3.2e-6, 24.0)
    'iteration 12 of at most 300, residual 3.2e-06, 24 s (2.0 s each: at most 576 s more)'
    """
    each = seconds / max(it, 1)
    return (f"iteration {it} of at most {budget}, residual {residual:.1e}, {seconds:.0f} s "
            f"({each:.1f} s each: at most {each * max(budget - it, 0):.0f} s more)")
