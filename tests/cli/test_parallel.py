"""Issue 17: the per-solid checks over a process pool give the serial result; the sampled STEP
check passes sound files and fails broken ones; ``--jobs``, ``--preview`` and ``--full-check``."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.cli import main
from cyclidic_cad.cli.parallel import check_solids, jobs_count, solid_sample
from cyclidic_cad.cli.stepcheck import SAMPLE_SOLIDS, StepStructure, check_structure, sample_rule
from cyclidic_cad.errors import CyclidicInputError
from cyclidic_cad.fabrication import FabricationSpec, fabricate
from cyclidic_cad.mesh_io import write_json
from cyclidic_cad.occ import build_shell, export_step
from cyclidic_cad.occ import solids as S


@pytest.fixture(scope="module")
def fab():
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 2), v_range=(0, 2)))
    return fabricate(net, FabricationSpec(counts=2))


def _broken(obj, i):
    """The planar solid ``i``, except solids 5 and 17: a solid made of one face of solid 0 (open,
    so BRepCheck_Analyzer refuses it)."""
    if i not in (5, 17):
        return S.planar_solid(obj, i)
    from OCP.BRep import BRep_Builder
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS, TopoDS_Shell, TopoDS_Solid
    B = BRep_Builder()
    sh, so = TopoDS_Shell(), TopoDS_Solid()
    B.MakeShell(sh)
    B.Add(sh, TopoDS.Face_s(TopExp_Explorer(S.planar_solid(obj, 0), TopAbs_FACE).Current()))
    B.MakeSolid(so)
    B.Add(so, sh)
    return so


@pytest.mark.parametrize("jobs", [1, 2])
def test_pool_and_serial_find_the_same_invalid_solids(fab, jobs, monkeypatch):
    import cyclidic_cad.cli.parallel as P
    monkeypatch.setattr(P, "MIN_PARALLEL", 1)  # use the pool even for this small model
    items = [("beams", fab.beams, _broken), ("panels", fab.panels, S.planar_solid)]
    r = check_solids(items, jobs=jobs, full=True)
    assert r["jobs"] == jobs and r["checked"] == r["total"] == len(fab.beams) + len(fab.panels)
    assert r["invalid"] == [("beams", 5), ("beams", 17)]
    sampled = check_solids(items, jobs=jobs, full=False)
    beams_picked = solid_sample(len(fab.beams), "beams")
    assert sampled["invalid"] == [("beams", i) for i in (5, 17) if i in beams_picked]


def test_sample_rule():
    assert list(solid_sample(40, "panels")) == [0, 16, 32, 39]
    assert list(solid_sample(9, "members")) == [0, 4, 8]
    assert list(solid_sample(5, "beams", full=True)) == [0, 1, 2, 3, 4]
    r = sample_rule(1000, 48)
    assert len(r) == 48 and r[0] == 0 and r[-1] == 999 and np.all(np.diff(r) > 0)
    assert list(sample_rule(3, 48)) == [0, 1, 2]


def test_jobs_count():
    assert jobs_count(None) >= 1 and jobs_count(3) == 3
    with pytest.raises(CyclidicInputError):
        jobs_count(0)


@pytest.fixture(scope="module")
def written(tmp_path_factory, fab):
    """A STEP file of the torus piece's surface (24 faces), panels and beams."""
    from cyclidic_cad.occ import Group, Model
    shell = build_shell(CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 2), v_range=(0, 2))))
    groups = list(shell.groups()) + [Group("panels", S.planar_solids(fab.panels), names=list(fab.panels.names)),
                                     Group("beams", S.planar_solids(fab.beams), names=list(fab.beams.names))]
    p = tmp_path_factory.mktemp("step") / "m.step"
    export_step(p, Model("m", groups))
    return p, 24, len(fab.panels) + len(fab.beams)


def test_structure_of_a_sound_file(written):
    p, faces, solids = written
    st = StepStructure(p)
    assert st.problems == []
    text = p.read_text(encoding="utf-8")
    # independent counts from the text: entity lines, faces, solids
    assert st.entities == len(re.findall(r"^#\d+ = ", text, re.M))
    assert st.count("ADVANCED_FACE") == text.count("= ADVANCED_FACE(")
    assert st.count("MANIFOLD_SOLID_BREP") == solids
    r = check_structure(p, faces, names=None, sample=None)
    assert r["valid"] and r["surface_faces"] == faces and r["solids"] == r["solids_checked"] == solids
    r = check_structure(p, faces)
    assert r["valid"] and r["solids_checked"] == min(solids, SAMPLE_SOLIDS)
    assert not check_structure(p, faces + 1)["valid"]  # a surface face count that does not match


@pytest.mark.parametrize("damage", ["truncate", "dangling", "paren", "semicolon", "name"])
def test_broken_files_fail(tmp_path, fab, written, damage):
    src, faces, _ = written
    text = src.read_text(encoding="utf-8")
    p = tmp_path / "broken.step"
    if damage == "truncate":
        text = text[: len(text) // 2]
    elif damage == "dangling":  # a reference to an entity that is not in the file
        text = re.sub(r"(ADVANCED_FACE\('',\(#)\d+", r"\g<1>99999999", text, count=1)
    elif damage == "paren":
        text = text.replace("= CARTESIAN_POINT('',(", "= CARTESIAN_POINT('',((", 1)
    elif damage == "semicolon":
        text = re.sub(r"(\n#\d+ = DIRECTION\([^;]*);", r"\1", text, count=1)
    else:
        assert "PRODUCT('m'" in text
        text = text.replace("PRODUCT('m'", "PRODUCT('n'", 1)
    p.write_text(text, encoding="utf-8")
    r = check_structure(p, faces, names=["m", "surface", "panels", "beams"] + list(fab.panels.names)
                        + list(fab.beams.names))
    assert not r["valid"]
    assert r["syntax"] or r["names_missing"] or r["names_unexpected"]


def _grid_net(tmp_path):
    m = primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=8, nv=3, u_range=(0.0, 1.5 * np.pi))
    p = tmp_path / "cone.json"
    write_json(p, m, CyclidicNet.natural(m).frame)
    return p


def _entity_types(path):
    text = open(path, encoding="utf-8").read()
    return sorted(re.findall(r"^#\d+\s*=\s*([A-Z_0-9]+|\()", text, re.M))


def test_cli_jobs_one_and_two_give_the_same_model(tmp_path):
    src = _grid_net(tmp_path)
    reps = []
    for j in (1, 2):
        out = tmp_path / f"j{j}"
        assert main(["build", str(src), "--out", str(out), "--jobs", str(j), "--full-check", "--nodes", "net",
                     "--format", "step,brep", "-q"]) == 0
        reps.append(json.loads((out / "cone.report.json").read_text()))
    a, b = reps
    assert a["step_valid"] is True and b["step_valid"] is True
    assert a["invalid_solids"] == b["invalid_solids"] == 0
    # a BREP file needs the OCCT solids: built, and all checked by the workers (--full-check); the
    # STEP file holds the records written from the descriptions, every solid read back and checked
    solids = a["panels"] + a["beams"] + a["members"] + a["nodes"]
    assert a["solid_check"]["checked"] == a["solid_check"]["total"] == solids and a["nodes"] > 0
    assert a["solid_check"]["from_step_records"] == []
    assert a["step_check"]["solids_checked"] == a["step_check"]["solids"] == \
        a["panels"] + a["beams"] + a["members"] + a["nodes"]
    assert {k: a["solid_check"][k] for k in ("checked", "total", "invalid")} == \
        {k: b["solid_check"][k] for k in ("checked", "total", "invalid")}
    for k in ("panels", "beams", "members", "nodes", "step_faces"):
        assert a[k] == b[k]
    # the same entities (OCCT orders some styles differently from run to run) and part names
    assert _entity_types(tmp_path / "j1" / "cone.step") == _entity_types(tmp_path / "j2" / "cone.step")
    names = [sorted(StepStructure(tmp_path / f"j{j}" / "cone.step").product_names()) for j in (1, 2)]
    assert names[0] == names[1] and "panel_p0_u0_v0" in names[0]
    # the records written from the descriptions are the same bytes
    texts = [(tmp_path / f"j{j}" / "cone.step").read_bytes() for j in (1, 2)]
    ours = [t[t.rindex(b"\n", 0, t.index(b"=PRODUCT('panels'")):] for t in texts]
    assert ours[0] == ours[1] and len(ours[0]) > 100_000


def test_cli_preview_writes_picture_and_report_only(tmp_path):
    src = _grid_net(tmp_path)
    out = tmp_path / "pv"
    assert main(["build", str(src), "--out", str(out), "--preview", "-q"]) == 0
    assert sorted(x.name for x in out.iterdir()) == ["cone.png", "cone.report.json"]
    rep = json.loads((out / "cone.report.json").read_text())
    assert rep["preview"] is True and rep["panels"] == 24 * 4 and rep["beams"] == 0
    assert rep["max_panel_planarity"] < 1e-9 and "solids" not in rep["timings_s"]
    assert main(["build", str(src), "--out", str(out), "--preview", "--format", "step", "-q"]) == 2


@pytest.fixture(scope="module")
def described(tmp_path_factory, fab):
    """The same model with panels and beams written from their descriptions, and its manifest."""
    from cyclidic_cad.occ import Group, Model
    shell = build_shell(CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 2), v_range=(0, 2))))
    groups = list(shell.groups()) + [Group("panels", None, description=fab.panels),
                                     Group("beams", None, description=fab.beams)]
    p = tmp_path_factory.mktemp("step") / "d.step"
    manifest: dict = {}
    export_step(p, Model("m", groups), manifest=manifest)
    names = ["m", "surface", "panels", "beams"] + list(fab.panels.names) + list(fab.beams.names)
    return p, manifest, names, len(fab.panels) + len(fab.beams)


def test_manifest_check_of_a_sound_file(described):
    import zlib
    p, manifest, names, solids = described
    raw = p.read_bytes()
    assert manifest["bytes"] == len(raw) and manifest["crc32"] == zlib.crc32(raw)
    full = check_structure(p, 24, names, sample=None)
    quick = check_structure(p, 24, names, manifest=manifest)
    assert full["valid"] and quick["valid"] and full["solids_checked"] == solids
    for k in ("faces", "surface_faces", "solids"):
        assert quick[k] == full[k]
    kept = StepStructure(b"".join(raw[a:b] for a, b in manifest["keep"]))
    assert kept.problems == [] and kept.count("MANIFOLD_SOLID_BREP") == 2 * 16   # 16 per group
    assert quick["solids_checked"] == min(2 * 16, SAMPLE_SOLIDS) and len(raw) > 3 * sum(b - a for a, b in manifest["keep"][1:])


@pytest.mark.parametrize("chunk", [997, 4096, 1 << 20])
def test_one_pass_scan_in_chunks_finds_what_the_whole_file_holds(described, monkeypatch, chunk):
    """The check reads the file once, in chunks (a record or a kept range may straddle two):
    length, CRC-32, face and solid counts, product names and kept bytes as from the whole text."""
    import re
    import zlib
    from cyclidic_cad.cli import stepcheck
    p, manifest, _, _ = described
    raw = p.read_bytes()
    monkeypatch.setattr(stepcheck, "_CHUNK", chunk)
    s = stepcheck._scan_file(p, manifest["keep"])
    assert (s.length, s.crc) == (len(raw), zlib.crc32(raw))
    assert s.faces == len(re.findall(rb"= ?ADVANCED_FACE\(", raw))
    assert s.solids == len(re.findall(rb"= ?MANIFOLD_SOLID_BREP\(", raw))
    assert s.names == re.findall(rb"= ?PRODUCT\('((?:[^']|'')*)'", raw)
    assert s.kept == b"".join(raw[a:b] for a, b in manifest["keep"])


def test_one_pass_scan_of_a_file_without_record_ends_at_line_breaks(described, tmp_path, monkeypatch):
    """Records ending ``;\\r\\n`` (no ``;\\n`` to cut at): each chunk waits for the next and the
    last piece holds the rest; counts and names as from the whole text."""
    import re
    import zlib
    from cyclidic_cad.cli import stepcheck
    p, _, _, _ = described
    raw = p.read_bytes().replace(b"\n", b"\r\n")
    q = tmp_path / "crlf.step"
    q.write_bytes(raw)
    monkeypatch.setattr(stepcheck, "_CHUNK", 4096)
    s = stepcheck._scan_file(q, [])
    assert (s.length, s.crc, s.kept) == (len(raw), zlib.crc32(raw), b"")
    assert s.faces == len(re.findall(rb"= ?ADVANCED_FACE\(", raw)) > 0
    assert s.names == re.findall(rb"= ?PRODUCT\('((?:[^']|'')*)'", raw)


@pytest.mark.parametrize("damage", ["byte", "truncate", "names"])
def test_manifest_check_finds_every_changed_byte(tmp_path, described, damage):
    p, manifest, names, _ = described
    raw = bytearray(p.read_bytes())
    if damage == "byte":   # one digit of an unsampled beam's coordinate
        at = raw.index(b"CARTESIAN_POINT", manifest["keep"][1][1]) + 20   # after the first kept run
        raw[at] = ord("7") if raw[at] != ord("7") else ord("3")
    elif damage == "truncate":
        raw = raw[: len(raw) - 40]
    q = tmp_path / "x.step"
    q.write_bytes(bytes(raw))
    r = check_structure(q, 24, names[:-1] if damage == "names" else names, manifest=manifest)
    assert not r["valid"]
    if damage == "names":
        assert r["names_unexpected"] == [names[-1]]
    else:
        assert "were written" in r["syntax"][0]


def test_manifest_check_reads_the_sampled_records(tmp_path, described):
    """A dangling reference in a sampled solid (the first panel), with the manifest of that very
    text (as if the writer had made it): the structural parse of the kept records fails."""
    import zlib
    p, manifest, names, _ = described
    raw = bytearray(p.read_bytes())
    start = manifest["keep"][1][0]
    at = raw.index(b"=ADVANCED_FACE('',(#", start) + len(b"=ADVANCED_FACE('',(#")
    while chr(raw[at]).isdigit():   # '#0...0': the same length, so the ranges still hold
        raw[at] = ord("0")
        at += 1
    q = tmp_path / "x.step"
    q.write_bytes(bytes(raw))
    m = dict(manifest, crc32=zlib.crc32(bytes(raw)))
    r = check_structure(q, 24, names, manifest=m)
    assert not r["valid"] and any("references to no entity" in s for s in r["syntax"])


def test_manifest_check_samples_the_surface_faces_and_checks_its_topology(tmp_path, described):
    """The default check transfers a sample of the surface's faces and checks the shell's topology
    in numpy: an oriented edge turned to an edge two other faces already share is found."""
    import zlib
    p, manifest, names, _ = described
    ok = check_structure(p, 24, names, manifest=manifest)
    assert ok["valid"] and ok["surface_faces"] == ok["surface_faces_checked"] == 24
    raw = bytearray(p.read_bytes())
    head = bytes(raw[:manifest["keep"][0][1]])
    oe = [(m.start(1), m.group(1)) for m in re.finditer(rb"ORIENTED_EDGE\('',\*,\*,#(\d+)", head)]
    (at, _), (_, other) = next((a, b) for a, b in zip(oe, oe[1:]) if len(a[1]) == len(b[1]) and a[1] != b[1])
    raw[at:at + len(other)] = other   # the same length: the manifest's ranges still hold
    q = tmp_path / "x.step"
    q.write_bytes(bytes(raw))
    r = check_structure(q, 24, names, manifest=dict(manifest, crc32=zlib.crc32(bytes(raw))))
    assert not r["valid"] and "used by 3 faces" in r["syntax"][0]


def test_pool_workers_end_quietly_under_the_build_signal_handlers():
    """The build turns SIGTERM into an exception (``handle_signals``); a forked pool worker used
    to inherit that and print a ``Terminated`` traceback when ``Pool.terminate()`` (the end of a
    ``with`` block) reached it.  A worker of ``fork_pool`` takes SIGTERM's default action: it
    ends at once (exit code -15) instead of raising in whatever it was running.

    The pool's worker-handler thread reaps dead workers too: when its ``waitpid`` wins, ``join``
    returns before the shared ``Popen`` has its return code (CI once printed ``None``), so the
    status is read until it is there."""
    import subprocess
    import sys
    code = (
        "import os, signal, time\n"
        "from cyclidic_cad.cli.safety import handle_signals\n"
        "from cyclidic_cad.workers import fork_pool\n"
        "def task():\n"
        "    os.kill(os.getpid(), signal.SIGTERM)  # the worker, in a task\n"
        "    time.sleep(5)\n"
        "with handle_signals():\n"
        "    pool = fork_pool(1)\n"
        "    worker = pool._pool[0]\n"
        "    job = pool.apply_async(task)\n"
        "    worker.join(30)\n"
        "    end = time.monotonic() + 30\n"
        "    while worker.exitcode is None and time.monotonic() < end:\n"
        "        time.sleep(0.01)  # the pool's own reaper thread may hold the status a moment\n"
        "    print(worker.exitcode)\n"
        "    pool.terminate(); pool.join()\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [str(-15)], (r.stdout, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
