"""CalculiX (``ccx``): input deck, run, and the results read back.

The deck is plain Abaqus-style text: ``S8R`` shells (or ``B32R`` beams with rectangular sections),
one linear elastic material, ``*BOUNDARY`` per supported node, and one step per analysis (``*STATIC``,
``*BUCKLE``), every load as consistent nodal forces (``*CLOAD``) computed by
:mod:`cyclidic_cad.structure.loads`.  ``ccx`` runs in a temporary folder with a timeout; its
``.dat`` file (displacements, reaction totals, buckling factors, 7 digits) and ``.frd`` file
(stresses and mode shapes) are parsed here.  ``ccx`` comes from the Debian package
``calculix-ccx``; it is found on ``PATH``, through ``$CCX``, or given explicitly.

>>> try:
...     find_ccx("/nonexistent/ccx")
... except SolverNotFound as err:
...     print(err)
ccx not found at '/nonexistent/ccx'
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["find_ccx", "SolverError", "SolverNotFound", "InsufficientSupportError", "SolverTimeout",
           "SolverOutOfMemory", "CcxResult", "run_ccx", "read_frd", "read_dat"]


class SolverNotFound(RuntimeError):
    """No ``ccx`` executable."""


class SolverError(RuntimeError):
    """``ccx`` failed; the message holds its error lines."""


class InsufficientSupportError(CyclidicInputError):
    """The stiffness matrix is singular: the supports leave a rigid-body motion free."""


class SolverTimeout(CyclidicInputError):
    """``ccx`` did not finish within the analysis file's ``timeout`` (the user's limit)."""


class SolverOutOfMemory(CyclidicInputError):
    """``ccx`` could not allocate its memory: the model is too large for the machine."""


def find_ccx(path: str | None = None) -> str:
    """The ``ccx`` executable: ``path``, else ``$CCX``, else ``ccx`` on ``PATH``."""
    for cand in (path, os.environ.get("CCX"), "ccx"):
        if not cand:
            continue
        full = shutil.which(cand)
        if full:
            return full
        if path and cand == path:
            raise SolverNotFound(f"ccx not found at {path!r}")
    raise SolverNotFound("CalculiX (ccx) is not installed: apt-get install calculix-ccx, or give its path "
                         "(--ccx PATH, or $CCX)")


@dataclass
class CcxResult:
    """What one ``ccx`` run wrote.  ``results``: a dict with (when present) the static step's
    ``U (n, 3)`` displacements from the ``.dat`` file (all nodes, in node order), ``RF_total (3,)``,
    ``RF (k, 3)`` with ``RF_nodes (k,)`` (0-based), and from the ``.frd`` file ``S (n, 6)`` stresses
    (xx, yy, zz, xy, yz, zx); the buckling ``factors (b,)`` (``.dat``) and ``modes``: list of
    ``(factor, U (n, 3))`` (``.frd``)."""

    results: dict = field(default_factory=dict)
    stdout: str = ""
    seconds: float = 0.0
    deck: str = ""


_ERR = re.compile(r"^\s*\*ERROR.*$", re.M)


def run_ccx(deck: str, n_nodes: int, ccx: str | None = None, timeout: float = 3600.0, threads: int = 1,
            keep: str | None = None, jobname: str = "job", static: bool = True) -> CcxResult:
    """Write ``deck``, run ``ccx`` on it, parse the results (``n_nodes`` nodes, numbered 1..n).

    ``keep``: a folder to copy the run's files into (for inspection).  Raises
    :class:`InsufficientSupportError` when the matrix is singular, :class:`SolverError` on any
    other failure or on the timeout.
    """
    import time
    exe = find_ccx(ccx)
    with tempfile.TemporaryDirectory(prefix="cyclidic_ccx_") as tmp:
        with open(os.path.join(tmp, jobname + ".inp"), "w") as fh:
            fh.write(deck)
        env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads),
                   CCX_NPROC_RESULTS=str(threads), CCX_NPROC_STIFFNESS=str(threads))
        t0 = time.perf_counter()
        try:
            proc = subprocess.run([exe, "-i", jobname], cwd=tmp, env=env, capture_output=True, text=True,
                                  timeout=timeout)
        except subprocess.TimeoutExpired:
            raise SolverTimeout(f"timeout: ccx did not finish within {timeout:g} s (raise 'timeout' in the analysis "
                                "file)", parameter="timeout") from None
        seconds = time.perf_counter() - t0
        out = proc.stdout + proc.stderr
        if keep:
            os.makedirs(keep, exist_ok=True)
            for f in os.listdir(tmp):
                shutil.copy(os.path.join(tmp, f), keep)
            with open(os.path.join(keep, jobname + ".log"), "w") as fh:
                fh.write(out)
        _check(out, proc.returncode)
        dat = os.path.join(tmp, jobname + ".dat")
        frd = os.path.join(tmp, jobname + ".frd")
        d = read_dat(dat, n_nodes) if os.path.exists(dat) else {}
        blocks = read_frd(frd, n_nodes) if os.path.exists(frd) else []
    nmodes = len(d.get("factors", ()))
    return CcxResult(_merge(d, blocks, static, nmodes), out, seconds, deck)


def _check(out: str, code: int) -> None:
    low = out.lower()
    if ("singular" in low or "zero pivot" in low or "numerically singular" in low or "too small pivot" in low
            or "nonpositive pivot" in low):
        raise InsufficientSupportError(
            "the stiffness matrix is singular: the supports do not hold the structure (some rigid-body "
            "motion is free; fix more degrees of freedom, or check symmetry planes)", parameter="supports")
    errs = _ERR.findall(out)
    if "error allocating memory" in low or "cannot allocate memory" in low:
        raise SolverOutOfMemory("ccx ran out of memory: the model is too large for this machine (a larger "
                                "element_size, fewer buckling_modes)", parameter="element_size")
    if errs or code != 0:
        last = [ln.strip() for ln in out.strip().splitlines()[-3:] if ln.strip()]
        lines = "; ".join(e.strip() for e in errs[:3]) or " / ".join(last) or "no message"
        raise SolverError(f"ccx failed (exit status {code}): {lines}")


# ---------------------------------------------------------------------------- .dat
_FACTOR = re.compile(r"^\s*\d+\s+[-+0-9.Ee]+\s*$")


def read_dat(path: str, n_nodes: int) -> dict:
    """Parse a CalculiX ``.dat`` file: the first step's ``U (n, 3)``, ``RF (k, 3)`` with ``RF_nodes (k,)``
    and ``RF_total (3,)``, and the buckling ``factors``.  (Print requests stay active in later steps,
    so only the first block of each kind is the static step's.)"""
    with open(path, errors="replace") as fh:
        lines = fh.read().splitlines()
    out: dict = {}
    i = 0
    while i < len(lines):
        low = lines[i].strip().lower()
        if low.startswith("b u c k l i n g   f a c t o r   o u t p u t") and "factors" not in out:
            facs = []
            i += 1
            while i < len(lines) and not _FACTOR.match(lines[i]):
                i += 1
            while i < len(lines) and _FACTOR.match(lines[i]):
                facs.append(float(lines[i].split()[1]))
                i += 1
            out["factors"] = np.array(facs)
            continue
        kind = ("U" if low.startswith("displacements (vx,vy,vz)") else
                "RF" if low.startswith("forces (fx,fy,fz)") else
                "RF_total" if low.startswith("total force (fx,fy,fz)") else None)
        if kind is None:
            i += 1
            continue
        i += 1
        while i < len(lines) and not lines[i].strip():
            i += 1
        rows = []
        while i < len(lines) and lines[i].strip() and _isnum(lines[i].split()[0]):
            rows.append([float(x) for x in lines[i].split()])
            i += 1
        if kind in out:
            continue
        if kind == "U":
            arr = np.array(rows).reshape(-1, 4)
            U = np.zeros((n_nodes, 3))
            keep = arr[:, 0].astype(int) <= n_nodes
            U[arr[keep, 0].astype(int) - 1] = arr[keep, 1:4]
            out["U"] = U
        elif kind == "RF":
            arr = np.array(rows).reshape(-1, 4)
            arr = arr[arr[:, 0].astype(int) <= n_nodes]
            out["RF_nodes"] = arr[:, 0].astype(int) - 1
            out["RF"] = arr[:, 1:4]
        else:
            out["RF_total"] = np.array(rows[0][-3:])
    return out


def _isnum(x):
    try:
        float(x)
        return True
    except ValueError:
        return False


# ---------------------------------------------------------------------------- .frd
def read_frd(path: str, n_nodes: int) -> list:
    """Parse the nodal result blocks of an ASCII ``.frd`` file: a list of ``(step, name, value, array)``
    with ``array (n_nodes, k)`` for nodes 1..n_nodes (``value``: the block's step value, e.g. the
    buckling factor).  Fixed columns: ``-1`` records hold the node number (10 characters) and values of
    12 characters each."""
    blocks = []
    with open(path, errors="replace") as fh:
        it = iter(fh)
        for line in it:
            if not line.startswith("  100C"):
                continue
            value = float(line[12:24])
            head = next(it)
            name = head[5:13].strip()
            ncomp = int(head[13:18])
            for _ in range(ncomp):
                next(it)
            data = np.zeros((n_nodes, ncomp))
            for row in it:
                if row.startswith(" -3"):
                    break
                if row.startswith(" -1"):
                    nid = int(row[3:13])
                    if nid > n_nodes:
                        continue
                    body = row.rstrip("\n")
                    k = min(ncomp, (len(body) - 13) // 12)
                    data[nid - 1, :k] = [float(body[13 + 12 * j:25 + 12 * j]) for j in range(k)]
            blocks.append((None, name, value, data))
    return blocks


def _merge(dat: dict, blocks: list, static: bool, modes: int) -> dict:
    """Attach frd blocks: the first stress block to the static step; the last ``modes`` displacement
    blocks are the buckling modes (the buckling step first writes its base state)."""
    out = dict(dat)
    stress = [b for b in blocks if b[1] == "STRESS"]
    disp = [b for b in blocks if b[1] == "DISP"]
    if static and stress:
        out["S"] = stress[0][3][:, :6]
    if modes:
        out["modes"] = [(b[2], b[3][:, :3]) for b in disp[-modes:]]
    return out
