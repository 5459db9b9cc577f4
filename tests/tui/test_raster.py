"""Sub-cell drawing: dots compose into the right characters and styles; text fills where the glyphs are."""

import numpy as np

from fontsession.tui.raster import Dots, HiResMode, View, text_layout, text_mask


def test_braille_cell_from_dots():
    d = Dots(2, 1, HiResMode.BRAILLE)
    d.plot([[0.5, 0.5], [1.5, 3.5]], "red")  # dot 1 and dot 8 of the first cell
    chars, styles = d.cells()
    assert chars[0][0] == "\u2881" and chars[0][1] == " "  # ⢁ = dots 1 + 8
    assert styles[0][0] == "red" and styles[0][1] == ""


def test_topmost_layer_styles_the_cell_and_all_dots_show():
    d = Dots(1, 1, HiResMode.QUADRANT)
    d.plot([[0.5, 0.5]], "red")
    d.plot([[1.5, 1.5]], "blue")
    chars, styles = d.cells()
    assert chars[0][0] == "▚" and styles[0][0] == "blue"


def test_segments_are_connected():
    d = Dots(10, 5, HiResMode.BRAILLE)
    d.segments([[0.5, 0.5]], [[19.5, 19.5]], "x")
    ys, xs = np.nonzero(d.labels >= 0)
    assert len(xs) >= 20
    assert set(range(20)) <= set(xs.tolist()) and set(range(20)) <= set(ys.tolist())


def test_view_round_trip():
    v = View(0, 0, 500, 700, 30, 20)
    p = np.array([250.0, 350.0])
    dots = v.to_dots(p)
    sx, sy = v.dot_size
    back = v.from_cell(dots[0] / sx - 0.5, dots[1] / sy - 0.5)
    assert np.allclose(back, p)
    # y up in font units is down on screen
    assert v.to_dots([0, 700])[1] < v.to_dots([0, 0])[1]


def test_text_mask_fills_inside_glyphs_only():
    square = [np.array([[100, 0], [600, 0], [600, 700], [100, 700]], float)]
    hole = square + [np.array([[250, 200], [250, 500], [450, 500], [450, 200]], float)]  # clockwise: a counter
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"I": 700, "O": 700}}
    full = text_mask({"I": square}, metrics, 70, 100, choices=(("I",),))
    ring = text_mask({"O": hole}, metrics, 70, 100, choices=(("O",),))
    assert full.sum() > 0 and ring.sum() > 0
    assert ring.sum() < full.sum() * 0.9  # the counter is empty (nonzero rule)
    ys, xs = np.nonzero(full)
    cy, cx = int(ys.mean()), int(xs.mean())
    assert full[cy, cx] and not ring[cy, cx]


def test_layout_uses_advances():
    lay = text_layout(["AB"], {"units_per_em": 1000, "advances": {"A": 600, "B": 400}})
    assert [(c, x) for c, x, _ in lay.placed] == [("A", 0.0), ("B", 600.0)]
    assert lay.width == 1000.0
