"""The parameters of the workbench's commands: validation and application, without Qt.

Each command that takes parameters (crease, fair, net from face, thickness, FEM) has a task panel
(:mod:`freecad.cyclidic_wb.gui.panels`) whose ``accept()`` reads its widgets and calls one
``apply_*`` function here.  Every function checks all values first and raises
:class:`ParameterError` (a :class:`cyclidic_cad.CyclidicInputError` naming the parameter) or the
core's own input error (naming the face, edge or vertex) before anything is stored; it returns
the message for the report view.  They work in ``freecadcmd`` (no GUI), so scripts and tests
can drive exactly what the panels do.

Lengths are FreeCAD model units (mm), angles degrees.
"""
from __future__ import annotations

import math

from cyclidic_cad.errors import CyclidicInputError

__all__ = ["ParameterError", "number", "apply_crease", "apply_fair", "apply_net_from_face", "apply_thickness",
           "apply_fem", "FEM_SUPPORTS"]

#: choices of the FEM panel's support field: which grid sides of the net are pinned
FEM_SUPPORTS = {"u sides": ["u_min", "u_max"], "v sides": ["v_min", "v_max"], "all sides": ["u_min", "u_max", "v_min", "v_max"],
                "none": []}


class ParameterError(CyclidicInputError):
    """A value typed into a command's panel that the command cannot take (names the field)."""


def number(value, name: str, low=None, high=None, low_open=False, high_open=False, allow_zero=True) -> float:
    """``value`` (a number, or a string such as ``"12.5"``/``"12,5"``/``"40 mm"``) as a finite
    float within ``[low, high]`` (open ends when ``low_open``/``high_open``); else
    :class:`ParameterError` naming ``name``."""
    raw = value
    if isinstance(value, str):
        text = value.strip().replace(",", ".")
        for unit in ("mm", "deg", "°"):
            if text.endswith(unit):
                text = text[: -len(unit)].strip()
        try:
            value = float(text)
        except ValueError:
            raise ParameterError(f"{name}: {raw!r} is not a number", parameter=name) from None
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: {raw!r} is not a number", parameter=name) from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be a finite number, got {raw!r}", parameter=name)
    if not allow_zero and x == 0:
        raise ParameterError(f"{name} must not be 0", parameter=name)
    if low is not None and (x < low or (low_open and x == low)):
        raise ParameterError(f"{name} must be {'>' if low_open else '>='} {low:g}, got {x:g}", parameter=name)
    if high is not None and (x > high or (high_open and x == high)):
        raise ParameterError(f"{name} must be {'<' if high_open else '<='} {high:g}, got {x:g}", parameter=name)
    return x


def _nets(nets, what: str):
    nets = list(nets)
    if not nets:
        raise ParameterError(f"{what}: select a cyclidic net first", parameter="selection")
    return nets


def apply_crease(picked, angle, extend: bool = True) -> str:
    """Add the crease polylines through the picked edges ``picked: [(net_obj, [(a, b), ...])]``
    with ``angle`` (degrees, strictly between -180 and 180, not 0; positive = ridge), each grown
    straight to the boundary when ``extend``.  Every net's new creases are checked on its mesh
    and frame before any is stored."""
    a = number(angle, "crease angle", -180.0, 180.0, low_open=True, high_open=True, allow_zero=False)
    picked = [(n, list(p)) for n, p in picked if p]
    if not picked:
        raise ParameterError("crease: select one or more edges of a cyclidic net first", parameter="selection")
    from .creases import format_edges, polylines_through
    plans = []
    for net, pairs in picked:   # check everything first: nothing is stored if one net refuses
        mesh = net.Proxy.quad_mesh(net)
        polys = polylines_through(mesh, pairs) if extend else [list(pairs)]
        edges = list(net.CreaseEdges) + [format_edges(p) for p in polys]
        angles = list(net.CreaseAngles) + [a] * len(polys)
        net.Proxy.check_creases(net, edges, angles)
        plans.append((net, pairs, polys))
    lines = []
    for net, pairs, polys in plans:
        net.Proxy.add_crease(net, pairs, a, extend)
        lines.append(f"{net.Label}: {len(polys)} crease polyline(s) at {a:g} deg")
    return "\n".join(lines)


def apply_fair(nets, include_tangent: bool = True) -> str:
    """Fair every net in ``nets`` (the fairest frame, :func:`cyclidic_cad.fair`), with or
    without the tangent's rotation; stores ``FairTangent`` too."""
    lines = []
    for n in _nets(nets, "fair"):
        n.FairTangent = bool(include_tangent)
        res = n.Proxy.fair(n, bool(include_tangent))
        lines.append(f"{n.Label}: fairness {res.energy_before:.6g} -> {res.energy_after:.6g}")
    return "\n".join(lines)


def apply_net_from_face(faces, target=0.0) -> tuple:
    """A cyclidic net on each selected face ``faces: [(shape_obj, "FaceN"), ...]`` remeshed with
    edge length ``target`` (mm, 0 for 1/20 of the face's size).  A face that cannot be
    remeshed raises :class:`ParameterError` with the remesher's reason (the caller aborts the
    transaction, so nothing is kept).  Returns ``(message, nets)``."""
    t = number(target, "target edge length", 0.0)
    faces = list(faces)
    if not faces:
        raise ParameterError("net from face: select a face of a shape in the 3D view first", parameter="selection")
    for obj, name in faces:
        shape = getattr(obj, "Shape", None)
        if shape is None or not name.startswith("Face") or not name[4:].isdigit() \
                or not 1 <= int(name[4:]) <= len(shape.Faces):
            raise ParameterError(f"{getattr(obj, 'Label', obj)}.{name} is not a face", parameter="selection")
    from . import make
    nets, lines = [], []
    for obj, name in faces:
        net = make.make_net_from_face(obj, name, t)
        mesh = net.Mesh
        if "Invalid" in mesh.State or mesh.Status or mesh.Shape.isNull():
            raise ParameterError(f"{obj.Label}.{name}: {mesh.Status or 'the face could not be remeshed'}",
                                 parameter="selection")
        nets.append(net)
        lines.append(f"{net.Label}: cyclidic net on {obj.Label}.{name}")
    return "\n".join(lines), nets


def apply_thickness(nets, thickness, side: str = "positive") -> str:
    """Give every net in ``nets`` the exact thick solid of ``thickness`` (mm, 0 for the surface)
    on ``side``; each is checked (:meth:`CyclidicNetFeature.check_thickness`) before any is
    stored."""
    from .thicken import SIDES
    t = number(thickness, "thickness", 0.0)
    if side not in SIDES:
        raise ParameterError(f"side must be one of {', '.join(SIDES)}, got {side!r}", parameter="side")
    nets = _nets(nets, "thickness")
    counts = [n.Proxy.check_thickness(n, t, side)[1] for n in nets]
    lines = []
    for n, c in zip(nets, counts):
        n.Thickness, n.ThicknessSide = t, side
        lines.append(f"{n.Label}: " + (f"thick solid of {t:g} mm ({side}): {sum(c.values())} faces" if t > 0
                                       else "the surface (no thickness)"))
    return "\n".join(lines)


def apply_fem(nets, thickness=80.0, element_size=0.0, supports: str = "u sides", gravity: bool = True,
              pressure=0.0) -> tuple:
    """FreeCAD FEM objects for each net (:func:`freecad.cyclidic_wb.fem.make_fem_analysis`):
    shell ``thickness`` (mm, > 0), ``element_size`` (mm, 0 for 1/10 of the net's size),
    ``supports`` one of :data:`FEM_SUPPORTS` (grid sides pinned; a net that is not an open grid
    in that direction is refused by :func:`~freecad.cyclidic_wb.fem.make_fem_analysis`), self-weight when ``gravity``, and a ``pressure`` (Pa, along
    the faces' normals, 0 for none).  Returns ``(message, [fem dicts])``."""
    t = number(thickness, "shell thickness", 0.0, low_open=True)
    h = number(element_size, "element size", 0.0)
    p = number(pressure, "pressure", allow_zero=True)
    if supports not in FEM_SUPPORTS:
        raise ParameterError(f"supports must be one of {', '.join(FEM_SUPPORTS)}, got {supports!r}",
                             parameter="supports")
    loads = (["gravity"] if gravity else []) + ([{"type": "pressure", "value": p}] if p else [])
    if not loads:
        raise ParameterError("no loads: keep the self-weight or give a pressure", parameter="loads")
    nets = _nets(nets, "FEM analysis")
    from . import make
    out, lines = [], []
    for n in nets:
        sides = FEM_SUPPORTS[supports]
        sups = [{"grid": sides, "fix": ["ux", "uy", "uz"]}] if sides else []
        fem = make.make_fem_analysis(n, thickness=t, element_size=h or None, supports=sups, loads=loads)
        out.append(fem)
        lines.append(f"{n.Label}: FEM analysis {fem['analysis'].Label} "
                     f"({'pinned ' + ', '.join(sides) if sides else 'no supports: add them'}); "
                     f"mesh {fem['mesh'].Label} with Gmsh, then run {fem['solver'].Label}")
    return "\n".join(lines), out
