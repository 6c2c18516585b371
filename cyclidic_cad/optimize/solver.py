"""Sparse Levenberg–Marquardt with the per-face auxiliaries eliminated (Schur complement).

The normal matrix of the problem ``[[Hxx, Hxa], [Hax, Haa]]`` has a block-diagonal ``Haa``
(each face's auxiliaries appear only in that face's rows), so they are eliminated exactly:
``S = Hxx - Hxa Haa^-1 Hax`` is a sparse matrix over the vertex unknowns only, with the pattern
of the vertex–face incidence, factorised by SuperLU.  Nothing of size vertices² is ever formed.

One vertex unknown ``x``, one face auxiliary ``y`` and the residuals ``x - 1, y - 2, x - y``:
the Gauss–Newton step from 0 is the least-squares solution ``x = 4/3, y = 5/3``:

>>> import numpy as np, scipy.sparse as sp
>>> solver = SchurSolver(m=1, s=1)
>>> Jx, Ja = sp.csr_matrix([[1.0], [0.0], [1.0]]), sp.csr_matrix([[0.0], [1.0], [-1.0]])
>>> dx, da = solver.step(Jx, Ja, np.array([-1.0, -2.0, 0.0]), None, None, lam=1e-12)
>>> np.round(3 * dx, 9), np.round(3 * da, 9), solver.factorizations
(array([4.]), array([5.]), 1)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["LMState", "SchurSolver"]


@dataclass
class LMState:
    """Damping state (Nielsen's update rule)."""

    lam: float = 1e-3
    nu: float = 2.0
    lam_min: float = 1e-10
    lam_max: float = 1e10
    history: list = field(default_factory=list)

    def accept(self, rho: float):
        factor = 0.1 if rho > 0.75 else max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
        self.lam = max(self.lam_min, self.lam * factor)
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


def _pcg(A, b, apply_m, tol, maxiter, probe=3, probe_tol=1e-2):
    """Preconditioned conjugate gradients; returns ``(x, converged, iterations)``.  Gives up
    early when after ``probe`` iterations the relative residual is still above ``probe_tol``
    (the preconditioner is then too far from the matrix to be worth it)."""
    x = np.zeros_like(b)
    r = b.copy()
    bn = float(np.linalg.norm(b))
    if bn == 0:
        return x, True, 0
    z = apply_m(r)
    p = z.copy()
    rz = float(r @ z)
    for k in range(1, maxiter + 1):
        Ap = A @ p
        pAp = float(p @ Ap)
        if not pAp > 0:
            return x, False, k
        alpha = rz / pAp
        x += alpha * p
        r -= alpha * Ap
        rel = np.linalg.norm(r) / bn
        if rel <= tol:
            return x, True, k
        if k == probe and rel > probe_tol:
            return x, False, k
        z = apply_m(r)
        rz_new = float(r @ z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x, False, maxiter


class SchurSolver:
    """Solves ``(J^T J + Q + lam I) delta = -(J^T r + gq)`` for ``delta = (dx, da)``.

    ``Jx: (k, N)`` constraint rows over the vertex unknowns, ``Ja: (k, m s)`` over the
    auxiliaries (``s`` per face), ``Q: (N, N)`` the Gauss–Newton matrix of the (linear) soft
    terms, ``gq: (N,)`` their gradient.  The Schur complement is factorised by SuperLU; the
    factorisation is kept and used as the preconditioner of conjugate gradients on the next
    systems (the matrix changes little from one iteration to the next), and only refactorised
    when that does not converge within ``pcg_maxiter`` iterations.
    """

    def __init__(self, m: int, s: int, *, pcg_tol: float = 1e-9, pcg_maxiter: int = 15):
        self.m, self.s = m, s
        self.lu = None
        self.pcg_tol, self.pcg_maxiter = pcg_tol, pcg_maxiter
        self.factorizations = 0
        self.pcg_iterations = 0

    def step(self, Jx, Ja, r, Q, gq, lam, reuse=True, Qp=None, damp=None):
        """One solve; ``reuse=False`` forces a fresh factorisation.  ``Qp``: an SPD majorant of
        ``Q`` with no entries outside the pattern of ``Jx^T Jx``; the factorised matrix uses it
        (less fill), conjugate gradients then solve the exact system with it as preconditioner.
        ``damp: (N,)``: per-unknown factor on the damping of the vertex unknowns (default 1)."""
        m, s = self.m, self.s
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
        Hxx = Hxx + (lam * sp.identity(N, format="csr") if damp is None else sp.diags(lam * damp, format="csr"))
        HB = (Hxa @ B).tocsr()
        S = (Hxx - HB @ Hxa.T).tocsc()
        gx = -(JxT @ r)
        if gq is not None:
            gx = gx - gq
        rhs = gx - HB @ ga
        dx, ok = None, False
        if self.lu is not None and reuse:
            dx, ok, k = _pcg(S, rhs, self.lu.solve, self.pcg_tol, self.pcg_maxiter)
            self.pcg_iterations += k
        if not ok:
            M = S if Qp is None else (S - Q + Qp).tocsc()
            self.lu = spla.splu(M, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                options={"SymmetricMode": True})
            self.factorizations += 1
            if Qp is None:
                dx = self.lu.solve(rhs)
            else:
                dx, ok, k = _pcg(S, rhs, self.lu.solve, self.pcg_tol, 4 * self.pcg_maxiter, probe=10 ** 9)
                self.pcg_iterations += k
        da = np.einsum("mij,mj->mi", Binv, (ga - Hxa.T @ dx).reshape(m, s)).reshape(-1)
        return dx, da
