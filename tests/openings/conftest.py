"""Shared builds of the openings tests (each takes seconds: built once per session)."""
import pytest


@pytest.fixture(scope="session")
def dome_sphere():
    """The cube-sphere dome opened at its four valence-3 vertices, with spherical caps."""
    from cyclidic_cad.openings import build_openings
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    r = build_openings(cube_sphere_dome(4), caps="sphere")
    assert r.converged, r.message
    return r


@pytest.fixture(scope="session")
def dome_open():
    """The same dome with the caps only fitted (no cap rows in the optimisation)."""
    from cyclidic_cad.openings import build_openings
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    r = build_openings(cube_sphere_dome(4))
    assert r.converged, r.message
    return r
