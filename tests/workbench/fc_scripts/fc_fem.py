"""FreeCAD FEM analysis of nets (fem.make_fem_analysis): FEM objects, FreeCAD's Gmsh mesh, CalculiX
run headless with femtools.ccxtools, results read from FreeCAD's result object and from CalculiX's
own reaction totals in the .dat file.  Reference values are computed in the test from closed forms."""
import math
import os
import re
import time

import numpy as np

import fc_harness as H


def dat_totals(path):
    """``{set name: (fx, fy, fz)}``: CalculiX's ``TOTALS=ONLY`` reaction lines of a .dat file."""
    text = open(path).read()
    out = {}
    for m in re.finditer(r"total force \(fx,fy,fz\) for set (\S+) and time\s+\S+\s+(\S+)\s+(\S+)\s+(\S+)", text):
        out[m.group(1)] = [float(m.group(k)) for k in (2, 3, 4)]
    return out


def read_inp(path):
    """Nodes ``{id: (3,)}``, 6-node triangles ``[ids]`` and node sets ``{name: [ids]}`` of a deck."""
    nodes, els, sets, mode, cur = {}, [], {}, None, None
    for line in open(path).read().splitlines():
        if line.startswith("**") or not line.strip():
            continue
        if line.startswith("*"):
            lo, mode = line.lower(), None
            if lo.startswith("*node") and "print" not in lo and "file" not in lo:
                mode = "n"
            elif lo.startswith("*element") and "type=s6" in lo.replace(" ", ""):
                mode = "e"
            elif lo.startswith("*nset"):
                mode, cur = "s", line.split("=")[1].strip()
                sets[cur] = []
            continue
        f = [x for x in line.split(",") if x.strip()]
        if mode == "n":
            nodes[int(f[0])] = np.array([float(x) for x in f[1:4]])
        elif mode == "e":
            els.append([int(x) for x in f[1:]])
        elif mode == "s":
            sets[cur] += [int(x) for x in f]
    return nodes, els, sets


def consistent_loads(path, per_area):
    """The test's own consistent nodal loads of a load per area ``per_area(x (3,), n (3,)) -> (3,)``
    on the deck's 6-node triangles (3-point Gauss; ``n`` the unit element normal): returns the
    total and ``{set name: load on its nodes}``."""
    nodes, els, sets = read_inp(path)
    F = {}
    for e in els:
        X = np.array([nodes[i] for i in e])
        for r, s in ((1 / 6, 1 / 6), (2 / 3, 1 / 6), (1 / 6, 2 / 3)):
            t = 1 - r - s
            N = np.array([t * (2 * t - 1), r * (2 * r - 1), s * (2 * s - 1), 4 * t * r, 4 * r * s, 4 * s * t])
            dr = np.array([1 - 4 * t, 4 * r - 1, 0, 4 * (t - r), 4 * s, -4 * s]) @ X
            ds = np.array([1 - 4 * t, 0, 4 * s - 1, -4 * r, 4 * r, 4 * (t - s)]) @ X
            c = np.cross(dr, ds)
            x = N @ X
            q = np.asarray(per_area(x, c / np.linalg.norm(c))) * np.linalg.norm(c) / 6
            for i, n in zip(e, N):
                F[i] = F.get(i, 0) + n * q
    total = sum(F.values())
    return total.tolist(), {k.upper(): sum(F.get(i, 0) for i in set(v)).tolist() for k, v in sets.items()
                            if k.upper() != "NALL"}


def node_at(femmesh, p, tol):
    best, d = None, tol
    for nid, q in femmesh.Nodes.items():
        dq = math.dist((q.x, q.y, q.z), p)
        if dq < d:
            best, d = nid, dq
    return best


def displacement(result, nid):
    i = list(result.NodeNumbers).index(nid)
    v = result.DisplacementVectors[i]
    return [v.x, v.y, v.z]


def result_of(analysis):
    res = [o for o in analysis.Group if o.isDerivedFrom("Fem::FemResultObject")]
    return res[-1]


def solve(fem, tag):
    t0 = time.time()
    info = fem_mod().mesh_analysis(fem)
    t1 = time.time()
    fea = fem_mod().run_analysis(fem, os.path.join(H.workdir(), tag))
    t2 = time.time()
    return fea, info, {"mesh_s": t1 - t0, "solve_s": t2 - t1}


def fem_mod():
    from freecad.cyclidic_wb import fem
    return fem


def main(p):
    import FreeCAD
    from cyclidic_cad import CyclidicInputError
    from freecad.cyclidic_wb import make

    out = {}
    doc = FreeCAD.newDocument("FEM")
    fem = fem_mod()

    # --- Scordelis-Lo roof: R = 25, L = 50, 80 deg arc (crown at +y), t = 0.25, E = 4.32e8, nu = 0,
    # 90 per unit area of self-weight along -y; diaphragms at the curved ends (ux = uy = 0), uz held at
    # the crown's midpoint (zero there by symmetry, not on a diaphragm).  Units: mm and N/mm^2.
    R, L, t = 25.0, 50.0, 0.25
    mesh = make.make_primitive_mesh("Cylinder", NU=4, NV=4, Radius=R, Height=L, UStart=50.0, UEnd=130.0)
    net = make.make_net(mesh)
    doc.recompute()
    qm = net.Proxy.quad_mesh(net)
    V = qm.vertices
    crown = int(np.argmin(np.linalg.norm(V - [0.0, R, L / 2], axis=1)))
    g = 9.80665  # m/s^2, FreeCAD's femtools.constants.gravity()
    rho = 90.0 / (t * g * 1e3)  # t/mm^3: rho * g * t = 90 N/mm^2
    n_before = len(doc.Objects)
    sl = fem.make_fem_analysis(net, thickness=t, material={"E": "4.32e8 MPa", "nu": 0.0, "density": f"{rho!r} t/mm^3"},
                               element_size=float(p.get("h", 3.0)),
                               supports=[{"grid": ["v_min", "v_max"], "fix": ["ux", "uy"]},
                                         {"vertices": [crown], "fix": ["uz"]}],
                               loads=[{"type": "gravity"}])
    out["created"] = len(doc.Objects) - n_before
    out["group"] = sorted(o.TypeId for o in sl["analysis"].Group)
    out["analysis_types"] = list(sl["solver"].getEnumerationsOfProperty("AnalysisType"))
    out["support_refs"] = [[r[1] for r in c.References] for c in sl["supports"]]
    sw = sl["loads"][0]
    sw.Gravity_x, sw.Gravity_y, sw.Gravity_z = 0.0, -1.0, 0.0   # a FEM user's edit: gravity along -y
    doc.recompute()
    fea, info, times = solve(sl, "scordelis_lo")
    res = result_of(sl["analysis"])
    mid = node_at(sl["mesh"].FemMesh, (R * math.cos(math.radians(50)), R * math.sin(math.radians(50)), L / 2), 1e-6)
    dat = os.path.splitext(fea.inp_file_name)[0] + ".dat"
    out["sl"] = {"mesh": info, "times": times, "mid_node": mid, "u_mid": displacement(res, mid) if mid else None,
                 "totals": dat_totals(dat), "area": net.Shape.Area,
                 "loads": consistent_loads(fea.inp_file_name, lambda x, n: (0.0, -90.0, 0.0))}
    # --- the same roof under a uniform pressure (0.01 N/mm^2 = 1e4 Pa along the net's normals)
    n0 = net.Proxy.cyclidic_net(net).corner_normals[:, 0]
    out["net_normal_y_sign"] = float(np.sign(n0[:, 1].mean()))
    pr = fem.make_fem_analysis(net, thickness=t, material={"E": "4.32e8 MPa", "nu": 0.0, "density": 0.0},
                               element_size=6.0, supports=[{"grid": ["v_min", "v_max"], "fix": ["ux", "uy"]},
                                                           {"vertices": [crown], "fix": ["uz"]}],
                               loads=[{"type": "pressure", "value": 1e4}], name="Pressure")
    fea, info, times = solve(pr, "pressure")
    # the radial direction (x, y, 0) is outward; the net's normal is outward when net_normal_y_sign > 0
    radial = lambda x, n: 0.01 * out["net_normal_y_sign"] * np.sign(n[0] * x[0] + n[1] * x[1]) * n  # noqa: E731
    out["pressure"] = {"totals": dat_totals(os.path.splitext(fea.inp_file_name)[0] + ".dat"), "times": times,
                       "loads": consistent_loads(fea.inp_file_name, radial)}

    # --- a torus patch in concrete (the defaults), pinned along both u sides, self-weight
    tm = make.make_primitive_mesh("Torus", NU=4, NV=3, MajorRadius=3000.0, MinorRadius=1000.0, UEnd=90.0,
                                  VStart=0.0, VEnd=120.0)
    tnet = make.make_net(tm)
    doc.recompute()
    tor = fem.make_fem_analysis(tnet, thickness=80.0, element_size=400.0,
                                supports=[{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}], name="Torus")
    fea, info, times = solve(tor, "torus")
    out["torus"] = {"mesh": info, "times": times, "area": tnet.Shape.Area,
                    "totals": dat_totals(os.path.splitext(fea.inp_file_name)[0] + ".dat"),
                    "loads": consistent_loads(fea.inp_file_name, lambda x, n: (0.0, 0.0, -2.5e-9 * 9806.65 * 80.0)),
                    "material": dict(tor["material"].Material), "max_disp": float(max(result_of(tor["analysis"]).DisplacementLengths))}

    # --- refused input: nothing is created
    bad = {"side": dict(supports=[{"grid": ["u_left"], "fix": ["ux"]}]),
           "dof": dict(supports=[{"grid": ["u_min"], "fix": ["uw"]}]),
           "edge": dict(supports=[{"edges": [[0, 7]]}]),
           "not_a_net": None}
    out["refused"] = {}
    for k, kw in bad.items():
        n_before = len(doc.Objects)
        try:
            if kw is None:
                fem.make_fem_analysis(tm)
            else:
                fem.make_fem_analysis(tnet, **kw)
            out["refused"][k] = None
        except CyclidicInputError as exc:
            out["refused"][k] = {"type": type(exc).__name__, "message": str(exc), "created": len(doc.Objects) - n_before}
    return out


H.run(main)
