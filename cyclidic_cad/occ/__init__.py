"""OpenCascade emission (the only part of cyclidic_cad that imports OCP).

Exact faces (:mod:`.faces`), shells with shared topology and explicit creases (:mod:`.shells`),
named groups of shapes written to STEP (XCAF: names, colours, layers, units), BREP, STL and GLB
(:mod:`.export`, :mod:`.step`).

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.occ import build_shell
>>> res = build_shell(CyclidicNet.natural(primitives.torus(nu=8, nv=6)))
>>> len(res.faces), len(res.edges_by_mesh_edge)
(48, 96)
"""
try:
    import OCP  # noqa: F401 - the library of this subpackage
except ImportError as _exc:  # say which extra installs it: pip install 'cyclidic-cad[occ]'
    from ..exchange import missing_extra as _missing
    raise (_missing(_exc) or _exc) from None

from .export import Group, Model, as_model, export_brep, export_glb, export_stl, make_document
from .shells import CreaseEdge, NetShape, build_shell, model_tolerance
from .step import StepContents, export_step, read_step

__all__ = [
    "build_shell", "NetShape", "CreaseEdge", "model_tolerance", "Group", "Model", "as_model", "make_document",
    "export_step", "read_step", "StepContents", "export_brep", "export_stl", "export_glb",
]
