"""FreeCAD workbench benchmark: recompute of a torus net with its panel layout (issue 17 item 4).

Target: a 400-patch net (20 x 20 torus) with the default panel layout (2 x 2 panels per patch,
1,600 panel solids) recomputes in <= 0.5 s in ``freecadcmd`` after a real change (a mesh
parameter: the mesh, the net and the panels all recompute).

For 100, 400 and 1,600 patches (10 x 10, 20 x 20, 40 x 40 torus grids) it builds the document
(``make_primitive_mesh("Torus")``, ``make_net``, ``make_panels``) and changes ``MajorRadius``
back and forth, recomputing each time; it prints the best of the recomputes:

* per object (each proxy's ``execute`` timed): mesh, net, panels, and the whole ``recompute``;
* per stage, called directly on the same net: the core's net and patches, the core's
  fabrication model (``fabricate``), ``shapes.net_shell``, the closed solid (as the net object
  makes it, oriented from the mesh, and by ``Part.Solid``, which classifies), the panel solids;
* the ratio of each to the **baseline measured in the same run**: the core (net, patches and
  fabrication model: pure numpy, what no FreeCAD construction can avoid).

``--old DIR``: also run the same measurement on the workbench of another checkout ``DIR`` (e.g.
``git worktree add /tmp/old <commit>``), installed by its own ``workbench/install.py`` into a
private FreeCAD user folder, and print new / old ratios (grids ``--old-sizes``, default 10,20).
``--sizes 10,20`` picks the grids.

Run: ``python bench/bench_workbench.py [--old DIR]`` (needs ``freecadcmd``; prints a table and
merges key "workbench" into bench/results.json).  The machine may be shared: compare the ratios.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FLAG = "CYCLIDIC_BENCH_WB_OUT"


# ---------------------------------------------------------------------------- inside freecadcmd
def _in_freecad(out_path, sizes, repeat):
    import FreeCAD
    from freecad.cyclidic_wb import make, shapes
    from freecad.cyclidic_wb.objects import fabrication as fab
    from freecad.cyclidic_wb.objects import net as netmod
    from freecad.cyclidic_wb.objects.base import net_of

    spent, wrapped = {}, set()

    def timed(cls, key):
        if cls in wrapped:
            return
        wrapped.add(cls)
        orig = cls.execute

        def execute(self, obj):
            t = time.perf_counter()
            try:
                return orig(self, obj)
            finally:
                spent[key] = spent.get(key, 0.0) + time.perf_counter() - t
        cls.execute = execute

    # FreeCAD binds a proxy's execute when the object is made: wrap the classes first
    probe = FreeCAD.newDocument("BenchProbe")
    objs = [make.make_primitive_mesh("Torus", probe, NU=4, NV=4)]
    objs.append(make.make_net(objs[0]))
    objs.append(make.make_panels(objs[1]))
    for obj, key in zip(objs, ("mesh object", "net object", "panels object")):
        timed(type(obj.Proxy), key)
    FreeCAD.closeDocument(probe.Name)
    results = {}
    for n in sizes:
        sys.__stdout__.write(f"bench_workbench: {n} x {n}\n")
        sys.__stdout__.flush()
        doc = FreeCAD.newDocument(f"Bench{n}")
        tor = make.make_primitive_mesh("Torus", doc, NU=n, NV=n, MajorRadius=3000.0, MinorRadius=1000.0)
        net = make.make_net(tor)
        pan = make.make_panels(net)
        doc.recompute()
        best = {}
        for k in range(repeat):
            tor.MajorRadius = 3000.0 + 10.0 * ((k + 1) % 2)   # a real change: mesh, net, panels recompute
            spent.clear()
            t = time.perf_counter()
            doc.recompute()
            spent["recompute"] = time.perf_counter() - t
            for key, v in spent.items():
                best[key] = min(best.get(key, float("inf")), v)
        bad = [o.Label for o in (tor, net, pan) if "Invalid" in o.State or "Error" in o.State]
        # the stages, called directly on the same objects
        stages = {}

        def stage(key, fn):
            r = None
            for _ in range(repeat):
                t = time.perf_counter()
                r = fn()
                stages[key] = min(stages.get(key, float("inf")), time.perf_counter() - t)
            return r

        def core_net():
            c = net.Proxy.cyclidic_net(net)
            c.patches  # noqa: B018 - builds the patches
            return c

        cnet = stage("core net + patches", core_net)
        stage("core fabrication model", lambda: fab.fabrication_model(pan, **pan.Proxy.spec(pan)))
        shell, faces, _ = stage("net_shell", lambda: shapes.net_shell(cnet))
        # as the net object makes it (oriented from the mesh), and by Part.Solid (OCCT classifies)
        stage("closed solid", lambda: netmod.closed_solid(shell, cnet.mesh, faces))
        stage("closed solid (Part.Solid)", lambda: netmod.closed_solid(shell))
        model = fab.fabrication_model(pan, **pan.Proxy.spec(pan))
        build = getattr(fab, "planar_solids", None) or (lambda ps: fab._planar_compound(ps)[1])  # older code
        solids = stage("panel solids", lambda: build(model.panels))
        results[str(n)] = {
            "patches": len(net_of(net).patches), "panels": len(solids), "objects": best, "stages": stages,
            "baseline": stages["core net + patches"] + stages["core fabrication model"],
            # validity of the net's shape, of 50 of the panel object's solids and of 50 built here
            "valid": [net.Shape.isValid(), all(s.isValid() for s in pan.Shape.Solids[::max(1, len(solids) // 50)]),
                      all(s.isValid() for s in solids[::max(1, len(solids) // 50)])],
            "errors": bad}
        FreeCAD.closeDocument(doc.Name)
    with open(out_path, "w") as fh:
        json.dump(results, fh)


# ---------------------------------------------------------------------------- driver
def _run(sizes, repeat, user_home=None):
    exe = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
    if exe is None:
        sys.exit("freecadcmd is not installed")
    with tempfile.TemporaryDirectory(prefix="bench_wb_") as tmp:
        out = os.path.join(tmp, "out.json")
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
        env.update({FLAG: out, "CYCLIDIC_BENCH_WB_SIZES": ",".join(map(str, sizes)),
                    "CYCLIDIC_BENCH_WB_REPEAT": str(repeat)})
        if user_home:
            env["FREECAD_USER_HOME"] = user_home
        proc = subprocess.run([exe, os.path.abspath(__file__)], env=env, capture_output=True, text=True)
        if not os.path.exists(out):
            sys.exit(f"freecadcmd wrote no result (exit {proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
        with open(out) as fh:
            return json.load(fh)


def _old_home(old_dir, tmp):
    """A private FreeCAD user folder with ``old_dir``'s workbench linked in by its installer."""
    home = os.path.join(tmp, "home")
    os.makedirs(home)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["FREECAD_USER_HOME"] = home
    subprocess.run([sys.executable, os.path.join(old_dir, "workbench", "install.py")], env=env, check=True,
                   capture_output=True)
    return home


def main():
    sys.path.insert(0, HERE)
    from _results import record, table

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", help="another checkout to measure side by side (its workbench)")
    ap.add_argument("--sizes", default="10,20,40", help="torus grids n x n (default 10,20,40)")
    ap.add_argument("--old-sizes", default="10,20",
                    help="grids for --old (default 10,20: the old code takes about a minute per 40 x 40 recompute)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    t0 = time.perf_counter()
    new = _run(sizes, a.repeat)
    old = None
    if a.old:
        with tempfile.TemporaryDirectory(prefix="bench_wb_old_") as tmp:
            old = _run([int(x) for x in a.old_sizes.split(",")], a.repeat, _old_home(os.path.abspath(a.old), tmp))
    rows = []
    for n in map(str, sizes):
        r = new[n]
        base = r["baseline"]
        for key, v in list(r["objects"].items()) + list(r["stages"].items()):
            row = [f"{r['patches']} / {r['panels']}", key, f"{v:.3f} s", f"{v / base:.1f}"]
            if old is not None and n in old:
                o = old[n]["objects"].get(key, old[n]["stages"].get(key))
                row += [f"{o:.3f} s" if o is not None else "-", f"{v / o:.3f}" if o else "-"]
            elif old is not None:
                row += ["-", "-"]
            rows.append(row)
        if not all(r["valid"]) or r["errors"]:
            print(f"!! {n} x {n}: valid {r['valid']} errors {r['errors']}")
    header = ["patches / panels", "stage", "time (best)", "/ core"]
    if old is not None:
        header += ["old", "new / old"]
    table(rows, header)
    r400 = new.get("20")
    if r400:
        print(f"\n400-patch recompute: {r400['objects']['recompute']:.3f} s (target <= 0.5 s), "
              f"core baseline {r400['baseline']:.3f} s" +
              (f", old code {old['20']['objects']['recompute']:.3f} s" if old and "20" in old else ""))
    record("workbench", {"new": new, "old": old, "old_dir": a.old, "seconds": time.perf_counter() - t0})


if os.environ.get(FLAG):
    _in_freecad(os.environ[FLAG], [int(s) for s in os.environ["CYCLIDIC_BENCH_WB_SIZES"].split(",")],
                int(os.environ.get("CYCLIDIC_BENCH_WB_REPEAT", "3")))
elif __name__ == "__main__":
    main()
