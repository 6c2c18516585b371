import numpy as np
import pytest

from cyclidic_cad import primitives

from .geometry import torus_distance


@pytest.mark.parametrize("mesh", [
    primitives.torus(R=3, r=1, nu=13, nv=9),
    primitives.torus(R=2, r=1.5, nu=5, nv=4, u_range=(0, 1), v_range=(-1, 2)),
    primitives.sphere(radius=2, nu=10, nv=5),
    primitives.cylinder(radius=1.5, height=3, nu=9, nv=3),
    primitives.cone(r0=2, r1=0.5, height=2, nu=8, nv=4),
    primitives.revolution([[1, 0], [1.5, 0.4], [1.7, 1.0], [1.2, 1.9]], np.linspace(0, 2, 7)),
    primitives.moulding([[0, 0], [0.5, 1], [0.7, 2], [0.4, 3]], radii=[2, 3, 4, 5, 3], angles=[0.2] * 5),
    primitives.monge([[0, 0], [0.5, 1], [0.7, 2]], lines=[((1.0, 0.0), (0.3, 1.0)), ((1.5, 0.2), (-0.2, 1.0)),
                                                         ((2.0, 0.0), (0.0, 1.0))], angles=[0.3, 0.25, 0.2]),
    primitives.reflection_sweep(np.random.default_rng(1).normal(size=(5, 3)),
                                [(np.random.default_rng(k).normal(size=3), np.random.default_rng(k + 9).normal(size=3))
                                 for k in range(4)]),
], ids=["torus", "torus-part", "sphere", "cylinder", "cone", "revolution", "moulding", "monge", "sweep"])
def test_every_face_is_circular(mesh):
    assert mesh.circularity_residuals().max() < 1e-12
    mesh.validate(circular=True)


def test_points_lie_on_their_surfaces():
    t = primitives.torus(R=3, r=1, nu=11, nv=7)
    assert torus_distance(t.vertices, 3, 1).max() < 1e-14
    s = primitives.sphere(radius=2, nu=9, nv=4)
    assert np.abs(np.linalg.norm(s.vertices, axis=1) - 2).max() < 1e-14
    c = primitives.cylinder(radius=1.5, height=3, nu=9, nv=3)
    assert np.abs(np.hypot(c.vertices[:, 0], c.vertices[:, 1]) - 1.5).max() < 1e-14
    k = primitives.cone(r0=2, r1=0.5, height=2, nu=8, nv=4)
    rho = np.hypot(k.vertices[:, 0], k.vertices[:, 1])
    assert np.abs(rho - (2 - 1.5 * k.vertices[:, 2] / 2)).max() < 1e-14


def test_moulding_with_constant_radius_is_a_surface_of_revolution():
    prof = np.array([[0.0, 0.0], [0.5, 1.0], [0.7, 2.0]])
    m = primitives.moulding(prof, radii=3.0, angles=[0.3] * 4)
    # every profile point keeps its distance to the vertical line x = 3 (y = 0)
    d = np.hypot(m.vertices[:, 0] - 3.0, m.vertices[:, 1]).reshape(5, 3)
    assert np.abs(d - d[0]).max() < 1e-14


def test_full_turn_closes_the_grid():
    assert primitives.torus(nu=8, nv=6).grid.closed_u and primitives.torus(nu=8, nv=6).grid.closed_v
    assert primitives.sphere(nu=8, nv=4).grid.closed_u
    assert not primitives.torus(nu=8, nv=6, u_range=(0, 3)).grid.closed_u
