"""A matched regions result as one generalized cyclidic net: the seams become creases.

Where every seam edge is shared (the two sides' arcs coincide, :attr:`RegionsResult.shared`),
the two regions' frames across a seam edge differ exactly by a rotation about the arc's tangent:
a crease (:mod:`cyclidic_cad.creases`).  The crossing rule of :class:`~cyclidic_cad.frames.Transport`
carries face ``X``'s corner-0 frame ``F_X`` over its side ``s`` into face ``Y`` (side ``r``) as
``F_Y = L_r^T L_s F_X P_s K(phi) P_r``, so the crease angle of a seam edge is read off
``K = P_s F_X^T L_s^T L_r F_Y P_r`` (signed; the rest of ``K`` must be the crease matrix, which
is checked).  One :class:`~cyclidic_cad.creases.Crease` per run of seam edges (the angle is
constant along a run) and region 0's frame give :func:`combined_net`: one net on the whole mesh
whose patches are the regions' patches.  The irregular vertices where seams meet are corners of
the creases, which :class:`~cyclidic_cad.CyclidicNet` accepts when the frame closes round them.

>>> import numpy as np
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.regions import build_regions
>>> mesh = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))
>>> res = build_regions(mesh, [[15, 16, 17, 18, 19]])         # the frame continues: no crease
>>> net = res.as_net()
>>> net.creases, net == CyclidicNet.natural(mesh)
((), True)
"""
from __future__ import annotations

import numpy as np

from ..creases import Crease
from ..frames import SWAP, Frame, _corner_left, crease_matrix
from ..net import CyclidicNet
from .seams import SeamError

__all__ = ["seam_crease_angles", "seam_creases", "combined_net", "RegionsNotSharedError"]


class RegionsNotSharedError(SeamError):
    """The regions do not meet along some seam edges (a gap), so they are not one net."""


def seam_crease_angles(result) -> tuple[np.ndarray, np.ndarray]:
    """``(angles (s,), residual (s,))``: per seam edge the signed crease angle (radians, the
    :class:`~cyclidic_cad.creases.Crease` convention: positive = ridge) with which the frame of the
    region on side 0 crosses into the region on side 1, and the largest entry of ``K - K(phi)``
    (0 iff the two frames differ by a crease: the arcs are shared)."""
    sp = result.split
    mesh = sp.mesh
    s = len(sp.edges)
    if not s:
        return np.zeros(0), np.zeros(0)
    X, sx, Y = sp.faces[:, 0], sp.sides[:, 0], sp.faces[:, 1]
    a = mesh.faces[X, sx]
    r = np.argmax(mesh.faces[Y] == a[:, None], axis=1)
    FX = np.stack([result.nets[g].frames[sp.regions[g].local(f)] for g, f in zip(sp.region_pair[:, 0], X)])
    FY = np.stack([result.nets[g].frames[sp.regions[g].local(f)] for g, f in zip(sp.region_pair[:, 1], Y)])
    q = mesh.quads
    Ls, Lr = _corner_left(q[X], sx), _corner_left(q[Y], r)
    Ps = np.where((sx % 2 == 1)[:, None, None], SWAP, np.eye(3))
    Pr = np.where((r % 2 == 1)[:, None, None], SWAP, np.eye(3))
    K = Ps @ np.transpose(FX, (0, 2, 1)) @ np.transpose(Ls, (0, 2, 1)) @ Lr @ FY @ Pr
    phi = np.arctan2(-K[:, 2, 0], K[:, 2, 2])
    return phi, np.abs(K - crease_matrix(phi)).reshape(s, -1).max(axis=1)


def _not_shared(result, residual, tol) -> np.ndarray:
    return np.nonzero(~np.asarray(result.shared, dtype=bool) | (residual > tol.frame))[0]


def seam_creases(result, tol=None) -> tuple:
    """The seams of a matched ``result`` as :class:`~cyclidic_cad.creases.Crease` polylines: one
    per run of seam edges whose crease angle is not 0 (within ``tol.angle``), with the run's mean
    angle.  Raises :class:`RegionsNotSharedError` naming the seam edges that are not shared (with
    their gaps), and :class:`SeamError` where the angle changes along a run by more than
    ``tol.angle``."""
    tol = result.nets[0].tol if tol is None else tol
    phi, residual = seam_crease_angles(result)
    sp = result.split
    bad = _not_shared(result, residual, tol)
    if len(bad):
        w = bad[np.argsort(-np.asarray(result.gap)[bad])]
        listed = ", ".join("-".join(map(str, sp.vertex_pair(int(k)))) + f" (seam {int(sp.seam[k])}, gap "
                           f"{result.gap[k]:.3g})" for k in w[:10])
        err = RegionsNotSharedError(
            f"the regions are not one net: {len(bad)} of {len(sp.edges)} seam edges are not shared (the two sides' "
            f"arcs do not meet): {listed}" + (" ..." if len(w) > 10 else "")
            + "; circularize with seam matching (build_regions(match_seams=True)) or keep the regions apart",
            edge=sp.vertex_pair(int(w[0])))
        err.edges = [sp.vertex_pair(int(k)) for k in w]
        err.gaps = [float(result.gap[k]) for k in w]
        raise err
    out = []
    for run in range(len(sp.run_first)):
        ks = np.nonzero(sp.run == run)[0]
        mean = float(np.mean(phi[ks]))
        worst = int(ks[np.argmax(np.abs(phi[ks] - mean))])
        if abs(phi[worst] - mean) > tol.angle:
            raise SeamError(f"the crease angle changes along seam {int(sp.seam[ks[0]])}: "
                            f"{np.degrees(phi[ks].min()):.6g}..{np.degrees(phi[ks].max()):.6g} deg on one run "
                            f"(edge {'-'.join(map(str, sp.vertex_pair(worst)))})", edge=sp.vertex_pair(worst))
        if abs(mean) > tol.angle:
            out.append(Crease([sp.vertex_pair(int(k)) for k in ks], mean))
    return tuple(out)


def combined_net(result, tol=None) -> CyclidicNet:
    """One :class:`~cyclidic_cad.CyclidicNet` on ``result.split.mesh``: region 0's frame and the
    seams as creases (:func:`seam_creases`).  Its patches are the regions' patches (the regions'
    frames are the ones it carries).  Raises :class:`RegionsNotSharedError` when the regions do not
    meet, ``SeamError`` when the seam matching did not converge (no nets), and the net's own
    errors (e.g. :class:`~cyclidic_cad.errors.FrameClosureError`) when the frame does not close."""
    if not result.converged:
        raise SeamError(f"no nets to combine: {result.message}")
    tol = result.nets[0].tol if tol is None else tol
    creases = seam_creases(result, tol)
    reg = result.split.regions[0]
    f = result.frames[0]
    frame = Frame(int(reg.faces[f.face]), f.vertex, f.normal, f.tangent)
    return CyclidicNet(result.split.mesh, frame, creases, tol)
