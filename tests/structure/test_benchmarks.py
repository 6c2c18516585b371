"""Shell benchmarks against published and closed-form values, at three mesh sizes each.

* Scordelis-Lo roof, from the MacNeal-Harder standard set: R. H. MacNeal and R. L. Harder, "A proposed
  standard set of problems to test finite element accuracy", Finite Elements in Analysis and Design 1
  (1985) 3-20.  Cylinder R = 25, L = 50, 80 degree arc, t = 0.25, E = 4.32e8, nu = 0, self-weight 90 per
  unit area, rigid diaphragms at both ends (u_x = u_y = 0 in their planes), free straight edges.
  Reference: vertical displacement at the midpoint of a free edge 0.3024 (their normalising value;
  deep-shell theory gives 0.3086).
* A spherical shell under uniform internal pressure p (membrane theory, exact for the sphere): radial
  displacement w = p R^2 (1 - nu) / (2 E t), membrane stress sigma = p R / (2 t) in every direction.  The
  model is the octant band 0 <= latitude <= 60 deg with symmetry planes x = 0, y = 0, z = 0 (normal
  displacement fixed) and, on its top circle, the membrane force p R / 2 per length of the cap left out
  (a conormal line load).
"""
import numpy as np
import pytest

from cyclidic_cad import primitives
from cyclidic_cad.structure import AnalysisSpec, Gravity, LineLoad, Material, Pressure, Support

from tests.structure.conftest import edges_where, need_ccx, need_gmsh, radial_net

pytestmark = [need_ccx, need_gmsh]

SL_REFERENCE = 0.3024


def _scordelis_lo(net, h):
    from cyclidic_cad.occ.fem_mesh import analyse
    mesh = net.mesh
    tol = 1e-9 * 25
    ends = edges_where(mesh, lambda p: abs(p[2]) < tol) + edges_where(mesh, lambda p: abs(p[2] - 50) < tol)
    v0 = next(i for i, p in enumerate(mesh.vertices) if abs(p[2]) < tol)
    spec = AnalysisSpec(Material(4.32e8, 0.0, 90.0 / (0.25 * 9.81)), thickness=0.25, element_size=h,
                        loads=[Gravity((0.0, -9.81, 0.0))],
                        supports=[Support.fixing(["ux", "uy"], edges=ends), Support.fixing(["uz"], vertices=[v0])])
    res = analyse(net, spec)
    V = mesh.vertices
    mid = next(i for i, p in enumerate(V) if abs(p[2] - 25) < tol and abs(np.arctan2(p[1], p[0]) - np.radians(50)) < 1e-9)
    return res, -res.vertex_displacements[mid, 1]


def test_scordelis_lo_converges_to_the_macneal_harder_value(scordelis_lo_net):
    errors = []
    for h in (6.0, 3.0, 1.5):
        res, w = _scordelis_lo(scordelis_lo_net, h)
        errors.append(abs(w / SL_REFERENCE - 1))
        assert res.imbalance < 1e-6
        # the load is the self-weight of the whole roof: 90 * R * (80 deg) * L
        assert res.load_sum[1] == pytest.approx(-90 * 25 * np.radians(80) * 50, rel=1e-6)
    assert errors[-1] < 0.02, errors
    assert errors[-1] <= errors[0] + 1e-3, errors


def _sphere(h, R=10.0, t=0.1, E=2.1e11, nu=0.3, p=1e5):
    from cyclidic_cad.occ.fem_mesh import analyse
    th = np.radians(60)
    mesh = primitives.sphere(radius=R, nu=3, nv=3, u_range=(0, np.pi / 2), latitude_range=(0, th))
    net = radial_net(mesh)
    tol = 1e-9 * R
    top = edges_where(mesh, lambda q: abs(q[2] - R * np.sin(th)) < tol)
    spec = AnalysisSpec(Material(E, nu, 0.0), thickness=t, element_size=h,
                        loads=[Pressure(p), LineLoad(tuple(top), conormal=p * R / 2)],
                        supports=[Support.fixing(["uz"], edges=edges_where(mesh, lambda q: abs(q[2]) < tol)),
                                  Support.fixing(["uy"], edges=edges_where(mesh, lambda q: abs(q[1]) < tol)),
                                  Support.fixing(["ux"], edges=edges_where(mesh, lambda q: abs(q[0]) < tol))])
    res = analyse(net, spec)
    w = (res.U * res.model.nodes).sum(axis=1) / R
    return res, w / (p * R * R * (1 - nu) / (2 * E * t)), res.von_mises() / (p * R / (2 * t))


def test_sphere_under_pressure_matches_the_membrane_solution():
    worst = []
    for h in (3.0, 1.5, 0.75):
        res, w, s = _sphere(h)
        worst.append(max(abs(w.min() - 1), abs(w.max() - 1)))
        assert res.imbalance < 1e-6
        # pressure on the octant band plus the cap's membrane force: vertical resultant = p * pi R^2 / 4
        # (the band's pressure z-resultant p pi (R^2 - r_top^2) / 4 plus the ring's p R / 2 sin 60 * 2 pi r_top / 4)
    assert worst[-1] < 0.02, worst
    assert worst[-1] < worst[0], worst
    assert abs(s.mean() - 1) < 0.02 and np.abs(s - 1).max() < 0.05
