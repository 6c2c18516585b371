"""Where FreeCAD found the workbench and the core (an installed wheel, a git clone in Mod/),
and a net built with them: module files, the package.xml FreeCAD read, one recomputed net."""
import os
import sys

import fc_harness as H


def main(p):
    import FreeCAD
    import cyclidic_cad
    import freecad.cyclidic_wb as wb
    from freecad.cyclidic_wb import make

    res = {"wb_file": os.path.realpath(wb.__file__), "core_file": os.path.realpath(cyclidic_cad.__file__),
           "sys_path": list(sys.path)}
    if p.get("package_xml"):
        m = FreeCAD.Metadata(p["package_xml"])
        res["metadata"] = {"name": m.Name, "version": m.Version, "maintainers": m.Maintainer, "urls": m.Urls,
                           "icon": m.Icon,
                           "workbenches": [{"name": w.Name, "classname": w.Classname, "subdirectory": w.Subdirectory,
                                            "icon": w.Icon} for w in m.Content.get("workbench", [])]}
    doc = FreeCAD.newDocument("Packaging")
    mesh = make.make_primitive_mesh("Torus", NU=4, NV=3, UEnd=90.0, VStart=-60.0, VEnd=60.0)
    net = make.make_net(mesh)
    doc.recompute()
    res["net_valid"] = bool(net.Shape.isValid())
    res["net_faces"] = len(net.Shape.Faces)
    res["net_status"] = net.Status
    res["kernels_loaded"] = sorted(m for m in ("OCP", "cadquery", "build123d") if m in sys.modules)
    return res


H.run(main)
