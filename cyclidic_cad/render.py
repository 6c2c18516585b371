"""Headless pictures of a model: a shaded, outlined render of quads and polylines.

A small software renderer (numpy + Pillow, no display, no OpenGL): orthographic view from an
azimuth/elevation, flat Lambert shading with two lights, two-sided colours (front and back faces
of an open shell differ), the quads rasterised with a depth buffer (vectorised over the pixels of
batches of triangles: no painter's-order artefacts on long or overlapping quads), lines sampled
at pixel spacing and hidden where they lie behind the surface (creases, members, beams),
supersampled then downscaled for smooth edges.  About 0.7 s of CPU for the picture of a
1,500-patch model (54,000 surface cells, 12,000 beams, 3,000 members) at 960 x 640.

Pillow is imported only when a picture is made (it is not a dependency of the core).

>>> import numpy as np
>>> from cyclidic_cad.render import Scene
>>> sc = Scene()
>>> sc.add_quads(np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]], float))
>>> img = sc.image(size=(64, 48))
>>> img.size
(64, 48)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Scene", "render_model", "render_deviation", "colour_ramp", "COLOURS"]

COLOURS = {
    "background": (250, 250, 248),
    "surface": (196, 200, 206),
    "surface_back": (150, 138, 120),
    "panel": (172, 196, 220),
    "panel_back": (140, 132, 118),
    "beam": (52, 58, 68),
    "member": (28, 30, 36),
    "crease": (214, 40, 28),
    "node": (30, 30, 30),
    "input": (206, 206, 206),      # the input behind the net (neutral grey: what the net does not cover)
}


@dataclass
class Scene:
    """Quads (filled, optionally outlined) and polylines to draw."""

    quads: list = field(default_factory=list)      # (k, 4, 3) arrays
    quad_style: list = field(default_factory=list)  # (front, back, outline or None, outline width)
    lines: list = field(default_factory=list)      # (n, 2, 3) segment arrays
    line_style: list = field(default_factory=list)  # (colour, width)
    quad_behind: list = field(default_factory=list)  # per quad group: depth added, relative to the scene's size

    def add_quads(self, quads, front=COLOURS["surface"], back=COLOURS["surface_back"], outline=None, width=1.0,
                  behind: float = 0.0):
        """Quads ``(k, 4, 3)``; ``front``/``back``: one RGB colour, or ``(k, 3)`` one per quad.
        ``behind``: the group is drawn as if it lay that far (relative to the scene's diagonal)
        farther from the eye, so that other quads at the same place hide it (an underlay)."""
        q = np.asarray(quads, dtype=float).reshape(-1, 4, 3)
        if len(q):
            self.quads.append(q)
            self.quad_style.append((front, back, outline, float(width)))
            self.quad_behind.append(float(behind))

    def add_segments(self, segments, colour=COLOURS["beam"], width=1.0, slack=0.0):
        """Line segments ``(n, 2, 3)``; ``slack``: how far (relative to each segment's length) a
        segment may lie behind the surface and still be drawn (a chord under a curved surface)."""
        s = np.asarray(segments, dtype=float).reshape(-1, 2, 3)
        if len(s):
            self.lines.append(s)
            self.line_style.append((colour, float(width), float(slack)))

    def add_polyline(self, points, colour=COLOURS["crease"], width=2.0):
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(p) > 1:
            self.add_segments(np.stack([p[:-1], p[1:]], axis=1), colour, width)

    # ------------------------------------------------------------------ drawing
    def bounds(self):
        pts = [q.reshape(-1, 3) for q in self.quads] + [s.reshape(-1, 3) for s in self.lines]
        if not pts:
            raise ValueError("nothing to render")
        los, his = [], []
        for p in pts:
            if not np.isfinite(p).all():
                p = p[np.all(np.isfinite(p), axis=1)]
            if len(p):
                los.append(p.min(axis=0))
                his.append(p.max(axis=0))
        if not los:
            raise ValueError("nothing finite to render")
        return np.min(los, axis=0), np.max(his, axis=0)

    def _camera(self, W, H, azimuth, elevation, margin):
        """``(project, view, up, right, diag)``: the orthographic camera fitting the scene into
        ``W x H`` pixels; ``project(p (..., 3))`` -> ``(x, y, depth)`` (depth: larger = farther)."""
        az, el = math.radians(azimuth), math.radians(elevation)
        # camera looks along -view; view points from the scene towards the eye
        view = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.array([-math.sin(az), math.cos(az), 0.0])
        up = np.cross(view, right)
        lo, hi = self.bounds()
        centre = 0.5 * (lo + hi)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        sx = (corners - centre) @ right
        sy = (corners - centre) @ up
        px = max(max(sx.max() - sx.min(), 1e-300) / (W * (1 - 2 * margin)),
                 max(sy.max() - sy.min(), 1e-300) / (H * (1 - 2 * margin)))
        ox = 0.5 * (sx.max() + sx.min())
        oy = 0.5 * (sy.max() + sy.min())
        diag = float(np.linalg.norm(hi - lo)) or 1.0

        def project(p):
            d = p - centre
            return (d @ right - ox) / px + W / 2, H / 2 - (d @ up - oy) / px, -(d @ view)
        return project, view, up, right, diag

    @staticmethod
    def _lights(view, up, right):
        return [(unit3(0.4 * view + 0.6 * up + 0.3 * right), 0.62), (unit3(np.array([0.3, -0.5, 0.8])), 0.28)]

    def _shade(self, g, q, view, lights):
        """``(k, 3)`` uint8 colours of quad group ``g``: two-sided flat Lambert shading."""
        front, back, _, _ = self.quad_style[g]
        n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
        nn = np.linalg.norm(n, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            n = np.where(nn > 0, n / np.where(nn > 0, nn, 1), 0)
        n = np.nan_to_num(n)
        facing = n @ view  # > 0: front side seen
        ns = np.where(facing[:, None] >= 0, n, -n)
        lam = np.clip(0.22 + sum(w * np.clip(ns @ l, 0, 1) for l, w in lights), 0, 1.15)
        fb = np.broadcast_to(np.asarray(front, dtype=float), (len(q), 3))
        bb = np.broadcast_to(np.asarray(back, dtype=float), (len(q), 3))
        base = np.where((facing >= 0)[:, None], fb, bb)
        return np.clip(base * lam[:, None], 0, 255).astype(np.uint8)

    def image(self, size=(960, 640), azimuth: float = -55.0, elevation: float = 28.0, supersample: int = 2,
              background=COLOURS["background"], margin: float = 0.06, method: str = "zbuffer"):
        """Render to a ``PIL.Image`` (RGB).

        ``method="zbuffer"`` (default): every quad split into two triangles and rasterised with a
        depth buffer (pixel centres inside the triangle by barycentric coordinates, vectorised
        over the pixels of batches of triangles of similar size), so that overlapping and long
        quads are hidden exactly; lines are sampled at pixel spacing, each sample kept
        where it is not behind the surface, and stamped with the line's width.  ``"painter"``:
        the previous renderer (PIL polygons sorted by mean depth), kept for comparison."""
        if method == "painter":
            return self._image_painter(size, azimuth, elevation, supersample, background, margin)
        if method != "zbuffer":
            raise ValueError(f"method must be 'zbuffer' or 'painter', got {method!r}")
        from PIL import Image

        W, H = int(size[0]) * supersample, int(size[1]) * supersample
        project, view, up, right, diag = self._camera(W, H, azimuth, elevation, margin)
        lights = self._lights(view, up, right)
        zbuf = np.full(H * W, np.inf)
        ids = np.full(H * W, -1, dtype=np.int64)
        cols, tris, tri_ids, offset = [], [], [], 0
        for g, q in enumerate(self.quads):
            x, y, z = project(q)
            behind = self.quad_behind[g] if g < len(self.quad_behind) else 0.0
            P = np.stack([x, y, z + behind * diag], axis=-1)  # (k, 4, 3)
            cols.append(self._shade(g, q, view, lights))
            k = np.arange(offset, offset + len(q))
            tris += [P[:, [0, 1, 2]], P[:, [0, 2, 3]]]
            tri_ids += [k, k]
            offset += len(q)
        if tris:
            _rasterise(np.concatenate(tris), np.concatenate(tri_ids), W, H, zbuf, ids)
        colours = np.concatenate(cols) if cols else np.zeros((0, 3), np.uint8)
        img = np.empty((H * W, 3), dtype=np.uint8)
        img[:] = np.asarray(background, dtype=np.uint8)
        hit = ids >= 0
        img[hit] = colours[ids[hit]]
        sizes = [np.linalg.norm(q[:, 2] - q[:, 0], axis=1) for q in self.quads]
        qsize = float(np.median(np.concatenate(sizes))) if sizes else 0.0
        eps0 = 2e-3 * diag + 0.05 * qsize
        strokes = []
        for g, q in enumerate(self.quads):  # outlines: the quads' sides, hidden like the lines
            outline, width = self.quad_style[g][2], self.quad_style[g][3]
            if outline is not None:
                segs = np.stack([q, np.roll(q, -1, axis=1)], axis=2).reshape(-1, 2, 3)
                strokes.append((segs, outline, width, 0.0))
        strokes += [(s, *st) for s, st in zip(self.lines, self.line_style)]
        for seg, colour, width, slack in strokes:
            w = max(1, int(round(width * supersample)))
            x, y, z = project(seg)
            pix = _stroke(np.stack([x, y, z], axis=-1), np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1), w, W, H,
                          zbuf, eps0, slack)
            img[pix] = np.asarray(colour, dtype=np.uint8)
        out = Image.fromarray(img.reshape(H, W, 3), "RGB")
        if supersample > 1:
            out = out.resize((int(size[0]), int(size[1])), Image.LANCZOS)
        return out

    def _image_painter(self, size, azimuth, elevation, supersample, background, margin):
        """The previous renderer (painter's algorithm over PIL polygons; for comparison)."""
        from PIL import Image, ImageDraw

        W, H = int(size[0]) * supersample, int(size[1]) * supersample
        az, el = math.radians(azimuth), math.radians(elevation)
        # camera looks along -view; view points from the scene towards the eye
        view = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.array([-math.sin(az), math.cos(az), 0.0])
        up = np.cross(view, right)
        lo, hi = self.bounds()
        centre = 0.5 * (lo + hi)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        sx = (corners - centre) @ right
        sy = (corners - centre) @ up
        span = max(sx.max() - sx.min(), 1e-300) / (W * (1 - 2 * margin)), max(sy.max() - sy.min(), 1e-300) / (
            H * (1 - 2 * margin))
        px = max(span)
        ox = 0.5 * (sx.max() + sx.min())
        oy = 0.5 * (sy.max() + sy.min())
        diag = float(np.linalg.norm(hi - lo)) or 1.0

        def project(p):
            d = p - centre
            x = (d @ right - ox) / px + W / 2
            y = H / 2 - (d @ up - oy) / px
            return x, y, -(d @ view)  # depth: larger = farther

        lights = [(unit3(0.4 * view + 0.6 * up + 0.3 * right), 0.62), (unit3(np.array([0.3, -0.5, 0.8])), 0.28)]
        prims = []  # (depth, kind, group, index)
        proj_q, shade_q = [], []
        for g, q in enumerate(self.quads):
            x, y, z = project(q)
            n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
            nn = np.linalg.norm(n, axis=1, keepdims=True)
            n = np.where(nn > 0, n / np.where(nn > 0, nn, 1), 0)
            facing = n @ view  # > 0: front side seen
            ns = np.where(facing[:, None] >= 0, n, -n)
            lam = 0.22 + sum(w * np.clip(ns @ l, 0, 1) for l, w in lights)
            proj_q.append(np.stack([x, y], axis=-1))
            shade_q.append((np.clip(lam, 0, 1.15), facing >= 0))
            depth = z.mean(axis=1)
            prims.extend((float(d), 0, g, i) for i, d in enumerate(depth) if np.isfinite(d))
        prims.sort(key=lambda p: -p[0])
        img = Image.new("RGB", (W, H), tuple(background))
        draw = ImageDraw.Draw(img)
        for _, kind, g, i in prims:
            front, back, outline, width = self.quad_style[g]
            lam, is_front = shade_q[g][0][i], shade_q[g][1][i]
            base = np.asarray(front if is_front else back, dtype=float)
            if base.ndim == 2:               # one colour per quad
                base = base[i]
            col = tuple(int(c) for c in np.clip(base * lam, 0, 255))
            pts = [tuple(p) for p in proj_q[g][i]]
            if outline is None:
                draw.polygon(pts, fill=col, outline=col)
            else:
                draw.polygon(pts, fill=col)
                draw.line(pts + [pts[0]], fill=tuple(outline), width=max(1, int(round(width * supersample))))
        # lines: cut into pixel-long pieces, each kept where it is not behind the surface (z-buffer)
        if self.lines:
            sizes = [np.linalg.norm(q[:, 2] - q[:, 0], axis=1) for q in self.quads]
            qsize = float(np.median(np.concatenate(sizes))) if sizes else 0.0
            zbuf = _zbuffer([np.stack(project(q), axis=-1) for q in self.quads], W, H)
            eps0 = 2e-3 * diag + 0.05 * qsize
            for g, seg in enumerate(self.lines):
                colour, width, slack = self.line_style[g]
                seg_len = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
                w = max(1, int(round(width * supersample)))
                x, y, z = project(seg)
                P = np.stack([x, y, z], axis=-1)  # (n, 2, 3)
                length = np.hypot(P[:, 1, 0] - P[:, 0, 0], P[:, 1, 1] - P[:, 0, 1])
                for k in range(len(P)):
                    n = max(1, int(math.ceil(length[k] / 2.0)))
                    f = np.linspace(0.0, 1.0, n + 1)
                    pts = P[k, 0] + f[:, None] * (P[k, 1] - P[k, 0])
                    mid = 0.5 * (pts[1:] + pts[:-1])
                    xi = np.clip(mid[:, 0].astype(int), 0, W - 1)
                    yi = np.clip(mid[:, 1].astype(int), 0, H - 1)
                    vis = mid[:, 2] <= zbuf[yi, xi] + eps0 + slack * seg_len[k]
                    if not vis.any():
                        continue
                    # draw each run of visible pieces as one line
                    edges = np.diff(np.r_[0, vis.astype(np.int8), 0])
                    for j0, j1 in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
                        run = [tuple(p[:2]) for p in pts[j0:j1 + 1]]
                        draw.line([run[0], run[-1]], fill=tuple(colour), width=w)
                        if w > 2:
                            r = w / 2
                            for p0 in (run[0], run[-1]):
                                draw.ellipse([p0[0] - r, p0[1] - r, p0[0] + r, p0[1] + r], fill=tuple(colour))
        if supersample > 1:
            img = img.resize((int(size[0]), int(size[1])), Image.LANCZOS)
        return img

    def save(self, path, size=(960, 640), **kw) -> str:
        """Render and write a PNG atomically; returns the path."""
        from .atomic import atomic_path
        img = self.image(size=size, **kw)
        with atomic_path(path, suffix=".png") as tmp:
            img.save(tmp, format="PNG", optimize=True)
        return str(path)


#: triangles whose pixel bounding box is larger than this (in pixels, either way) are drawn one
#: by one; smaller ones in batches of one box size (a power of two)
_BATCH_BOX = 64
#: candidate pixels per batch (memory: ~60 bytes each)
_BATCH_PIXELS = 1 << 21


def _tri_coefficients(tris):
    """Affine coefficients ``(l1, l2, z) = a X + b Y + c`` of barycentric coordinates and depth
    over the screen, per triangle ``tris: (n, 3, 3)`` (x, y, depth); ``ok``: not degenerate."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    det = (b[:, 1] - c[:, 1]) * (a[:, 0] - c[:, 0]) + (c[:, 0] - b[:, 0]) * (a[:, 1] - c[:, 1])
    ok = np.abs(det) > 1e-12
    d = np.where(ok, det, 1.0)
    a1, b1 = (b[:, 1] - c[:, 1]) / d, (c[:, 0] - b[:, 0]) / d
    a2, b2 = (c[:, 1] - a[:, 1]) / d, (a[:, 0] - c[:, 0]) / d
    c1 = -(a1 * c[:, 0] + b1 * c[:, 1])
    c2 = -(a2 * c[:, 0] + b2 * c[:, 1])
    # z = l1 az + l2 bz + (1 - l1 - l2) cz
    za, zb, zc = a[:, 2] - c[:, 2], b[:, 2] - c[:, 2], c[:, 2]
    coef = np.stack([a1, b1, c1, a2, b2, c2, a1 * za + a2 * zb, b1 * za + b2 * zb, c1 * za + c2 * zb + zc], axis=1)
    return coef, ok


def _fragments(coef, X, Y):
    """Inside mask and depth of pixel centres ``X, Y`` (broadcast against ``coef``'s rows)."""
    l1 = coef[..., 0] * X + coef[..., 1] * Y + coef[..., 2]
    l2 = coef[..., 3] * X + coef[..., 4] * Y + coef[..., 5]
    inside = (l1 >= -1e-9) & (l2 >= -1e-9) & (l1 + l2 <= 1.0 + 1e-9)
    return inside, coef[..., 6] * X + coef[..., 7] * Y + coef[..., 8]


def _rasterise(tris, tri_ids, W, H, zbuf, ids):
    """Depth-buffered rasterisation of ``tris: (n, 3, 3)`` (x, y, depth in pixels) into the
    flat ``zbuf (H*W,)`` and ``ids (H*W,)`` (``tri_ids (n,)`` written where a triangle is the
    nearest).  A pixel is covered when its centre is inside the triangle (edges included)."""
    fin = np.all(np.isfinite(tris), axis=(1, 2))
    tris, tri_ids = tris[fin], tri_ids[fin]
    lo = np.ceil(tris[:, :, :2].min(axis=1) - 0.5).astype(np.int64)
    hi = np.floor(tris[:, :, :2].max(axis=1) - 0.5).astype(np.int64)
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, [W - 1, H - 1])
    coef, ok = _tri_coefficients(tris)
    ok &= np.all(hi >= lo, axis=1)
    ext = hi - lo + 1
    small = ok & (ext.max(axis=1) <= _BATCH_BOX)
    # batches of one box shape (powers of two along x and y): few wasted candidate pixels
    p2 = (1 << np.ceil(np.log2(np.maximum(ext, 1))).astype(np.int64))
    shape_key = np.where(small, p2[:, 0] * (2 * _BATCH_BOX) + p2[:, 1], -1)
    for key in np.unique(shape_key[small]):
        Sx, Sy = int(key // (2 * _BATCH_BOX)), int(key % (2 * _BATCH_BOX))
        sel = np.nonzero(shape_key == key)[0]
        oy, ox = np.divmod(np.arange(Sx * Sy), Sx)
        step = max(1, _BATCH_PIXELS // (Sx * Sy))
        for k in range(0, len(sel), step):
            t = sel[k:k + step]
            px = lo[t, 0, None] + ox
            py = lo[t, 1, None] + oy
            inside, z = _fragments(coef[t, None, :], px + 0.5, py + 0.5)
            inside &= (px <= hi[t, 0, None]) & (py <= hi[t, 1, None])
            pix = (py * W + px)[inside]
            z = z[inside]
            np.minimum.at(zbuf, pix, z)
            win = z <= zbuf[pix]
            ids[pix[win]] = np.broadcast_to(tri_ids[t, None], inside.shape)[inside][win]
    Z, I = zbuf.reshape(H, W), ids.reshape(H, W)
    for i in np.nonzero(ok & ~small)[0]:  # large triangles one by one, over their bounding box
        (x0, y0), (x1, y1) = lo[i], hi[i]
        inside, z = _fragments(coef[i], np.arange(x0, x1 + 1) + 0.5, (np.arange(y0, y1 + 1) + 0.5)[:, None])
        sub, isub = Z[y0:y1 + 1, x0:x1 + 1], I[y0:y1 + 1, x0:x1 + 1]
        better = inside & (z < sub)
        sub[better] = z[better]
        isub[better] = tri_ids[i]


def _stamp(w: int):
    """``(k, 2)`` pixel offsets of a round brush ``w`` pixels wide (centred on the pixel holding
    the point, rounded towards +x, +y for even widths)."""
    r = np.arange(-((w - 1) // 2), w // 2 + 1)
    dx, dy = np.meshgrid(r, r)
    c = 0.5 * ((w + 1) % 2)
    keep = (dx - c) ** 2 + (dy - c) ** 2 <= (w / 2.0) ** 2 + 1e-9
    return np.stack([dx[keep], dy[keep]], axis=1)


def _stroke(P, seg_len, w, W, H, zbuf, eps0, slack):
    """Flat pixel indices of the visible part of segments ``P: (n, 2, 3)`` (x, y, depth) drawn
    ``w`` pixels wide: each segment sampled at ``max(1, w / 2)`` pixels' spacing, a sample kept where it is not
    behind the surface in ``zbuf`` by more than ``eps0 + slack * seg_len``."""
    fin = np.all(np.isfinite(P), axis=(1, 2))
    P, seg_len = P[fin], seg_len[fin]
    if not len(P):
        return np.zeros(0, np.int64)
    d = P[:, 1] - P[:, 0]
    spacing = max(1.0, 0.5 * w)  # brushes overlap by half their width at least
    n = np.ceil(np.hypot(d[:, 0], d[:, 1]) / spacing).astype(np.int64) + 1
    n = np.minimum(n, 4 * (W + H))  # a segment leaving the frame far away
    seg = np.repeat(np.arange(len(P)), n)
    start = np.cumsum(n) - n
    f = (np.arange(n.sum()) - start[seg]) / np.maximum(n[seg] - 1, 1)
    pts = P[seg, 0] + f[:, None] * d[seg]
    xi = np.floor(pts[:, 0]).astype(np.int64)
    yi = np.floor(pts[:, 1]).astype(np.int64)
    on = (xi >= 0) & (xi < W) & (yi >= 0) & (yi < H)
    xi, yi, z, seg = xi[on], yi[on], pts[on, 2], seg[on]
    vis = z <= zbuf[yi * W + xi] + eps0 + slack * seg_len[seg]
    xi, yi = xi[vis], yi[vis]
    st = _stamp(w)
    X = (xi[:, None] + st[:, 0]).ravel()
    Y = (yi[:, None] + st[:, 1]).ravel()
    keep = (X >= 0) & (X < W) & (Y >= 0) & (Y < H)
    return Y[keep] * W + X[keep]


def _zbuffer(projected, W, H):
    """Nearest depth per pixel of quads ``projected: [(k, 4, 3) (x, y, depth)]`` (two triangles
    each), ``inf`` where no quad covers the pixel."""
    zbuf = np.full((H, W), np.inf)
    tris = np.concatenate([np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]) for q in projected])
    tris = tris[np.all(np.isfinite(tris), axis=(1, 2))]
    lo = np.floor(tris[:, :, :2].min(axis=1)).astype(int)
    hi = np.ceil(tris[:, :, :2].max(axis=1)).astype(int)
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, [W - 1, H - 1])
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    det = (b[:, 1] - c[:, 1]) * (a[:, 0] - c[:, 0]) + (c[:, 0] - b[:, 0]) * (a[:, 1] - c[:, 1])
    ok = (np.abs(det) > 1e-12) & np.all(hi >= lo, axis=1)
    for i in np.nonzero(ok)[0]:
        (x0, y0), (x1, y1) = lo[i], hi[i]
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = tris[i]
        X = np.arange(x0, x1 + 1) + 0.5 - cx
        Y = (np.arange(y0, y1 + 1) + 0.5 - cy)[:, None]
        d = det[i]
        l1 = ((by - cy) * X + (cx - bx) * Y) / d
        l2 = ((cy - ay) * X + (ax - cx) * Y) / d
        l3 = 1.0 - l1 - l2
        z = np.where((l1 >= -1e-9) & (l2 >= -1e-9) & (l3 >= -1e-9), l1 * az + l2 * bz + l3 * cz, np.inf)
        sub = zbuf[y0:y1 + 1, x0:x1 + 1]
        np.minimum(sub, z, out=sub)
    return zbuf


def unit3(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _fine_grid(ps, layout, f, minimum: int = 6):
    """Parameters ``(t, s)`` refining patch ``f``'s panel grid (or a uniform grid) so that the
    picture's facets follow the curved surface closely."""
    if layout is None:
        return np.linspace(0, 1, minimum + 1), np.linspace(0, 1, minimum + 1)
    out = []
    for P in layout.params[f]:
        P = np.asarray(P, dtype=float)
        r = max(1, int(math.ceil(minimum / max(len(P) - 1, 1))))
        fine = np.concatenate([np.linspace(a, b, r + 1)[:-1] for a, b in zip(P[:-1], P[1:])] + [P[-1:]])
        out.append(fine)
    return out[0], out[1]


#: how far (relative to the scene's diagonal) an underlay is pushed back: more than a net's usual
#: distance from its input (well under 1 %), so that the net hides it wherever it covers it
UNDERLAY_BEHIND = 0.01


def render_model(net, path=None, *, layout=None, beams=True, members=True, creases=True, samples: int | None = None,
                 size=(960, 640), underlay=None, clip=None, **view):
    """Picture of a cyclidic net: the surface (coloured as panels when ``layout``, a
    :class:`~cyclidic_cad.fabrication.PanelLayout`, is given, with the panel edges drawn as the
    beams), the patch boundary arcs (curved members) and the creases in red.  ``underlay``:
    ``(k, 4, 3)`` quads of the input (a triangle as a quad with a repeated corner), drawn in
    neutral grey (``COLOURS["input"]``) behind the net, so that what the net does not cover shows;
    the view is fitted to the net and the underlay together.  The surface is
    drawn from the patches sampled on a refinement of the panel grid (curvature lines), the lines
    are hidden where the surface covers them; ``samples``: the least number of facets per patch
    side (default: 6, fewer on nets of more than 1,700 patches, down to 2 from 15,000, so that
    there are about 60,000 cells).  Writes a PNG to ``path`` (atomically) if given;
    returns the ``PIL.Image``.  ``clip``: ``inside(points (k, 3)) -> (k,) bool`` (an outline's
    :meth:`~cyclidic_cad.outline.Outline.inside`): only the cells and lines inside are drawn (a
    net trimmed at its outline)."""
    sc = Scene()
    ps = net.patches

    def keep(items):
        """``items: (k, m, 3)`` (cells, segments) whose centroids are inside ``clip``."""
        if clip is None or not len(items):
            return items
        return items[np.asarray(clip(items.mean(axis=1)), dtype=bool)]
    # in front of the grey input the net is blue even without panels (the surface's grey would not show)
    front = COLOURS["panel"] if layout is not None or underlay is not None else COLOURS["surface"]
    back = COLOURS["panel_back"] if layout is not None or underlay is not None else COLOURS["surface_back"]
    if samples is None:  # about 60,000 surface cells at most: finer ones are smaller than pixels
        samples = int(np.clip(math.sqrt(60_000 / max(len(ps), 1)), 2, 6))
    # patches with the same refined grid are evaluated together (one call per distinct grid)
    grids: dict = {}
    for f in range(len(ps)):
        key = None if layout is None else (layout.params[f][0].tobytes(), layout.params[f][1].tobytes())
        if key not in grids:
            grids[key] = (*_fine_grid(ps, layout, f, samples), [])
        grids[key][2].append(f)
    cells = [None] * len(ps)
    for t, s, faces in grids.values():
        P = ps.evaluate(t, s, faces=faces)
        C = np.stack([P[:, :-1, :-1], P[:, 1:, :-1], P[:, 1:, 1:], P[:, :-1, 1:]], axis=3).reshape(len(faces), -1, 4, 3)
        for f, c in zip(faces, C):
            cells[f] = c
    cells = [keep(c) for c in cells]
    sc.add_quads(np.concatenate(cells), front, back)
    if underlay is not None:
        sc.add_quads(underlay, COLOURS["input"], COLOURS["input"], behind=UNDERLAY_BEHIND)
    if layout is not None and beams:
        V, E = layout.mesh.vertices, layout.mesh.edges
        inner = layout.edge_net_edge < 0
        sc.add_segments(keep(np.stack([V[E[inner, 0]], V[E[inner, 1]]], axis=1)), COLOURS["beam"], 0.8, slack=0.1)
    mesh = net.mesh
    t = np.linspace(0.0, 1.0, 2 * samples + 5)  # 16 chords per arc with 6 samples
    ef, es = mesh.edge_faces, mesh.edge_sides
    use0 = ef[:, 0] >= 0
    F = np.where(use0, ef[:, 0], ef[:, 1])
    S = np.where(use0, es[:, 0], es[:, 1])
    P, _ = ps.side_samples(F, S, np.broadcast_to(t, (len(F), len(t))))
    crease = net.crease_of_edge >= 0
    if members:
        segs = np.stack([P[~crease, :-1], P[~crease, 1:]], axis=2).reshape(-1, 2, 3)
        sc.add_segments(keep(segs), COLOURS["member"], 1.6, slack=0.05)
    if creases and crease.any():
        segs = np.stack([P[crease, :-1], P[crease, 1:]], axis=2).reshape(-1, 2, 3)
        sc.add_segments(keep(segs), COLOURS["crease"], 3.2, slack=0.05)
    if underlay is not None and not view:
        view = _view_showing(np.concatenate(cells), sc.quads[1] if len(sc.quads) > 1 else None)
    img = sc.image(size=size, **view)
    if path is not None:
        from .atomic import atomic_path
        with atomic_path(path, suffix=".png") as tmp:
            img.save(tmp, format="PNG", optimize=True)
    return img


def _view_showing(net_quads, underlay, size=(120, 80)) -> dict:
    """``{"azimuth", "elevation"}`` (degrees) from which most of ``net_quads`` is seen in front of
    ``underlay`` (the input it lies on may hide it: a strip on the inside of a torus): the default
    view, the views along and against the net's mean normal and three more azimuths, each
    rendered small and the net's visible pixels counted."""
    q = np.asarray(net_quads, dtype=float)
    n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]).sum(axis=0)
    cands = [(-55.0, 28.0)] + [(-55.0 + 90.0 * k, 28.0) for k in (1, 2, 3)]
    if np.linalg.norm(n) > 0:
        n = n / np.linalg.norm(n)
        for m in (n, -n):
            cands.append((math.degrees(math.atan2(m[1], m[0])), float(np.clip(math.degrees(math.asin(
                np.clip(m[2], -1.0, 1.0))), -85.0, 85.0))))
    mark = np.array([255, 0, 0], dtype=np.uint8)
    best, seen = cands[0], -1
    for az, el in cands:
        sc = Scene()
        sc.add_quads(q, tuple(mark), tuple(mark))
        if underlay is not None:
            sc.add_quads(underlay, (0, 0, 255), (0, 0, 255), behind=UNDERLAY_BEHIND)
        sc._shade = lambda g, qq, view, lights, sc=sc: np.broadcast_to(  # flat colours: count, do not shade
            np.asarray(sc.quad_style[g][0], dtype=np.uint8), (len(qq), 3)).copy()
        a = np.asarray(sc.image(size=size, azimuth=az, elevation=el, supersample=1))
        k = int(np.count_nonzero((a[..., 0] > 200) & (a[..., 2] < 60)))
        if k > seen:
            best, seen = (az, el), k
    return {"azimuth": float(best[0]), "elevation": float(best[1])}


def colour_ramp(x) -> np.ndarray:
    """``(k, 3)`` RGB colours for values ``x: (k,)`` in ``[0, 1]``: blue - cyan - yellow - red."""
    stops = np.array([[40, 70, 200], [60, 200, 220], [250, 230, 60], [220, 40, 30]], dtype=float)
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    f = (x - i)[:, None]
    return (1 - f) * stops[i] + f * stops[i + 1]


def render_deviation(net, face_values, path=None, *, samples: int = 6, size=(960, 640), unit: str = "",
                     **view):
    """Picture of ``net`` with every patch coloured by ``face_values: (m,)`` (e.g. the largest
    distance of the patch from the input surface, :class:`cyclidic_cad.remesh.Deviation`
    ``.face_max``), blue (0) to red (the maximum), with a colour bar labelled in ``unit``.
    Writes a PNG to ``path`` (atomically) if given; returns the ``PIL.Image``."""
    from PIL import ImageDraw
    sc = Scene()
    ps = net.patches
    v = np.asarray(face_values, dtype=float).reshape(-1)
    top = float(v.max()) if v.size and v.max() > 0 else 1.0
    col = colour_ramp(v / top)
    g = np.linspace(0, 1, samples + 1)
    P = ps.evaluate(g, g)
    cells = np.stack([P[:, :-1, :-1], P[:, 1:, :-1], P[:, 1:, 1:], P[:, :-1, 1:]], axis=3).reshape(len(ps), -1, 4, 3)
    k = cells.shape[1]
    sc.add_quads(cells.reshape(-1, 4, 3), np.repeat(col, k, axis=0), np.repeat(0.8 * col, k, axis=0))
    img = sc.image(size=size, **view)
    W, H = img.size
    draw = ImageDraw.Draw(img)
    x0, x1, y0 = int(0.1 * W), int(0.6 * W), H - 28
    ramp = colour_ramp(np.linspace(0, 1, x1 - x0))
    for i, c in enumerate(ramp):
        draw.line([(x0 + i, y0), (x0 + i, y0 + 10)], fill=tuple(int(a) for a in c))
    draw.text((x0, y0 - 14), "0", fill=(30, 30, 30))
    draw.text((x1 - 60, y0 - 14), f"{top:.3g} {unit}".strip(), fill=(30, 30, 30))
    draw.text((x1 + 10, y0 - 2), "distance from the input surface", fill=(30, 30, 30))
    if path is not None:
        from .atomic import atomic_path
        with atomic_path(path, suffix=".png") as tmp:
            img.save(tmp, format="PNG", optimize=True)
    return img
