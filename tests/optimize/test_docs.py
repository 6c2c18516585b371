"""The Python example of docs/optimize.md runs as written."""
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_docs_example_runs(tmp_path, monkeypatch):
    text = open(os.path.join(ROOT, "docs", "optimize.md"), encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, "docs/optimize.md", "exec"), {"__name__": "__docs__"})
