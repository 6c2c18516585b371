"""Re-import a STEP file with ``STEPControl_Reader`` and say whether it is a valid shape.

Run as ``python -m cyclidic_cad.cli.stepcheck FILE`` it prints one JSON line
``{"read": bool, "valid": bool, "faces": int}``: the build runs it in a second process while it
writes the other formats.
"""
from __future__ import annotations

import json
import sys

__all__ = ["check_step"]


def check_step(path) -> dict:
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    r = STEPControl_Reader()
    if r.ReadFile(str(path)) != IFSelect_RetDone:
        return {"read": False, "valid": False, "faces": 0}
    r.TransferRoots()
    shape = r.OneShape()
    n = 0
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        n += 1
        ex.Next()
    return {"read": True, "valid": bool(BRepCheck_Analyzer(shape).IsValid()), "faces": n}


if __name__ == "__main__":
    sys.stdout.write(json.dumps(check_step(sys.argv[1])) + "\n")
