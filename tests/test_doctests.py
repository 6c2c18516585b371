"""Every public module of the core (``cyclidic_cad`` without the OCCT adapter ``occ/``, the
CadQuery/build123d ``integrations/`` and the ``cli/``) carries a runnable ``Examples`` section
in its docstrings, and every example runs true (``doctest``, ELLIPSIS and NORMALIZE_WHITESPACE).

Run by the suite's own command (``python -m pytest``); one module alone:
``python -m pytest tests/test_doctests.py -k remesh.lines``.
"""
import doctest
import importlib
import importlib.util
import os
import pkgutil
import shutil

import pytest

import cyclidic_cad

EXCLUDED = ("cyclidic_cad.occ", "cyclidic_cad.integrations", "cyclidic_cad.cli")

#: examples that use an optional library or program (skipped where it is not installed)
REQUIRES = {"cyclidic_cad.exchange.ifc": "ifcopenshell", "cyclidic_cad.exchange.rhino": "rhino3dm",
            "cyclidic_cad.fabrication.dxf": "ezdxf", "cyclidic_cad.structure.solve": "program:ccx"}


def _missing(need: str) -> bool:
    if need.startswith("program:"):
        return shutil.which(os.environ.get("CCX") or need.split(":", 1)[1]) is None
    return importlib.util.find_spec(need) is None


#: public modules still without examples (none now); this list may only shrink
PENDING: set = set()


def core_modules():
    names = ["cyclidic_cad"]
    for info in pkgutil.walk_packages(cyclidic_cad.__path__, "cyclidic_cad."):
        name = info.name
        if name.startswith(EXCLUDED) or any(part.startswith("_") for part in name.split(".")[1:]):
            continue
        names.append(name)
    return sorted(names)


MODULES = core_modules()


def examples(name):
    mod = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    return [t for t in finder.find(mod, name) if t.examples]


def test_the_core_modules_are_found():
    assert {"cyclidic_cad.net", "cyclidic_cad.offsets", "cyclidic_cad.remesh.lines",
            "cyclidic_cad.structure.deck", "cyclidic_cad.exchange.ifc"} <= set(MODULES)
    assert not any(m.startswith(EXCLUDED) for m in MODULES)
    assert PENDING <= set(MODULES) | {m for m in PENDING if importlib.util.find_spec(m) is None}


@pytest.mark.parametrize("name", [m for m in MODULES if m not in PENDING])
def test_every_public_core_module_has_examples(name):
    assert examples(name), f"{name}: no >>> examples in its docstrings"


@pytest.mark.parametrize("name", MODULES)
def test_examples_run_true(name):
    if name in REQUIRES and _missing(REQUIRES[name]):
        pytest.skip(f"{REQUIRES[name]} is not installed")
    tests = examples(name)
    if not tests:
        assert name in PENDING, f"{name}: no examples"
        pytest.skip(f"{name}: examples still to be added (PENDING)")
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = []
    for t in tests:
        runner.run(t, out=out.append)
    res = runner.summarize(verbose=False)
    assert res.failed == 0, "".join(out)
    assert res.attempted > 0
