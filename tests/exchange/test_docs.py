"""The Python examples of docs/integrations.md and docs/formats.md run (in a temporary folder)."""
import os
import re

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def blocks(name):
    with open(os.path.join(ROOT, "docs", name), encoding="utf-8") as fh:
        return re.findall(r"```python\n(.*?)```", fh.read(), re.S)


@pytest.mark.parametrize("name,k", [(n, k) for n in ("integrations.md", "formats.md") for k in range(len(blocks(n)))])
def test_doc_example_runs(name, k, tmp_path, monkeypatch):
    pytest.importorskip("ifcopenshell")
    pytest.importorskip("rhino3dm")
    pytest.importorskip("ezdxf")
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks(name)[k], f"{name}[{k}]", "exec"), {"__name__": "__doc_example__"})
