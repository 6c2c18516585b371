"""The README's and the docs' Python examples run as written (they are the first thing a new
user tries)."""
import glob
import os
import re

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# every page but the contributors' notes; ```python freecad blocks run in tests/workbench
PAGES = ["README.md"] + sorted(os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "docs", "*.md"))
                               if os.path.basename(p) != "CONTRIBUTING.md")
BLOCKS = [(page, i, code) for page in PAGES
          for i, code in enumerate(re.findall(r"```python\n(.*?)```", open(os.path.join(ROOT, page), encoding="utf-8").read(),
                                              re.S))]


@pytest.mark.parametrize("page,i,code", BLOCKS, ids=[f"{p}:block{i}" for p, i, _ in BLOCKS])
def test_python_block_runs(page, i, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tests").symlink_to(os.path.join(ROOT, "tests"))   # examples may read tests/data/real
    exec(compile(code, f"{page} block {i}", "exec"), {"__name__": "__readme__"})


@pytest.mark.parametrize("page", PAGES)
def test_relative_links_resolve(page):
    text = open(os.path.join(ROOT, page), encoding="utf-8").read()
    base = os.path.dirname(os.path.join(ROOT, page))
    missing = [t for t in re.findall(r"\]\(([^)#:\s]+)(?:#[^)]*)?\)", text) if not os.path.exists(os.path.join(base, t))]
    assert not missing, f"{page} links to missing files: {missing}"


def test_ci_runs_the_readme_test_command():
    """CI (``.ci/run``) ends with exactly the test command the README gives a new user."""
    readme = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    ci = open(os.path.join(ROOT, ".ci", "run"), encoding="utf-8").read().rstrip().splitlines()
    commands = re.findall(r"^(\.venv/bin/python -m pytest.*)$", readme, flags=re.M)
    assert commands, "the README gives no test command"
    assert ci[-1].strip() == commands[0].strip(), (ci[-1], commands[0])
