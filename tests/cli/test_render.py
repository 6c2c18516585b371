"""The headless renderer: shading, hidden lines, a picture of the model and not of nothing."""
from __future__ import annotations

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, designs
from cyclidic_cad.render import COLOURS, Scene, render_model

SQUARE = np.array([[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]], float)


def _red_pixels(img):
    a = np.asarray(img, dtype=int)
    return int(((a[..., 0] > 170) & (a[..., 1] < 110) & (a[..., 2] < 110)).sum())


@pytest.mark.parametrize("z", [0.5, -0.5])
def test_lines_behind_the_surface_are_hidden(z):
    sc = Scene()
    sc.add_quads(SQUARE)
    sc.add_segments(np.array([[[-0.5, 0.0, z], [0.5, 0.0, z]]]), COLOURS["crease"], 3.0)
    same_side = sc.image(size=(200, 160), elevation=89.9 * np.sign(z))
    other_side = sc.image(size=(200, 160), elevation=-89.9 * np.sign(z))
    assert _red_pixels(same_side) > 50
    assert _red_pixels(other_side) == 0


def test_front_and_back_faces_differ():
    sc = Scene()
    sc.add_quads(SQUARE)
    top = np.asarray(sc.image(size=(64, 64), elevation=89.9))[32, 32]
    bottom = np.asarray(sc.image(size=(64, 64), elevation=-89.9))[32, 32]
    assert np.abs(top.astype(int) - bottom.astype(int)).sum() > 60


def test_empty_scene_is_refused():
    with pytest.raises(ValueError):
        Scene().image(size=(10, 10))


def test_model_fills_the_frame_and_shows_its_creases(tmp_path):
    spec = designs.build("four_patch_crease").spec
    net = CyclidicNet(spec.mesh, spec.frame, spec.creases)
    img = render_model(net, tmp_path / "m.png", size=(320, 240))
    a = np.asarray(img, dtype=float)
    covered = np.any(np.abs(a - np.array(COLOURS["background"])) > 12, axis=2).mean()
    assert 0.1 < covered < 0.9 and a.mean(axis=2).var() > 100
    assert _red_pixels(img) > 20
    assert (tmp_path / "m.png").stat().st_size > 1000


def _long_strip_and_tile():
    """A long strip tilted along x (z from +5 at x=-10 to -5 at x=10) and a small tile above
    its low end (z=-3 at x in [7, 9]): seen from above the tile is in front, although its mean
    depth is farther than the strip's (painter's order draws the strip last, over the tile)."""
    strip = np.array([[[-10, -1, 5], [10, -1, -5], [10, 1, -5], [-10, 1, 5]]], float)
    tile = np.array([[[7, -0.5, -3], [9, -0.5, -3], [9, 0.5, -3], [7, 0.5, -3]]], float)
    sc = Scene()
    sc.add_quads(strip, front=(0, 0, 255), back=(0, 0, 255))
    sc.add_quads(tile, front=(255, 0, 0), back=(255, 0, 0))
    return sc


def _column_of(sc, x, width):
    """The picture column of ``x`` seen from above (azimuth -90: x to the right) when the x
    extent sets the scale (6 % margins)."""
    x0, x1 = sc.bounds()[0][0], sc.bounds()[1][0]
    return int(round((x - x0) / (x1 - x0) * width * 0.88 + width * 0.06))


def test_depth_buffer_is_right_where_painters_order_is_wrong():
    sc = _long_strip_and_tile()
    size = (200, 100)
    col = _column_of(sc, 8.0, size[0])
    z = np.asarray(sc.image(size=size, azimuth=-90.0, elevation=90.0, supersample=1), dtype=int)
    p = np.asarray(sc.image(size=size, azimuth=-90.0, elevation=90.0, supersample=1, method="painter"), dtype=int)
    # the tile's centre (x=8) seen from above: red with the depth buffer, covered by the strip
    # (blue) in painter's order
    assert z[size[1] // 2, col, 0] > 150 and z[size[1] // 2, col, 2] < 60
    assert p[size[1] // 2, col, 2] > 100 and p[size[1] // 2, col, 0] < 60
    # seen from below the strip hides the tile everywhere: no red pixel
    below = np.asarray(sc.image(size=size, azimuth=-90.0, elevation=-90.0, supersample=1), dtype=int)
    assert not np.any((below[..., 0] > 150) & (below[..., 2] < 80))


def test_crossing_strips_hide_each_other_where_they_are_behind():
    """Two long strips crossing in an X, each in front over one half (they intersect along the
    line x = 0): from above, the red strip shows on the side where it is higher, the blue on
    the other; painter's order can only show one of them on top over the crossing."""
    red = np.array([[[-10, -0.5, 1], [10, -0.5, -1], [10, 0.5, -1], [-10, 0.5, 1]]], float)
    blue = np.array([[[-10, -0.5, -1], [10, -0.5, 1], [10, 0.5, 1], [-10, 0.5, -1]]], float)
    sc = Scene()
    sc.add_quads(red, front=(255, 0, 0), back=(255, 0, 0))
    sc.add_quads(blue, front=(0, 0, 255), back=(0, 0, 255))
    a = np.asarray(sc.image(size=(200, 60), azimuth=-90.0, elevation=90.0, supersample=1), dtype=int)
    row = a[30]
    redish = (row[:, 0] > 2 * row[:, 2] + 30)
    blueish = (row[:, 2] > 2 * row[:, 0] + 30)
    left, right = slice(20, 90), slice(110, 180)
    assert redish[left].all() and blueish[right].all()


def test_depth_buffer_keeps_the_look_of_the_painter_picture():
    """The two renderers on a curved model without overlap problems: the same pixels covered
    (within 2 % of the frame) and the same mean colour of the covered pixels (within 6 levels)."""
    spec = designs.build("four_patch_crease").spec
    net = CyclidicNet(spec.mesh, spec.frame, spec.creases)
    import cyclidic_cad.render as R
    out = {}
    for method in ("zbuffer", "painter"):
        orig = R.Scene.image
        R.Scene.image = lambda self, *a, _m=method, **k: orig(self, *a, method=_m, **k)
        try:
            out[method] = np.asarray(render_model(net, size=(240, 180)), dtype=float)
        finally:
            R.Scene.image = orig
    bg = np.array(COLOURS["background"])
    cov = {m: np.any(np.abs(a - bg) > 12, axis=2) for m, a in out.items()}
    assert abs(cov["zbuffer"].mean() - cov["painter"].mean()) < 0.02
    assert (cov["zbuffer"] != cov["painter"]).mean() < 0.03
    both = cov["zbuffer"] & cov["painter"]
    assert np.abs(out["zbuffer"][both].mean(axis=0) - out["painter"][both].mean(axis=0)).max() < 6.0


def test_per_quad_colours_are_kept():
    """``add_quads`` with ``(k, 3)`` colours: two side-by-side squares in their own colours."""
    q = np.array([[[-2, -1, 0], [0, -1, 0], [0, 1, 0], [-2, 1, 0]], [[0, -1, 0], [2, -1, 0], [2, 1, 0], [0, 1, 0]]],
                 float)
    cols = np.array([[250, 0, 0], [0, 250, 0]], float)
    sc = Scene()
    sc.add_quads(q, cols, cols)
    a = np.asarray(sc.image(size=(120, 60), azimuth=-90.0, elevation=90.0), dtype=int)
    left, right = a[30, 30], a[30, 90]
    assert left[0] > 3 * left[1] and right[1] > 3 * right[0]
