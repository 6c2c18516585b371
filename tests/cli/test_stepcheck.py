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
    assert r == {"read": True, "valid": True, "faces": n, "surface_faces": n}
    assert not check_step(p, n + 1)["valid"]  # a face count that does not match is a failure


def test_truncated_file_fails(tmp_path):
    p, n = written(tmp_path)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    r = check_step(p, n)
    assert not r["valid"]


def test_missing_file_fails(tmp_path):
    assert check_step(os.path.join(tmp_path, "nope.step"), 1) == {"read": False, "valid": False, "faces": 0,
                                                                  "surface_faces": 0}
