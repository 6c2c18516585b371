"""Writes the reader-test files of this folder with meshio and trimesh themselves (run once:
``python tests/remesh/data/make_data.py``).  The geometry is MIXED_* in tests/remesh/test_readers.py."""
import os
import sys

import meshio
import numpy as np
import trimesh

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(HERE))))
from tests.remesh.test_readers import MIXED_FACES, MIXED_VERTICES, grid_triangles  # noqa: E402


def blocks(faces):
    """meshio cell blocks in file order (consecutive faces of one size share a block)."""
    out = []
    for f in faces:
        kind = {3: "triangle", 4: "quad"}.get(len(f), "polygon")
        if out and out[-1][0] == kind and len(out[-1][1][0]) == len(f):
            out[-1][1].append(f)
        else:
            out.append((kind, [f]))
    return [(k, np.array(v)) for k, v in out]


def main():
    m = meshio.Mesh(MIXED_VERTICES, blocks(MIXED_FACES))
    meshio.write(os.path.join(HERE, "mixed_meshio.ply"), m, binary=False)
    meshio.write(os.path.join(HERE, "mixed_meshio_binary.ply"), m, binary=True)
    meshio.write(os.path.join(HERE, "mixed_meshio.obj"), m)
    V, T = grid_triangles()
    trimesh.Trimesh(V, T, process=False).export(os.path.join(HERE, "grid_trimesh.stl"))
    meshio.write(os.path.join(HERE, "grid_meshio_ascii.stl"), meshio.Mesh(V, [("triangle", T)]), binary=False)
    trimesh.Trimesh(V, T, process=False).export(os.path.join(HERE, "grid_trimesh.ply"))


if __name__ == "__main__":
    main()
