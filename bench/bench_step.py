"""STEP export of fabrication models: bytes, seconds and peak memory per solid, before vs after.

The model is the fabrication benchmark's (bench/bench_fabrication.py: a torus net of 100 patches,
10 x 10 panels each, beams on every panel edge, members, nodes); each case takes the same share
of every group (panels : beams : members : nodes = 100 : 200 : 2 : 1) for 1k, 4k and 16k solids.
"before" is the previous writer, still callable as ``export_step(..., _baseline=True)``
(parameter curves on every edge, OCCT's layer pass, the whole text printed into memory and
shortened there); "after" is the default.  Each case runs in its own process so that the peak
resident memory (``VmHWM``) is the export's; "export peak" is that peak minus the resident
memory just before the export (the model's solids and the XCAF document are the same in both).
Also timed: :func:`cyclidic_cad.occ.step.check_step` (transfer of one group) against a full
transfer of the file with ``STEPControl_Reader``.

Run: ``python bench/bench_step.py [--sizes 1000,4000,16000]`` (prints a table, writes
bench/results.json key "step").
"""
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

TOTAL = 30300  # solids of the whole fabrication benchmark model


def _status_mb(key: str) -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def _reset_peak():
    """Give freed heap back to the system (glibc ``malloc_trim``) so that the export's pages
    are counted, then reset VmHWM to the current RSS (Linux >= 4.0: write 5 to clear_refs)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def model_of(n: int):
    from cyclidic_cad import CyclidicNet, primitives
    from cyclidic_cad.fabrication import FabricationModel, FabricationSpec, panel_layout
    from cyclidic_cad.occ import solids as S
    from cyclidic_cad.occ.export import Group, Model
    net = CyclidicNet.natural(primitives.torus(R=30.0, r=10.0, nu=10, nv=10))
    fm = FabricationModel(panel_layout(net, counts=10),
                          FabricationSpec(panel_thickness=0.03, beams="all", beam_height=0.25, beam_width=0.06,
                                          members=True, member_height=0.35, member_width=0.08, nodes="net",
                                          node_radius=0.1))
    f = n / TOTAL
    groups = []
    for k, fn, c in (("panels", S.planar_solids, (0.55, 0.75, 0.9)), ("beams", S.planar_solids, (0.45, 0.45, 0.5)),
                     ("members", S.member_solids, (0.7, 0.35, 0.15)), ("nodes", S.node_solids, (0.2, 0.2, 0.22))):
        shapes = fn(getattr(fm, k))
        m = max(1, int(round(len(shapes) * f)))
        groups.append(Group(k, shapes[:m], color=c, names=list(getattr(fm, k).names)[:m]))
    return Model("bench step", groups)


def one(n: int, variant: str, check: bool) -> dict:
    """Child process: build ``n`` solids, export, measure; returns a dict (printed as JSON)."""
    from cyclidic_cad.occ.step import check_step, export_step
    model = model_of(n)
    solids = sum(len(g.shapes) for g in model.groups)
    out = {"solids": solids, "variant": variant}
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "m.step")
        reset = _reset_peak()
        rss0 = _status_mb("VmRSS")
        t0 = time.perf_counter()
        export_step(path, model, _baseline=(variant == "before"))
        out["seconds"] = time.perf_counter() - t0
        out["bytes"] = os.path.getsize(path)
        out["peak_mb"] = _status_mb("VmHWM")
        out["rss_before_mb"] = rss0
        out["export_peak_mb"] = out["peak_mb"] - rss0 if reset else float("nan")
        if check:
            t0 = time.perf_counter()
            res = check_step(path, groups=("members",))
            out["check_s"] = time.perf_counter() - t0
            out["check_ok"] = bool(res.ok and res.file_faces > 0)
            out["check_faces"] = res.faces
            from OCP.BRepCheck import BRepCheck_Analyzer
            from OCP.IFSelect import IFSelect_RetDone
            from OCP.STEPControl import STEPControl_Reader
            t0 = time.perf_counter()
            r = STEPControl_Reader()
            assert r.ReadFile(path) == IFSelect_RetDone
            r.TransferRoots()
            full_valid = BRepCheck_Analyzer(r.OneShape()).IsValid()
            out["full_transfer_s"] = time.perf_counter() - t0
            out["full_valid"] = bool(full_valid)
    return out


def main(sizes):
    from _results import record, table
    runs = []
    for n in sizes:
        for variant in ("before", "after"):
            check = variant == "after" and n <= 4000
            proc = subprocess.run([sys.executable, os.path.abspath(__file__), "--one", str(n), variant,
                                   "1" if check else "0"], capture_output=True, text=True, cwd=ROOT)
            if proc.returncode != 0:
                raise RuntimeError(proc.stderr[-3000:])
            r = json.loads(proc.stdout.strip().splitlines()[-1])
            runs.append(r)
            print(f"  {variant:6s} {r['solids']:6d} solids: {r['seconds']:.1f} s, {r['bytes'] / 2 ** 20:.1f} MB, "
                  f"export peak {r['export_peak_mb']:.0f} MB", flush=True)
    rows = []
    summary = {}
    for n in sizes:
        b, a = [next(r for r in runs if r["variant"] == v and abs(r["solids"] - n) <= 4) for v in ("before", "after")]
        s = a["solids"]
        for r in (b, a):
            rows.append([f"{r['solids']}", r["variant"], f"{r['seconds']:.1f} s", f"{r['seconds'] / s * 1e3:.2f} ms",
                         f"{r['bytes'] / 2 ** 20:.1f} MB", f"{r['bytes'] / s / 1024:.1f} kB",
                         f"{r['export_peak_mb']:.0f} MB", f"{r['export_peak_mb'] / s * 1024:.0f} kB"])
        rows.append(["", "after/before", f"{a['seconds'] / b['seconds']:.2f}", "", f"{a['bytes'] / b['bytes']:.2f}", "",
                     f"{a['export_peak_mb'] / b['export_peak_mb']:.2f}", ""])
        summary[str(n)] = {"before": b, "after": a, "time_ratio": a["seconds"] / b["seconds"],
                           "bytes_ratio": a["bytes"] / b["bytes"],
                           "export_peak_ratio": a["export_peak_mb"] / b["export_peak_mb"]}
    table(rows, ["solids", "writer", "time", "per solid", "size", "per solid", "export peak", "per solid"])
    for r in runs:
        if "check_s" in r:
            print(f"check_step on {r['solids']} solids ('members' group, {r['check_faces']} faces): "
                  f"{r['check_s']:.2f} s, ok {r['check_ok']}; full transfer + BRepCheck {r['full_transfer_s']:.2f} s, "
                  f"valid {r['full_valid']}")
    record("step", {"sizes": list(sizes), "cases": summary,
                    "note": "before = export_step(_baseline=True); export peak = VmHWM - RSS before export"})


if __name__ == "__main__":
    if "--one" in sys.argv:
        i = sys.argv.index("--one")
        print(json.dumps(one(int(sys.argv[i + 1]), sys.argv[i + 2], sys.argv[i + 3] == "1")))
    else:
        sizes = (1000, 4000, 16000)
        if "--sizes" in sys.argv:
            sizes = tuple(int(x) for x in sys.argv[sys.argv.index("--sizes") + 1].split(","))
        main(sizes)
