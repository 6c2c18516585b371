"""Re-read a written STEP file and say whether it is sound, cheaply.

The whole file is parsed (so a truncated or malformed file fails), every face entity is counted,
and the ``surface`` group (the exact cyclide faces) is transferred and checked with
``BRepCheck_Analyzer`` (:func:`cyclidic_cad.occ.step.check_step`); the fabrication solids, which
were checked before writing, are not transferred again.

Run as ``python -m cyclidic_cad.cli.stepcheck FILE SURFACE_FACES [NAMES.json]`` it prints one
JSON line ``{"read": bool, "valid": bool, "faces": int, "surface_faces": int, "syntax": [...],
"names_missing": [...], "names_unexpected": [...]}``: the build runs it in a second process while
it writes the other formats.  ``valid`` also needs no message of the reader on the text and, with
``NAMES.json`` (a list), exactly those product names in the file.
"""
from __future__ import annotations

import json
import sys

__all__ = ["check_step"]


def check_step(path, surface_faces: int | None = None, names=None) -> dict:
    """``names``: the product names the file must hold (none missing, none unexpected)."""
    from ..occ.step import check_step as occ_check
    c = occ_check(path, expect_faces=surface_faces, groups=("surface",), expect_names=names)
    return {"read": bool(c.read), "valid": bool(c.ok), "faces": int(c.file_faces), "surface_faces": int(c.faces),
            "syntax": c.syntax[:10], "names_missing": c.names_missing[:10], "names_unexpected": c.names_unexpected[:10]}


if __name__ == "__main__":
    n = int(sys.argv[2]) if len(sys.argv) > 2 and sys.argv[2] != "-" else None
    names = None
    if len(sys.argv) > 3:
        with open(sys.argv[3], encoding="utf-8") as fh:
            names = json.load(fh)
    sys.stdout.write(json.dumps(check_step(sys.argv[1], n, names)) + "\n")
