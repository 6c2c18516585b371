"""Result files: VTU for ParaView (meshio), the JSON summary, and a picture (matplotlib, headless).

meshio and matplotlib are imported inside the functions that write those files (the ``structure``
extra); the rest of the package needs numpy only.

The JSON summary of a (not yet solved) beam model under its self-weight:

>>> import json, os, tempfile
>>> import numpy as np
>>> from cyclidic_cad.structure import AnalysisSpec, BeamModel, StructureResult
>>> from cyclidic_cad.structure.loads import nodal_forces
>>> beam = BeamModel(nodes=np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), elements=np.array([[0, 1, 2]]),
...                  section=np.array([[0.1, 0.05]]), axis_normal=np.array([[0.0, 0, 1]]),
...                  element_kind=np.array([0]), vertex_nodes=np.array([0, 2]),
...                  edge_segments=[np.array([[0, 1, 2]])], panel_quads=np.zeros((0, 4), dtype=int))
>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "loads": [{"type": "gravity", "g": [0, 0, -10]}], "supports": [{"vertices": [0], "fix": ["ux"]}]})
>>> res = StructureResult(beam, spec, nodal_forces(beam, spec, None))
>>> path = write_summary(os.path.join(tempfile.mkdtemp(), "beam.analysis.json"), res)
>>> s = json.load(open(path))
>>> s["element_type"], s["nodes"], [round(x, 9) for x in s["load_sum"]]
('B32R', 3, [0.0, 0.0, -785.0])
"""
from __future__ import annotations

import json
import os

import numpy as np

from ..atomic import atomic_path, atomic_write_text
from .solve import StructureResult

__all__ = ["write_vtu", "write_summary", "write_picture", "write_results"]


def _cells(model):
    if model.kind == "shell":
        return [("quad8", model.elements)]
    return [("line3", model.elements[:, [0, 2, 1]])]


def write_vtu(path, res: StructureResult) -> str:
    """The model with point data ``U``, ``|U|``, ``S``, ``von_mises``, ``F`` (applied nodal forces) and
    ``mode_k`` (buckling modes) written as VTU (ParaView)."""
    import meshio
    m = res.model
    pd = {"F": res.forces}
    if res.U is not None:
        pd["U"] = res.U
        pd["U_magnitude"] = np.linalg.norm(res.U, axis=1)
    if res.S is not None:
        pd["S"] = res.S
        pd["von_mises"] = res.von_mises()
    if res.modes is not None:
        for k, u in enumerate(res.modes):
            pd[f"mode_{k + 1}"] = u
    cd = {}
    if m.kind == "shell":
        cd["net_face"] = [m.element_face.astype(np.int32)]
    else:
        cd["member"] = [m.element_kind.astype(np.int32)]
    mesh = meshio.Mesh(m.nodes, _cells(m), point_data=pd, cell_data=cd)
    with atomic_path(path, suffix=".vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    return os.fspath(path)


def write_summary(path, res: StructureResult, extra: dict | None = None) -> str:
    d = res.summary()
    if extra:
        d.update(extra)
    atomic_write_text(path, json.dumps(d, indent=1, allow_nan=False, default=_nan))
    return os.fspath(path)


def _nan(x):  # pragma: no cover - json default for numpy scalars
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(type(x))


def _outline(model):
    """Line segments ``(k, 2, 3)`` that draw the model: element edges (shell) or the elements (beams)."""
    if model.kind == "shell":
        E = model.elements
        seg = np.stack([E[:, [0, 4, 1, 5, 2, 6, 3, 7]], np.roll(E[:, [0, 4, 1, 5, 2, 6, 3, 7]], -1, axis=1)], -1)
        return seg.reshape(-1, 2)
    E = model.elements
    return np.concatenate([E[:, [0, 1]], E[:, [1, 2]]])


def write_picture(path, res: StructureResult, azimuth: float = -55.0, elevation: float = 28.0,
                  size=(1200, 520)) -> str:
    """Deformed shape coloured by displacement magnitude, and the first buckling mode (when there is
    one), side by side; deformations scaled to 10 % of the model's size."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
    m = res.model
    X = m.nodes
    scale = float(np.ptp(X, axis=0).max()) or 1.0
    panels = []
    if res.U is not None:
        panels.append(("static: |U| (m), deformation x{:.3g}", res.U, np.linalg.norm(res.U, axis=1)))
    if res.modes is not None and len(res.modes):
        u = res.modes[0]
        panels.append((f"buckling mode 1, factor {res.buckling_factors[0]:.4g}", u, np.linalg.norm(u, axis=1)))
    fig = plt.figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    for k, (title, U, c) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        umax = float(np.abs(U).max()) or 1.0
        f = 0.1 * scale / umax
        Y = X + f * U
        cmax = float(c.max()) or 1.0
        cmap = plt.get_cmap("viridis")
        if m.kind == "shell":
            quads = Y[m.elements[:, :4]]
            cols = cmap(c[m.elements[:, :4]].mean(axis=1) / cmax)
            ax.add_collection3d(Poly3DCollection(quads, facecolors=cols, edgecolors=(0, 0, 0, 0.15), linewidths=0.2))
        else:
            seg = Y[_outline(m)]
            cc = cmap(c[_outline(m)].mean(axis=1) / cmax)
            ax.add_collection3d(Line3DCollection(seg, colors=cc, linewidths=1.2))
        lo, hi = Y.min(axis=0), Y.max(axis=0)
        mid, half = 0.5 * (lo + hi), 0.5 * float((hi - lo).max())
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elevation, azimuth)
        ax.set_axis_off()
        ax.set_title(title.format(f) if "{" in title else title, fontsize=9)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, cmax))
        fig.colorbar(sm, ax=ax, shrink=0.6, pad=0.0)
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return os.fspath(path)


def write_results(out_dir, name: str, res: StructureResult, extra: dict | None = None,
                  formats=("json", "vtu", "png")) -> dict:
    """Write ``NAME.analysis.json`` (always), ``NAME.vtu``, ``NAME.analysis.png``; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    files = {}
    if "vtu" in formats:
        files["vtu"] = write_vtu(os.path.join(out_dir, name + ".vtu"), res)
    if "png" in formats:
        files["png"] = write_picture(os.path.join(out_dir, name + ".analysis.png"), res)
    files["json"] = os.path.join(out_dir, name + ".analysis.json")
    write_summary(files["json"], res, {**(extra or {}), "files": {k: os.path.basename(v) for k, v in files.items()}})
    return files
