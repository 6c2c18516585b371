"""The promise "bad input: a clear error, exit 2, nothing written" under adversarial and careless
use (issue 14): all-or-nothing output, termination signals, exit codes, strict input, names.

Truth is the file system (what is left in --out), the process table (no child left running) and
the exit status; never numbers the code printed earlier."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cyclidic_cad import designs
from cyclidic_cad.mesh_io import read_obj, schema_errors, spec_to_dict, write_obj

from .helpers import listing, run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DIMS = ["--panel-thickness", "0.02", "--beam-height", "0.1", "--beam-width", "0.04"]


@pytest.fixture(scope="module")
def net_dict():
    return spec_to_dict(designs.build("four_patch_crease").spec)


def _json(tmp_path, data, name="net.json"):
    p = tmp_path / name
    p.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return p


# ---------------------------------------------------------------------- all-or-nothing output
@pytest.mark.parametrize("blocker", ["m.png", "m.report.json", "m.step"])
def test_a_directory_in_the_way_fails_before_anything_is_written(tmp_path, blocker):
    out = tmp_path / "out"
    (out / blocker).mkdir(parents=True)
    status, _, err = run("build", "four_patch_crease", "--out", out, "--name", "m", "--panels", "none", *DIMS)
    assert status == 2 and blocker in err and "directory" in err
    assert listing(out) == [] and sorted(os.listdir(out)) == [blocker]


def test_a_failing_final_move_rolls_back(tmp_path, monkeypatch):
    """The third of four moves fails: the two files already moved are removed and the file that
    was there before is back, byte for byte."""
    from cyclidic_cad.cli import safety
    staged, out = tmp_path / "stage", tmp_path / "out"
    staged.mkdir(), out.mkdir()
    (out / "b").write_text("old b")
    moves = []
    for k in "abcd":
        (staged / k).write_text("new " + k)
        moves.append((str(staged / k), str(out / k)))
    real = os.replace
    calls = []

    def flaky(src, dst):
        calls.append(dst)
        if dst == str(out / "c"):
            raise PermissionError(13, "denied", dst)
        return real(src, dst)
    monkeypatch.setattr(safety.os, "replace", flaky)
    with pytest.raises(PermissionError):
        safety.commit(moves, str(staged))
    monkeypatch.setattr(safety.os, "replace", real)
    assert sorted(os.listdir(out)) == ["b"] and (out / "b").read_text() == "old b"


# ---------------------------------------------------------------------- signals
def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as fh:
            return [int(x) for x in fh.read().split()]
    except OSError:
        return []


def _descendants(pid):
    out, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        out += kids
        todo += kids
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.exists("/proc/self/task"), reason="needs Linux /proc")
@pytest.mark.parametrize("sig,delay", [(signal.SIGTERM, 0.3), (signal.SIGTERM, 4.0), (signal.SIGHUP, 6.5),
                                       (signal.SIGINT, 7.5)])
def test_a_termination_signal_leaves_no_staging_folder_and_no_child(tmp_path, sig, delay):
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "cyclidic_cad.cli", "build", "four_patch_crease", "--out", str(out),
                             "--panels", "3", "--format", "step,png", *DIMS], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    seen = set()
    t0 = time.monotonic()
    while time.monotonic() - t0 < delay and proc.poll() is None:
        seen.update(_descendants(proc.pid))
        time.sleep(0.05)
    seen.update(_descendants(proc.pid))
    finished_before = proc.poll() is not None
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    time.sleep(0.3)
    assert not [p for p in seen if _alive(p)], "a child process survived"
    names = os.listdir(out)
    assert not [n for n in names if n.endswith(".part")], names
    if finished_before or proc.returncode == 0:
        assert proc.returncode == 0
    else:
        # 128 + n from the handler; -n (the shell's 128 + n) if it came while Python was still
        # importing, before the command installed its handlers (then nothing was started)
        assert proc.returncode in (128 + sig, -sig), err
        # all or nothing: either every file of the build or none
        assert sorted(names) in ([], sorted(["four_patch_crease.step", "four_patch_crease.png",
                                             "four_patch_crease.report.json"])), names
        if proc.returncode == 128 + sig:
            assert "Traceback" not in err and "interrupted" in err


def test_the_step_check_child_dies_with_its_parent():
    """A child started with child_dies_with_parent is killed by the kernel when its parent dies."""
    code = ("import subprocess, sys, time\n"
            "from cyclidic_cad.cli.safety import child_dies_with_parent\n"
            "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'], preexec_fn=child_dies_with_parent)\n"
            "print(p.pid, flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    assert _alive(child)
    parent.kill()
    parent.wait()
    for _ in range(50):
        if not _alive(child):
            break
        time.sleep(0.05)
    assert not _alive(child)


# ---------------------------------------------------------------------- exit 2 for bad input
def _bad(tmp_path, *argv, want=None):
    status, out, err = run(*argv)
    assert status == 2, (status, err)
    assert "internal error" not in err and "Traceback" not in err and "Warning" not in err
    if want:
        assert want in err, err
    return err


def test_undecodable_and_utf16_inputs(tmp_path, net_dict):
    p = tmp_path / "bad.json"
    p.write_bytes(b'{"vertices": [\xff\xfe\x00]}')
    _bad(tmp_path, "check", p, want="not valid UTF-8")
    p = tmp_path / "u16.json"
    p.write_bytes(b"\xff\xfe" + json.dumps(net_dict).encode("utf-16-le"))
    assert run("check", p)[0] == 0
    p = tmp_path / "u16.json"
    p.write_bytes(json.dumps(net_dict).encode("utf-16-le"))  # no byte-order mark: read as UTF-8, malformed
    _bad(tmp_path, "check", p, want="malformed JSON")
    p.write_bytes(b"\xef\xbb\xbf" + json.dumps(net_dict).encode())  # UTF-8 with a byte-order mark
    assert run("check", p)[0] == 0


@pytest.mark.parametrize("edit,want", [
    (lambda d: d["vertices"][0].__setitem__(0, 10 ** 400), "out of the range of a double"),
    (lambda d: d["faces"][0].__setitem__(0, 10 ** 30), "refers to vertex"),
    (lambda d: d.__setitem__("creases", 5), "creases must be a list"),
    (lambda d: d["vertices"][1].__setitem__(2, "1.0"), "must be a number, got a string"),
    (lambda d: d["vertices"][1].__setitem__(2, True), "must be a number, got true/false"),
    (lambda d: d["creases"][0].__setitem__("angle_deg", 360), "angle_deg must be < 180"),
    (lambda d: d["creases"][0].__setitem__("angle_deg", 180), "angle_deg must be < 180"),
    (lambda d: d["creases"][0].__setitem__("angle_deg", 0), "must not be 0"),
    (lambda d: d["frame"].__setitem__("face", 10 ** 30), "frame.face"),
    (lambda d: d["creases"][0]["edges"][0].__setitem__(0, 10 ** 30), "beyond the"),
])
@pytest.mark.parametrize("command", ["check", "build"])
def test_bad_numbers_and_fields_exit_2_in_check_and_build(tmp_path, net_dict, edit, want, command):
    d = json.loads(json.dumps(net_dict))
    edit(d)
    p = _json(tmp_path, json.dumps(d))
    extra = ["--out", tmp_path / "o", *DIMS] if command == "build" else []
    _bad(tmp_path, command, p, *extra, want=want)
    assert not (tmp_path / "o").exists()


def test_infinity_nan_and_deep_nesting(tmp_path, net_dict):
    import re
    text = re.sub(r"\[\[[-0-9.e]+,", "[[Infinity,", json.dumps(net_dict), count=1)
    assert "Infinity" in text
    err = _bad(tmp_path, "check", _json(tmp_path, text), want="Infinity")
    assert "[nan" not in err.lower() and "is nan" not in err.lower() and "infinity" in err.lower()
    _bad(tmp_path, "check", _json(tmp_path, "[" * 100000 + "]" * 100000), want="nested deeper")


def test_a_crease_of_180_degrees_is_refused_by_check_as_by_build(tmp_path):
    """The API path (no JSON schema): edge_angles refuses it, so check and build agree."""
    from cyclidic_cad import Crease, CyclidicNet
    from cyclidic_cad.errors import CreaseError
    spec = designs.build("four_patch_crease").spec
    import math
    for bad in (math.pi, -3.2, 0.0, 2 * math.pi):
        with pytest.raises(CreaseError, match="crease angle must lie in"):
            CyclidicNet(spec.mesh, spec.frame, [Crease(spec.creases[0].edges, bad)]).patches


def test_obj_with_a_bom_keeps_vertex_0_and_messages_count_from_1(tmp_path):
    m = designs.build("four_patch_crease").spec.mesh
    write_obj(m, tmp_path / "m.obj")
    body = (tmp_path / "m.obj").read_bytes()
    lines = [ln for ln in body.split(b"\n") if not ln.startswith(b"#")]
    (tmp_path / "bom.obj").write_bytes(b"\xef\xbb\xbf" + b"\n".join(lines))
    back = read_obj(tmp_path / "bom.obj")
    assert back.n_vertices == m.n_vertices and (back.vertices == m.vertices).all()
    (tmp_path / "far.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 9\n")
    _bad(tmp_path, "check", tmp_path / "far.obj", want="face 1 refers to vertex 9")
    (tmp_path / "zero.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 0 1 2 3\n")
    _bad(tmp_path, "check", tmp_path / "zero.obj", want="OBJ indices start at 1")


def test_directories_fifos_and_devices_are_named(tmp_path):
    (tmp_path / "d.json").mkdir()
    _bad(tmp_path, "check", tmp_path / "d.json", want="is a directory")
    os.mkfifo(tmp_path / "f.obj")
    _bad(tmp_path, "check", tmp_path / "f.obj", want="named pipe")
    _bad(tmp_path, "circularize", "/dev/null", tmp_path / "o.obj", want="device")
    os.mkfifo(tmp_path / "f.off")   # the mesh reader of OFF, PLY and STL files (build, circularize)
    _bad(tmp_path, "circularize", tmp_path / "f.off", tmp_path / "o.obj", want="named pipe")
    _bad(tmp_path, "build", tmp_path / "f.off", "--out", tmp_path / "o", want="named pipe")
    (tmp_path / "d.stl").mkdir()
    _bad(tmp_path, "build", tmp_path / "d.stl", "--out", tmp_path / "o", want="is a directory")


@pytest.mark.parametrize("name,want", [("x" * 250, "limited to 200 bytes"), ("a\tb", "control character"),
                                       ("a\x1b[31mred", "control character"), ("../up", "'/'"),
                                       (".hidden", "cannot start with '.'"), ("it')s", "apostrophe")])
def test_bad_names_are_refused(tmp_path, name, want):
    _bad(tmp_path, "build", "four_patch_crease", "--out", tmp_path / "o", "--name", name, "--panels", "none", *DIMS,
         want=want)
    assert not (tmp_path / "o").exists()


def test_resource_limits_and_unwritable_paths(tmp_path):
    err = _bad(tmp_path, "build", "four_patch_crease", "--out", tmp_path / "o", "--panels", "100000", *DIMS,
               want="panels")
    assert "GB" in err and not (tmp_path / "o").exists()
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as a user who can write anywhere")
        _bad(tmp_path, "build", "four_patch_crease", "--out", ro / "o", "--panels", "none", *DIMS, want="--out")
        m = designs.build("four_patch_crease").spec.mesh
        write_obj(m, tmp_path / "m.obj")
        _bad(tmp_path, "circularize", tmp_path / "m.obj", ro / "c.obj", want=str(ro / "c.obj"))
    finally:
        ro.chmod(0o700)


def test_unwritable_circularize_output_names_the_target(tmp_path):
    m = designs.build("four_patch_crease").spec.mesh
    write_obj(m, tmp_path / "m.obj")
    (tmp_path / "c.obj").mkdir()
    _bad(tmp_path, "circularize", tmp_path / "m.obj", tmp_path / "c.obj", want=str(tmp_path / "c.obj"))


# ---------------------------------------------------------------------- the schema: one source of truth
def _mutations():
    num = st.one_of(st.floats(allow_nan=False, allow_infinity=False, width=64), st.integers(-10, 10))
    anything = st.recursive(st.one_of(st.none(), st.booleans(), num, st.text(max_size=3)),
                            lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(st.text(max_size=6), c,
                                                                                         max_size=3)),
                            max_leaves=6)
    return anything


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_the_parser_agrees_with_jsonschema(data):
    """Random documents (valid nets mutated at a random place, and arbitrary JSON): the built-in
    validator accepts exactly what jsonschema accepts (finite numbers only: JSON cannot hold others)."""
    jsonschema = pytest.importorskip("jsonschema")
    from cyclidic_cad.mesh_io import SCHEMA_PATH
    schema = json.load(open(SCHEMA_PATH))
    base = {"vertices": [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            "faces": [[0, 1, 2, 3]], "frame": {"face": 0, "vertex": 0, "normal": [0, 0, 1]},
            "creases": [{"edges": [[0, 1]], "angle_deg": 30.0}], "unit": "m"}
    doc = json.loads(json.dumps(base))
    if data.draw(st.booleans()):
        doc = data.draw(_mutations())
    else:
        paths = [("vertices", 0, 1), ("faces", 0, 2), ("frame", "face"), ("frame", "normal"), ("creases", 0, "angle_deg"),
                 ("creases", 0, "edges"), ("unit",), ("name",), ("extra",), ("frame", "tangent"), ("vertices",)]
        path = data.draw(st.sampled_from(paths))
        target = doc
        for k in path[:-1]:
            target = target[k]
        target[path[-1]] = data.draw(_mutations())
    ours = not schema_errors(doc)
    theirs = jsonschema.Draft202012Validator(schema).is_valid(doc)
    assert ours == theirs, (doc, schema_errors(doc))


# ---------------------------------------------------------------------- never exit 1
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                   HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(["bytes", "json", "obj"]), data=st.data())
def test_random_inputs_never_exit_1(tmp_path, kind, data):
    if kind == "bytes":
        p = tmp_path / "r.json"
        p.write_bytes(data.draw(st.binary(max_size=200)))
    elif kind == "json":
        p = tmp_path / "r.json"
        p.write_text(json.dumps(data.draw(_mutations())))
    else:
        line = st.one_of(
            st.builds(lambda xs: "v " + " ".join(xs), st.lists(st.sampled_from(["0", "1", "-1", "1e400", "nan", "x",
                                                                                 "0.5", "inf"]), max_size=4)),
            st.builds(lambda xs: "f " + " ".join(xs), st.lists(st.sampled_from(["1", "2", "3", "4", "0", "-1",
                                                                                 "99", "1/1", "a", str(10 ** 30)]),
                                                               max_size=5)),
            st.text(max_size=10))
        p = tmp_path / "r.obj"
        p.write_text("\n".join(data.draw(st.lists(line, max_size=12))), encoding="utf-8", errors="surrogatepass")
    status, _, err = run("check", p)
    assert status in (0, 2), err
    assert "internal error" not in err


def test_the_step_check_started_before_loading_is_ended_when_loading_fails(tmp_path, monkeypatch):
    """The build command starts the STEP check before it loads (and remeshes) the source, so
    that the check's imports overlap that work; a source that cannot be loaded exits 2 and leaves
    no check process running."""
    from cyclidic_cad.cli import pipeline
    started = []
    real = pipeline._StepCheck

    class Recorded(real):
        def __init__(self):
            super().__init__()
            started.append(self.proc)
    monkeypatch.setattr(pipeline, "_StepCheck", Recorded)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3 4\n")
    status, _, err = run("build", str(bad), "--out", str(tmp_path / "out"))
    assert status == 2 and "Traceback" not in err
    assert len(started) == 1 and started[0].poll() is not None   # started, and ended


# ---------------------------------------------------------------------- unreadable mesh and CAD files
_STEP_NO_FACES = b"""ISO-10303-21;
HEADER;
FILE_DESCRIPTION(('points only'),'2;1');
FILE_NAME('p.stp','2024-01-01T00:00:00',(''),(''),'','','');
FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));
ENDSEC;
DATA;
#1=CARTESIAN_POINT('',(0.,0.,0.));
ENDSEC;
END-ISO-10303-21;
"""
_REAL = os.path.join(ROOT, "..", "shared", "data", "real")


def _unreadable():
    import struct
    garbage = bytes(range(256)) * 4
    ply_head = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n" \
               b"element face 2\nproperty list uchar int vertex_indices\nend_header\n"
    cases = [("garbage.ply", garbage), ("empty.ply", b""), ("cut.ply", ply_head[:60]),
             ("counts.ply", ply_head + b"0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n"),
             ("garbage.stl", garbage), ("empty.stl", b""), ("zero.stl", b"\0" * 80 + struct.pack("<I", 0)),
             ("huge.stl", b"\0" * 80 + struct.pack("<I", 4000000000) + b"\0" * 100),
             ("ascii0.stl", b"solid x\nendsolid x\n"), ("garbage.off", garbage), ("empty.off", b""),
             ("garbage.step", garbage), ("empty.step", b""), ("nofaces.step", _STEP_NO_FACES),
             ("garbage.igs", garbage), ("empty.iges", b""), ("garbage.brep", garbage)]
    torus = os.path.join(_REAL, "torus.stp")
    if os.path.exists(torus):
        cases.append(("cut.step", open(torus, "rb").read()[:5000]))
    return cases


@pytest.mark.parametrize("name, data", _unreadable(), ids=[c[0] for c in _unreadable()])
def test_unreadable_files_exit_2_in_one_line_naming_the_file(tmp_path, capfd, name, data):
    """Garbage, empty, truncated, no faces, counts that do not fit: ``build`` says so in one
    line naming the file (OCCT's parser complaint folded into it, not printed on stdout) and
    writes nothing."""
    if name.endswith((".step", ".igs", ".iges", ".brep")):
        pytest.importorskip("OCP")
    else:
        pytest.importorskip("meshio")
    p = tmp_path / name
    p.write_bytes(data)
    out = tmp_path / "out"
    err = _bad(tmp_path, "build", p, "--out", out)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and str(p) in lines[0], err
    assert listing(out) == []
    printed = capfd.readouterr()
    assert "StepFile" not in printed.out + printed.err and "Error" not in printed.out, printed


@pytest.mark.parametrize("name", ["Blob.ply", "Botanic.ply", "BubbleShell.ply", "Dolphin.ply", "Ruled.ply",
                                  "Taut.ply"])
def test_check_reads_the_real_ply_roofs(monkeypatch, name):
    """``check`` on each real PLY gets past reading: the reader returns the header's counts (what
    follows, a remeshing or a refusal naming the mesh's topology, is not a reading error)."""
    path = os.path.join(_REAL, name)
    if not os.path.exists(path):
        pytest.skip("../shared/data/real is not here")
    from cyclidic_cad.mesh_io import InputFileError
    from cyclidic_cad.remesh import readers
    read = readers.read_mesh
    got = []

    def spy(*a, **k):
        try:
            m = read(*a, **k)
        except InputFileError as e:
            got.append(e)
            raise
        got.append(m)
        return m
    monkeypatch.setattr(readers, "read_mesh", spy)
    counts = {}
    with open(path, "rb") as fh:
        for raw in fh:
            w = raw.split()
            if w[:1] == [b"element"]:
                counts[w[1].decode()] = int(w[2])
            if w[:1] == [b"end_header"]:
                break
    status, _, err = run("check", path)
    assert "internal error" not in err and status in (0, 2), err
    assert len(got) == 1 and not isinstance(got[0], Exception), got
    assert (got[0].n_vertices, got[0].n_faces) == (counts["vertex"], counts["face"])
