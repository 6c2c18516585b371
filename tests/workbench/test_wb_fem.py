"""FreeCAD's own FEM analysis of a net (fem.make_fem_analysis): FEM objects, FreeCAD's Gmsh mesh,
CalculiX run headless through femtools.ccxtools.  Checked against closed forms and a published
benchmark:

* equilibrium: CalculiX's reaction totals (the .dat lines FreeCAD asks for) plus the load that
  sits directly on the supported nodes (computed here from the deck's mesh with the 6-node
  triangle's shape functions; CalculiX's RF leaves it out) balance the self-weight
  density * g * thickness * area (area of the Part shape, and of a cylinder / torus in closed form);
* Scordelis-Lo roof (MacNeal & Harder 1985): R = 25, L = 50, 80 deg arc, t = 0.25, E = 4.32e8,
  nu = 0, 90 per unit area, rigid diaphragms at the curved ends: vertical deflection at the middle
  of a free edge 0.3024;
* a uniform pressure p on the cylinder roof: resultant p * L * 2 R cos(50 deg) along the normal side.
"""
import math
import shutil

import pytest

pytestmark = [
    pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                       reason="freecadcmd is not installed"),
    pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX (ccx) is not installed"),
    pytest.mark.skipif(shutil.which("gmsh") is None,
                       reason="the gmsh binary is not installed: FreeCAD 0.20's FEM meshes shells only with it "
                              "(apt-get install gmsh)"),
]

R, L, T = 25.0, 50.0, 0.25
SL_REFERENCE = 0.3024
G = 9.80665


@pytest.fixture(scope="module")
def fem(freecad):
    return freecad.run("fc_fem.py", timeout=300, h=3.0)


def test_analysis_objects_are_made_for_the_ccxtools_solver(fem):
    group = fem["group"]
    for t in ("Fem::FemMeshObjectPython", "Fem::FemSolverObjectPython", "App::MaterialObjectPython",
              "Fem::ConstraintPython", "Fem::FeaturePython"):
        assert t in group, group
    assert group.count("Fem::ConstraintDisplacement") == 2
    assert "buckling" in fem["analysis_types"] and "static" in fem["analysis_types"]
    # v_min / v_max of a 4 x 4 grid: 2 x 4 shape edges, one per mesh edge; the crown vertex
    (ends,), (crown,) = fem["support_refs"]
    assert len(ends) == 8 and len(set(ends)) == 8 and all(e.startswith("Edge") for e in ends)
    assert len(crown) == 1 and crown[0].startswith("Vertex")


def test_scordelis_lo_self_weight_is_in_equilibrium(fem):
    sl = fem["sl"]
    closed = 90.0 * R * math.radians(80.0) * L
    assert sl["area"] == pytest.approx(R * math.radians(80.0) * L, rel=1e-9)
    total, on_supports = sl["loads"]
    assert total[1] == pytest.approx(-closed, rel=2e-4)     # the mesh carries the whole roof's weight
    rf = [sum(v[k] for v in sl["totals"].values()) for k in range(3)]
    sup = [sum(v[k] for v in on_supports.values()) for k in range(3)]
    # reactions + load applied at supported nodes = - (closed-form weight); g is written as 9806 mm/s^2
    assert rf[1] - sup[1] == pytest.approx(closed, rel=3e-4), (rf, sup)
    assert abs(rf[0]) < 1e-6 * closed and abs(rf[2]) < 1e-6 * closed
    assert abs(sup[1]) > 1e-3 * closed   # the part CalculiX's RF totals do not contain is real


def test_scordelis_lo_matches_the_macneal_harder_value(fem):
    sl = fem["sl"]
    assert sl["mid_node"] is not None, "no mesh node at the middle of the free edge"
    w = -sl["u_mid"][1]
    assert abs(w / SL_REFERENCE - 1) < 0.03, w
    assert sl["times"]["mesh_s"] + sl["times"]["solve_s"] < 60


def test_pressure_resultant_along_the_nets_normals(fem):
    p = 0.01   # N/mm^2 (1e4 Pa)
    closed = p * L * 2 * R * math.cos(math.radians(50.0)) * fem["net_normal_y_sign"]
    total, on_supports = fem["pressure"]["loads"]
    assert total[1] == pytest.approx(closed, rel=1e-4)
    rf = sum(v[1] for v in fem["pressure"]["totals"].values())
    sup = sum(v[1] for v in on_supports.values())
    # CalculiX puts a shell's pressure on a face of its expanded element, t/2 off the mid-surface:
    # the resultant differs by up to t/(2R) = 0.5 % here
    assert rf - sup == pytest.approx(-closed, rel=T / R), (rf, sup, closed)


def test_torus_patch_in_concrete_is_in_equilibrium(fem):
    tor = fem["torus"]
    assert tor["material"]["Density"].startswith("2500") and tor["material"]["PoissonRatio"] == "0.2"
    # the torus patch, u over 90 deg, v over 120 deg: area = R r du (dv + ... ) in closed form
    Rm, r = 3000.0, 1000.0
    area = r * math.radians(90.0) * (Rm * math.radians(120.0) + r * (math.sin(math.radians(120.0)) - 0.0))
    assert tor["area"] == pytest.approx(area, rel=1e-6)
    weight = 2500e-12 * G * 1e3 * 80.0 * area     # t/mm^3 * mm/s^2 * mm * mm^2 = N
    total, on_supports = tor["loads"]
    assert total[2] == pytest.approx(-weight, rel=2e-4)
    rf = sum(v[2] for v in tor["totals"].values())
    sup = sum(v[2] for v in on_supports.values())
    assert rf - sup == pytest.approx(weight, rel=3e-4)
    assert tor["max_disp"] > 0


@pytest.mark.parametrize("name, words", [("side", ["supports[0].grid[0]", "u_left", "u_min"]),
                                         ("dof", ["supports[0].fix[0]", "uw"]),
                                         ("edge", ["supports[0].edges[0]", "[0, 7]"]),
                                         ("not_a_net", ["TorusMesh", "not a cyclidic net"])])
def test_bad_input_is_refused_before_anything_is_made(fem, name, words):
    r = fem["refused"][name]
    assert r is not None, f"{name} was accepted"
    assert r["type"] == "StructureInputError" and r["created"] == 0
    for w in words:
        assert w in r["message"], r["message"]
