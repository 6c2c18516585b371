"""The CalculiX input deck of a shell or beam model (plain text, Abaqus keyword style).

One quadratic beam, clamped at its first node, under its self-weight:

>>> import numpy as np
>>> from cyclidic_cad.structure import AnalysisSpec, BeamModel
>>> beam = BeamModel(nodes=np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), elements=np.array([[0, 1, 2]]),
...                  section=np.array([[0.1, 0.05]]), axis_normal=np.array([[0.0, 0, 1]]),
...                  element_kind=np.array([0]), vertex_nodes=np.array([0, 2]),
...                  edge_segments=[np.array([[0, 1, 2]])], panel_quads=np.zeros((0, 4), dtype=int))
>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "loads": [{"type": "gravity", "g": [0, 0, -10]}],
...     "supports": [{"vertices": [0], "fix": ["ux", "uy", "uz", "rx", "ry", "rz"]}]})
>>> from cyclidic_cad.structure.loads import nodal_forces
>>> fixed = support_dofs(beam, spec, None)
>>> fixed
{0: {1, 2, 3, 4, 5, 6}}
>>> deck = write_deck(beam, spec, nodal_forces(beam, spec, None), fixed)
>>> [line for line in deck.splitlines() if line.startswith("*")][:4]
['*HEADING', '*NODE, NSET=NALL', '*ELEMENT, TYPE=B32R, ELSET=EALL', '*MATERIAL, NAME=MAT']
>>> deck.count("*STATIC"), deck.splitlines()[deck.splitlines().index("*ELEMENT, TYPE=B32R, ELSET=EALL") + 1]
(1, '1, 1, 2, 3')
"""
from __future__ import annotations

import io

import numpy as np

from .model import BeamModel, ShellMesh
from .spec import AnalysisSpec

__all__ = ["write_deck", "support_dofs"]


def support_dofs(model, spec: AnalysisSpec, mesh) -> dict:
    """``{node: set of dofs (1..6)}`` of every support (vertex sets and every node along edges)."""
    out: dict = {}
    for s in spec.supports:
        nodes = [int(model.vertex_nodes[v]) for v in s.vertices]
        for a, b in s.edges:
            nodes.extend(int(n) for n in model.edge_nodes(mesh.edge_index(a, b)))
        for n in nodes:
            out.setdefault(n, set()).update(s.dofs)
    return out


def _fmt(x):
    return f"{x:.12e}" if x else "0"  # CalculiX reads at most 20 characters per number


def write_deck(model, spec: AnalysisSpec, forces: np.ndarray, fixed: dict, title: str = "cyclidic_cad") -> str:
    """The deck text.  ``forces (n, 3)`` nodal forces, ``fixed`` from :func:`support_dofs`."""
    o = io.StringIO()
    w = o.write
    w(f"*HEADING\n{title}\n*NODE, NSET=NALL\n")
    for i, (x, y, z) in enumerate(model.nodes.tolist(), 1):
        w(f"{i}, {_fmt(x)}, {_fmt(y)}, {_fmt(z)}\n")
    mat = spec.material
    if isinstance(model, ShellMesh):
        w("*ELEMENT, TYPE=S8R, ELSET=EALL\n")
        for i, row in enumerate((model.elements + 1).tolist(), 1):
            w(f"{i}, " + ", ".join(map(str, row)) + "\n")
    else:
        _beam_elements(model, w)
    w(f"*MATERIAL, NAME=MAT\n*ELASTIC\n{_fmt(mat.E)}, {_fmt(mat.nu)}\n")
    w(f"*DENSITY\n{_fmt(max(mat.density, 1e-30))}\n")
    if isinstance(model, ShellMesh):
        w(f"*SHELL SECTION, ELSET=EALL, MATERIAL=MAT\n{_fmt(spec.thickness)}\n")
    else:
        _beam_sections(model, w)
    sup = sorted(fixed)
    w("*NSET, NSET=NSUP\n")
    for k in range(0, len(sup), 12):
        w(", ".join(str(n + 1) for n in sup[k:k + 12]) + "\n")
    w("*BOUNDARY\n")
    for n in sup:
        for d in sorted(fixed[n]):
            w(f"{n + 1}, {d}, {d}\n")
    loaded = np.nonzero(np.any(forces != 0, axis=1))[0]
    cload = io.StringIO()
    for n in loaded.tolist():
        for d in range(3):
            if forces[n, d] != 0:
                cload.write(f"{n + 1}, {d + 1}, {_fmt(forces[n, d])}\n")
    cl = cload.getvalue()
    if "static" in spec.analyses:
        w("*STEP\n*STATIC\n*CLOAD\n" + cl)
        w("*NODE FILE, OUTPUT=2D\nU\n*EL FILE, OUTPUT=2D\nS\n")
        w("*NODE PRINT, NSET=NALL\nU\n*NODE PRINT, NSET=NSUP, TOTALS=YES\nRF\n*END STEP\n")
    if "buckling" in spec.analyses:
        w(f"*STEP, PERTURBATION\n*BUCKLE\n{int(spec.buckling_modes)}\n*CLOAD\n" + cl)
        w("*NODE FILE, OUTPUT=2D\nU\n*END STEP\n")
    return o.getvalue()


def _beam_elements(m: BeamModel, w):
    w("*ELEMENT, TYPE=B32R, ELSET=EALL\n")
    for i, row in enumerate((m.elements + 1).tolist(), 1):
        w(f"{i}, " + ", ".join(map(str, row)) + "\n")


def _beam_sections(m: BeamModel, w):
    # sections grouped by (height, width, direction) would be fewer lines; one per element is simple and exact
    for i in range(m.n_elements):
        h, b = m.section[i]
        n1 = m.axis_normal[i]
        w(f"*ELSET, ELSET=B{i + 1}\n{i + 1}\n")
        # CalculiX: the first dimension runs along local axis 1 (given on the next line: the node axis),
        # the second along local axis 2 = t x n1
        w(f"*BEAM SECTION, ELSET=B{i + 1}, MATERIAL=MAT, SECTION=RECT\n{_fmt(h)}, {_fmt(b)}\n"
          f"{_fmt(n1[0])}, {_fmt(n1[1])}, {_fmt(n1[2])}\n")
