"""FreeCAD FEM analysis of a net (FEM workbench objects with the CalculiX solver).

:func:`make_fem_analysis` builds, for a net object, what a FreeCAD user would build by hand in the
FEM workbench: an Analysis container with a shell thickness, a material, a Gmsh mesh of the net's
shell (second order), supports on the net's boundary edges, self-weight and/or a pressure on every
face, and the CalculiX (ccxtools) solver.  The user meshes and runs it with the FEM workbench's own
tools (or :func:`mesh_analysis` / :func:`run_analysis` here, which call the same ones headless).

Units are FreeCAD's (lengths in mm).  Material numbers without units are SI (``E`` in Pa, ``density``
in kg/m^3, as in ``docs/structure.md``'s analysis file); a string is a FreeCAD quantity
(``"30 GPa"``, ``"2500 kg/m^3"``).  Supports take the analysis file's form: ``{"grid": ["u_min"],
"fix": ["ux", "uy", "uz"]}``, ``{"edges": [[a, b], ...], "fix": [...]}`` (mesh vertex pairs) or
``{"vertices": [i], "fix": [...]}``.  Fixing all six dofs gives a ``ConstraintFixed``; anything else a
``ConstraintDisplacement`` with those dofs fixed (rotations free unless named).  Loads: ``{"type":
"gravity"}`` (FreeCAD's self-weight, -z, g = 9.80665 m/s^2) and ``{"type": "pressure", "value": p}``
(Pa, positive along the net's normals, on every face).

Bad input raises :class:`~cyclidic_cad.structure.spec.StructureInputError` (a
``CyclidicInputError``) naming the entry, before any object is created.
"""
from __future__ import annotations

import FreeCAD

__all__ = ["CONCRETE", "DOFS", "GRID_SIDES", "make_fem_analysis", "mesh_analysis", "run_analysis",
           "edge_names", "face_normal_sign"]

CONCRETE = {"Name": "Concrete C30/37", "E": 3.0e10, "nu": 0.2, "density": 2500.0}
DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")
GRID_SIDES = ("u_min", "u_max", "v_min", "v_max")
ANALYSES = ("static", "buckling")


def _error(msg, where):
    from cyclidic_cad.structure.spec import StructureInputError
    return StructureInputError(msg, parameter=where)


def _quantity(x, unit, where):
    """``x`` (SI number or FreeCAD quantity string) as a quantity string in ``unit``."""
    import math
    if isinstance(x, str):
        try:
            q = FreeCAD.Units.Quantity(x)
            v = q.getValueAs(unit).Value
        except Exception:  # noqa: BLE001 - FreeCAD raises ValueError/RuntimeError variants
            raise _error(f"{where}: {x!r} is not a quantity in {unit}", where) from None
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        v = float(x)
    else:
        raise _error(f"{where} must be a number or a quantity string, got {x!r}", where)
    if not math.isfinite(v):
        raise _error(f"{where} must be finite, got {x!r}", where)
    return v


def _positive(x, unit, where, allow_zero=False):
    v = _quantity(x, unit, where)
    if v < 0 or (v == 0 and not allow_zero):
        raise _error(f"{where} must be {'non-negative' if allow_zero else 'positive'}, got {x!r}", where)
    return v


def edge_names(net_obj):
    """``{(a, b): "Edge<i>"}``: the net shape's edge of each mesh edge (a < b, mesh vertex numbers)."""
    from . import shapes
    mesh = net_obj.Proxy.quad_mesh(net_obj)
    pairs = shapes.edge_vertex_pairs(net_obj.Shape, mesh.vertices, 1e-6 * max(mesh.scale, 1.0))
    out = {}
    for i, p in enumerate(pairs):
        if p is not None:
            out.setdefault(p, f"Edge{i + 1}")
    return out


def _vertex_names(net_obj, mesh):
    import numpy as np
    tol = 1e-6 * max(mesh.scale, 1.0)
    V = mesh.vertices
    out = {}
    for i, vx in enumerate(net_obj.Shape.Vertexes):
        d = np.linalg.norm(V - np.array([vx.X, vx.Y, vx.Z]), axis=1)
        k = int(np.argmin(d))
        if d[k] <= tol:
            out.setdefault(k, f"Vertex{i + 1}")
    return out


def _grid_edges(mesh, side, where):
    g = getattr(mesh, "grid", None)
    if g is None:
        raise _error(f"{where}: the net's mesh is not a grid (give edges as mesh vertex pairs)", where)
    if side not in GRID_SIDES:
        raise _error(f"{where}: unknown grid side {side!r} (one of {', '.join(GRID_SIDES)})", where)
    if (side[0] == "u" and g.closed_u) or (side[0] == "v" and g.closed_v):
        raise _error(f"{where}: the mesh is closed in {side[0]}, it has no side {side!r}", where)
    nv = g.cols + (0 if g.closed_v else 1)
    if side in ("u_min", "u_max"):
        i0 = 0 if side == "u_min" else g.rows
        return [(i0 * nv + j, i0 * nv + (j + 1) % nv) for j in range(g.cols)]
    j0 = 0 if side == "v_min" else g.cols
    nu = g.rows + (0 if g.closed_u else 1)
    return [(i * nv + j0, ((i + 1) % nu) * nv + j0) for i in range(g.rows)]


def _supports(net_obj, mesh, supports):
    """``[(refs, fixed dofs)]`` checked against the net (refs: shape sub-element names)."""
    enames = None
    out = []
    for k, s in enumerate(supports):
        where = f"supports[{k}]"
        if not isinstance(s, dict):
            raise _error(f"{where} must be a dict with 'grid', 'edges' or 'vertices' and 'fix'", where)
        unknown = set(s) - {"grid", "edges", "vertices", "fix"}
        if unknown:
            raise _error(f"{where}: unknown key(s) {sorted(unknown)}", where)
        fix = s.get("fix", ["ux", "uy", "uz"])
        if isinstance(fix, str) or not fix:
            raise _error(f"{where}.fix must be a non-empty list of {', '.join(DOFS)}", f"{where}.fix")
        for i, d in enumerate(fix):
            if d not in DOFS:
                raise _error(f"{where}.fix[{i}]: unknown degree of freedom {d!r} (one of {', '.join(DOFS)})",
                             f"{where}.fix[{i}]")
        pairs = []
        grid = s.get("grid", [])
        if isinstance(grid, str):
            grid = [grid]
        for i, side in enumerate(grid):
            pairs += _grid_edges(mesh, side, f"{where}.grid[{i}]")
        for i, e in enumerate(s.get("edges", [])):
            try:
                a, b = (int(x) for x in e)
                mesh.edge_index(a, b)
            except Exception:  # noqa: BLE001 - MeshError, ValueError, TypeError
                raise _error(f"{where}.edges[{i}]: {e!r} is not an edge of the net's mesh", f"{where}.edges[{i}]") \
                    from None
            pairs.append((a, b))
        refs = []
        if pairs:
            enames = enames or edge_names(net_obj)
            for a, b in pairs:
                key = (min(a, b), max(a, b))
                if key not in enames:
                    raise _error(f"{where}: edge {a}-{b} is not an edge of {net_obj.Label}'s shape", where)
                refs.append(enames[key])
        verts = s.get("vertices", [])
        if verts:
            vnames = _vertex_names(net_obj, mesh)
            for i, v in enumerate(verts):
                if not isinstance(v, int) or v not in vnames:
                    raise _error(f"{where}.vertices[{i}]: {v!r} is not a vertex of {net_obj.Label}'s shape",
                                 f"{where}.vertices[{i}]")
                refs.append(vnames[v])
        if not refs:
            raise _error(f"{where}: no edges, grid sides or vertices given", where)
        out.append((list(dict.fromkeys(refs)), set(fix)))
    return out


def face_normal_sign(net_obj, mesh=None):
    """+1 if the net shape's faces (as FreeCAD orients them) face along the net's normals, -1 if
    against them (checked at each patch's corner 0)."""
    import numpy as np
    net = net_obj.Proxy.cyclidic_net(net_obj)
    shape = net_obj.Shape
    signs = []
    for f, face in zip(range(len(net.patches)), shape.Faces):
        p = net.mesh.vertices[net.mesh.faces[f, 0]]
        u, v = face.Surface.parameter(FreeCAD.Vector(*[float(x) for x in p]))
        n = face.normalAt(u, v)
        signs.append(np.sign(np.dot([n.x, n.y, n.z], net.corner_normals[f, 0])))
    if not (np.all(np.array(signs) > 0) or np.all(np.array(signs) < 0)):
        raise _error(f"{net_obj.Label}: its faces are not oriented alike; a uniform pressure is ambiguous", "loads")
    return int(signs[0])


def _loads(loads):
    out = []
    for k, ld in enumerate(loads):
        where = f"loads[{k}]"
        if isinstance(ld, str):
            ld = {"type": ld}
        if not isinstance(ld, dict) or ld.get("type") not in ("gravity", "pressure"):
            raise _error(f"{where}: a load is {{'type': 'gravity'}} or {{'type': 'pressure', 'value': Pa}}, got {ld!r}",
                         where)
        if ld["type"] == "gravity":
            g = ld.get("g")
            if g is not None and (len(g) != 3 or g[0] != 0 or g[1] != 0 or not g[2] < 0):
                raise _error(f"{where}.g: FreeCAD's self-weight acts along -z (g = 9.80665 m/s^2), got {g!r}",
                             f"{where}.g")
            out.append(("gravity", None))
        else:
            out.append(("pressure", _quantity(ld.get("value"), "Pa", f"{where}.value")))
    return out


def make_fem_analysis(net_obj, thickness=80.0, material=None, element_size=None, supports=(), loads=("gravity",),
                      analysis="static", buckling_factors=1, doc=None, name="CyclidicFEM"):
    """FreeCAD FEM objects for a static (or buckling) CalculiX analysis of ``net_obj``'s shell.

    ``thickness``: mm (or a quantity string); ``material``: dict ``E`` (Pa), ``nu``, ``density``
    (kg/m^3), optional ``Name`` (default :data:`CONCRETE`); ``element_size``: mm (default: 1/10 of
    the shape's bounding-box diagonal); ``supports``, ``loads``: see the module doc.  Returns a
    dict of the created objects: ``analysis``, ``solver``, ``mesh``, ``thickness``, ``material``,
    ``supports`` (list), ``loads`` (list).  Nothing is created when an argument is refused.
    """
    import ObjectsFem

    if getattr(getattr(net_obj, "Proxy", None), "Type", "") != "Cyclidic::Net":
        raise _error(f"{getattr(net_obj, 'Label', net_obj)!r} is not a cyclidic net object", "net")
    if net_obj.Shape.isNull() or not net_obj.Shape.Faces:
        raise _error(f"{net_obj.Label} has no shape yet (recompute it; Status: {net_obj.Status!r})", "net")
    if float(getattr(getattr(net_obj, "Thickness", 0.0), "Value", 0.0)) > 0:
        raise _error(f"{net_obj.Label} shows its thick solid (Thickness {net_obj.Thickness.Value:g} mm): the FEM "
                     "analysis meshes the net's surface as shells; set Thickness to 0 and give the shell thickness "
                     "here (thickness=)", "net")
    mesh = net_obj.Proxy.quad_mesh(net_obj)
    t = _positive(thickness, "mm", "thickness")
    mat = dict(CONCRETE)
    if material is not None:
        if not isinstance(material, dict):
            raise _error(f"material must be a dict with E, nu, density, got {material!r}", "material")
        unknown = set(material) - {"Name", "E", "nu", "density"}
        if unknown:
            raise _error(f"material: unknown key(s) {sorted(unknown)}", "material")
        mat.update(material)
        if "Name" not in material:
            mat["Name"] = "Cyclidic material"
    E = _positive(mat["E"], "Pa", "material.E")
    nu = _quantity(mat["nu"], "", "material.nu") if not isinstance(mat["nu"], str) else float(mat["nu"])
    if not -1.0 < nu < 0.5:
        raise _error(f"material.nu must lie in (-1, 0.5), got {nu!r}", "material.nu")
    rho = _positive(mat["density"], "kg/m^3", "material.density", allow_zero=True)
    diag = net_obj.Shape.BoundBox.DiagonalLength
    h = diag / 10.0 if element_size is None else _positive(element_size, "mm", "element_size")
    if analysis not in ANALYSES:
        raise _error(f"analysis must be one of {ANALYSES}, got {analysis!r}", "analysis")
    sups = _supports(net_obj, mesh, list(supports))
    lds = _loads(list(loads))
    if not lds:
        raise _error("no loads given", "loads")
    if any(k == "gravity" for k, _ in lds) and rho == 0:
        raise _error("self-weight with density 0", "material.density")
    sign = face_normal_sign(net_obj) if any(k == "pressure" for k, _ in lds) else 1

    doc = doc or net_obj.Document
    an = ObjectsFem.makeAnalysis(doc, name)
    solver = ObjectsFem.makeSolverCalculixCcxTools(doc, name + "_CalculiX")
    solver.WorkingDir = ""
    solver.AnalysisType = analysis
    solver.GeometricalNonlinearity = "linear"
    if analysis == "buckling":
        solver.BucklingFactors = int(buckling_factors)
    an.addObject(solver)
    th = ObjectsFem.makeElementGeometry2D(doc, t, name + "_Thickness")
    th.References = [(net_obj, f"Face{i + 1}") for i in range(len(net_obj.Shape.Faces))]
    an.addObject(th)
    mo = ObjectsFem.makeMaterialSolid(doc, name + "_Material")
    m = mo.Material
    m["Name"] = str(mat["Name"])
    m["YoungsModulus"] = f"{E!r} Pa"
    m["PoissonRatio"] = repr(float(nu))
    m["Density"] = f"{rho!r} kg/m^3"
    mo.Material = m
    an.addObject(mo)
    msh = ObjectsFem.makeMeshGmsh(doc, name + "_Mesh")
    msh.Part = net_obj
    msh.ElementDimension = "2D"
    msh.ElementOrder = "2nd"
    msh.CharacteristicLengthMax = h
    msh.SecondOrderLinear = False
    an.addObject(msh)
    cons = []
    for k, (refs, fix) in enumerate(sups):
        if fix == set(DOFS):
            c = ObjectsFem.makeConstraintFixed(doc, f"{name}_Fixed{k}")
        else:
            c = ObjectsFem.makeConstraintDisplacement(doc, f"{name}_Support{k}")
            for d, (free, fixp) in zip(DOFS, [("xFree", "xFix"), ("yFree", "yFix"), ("zFree", "zFix"),
                                             ("rotxFree", "rotxFix"), ("rotyFree", "rotyFix"),
                                             ("rotzFree", "rotzFix")]):
                setattr(c, free, d not in fix)
                setattr(c, fixp, d in fix)
        c.References = [(net_obj, r) for r in refs]
        an.addObject(c)
        cons.append(c)
    lobjs = []
    for k, (kind, val) in enumerate(lds):
        if kind == "gravity":
            c = ObjectsFem.makeConstraintSelfWeight(doc, f"{name}_SelfWeight")
            c.Gravity_x, c.Gravity_y, c.Gravity_z = 0.0, 0.0, -1.0
        else:
            # FreeCAD's pressure pushes against the face normal; Reversed pulls along it.  p > 0 acts
            # along the net's normals: along the faces' normals when sign > 0, hence Reversed.
            c = ObjectsFem.makeConstraintPressure(doc, f"{name}_Pressure{k}")
            c.References = [(net_obj, f"Face{i + 1}") for i in range(len(net_obj.Shape.Faces))]
            c.Pressure = abs(val) / 1e6  # MPa (N/mm^2), the property's unit
            c.Reversed = (val > 0) == (sign > 0)
            # FreeCAD 0.20 finds a shell's pressure faces only through a mesh group named
            # "<constraint name>_..." (meshtools.get_pressure_obj_faces)
            grp = ObjectsFem.makeMeshGroup(doc, msh, False, f"{c.Name}_Faces")
            grp.References = [(net_obj, tuple(f"Face{i + 1}" for i in range(len(net_obj.Shape.Faces))))]
        an.addObject(c)
        lobjs.append(c)
    doc.recompute()
    return {"analysis": an, "solver": solver, "mesh": msh, "thickness": th, "material": mo,
            "supports": cons, "loads": lobjs}


def mesh_analysis(fem):
    """Mesh the analysis's Gmsh mesh object with FreeCAD's own Gmsh tools (needs the ``gmsh``
    binary).  ``fem``: the dict of :func:`make_fem_analysis` or the mesh object.  Returns the
    number of nodes and elements; raises RuntimeError with Gmsh's message on failure."""
    from femmesh.gmshtools import GmshTools
    msh = fem["mesh"] if isinstance(fem, dict) else fem
    an = fem["analysis"] if isinstance(fem, dict) else None
    err = GmshTools(msh, an).create_mesh()
    if err:
        raise RuntimeError(f"Gmsh failed on {msh.Label}: {err}")
    m = msh.FemMesh
    return {"nodes": int(m.NodeCount), "faces": int(m.FaceCount)}


def run_analysis(fem, working_dir=None):
    """Write the CalculiX deck, run ``ccx`` and load the results with FreeCAD's ccxtools
    (``FemToolsCcx``).  Returns the FemToolsCcx object (its ``working_dir``, ``inp_file_name``,
    ``results_present``); the result object is in the analysis.  Raises RuntimeError when a
    prerequisite is missing or ccx fails."""
    from femtools.ccxtools import FemToolsCcx
    fea = FemToolsCcx(fem["analysis"], fem["solver"])
    fea.update_objects()
    if working_dir:
        import os
        os.makedirs(working_dir, exist_ok=True)  # 0.20's setup_working_dir(create=True) does not create it
        fea.setup_working_dir(working_dir)
    else:
        fea.setup_working_dir()
    msg = fea.check_prerequisites()
    if msg:
        raise RuntimeError(f"CalculiX can not be started: {msg}")
    fea.write_inp_file()
    fea.setup_ccx()
    if not fea.ccx_binary_present:
        raise RuntimeError("CalculiX binary ccx not found (FEM preferences or PATH)")
    rc = fea.ccx_run()
    if rc:
        raise RuntimeError(f"CalculiX failed with exit code {rc}: {fea.ccx_stderr}")
    fea.load_results()
    return fea
