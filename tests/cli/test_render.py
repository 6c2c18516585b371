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
