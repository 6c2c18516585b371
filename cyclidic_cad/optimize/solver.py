"""Sparse Levenberg–Marquardt with the per-face auxiliaries eliminated (Schur complement).

The normal matrix of the problem ``[[Hxx, Hxa], [Hax, Haa]]`` has a block-diagonal ``Haa``
(each face's auxiliaries appear only in that face's rows), so they are eliminated exactly:
``S = Hxx - Hxa Haa^-1 Hax`` is a sparse matrix over the vertex unknowns only, with the pattern
of the vertex–face incidence, factorised by SuperLU.  Nothing of size vertices² is ever formed.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["LMState", "schur_step"]


@dataclass
class LMState:
    """Damping state (Nielsen's update rule)."""

    lam: float = 1e-3
    nu: float = 2.0
    lam_min: float = 1e-9
    lam_max: float = 1e10
    history: list = field(default_factory=list)

    def accept(self, rho: float):
        self.lam = max(self.lam_min, self.lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3))
        self.nu = 2.0

    def reject(self):
        self.lam = self.lam * self.nu
        self.nu *= 2.0


def _block_diag(H: sp.spmatrix, m: int, s: int) -> np.ndarray:
    """Dense ``(m, s, s)`` diagonal blocks of a block-diagonal sparse matrix."""
    coo = H.tocoo()
    out = np.zeros((m, s, s))
    np.add.at(out, (coo.row // s, coo.row % s, coo.col % s), coo.data)
    return out


def schur_step(Jx: sp.csr_matrix, Ja: sp.csr_matrix, r: np.ndarray, Q: sp.spmatrix | None, gq: np.ndarray | None,
               m: int, s: int, lam: float):
    """Solve ``(J^T J + Q + lam I) delta = -(J^T r + gq)`` for ``delta = (dx, da)``.

    ``Jx: (k, N)`` constraint rows over the vertex unknowns, ``Ja: (k, m s)`` over the
    auxiliaries (block structure ``s`` per face), ``Q: (N, N)`` the Gauss–Newton matrix of the
    (linear) soft terms, ``gq: (N,)`` their gradient.
    """
    N = Jx.shape[1]
    JaT = Ja.T.tocsr()
    Haa = _block_diag(JaT @ Ja, m, s) + lam * np.eye(s)
    Binv = np.linalg.inv(Haa)
    ga = -(JaT @ r)
    if N == 0:
        da = np.einsum("mij,mj->mi", Binv, ga.reshape(m, s)).reshape(-1)
        return np.zeros(0), da
    B = sp.bsr_matrix((Binv, np.arange(m), np.arange(m + 1)), shape=(m * s, m * s))
    JxT = Jx.T.tocsr()
    Hxa = (JxT @ Ja).tocsr()
    Hxx = JxT @ Jx
    if Q is not None:
        Hxx = Hxx + Q
    Hxx = Hxx + lam * sp.identity(N, format="csr")
    HB = (Hxa @ B).tocsr()
    S = (Hxx - HB @ Hxa.T).tocsc()
    gx = -(JxT @ r)
    if gq is not None:
        gx = gx - gq
    rhs = gx - HB @ ga
    lu = spla.splu(S, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    dx = lu.solve(rhs)
    da = np.einsum("mij,mj->mi", Binv, (ga - Hxa.T @ dx).reshape(m, s)).reshape(-1)
    return dx, da
