"""Structural analysis of cyclidic nets with CalculiX: shell and gridshell models, input deck,
solver run, results (pure numpy; meshing the exact faces with gmsh lives in
:mod:`cyclidic_cad.occ.fem_mesh`, which also has :func:`~cyclidic_cad.occ.fem_mesh.analyse`).

* :mod:`.spec` — the analysis input (:class:`AnalysisSpec`, loads, supports; JSON schema
  ``cyclidic_cad/schema/analysis.schema.json``);
* :mod:`.model` — :class:`ShellMesh` (8-node shells) and :class:`BeamModel` (3-node beams);
* :mod:`.gridshell` — the beam model of a fabrication layout;
* :mod:`.loads`, :mod:`.deck`, :mod:`.ccx`, :mod:`.solve` — nodal forces, deck, ``ccx`` run and parse;
* :mod:`.output` — VTU, JSON summary, picture; :mod:`.sweep` — design sweeps on Dask.

>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "loads": [{"type": "pressure", "value": 1500}], "supports": [{"grid": ["u_min"], "fix": ["ux", "uy", "uz"]}]})
>>> spec.model, spec.analyses, type(spec.loads[0]).__name__, spec.supports[0].dofs
('gridshell', ('static',), 'Pressure', (1, 2, 3))
"""
from .ccx import InsufficientSupportError, SolverError, SolverNotFound, find_ccx
from .model import BeamModel, ShellMesh
from .solve import StructureResult, solve
from .spec import (AnalysisSpec, AreaLoad, Gravity, LineLoad, Material, PointLoad, Pressure, Section,
                   StructureInputError, Support, read_analysis)

__all__ = ["AnalysisSpec", "AreaLoad", "Gravity", "LineLoad", "Material", "PointLoad", "Pressure", "Section",
           "Support", "StructureInputError", "read_analysis", "ShellMesh", "BeamModel", "solve",
           "StructureResult", "find_ccx", "SolverError", "SolverNotFound", "InsufficientSupportError"]
