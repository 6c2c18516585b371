"""STEP records of planar solids generated without a kernel (cyclidic_cad.exchange.step_records):
the Part 21 syntax of reals and strings, and the B-rep of boxes against their own geometry (Euler
characteristic, every reference resolving, lines through their vertices, outward plane normals)."""
import math
import re

import numpy as np
import pytest

from cyclidic_cad.exchange.step_records import (DERIVED, Enum, Ref, StepContext, StepRecords, encode,
                                                 entities_per_solid, planar_part_records, presentation_records,
                                                 real, string)
from cyclidic_cad.fabrication.solids import PANEL_FACES, PlanarSolids, _plane

# ISO 10303-21 REAL: [sign] digit {digit} "." {digit} ["E" [sign] digit {digit}]
REAL = re.compile(r"^[+-]?\d+\.\d*(E[+-]?\d+)?$")
CTX = StepContext(parent_pd=5, parent_rep=10, origin=11, geometric_context=31, product_context=8, pd_context=9)


@pytest.mark.parametrize("x", [0.0, -0.0, 1.0, -2.5, 1e-5, 1e16, 1.5e-300, 123456789.125, math.pi, -1 / 3,
                               5e-324, 1.7976931348623157e308, 2.0 ** 60])
def test_reals_read_back_exactly_and_follow_the_grammar(x):
    s = real(x)
    assert REAL.match(s), s
    assert float(s) == x and math.copysign(1, float(s)) == math.copysign(1, x)


def test_random_reals_round_trip_bit_for_bit():
    rng = np.random.default_rng(7)
    xs = np.concatenate([rng.normal(size=2000) * 10.0 ** rng.integers(-20, 20, 2000), rng.normal(size=200)])
    for x in xs.tolist():
        s = real(x)
        assert REAL.match(s) and float(s) == x


def test_non_finite_reals_are_refused():
    for x in (math.inf, -math.inf, math.nan):
        with pytest.raises(ValueError, match="finite"):
            real(x)


def test_string_literals():
    assert string("panel_p0") == "'panel_p0'"
    assert string("it's") == "'it''s'"
    assert string("a\\b") == "'a\\\\b'"
    # edition 2 encodings: control characters \X\hh, the BMP \X2\hhhh\X0\, beyond it \X4\
    assert string("é\n中😀") == "'\\X2\\00E9\\X0\\\\X\\0A\\X2\\4E2D\\X0\\\\X4\\0001F600\\X0\\'"
    assert encode([Ref(3), Enum("T"), None, DERIVED, 2, 0.5, "x", (Ref(1), Ref(2)), True]) == \
        "(#3,.T.,$,*,2,0.5,'x',(#1,#2),.T.)"


def boxes(dims, origin=(0.0, 0.0, 0.0)):
    """Axis-parallel boxes ``dims (k, 3)`` in the panels' vertex and face order, with their planes
    (box ``i`` at ``origin + (20 i, 0, 0)``)."""
    dims = np.asarray(dims, float)
    unit = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    shift = 20.0 * np.arange(len(dims))[:, None, None] * np.array([1.0, 0.0, 0.0])
    V = np.asarray(origin) + shift + unit[None] * dims[:, None, :]
    planes = []
    for loop in PANEL_FACES:
        p = V[:, list(loop)]
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        planes.append(_plane(n, p[:, 0]))
    return PlanarSolids("panel", [f"box_{i}" for i in range(len(V))], V, PANEL_FACES, np.stack(planes, axis=1))


def parse(text):
    recs = {}
    for m in re.finditer(r"^#(\d+)=(.*?);$", text, re.M | re.S):
        recs[int(m.group(1))] = m.group(2).replace("\n", "")
    return recs


def test_box_records_are_a_closed_b_rep_of_the_box():
    solids = boxes([[1.0, 2.0, 3.0], [0.5, 0.25, 4.0]], origin=(10.0, -3.0, 7.5))
    rec = StepRecords(first=100)
    ids = planar_part_records(rec, CTX, "panels", solids, color=(0.2, 0.4, 0.6), occurrence_start=4)
    presentation_records(rec, CTX, ids, "panels")
    recs = parse(rec.text())
    assert sorted(recs) == list(range(100, rec.next))          # every id once, no gap
    outside = {CTX.parent_pd, CTX.parent_rep, CTX.origin, CTX.geometric_context, CTX.product_context, CTX.pd_context}
    for k, body in recs.items():                                # every reference resolves
        for r in map(int, re.findall(r"#(\d+)", body)):
            assert r in recs or r in outside, (k, body)
    types = [re.match(r"\(?([A-Z_0-9]+)", b).group(1) for b in recs.values()]
    count = {t: types.count(t) for t in set(types)}
    # per box: V - E + F = 8 - 12 + 6 = 2, each edge used twice
    assert (count["VERTEX_POINT"], count["EDGE_CURVE"], count["ADVANCED_FACE"]) == (16, 24, 12)
    assert count["ORIENTED_EDGE"] == 48 and count["MANIFOLD_SOLID_BREP"] == 2 and count["STYLED_ITEM"] == 2
    # the group: 11 assembly records and 9 of its style; 3 presentation records
    assert 2 * entities_per_solid(PANEL_FACES) == rec.next - 100 - 11 - 9 - 3
    point = {k: np.array([float(x) for x in re.findall(r"[-+0-9.E]+", b.split("(", 2)[2])])
             for k, b in recs.items() if b.startswith("CARTESIAN_POINT")}
    dirs = {k: np.array([float(x) for x in re.findall(r"[-+0-9.E]+", b.split("(", 2)[2])])
            for k, b in recs.items() if b.startswith("DIRECTION")}
    # every vertex of the boxes is written exactly (bit for bit)
    written = {tuple(p) for p in point.values()}
    assert {tuple(v) for v in solids.vertices.reshape(-1, 3).tolist()} == written
    ref = lambda body, i: int(re.findall(r"#(\d+)", body)[i])  # noqa: E731
    vp = {k: point[ref(b, 0)] for k, b in recs.items() if b.startswith("VERTEX_POINT")}
    for k, b in recs.items():
        if b.startswith("EDGE_CURVE"):   # the line starts at the first vertex, points at the second
            a, z, ln = vp[ref(b, 0)], vp[ref(b, 1)], recs[ref(b, 2)]
            assert np.array_equal(point[ref(ln, 0)], a)
            d = dirs[ref(recs[ref(ln, 1)], 0)]
            assert np.allclose(d, (z - a) / np.linalg.norm(z - a), atol=1e-15) and b.endswith(".T.)")
    centres = solids.vertices.mean(axis=1)
    for k, b in recs.items():
        if b.startswith("ADVANCED_FACE"):   # outward plane normals (same sense), through a face point
            ax = recs[ref(recs[ref(b, 1)], 0)]
            p, n = point[ref(ax, 0)], dirs[ref(ax, 1)]
            c = centres[np.argmin(np.linalg.norm(centres - p, axis=1))]
            assert n @ (p - c) > 0 and b.endswith(".T.)")
            assert abs(n @ dirs[ref(ax, 2)]) < 1e-15      # the reference direction lies in the plane
    assert "PRODUCT('box_1','box_1',''" in rec.text() and "COLOUR_RGB('',0.2,0.4,0.6)" in rec.text()
    assert "PRESENTATION_LAYER_ASSIGNMENT('panels','visible',(" in rec.text()


def test_bad_solids_are_named():
    solids = boxes([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])
    V = solids.vertices.copy()
    V[1, 1] = V[1, 0]
    with pytest.raises(ValueError, match=r"solid 1 \(box_1\) has a zero-length edge"):
        planar_part_records(StepRecords(1), CTX, "g", PlanarSolids("panel", solids.names, V, PANEL_FACES,
                                                                   solids.planes))
    V = solids.vertices.copy()
    V[0, 3, 2] = np.nan
    with pytest.raises(ValueError, match=r"solid 0 \(box_0\) has a non-finite coordinate"):
        planar_part_records(StepRecords(1), CTX, "g", PlanarSolids("panel", solids.names, V, PANEL_FACES,
                                                                   solids.planes))
