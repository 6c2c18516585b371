"""Value objects (issue 14 item 5): read-only attributes and arrays, input copied on construction,
queries that set nothing, exact value equality with a consistent hash, pickling.

The truth each object is held to is a fresh construction from the same inputs: whatever a caller
tries on one object (writes, queries, edits of the arrays it was built from), it stays equal to
an object built anew, and its derived geometry stays that of the new one."""
import dataclasses
import os
import pickle
import shutil
import subprocess

import numpy as np
import pytest

from cyclidic_cad import Crease, CyclidicNet, Frame, NurbsSurface, PatchSet, QuadMesh, Tolerance, primitives
from cyclidic_cad.fabrication import PanelLayout, panel_layout
from cyclidic_cad.frames import Transport
from cyclidic_cad.values import memo

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RIDGE = [(18 + j, 19 + j) for j in range(5)]


def torus_mesh(R=3.0):
    return primitives.torus(R=R, r=1, nu=6, nv=5, u_range=(0, 1.2), v_range=(0.2, 1.5))


def make_net(R=3.0, normal=(0.3, 0.2, 1.0), angle=17.0, tol=Tolerance()):
    return CyclidicNet(torus_mesh(R), Frame(face=0, vertex=0, normal=normal), creases=[Crease.degrees(RIDGE, angle)],
                       tol=tol)


def make_mesh():
    return torus_mesh()


def make_patches():
    return make_net().patches


def make_nurbs():
    return make_net().patches.nurbs(3)


def make_layout():
    return panel_layout(make_net(), counts=(2, 3))


def make_transport():
    return make_net().transport


def make_frame():
    return Frame(face=2, vertex=int(make_mesh().faces[2, 1]), normal=(0.0, 0.3, 1.0), tangent=(1.0, 0.0, 0.0))


def make_crease():
    return Crease.degrees(RIDGE, 17.0)


MAKERS = {"mesh": make_mesh, "net": make_net, "patches": make_patches, "nurbs": make_nurbs, "layout": make_layout,
          "transport": make_transport, "frame": make_frame, "crease": make_crease}
VALUES = ["mesh", "net", "patches", "nurbs", "layout", "frame", "crease"]      # value equality (not transport)


# the queries of every class (properties and memoised values are found by name; these are the methods)
def _queries(obj):
    if isinstance(obj, QuadMesh):
        return [obj.circumcircles, obj.circularity_residuals, obj.planarity_residuals, obj.edge_lengths, obj.validate,
                lambda: obj.edge_index(*obj.edges[0]), lambda: hash(obj), lambda: repr(obj)]
    if isinstance(obj, CyclidicNet):
        return [obj.edge_tangents, obj.arc_angles, obj.normal_jumps, lambda: obj.normal_jumps(5), lambda: hash(obj),
                lambda: repr(obj)]
    if isinstance(obj, PatchSet):
        t = np.linspace(0, 1, 4)
        return [obj.check, lambda: obj.nurbs(0), lambda: obj.evaluate(t, t, derivatives=2), lambda: obj.normals(t, t),
                obj.edge_weights, obj.edge_homogeneous, lambda: obj.shared_edge_ratio([0], [1], [5], [3]),
                lambda: obj.side_samples([0, 1], [0, 2], np.tile(t, (2, 1))), lambda: hash(obj)]
    if isinstance(obj, NurbsSurface):
        return [obj.homogeneous, lambda: obj.point_at([0.1, 0.9], [0.5, 0.2]), lambda: hash(obj), lambda: repr(obj)]
    if isinstance(obj, PanelLayout):
        return [obj.torsion, lambda: obj.offset_points(0.05), lambda: obj.offset_mesh(0.05),
                lambda: obj.offset_flips(0.05), obj.panel_corners, lambda: obj.strip_faces(0), lambda: hash(obj)]
    if isinstance(obj, Transport):
        return [lambda: obj.frames(np.eye(3)), lambda: obj.closure_errors(np.eye(3))]
    if isinstance(obj, Frame):
        return [lambda: obj.matrix(make_mesh()), lambda: obj.corner(make_mesh()), lambda: hash(obj)]
    return [lambda: hash(obj), lambda: repr(obj)]


def _public_names(obj):
    """Public properties and memoised values of the class (the fields and attributes are in vars)."""
    return [n for n in dir(type(obj)) if not n.startswith("_") and isinstance(getattr(type(obj), n), (property, memo))]


def _touch_everything(obj):
    """Every public attribute, property and memoised value, then every query method."""
    got = {n: getattr(obj, n) for n in sorted(set(_public_names(obj)) | set(vars(obj))) if not n.startswith("_")}
    for q in _queries(obj):
        q()
    return got


def _arrays(value):
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, (tuple, list)):
        for v in value:
            yield from _arrays(v)


@pytest.fixture(scope="module", params=sorted(MAKERS))
def case(request):
    return request.param, MAKERS[request.param]


def test_setting_or_deleting_an_attribute_raises_naming_class_attribute_and_remedy(case):
    name, make = case
    obj = make()
    cls = type(obj).__name__
    for attr in [n for n in vars(obj) if not n.startswith("_")] + ["anything_new"]:
        with pytest.raises(AttributeError, match=rf"{cls} is immutable: cannot set '{attr}'; "):
            setattr(obj, attr, None)
        with pytest.raises(AttributeError, match=rf"{cls} is immutable: cannot delete '{attr}'"):
            delattr(obj, attr)
    with pytest.raises(AttributeError, match=r"(use|build) "):
        obj._memo = {}
    if name in VALUES:
        assert obj == make()


def test_the_remedy_the_error_names_exists():
    net, mesh = make_net(), make_mesh()
    with pytest.raises(AttributeError) as e:
        net.frame = Frame(0, 0, (0, 0, 1))
    assert "net.with_frame(" in str(e.value) and callable(net.with_frame)
    with pytest.raises(AttributeError) as e:
        mesh.grid = None
    assert "mesh.with_vertices(" in str(e.value) and callable(mesh.with_vertices)


def test_every_array_is_read_only(case):
    name, make = case
    obj = make()
    values = _touch_everything(obj)
    arrays = [a for v in list(values.values()) + list(vars(obj).values()) for a in _arrays(v)]
    if name not in ("frame", "crease"):
        assert arrays, f"{name}: no arrays found"
    for a in arrays:
        assert not a.flags.writeable
        if a.size:
            with pytest.raises(ValueError, match="read-only"):
                a.reshape(-1)[0] = 0


def test_queries_set_no_attribute_and_change_no_public_state(case):
    name, make = case
    obj = make()
    before = {k: id(v) for k, v in vars(obj).items()}
    snapshot = {k: [a.copy() for a in _arrays(v)] for k, v in vars(obj).items()}
    _touch_everything(obj)
    _touch_everything(obj)
    assert {k: id(v) for k, v in vars(obj).items()} == before
    for k, arrays in snapshot.items():
        assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(arrays, _arrays(vars(obj)[k]))), k
    if name in VALUES:
        assert obj == make()


def test_derived_values_are_computed_once_and_equal_a_fresh_net():
    net = make_net()
    assert net.patches is net.patches and net.corner_frames is net.corner_frames
    assert net.normal_jumps()[1] is net.normal_jumps()[1]
    with pytest.raises(ValueError, match="read-only"):
        net.patches.homogeneous[0, 0, 0, 0] = 7.0
    with pytest.raises(ValueError, match="read-only"):
        net.mesh.quads[0, 0, 0] = 7.0
    fresh = make_net()
    np.testing.assert_array_equal(net.patches.homogeneous, fresh.patches.homogeneous)
    np.testing.assert_array_equal(net.normal_jumps()[1], fresh.normal_jumps()[1])
    # the point mismatch is a property of the net, not of the last normal_jumps call
    m0 = net.edge_point_mismatch
    net.normal_jumps(3)
    assert net.edge_point_mismatch == m0 < 1e-12 * net.mesh.scale


def test_callers_input_arrays_are_copied():
    v = np.array(torus_mesh().vertices)
    f = np.array(torus_mesh().faces)
    mesh = QuadMesh(v, f)
    v[0] += 1.0
    f[0] = f[1]
    assert mesh == QuadMesh(torus_mesh().vertices, torus_mesh().faces)
    assert v.flags.writeable and f.flags.writeable       # the caller's arrays are left theirs
    ps0 = make_patches()
    Q, e, fac = (np.array(x) for x in (ps0.homogeneous, ps0.e, ps0.f))
    ps = PatchSet(Q, e, fac)
    Q[:] = 0.0
    e[:] = 0.0
    assert ps == ps0
    s0 = make_nurbs()
    pts = np.array(s0.points)
    s = dataclasses.replace(s0, points=pts)
    pts[:] = 0.0
    assert s == s0
    lay0 = make_layout()
    ax = np.array(lay0.corner_axes)
    params = [tuple(np.array(x) for x in p) for p in lay0.params]
    lay = dataclasses.replace(lay0, corner_axes=ax, params=params)
    ax[:] = 0.0
    params[0][0][:] = 0.0
    params.append(None)
    assert lay == lay0 and isinstance(lay.params, tuple)
    n = np.array([0.3, 0.2, 1.0])
    fr = Frame(0, 0, n)
    n[:] = 0.0
    assert fr.normal == (0.3, 0.2, 1.0)
    edges = [list(p) for p in RIDGE]
    cr = Crease(edges, 0.3)
    edges[0][0] = 99
    assert cr.edges == tuple(RIDGE)


@pytest.mark.parametrize("name", VALUES)
def test_equal_inputs_give_equal_objects_with_equal_hashes(name):
    a, b = MAKERS[name](), MAKERS[name]()
    assert a is not b and a == b and not (a != b) and hash(a) == hash(b)
    assert len({a, b}) == 1


def test_different_inputs_give_different_objects():
    net = make_net()
    others = [make_net(R=3.2), make_net(normal=(0.3, 0.2, 0.9)), make_net(angle=-17.0),
              make_net(tol=Tolerance(circularity=1e-8)), net.with_creases([])]
    assert all(net != o for o in others)
    assert len({net, *others}) == 1 + len(others)
    mesh = make_mesh()
    moved = mesh.with_vertices(mesh.vertices + [0.0, 0.0, 1e-9])
    assert mesh != moved and mesh != QuadMesh(mesh.vertices, mesh.faces)      # grid structure differs
    assert make_patches() != make_net(angle=16.0).patches
    assert make_patches() != PatchSet(make_patches().homogeneous, make_patches().e, make_patches().f,
                                      Tolerance(weight=1e-8))
    ps = make_net().patches
    assert ps.nurbs(3) != ps.nurbs(4) and make_nurbs() != dataclasses.replace(make_nurbs(), u_degree=3)
    lay = make_layout()
    assert lay != panel_layout(make_net(), counts=(3, 2)) and lay != panel_layout(make_net(angle=15.0), counts=(2, 3))
    assert make_frame() != dataclasses.replace(make_frame(), tangent=None)
    assert make_crease() != Crease.degrees(RIDGE[::-1], 17.0) and make_crease() != Crease.degrees(RIDGE, 18.0)
    assert net != mesh and mesh != net.mesh.vertices.tolist()


def test_signed_zero_is_equal_and_hashes_alike():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    a, b = QuadMesh(v, [[0, 1, 2, 3]]), QuadMesh(np.where(v == 0, -0.0, v), [[0, 1, 2, 3]])
    assert np.signbit(b.vertices).any() and a == b and hash(a) == hash(b)


def test_change_methods_return_new_objects_equal_to_direct_construction():
    net = make_net()
    fr = Frame(face=0, vertex=0, normal=(0.2, 0.2, 1.0))
    assert net.with_frame(fr) == CyclidicNet(net.mesh, fr, net.creases, net.tol) != net
    assert net.with_creases([]) == CyclidicNet(net.mesh, net.frame, (), net.tol)
    other = torus_mesh(R=3.1)
    assert net.with_mesh(other) == CyclidicNet(other, net.frame, net.creases, net.tol)
    tol = Tolerance(circularity=1e-8)
    assert net.with_tolerance(tol).tol == tol and net.with_tolerance(tol) != net
    assert net.frame == make_net().frame          # the original is untouched
    # a moved mesh gives a net whose patches are those of the moved geometry
    shifted = net.with_mesh(net.mesh.with_vertices(net.mesh.vertices + [1.0, 2.0, 3.0]))
    np.testing.assert_allclose(shifted.patches.points, net.patches.points + [1.0, 2.0, 3.0], atol=1e-12)


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_pickle_round_trip_keeps_value_and_read_only_arrays(name):
    obj = MAKERS[name]()
    _touch_everything(obj)                                # with a filled memo
    # protocol 5 keeps numpy's read-only flag by itself, 2 and 4 (the default, and the process
    # pool's) do not: the objects must restore it
    for o, protocol in [(obj, p) for p in (2, pickle.DEFAULT_PROTOCOL, pickle.HIGHEST_PROTOCOL)] + [(MAKERS[name](), 4)]:
        back = pickle.loads(pickle.dumps(o, protocol=protocol))
        assert type(back) is type(o)
        if name in VALUES:
            assert back == o and hash(back) == hash(o)
        values = _touch_everything(back)
        for a in (a for v in list(values.values()) + list(vars(back).values()) for a in _arrays(v)):
            assert not a.flags.writeable
        with pytest.raises(AttributeError, match="is immutable"):
            setattr(back, "x", 1)
    if name == "net":
        back = pickle.loads(pickle.dumps(obj))
        np.testing.assert_array_equal(back.patches.homogeneous, make_net().patches.homogeneous)


def test_reprs_are_short_and_informative():
    net, lay = make_net(), make_layout()
    assert repr(net) == "CyclidicNet(30 patches, frame at face 0 vertex 0, 1 crease)"
    assert repr(net.patches) == "PatchSet(30 patches)"
    assert repr(net.patches.nurbs(0)) == "NurbsSurface(3x3 control points, 1x1 spans, degree (2, 2))"
    assert repr(net.mesh) == "QuadMesh(42 vertices, 30 faces, grid 6x5)"
    assert repr(lay) == f"PanelLayout({6 * 30} panels on 30 patches, {lay.n_strips} strips)"
    assert all(len(repr(o)) < 100 for o in (net, lay, net.patches, net.mesh))


FC_SCRIPT = r"""
import pickle, sys
sys.path.insert(0, ROOT)
import numpy as np
from cyclidic_cad import CyclidicNet, Crease, Frame, primitives
from cyclidic_cad.fabrication import panel_layout
mesh = primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.2), v_range=(0.2, 1.5))
net = CyclidicNet(mesh, Frame(0, 0, (0.3, 0.2, 1.0)), [Crease.degrees([(18 + j, 19 + j) for j in range(5)], 17.0)])
lay = panel_layout(net, counts=(2, 3))
out = []
for o in (mesh, net, net.patches, net.patches.nurbs(0), lay):
    b = pickle.loads(pickle.dumps(o))
    try:
        o.extra = 1
        out.append("settable")
    except AttributeError:
        pass
    out.append(b == o and hash(b) == hash(o) and not any(
        a.flags.writeable for a in vars(b).values() if isinstance(a, np.ndarray)))
try:
    net.frames[0, 0, 0] = 1.0
except ValueError:
    out.append(True)
print("IMMUTABLE", np.__version__, out)
"""


@pytest.mark.skipif(shutil.which("freecadcmd") is None, reason="FreeCAD is not installed")
def test_value_objects_inside_freecads_python(tmp_path):
    """FreeCAD's own Python (numpy 1.24): read-only arrays, equality and pickling behave alike."""
    script = tmp_path / "immutable_probe.py"
    script.write_text(f"ROOT = {ROOT!r}\n" + FC_SCRIPT)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "VIRTUAL_ENV"}
    env["FREECAD_USER_HOME"] = str(tmp_path)
    r = subprocess.run(["freecadcmd", str(script)], capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("IMMUTABLE")]
    assert line, r.stdout[-3000:] + r.stderr[-2000:]
    _, version, rest = line[0].split(" ", 2)
    assert rest == "[True, True, True, True, True, True]", line[0]
    assert version.startswith("1.")                        # it did run on FreeCAD's numpy, not the venv's


def test_isclose_is_geometric_equality_up_to_the_tolerance():
    net = make_net()
    tol = net.tol
    # the default tangent (the chord of the frame's edge projected on the tangent plane) given explicitly
    n = np.array(net.frame.normal) / np.linalg.norm(net.frame.normal)
    mesh = net.mesh
    c = mesh.vertices[mesh.faces[0, 1]] - mesh.vertices[mesh.faces[0, 0]]
    t = c - (c @ n) * n
    explicit = net.with_frame(Frame(0, 0, net.frame.normal, t))
    assert explicit != net and explicit.isclose(net) and net.isclose(explicit)
    scale = mesh.scale
    nudged = net.with_mesh(mesh.with_vertices(mesh.vertices + 0.1 * tol.degenerate * scale))
    assert nudged != net and nudged.isclose(net) and nudged.mesh.isclose(mesh, tol)
    far = mesh.with_vertices(mesh.vertices + 10 * tol.degenerate * scale)
    assert not far.isclose(mesh, tol) and not net.with_mesh(far).isclose(net)
    assert not net.isclose(net.with_frame(Frame(0, 0, (0.3, 0.2, 0.99)))) and not net.isclose(make_net(angle=17.1))
    assert not mesh.isclose(QuadMesh(mesh.vertices, mesh.faces[:, ::-1]))


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_copy_and_deepcopy_give_equal_read_only_values(name):
    import copy
    obj = MAKERS[name]()
    _touch_everything(obj)
    for c in (copy.copy(obj), copy.deepcopy(obj)):
        assert type(c) is type(obj) and (c == obj if name in VALUES else True)
        assert all(not a.flags.writeable for v in vars(c).values() for a in _arrays(v))
        with pytest.raises(AttributeError, match="is immutable"):
            setattr(c, "x", 1)
