"""The README's FreeCAD examples run as written inside FreeCAD with the installed workbench."""
import os
import shutil

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.mark.parametrize("page", ["README.md", "docs/freecad.md"])
def test_readme_freecad_examples(freecad, page):
    res = freecad.run("fc_readme.py", readme=os.path.join(ROOT, page))
    assert res["blocks"] >= 1 and res["docs"]
    for d in res["docs"]:
        assert d["valid"] and not d["errors"] and d["objects"] >= 3
    assert "demo.step" in res["files"]
