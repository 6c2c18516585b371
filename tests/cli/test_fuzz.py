"""Fuzzing every reader and the analysis schema through the command line (issue 28).

Each example is a small valid input (a circular quad mesh as OBJ, OFF, ASCII PLY, binary STL, a
JSON net; an analysis file) damaged by hypothesis — bytes cut, repeated, replaced, hostile tokens
put in — or, for the analysis, built key by key from valid and hostile values.  Whatever comes
in: exit 0 or 2, never a traceback or an internal error; for 2 exactly one line on standard
error and nothing left in the output folder.  Bounded: a few dozen examples per format, well
under a minute in all.
"""
import io
import json
import os
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cyclidic_cad import primitives
from cyclidic_cad.cli import main
from cyclidic_cad.mesh_io import write_json, write_obj

from tests.structure.conftest import need_ccx, need_gmsh

from .helpers import listing

FUZZ = settings(max_examples=20, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
TOKENS = [b"nan", b"-1", b"1e309", b"999999999999", b"\x00", b"\n", b"\xff\xfe", b" ", b"-0", b"0x1F", b"#", b"f",
          b"v", b"4", b"{", b"]", b'"', b"\\", b"null", b"1e-320", "é".encode()]


def _mesh():
    return primitives.cylinder(radius=1, height=1, nu=3, nv=2, u_range=(0, 1))


def _seeds(tmp):
    m = _mesh()
    out = {}
    write_obj(m, os.path.join(tmp, "s.obj"))
    write_json(os.path.join(tmp, "s.json"), m)
    for ext in ("obj", "json"):
        with open(os.path.join(tmp, f"s.{ext}"), "rb") as fh:
            out[ext] = fh.read()
    V, F = m.vertices, m.faces
    out["off"] = ("OFF\n" + f"{len(V)} {len(F)} 0\n" + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
                  + "".join("4 " + " ".join(map(str, f)) + "\n" for f in F.tolist())).encode()
    T = np.r_[F[:, [0, 1, 2]], F[:, [0, 2, 3]]]
    out["ply"] = ("ply\nformat ascii 1.0\n" + f"element vertex {len(V)}\n"
                  + "property double x\nproperty double y\nproperty double z\n"
                  + f"element face {len(T)}\nproperty list uchar int vertex_indices\nend_header\n"
                  + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
                  + "".join("3 " + " ".join(map(str, t)) + "\n" for t in T.tolist())).encode()
    stl = bytearray(b"cyclidic fuzz seed".ljust(80, b" ") + struct.pack("<I", len(T)))
    for t in T:
        p = V[t]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        stl += struct.pack("<12fH", *np.r_[n / np.linalg.norm(n), p.ravel()].tolist(), 0)
    out["stl"] = bytes(stl)
    return out


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    return _seeds(str(tmp_path_factory.mktemp("seeds")))


@st.composite
def damaged(draw, seed: bytes):
    """``seed`` with one to three damages."""
    b = bytearray(seed)
    for _ in range(draw(st.integers(1, 3))):
        n = len(b)
        op = draw(st.sampled_from(["cut", "repeat", "replace", "token", "truncate", "swap"]))
        i = draw(st.integers(0, max(n - 1, 0)))
        j = min(n, i + draw(st.integers(1, 64)))
        if op == "cut":
            del b[i:j]
        elif op == "repeat":
            b[i:i] = b[i:j] * draw(st.integers(1, 3))
        elif op == "replace" and n:
            b[i] = draw(st.integers(0, 255))
        elif op == "token":
            b[i:i] = draw(st.sampled_from(TOKENS))
        elif op == "truncate":
            del b[i:]
        elif op == "swap" and j < n:
            b[i], b[j] = b[j], b[i]
    return bytes(b)


def _judge(argv, out_dir):
    out, err = io.StringIO(), io.StringIO()
    status = main([str(a) for a in argv], stdout=out, stderr=err)
    e = err.getvalue()
    assert "Traceback" not in e and "internal error" not in e, (argv, e)
    assert status in (0, 2), (status, e)
    if status == 2:
        assert len(e.strip().splitlines()) == 1, e
        assert listing(out_dir) == [], listing(out_dir)
    return status


@pytest.mark.parametrize("ext", ["obj", "off", "ply", "stl", "json"])
def test_a_damaged_input_is_read_or_refused_in_one_line(tmp_path, seeds, ext):
    counts = {0: 0, 2: 0}

    @FUZZ
    @given(data=damaged(seeds[ext]))
    def one(data):
        p = tmp_path / f"x.{ext}"
        p.write_bytes(data)
        counts[_judge(["check", p], tmp_path / "none")] += 1

    one()
    assert counts[2] > 0   # the damage reached the readers' refusals


def test_random_bytes_under_every_reader_suffix_are_refused_in_one_line(tmp_path):
    @FUZZ
    @given(data=st.binary(max_size=300), ext=st.sampled_from(["obj", "off", "ply", "stl", "json", "step", "iges"]))
    def one(data, ext):
        p = tmp_path / f"r.{ext}"
        p.write_bytes(data)
        _judge(["check", p], tmp_path / "none")

    one()


# ---------------------------------------------------------------------- the analysis schema
HOSTILE = st.one_of(st.none(), st.booleans(), st.text(max_size=5), st.just([]), st.just({}),
                    st.sampled_from([-1, 0, 1e-12, 1e308, float("inf"), float("nan"), 2 ** 63, -0.0]))


def _either(valid):
    return st.one_of(valid, valid, HOSTILE)


ANALYSIS = st.fixed_dictionaries(
    {"model": _either(st.just("shell")),
     "material": _either(st.fixed_dictionaries({"E": _either(st.just(3e10)), "nu": _either(st.sampled_from([0.2, 0.3])),
                                                "density": _either(st.just(2500))})),
     "loads": _either(st.lists(st.sampled_from([{"type": "gravity"}, {"type": "pressure", "value": -1000},
                                                {"type": "point", "vertex": 4, "force": [0, 0, -1e3]},
                                                {"type": "point", "vertex": 99, "force": [0, 0, -1e3]},
                                                {"type": "area", "force": [0, 0, -500]}]), min_size=1, max_size=2)),
     "supports": _either(st.sampled_from([[{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}],
                                          [{"vertices": [0], "fix": ["ux"]}],
                                          [{"edges": [[0, 1]], "fix": ["uz", "rx"]}]]))},
    optional={"thickness": _either(st.sampled_from([0.05, 0.1])),
              "element_size": _either(st.sampled_from([1.0, 2.0, 1e-4])),
              "analyses": _either(st.sampled_from([["static"], ["buckling"], ["static", "buckling"], ["dynamic"]])),
              "buckling_modes": _either(st.sampled_from([1, 2, 10 ** 9])),
              "timeout": _either(st.sampled_from([120.0, 1e-9])),
              "extra": st.just(1)})


@need_ccx
@need_gmsh
def test_any_analysis_file_is_analysed_or_refused_in_one_line(tmp_path):
    counts = {0: 0, 2: 0}
    k = [0]

    @settings(FUZZ, max_examples=24)
    @given(d=ANALYSIS)
    def one(d):
        k[0] += 1
        p = tmp_path / "a.json"
        p.write_text(json.dumps(d))
        out = tmp_path / f"out{k[0]}"
        counts[_judge(["analyse", "four_patch_crease", p, "--out", out, "--format", "json", "-q"], out)] += 1

    one()
    assert counts[0] > 0 and counts[2] > 0, counts


# ---------------------------------------------------------------------- outline files
def _outline_seeds(tmp):
    loop = [[0.0, 5.0], [20.0, 5.0], [22.0, 18.0], [20.0, 30.0], [0.0, 30.0]]
    out = {"json": json.dumps({"footprint": loop, "holes": [[[8, 12], [12, 12], [12, 16], [8, 16]]]}).encode()}
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline(loop, close=True)
    doc.modelspace().add_circle((10, 14), 2)
    p = os.path.join(tmp, "o.dxf")
    doc.saveas(p)
    with open(p, "rb") as fh:
        out["dxf"] = fh.read()
    return out


@pytest.mark.parametrize("ext", ["json", "dxf"])
def test_a_damaged_outline_file_trims_or_is_refused_in_one_line(tmp_path, ext):
    """The footprint readers behind ``--outline FILE`` (a few examples: a valid one is a build)."""
    seed = _outline_seeds(str(tmp_path))[ext]
    k = [0]

    @settings(FUZZ, max_examples=8)
    @given(data=damaged(seed))
    def one(data):
        k[0] += 1
        p = tmp_path / f"o{k[0]}.{ext}"
        p.write_bytes(data)
        out = tmp_path / f"out{k[0]}"
        _judge(["build", "creased_vault", "--outline", p, "--panels", "none", "--format", "step", "--no-step-check",
                "--out", out, "-q"], out)

    one()
