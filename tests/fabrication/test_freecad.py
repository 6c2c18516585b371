"""The fabrication geometry is pure numpy: it runs in FreeCAD's own Python (numpy 1.24), and
its kernel-neutral face loops make valid FreeCAD ``Part`` solids of the same volume."""
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fc", "fabrication_in_freecad.py")


@pytest.mark.skipif(shutil.which("freecadcmd") is None, reason="FreeCAD is not installed")
def test_fabrication_runs_in_freecad():
    env = dict(os.environ, CYCLIDIC_ROOT=ROOT)
    r = subprocess.run(["freecadcmd", SCRIPT], capture_output=True, text=True, timeout=300, env=env)
    assert "FABRICATION_IN_FREECAD OK" in r.stdout, r.stdout[-2000:] + r.stderr[-2000:]
