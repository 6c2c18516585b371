"""Runs the README's FreeCAD examples (```python freecad blocks) inside freecadcmd."""
import os
import re

import fc_harness as H


def main(p):
    import FreeCAD
    text = open(p["readme"], encoding="utf-8").read()
    blocks = re.findall(r"```python freecad\n(.*?)```", text, re.S)
    os.chdir(H.workdir())
    out = {"blocks": len(blocks), "docs": []}
    for code in blocks:
        before = set(FreeCAD.listDocuments())
        exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})
        for name in set(FreeCAD.listDocuments()) - before:
            doc = FreeCAD.getDocument(name)
            shapes = [o for o in doc.Objects if hasattr(o, "Shape") and not o.Shape.isNull()]
            out["docs"].append({"objects": len(doc.Objects),
                                "valid": all(o.Shape.isValid() for o in shapes),
                                "errors": [o.Name for o in doc.Objects if "Invalid" in o.State]})
    out["files"] = sorted(os.listdir(H.workdir()))
    return out


H.run(main)
