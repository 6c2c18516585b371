"""Install the Cyclidic CAD workbench into FreeCAD's user ``Mod`` folder.

Creates ``<Mod>/cyclidic_wb/`` holding ``package.xml``, the ``freecad/cyclidic_wb`` workbench
package and the ``cyclidic_cad`` core (FreeCAD puts every ``Mod`` sub-folder on its ``sys.path``,
so FreeCAD's own Python — Debian's python3 with its numpy/scipy, not a virtualenv — imports both
from there).  ``link=True`` makes symbolic links to this checkout (edits take effect at the next
FreeCAD start); ``link=False`` copies.

Usable without FreeCAD and without this package installed::

    python workbench/install.py [--copy] [--mod-dir DIR] [--uninstall]

or from Python (the CLI's ``cyclidic-cad freecad-install`` calls this)::

    install(mod_dir=None, link=True) -> path of the installed folder

Only the standard library is used here.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

__all__ = ["NAME", "install", "uninstall", "default_mod_dir", "core_dir"]

NAME = "cyclidic_wb"
HERE = os.path.dirname(os.path.abspath(__file__))
_IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.pyo")
# an installed wheel carries the workbench and the templates inside the core: not copied twice
_IGNORE_CORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.pyo", "_workbench", "_templates")


def core_dir() -> str:
    """The ``cyclidic_cad`` package to install: this checkout's, the one this file ships in (a
    wheel installs it as ``cyclidic_cad/_workbench/install.py``), else the importable one."""
    for local in (os.path.join(os.path.dirname(HERE), "cyclidic_cad"), os.path.dirname(HERE)):
        if os.path.basename(local) == "cyclidic_cad" and os.path.isfile(os.path.join(local, "__init__.py")):
            return local
    import importlib.util
    spec = importlib.util.find_spec("cyclidic_cad")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("cannot find the cyclidic_cad package to install next to the workbench")
    return list(spec.submodule_search_locations)[0]


def _ask_freecad(exe: str, env=None):
    """FreeCAD's user data folder, asked from ``exe`` itself (respects FREECAD_USER_HOME etc.)."""
    code = "import FreeCAD,sys; sys.__stdout__.write('CYCLIDIC_UAD=' + FreeCAD.getUserAppDataDir() + '\\n')"
    try:
        out = subprocess.run([exe, "-c", code], capture_output=True, text=True, timeout=120, env=env).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    for line in out.splitlines():
        if line.startswith("CYCLIDIC_UAD="):
            return line.split("=", 1)[1].strip()
    return None


def missing_modules(env=None, modules=("numpy", "scipy")) -> list | None:
    """The modules the core needs that FreeCAD's own Python cannot import (asked from
    ``freecadcmd``), or None when no ``freecadcmd`` answers.  Debian's ``freecad`` package
    brings numpy but not scipy (``apt-get install python3-scipy``)."""
    code = ("import importlib.util as u,sys; sys.__stdout__.write('CYCLIDIC_MISSING=' + ','.join(m for m in "
            + repr(list(modules)) + " if u.find_spec(m) is None) + '\\n')")
    for exe in ("freecadcmd", "FreeCADCmd", "freecad.cmd"):
        path = shutil.which(exe)
        if not path:
            continue
        try:
            out = subprocess.run([path, "-c", code], capture_output=True, text=True, timeout=120, env=env).stdout
        except (OSError, subprocess.SubprocessError):
            continue
        for line in out.splitlines():
            if line.startswith("CYCLIDIC_MISSING="):
                return [m for m in line.split("=", 1)[1].strip().split(",") if m]
    return None


def default_mod_dir(env=None) -> str:
    """FreeCAD's user ``Mod`` folder: from the running FreeCAD, else by asking ``freecadcmd``
    (``FreeCADCmd``, run with ``env``), else the platform default (0.20/1.0 layout)."""
    if env is None and "FreeCAD" in sys.modules:
        return os.path.join(sys.modules["FreeCAD"].getUserAppDataDir(), "Mod")
    for exe in ("freecadcmd", "FreeCADCmd", "freecad.cmd"):
        path = shutil.which(exe)
        if path:
            uad = _ask_freecad(path, env)
            if uad:
                return os.path.join(uad, "Mod")
    home = os.path.expanduser("~")
    if sys.platform == "win32":
        return os.path.join(os.environ.get("APPDATA", home), "FreeCAD", "Mod")
    if sys.platform == "darwin":
        return os.path.join(home, "Library", "Application Support", "FreeCAD", "Mod")
    data = os.environ.get("XDG_DATA_HOME") or os.path.join(home, ".local", "share")
    return os.path.join(data, "FreeCAD", "Mod")


def _remove(path: str):
    if os.path.islink(path) or os.path.isfile(path):
        os.remove(path)
    elif os.path.isdir(path):
        shutil.rmtree(path)


def _place(src: str, dst: str, link: bool, ignore=_IGNORE):
    _remove(dst)
    if link:
        os.symlink(src, dst, target_is_directory=os.path.isdir(src))
    elif os.path.isdir(src):
        shutil.copytree(src, dst, ignore=ignore)
    else:
        shutil.copy2(src, dst)


def install(mod_dir: str | None = None, link: bool = True) -> str:
    """Install (or refresh) the workbench; returns the installed folder ``<mod_dir>/cyclidic_wb``.

    The folder is assembled under a temporary name and renamed into place, so a failed install
    leaves any previous one untouched.
    """
    mod_dir = os.path.abspath(mod_dir or default_mod_dir())
    os.makedirs(mod_dir, exist_ok=True)
    target = os.path.join(mod_dir, NAME)
    staging = target + ".installing"
    _remove(staging)
    os.makedirs(os.path.join(staging, "freecad"))
    try:
        _place(os.path.join(HERE, "package.xml"), os.path.join(staging, "package.xml"), link)
        # freecad/ must stay a namespace package: no freecad/__init__.py of ours
        _place(os.path.join(HERE, "freecad", NAME), os.path.join(staging, "freecad", NAME), link)
        _place(core_dir(), os.path.join(staging, "cyclidic_cad"), link, _IGNORE_CORE)
        old = target + ".old"
        _remove(old)
        if os.path.lexists(target):
            os.replace(target, old)
        os.replace(staging, target)
        _remove(old)
    finally:
        _remove(staging)
    return target


def uninstall(mod_dir: str | None = None) -> bool:
    """Remove ``<mod_dir>/cyclidic_wb``; True if something was removed."""
    target = os.path.join(os.path.abspath(mod_dir or default_mod_dir()), NAME)
    if os.path.lexists(target):
        _remove(target)
        return True
    return False


def main(argv=None) -> int:
    import argparse
    p = argparse.ArgumentParser(description="Install the Cyclidic CAD workbench into FreeCAD's Mod folder")
    p.add_argument("--mod-dir", help="FreeCAD Mod folder (default: asked from FreeCAD)")
    p.add_argument("--copy", action="store_true", help="copy instead of symlinking to this checkout")
    p.add_argument("--uninstall", action="store_true")
    a = p.parse_args(argv)
    if a.uninstall:
        print("removed" if uninstall(a.mod_dir) else "nothing to remove")
        return 0
    print(install(a.mod_dir, link=not a.copy))
    missing = missing_modules()
    if missing:
        print(f"warning: FreeCAD's Python cannot import {', '.join(missing)}, which the workbench needs "
              f"(Debian/Ubuntu: apt-get install {' '.join('python3-' + m for m in missing)})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
