import numpy as np

from cyclidic_cad import QuadMesh


def noisy(mesh, sigma, seed=0):
    """``mesh`` with Gaussian noise of ``sigma`` mean edge lengths on every coordinate."""
    L = mesh.edge_lengths().mean()
    rng = np.random.default_rng(seed)
    return mesh.with_vertices(mesh.vertices + sigma * L * rng.normal(size=mesh.vertices.shape))


def height_grid(f, n=6):
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    return QuadMesh.from_grid(np.stack([x, y, f(x, y)], -1))


def corner_angles(mesh):
    """Independent check of the conical condition: for every interior vertex with four faces,
    ``w1 - w2 + w3 - w4`` from the four face corners at that vertex, taken in the faces'
    cyclic order around the vertex.  Returns ``{vertex: defect}``."""
    x = mesh.vertices
    around = {}
    for fi, f in enumerate(mesh.faces.tolist()):
        for k in range(4):
            v, nxt, prv = f[k], f[(k + 1) % 4], f[(k - 1) % 4]
            a, b = x[nxt] - x[v], x[prv] - x[v]
            ang = np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)
            around.setdefault(v, {})[nxt] = (prv, ang)
    bnd = set(mesh.boundary_vertices.tolist())
    out = {}
    for v, d in around.items():
        if v in bnd or len(d) != 4:
            continue
        start = next(iter(d))
        cur, angs = start, []
        for _ in range(4):
            cur, ang = d[cur]
            angs.append(ang)
        assert cur == start
        out[v] = angs[0] - angs[1] + angs[2] - angs[3]
    return out


