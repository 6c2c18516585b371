"""The build's STEP check: a sound file passes, a truncated or mangled one fails."""
import os

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.cli.stepcheck import check_step
from cyclidic_cad.occ import build_shell, export_step


def written(tmp_path):
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 2), v_range=(0, 2)))
    p = tmp_path / "t.step"
    export_step(p, build_shell(net))
    return p, len(net.patches)


def test_sound_file_passes(tmp_path):
    p, n = written(tmp_path)
    r = check_step(p, n)
    assert r == {"read": True, "valid": True, "faces": n, "surface_faces": n, "syntax": [], "names_missing": [],
                 "names_unexpected": []}
    assert not check_step(p, n + 1)["valid"]  # a face count that does not match is a failure


def test_truncated_file_fails(tmp_path):
    p, n = written(tmp_path)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    r = check_step(p, n)
    assert not r["valid"]


def test_missing_file_fails(tmp_path):
    r = check_step(os.path.join(tmp_path, "nope.step"), 1)
    assert (r["read"], r["valid"], r["faces"], r["surface_faces"]) == (False, False, 0, 0)


def test_a_syntax_message_or_a_mangled_name_fails(tmp_path):
    """Geometry intact, but OCCT's reader reports the text (a broken string) or a product name
    differs from the expected ones: not valid."""
    p, n = written(tmp_path)
    assert check_step(p, n, names=["cyclidic net", "surface"])["valid"]
    r = check_step(p, n, names=["cyclidic net", "surface", "creases"])
    assert not r["valid"] and r["names_missing"] == ["creases"]
    text = p.read_text(encoding="utf-8")
    assert "PRODUCT('cyclidic net'" in text
    p.write_text(text.replace("PRODUCT('cyclidic net'", "PRODUCT('cyclidic'',net'", 1), encoding="utf-8")
    r = check_step(p, n, names=["cyclidic net", "surface"])
    assert not r["valid"] and r["syntax"] and any("syntax" in m.lower() for m in r["syntax"])
