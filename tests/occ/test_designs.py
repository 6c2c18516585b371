"""Every built-in design becomes a valid OCCT shell whose creases have the angles the design
promises, and survives a STEP round trip."""
import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.occ import build_shell, export_step, read_step


@pytest.mark.parametrize("name", designs.names())
def test_design_shell_and_step(name, tmp_path):
    d = designs.build(name)
    sp = d.spec
    net = (CyclidicNet(sp.mesh, sp.frame, sp.creases) if sp.frame is not None
           else CyclidicNet.natural(sp.mesh, sp.creases))
    res = build_shell(net)
    assert res.is_valid()
    assert res.max_edge_deviation() < 1e-12 * net.mesh.scale
    claimed = d.claims.get("crease_angles_rad")
    if claimed is not None:
        measured = {}
        for c in res.crease_edges:
            measured.setdefault(c.polyline, []).append(c.angle)
        assert len(measured) == len(claimed)
        for pid, angles in measured.items():
            assert np.allclose(angles, claimed[pid], rtol=0, atol=1e-9)
    unit = sp.unit if sp.unit in ("m", "mm") else "m"
    back = read_step(export_step(tmp_path / f"{name}.step", res, unit=unit), unit=unit)
    assert len(back.faces()) == len(net.patches)
