"""The net object's ``Thickness`` property in FreeCAD: the exact thick solid built with FreeCAD's
own ``Part`` (no OCP), checked on FreeCAD's shapes against the closed forms of tests/occ's
thickening tests (Steiner for torus slabs, prisms for pitched roofs) to the same tolerances, and
against the OCP solid of the same net (cyclidic_cad.occ.thicken) built here."""
import math
import shutil

import numpy as np
import pytest

from cyclidic_cad import Crease, CyclidicNet, QuadMesh, natural_frame

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")

R, r = 3000.0, 1000.0


@pytest.fixture(scope="module")
def th(freecad):
    return freecad.run("fc_thicken.py")


def torus_slab_volume(u0, u1, v0, v1, rho0, rho1):
    """Volume of {((R + p cos v) cos u, (R + p cos v) sin u, p sin v)}: p in [rho0, rho1]."""
    return (u1 - u0) * (0.5 * (rho1 ** 2 - rho0 ** 2) * R * (v1 - v0)
                        + (rho1 ** 3 - rho0 ** 3) / 3.0 * (np.sin(v1) - np.sin(v0)))


def occ_volume(data, t, side):
    """Volume of the OCP solid of the same net (the same mesh, natural frame and creases)."""
    pytest.importorskip("OCP")
    from cyclidic_cad.occ.thicken import thicken
    mesh = QuadMesh(np.array(data["vertices"]), np.array(data["faces"]))
    creases = [Crease([tuple(int(x) for x in e.split("-")) for e in text.split()], math.radians(a))
               for text, a in zip(data["creases"], data["angles"])]
    res = thicken(CyclidicNet(mesh, natural_frame(mesh, 0), creases), t, side)
    assert res.is_valid()
    return res.volume()


def exact_faces(facts):
    """Every face an exact B-spline surface (degree 2 x 2 for the offset patches, 2 x 1 for the
    ruled sides and mitres) or a plane (the mitres' caps)."""
    kinds = [(s["type"], s["udeg"], s["vdeg"]) for s in facts["surfaces"]]
    return all(k in {("BSplineSurface", 2, 2), ("BSplineSurface", 2, 1), ("Plane", -1, -1)} for k in kinds)


@pytest.mark.parametrize("side", ["positive", "negative", "centre"])
def test_torus_patch_slab_is_the_steiner_volume_and_the_ocp_volume(th, side):
    f = th["torus"][side]
    assert f["type"] == "Solid" and f["valid"] and f["closed"] and f["status"] == "", f["status"]
    assert "Invalid" not in f["state"]
    assert f["faces"] == 2 * 20 + 2 * (5 + 4) and exact_faces(f)
    t = 250.0
    d0, d1 = {"positive": (0.0, t), "negative": (-t, 0.0), "centre": (-t / 2, t / 2)}[side]
    s = th["outward"]
    expect = torus_slab_volume(0.0, math.radians(80), math.radians(-20), math.radians(70),
                               *sorted((r + s * d0, r + s * d1)))
    assert abs(f["volume"] - expect) < 1e-9 * expect
    assert f["thick_volume"] == f["volume"]
    assert abs(f["volume"] - occ_volume(th["torus_net"], t, side)) < 1e-9 * expect


def test_saved_document_reopens_with_its_thickness(th):
    f = th["reopened"]
    assert f["t"] == 250.0 and f["side"] == "centre" and f["type"] == "Solid" and f["valid"]
    assert f["volume"] == pytest.approx(f["saved_volume"], rel=1e-12) and "Invalid" not in f["state"]
    assert abs(f["volume"] - th["torus"]["centre"]["volume"]) < 1e-9 * f["volume"]


def test_closed_torus_thickens_to_a_hollow_solid(th):
    f = th["closed"]
    t = 200.0
    expect = 2 * np.pi ** 2 * R * ((r + t / 2) ** 2 - (r - t / 2) ** 2)
    assert f["type"] == "Solid" and f["valid"] and f["shells"] == 2 and f["faces"] == 2 * 80
    assert abs(f["volume"] - expect) < 1e-9 * expect


@pytest.mark.parametrize("name, sign", [("ridge", 1), ("valley", 1), ("valley_boolean", -1)])
def test_creased_roof_is_mitred_to_the_prism_volume(th, name, sign):
    """Slabs t * area plus (minus, where the offsets overlap and are fused) the kite of area
    t^2 tan(beta) along the crease."""
    f = th["roofs"][name]
    beta, t, W, L = math.radians(20), 300.0, 2000.0, 3000.0
    assert f["up"] > 0                                # upward normals: +40 deg is a ridge
    assert f["type"] == "Solid" and f["valid"] and f["status"] == "", f["status"]
    area = 2 * (W / np.cos(beta)) * L
    expect = t * area + sign * L * t * t * np.tan(beta)
    rel = 1e-12 if sign > 0 else 1e-9
    assert abs(f["volume"] - expect) < rel * expect
    assert f["counts"]["mitres"] == 6 and f["counts"]["caps"] == (2 if sign > 0 else 0)
    if sign > 0:
        assert exact_faces(f) and f["faces"] == sum(f["counts"].values())
    side = {"ridge": "positive", "valley": "negative", "valley_boolean": "positive"}[name]
    assert abs(f["volume"] - occ_volume(f["net"], t, side)) < rel * expect


def test_thickness_past_a_focal_point_is_refused_and_nothing_stored(th):
    ref = th["refused"]
    assert ref is not None and ref["face"] == 0 and "face 0" in ref["message"] and "focal point" in ref["message"]
    assert th["kept"]


def test_thickness_typed_into_the_property_keeps_the_surface_and_says_why(th):
    f = th["typed"]
    assert "Invalid" not in f["state"] and f["type"] == "Shell" and f["valid"] and f["faces"] == 20
    assert "Thickness 1500 mm" in f["status"] and "focal point" in f["status"] and "showing the surface" in f["status"]
    assert "Traceback" not in th["_console"]
    assert th["back_to_surface"]["status"] == "" and th["back_to_surface"]["type"] == "Shell"
