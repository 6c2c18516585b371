import shutil

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, Frame, primitives

try:
    import gmsh  # noqa: F401
    HAVE_GMSH = True
except Exception:  # pragma: no cover
    HAVE_GMSH = False

HAVE_CCX = shutil.which("ccx") is not None
need_ccx = pytest.mark.skipif(not HAVE_CCX, reason="CalculiX (ccx) is not installed: apt-get install calculix-ccx")
need_gmsh = pytest.mark.skipif(not HAVE_GMSH, reason="gmsh is not installed: pip install gmsh")


def edges_where(mesh, cond):
    """Net edges both of whose vertices satisfy ``cond(point)``, as vertex pairs."""
    V = mesh.vertices
    return [tuple(int(i) for i in e) for e in mesh.edges if cond(V[e[0]]) and cond(V[e[1]])]


def radial_net(mesh, centre=(0.0, 0.0, 0.0), axis_only=False):
    """The net of a revolution grid with the exact surface normal (radial from the axis, or from
    ``centre`` for a sphere) at corner 0 of face 0."""
    v = int(mesh.faces[0, 0])
    x = mesh.vertices[v] - np.asarray(centre)
    if axis_only:
        x = x * [1.0, 1.0, 0.0]
    return CyclidicNet(mesh, Frame(0, v, x / np.linalg.norm(x)))


@pytest.fixture(scope="session")
def scordelis_lo_net():
    """The Scordelis-Lo roof (MacNeal & Harder 1985): a cylinder of radius 25, length 50, 80 degree arc
    (crown at +y), axis along z; whole roof."""
    mesh = primitives.cylinder(radius=25.0, height=50.0, nu=4, nv=4, u_range=(np.radians(50), np.radians(130)))
    return radial_net(mesh, axis_only=True)
