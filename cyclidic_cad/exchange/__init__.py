"""Exchange formats engineers and architects read, written from the kernel-neutral model (no
OpenCascade): 3DM (:mod:`.rhino`, exact NURBS through ``rhino3dm``), IFC4 (:mod:`.ifc`, through
``ifcopenshell``), DXF cutting sheets (:mod:`.dxf`, through ``ezdxf``), and the panel mesh as OBJ
plus a line-and-node model of the beams as JSON (:mod:`.lines`, standard library only).

A writer whose library is missing raises :class:`MissingDependencyError` naming the extra to
install (``pip install 'cyclidic-cad[ifc]'``, ``[3dm]``, ``[dxf]``).
"""
from __future__ import annotations

import importlib

from ..errors import CyclidicInputError

__all__ = ["MissingDependencyError", "require"]

EXTRAS = {"ifcopenshell": "ifc", "rhino3dm": "3dm", "ezdxf": "dxf"}


class MissingDependencyError(CyclidicInputError):
    """An optional library a writer needs is not installed; the message names the extra."""


def require(module: str):
    """Import ``module`` or raise :class:`MissingDependencyError` naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        extra = EXTRAS.get(module, module)
        raise MissingDependencyError(f"{module} is not installed: pip install 'cyclidic-cad[{extra}]' "
                                     f"(or pip install {module})", parameter=module) from err
