"""The homogeneous rule the library uses equals the closed-form control net of the design note's
table (computed one face at a time by bench/reference.py)."""
import os
import sys

import numpy as np

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.mobius import invert_net

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
from reference import patch_closed_form  # noqa: E402

from .test_net import fixed_net  # noqa: E402


def test_closed_forms_equal_homogeneous_rule():
    nets = [fixed_net(5), fixed_net(40, crease=False),
            invert_net(CyclidicNet.natural(primitives.torus(nu=5, nv=4, u_range=(0, 1.5), v_range=(0, 1.5))),
                       (5, 1, 0.5), 4.0)]
    worst_p = worst_w = 0.0
    for net in nets:
        ps = net.patches
        for f in range(net.mesh.n_faces):
            P, W = patch_closed_form(net.mesh.quads[f], net.t1[f], net.t2[f])
            D = np.linalg.norm(net.mesh.quads[f, 2] - net.mesh.quads[f, 0])
            worst_p = max(worst_p, np.abs(P - ps.points[f]).max() / D)
            worst_w = max(worst_w, np.abs(W - ps.weights[f]).max())
    assert worst_p < 1e-10 and worst_w < 1e-10
