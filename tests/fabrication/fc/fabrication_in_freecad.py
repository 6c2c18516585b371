"""Run by freecadcmd: the fabrication geometry in FreeCAD's own Python, a beam and a panel as Part solids."""
import sys
import os
sys.path.insert(0, os.environ["CYCLIDIC_ROOT"])
import numpy as np
from cyclidic_cad import primitives, CyclidicNet, Frame, Crease
from cyclidic_cad.mobius import invert_net
from cyclidic_cad.fabrication import fabricate, FabricationSpec
mesh = primitives.torus(R=3, r=1, nu=5, nv=4, u_range=(0,1.5), v_range=(0.3,1.8))
n = np.random.default_rng(3).normal(size=3)
net = CyclidicNet(mesh, Frame(0,0,n), [Crease([(10+j, 11+j) for j in range(4)], 0.3)])
m = fabricate(invert_net(net, (4,1,2), 5.0), FabricationSpec(counts=3, members=True, nodes="all", joint_gap=0.01, beam_width=0.01, beam_height=0.04, member_height=0.04))
r = m.report()
print("FC numpy", np.__version__, "panels", r.panels, "beams", r.beams, "members", r.members, "planarity", r.worst_panel_planarity, "torsion", r.worst_torsion)
import Part, FreeCAD
# build one beam from its face loops with FreeCAD's Part
b = m.beams
faces = [Part.Face(Part.makePolygon([FreeCAD.Vector(*p) for p in list(loop) + [loop[0]]])) for loop in b.face_loops(0)]
s = Part.Solid(Part.Shell(faces))
ok = s.isValid() and abs(s.Volume / b.data["volume"][0] - 1) < 1e-9
p = m.panels
pf = [Part.Face(Part.makePolygon([FreeCAD.Vector(*q) for q in list(loop) + [loop[0]]])) for loop in p.face_loops(0)]
ps = Part.Solid(Part.Shell(pf))
ok = ok and ps.isValid() and abs(ps.Volume / p.data["volume"][0] - 1) < 1e-9
ok = ok and r.worst_panel_planarity < 1e-9 and r.worst_torsion < 1e-9
print("FABRICATION_IN_FREECAD", "OK" if ok else "FAIL")
