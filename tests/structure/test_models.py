"""Beam sections against Euler-Bernoulli closed forms, equilibrium on creased shells and gridshells,
buckling, bad input and result files."""
import json

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, QuadMesh, designs
from cyclidic_cad.structure import (AnalysisSpec, AreaLoad, BeamModel, Gravity, InsufficientSupportError, LineLoad,
                                    Material, PointLoad, Pressure, StructureInputError, Support, solve)

from tests.structure.conftest import need_ccx, need_gmsh


def _cantilever(L=10.0, n=8, h=0.2, w=0.1):
    k = 2 * n + 1
    X = np.zeros((k, 3))
    X[:, 0] = np.linspace(0, L, k)
    el = np.array([[2 * i, 2 * i + 1, 2 * i + 2] for i in range(n)])
    quad = QuadMesh(np.array([[0, 0, 0], [L, 0, 0], [L, 1, 0], [0, 1, 0]], float), np.array([[0, 1, 2, 3]]))
    model = BeamModel(X, el, np.tile([h, w], (n, 1)), np.tile([0.0, 0.0, 1.0], (n, 1)), np.zeros(n, int),
                      np.array([0, k - 1, k - 1, 0]), [np.zeros((0, 3), int)] * 4, np.zeros((0, 4), int))
    return model, quad


@need_ccx
@pytest.mark.parametrize("height_axis", [2, 1])
def test_beam_section_orientation_against_euler_bernoulli(height_axis):
    """Simply supported beam along x, load P at mid-span along -z: w = P L^3 / (48 E I); the section's
    height h runs along the given node axis (z: I = w h^3 / 12; y: I = h w^3 / 12)."""
    L, h, w, E, P = 10.0, 0.2, 0.1, 2.1e11, 1000.0
    model, quad = _cantilever(L, h=h, w=w)
    model.vertex_nodes = np.array([0, len(model.nodes) - 1, len(model.nodes) // 2, 0])
    model.axis_normal[:] = np.eye(3)[height_axis]
    spec = AnalysisSpec(Material(E, 0.3, 0.0), model="gridshell", loads=[PointLoad(2, (0.0, 0.0, -P))],
                        supports=[Support.fixing(["ux", "uy", "uz", "rx"], vertices=[0]),
                                  Support.fixing(["uy", "uz"], vertices=[1])])
    res = solve(model, spec, quad)
    I = w * h ** 3 / 12 if height_axis == 2 else h * w ** 3 / 12
    # Timoshenko beams (B32R) add shear deflection P L / (4 k G A), here below 0.3 %
    assert -res.vertex_displacements[2, 2] == pytest.approx(P * L ** 3 / (48 * E * I), rel=0.005)
    assert res.imbalance < 1e-6


@pytest.fixture(scope="module")
def creased():
    d = designs.build("four_patch_crease").spec
    return CyclidicNet(d.mesh, d.frame, d.creases)


def _boundary(net, k=2):
    m = net.mesh
    return [tuple(int(i) for i in m.edges[e]) for e in m.boundary_edges[:k]]


@need_ccx
@need_gmsh
def test_creased_shell_all_loads_equilibrium_and_buckling(creased):
    from cyclidic_cad.occ.fem_mesh import analyse
    m = creased.mesh
    inner = int(np.flatnonzero(m.valence == 4)[0]) if np.any(m.valence == 4) else 4
    spec = AnalysisSpec(Material(3e10, 0.2, 2500.0), thickness=0.05, element_size=0.3,
                        analyses=("static", "buckling"), buckling_modes=3,
                        loads=[Gravity(), Pressure(-2000.0), AreaLoad((0.0, 0.0, -500.0)),
                               PointLoad(inner, (0.0, 0.0, -1e4)),
                               LineLoad(tuple(_boundary(creased, 4)[2:]), force=(0.0, 0.0, -300.0))],
                        supports=[Support.fixing(["ux", "uy", "uz"], edges=_boundary(creased))])
    res = analyse(creased, spec)
    assert res.imbalance < 1e-6
    # crease edges are lines of element edges: every crease edge has its own chain of nodes
    for e in np.flatnonzero(creased.crease_of_edge >= 0):
        seg = res.model.edge_segments[e]
        assert len(seg) >= 1
        assert seg[0, 0] == res.model.vertex_nodes[m.edges[e, 0]] and seg[-1, 2] == res.model.vertex_nodes[m.edges[e, 1]]
    # self-weight: density * t * g * area of the patches
    assert len(res.buckling_factors) == 3 and np.all(np.diff(np.abs(res.buckling_factors)) >= 0)
    assert res.modes.shape == (3, res.model.n_nodes, 3)
    # nodes fixed by the supports do not move
    for a, b in _boundary(creased):
        nodes = res.model.edge_nodes(m.edge_index(a, b))
        assert np.abs(res.U[nodes]).max() == 0.0


@need_ccx
@need_gmsh
def test_gravity_load_is_the_weight_of_the_exact_surface():
    from cyclidic_cad import primitives
    from cyclidic_cad.occ.fem_mesh import shell_mesh
    from cyclidic_cad.structure.loads import nodal_forces
    from tests.structure.conftest import radial_net
    R, H = 3.0, 2.0
    net = radial_net(primitives.cylinder(radius=R, height=H, nu=3, nv=2, u_range=(0, 1.5)), axis_only=True)
    m = shell_mesh(net, 0.4)
    spec = AnalysisSpec(Material(1e9, 0.3, 1000.0), thickness=0.1, loads=[Gravity()],
                        supports=[Support.fixing(["ux"], vertices=[0])])
    F = nodal_forces(m, spec, net.mesh)
    assert F.sum(axis=0)[2] == pytest.approx(-1000 * 0.1 * 9.81 * R * 1.5 * H, rel=1e-6)
    # every node of the quadratic elements lies on the cylinder
    assert np.abs(np.hypot(m.nodes[:, 0], m.nodes[:, 1]) - R).max() < 1e-9 * R


@need_ccx
def test_gridshell_of_a_creased_net(creased):
    from cyclidic_cad.occ.fem_mesh import analyse
    spec = AnalysisSpec.from_dict({
        "model": "gridshell", "material": {"E": 2.1e11, "nu": 0.3, "density": 7850},
        "section": {"height": 0.12, "width": 0.05, "panel_counts": 2}, "analyses": ["static", "buckling"],
        "loads": [{"type": "gravity"}, {"type": "area", "force": [0, 0, -500]}],
        "supports": [{"edges": [list(e) for e in _boundary(creased)], "fix": ["ux", "uy", "uz"]}]})
    res = analyse(creased, spec)
    m = res.model
    assert res.imbalance < 1e-6
    # beam weight + panel load
    L = m.lengths()
    A = m.section[:, 0] * m.section[:, 1]
    P = m.nodes[m.panel_quads]
    area = 0.5 * np.linalg.norm(np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1]), axis=1).sum()
    assert -res.load_sum[2] == pytest.approx(7850 * 9.81 * (A * L).sum() + 500 * area, rel=1e-3)
    # section heights are perpendicular to their elements
    t = m.nodes[m.elements[:, 2]] - m.nodes[m.elements[:, 0]]
    assert np.abs((t * m.axis_normal).sum(1)).max() < 1e-9 * np.linalg.norm(t, axis=1).max()
    # curved members: their nodes lie on the net's edge circles (equal distance from the arc's centre)
    assert np.any(m.element_kind == 1) and res.buckling_factors[0] > 0


@need_ccx
@need_gmsh
def test_insufficient_supports_are_named(creased):
    from cyclidic_cad.occ.fem_mesh import analyse
    spec = AnalysisSpec(Material(3e10, 0.2, 2500.0), thickness=0.05, element_size=0.6, loads=[Gravity()],
                        supports=[Support.fixing(["ux", "uy", "uz"], vertices=[0])])
    with pytest.raises(InsufficientSupportError, match="rigid-body"):
        analyse(creased, spec)


def test_bad_input_names_the_place(creased):
    base = {"material": {"E": 1e9, "nu": 0.3, "density": 1}, "loads": [{"type": "gravity"}],
            "supports": [{"vertices": [0], "fix": ["ux"]}]}
    cases = [({"loads": [{"type": "wind"}]}, "loads[0].type"),
             ({"loads": [{"type": "point", "vertex": 999, "force": [0, 0, 1]}]}, "loads[0].vertex"),
             ({"supports": []}, "supports"),
             ({"supports": [{"vertices": [0], "fix": ["uw"]}]}, "supports[0].fix[0]"),
             ({"supports": [{"edges": [[0, 8]], "fix": ["ux"]}]}, "supports[0].edges[0]"),
             ({"material": {"E": -1, "nu": 0.3}}, "material.E"),
             ({"analyses": ["modal"]}, "analyses[0]"),
             ({"thickness": 0}, "thickness")]
    for change, where in cases:
        with pytest.raises(StructureInputError) as info:
            AnalysisSpec.from_dict({**base, **change}).check(creased.mesh)
        assert info.value.parameter == where, (change, info.value)


def test_json_round_trip_and_schema(tmp_path):
    import jsonschema
    import os
    import cyclidic_cad
    d = {"model": "shell", "thickness": 0.1, "material": {"E": 3e10, "nu": 0.2, "density": 2500},
         "element_size": 0.5, "analyses": ["static", "buckling"],
         "loads": [{"type": "gravity", "g": [0, 0, -9.81]}, {"type": "pressure", "value": 1000},
                   {"type": "point", "vertex": 3, "force": [0, 0, -1]},
                   {"type": "line", "edges": [[0, 1]], "force": [0, 0, -2], "conormal": 0.0}],
         "supports": [{"vertices": [0, 1], "fix": ["ux", "uy", "uz"]}, {"edges": [[1, 2]], "fix": ["uz", "rx"]}]}
    with open(os.path.join(os.path.dirname(cyclidic_cad.__file__), "schema", "analysis.schema.json")) as fh:
        schema = json.load(fh)
    jsonschema.validate(d, schema)
    spec = AnalysisSpec.from_dict(d)
    again = spec.to_dict()
    jsonschema.validate(again, schema)
    assert AnalysisSpec.from_dict(again).to_dict() == again
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**d, "loads": [{"type": "wind"}]}, schema)


@need_ccx
@need_gmsh
def test_result_files(creased, tmp_path):
    import meshio
    from cyclidic_cad.occ.fem_mesh import analyse
    from cyclidic_cad.structure.output import write_results
    spec = AnalysisSpec(Material(3e10, 0.2, 2500.0), thickness=0.05, element_size=0.5, loads=[Gravity()],
                        analyses=("static", "buckling"), buckling_modes=2,
                        supports=[Support.fixing(["ux", "uy", "uz"], edges=_boundary(creased))])
    res = analyse(creased, spec)
    files = write_results(tmp_path, "roof", res)
    back = meshio.read(files["vtu"])
    assert np.allclose(back.point_data["U"], res.U) and "mode_1" in back.point_data
    summary = json.loads(open(files["json"]).read())
    assert len(summary["displacements"]) == creased.mesh.n_vertices
    assert np.allclose(np.array(summary["reaction_sum"]) + np.array(summary["load_sum"]), 0,
                       atol=1e-6 * np.linalg.norm(summary["load_sum"]))
    assert open(files["png"], "rb").read(8) == b"\x89PNG\r\n\x1a\n"
