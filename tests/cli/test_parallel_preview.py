"""Issue 17: ``build --preview`` stays out of OCCT (importing OCP alone costs about a second)."""
from __future__ import annotations

import json
import subprocess
import sys

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.mesh_io import write_json

_SCRIPT = """
import json, sys
from cyclidic_cad.cli import main
code = main(["build", sys.argv[1], "--out", sys.argv[2], "--preview", "-q"])
print(json.dumps({"code": code, "ocp": sorted(m for m in sys.modules if m == "OCP" or m.startswith("OCP."))[:3]}))
"""


def test_preview_imports_no_occt(tmp_path):
    m = primitives.torus(R=3, r=1, nu=6, nv=4)
    src = tmp_path / "t.json"
    write_json(str(src), m, CyclidicNet.natural(m).frame)
    out = subprocess.run([sys.executable, "-c", _SCRIPT, str(src), str(tmp_path / "out")], capture_output=True,
                         text=True, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res == {"code": 0, "ocp": []}
    rep = json.loads((tmp_path / "out" / "t.report.json").read_text())
    assert rep["preview"] is True and rep["panels"] == 24 * 4
