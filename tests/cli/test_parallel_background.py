"""Issue 17: the solid check runs in forked workers while the build writes STEP, and gives the
serial result; the files of a build with 1 and 2 jobs hold the same entities and parts in the same order."""
from __future__ import annotations

import json
import re

import pytest

from cyclidic_cad.cli import main
from cyclidic_cad.cli import parallel as P
from cyclidic_cad.cli.stepcheck import StepStructure
from cyclidic_cad.occ import solids as S

from .test_parallel import _broken, _grid_net, fab  # noqa: F401  (fab: the module fixture)


@pytest.mark.parametrize("full", [True, False])
def test_background_check_is_the_serial_check(fab, full, monkeypatch):  # noqa: F811
    monkeypatch.setattr(P, "MIN_PARALLEL", 1)  # use the workers even for this small model
    items = [("beams", fab.beams, _broken), ("panels", fab.panels, S.planar_solid)]
    pending = P.start_check_solids(items, jobs=2, full=full)
    assert pending._pool is not None  # really in the background
    bg = pending.result()
    serial = P.check_solids(items, jobs=1, full=full)
    assert bg["invalid"] == serial["invalid"] and bg["checked"] == serial["checked"] and bg["total"] == serial["total"]
    assert (("beams", 5) in bg["invalid"]) == (5 in P.solid_sample(len(fab.beams), "beams", full))
    assert pending.result() is bg and pending._pool is None  # workers gone once the result is in


def test_background_check_can_be_stopped(fab, monkeypatch):  # noqa: F811
    monkeypatch.setattr(P, "MIN_PARALLEL", 1)
    pending = P.start_check_solids([("panels", fab.panels, S.planar_solid)], jobs=2, full=True)
    workers = list(pending._pool._pool)  # the worker processes (multiprocessing.Pool's own list)
    assert workers
    pending.kill()
    assert pending._pool is None and not P._WORK
    assert not any(w.is_alive() for w in workers)


#: the presentation entities of OCCT's colour pass, which it orders by pointer-keyed maps: their
#: order differs between two serial runs of the same build (measured), their content does not
STYLES = {"COLOUR_RGB", "CURVE_STYLE", "DRAUGHTING_PRE_DEFINED_CURVE_FONT", "FILL_AREA_STYLE",
          "FILL_AREA_STYLE_COLOUR", "MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION",
          "PRESENTATION_STYLE_ASSIGNMENT", "STYLED_ITEM", "SURFACE_SIDE_STYLE", "SURFACE_STYLE_FILL_AREA",
          "SURFACE_STYLE_USAGE"}


def _entities(path):
    """``(other, styles, names)``: the text of every entity outside :data:`STYLES` in file order,
    the sorted types of the style entities, and the product names in file order."""
    text = open(path, encoding="utf-8").read()
    data = text[text.index("\nDATA;\n") + 7:text.rindex("\nENDSEC;")]
    chunks = re.split(r"\n(?=#\d+\s*=)", data)   # OCCT writes '#1 = ', the records '#1='
    other, styles = [], []
    for c in chunks:
        m = re.match(r"#\d+\s*=\s*([A-Z_0-9]+|\()", c)
        assert m, c[:80]
        (styles if m.group(1) in STYLES else other).append(m.group(1) if m.group(1) in STYLES else c)
    return other, sorted(styles), StepStructure(path).product_names()


_BUILD = """
import sys
from cyclidic_cad.cli import main, parallel
parallel.MIN_PARALLEL = 1  # the workers even for this small model
# a BREP file needs the OCCT solids, which the workers check; the STEP file is written from descriptions
sys.exit(main(["build", sys.argv[1], "--out", sys.argv[2], "--jobs", sys.argv[3], "--nodes", "net",
               "--format", "step,brep", "-q"]))
"""


def test_cli_serial_and_parallel_builds_write_the_same_file_structure(tmp_path):
    """Each build in a fresh process (OCCT numbers the assembly usages with a per-process counter)."""
    import subprocess
    import sys
    src = _grid_net(tmp_path)
    got = []
    for j in (1, 2):
        out = tmp_path / f"j{j}"
        subprocess.run([sys.executable, "-c", _BUILD, str(src), str(out), str(j)], check=True)
        rep = json.loads((out / "cone.report.json").read_text())
        assert rep["step_valid"] is True and rep["invalid_solids"] == 0 and rep["solid_check"]["jobs"] == j
        got.append((_entities(out / "cone.step"), rep["solid_check"]["checked"]))
    (a, ca), (b, cb) = got
    assert ca == cb > 0
    assert len(a[0]) > 1000 and a[0] == b[0]  # geometry, topology, products, layers: same text, ids, order
    assert a[1] == b[1] and len(a[1]) > 100  # the same style entities
    assert a[2] == b[2] and "panel_p0_u0_v0" in a[2]  # the same product names in the same order
