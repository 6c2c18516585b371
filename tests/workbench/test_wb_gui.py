"""GUI smoke test under Xvfb: FreeCAD starts, the workbench activates, every command runs once,
the exported STEP exists, and a screenshot of the 3D view shows the model."""
import os
import shutil
import struct
import zlib

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(
    shutil.which("xvfb-run") is None or (shutil.which("freecad") or shutil.which("FreeCAD")) is None
    or shutil.which("freecadcmd") is None,
    reason="needs xvfb-run (Debian xvfb) and FreeCAD's GUI")


def read_png(path):
    """Minimal PNG reader (8-bit RGB/RGBA, non-interlaced) -> (h, w, c) uint8 array."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    assert depth == 8 and ctype in (2, 6) and interlace == 0, hdr
    c = 3 if ctype == 2 else 4
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + w * c)
    out = np.zeros((h, w * c), dtype=np.int32)
    prev = np.zeros(w * c, dtype=np.int32)
    for y in range(h):
        ft, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        cur = np.zeros_like(line)
        if ft == 0:
            cur = line
        elif ft == 2:
            cur = (line + prev) & 255
        else:
            for x in range(w * c):
                a = cur[x - c] if x >= c else 0
                b = prev[x]
                cc = prev[x - c] if x >= c else 0
                if ft == 1:
                    pred = a
                elif ft == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - cc
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else cc)
                cur[x] = (line[x] + pred) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, c).astype(np.uint8)


@pytest.fixture(scope="module")
def smoke(freecad):
    return freecad.run_gui("gui_smoke.py", timeout=600)


def test_workbench_activates_and_every_command_runs(smoke):
    assert not smoke["errors"], smoke["errors"]
    assert smoke["workbench"] == "CyclidicWorkbench"
    expected = {"Cyclidic_" + k for k in ("Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding", "Monge",
                                          "MeshFromFile", "Mobius", "Net", "Crease", "Fair", "Panels", "Beams",
                                          "Members", "ExportStep", "ImportStep", "Thickness", "NetFromFace",
                                          "FemAnalysis")}
    assert set(smoke["ran"]) == expected
    assert smoke["invalid"] == []
    for prefix in ("TorusMesh", "FileMesh", "MobiusMesh", "CyclidicNet", "Panels", "Beams", "Members"):
        assert any(o.startswith(prefix) for o in smoke["objects"]), prefix


def test_saved_gui_document_reopens_with_its_view_providers(smoke):
    vp = smoke["reopened_vp"]
    assert set(vp) == set(smoke["objects"])
    assert all(v.startswith("freecad.cyclidic_wb.gui.viewproviders.ViewProvider") for v in vp.values())
    assert smoke["reopened_invalid"] == []


def test_task_panels_refuse_bad_values_in_the_panel_and_store_good_ones(smoke):
    """Each panel opens in the task view; an invalid value keeps it open with the reason shown
    in it (accept() False, nothing stored), a valid one is stored and closes it."""
    pn = smoke["panels"]
    for name in ("Cyclidic_Crease", "Cyclidic_Thickness", "Cyclidic_NetFromFace", "Cyclidic_FemAnalysis"):
        p = pn[name]
        assert p["opened"] and p["bad_accept"] is False and p["open_after_bad"], (name, p)
        assert p["message"], name
        assert p["good_accept"] is True and not p["open_after_good"], (name, p)
    assert "must not be 0" in pn["Cyclidic_Crease"]["message"] and pn["Cyclidic_Crease"]["after_bad"] == []
    assert "focal point" in pn["Cyclidic_Thickness"]["message"]
    assert pn["Cyclidic_Thickness"]["after_bad"] == [0.0, "positive"]
    assert "target edge length must be >= 0" in pn["Cyclidic_NetFromFace"]["message"]
    assert "shell thickness must be > 0" in pn["Cyclidic_FemAnalysis"]["message"]
    assert pn["Cyclidic_Fair"]["good_accept"] is True and smoke["fair_mode"] == "Angles"
    assert smoke["thick"] == {"type": "Solid", "valid": True, "t": 50.0}
    assert pn["thickness_off"]["good_accept"] is True
    assert smoke["face_nets"] and all(n["valid"] and n["faces"] > 0 and "Invalid" not in n["state"]
                                      for n in smoke["face_nets"])
    assert "Fem::FemAnalysis" in smoke["fem_objects"] and "Fem::FemMeshShapeNetgenObject" not in smoke["fem_objects"]
    # the boundary crease: refused in the panel with the core's reason, cancelled, nothing stored
    b = pn["crease_boundary"]
    assert b["bad_accept"] is False and "boundary" in b["message"] and b["reject"] and not b["open_after_reject"]
    assert "Traceback" not in smoke["_console"]


def test_crease_command_creases_the_picked_edge(smoke):
    assert smoke["crease_measured"] and all(abs(a - 12.0) < 1e-7 for a in smoke["crease_measured"])


def test_crease_edges_are_drawn_red(smoke):
    assert smoke["crease_indices"] and smoke["red_edges"] == sorted(smoke["crease_indices"])


def test_export_command_wrote_step(smoke):
    assert smoke["step_size"] > 1000


def test_refused_crease_stores_nothing_and_import_reads_the_parts(smoke):
    assert smoke["refused_kept"]
    assert smoke["imported_panels"] == 4 * 3 * 2 * 2  # 12 patches x the Panels command's 2 x 2


def test_screenshot_shows_the_model(smoke):
    img = read_png(smoke["screenshot"])[..., :3].astype(int)
    assert img.shape[0] >= 300 and img.shape[1] >= 300
    background = np.array([255, 255, 255])
    drawn = np.abs(img - background).sum(axis=-1) > 60
    frac = drawn.mean()
    assert 0.03 < frac < 0.95, frac
    colours = np.unique(img[drawn].reshape(-1, 3), axis=0)
    assert len(colours) > 20  # shaded surface, not a flat fill
