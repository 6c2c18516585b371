# Run by freecadcmd (FreeCAD's own Python and OCCT); never imported by pytest.
# Reads the STEP files listed in $CYCLIDIC_STEP_FILES (JSON) and writes a JSON report to
# $CYCLIDIC_STEP_REPORT: validity, face count, and degree / rationality / poles of every face.
import json
import os

import Part

report = {}
for path in json.loads(os.environ["CYCLIDIC_STEP_FILES"]):
    shape = Part.Shape()
    shape.read(path)
    faces = []
    for f in shape.Faces:
        s = f.Surface
        entry = {"type": s.__class__.__name__}
        if entry["type"] == "BSplineSurface":
            entry.update(udegree=s.UDegree, vdegree=s.VDegree, rational=bool(s.isURational() or s.isVRational()),
                         poles=[[[p.x, p.y, p.z] for p in row] for row in s.getPoles()],
                         weights=[list(row) for row in s.getWeights()])
        faces.append(entry)
    report[path] = {"valid": bool(shape.isValid()), "null": bool(shape.isNull()), "faces": faces,
                    "solids": len(shape.Solids), "shells": len(shape.Shells)}
with open(os.environ["CYCLIDIC_STEP_REPORT"], "w") as fh:
    json.dump(report, fh)
