"""Re-read a written STEP file and say whether it is sound, at a fraction of the cost of writing it.

:func:`check_structure` (the build's check, issue 17).  By default, with the writer's manifest
(:func:`cyclidic_cad.occ.step.export_step` ``manifest=``): every byte of the file (its length and
CRC-32 against those of the bytes the writers handed to it), the product names and the
``ADVANCED_FACE`` count over the whole file, then a structural parse in numpy
(:class:`StepStructure`: header and trailer, every entity ``#id = ...;`` with a unique id and one
terminating ``;``, parentheses balanced in each, every reference outside string literals
resolving) of the file without the unsampled solids that were written from descriptions (16 per
group, evenly spaced, are kept), the surface's topology there (its face count must be the number
of patches, every edge used by one or two faces, every oriented edge in one loop), and OCCT's
reader with ``BRepCheck_Analyzer`` on :data:`SAMPLE_FACES` of the surface's faces and
:data:`SAMPLE_SOLIDS` of the kept solids (:func:`sample_rule`).  The whole-file checks are one
pass over the file in 1 MB chunks (:func:`_scan_file`).  For the 92 MB file of a 1,000-patch
grid (10,065 solids, written in 2.0-2.4 s): 0.35 s of CPU alone, 0.46 s in the build while the
picture is drawn on the other core (whole-file pass 0.22, structure 0.08, OCCT 0.16); the
result's ``timings_s`` has these stages.  ``--full`` (the build's
``--full-check``): the structural parse of the whole file and every solid.  :func:`check_step`
is the older check (OCCT parses the whole file and transfers the ``surface`` group).

Run as ``python -m cyclidic_cad.cli.stepcheck FILE SURFACE_FACES [NAMES.json|-] [--full]
[--manifest=MANIFEST.json]`` (or with ``--stdin`` alone: those arguments as one JSON list on the
first line of standard input, read after the imports) it
prints one JSON line ``{"read": bool, "valid": bool, "faces": int, "surface_faces": int,
"solids": int, "solids_checked": int, "syntax": [...], "names_missing": [...],
"names_unexpected": [...]}``: the build runs it in a second process while it writes the other
formats.  ``valid`` also needs no structural problem and no message of OCCT's reader and, with
``NAMES.json`` (a list), exactly those product names in the file.
"""
from __future__ import annotations

import json
import re
import sys
import zlib

import numpy as np

__all__ = ["check_step", "check_structure", "StepStructure", "sample_rule", "SAMPLE_SOLIDS"]


def check_step(path, surface_faces: int | None = None, names=None) -> dict:
    """``names``: the product names the file must hold (none missing, none unexpected)."""
    from ..occ.step import check_step as occ_check
    c = occ_check(path, expect_faces=surface_faces, groups=("surface",), expect_names=names)
    return {"read": bool(c.read), "valid": bool(c.ok), "faces": int(c.file_faces), "surface_faces": int(c.faces),
            "syntax": c.syntax[:10], "names_missing": c.names_missing[:10], "names_unexpected": c.names_unexpected[:10]}


# ---------------------------------------------------------------------- structural parse
_DIGITS = 12


def _decode(raw: bytes) -> str:
    """A STEP string literal's content (between the apostrophes) as text: ``''`` and ``\\\\``,
    ``\\X2\\ hhhh... \\X0\\`` and ``\\X4\\`` (UTF-16/UTF-32 hex), ``\\X\\hh`` (ISO 8859-1), raw UTF-8."""
    if b"\\" not in raw and b"''" not in raw:   # the common case: nothing escaped
        return raw.decode("utf-8", errors="replace")
    s = raw.decode("utf-8", errors="replace")

    def x2(m):
        h, k = m.group(2), 4 if m.group(1) == "2" else 8
        return "".join(chr(int(h[i:i + k], 16)) for i in range(0, len(h), k))
    s = re.sub(r"\\X([24])\\([0-9A-Fa-f]*)\\X0\\", x2, s)
    s = re.sub(r"\\X\\([0-9A-Fa-f]{2})", lambda m: chr(int(m.group(1), 16)), s)
    return s.replace("''", "'").replace("\\\\", "\\")


class StepStructure:
    """A whole-file structural parse of a STEP file (numpy over the bytes, no OCCT): every
    entity ``#id = ...;`` of the DATA section with a unique id, every reference ``#k`` outside
    string literals resolving to an entity, parentheses balanced in every entity, exactly one
    terminating ``;`` per entity, the header and trailer present.  ``problems``: what is wrong
    (the first few of each kind); ``types(name)``: entity indices whose type is ``name``;
    ``closure(indices)``: every entity they reach; ``text(indices)``: their text, verbatim."""

    def __init__(self, path):
        """``path``: a file, or the bytes of one."""
        if isinstance(path, (bytes, bytearray)):
            self.raw = raw = bytes(path)
        else:
            with open(path, "rb") as fh:
                self.raw = raw = fh.read()
        d = self.data = np.frombuffer(raw, dtype=np.uint8)
        self.problems = problems = []
        if not raw.startswith(b"ISO-10303-21;"):
            problems.append("no ISO-10303-21 start")
        ds = raw.find(b"\nDATA;\n")
        de = raw.rfind(b"\nENDSEC;", max(ds, 0))
        if ds < 0 or de < 0 or not raw[-256:].rstrip().endswith(b"END-ISO-10303-21;"):
            problems.append("no DATA section or no END-ISO-10303-21 trailer")
            ds, de = max(ds, 0), len(raw) if de < 0 else de
        self.header = raw[:ds + 7]
        body = d[ds:de + 1]
        # 1 inside string literals (from an opening apostrophe to before the closing one; the
        # doubled apostrophe of an escaped one closes and reopens): a running XOR of apostrophes
        code = np.bitwise_xor.accumulate((body == 39).view(np.uint8))
        code[code == 1] = 255   # inside a string: matches no character below
        np.copyto(code, body, where=code == 0)

        def outside(value):
            return np.flatnonzero(code == value) + ds
        h = outside(35)
        L = len(d)
        # entity numbers after every '#', digit by digit over the ones still reading digits
        num = np.zeros(len(h), np.int64)
        nd = np.zeros(len(h), np.int64)
        act = np.arange(len(h))
        for k in range(_DIGITS):
            c = d[np.minimum(h[act] + 1 + k, L - 1)]
            isd = (c >= 48) & (c <= 57)
            act = act[isd]
            if not len(act):
                break
            num[act] = num[act] * 10 + (c[isd] - 48)
            nd[act] += 1
        if np.any(nd == 0):
            problems.append(f"{int(np.sum(nd == 0))} '#' not followed by an entity number (first at byte "
                            f"{int(h[nd == 0][0])})")
        after = np.minimum(h + 1 + nd, L - 3)
        is_def = d[h - 1] == 10
        is_def[is_def] = ((d[after[is_def]] == 32) & (d[after[is_def] + 1] == 61) & (d[after[is_def] + 2] == 32)) | (
            d[after[is_def]] == 61)
        self.pos = h[is_def]
        self.ids = num[is_def]
        self.type_at = np.where(d[after[is_def]] == 61, after[is_def] + 1, after[is_def] + 3)
        n = len(self.pos)
        if n and np.all(self.ids[1:] > self.ids[:-1]):  # OCCT numbers entities in order
            order, sid = np.arange(n), self.ids
        else:
            order = np.argsort(self.ids, kind="stable")
            sid = self.ids[order]
            if np.any(sid[1:] == sid[:-1]):
                problems.append("duplicate entity ids")
        refs = num[~is_def]
        j = np.minimum(np.searchsorted(sid, refs), max(n - 1, 0))
        ok = (sid[j] == refs) if n else np.zeros(len(refs), bool)
        if not ok.all():
            problems.append(f"{int((~ok).sum())} references to no entity (first #{int(refs[~ok][0])})")
        self.ref_src = (np.cumsum(is_def) - 1)[~is_def]
        self.ref_dst = order[j]
        if np.any(self.ref_src < 0):
            problems.append("a reference before the first entity")
        semi = outside(59)
        bounds = np.r_[self.pos, de]
        first_semi = np.searchsorted(semi, bounds)
        per = np.diff(first_semi)
        if n and not np.all(per == 1):
            problems.append(f"{int(np.sum(per != 1))} entities not terminated by exactly one ';' (first #"
                            f"{int(self.ids[per != 1][0])})")
        self.end = semi[np.minimum(first_semi[:-1], len(semi) - 1)] if len(semi) else self.pos
        bal = np.diff(np.searchsorted(outside(40), bounds)) - np.diff(np.searchsorted(outside(41), bounds))
        if np.any(bal != 0):
            problems.append(f"{int(np.sum(bal != 0))} entities with unbalanced parentheses (first #"
                            f"{int(self.ids[bal != 0][0])})")
        self.entities = n

    def types(self, name: str) -> np.ndarray:
        """Indices of the entities of type ``name`` (a simple entity: ``NAME(``)."""
        cache = self.__dict__.setdefault("_types", {})
        if name not in cache:
            cand, d, last = np.arange(self.entities), self.data, len(self.data) - 1
            for i, c in enumerate(name.encode() + b"("):  # narrowed character by character
                cand = cand[d[np.minimum(self.type_at[cand] + i, last)] == c]
            cache[name] = cand
        return cache[name]

    def count(self, name: str) -> int:
        return len(self.types(name))

    def _csr(self):
        if not hasattr(self, "_indptr"):
            o = np.argsort(self.ref_src, kind="stable")
            self._adj = self.ref_dst[o]
            self._indptr = np.searchsorted(self.ref_src[o], np.arange(self.entities + 1))
        return self._indptr, self._adj

    def closure(self, seeds) -> np.ndarray:
        """Sorted indices of ``seeds`` and every entity they reference, directly or not."""
        indptr, adj = self._csr()
        seen = np.zeros(self.entities, bool)
        front = np.unique(np.asarray(seeds, dtype=np.int64))
        seen[front] = True
        while len(front):
            flat = _ranges(indptr, front)
            if not len(flat):
                break
            nxt = np.unique(adj[flat])
            front = nxt[~seen[nxt]]
            seen[front] = True
        return np.flatnonzero(seen)

    def referrers(self, targets) -> np.ndarray:
        """Indices of the entities referencing any of ``targets``."""
        hit = np.isin(self.ref_dst, np.asarray(targets))
        return np.unique(self.ref_src[hit])

    def text(self, indices) -> bytes:
        """The entities' text exactly as in the file, one after the other."""
        raw, pos, end = self.raw, self.pos, self.end
        return b"\n".join(raw[pos[i]:end[i] + 1] for i in indices)

    def product_names(self) -> list:
        import re
        out = []
        pat = re.compile(rb"PRODUCT\s*\(\s*'((?:[^']|'')*)'", re.S)
        for i in self.types("PRODUCT"):
            m = pat.match(self.raw, int(self.type_at[i]))
            out.append(_decode(m.group(1)) if m else "")
        return out


#: solids of the written file transferred and checked by OCCT in the default check: at most
#: this many, evenly spaced in the file's order (the first and the last always).  OCCT's reading
#: costs about 3.4 ms per solid and 1.6 ms per B-spline face here (transfer with its shape
#: healing, then ``BRepCheck_Analyzer``): 24 of each (48 until issue 17 was closed) keep the whole
#: check within a fifth of the writing time at 1k patches.  The structural parse covers 16 solids
#: per group and every solid's bytes are checked; ``--full-check`` reads every solid.
SAMPLE_SOLIDS = 24
_SURFACE_TYPES = ("B_SPLINE_SURFACE_WITH_KNOTS",)


def _surface_roots(st: StepStructure) -> np.ndarray:
    """The shell-based surface models and solids holding B-spline faces (the cyclide patches):
    three levels up from the B-spline surfaces (surface <- face <- shell <- model)."""
    spl = np.flatnonzero(st.data[np.minimum(st.type_at, len(st.data) - 1)] == 40)  # complex entities
    spl = np.union1d(spl, np.concatenate([st.types(t) for t in _SURFACE_TYPES]))
    if not len(spl):
        return spl
    up = st.referrers(st.referrers(st.referrers(spl)))
    keep = np.union1d(st.types("SHELL_BASED_SURFACE_MODEL"), st.types("MANIFOLD_SOLID_BREP"))
    return np.intersect1d(up, keep)


def sample_rule(n: int, k: int = SAMPLE_SOLIDS) -> np.ndarray:
    """Ranks ``0..n-1`` of the solids the default check looks at: ``k`` evenly spaced ones
    (``round(i (n - 1) / (k - 1))``), so the first and the last; all of them when ``n <= k``."""
    from ..exchange.step_records import sample_rule as rule
    return rule(n, k)


#: faces of the surface OCCT transfers and checks in the default check (evenly spaced, first and
#: last; the structural parse and the topology check cover every face)
SAMPLE_FACES = 24


def _shell_topology(st: StepStructure, entities) -> str | None:
    """What is wrong with the shells among ``entities`` (indices of a closure), or None: every
    ``EDGE_CURVE`` used by one or two ``ORIENTED_EDGE`` s (a boundary edge or an edge two faces
    share), every ``ORIENTED_EDGE`` in exactly one ``EDGE_LOOP``."""
    if not len(entities):
        return None
    indptr, adj = st._csr()
    oe = np.intersect1d(entities, st.types("ORIENTED_EDGE"))
    loops = np.intersect1d(entities, st.types("EDGE_LOOP"))
    ec = st.types("EDGE_CURVE")
    if len(oe):
        refs = adj[_ranges(indptr, oe)]
        used = refs[np.isin(refs, ec)]
        ids, counts = np.unique(used, return_counts=True)
        if len(used) != len(oe):
            return f"{len(oe) - len(used)} oriented edges of the surface without an edge curve"
        if counts.max(initial=0) > 2:
            k = int(np.argmax(counts))
            return f"edge #{int(st.ids[ids[k]])} of the surface is used by {int(counts[k])} faces"
    members = adj[_ranges(indptr, loops)] if len(loops) else np.zeros(0, np.int64)
    members = members[np.isin(members, oe)]
    if len(members) != len(oe) or len(np.unique(members)) != len(oe):
        return "oriented edges of the surface not in exactly one edge loop"
    return None


def _ranges(indptr, rows) -> np.ndarray:
    """Indices into the adjacency of all references of ``rows``."""
    a, b = indptr[rows], indptr[rows + 1]
    cnt = b - a
    return np.repeat(a - np.cumsum(np.r_[0, cnt[:-1]]), cnt) + np.arange(cnt.sum())


class _Clock:
    """Seconds of CPU (this process) per stage: ``clock(stage)`` adds the time since the last call."""

    def __init__(self):
        import time
        self._now = time.process_time
        self._last = self._now()
        self.t: dict = {}

    def __call__(self, stage: str) -> None:
        now = self._now()
        self.t[stage] = self.t.get(stage, 0.0) + now - self._last
        self._last = now


_PRODUCT = re.compile(rb"PRODUCT\s*\(\s*'((?:[^']|'')*)'", re.S)
#: bytes read at a time by :func:`_scan_file` (about half an L2 cache: 0.13 s for the 92 MB file of
#: a 1,000-patch grid against 0.17 s reading it whole and making five passes over it)
_CHUNK = 1 << 20


class _Scan:
    """What :func:`_scan_file` found: ``length`` and ``crc`` (CRC-32) of the file, ``faces`` and
    ``solids`` (``ADVANCED_FACE(`` and ``MANIFOLD_SOLID_BREP(`` occurrences), ``names`` (every
    ``PRODUCT``'s first string, raw) and ``kept`` (the bytes of the ``keep`` ranges, joined)."""

    def __init__(self):
        self.length = self.crc = self.faces = self.solids = 0
        self.names, self.kept = [], b""


def _scan_file(path, keep, names: bool = True) -> _Scan:
    """One pass over the file in chunks of :data:`_CHUNK` bytes (each chunk is counted and
    searched while it is in the cache, not five passes over the whole file in memory): its length,
    CRC-32, type counts and product names, and the bytes of the ``keep`` ranges ``[(a, b), ...]``
    (ascending).  The text is searched in pieces ending at a record's end (``;`` before a line
    break), which no type name or ``PRODUCT`` record straddles (both writers put each of those on
    one line; a name holds no line break: :func:`cyclidic_cad.cli.safety.check_name`)."""
    out = _Scan()
    kept, ranges, ri = [], [(int(a), int(b)) for a, b in keep], 0
    pos, tail = 0, b""
    with open(path, "rb") as fh:
        while True:
            chunk = fh.read(_CHUNK)
            end = pos + len(chunk)
            if chunk:
                out.crc = zlib.crc32(chunk, out.crc)
                while ri < len(ranges) and ranges[ri][0] < end:   # the kept bytes in this chunk
                    a, b = ranges[ri]
                    kept.append(chunk[max(a - pos, 0):min(b, end) - pos])
                    if b > end:
                        break
                    ri += 1
                text = tail + chunk
                cut = len(text)
                if len(chunk) == _CHUNK:   # up to the last record end (none: it all waits for more)
                    j = text.rfind(b";\n")
                    cut = j + 2 if j >= 0 else 0
                piece, tail = text[:cut], text[cut:]
            else:
                piece, tail = tail, b""
            out.faces += piece.count(b"ADVANCED_FACE(")   # both writers put "(" right after the type
            out.solids += piece.count(b"MANIFOLD_SOLID_BREP(")
            if names:
                out.names += _PRODUCT.findall(piece)
            pos = end
            if not chunk:
                break
    out.length = pos
    out.kept = b"".join(kept)
    return out


def check_structure(path, surface_faces: int | None = None, names=None, sample: int | None = SAMPLE_SOLIDS,
                    workdir=None, manifest: dict | None = None) -> dict:
    """The default check of a written STEP file: :class:`StepStructure` over the whole file
    (syntax, references, termination, ``ADVANCED_FACE`` count, product names), then OCCT
    (``STEPControl_Reader`` and ``BRepCheck_Analyzer``) on a file holding, verbatim, only the
    entities of the surface (every B-spline face's shell model) and of a sample of the solids
    (:func:`sample_rule`; ``sample=None``: every solid).  Same keys as :func:`check_step`.

    ``manifest`` (what :func:`cyclidic_cad.occ.step.export_step` reports about the file it
    wrote): the file must have exactly the ``bytes`` and ``crc32`` written; the product names and
    the ``ADVANCED_FACE`` count are taken over the whole file, and the structural parse and OCCT
    read only the ``keep`` byte ranges (the file without the unsampled solids written from
    descriptions and their groups' lists of parts: those solids come from the same template or
    routine as the sampled ones)."""
    import os
    import tempfile
    clock = _Clock()
    out = {"read": False, "valid": False, "faces": 0, "surface_faces": 0, "syntax": [], "names_missing": [],
           "names_unexpected": [], "solids_checked": 0, "solids": 0}
    try:
        if manifest is None:
            st = StepStructure(path)
        else:
            scan = _scan_file(path, manifest["keep"], names is not None)
            clock("file")
            out["read"] = True
            if scan.length != int(manifest["bytes"]) or scan.crc != int(manifest["crc32"]):
                out["syntax"] = [f"fail: the file holds {scan.length} bytes with CRC-32 {scan.crc}, "
                                 f"{manifest['bytes']} bytes with CRC-32 {manifest['crc32']} were written"]
                return out
            st = StepStructure(scan.kept)
        clock("structure")
    except OSError as err:
        out["syntax"] = [f"fail: {err}"]
        return out
    out["read"] = True
    out["syntax"] = [f"fail: {p}" for p in st.problems][:10]
    if manifest is None:
        out["faces"] = st.count("ADVANCED_FACE")
        have = st.product_names() if names is not None else []
        all_solids = None
    else:
        out["faces"], all_solids = scan.faces, scan.solids
        have = [_decode(m) for m in scan.names]
    if names is not None:
        have, want = set(have), {str(n) for n in names}
        out["names_missing"], out["names_unexpected"] = sorted(want - have)[:10], sorted(have - want)[:10]
    clock("file")
    out["timings_s"] = clock.t   # CPU seconds: "file" (whole-file passes), "structure", "occt"
    if st.problems:
        return out
    surf = _surface_roots(st)
    solids = np.setdiff1d(st.types("MANIFOLD_SOLID_BREP"), surf)
    picked = solids if sample is None else solids[sample_rule(len(solids), sample)]
    out["solids"] = int(len(solids)) if all_solids is None else int(all_solids - np.isin(
        surf, st.types("MANIFOLD_SOLID_BREP")).sum())
    out["solids_checked"] = int(len(picked))
    surf_all = st.closure(surf) if len(surf) else np.zeros(0, np.int64)
    surf_faces = np.intersect1d(surf_all, st.types("ADVANCED_FACE"))
    out["surface_faces"] = int(len(surf_faces))
    if manifest is None:   # the whole surface model is transferred and checked
        seeds = np.union1d(surf, picked)
    else:                  # its topology here, a sample of its faces by OCCT
        bad = _shell_topology(st, surf_all)
        if bad:
            out["syntax"].append(f"fail: {bad}")
            return out
        out["surface_faces_checked"] = int(min(len(surf_faces), SAMPLE_FACES))
        seeds = np.union1d(surf_faces[sample_rule(len(surf_faces), SAMPLE_FACES)], picked)
    keep = st.closure(seeds)
    clock("structure")
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from ..occ.export import quiet_messages
    from ..occ.step import reader_messages
    fd, sub = tempfile.mkstemp(suffix=".step", dir=workdir)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(st.header + st.text(keep) + b"\nENDSEC;\nEND-ISO-10303-21;\n")
        valid = True
        with quiet_messages():
            reader = STEPControl_Reader()
            if reader.ReadFile(sub) != IFSelect_RetDone:
                out["syntax"].append("fail: OCCT could not read the sampled entities")
                return out
            out["syntax"] += reader_messages(reader.StepModel())[:10]
            rank = np.searchsorted(keep, seeds) + 1  # entity numbers of the sub-file: its order
            for r in rank:
                n0 = reader.NbShapes()
                ok = bool(reader.TransferOne(int(r))) and reader.NbShapes() > n0
                valid = valid and ok and BRepCheck_Analyzer(reader.Shape(reader.NbShapes())).IsValid()
        clock("occt")
        out["valid"] = bool(valid and len(seeds) and not out["syntax"] and not out["names_missing"]
                            and not out["names_unexpected"]
                            and (surface_faces is None or out["surface_faces"] == int(surface_faces)))
    finally:
        os.unlink(sub)
    return out


if __name__ == "__main__":
    argv = sys.argv[1:]
    if argv == ["--stdin"]:   # started early by the build: import what the check needs, then wait
        import OCP.BRepCheck  # noqa: F401
        import OCP.STEPControl  # noqa: F401
        from ..occ import step as _step  # noqa: F401
        argv = json.loads(sys.stdin.readline())
    flags = [a for a in argv if a.startswith("--")]
    args = [a for a in argv if not a.startswith("--")]
    n = int(args[1]) if len(args) > 1 and args[1] != "-" else None
    names = manifest = None
    if len(args) > 2 and args[2] != "-":
        with open(args[2], encoding="utf-8") as fh:
            names = json.load(fh)
    for f in flags:
        if f.startswith("--manifest="):
            with open(f.split("=", 1)[1], encoding="utf-8") as fh:
                manifest = json.load(fh)
    res = check_structure(args[0], n, names, sample=None if "--full" in flags else SAMPLE_SOLIDS,
                          manifest=manifest)
    sys.stdout.write(json.dumps(res) + "\n")
