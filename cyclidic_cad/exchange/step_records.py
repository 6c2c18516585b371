"""ISO 10303-21 (STEP) data-section records of planar solids, generated from entities without a
CAD kernel (issue 17: STEP at <= 1 ms and <= 8 kB per planar solid).

:class:`StepRecords` numbers entities from a first id and encodes each from its type and its
parameters (:func:`encode`: ``#id`` references, strings, reals, enumerations, lists, ``$`` and
``*``); nothing is ever parsed or edited.  :func:`planar_part_records` adds a whole group of
:class:`~cyclidic_cad.fabrication.solids.PlanarSolids` as AP214 parts: per solid an
``ADVANCED_BREP_SHAPE_REPRESENTATION`` of a ``MANIFOLD_SOLID_BREP`` (a ``CLOSED_SHELL`` of
``ADVANCED_FACE`` s on ``PLANE`` s, bounded by ``EDGE_LOOP`` s of ``EDGE_CURVE`` s on ``LINE`` s),
its product (named), its placement in the group's assembly, its colour (one
``STYLED_ITEM`` sharing the group's presentation style) and its layer.

The records of one topology are made from one text template per solid whose fields are the
entity ids (the solid's first id plus a fixed offset) and the coordinates, so a solid costs a
string substitution.  Entities are shared where the schema allows it and OCCT writes copies: a
line starts at its edge's first ``CARTESIAN_POINT``, a plane's placement is located at one of its
face's points with the direction of one of its edges as reference direction, and one
``PRODUCT_CONTEXT``, ``PRODUCT_DEFINITION_CONTEXT``, representation context, placement and style
serve every part.  Reals are the shortest decimal strings that read back to the same double
(Python's ``repr``), so coordinates survive the file exactly.

The caller supplies the surrounding ids (:class:`StepContext`): the product definition and the
shape representation of the parent assembly, an identity placement in it, and the contexts.  The
OCCT adapter (:mod:`cyclidic_cad.occ.step`) takes them from the model OCCT translated and writes
these records after OCCT's own.

>>> import io
>>> rec = StepRecords(first=10)
>>> rec.add("CARTESIAN_POINT", "", (0.0, 1.5, -2e-05))
10
>>> rec.add("VERTEX_POINT", "", Ref(10))
11
>>> rec.text()
"#10=CARTESIAN_POINT('',(0.0,1.5,-2.E-05));\\n#11=VERTEX_POINT('',#10);\\n"
>>> encode(["it's", Enum("T"), None, DERIVED, 3])
"('it''s',.T.,$,*,3)"
"""
from __future__ import annotations

from dataclasses import dataclass

import operator

import numpy as np

__all__ = ["StepRecords", "StepContext", "Ref", "Enum", "DERIVED", "encode", "real", "string",
           "planar_part_records", "presentation_records", "group_records", "part_records", "sample_rule", "PlanarPartIds", "entities_per_solid"]


class Ref(int):
    """A reference ``#n`` to entity ``n``."""


class Enum(str):
    """An enumeration or boolean value ``.NAME.``."""


class _Derived:
    def __repr__(self):
        return "DERIVED"


#: the ``*`` of a derived (redeclared) attribute
DERIVED = _Derived()


def real(x: float) -> str:
    """A STEP ``REAL``: the shortest decimal that reads back to ``x`` exactly (Python's ``repr``),
    with the decimal point and the upper-case exponent the syntax asks for (``1.0``, ``-2.5E-07``,
    ``1.E+16``)."""
    s = repr(float(x))
    if "e" in s:
        m, e = s.split("e")
        return (m if "." in m else m + ".") + "E" + e
    if s[-1] in "fn":
        raise ValueError(f"a STEP real must be finite, got {x!r}")
    return s


def string(s: str) -> str:
    """A STEP string literal: apostrophes and backslashes doubled, control characters as
    ``\\X\\hh`` and characters beyond ASCII as ``\\X2\\`` (``\\X4\\`` beyond the BMP) hexadecimal (ISO 10303-21
    edition 2, which every reader takes)."""
    s = str(s).replace("\\", "\\\\").replace("'", "''")
    if s.isascii() and s.isprintable():
        return "'" + s + "'"
    out = []
    for ch in s:
        o = ord(ch)
        if 32 <= o < 127:
            out.append(ch)
        elif o < 128:
            out.append("\\X\\%02X" % o)
        elif o <= 0xFFFF:
            out.append("\\X2\\%04X\\X0\\" % o)
        else:
            out.append("\\X4\\%08X\\X0\\" % o)
    return "'" + "".join(out) + "'"


def encode(p) -> str:
    """One parameter: ``Ref`` -> ``#n``, ``Enum`` -> ``.X.``, ``str`` -> string, ``bool`` ->
    ``.T.``/``.F.``, ``int``, ``float`` -> real, a tuple or list -> ``(a,b)``, None -> ``$``,
    :data:`DERIVED` -> ``*``; a ``(TYPE, value)`` typed parameter is written with
    :class:`Typed`."""
    if isinstance(p, Ref):
        return "#%d" % p
    if isinstance(p, Enum):
        return "." + p + "."
    if isinstance(p, Typed):
        return p.name + "(" + encode(p.value) + ")"
    if isinstance(p, str):
        return string(p)
    if isinstance(p, bool):
        return ".T." if p else ".F."
    if isinstance(p, (int, np.integer)):
        return "%d" % p
    if isinstance(p, (float, np.floating)):
        return real(p)
    if isinstance(p, (tuple, list)):
        return "(" + ",".join(encode(x) for x in p) + ")"
    if p is None:
        return "$"
    if p is DERIVED:
        return "*"
    raise TypeError(f"cannot encode {p!r} as a STEP parameter")


@dataclass(frozen=True)
class Typed:
    """A typed parameter ``NAME(value)`` (a defined type of a select, e.g. a measure)."""

    name: str
    value: object


class StepRecords:
    """Data-section records numbered from ``first``; :meth:`text` is their Part 21 text, one
    record per line.  Records added with a ``tag`` (a solid's: ``("solid", group, index)``, a
    group's presentation: ``("presentation", group)``) can be told apart in the written bytes
    (:meth:`write` returns where each tagged run went), so that a check can re-read a stated
    sample of them."""

    def __init__(self, first: int = 1):
        self.first = int(first)
        self.next = int(first)
        self._chunks: list = []
        self._tags: list = []

    def add(self, type_: str, *params) -> int:
        """Entity ``TYPE(params)``; returns its id."""
        i = self.next
        self.next += 1
        self._chunks.append("#%d=%s%s;\n" % (i, type_, encode(list(params))))
        self._tags.append(None)
        return i

    def add_complex(self, parts) -> int:
        """A complex entity instance ``(A(..)B(..))`` from ``[(TYPE, params), ...]`` (the partial
        entities in the alphabetical order the syntax asks for); returns its id."""
        i = self.next
        self.next += 1
        body = "".join(t + encode(list(ps)) for t, ps in parts)
        self._chunks.append("#%d=(%s);\n" % (i, body))
        self._tags.append(None)
        return i

    def reserve(self, n: int) -> int:
        """The first of ``n`` consecutive ids, for records added with :meth:`extend`."""
        i = self.next
        self.next += int(n)
        return i

    def extend(self, text: str, tag=None) -> None:
        """Records already encoded (on ids from :meth:`reserve` or :meth:`add`), with a tag."""
        self._chunks.append(text)
        self._tags.append(tag)

    def mark(self) -> int:
        """A position in the records, for :meth:`tag_since`."""
        return len(self._chunks)

    def tag_since(self, mark: int, tag, before: str = "") -> None:
        """Join the records added since ``mark`` (after the text ``before``) into one run tagged ``tag``."""
        text = before + "".join(self._chunks[mark:])
        del self._chunks[mark:], self._tags[mark:]
        self.extend(text, tag)

    def __len__(self) -> int:
        return self.next - self.first

    def text(self) -> str:
        return "".join(self._chunks)

    def write(self, fh, keep=None) -> list:
        """Write the records to a binary file object.  ``keep(tag)`` -> bool: returns the byte
        ranges ``[(start, end), ...]`` (from the first record's first byte, contiguous runs
        merged) of the untagged records and of the tagged ones ``keep`` accepts."""
        pos, ranges = 0, []
        for c, tag in zip(self._chunks, self._tags):
            b = c.encode("ascii")
            fh.write(b)
            end = pos + len(b)
            if tag is None or (keep is not None and keep(tag)):
                if ranges and ranges[-1][1] == pos:
                    ranges[-1][1] = end
                else:
                    ranges.append([pos, end])
            pos = end
        return [tuple(r) for r in ranges]


@dataclass(frozen=True)
class StepContext:
    """Ids of the entities the parts hang from: ``parent_pd`` the parent assembly's
    ``PRODUCT_DEFINITION``; ``parent_rep`` its ``SHAPE_REPRESENTATION`` and ``origin`` an
    identity ``AXIS2_PLACEMENT_3D`` among that representation's items (shared as every part's
    origin); ``geometric_context`` the representation context with the length unit;
    ``product_context`` and ``pd_context`` (``PRODUCT_CONTEXT`` and
    ``PRODUCT_DEFINITION_CONTEXT``)."""

    parent_pd: int
    parent_rep: int
    origin: int
    geometric_context: int
    product_context: int
    pd_context: int


@dataclass(frozen=True)
class PlanarPartIds:
    """What :func:`planar_part_records` made: ``breps (k,)`` the ``MANIFOLD_SOLID_BREP`` ids,
    ``styled (k,)`` the ``STYLED_ITEM`` ids, ``products (k,)`` the ``PRODUCT`` ids, and the group's
    assembly ``group_pd`` / ``group_rep``."""

    breps: np.ndarray
    styled: np.ndarray
    products: np.ndarray
    group_pd: int
    group_rep: int


def sample_rule(n: int, k: int) -> np.ndarray:
    """Ranks ``0..n-1`` of ``k`` evenly spaced items (``round(i (n - 1) / (k - 1))``), so the first
    and the last; all of them when ``n <= k``.

    >>> sample_rule(10, 4).tolist(), sample_rule(3, 4).tolist()
    ([0, 3, 6, 9], [0, 1, 2])
    """
    if n <= k:
        return np.arange(n)
    return np.unique(np.round(np.arange(k) * (n - 1) / (k - 1)).astype(np.int64))


def _topology(faces):
    """``edges (ne, 2)`` (a < b) and per face ``[(edge, forward)]`` of face loops."""
    from ..fabrication.solids import loop_edges
    edges, loops = loop_edges(faces)
    return np.array(edges, dtype=int), loops


#: entities per solid that do not depend on its topology: shell, brep, representation, product,
#: formation, definition, definition shape, SDR, NAUO, placement shape, CDSR, relationship, styled item
_FIXED = 13


def entities_per_solid(faces) -> int:
    """Records :func:`planar_part_records` writes per solid of face loops ``faces``."""
    edges, loops = _topology(faces)
    nv = int(edges.max()) + 1
    return 2 * nv + 4 * len(edges) + sum(len(p) for p in loops) + 6 * len(loops) + _FIXED


def _template(faces):
    """The record template of one solid: text with ``%d`` (ids, solid-relative offsets in
    ``id_offsets``, the parent's ids as negative codes) and ``%s`` (reals) fields, and the order
    of the reals (``real_kind``: 0 vertex, 1 edge direction, 2 face normal; index; component)."""
    edges, loops = _topology(faces)
    nv = int(edges.max()) + 1
    ne, nf = len(edges), len(loops)
    # local ids
    cp = np.arange(nv)
    vp = nv + np.arange(nv)
    base = 2 * nv
    dr, vec, ln, ec = (base + k * ne + np.arange(ne) for k in range(4))
    base += 4 * ne
    n_oe = sum(len(p) for p in loops)
    oe_first = base
    base += n_oe
    fn, ax, pl, lp, bd, fc = (base + k * nf + np.arange(nf) for k in range(6))
    base += 6 * nf
    (shell, brep, absr, prod, pdf, pd, pds, sdr, nauo, pds2, cdsr, rr, styled) = base + np.arange(_FIXED)
    lines, ids, reals = [], [], []

    def rec(text, *fields):
        lines.append(text)
        ids.extend(fields)

    for v in range(nv):
        lines.append("#%d=CARTESIAN_POINT('',(%s,%s,%s));\n")
        ids.append(cp[v])
        reals.extend([(0, v, c) for c in range(3)])
        rec("#%d=VERTEX_POINT('',#%d);\n", vp[v], cp[v])
    for e, (a, b) in enumerate(edges.tolist()):
        lines.append("#%d=DIRECTION('',(%s,%s,%s));\n")
        ids.append(dr[e])
        reals.extend([(1, e, c) for c in range(3)])
        rec("#%d=VECTOR('',#%d,1.);\n", vec[e], dr[e])
        rec("#%d=LINE('',#%d,#%d);\n", ln[e], cp[a], vec[e])
        rec("#%d=EDGE_CURVE('',#%d,#%d,#%d,.T.);\n", ec[e], vp[a], vp[b], ln[e])
    oe, k = [], oe_first
    for parts in loops:
        ids_f = []
        for e, fwd in parts:
            rec("#%d=ORIENTED_EDGE('',*,*,#%d," + (".T." if fwd else ".F.") + ");\n", k, ec[e])
            ids_f.append(k)
            k += 1
        oe.append(ids_f)
    for f, parts in enumerate(loops):
        first_v = int(faces[f][0])
        lines.append("#%d=DIRECTION('',(%s,%s,%s));\n")
        ids.append(fn[f])
        reals.extend([(2, f, c) for c in range(3)])
        rec("#%d=AXIS2_PLACEMENT_3D('',#%d,#%d,#%d);\n", ax[f], cp[first_v], fn[f], dr[parts[0][0]])
        rec("#%d=PLANE('',#%d);\n", pl[f], ax[f])
        rec("#%d=EDGE_LOOP('',(" + ",".join(["#%d"] * len(oe[f])) + "));\n", lp[f], *oe[f])
        rec("#%d=FACE_OUTER_BOUND('',#%d,.T.);\n", bd[f], lp[f])
        rec("#%d=ADVANCED_FACE('',(#%d),#%d,.T.);\n", fc[f], bd[f], pl[f])
    # parent codes (negative): -1 parent_pd, -2 parent_rep, -3 origin, -4 geometric context,
    # -5 product context, -6 pd context, -7 group pd, -8 group rep, -9 shared transformation,
    # -10 shared style assignment; the name and the NAUO's id are '%s' fields after the reals
    rec("#%d=CLOSED_SHELL('',(" + ",".join(["#%d"] * nf) + "));\n", shell, *fc)
    rec("#%d=MANIFOLD_SOLID_BREP('',#%d);\n", brep, shell)
    rec("#%d=ADVANCED_BREP_SHAPE_REPRESENTATION('',(#%d,#%d),#%d);\n", absr, -3, brep, -4)
    lines.append("#%d=PRODUCT(%s,%s,'',(#%d));\n")
    ids.extend([prod, "name", "name", -5])
    rec("#%d=PRODUCT_DEFINITION_FORMATION('','',#%d);\n", pdf, prod)
    rec("#%d=PRODUCT_DEFINITION('design','',#%d,#%d);\n", pd, pdf, -6)
    rec("#%d=PRODUCT_DEFINITION_SHAPE('','',#%d);\n", pds, pd)
    rec("#%d=SHAPE_DEFINITION_REPRESENTATION(#%d,#%d);\n", sdr, pds, absr)
    lines.append("#%d=NEXT_ASSEMBLY_USAGE_OCCURRENCE(%s,%s,'',#%d,#%d,$);\n")
    ids.extend([nauo, "occurrence", "name", -7, pd])
    rec("#%d=PRODUCT_DEFINITION_SHAPE('Placement','Placement of an item',#%d);\n", pds2, nauo)
    rec("#%d=CONTEXT_DEPENDENT_SHAPE_REPRESENTATION(#%d,#%d);\n", cdsr, rr, pds2)
    rec("#%d=(REPRESENTATION_RELATIONSHIP('','',#%d,#%d)REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#%d)"
        "SHAPE_REPRESENTATION_RELATIONSHIP());\n", rr, absr, -8, -9)
    rec("#%d=STYLED_ITEM('color',(#%d),#%d);\n", styled, -10, brep)
    n = base + _FIXED
    ids = [x if isinstance(x, str) else int(x) for x in ids]
    return "".join(lines), ids, reals, n, {"brep": brep, "styled": styled, "product": prod}


_TEMPLATES: dict = {}


def _cached_template(faces):
    key = tuple(tuple(int(i) for i in f) for f in faces)
    if key not in _TEMPLATES:
        _TEMPLATES[key] = _template(key)
    return _TEMPLATES[key]


def _fields(text: str, ids: list) -> list:
    """Per field of ``text``: ``("id", offset)``, ``("real", j)``, ``("name",)`` or ``("occurrence",)``."""
    out, idq, ri, pos = [], list(ids), 0, 0
    while True:
        j = text.find("%", pos)
        if j < 0:
            return out
        if text[j + 1] == "d":
            out.append(("id", int(idq.pop(0))))
        elif idq and idq[0] in ("name", "occurrence"):
            out.append((idq.pop(0),))
        else:
            out.append(("real", ri))
            ri += 1
        pos = j + 2


def _reals(values: np.ndarray) -> list:
    """``real`` of every value of a float array, row-major: ``repr`` except where it writes an
    exponent (below 1e-4 or from 1e16 on in magnitude), which ``real`` puts into STEP's form."""
    flat = np.asarray(values, dtype=float).ravel()
    if not np.isfinite(flat).all():
        raise ValueError("a STEP real must be finite")
    out = list(map(repr, flat.tolist()))
    a = np.abs(flat)
    for i in np.nonzero(((a < 1e-4) & (a > 0)) | (a >= 1e16))[0].tolist():
        out[i] = real(flat[i])
    return out


def group_records(rec: StepRecords, ctx: StepContext, group: str, color, occurrence: int) -> tuple:
    """The assembly of a group (a product under ``ctx.parent_pd`` with a shape representation
    holding the shared origin, placed by the identity) and its presentation style: returns the ids
    ``(product definition, shape representation, transformation, style assignment)`` its parts use."""
    gprod = rec.add("PRODUCT", group, group, "", (Ref(ctx.product_context),))
    gpdf = rec.add("PRODUCT_DEFINITION_FORMATION", "", "", Ref(gprod))
    gpd = rec.add("PRODUCT_DEFINITION", "design", "", Ref(gpdf), Ref(ctx.pd_context))
    gpds = rec.add("PRODUCT_DEFINITION_SHAPE", "", "", Ref(gpd))
    grep = rec.add("SHAPE_REPRESENTATION", "", (Ref(ctx.origin),), Ref(ctx.geometric_context))
    rec.add("SHAPE_DEFINITION_REPRESENTATION", Ref(gpds), Ref(grep))
    idt = rec.add("ITEM_DEFINED_TRANSFORMATION", "", "", Ref(ctx.origin), Ref(ctx.origin))
    gnauo = rec.add("NEXT_ASSEMBLY_USAGE_OCCURRENCE", str(occurrence), group, "", Ref(ctx.parent_pd),
                    Ref(gpd), None)
    gpds2 = rec.add("PRODUCT_DEFINITION_SHAPE", "Placement", "Placement of an item", Ref(gnauo))
    grr = rec.add_complex([("REPRESENTATION_RELATIONSHIP", ("", "", Ref(grep), Ref(ctx.parent_rep))),
                           ("REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION", (Ref(idt),)),
                           ("SHAPE_REPRESENTATION_RELATIONSHIP", ())])
    rec.add("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION", Ref(grr), Ref(gpds2))
    # the group's style, shared by all its parts (OCCT writes this chain once per part)
    col = rec.add("COLOUR_RGB", "", *[float(c) for c in color])
    fasc = rec.add("FILL_AREA_STYLE_COLOUR", "", Ref(col))
    fas = rec.add("FILL_AREA_STYLE", "", (Ref(fasc),))
    ssfa = rec.add("SURFACE_STYLE_FILL_AREA", Ref(fas))
    sss = rec.add("SURFACE_SIDE_STYLE", "", (Ref(ssfa),))
    ssu = rec.add("SURFACE_STYLE_USAGE", Enum("BOTH"), Ref(sss))
    font = rec.add("DRAUGHTING_PRE_DEFINED_CURVE_FONT", "continuous")
    cs = rec.add("CURVE_STYLE", "", Ref(font), Typed("POSITIVE_LENGTH_MEASURE", 0.1), Ref(col))
    psa = rec.add("PRESENTATION_STYLE_ASSIGNMENT", (Ref(ssu), Ref(cs)))
    return gpd, grep, idt, psa


def part_records(rec: StepRecords, ctx: StepContext, group_ids: tuple, name: str, occurrence: int, brep: int) -> int:
    """One named, coloured part of a group holding the solid ``brep`` (a ``MANIFOLD_SOLID_BREP``
    id): its product structure, its placement in the group and its ``STYLED_ITEM``, the same
    records the planar template writes per solid.  Returns the ``PRODUCT`` id."""
    gpd, grep, idt, psa = group_ids
    absr = rec.add("ADVANCED_BREP_SHAPE_REPRESENTATION", "", (Ref(ctx.origin), Ref(brep)), Ref(ctx.geometric_context))
    prod = rec.add("PRODUCT", name, name, "", (Ref(ctx.product_context),))
    pdf = rec.add("PRODUCT_DEFINITION_FORMATION", "", "", Ref(prod))
    pd = rec.add("PRODUCT_DEFINITION", "design", "", Ref(pdf), Ref(ctx.pd_context))
    pds = rec.add("PRODUCT_DEFINITION_SHAPE", "", "", Ref(pd))
    rec.add("SHAPE_DEFINITION_REPRESENTATION", Ref(pds), Ref(absr))
    nauo = rec.add("NEXT_ASSEMBLY_USAGE_OCCURRENCE", str(occurrence), name, "", Ref(gpd), Ref(pd), None)
    pds2 = rec.add("PRODUCT_DEFINITION_SHAPE", "Placement", "Placement of an item", Ref(nauo))
    rr = rec.add_complex([("REPRESENTATION_RELATIONSHIP", ("", "", Ref(absr), Ref(grep))),
                          ("REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION", (Ref(idt),)),
                          ("SHAPE_REPRESENTATION_RELATIONSHIP", ())])
    rec.add("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION", Ref(rr), Ref(pds2))
    rec.add("STYLED_ITEM", "color", (Ref(psa),), Ref(brep))
    return prod


def planar_part_records(rec: StepRecords, ctx: StepContext, group: str, solids, names=None,
                        color=(0.5, 0.5, 0.5), occurrence_start: int = 1, jobs: int = 1) -> PlanarPartIds:
    """Add the group assembly ``group`` (a product under ``ctx.parent_pd``) and one named,
    coloured part per solid of ``solids`` (a :class:`~cyclidic_cad.fabrication.solids.PlanarSolids`:
    ``vertices (k, nv, 3)``, outward ``planes (k, nf, 4)``, face loops) to ``rec``.

    ``names``: one per solid (default ``solids.names``); ``color``: the group's RGB in ``[0, 1]``;
    ``occurrence_start``: the first ``NEXT_ASSEMBLY_USAGE_OCCURRENCE`` id (a counter that the
    caller keeps unique in the file); ``jobs``: processes that make the solids' text (forked
    workers, the same text as one).  Raises ``ValueError`` for a solid with a zero-length edge or
    a non-finite coordinate, naming the solid.
    """
    V = np.asarray(solids.vertices, dtype=float)
    P = np.asarray(solids.planes, dtype=float)
    names = list(solids.names if names is None else names)
    k = len(V)
    if len(names) != k:
        raise ValueError(f"group {group!r}: {len(names)} names for {k} solids")
    bad = np.nonzero(~np.isfinite(V).all(axis=(1, 2)) | ~np.isfinite(P).all(axis=(1, 2)))[0]
    if bad.size:
        raise ValueError(f"group {group!r}: solid {int(bad[0])} ({names[bad[0]]}) has a non-finite coordinate")
    gpd, grep, idt, psa = group_records(rec, ctx, group, color, occurrence_start)
    if k == 0:
        empty = np.zeros(0, dtype=int)
        return PlanarPartIds(empty, empty, empty, gpd, grep)

    text, ids, reals, n, where = _cached_template(solids.faces)
    first = rec.reserve(n * k)
    starts = first + n * np.arange(k)
    edges, _ = _topology(tuple(tuple(int(i) for i in f) for f in solids.faces))
    L = np.linalg.norm(V[:, edges[:, 1]] - V[:, edges[:, 0]], axis=2)
    if not (L > 0).all():
        i, e = np.argwhere(~(L > 0))[0]
        raise ValueError(f"group {group!r}: solid {int(i)} ({names[i]}) has a zero-length edge "
                         f"{edges[e].tolist()}")
    codes = {-1: ctx.parent_pd, -2: ctx.parent_rep, -3: ctx.origin, -4: ctx.geometric_context,
             -5: ctx.product_context, -6: ctx.pd_context, -7: gpd, -8: grep, -9: idt, -10: psa}
    job = _SolidTexts(text, _fields(text, ids), np.array(reals), codes, edges, V, P, starts, names, occurrence_start)
    for i, t in enumerate(job.run(jobs)):
        rec.extend(t, ("solid", group, i))
    return PlanarPartIds(starts + where["brep"], starts + where["styled"], starts + where["product"], gpd, grep)


class _SolidTexts:
    """The record text of every solid of one planar group, from its template: :meth:`texts`
    for a range of solids, :meth:`run` for all of them, in forked worker processes if asked
    (the text of a solid depends only on the solid: the same bytes with any number of jobs)."""

    def __init__(self, text, cols, kinds, codes, edges, V, P, starts, names, occurrence_start):
        self.text, self.cols, self.kinds, self.codes, self.edges = text, cols, kinds, codes, edges
        self.V, self.P, self.starts, self.names, self.occ0 = V, P, starts, names, occurrence_start

    def texts(self, lo: int, hi: int) -> list:
        V, P = self.V[lo:hi], self.P[lo:hi]
        k = hi - lo
        # the reals: vertices, unit edge directions (first -> second vertex), unit outward normals
        D = V[:, self.edges[:, 1]] - V[:, self.edges[:, 0]]
        D = D / np.linalg.norm(D, axis=2)[..., None]
        N = P[:, :, :3] / np.linalg.norm(P[:, :, :3], axis=2, keepdims=True)
        kinds, src = self.kinds, (V, D, N)
        R = np.empty((k, len(kinds)))
        for kind in range(3):
            sel = np.nonzero(kinds[:, 0] == kind)[0]
            R[:, sel] = src[kind][:, kinds[sel, 1], kinds[sel, 2]]
        rs = _reals(R)
        nr = len(kinds)
        # the template's fields in order, gathered from [ids..., reals..., name, occurrence]:
        # '%d' an id (the solid's start plus an offset, or a shared id by its negative code),
        # '%s' a real, the name or the occurrence's number
        id_cols = [spec[1] for spec in self.cols if spec[0] == "id"]
        own = np.array([off for off in id_cols if off >= 0])
        ids = (self.starts[lo:hi, None] + own[None, :]).tolist() if len(own) else [[] for _ in range(k)]
        shared = [self.codes[off] for off in id_cols if off < 0]
        n_own = len(own)
        order, io, js = [], 0, 0
        for spec in self.cols:
            if spec[0] == "id":
                if spec[1] >= 0:
                    order.append(io)
                    io += 1
                else:
                    order.append(n_own + nr + 2 + js)
                    js += 1
            elif spec[0] == "real":
                order.append(n_own + spec[1])
            elif spec[0] == "name":
                order.append(n_own + nr)
            else:
                order.append(n_own + nr + 1)
        gather = operator.itemgetter(*order)
        text = self.text
        names = self.names
        out = []
        for i in range(k):
            row = ids[i] + rs[i * nr:(i + 1) * nr] + [string(names[lo + i]), string(str(self.occ0 + 1 + lo + i))] + shared
            out.append(text % gather(row))
        return out

    def run(self, jobs: int = 1) -> list:
        """The texts of all solids; ``jobs > 1``: chunks in ``jobs - 1`` forked processes while
        this one makes the first chunk (only where ``fork`` exists and the group is large)."""
        k = len(self.starts)
        if jobs <= 1 or k < _PARALLEL_MIN or "fork" not in _mp_methods():
            return self.texts(0, k)
        from ..workers import fork_pool
        cuts = np.linspace(0, k, jobs + 1).astype(int)   # this process makes the first share
        ranges = [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]
        global _JOB
        _JOB = self
        try:
            with fork_pool(jobs - 1) as pool:
                pending = pool.map_async(_run_range, ranges[1:])
                head = self.texts(*ranges[0])
                rest = pending.get()
        finally:
            _JOB = None
        out = head
        for part in rest:
            out.extend(part)
        return out


#: groups with fewer solids are written in this process whatever ``jobs`` is
_PARALLEL_MIN = 2000
_JOB = None


def _run_range(r):
    return _JOB.texts(*r)


def _mp_methods():
    import multiprocessing as mp
    return mp.get_all_start_methods()


def _ref_list(ids) -> str:
    """``(#a,#b,...)`` with a line break every 12 references (readers take any line length; this
    keeps the text readable), continuation lines indented (a line starting ``#`` starts a record)."""
    ids = [int(i) for i in ids]
    rows = [",".join("#%d" % i for i in ids[j:j + 12]) for j in range(0, len(ids), 12)]
    return "(" + ",\n  ".join(rows) + ")"


def presentation_records(rec: StepRecords, ctx: StepContext, parts: PlanarPartIds, layer: str,
                         group: str = "") -> None:
    """The group's product category (``'part'``), its presentation representation listing the
    parts' ``STYLED_ITEM`` s (their colour) and its ``PRESENTATION_LAYER_ASSIGNMENT`` ``layer``
    listing their solids (tagged ``("presentation", group)``: they list every part); nothing for
    a group without parts."""
    if not len(parts.products):   # an empty group: nothing to list (the schema wants one item at least)
        return
    i = rec.reserve(3)
    tag = ("presentation", group)
    rec.extend("#%d=PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,%s);\n" % (i, _ref_list(parts.products)), tag)
    rec.extend("#%d=MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION('',%s,#%d);\n"
               % (i + 1, _ref_list(parts.styled), ctx.geometric_context), tag)
    rec.extend("#%d=PRESENTATION_LAYER_ASSIGNMENT(%s,'visible',%s);\n" % (i + 2, string(layer),
                                                                         _ref_list(parts.breps)), tag)
