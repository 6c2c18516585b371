"""The installer's check that FreeCAD's own Python has what the core needs."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


def test_freecad_python_has_numpy_and_scipy(installer):
    assert installer.missing_modules() == []


def test_a_missing_module_is_named(installer):
    assert installer.missing_modules(modules=("numpy", "cyclidic_no_such_module")) == ["cyclidic_no_such_module"]
