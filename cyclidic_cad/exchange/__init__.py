"""Exchange formats engineers and architects read, written from the kernel-neutral model (no
OpenCascade): 3DM (:mod:`.rhino`, exact NURBS through ``rhino3dm``), IFC4 (:mod:`.ifc`, through
``ifcopenshell``), DXF cutting sheets (:mod:`.dxf`, through ``ezdxf``), and the panel mesh as OBJ
plus a line-and-node model of the beams as JSON (:mod:`.lines`, standard library only).

A writer whose library is missing raises :class:`MissingDependencyError` naming the extra to
install (``pip install 'cyclidic-cad[ifc]'``, ``[3dm]``, ``[dxf]``).  :data:`EXTRAS` maps every
optional library of the project to its extra in ``pyproject.toml``, and :func:`missing_extra`
turns the ``ImportError`` of any of them into that error (the command line's exit 2; the OCCT
adapter and the CadQuery/build123d integrations raise it when imported without their library).

>>> from cyclidic_cad.exchange import MissingDependencyError, missing_extra
>>> err = missing_extra(ModuleNotFoundError("No module named 'OCP'", name="OCP"))
>>> print(err)
OCP (OpenCascade) is not installed: pip install 'cyclidic-cad[occ]'
>>> isinstance(err, ImportError) and isinstance(err, ValueError), err.parameter
(True, 'OCP')
>>> missing_extra(ModuleNotFoundError("No module named 'foo'", name="foo")) is None
True
"""
from __future__ import annotations

import importlib

from ..errors import CyclidicInputError

__all__ = ["MissingDependencyError", "EXTRAS", "require", "missing_extra"]

#: optional top-level module -> the extra of ``pyproject.toml`` that installs it
EXTRAS = {"OCP": "occ", "PIL": "occ", "cadquery": "cadquery", "build123d": "build123d", "ifcopenshell": "ifc",
          "rhino3dm": "3dm", "ezdxf": "dxf", "meshio": "remesh", "trimesh": "remesh", "plyfile": "remesh",
          "gmsh": "structure",
          "dask": "structure", "distributed": "structure", "pandas": "structure", "pyarrow": "structure",
          "matplotlib": "structure"}
#: how the message names a module whose import name is not its package's
_NAMES = {"OCP": "OCP (OpenCascade)", "PIL": "Pillow (PIL)"}


class MissingDependencyError(CyclidicInputError, ModuleNotFoundError):
    """An optional library is not installed; the message names the extra to install.  Both a
    :class:`~cyclidic_cad.CyclidicInputError` (bad environment, the CLI's exit 2) and a
    ``ModuleNotFoundError`` (``try: import ... except ImportError`` still works)."""


def _error(module: str) -> MissingDependencyError:
    top = module.split(".")[0]
    extra = EXTRAS.get(top, top)
    return MissingDependencyError(f"{_NAMES.get(top, top)} is not installed: pip install 'cyclidic-cad[{extra}]'",
                                  parameter=top)


def missing_extra(exc: ImportError):
    """The :class:`MissingDependencyError` for ``exc`` (an ``ImportError``) if the module it
    could not import is one of :data:`EXTRAS`, else None (a missing module that no extra
    provides is a bug, not the user's to fix)."""
    seen = 0
    while isinstance(exc, ImportError) and seen < 8:   # an ImportError re-raised with a message: its cause
        if isinstance(exc, MissingDependencyError):
            return exc
        top = (getattr(exc, "name", None) or "").split(".")[0]
        if top in EXTRAS:
            return _error(top)
        exc, seen = exc.__cause__ or exc.__context__, seen + 1
    return None


def require(module: str):
    """Import ``module`` or raise :class:`MissingDependencyError` naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise _error(module) from err
