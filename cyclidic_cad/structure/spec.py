"""The analysis input: material, thickness, loads, supports, analyses — from JSON or Python.

JSON Schema: ``cyclidic_cad/schema/analysis.schema.json``.  Every check names the place that is
wrong (``loads[2].vertex``, ``supports[0].edges[3]``) in a :class:`StructureInputError`.

>>> spec = AnalysisSpec.from_dict({"thickness": 0.1, "material": {"E": 3e10, "nu": 0.2, "density": 2500},
...     "element_size": 1.0, "loads": [{"type": "gravity"}],
...     "supports": [{"vertices": [0, 1], "fix": ["ux", "uy", "uz"]}]})
>>> spec.loads[0].g, spec.supports[0].dofs
((0.0, 0.0, -9.81), (1, 2, 3))
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["StructureInputError", "Material", "Gravity", "Pressure", "PointLoad", "LineLoad", "AreaLoad",
           "Support", "Section", "AnalysisSpec", "read_analysis", "DOF_NAMES"]

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
ANALYSES = ("static", "buckling")
MODELS = ("shell", "gridshell")
GRID_SIDES = ("u_min", "u_max", "v_min", "v_max")


class StructureInputError(CyclidicInputError):
    """Bad analysis input; ``parameter`` is the JSON path of the offending entry."""


def _num(x, where, positive=False, nonneg=False):
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise StructureInputError(f"{where} must be a finite number, got {x!r}", parameter=where)
    if positive and not x > 0:
        raise StructureInputError(f"{where} must be positive, got {x!r}", parameter=where)
    if nonneg and x < 0:
        raise StructureInputError(f"{where} must not be negative, got {x!r}", parameter=where)
    return float(x)


def _vec(x, where):
    if not isinstance(x, (list, tuple, np.ndarray)) or len(x) != 3:
        raise StructureInputError(f"{where} must be a list of 3 numbers, got {x!r}", parameter=where)
    return tuple(_num(v, f"{where}[{i}]") for i, v in enumerate(x))


def _int(x, where):
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < 0:
        raise StructureInputError(f"{where} must be a non-negative integer, got {x!r}", parameter=where)
    return int(x)


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic: Young's modulus ``E`` (Pa), Poisson's ratio ``nu``, ``density`` (kg/m^3)."""

    E: float
    nu: float
    density: float = 0.0

    @classmethod
    def from_dict(cls, d, where="material"):
        if not isinstance(d, dict):
            raise StructureInputError(f"{where} must be an object with E, nu, density", parameter=where)
        _unknown(d, ("E", "nu", "density"), where)
        for k in ("E", "nu"):
            if k not in d:
                raise StructureInputError(f"{where}.{k} is missing", parameter=f"{where}.{k}")
        E = _num(d["E"], f"{where}.E", positive=True)
        nu = _num(d["nu"], f"{where}.nu")
        if not -1 < nu < 0.5:
            raise StructureInputError(f"{where}.nu must be in (-1, 0.5), got {nu}", parameter=f"{where}.nu")
        return cls(E, nu, _num(d.get("density", 0.0), f"{where}.density", nonneg=True))


@dataclass(frozen=True)
class Gravity:
    """Self-weight: ``density * thickness`` (shells) or ``density * section area`` (beams) times ``g`` (m/s^2)."""

    g: tuple = (0.0, 0.0, -9.81)
    type = "gravity"


@dataclass(frozen=True)
class Pressure:
    """Uniform pressure ``value`` (Pa) along the net's normal: force per area ``value * n`` (positive =
    in the direction the normals point to).  Gridshells: on the panels, carried to the panel corners."""

    value: float
    type = "pressure"


@dataclass(frozen=True)
class AreaLoad:
    """Force per area ``force`` (Pa, a fixed global vector: snow, finishes, panel weight) on the surface
    (gridshells: on the panels)."""

    force: tuple
    type = "area"


@dataclass(frozen=True)
class PointLoad:
    """Force ``force`` (N) at net vertex ``vertex``."""

    vertex: int
    force: tuple
    type = "point"


@dataclass(frozen=True)
class LineLoad:
    """Force per length along a polyline of net edges ``edges`` ((k, 2) vertex pairs): a global vector
    ``force`` (N/m), plus ``conormal`` (N/m) along the outward conormal of a boundary (in the tangent plane,
    perpendicular to the edge, pointing out of the surface: an edge tension)."""

    edges: tuple
    force: tuple = (0.0, 0.0, 0.0)
    conormal: float = 0.0
    type = "line"


@dataclass(frozen=True)
class Support:
    """Fixed degrees of freedom ``dofs`` (1..6 = ux, uy, uz, rx, ry, rz) at net ``vertices`` and at every
    finite-element node along net ``edges``."""

    vertices: tuple = ()
    edges: tuple = ()
    dofs: tuple = (1, 2, 3)
    grid: tuple = ()

    @classmethod
    def fixing(cls, fix, vertices=(), edges=(), grid=()):
        """``Support.fixing(["ux", "uz"], edges=[(0, 1)])``; ``grid``: sides of a grid mesh among
        ``u_min, u_max, v_min, v_max`` (every edge of that boundary row or column)."""
        return cls(tuple(vertices), tuple(tuple(e) for e in edges), tuple(DOF_NAMES.index(f) + 1 for f in fix),
                   tuple(grid))


@dataclass(frozen=True)
class Section:
    """Gridshell beam section (rectangle, metres): ``height`` along the node axis, ``width`` across;
    ``members`` the same for curved members (default: the beams')."""

    height: float = 0.10
    width: float = 0.04
    member_height: float | None = None
    member_width: float | None = None
    panel_counts: int = 2
    beams: str = "all"
    members: bool = True
    member_elements: int = 4


@dataclass
class AnalysisSpec:
    """Everything an analysis needs besides the net.

    ``model``: ``"shell"`` or ``"gridshell"``; ``thickness`` (m, shells); ``element_size`` (m, shells);
    ``analyses``: among ``"static"``, ``"buckling"``; ``buckling_modes``: how many load factors.
    """

    material: Material
    thickness: float = 0.1
    element_size: float = 1.0
    model: str = "shell"
    analyses: tuple = ("static",)
    loads: list = field(default_factory=list)
    supports: list = field(default_factory=list)
    buckling_modes: int = 4
    section: Section = field(default_factory=Section)
    timeout: float = 3600.0
    name: str | None = None

    def __post_init__(self):
        if self.model not in MODELS:
            raise StructureInputError(f"model must be one of {', '.join(MODELS)}, got {self.model!r}",
                                      parameter="model")
        for i, a in enumerate(self.analyses):
            if a not in ANALYSES:
                raise StructureInputError(f"analyses[{i}] must be one of {', '.join(ANALYSES)}, got {a!r}",
                                          parameter=f"analyses[{i}]")
        if not self.analyses:
            raise StructureInputError("analyses is empty: ask for static and/or buckling", parameter="analyses")
        _num(self.thickness, "thickness", positive=True)
        _num(self.element_size, "element_size", positive=True)
        if not self.supports:
            raise StructureInputError("supports: no support given; the structure would move freely "
                                      "(give vertices or edges with fixed degrees of freedom)", parameter="supports")
        if not self.loads:
            raise StructureInputError("loads: no load given", parameter="loads")

    # ------------------------------------------------------------------ JSON
    @classmethod
    def from_dict(cls, d) -> "AnalysisSpec":
        if not isinstance(d, dict):
            raise StructureInputError("the analysis file must hold a JSON object", parameter="(root)")
        _unknown(d, ("$schema", "name", "model", "thickness", "material", "element_size", "analyses", "loads",
                     "supports", "buckling_modes", "section", "timeout"), "(root)")
        if "material" not in d:
            raise StructureInputError("material is missing (E, nu, density)", parameter="material")
        mat = Material.from_dict(d["material"])
        loads = [_load(x, f"loads[{i}]") for i, x in enumerate(_list(d.get("loads", []), "loads"))]
        sups = [_support(x, f"supports[{i}]") for i, x in enumerate(_list(d.get("supports", []), "supports"))]
        analyses = tuple(_list(d.get("analyses", ["static"]), "analyses"))
        sec = d.get("section", {})
        if not isinstance(sec, dict):
            raise StructureInputError("section must be an object", parameter="section")
        _unknown(sec, ("height", "width", "member_height", "member_width", "panel_counts", "beams", "members",
                       "member_elements"), "section")
        section = Section(**{k: (v if k in ("beams", "members") else
                                 (_int(v, f"section.{k}") if k in ("panel_counts", "member_elements")
                                  else _num(v, f"section.{k}", positive=True))) for k, v in sec.items()})
        if section.beams not in ("all", "none", "boundaries", "interior", "u", "v"):
            raise StructureInputError(f"section.beams must be all, none, boundaries, interior, u or v, got "
                                      f"{section.beams!r}", parameter="section.beams")
        modes = _int(d.get("buckling_modes", 4), "buckling_modes")
        if modes < 1:
            raise StructureInputError("buckling_modes must be at least 1", parameter="buckling_modes")
        return cls(material=mat, thickness=_num(d.get("thickness", 0.1), "thickness", positive=True),
                   element_size=_num(d.get("element_size", 1.0), "element_size", positive=True),
                   model=d.get("model", "shell"), analyses=analyses, loads=loads, supports=sups,
                   buckling_modes=modes, section=section,
                   timeout=_num(d.get("timeout", 3600.0), "timeout", positive=True), name=d.get("name"))

    def to_dict(self) -> dict:
        def load(x):
            if isinstance(x, Gravity):
                return {"type": "gravity", "g": list(x.g)}
            if isinstance(x, Pressure):
                return {"type": "pressure", "value": x.value}
            if isinstance(x, AreaLoad):
                return {"type": "area", "force": list(x.force)}
            if isinstance(x, PointLoad):
                return {"type": "point", "vertex": x.vertex, "force": list(x.force)}
            return {"type": "line", "edges": [list(e) for e in x.edges], "force": list(x.force),
                    "conormal": x.conormal}
        sups = []
        for s in self.supports:
            o = {"fix": [DOF_NAMES[k - 1] for k in s.dofs]}
            if s.vertices:
                o["vertices"] = list(s.vertices)
            if s.edges:
                o["edges"] = [list(e) for e in s.edges]
            if s.grid:
                o["grid"] = list(s.grid)
            sups.append(o)
        return {"model": self.model, "thickness": self.thickness,
                "material": {"E": self.material.E, "nu": self.material.nu, "density": self.material.density},
                "element_size": self.element_size, "analyses": list(self.analyses),
                "buckling_modes": self.buckling_modes, "loads": [load(x) for x in self.loads], "supports": sups}

    # ------------------------------------------------------------------ checks against a net
    def resolved(self, mesh) -> "AnalysisSpec":
        """A copy whose supports' ``grid`` sides are replaced by their edges (``mesh.grid`` needed)."""
        from dataclasses import replace
        sups = []
        for i, s in enumerate(self.supports):
            if not s.grid:
                sups.append(s)
                continue
            g = getattr(mesh, "grid", None)
            if g is None:
                raise StructureInputError(f"supports[{i}].grid: the net's mesh is not a grid (give edges)",
                                          parameter=f"supports[{i}].grid")
            nv = g.cols + 1
            edges = list(s.edges)
            for side in s.grid:
                if side in ("u_min", "u_max"):
                    i0 = 0 if side == "u_min" else g.rows
                    edges += [(i0 * nv + j, i0 * nv + j + 1) for j in range(g.cols)]
                else:
                    j0 = 0 if side == "v_min" else g.cols
                    edges += [(i * nv + j0, (i + 1) * nv + j0) for i in range(g.rows)]
            sups.append(Support(s.vertices, tuple(edges), s.dofs))
        return replace(self, supports=sups)

    def check(self, mesh) -> None:
        """Refuse vertex indices and edges the net does not have (``mesh``: the net's QuadMesh)."""
        nv = mesh.n_vertices
        used = np.zeros(nv, bool)
        used[np.unique(mesh.faces)] = True

        def vertex(v, where):
            if not 0 <= v < nv or not used[v]:
                raise StructureInputError(f"{where}: vertex {v} is not a vertex of the net ({nv} vertices)",
                                          vertex=v if 0 <= v < nv else None, parameter=where)

        def edge(e, where):
            a, b = e
            vertex(a, where)
            vertex(b, where)
            try:
                mesh.edge_index(a, b)
            except Exception:
                raise StructureInputError(f"{where}: {a}-{b} is not an edge of the net", edge=(a, b),
                                          parameter=where) from None

        for i, x in enumerate(self.loads):
            if isinstance(x, PointLoad):
                vertex(x.vertex, f"loads[{i}].vertex")
            if isinstance(x, LineLoad):
                for j, e in enumerate(x.edges):
                    edge(e, f"loads[{i}].edges[{j}]")
        for i, s in enumerate(self.supports):
            for j, v in enumerate(s.vertices):
                vertex(v, f"supports[{i}].vertices[{j}]")
            for j, e in enumerate(s.edges):
                edge(e, f"supports[{i}].edges[{j}]")


def _unknown(d, keys, where):
    for k in d:
        if k not in keys:
            raise StructureInputError(f"{where}: unknown key {k!r} (known: {', '.join(keys)})",
                                      parameter=f"{where}.{k}" if where != "(root)" else k)


def _list(x, where):
    if not isinstance(x, (list, tuple)):
        raise StructureInputError(f"{where} must be a list", parameter=where)
    return x


def _edges(x, where):
    out = []
    for j, e in enumerate(_list(x, where)):
        if not isinstance(e, (list, tuple)) or len(e) != 2:
            raise StructureInputError(f"{where}[{j}] must be a pair of vertex indices, got {e!r}",
                                      parameter=f"{where}[{j}]")
        out.append((_int(e[0], f"{where}[{j}][0]"), _int(e[1], f"{where}[{j}][1]")))
    return tuple(out)


_LOAD_KEYS = {"gravity": ("type", "g"), "pressure": ("type", "value"), "area": ("type", "force"),
              "point": ("type", "vertex", "force"), "line": ("type", "edges", "force", "conormal")}


def _load(x, where):
    if not isinstance(x, dict) or "type" not in x:
        raise StructureInputError(f"{where} must be an object with a 'type'", parameter=where)
    t = x["type"]
    if t not in _LOAD_KEYS:
        raise StructureInputError(f"{where}.type: unknown load type {t!r} (known: {', '.join(_LOAD_KEYS)})",
                                  parameter=f"{where}.type")
    _unknown(x, _LOAD_KEYS[t], where)
    if t == "gravity":
        return Gravity(_vec(x.get("g", (0.0, 0.0, -9.81)), f"{where}.g"))
    if t == "pressure":
        if "value" not in x:
            raise StructureInputError(f"{where}.value is missing", parameter=f"{where}.value")
        return Pressure(_num(x["value"], f"{where}.value"))
    if t == "area":
        return AreaLoad(_vec(x.get("force"), f"{where}.force"))
    if t == "point":
        if "vertex" not in x:
            raise StructureInputError(f"{where}.vertex is missing", parameter=f"{where}.vertex")
        return PointLoad(_int(x["vertex"], f"{where}.vertex"), _vec(x.get("force"), f"{where}.force"))
    if "edges" not in x or not x["edges"]:
        raise StructureInputError(f"{where}.edges is missing or empty", parameter=f"{where}.edges")
    return LineLoad(_edges(x["edges"], f"{where}.edges"), _vec(x.get("force", (0, 0, 0)), f"{where}.force"),
                    _num(x.get("conormal", 0.0), f"{where}.conormal"))


def _support(x, where):
    if not isinstance(x, dict):
        raise StructureInputError(f"{where} must be an object", parameter=where)
    _unknown(x, ("vertices", "edges", "grid", "fix"), where)
    if "fix" not in x or not x["fix"]:
        raise StructureInputError(f"{where}.fix is missing or empty (any of {', '.join(DOF_NAMES)})",
                                  parameter=f"{where}.fix")
    dofs = []
    for j, f in enumerate(_list(x["fix"], f"{where}.fix")):
        if f not in DOF_NAMES:
            raise StructureInputError(f"{where}.fix[{j}]: unknown degree of freedom {f!r} (known: "
                                      f"{', '.join(DOF_NAMES)})", parameter=f"{where}.fix[{j}]")
        dofs.append(DOF_NAMES.index(f) + 1)
    verts = tuple(_int(v, f"{where}.vertices[{j}]") for j, v in enumerate(_list(x.get("vertices", []),
                                                                                 f"{where}.vertices")))
    edges = _edges(x.get("edges", []), f"{where}.edges")
    grid = tuple(_list(x.get("grid", []), f"{where}.grid"))
    for j, g in enumerate(grid):
        if g not in GRID_SIDES:
            raise StructureInputError(f"{where}.grid[{j}]: unknown side {g!r} (known: {', '.join(GRID_SIDES)})",
                                      parameter=f"{where}.grid[{j}]")
    if not verts and not edges and not grid:
        raise StructureInputError(f"{where}: give vertices, edges or grid sides", parameter=where)
    return Support(verts, edges, tuple(sorted(set(dofs))), grid)


def read_analysis(path) -> AnalysisSpec:
    """Read an analysis JSON file; malformed JSON and bad entries raise :class:`StructureInputError`
    naming the file and the place."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as fh:
            d = json.load(fh)
    except FileNotFoundError:
        raise StructureInputError(f"{path}: no such file", parameter="analysis") from None
    except json.JSONDecodeError as exc:
        raise StructureInputError(f"{path}:{exc.lineno}:{exc.colno}: malformed JSON: {exc.msg}",
                                  parameter="analysis") from None
    try:
        spec = AnalysisSpec.from_dict(d)
    except StructureInputError as exc:
        raise StructureInputError(f"{path}: {exc}", parameter=exc.parameter, vertex=exc.vertex,
                                  edge=exc.edge) from None
    if spec.name is None:
        spec.name = os.path.splitext(os.path.basename(path))[0]
    return spec
