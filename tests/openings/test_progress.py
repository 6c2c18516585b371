"""Progress of a long openings build (issue 25, item 3): the optimiser reports every iteration,
and the command line turns it into one updated line with a time estimate (on a terminal)."""
import io

import numpy as np

from cyclidic_cad.cli.progress import iterations, status
from cyclidic_cad.openings import build_openings
from cyclidic_cad.openings.testmeshes import torus_corner3


def test_every_iteration_is_reported_in_order():
    seen = []
    r = build_openings(torus_corner3(), caps="sphere", progress=lambda *a: seen.append(a))
    assert r.net is not None
    assert [s[0] for s in seen] == list(range(1, len(r.optimize.history) + 1))
    assert all(s[1] == 300 for s in seen)                        # build_openings' budget
    t = np.array([s[3] for s in seen])
    assert np.all(np.diff(t) >= 0) and np.all(np.isfinite([s[2] for s in seen]))
    assert seen[-1][2] < seen[0][2]                               # the residual came down


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_status_line_shows_the_iterations_with_an_estimate_and_clears_itself():
    out = _Terminal()
    with status("circularizing", stream=out) as note:
        note.update(iterations(3, 300, 1e-3, 6.0))
    text = out.getvalue()
    assert "circularizing: iteration 3 of at most 300, residual 1.0e-03, 6 s (2.0 s each: at most 594 s more)" in text
    assert text.endswith("\r") and text.rstrip("\r").split("\r")[-1].strip() == ""   # the line is cleared
    quiet = io.StringIO()                                          # not a terminal: nothing at all
    with status("circularizing", stream=quiet) as note:
        note.update("x")
    assert quiet.getvalue() == ""
