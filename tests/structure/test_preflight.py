"""``analyse``'s pre-flight (issue 28, item 4): what the analysis file asks is checked against the
model and the machine before gmsh or CalculiX is asked for it, and every refusal is exit 2 with
one line that begins with the analysis file's name.

Truths: element counts from the patch sides' node counts (the transfinite mesh has
``n_u * n_v`` quads per face, counted independently from gmsh's own elements), the model's free
degrees of freedom (6 per node less the supports'), the process's temporary folder.
"""
import json
import os
import tempfile

import numpy as np
import pytest

from cyclidic_cad.cli import main

from tests.structure.conftest import need_ccx, need_gmsh


def _analysis(tmp_path, **change):
    d = {"model": "shell", "thickness": 0.05, "material": {"E": 3e10, "nu": 0.2, "density": 2500},
         "element_size": 0.6, "analyses": ["static"], "loads": [{"type": "gravity"}],
         "supports": [{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}]}
    d.update(change)
    p = tmp_path / "a.json"
    p.write_text(json.dumps(d))
    return str(p)


def _one_line(capsys, path):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"cyclidic-cad: error: {path}: "), lines[0]
    return lines[0]


@need_gmsh
def test_an_element_size_too_small_for_the_machine_is_refused_before_meshing(tmp_path, capsys):
    """element_size 1 mm on the 101.5 m hangar: billions of elements, refused with the count, the
    memory and an element size that fits — in seconds, not after minutes of meshing."""
    a = _analysis(tmp_path, element_size=1e-3)
    assert main(["analyse", "marignane_hangar", a, "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys, a)
    assert "element_size 0.001 m makes" in line and "use an element_size of at least" in line, line
    assert not (tmp_path / "out").exists()


def test_the_element_count_is_the_product_of_the_side_counts_and_the_limit_follows_the_memory():
    """``check_size`` counts n_u * n_v elements per face from the per-edge counts, and refuses a
    count whose estimated memory exceeds the share of the machine given."""
    from cyclidic_cad import primitives
    from cyclidic_cad.occ.fem_mesh import MeshingError, ccx_memory, check_size
    from cyclidic_cad.structure.solve import MEMORY_SHARE
    m = primitives.cylinder(radius=1, height=1, nu=3, nv=2, u_range=(0, 1))
    n_el = np.arange(2, 2 + m.n_edges)
    fe = np.asarray(m.face_edges)
    want = sum(int(n_el[a]) * int(n_el[b]) for a, b, _, _ in fe)
    assert check_size(m, n_el, 0.1, memory=1e15) == want
    tight = ccx_memory(want) / MEMORY_SHARE * 0.99
    with pytest.raises(MeshingError, match=rf"makes {want:,} shell elements"):
        check_size(m, n_el, 0.1, memory=tight)
    assert check_size(m, n_el, 0.1, memory=tight / 0.98) == want


@need_ccx
@need_gmsh
def test_more_buckling_modes_than_free_degrees_of_freedom_are_refused(tmp_path, capsys):
    a = _analysis(tmp_path, analyses=["buckling"], buckling_modes=1_000_000_000, element_size=2.0)
    assert main(["analyse", "four_patch_crease", a, "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys, a)
    assert "buckling_modes 1,000,000,000: the model has" in line and "free degrees of freedom" in line, line


def test_the_free_degrees_of_freedom_are_six_per_node_less_the_supports():
    from cyclidic_cad.structure.solve import free_dofs

    class M:
        n_nodes = 10
    assert free_dofs(M, {0: {1, 2, 3}, 4: {1, 2, 3, 4, 5, 6}}) == 60 - 9


@need_ccx
@need_gmsh
def test_a_timeout_the_solver_cannot_meet_is_the_files_limit_exit_2(tmp_path, capsys):
    a = _analysis(tmp_path, timeout=1e-6, element_size=2.0)
    assert main(["analyse", "four_patch_crease", a, "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys, a)
    assert "timeout: ccx did not finish within 1e-06 s" in line, line


@need_ccx
@need_gmsh
def test_a_support_on_no_vertex_is_said_of_the_analysis_file(tmp_path, capsys):
    a = _analysis(tmp_path, supports=[{"vertices": [999], "fix": ["ux", "uy", "uz"]}])
    assert main(["analyse", "four_patch_crease", a, "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys, a)
    assert "vertex 999" in line, line


@need_gmsh
def test_nothing_of_the_run_is_on_disk_while_gmsh_meshes(tmp_path, monkeypatch):
    """The BREP handed to gmsh is removed once gmsh has read it: a signal (or a kill) during the
    meshing leaves no ``cyclidic_gmsh_*`` folder behind (the campaign found one after SIGTERM)."""
    from cyclidic_cad import CyclidicNet, primitives
    from cyclidic_cad.occ import fem_mesh
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(tempfile, "tempdir", None)
    seen = []
    real = fem_mesh._mesh_in_gmsh

    def spy(*a, **k):
        seen.append(sorted(os.listdir(tmp_path)))
        return real(*a, **k)
    monkeypatch.setattr(fem_mesh, "_mesh_in_gmsh", spy)
    net = CyclidicNet.natural(primitives.cylinder(radius=1, height=1, nu=2, nv=2, u_range=(0, 1)))
    m = fem_mesh.shell_mesh(net, element_size=0.25)
    assert m.n_elements == 16
    assert seen == [[]], seen
    assert os.listdir(tmp_path) == []


def test_the_solvers_out_of_memory_and_its_other_failures_are_one_line():
    from cyclidic_cad.structure.ccx import SolverError, SolverOutOfMemory, _check
    with pytest.raises(SolverOutOfMemory, match="ran out of memory"):
        _check(" *ERROR in u_calloc: error allocating memory\n variable=workd\n", 16)
    with pytest.raises(SolverError) as e:
        _check("line one\n *ERROR reading *BOUNDARY\n *ERROR in something else\n", 201)
    assert "\n" not in str(e.value) and "*ERROR reading *BOUNDARY; *ERROR in something else" in str(e.value)
