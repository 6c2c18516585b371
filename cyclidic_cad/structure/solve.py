"""Solve a model with CalculiX and gather the results per net vertex.

The gridshell of a cylinder net under its self-weight, pinned along both straight sides, is in
equilibrium: CalculiX's reaction totals balance the applied load (needs ``ccx``):

>>> from cyclidic_cad import CyclidicNet, primitives
>>> from cyclidic_cad.structure import AnalysisSpec
>>> from cyclidic_cad.structure.gridshell import gridshell_model
>>> net = CyclidicNet.natural(primitives.cylinder(radius=3, height=2, nu=2, nv=1, u_range=(0, 1.0)))
>>> spec = AnalysisSpec.from_dict({"model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
...     "section": {"height": 0.1, "width": 0.05, "panel_counts": 1}, "loads": [{"type": "gravity"}],
...     "supports": [{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}]})
>>> res = solve(gridshell_model(net, spec), spec, net.mesh)
>>> bool(res.load_sum[2] < 0), bool(res.imbalance < 1e-6), bool(0 < res.max_displacement < 0.01)
(True, True, True)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .ccx import InsufficientSupportError, SolverError, run_ccx
from .deck import support_dofs, write_deck
from .loads import nodal_forces
from .spec import AnalysisSpec, StructureInputError

__all__ = ["solve", "StructureResult"]


@dataclass
class StructureResult:
    """Results of an analysis.

    Attributes
    ----------
    model: ShellMesh | BeamModel
    spec: AnalysisSpec
    forces: (n, 3) float
        Applied nodal forces (all loads).
    U: (n, 3) float or None
        Static displacements at every node.
    S: (n, 6) float or None
        Stresses at every node as CalculiX reports them (xx, yy, zz, xy, yz, zx).
    vertex_displacements: (nv, 3) float or None
        ``U`` at the net's vertices (NaN for vertices used by no face).
    reactions: (k, 3) float, reaction_nodes: (k,) int
        Reaction forces at the supported nodes.
    reaction_sum, load_sum: (3,) float
        ``reaction_sum`` from CalculiX's totals; ``load_sum`` the sum of ``forces``.
    buckling_factors: (b,) float or None
        The first load factors of ``*BUCKLE`` (the load times the factor buckles the structure).
    modes: (b, n, 3) float or None
        Buckling mode shapes (CalculiX's normalisation).
    timings: dict
        Seconds per stage (``mesh``, ``loads``, ``deck``, ``ccx``, ``parse``).
    """

    model: object
    spec: AnalysisSpec
    forces: np.ndarray
    U: np.ndarray | None = None
    S: np.ndarray | None = None
    vertex_displacements: np.ndarray | None = None
    reactions: np.ndarray | None = None
    reaction_nodes: np.ndarray | None = None
    reaction_sum: np.ndarray | None = None
    buckling_factors: np.ndarray | None = None
    modes: np.ndarray | None = None
    timings: dict = field(default_factory=dict)
    deck: str = ""

    @property
    def load_sum(self) -> np.ndarray:
        return self.forces.sum(axis=0)

    @property
    def imbalance(self) -> float:
        """``|reaction_sum + load_sum| / |load_sum|`` (0 when in equilibrium)."""
        if self.reaction_sum is None:
            return float("nan")
        ref = max(np.linalg.norm(self.load_sum), np.abs(self.forces).sum() * 1e-300, 1e-300)
        return float(np.linalg.norm(self.reaction_sum + self.load_sum) / ref)

    @property
    def max_displacement(self) -> float:
        return float(np.linalg.norm(self.U, axis=1).max()) if self.U is not None else float("nan")

    @property
    def max_displacement_node(self) -> int:
        return int(np.argmax(np.linalg.norm(self.U, axis=1)))

    def von_mises(self) -> np.ndarray:
        """``(n,)`` von Mises stress of ``S``."""
        s = self.S
        return np.sqrt(0.5 * ((s[:, 0] - s[:, 1]) ** 2 + (s[:, 1] - s[:, 2]) ** 2 + (s[:, 2] - s[:, 0]) ** 2)
                       + 3 * (s[:, 3] ** 2 + s[:, 4] ** 2 + s[:, 5] ** 2))

    def summary(self) -> dict:
        """The JSON summary (``NAME.analysis.json``)."""
        m = self.model
        out = {"model": m.kind, "nodes": int(m.n_nodes), "elements": int(m.n_elements),
               "element_type": "S8R" if m.kind == "shell" else "B32R",
               "analyses": list(self.spec.analyses), "load_sum": self.load_sum.tolist()}
        if self.U is not None:
            k = self.max_displacement_node
            vd = self.vertex_displacements
            out.update({
                "displacements": [None if not np.all(np.isfinite(r)) else r for r in vd.tolist()],
                "max_displacement": self.max_displacement,
                "max_displacement_at": m.nodes[k].tolist(),
                "max_displacement_vector": self.U[k].tolist(),
                "max_vertical_deflection": float(np.abs(self.U[:, 2]).max()),
                "reaction_sum": self.reaction_sum.tolist(),
                "imbalance": self.imbalance})
            if self.S is not None and m.kind == "shell":
                vm = self.von_mises()
                out["max_von_mises"] = float(vm.max())
                out["max_von_mises_at"] = m.nodes[int(np.argmax(vm))].tolist()
        if self.buckling_factors is not None:
            out["buckling_factors"] = self.buckling_factors.tolist()
        out["timings_s"] = dict(self.timings)
        return out


SINGULAR_IMBALANCE = 1e-4
_MOTIONS = ("translation along x", "translation along y", "translation along z", "rotation about x",
            "rotation about y", "rotation about z")


def check_rigid_body(nodes, fixed: dict) -> None:
    """Refuse supports that leave a rigid-body motion free: the fixed degrees of freedom must
    see all six motions ``u = t + w x (x - c)`` (rank 6).  ``nodes (n, 3)``, ``fixed`` ``{node: dofs}``."""
    if not fixed:
        raise InsufficientSupportError("no supported node: the structure would move freely", parameter="supports")
    c = nodes.mean(axis=0)
    rows = []
    for n, dofs in fixed.items():
        x = nodes[n] - c
        for d in dofs:
            r = np.zeros(6)
            if d <= 3:
                r[d - 1] = 1.0
                e = np.zeros(3)
                e[d - 1] = 1.0
                r[3:] = np.cross(x, e)     # e . (w x x) = w . (x x e)
            else:
                r[d + 2 - 3] = 1.0
            rows.append(r)
    A = np.array(rows)
    scale = np.ptp(nodes, axis=0).max() or 1.0
    A[:, 3:] /= scale
    _, sv, vt = np.linalg.svd(A, full_matrices=True)
    rank = int((sv > 1e-9 * sv.max()).sum())
    if rank < 6:
        free = vt[rank:]
        names = [_MOTIONS[int(np.argmax(np.abs(v)))] for v in free]
        raise InsufficientSupportError(
            f"the supports leave {6 - rank} rigid-body motion(s) free ({', '.join(names)}): fix more degrees of "
            "freedom", parameter="supports")


def _tail(text: str) -> str:
    """The last lines of a solver's output, on one line."""
    return " / ".join(ln.strip() for ln in text.strip().splitlines()[-3:] if ln.strip()) or "no output"


def free_dofs(model, fixed: dict) -> int:
    """Degrees of freedom of ``model`` (6 per node) that no support fixes."""
    return 6 * int(model.n_nodes) - sum(len(d) for d in fixed.values())


def check_modes(model, spec: AnalysisSpec, fixed: dict) -> None:
    """A buckling analysis asks for fewer load factors than the model has free degrees of freedom
    (ARPACK finds fewer eigenvalues than the problem's size; CalculiX would fail allocating its
    Krylov space instead)."""
    if "buckling" not in spec.analyses:
        return
    n = free_dofs(model, fixed)
    k = int(spec.buckling_modes)
    if k >= n:
        raise StructureInputError(f"buckling_modes {k:,}: the model has {n:,} free degrees of freedom, so at most "
                                  f"{max(n - 1, 0):,} load factors", parameter="buckling_modes")
    ncv = min(4 * k, n)   # CalculiX's Krylov space: 4 vectors per mode, at most the problem's size
    need = 8.0 * (ncv * n + ncv * (ncv + 8))
    memory = machine_memory()
    if memory is not None and need > MEMORY_SHARE * memory:
        fits = int(MEMORY_SHARE * memory / (8.0 * 4 * n + 1))
        raise StructureInputError(f"buckling_modes {k:,}: CalculiX's eigenvalue solver would need about "
                                  f"{need / 1e9:,.3g} GB for them ({memory / 1e9:.3g} GB in this machine); at most "
                                  f"about {max(fits, 1):,} modes fit", parameter="buckling_modes")


#: the share of the machine's memory an analysis may ask CalculiX for
MEMORY_SHARE = 0.75


def machine_memory() -> float | None:
    """The machine's physical memory in bytes (None where unknown)."""
    try:
        import os
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not Linux
        return None


def solve(model, spec: AnalysisSpec, mesh, ccx: str | None = None, threads: int = 1, keep: str | None = None,
          title: str = "cyclidic_cad") -> StructureResult:
    """Loads, deck, ``ccx`` and results for ``model`` (a ShellMesh or BeamModel of the net whose
    QuadMesh is ``mesh``)."""
    spec = spec.resolved(mesh)
    spec.check(mesh)
    T = dict(getattr(model, "timings", {}) or {})
    t0 = time.perf_counter()
    F = nodal_forces(model, spec, mesh)
    fixed = support_dofs(model, spec, mesh)
    T["loads"] = time.perf_counter() - t0
    check_rigid_body(model.nodes, fixed)
    check_modes(model, spec, fixed)
    t0 = time.perf_counter()
    deck = write_deck(model, spec, F, fixed, title)
    T["deck"] = time.perf_counter() - t0
    res = run_ccx(deck, model.n_nodes, ccx=ccx, timeout=spec.timeout, threads=threads, keep=keep,
                  static="static" in spec.analyses)
    T["ccx"] = res.seconds
    t0 = time.perf_counter()
    out = StructureResult(model, spec, F, deck=deck)
    st = res.results
    if "static" in spec.analyses:
        if "U" not in st:
            raise SolverError("ccx wrote no displacements for the static step: " + _tail(res.stdout))
        out.U = st["U"]
        out.S = st.get("S")
        # CalculiX's RF is the internal force at the node (K u): the reaction plus the load applied there
        sup = np.array(sorted(fixed), int)
        if st.get("RF") is not None:
            out.reaction_nodes = st["RF_nodes"]
            out.reactions = st["RF"] - F[out.reaction_nodes]
        total = st.get("RF_total")
        if total is None:
            if st.get("RF") is None:
                raise SolverError("ccx wrote no reaction forces")
            total = st["RF"].sum(axis=0)
        out.reaction_sum = np.asarray(total, float) - F[sup].sum(axis=0)
        vd = np.full((mesh.n_vertices, 3), np.nan)
        ok = model.vertex_nodes >= 0
        vd[ok] = out.U[model.vertex_nodes[ok]]
        out.vertex_displacements = vd
        if not np.all(np.isfinite(out.U)):
            raise SolverError("ccx returned non-finite displacements")
        if out.imbalance > SINGULAR_IMBALANCE:
            # ccx's SPOOLES solver factors a singular matrix without a word: its reactions then miss the load
            raise InsufficientSupportError(
                f"the stiffness matrix is singular: the reactions miss the load by {out.imbalance:.3g} (relative); "
                "the supports leave a mechanism free (fix more degrees of freedom)", parameter="supports")
    if "buckling" in spec.analyses:
        if "factors" not in st:
            raise SolverError("ccx wrote no buckling factors: " + _tail(res.stdout))
        b = st
        out.buckling_factors = np.asarray(b["factors"], float)
        if b.get("modes"):
            out.modes = np.stack([u for _, u in b["modes"]])
    T["parse"] = time.perf_counter() - t0
    out.timings = T
    return out
