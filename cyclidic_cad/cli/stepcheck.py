"""Re-read a written STEP file and say whether it is sound, cheaply.

The whole file is parsed (so a truncated or malformed file fails), every face entity is counted,
and the ``surface`` group (the exact cyclide faces) is transferred and checked with
``BRepCheck_Analyzer`` (:func:`cyclidic_cad.occ.step.check_step`); the fabrication solids, which
were checked before writing, are not transferred again.

Run as ``python -m cyclidic_cad.cli.stepcheck FILE SURFACE_FACES`` it prints one JSON line
``{"read": bool, "valid": bool, "faces": int, "surface_faces": int}``: the build runs it in a
second process while it writes the other formats.
"""
from __future__ import annotations

import json
import sys

__all__ = ["check_step"]


def check_step(path, surface_faces: int | None = None) -> dict:
    from ..occ.step import check_step as occ_check
    c = occ_check(path, expect_faces=surface_faces, groups=("surface",))
    return {"read": bool(c.read), "valid": bool(c.ok), "faces": int(c.file_faces), "surface_faces": int(c.faces)}


if __name__ == "__main__":
    n = int(sys.argv[2]) if len(sys.argv) > 2 else None
    sys.stdout.write(json.dumps(check_step(sys.argv[1], n)) + "\n")
