"""Sub-cell drawing: dots compose into the right characters and styles; text fills where the glyphs are."""

import numpy as np

from fontsession.tui.raster import (
    WATERFALL_MIN_EM,
    Dots,
    HiResMode,
    View,
    text_coverage,
    text_layout,
    text_mask,
    waterfall,
)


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
    assert [(c, x) for c, x, _, _ in lay.placed] == [("A", 0.0), ("B", 600.0)]
    assert lay.width == 1000.0


def _bands(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (first, last) rows of every run of rows with ink."""
    rows = mask.any(axis=1)
    out, start = [], None
    for y, on in enumerate(rows.tolist() + [False]):
        if on and start is None:
            start = y
        elif not on and start is not None:
            out.append((start, y - 1))
            start = None
    return out


def test_a_short_text_falls_in_a_waterfall_of_smaller_lines_where_there_is_room():
    bar = [np.array([[100, 0], [500, 0], [500, 700], [100, 700]], float)]  # one square-ish glyph
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"I": 600}}
    glyphs, choices = {"I": bar}, (("II",),)
    plain = text_mask(glyphs, metrics, 240, 600, choices)
    fall = text_mask(glyphs, metrics, 240, 600, choices, flow=True)
    assert len(_bands(plain)) == 1
    bands = _bands(fall)
    # the width less its side margins sets the first line: 204 + 143 + 100 + 70 + 49 + 34 px of
    # 600, and the next (24) does not fit
    assert len(bands) == 6
    heights = [b - a + 1 for a, b in bands]
    # the first line as large as without the waterfall; each next one about 0.7 of the one above
    assert abs(heights[0] - (_bands(plain)[0][1] - _bands(plain)[0][0] + 1)) <= 1  # (pixel phase)
    for above, below in zip(heights, heights[1:]):
        assert 0.6 < below / above < 0.8
    # every line's ink is narrower than the one above, and all of it inside the picture
    widths = [np.flatnonzero(fall[a : b + 1].any(axis=0)).size for a, b in bands]
    assert all(w2 < w1 for w1, w2 in zip(widths, widths[1:]))
    # no line smaller than the readable em
    assert heights[-1] >= 0.7 * WATERFALL_MIN_EM - 1  # the glyph is 0.7 em tall


def test_no_waterfall_where_the_text_fills_the_room():
    bar = [np.array([[100, 0], [500, 0], [500, 700], [100, 700]], float)]
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"I": 600}}
    glyphs, choices = {"I": bar}, (("IIIIIIII",),)
    # a wide, short box: the line is set by its height and leaves no room below
    assert np.array_equal(
        text_mask(glyphs, metrics, 600, 40, choices), text_mask(glyphs, metrics, 600, 40, choices, flow=True)
    )
    assert waterfall(("IIIIIIII",), metrics, 600, 40, 0.04) is None


def _ring(n: int) -> list[np.ndarray]:
    """An O: a square outline and its square counter (clockwise), each of ``n`` points a side."""
    t = np.linspace(0, 1, n, endpoint=False)

    def square(x0, y0, x1, y1):
        sides = [
            np.c_[x0 + (x1 - x0) * t, np.full(n, y0)],
            np.c_[np.full(n, x1), y0 + (y1 - y0) * t],
            np.c_[x1 - (x1 - x0) * t, np.full(n, y1)],
            np.c_[np.full(n, x0), y1 - (y1 - y0) * t],
        ]
        return np.vstack(sides)

    return [square(100, 0, 600, 700), square(250, 200, 450, 500)[::-1]]


def test_the_counters_of_a_long_line_stay_empty():
    """FreeType takes so many points at once: a line is drawn in several passes, and a glyph is
    never split across two (its counter, drawn alone, would be filled)."""
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"O": 700}}
    glyphs = {"O": _ring(333)}  # 2664 points a glyph: a pass holds seven and a half
    cov = text_coverage(glyphs, metrics, 1400, 100, choices=(("O" * 20,),))
    ink = cov > 0.5
    cols = ink.any(axis=0).astype(int)
    starts = np.flatnonzero(np.diff(np.r_[0, cols]) == 1)
    ends = np.flatnonzero(np.diff(np.r_[cols, 0]) == -1) + 1
    assert len(starts) == 20  # twenty glyphs, apart
    for a, b in zip(starts, ends):
        rows = np.flatnonzero(ink[:, (a + b) // 2])
        top, bottom = rows.min(), rows.max()
        assert cov[(top + bottom) // 2, (a + b) // 2] < 0.05  # the middle of the counter: no ink
        assert ink[(top + bottom) // 2, a + 1]  # the stem beside it is ink


def test_the_coverage_is_freetypes_own_as_a_pen_draws_it():
    """The preview's picture goes to FreeType as arrays: it must be the very bitmap fontTools'
    FreeTypePen makes of the same polygons, point by point (a glyph with a counter, glyphs
    set in a waterfall at several sizes, one glyph missing)."""
    from fontTools.pens.freetypePen import FreeTypePen

    from fontsession.tui.raster import best_lines

    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"O": 700, "I": 300}}
    glyphs = {"O": _ring(40), "I": [np.array([[100.0, 0], [200, 0], [200, 700], [100, 700]])]}
    for size, choices, flow in (((640, 120), (("OIO xOI",),), False), ((300, 200), (("IO",),), True)):
        width, height = size
        got = text_coverage(glyphs, metrics, width, height, choices, flow)
        _lines, lay, s = best_lines(glyphs, metrics, width, height, choices, flow)
        dx, dy = (width - lay.width * s) / 2, (height - lay.height * s) / 2
        pen = FreeTypePen(None)
        for ch, x, base, k in lay.placed:
            for p in glyphs.get(ch, ()):
                px = (p[:, 0] * k + x) * s + dx
                py = height - (dy - (p[:, 1] * k + base) * s)
                pen.moveTo((float(px[0]), float(py[0])))
                for u, v in zip(px[1:], py[1:]):
                    pen.lineTo((float(u), float(v)))
                pen.closePath()
        want = pen.array(width=width, height=height)
        assert got.shape == (height, width) and got.max() > 0.99
        assert np.array_equal(got, want)


def test_a_sixel_picture_decodes_to_its_levels():
    """Every pixel of a Sixel picture is painted in its own level's colour, whatever its runs:
    long ones (``!N``), short ones, a pass ending in empty sixels, a last band of fewer than
    six rows (decoded by the tests' own reader, vt.py)."""
    from vt import decode_sixel

    from fontsession.tui.raster import grey_palette, sixel

    palette = grey_palette((20, 20, 20), (250, 250, 247))
    as_sent = np.array([[round(round(v * 100 / 255) * 255 / 100) for v in c] for c in palette])
    rng = np.random.default_rng(3)
    pictures = [np.zeros((1, 1), dtype=np.uint8), np.full((6, 9), 15, dtype=np.uint8)]
    for h, w in ((7, 30), (20, 64), (13, 5), (2, 200)):
        a = rng.integers(0, 16, size=(h, w)).astype(np.uint8)
        a[:, w // 3 : w // 2] = 0  # long runs of paper
        a[h // 2 :, : w // 4] = 9  # and of one grey
        a[:, -3:] = 15  # every pass but ink's ends early
        pictures.append(a)
    for a in pictures:
        data = sixel(a, palette)
        assert data.startswith("\x1bP") and data.endswith("\x1b\\")
        rgb, painted = decode_sixel(data[2:-2])
        assert rgb.shape[:2] == a.shape and painted.all()
        assert np.array_equal(rgb, as_sent[a])


def test_a_line_that_fills_the_width_keeps_off_both_sides():
    """Set as large as the width allows, a line of glyphs whose ink fills their advances still
    leaves the side margin on the left and on the right (it touched the frame in the compare
    view), centred; the height-limited case is not made any smaller."""
    from fontsession.tui.raster import SIDE_MARGIN

    box = [np.array([[0.0, 0], [500, 0], [500, 700], [0, 700]])]  # ink from edge to edge of its advance
    metrics = {"units_per_em": 1000, "ascender": 800, "descender": -200, "advances": {"H": 500}}
    for width in (200, 333, 1000):
        for cover in (
            text_mask({"H": box}, metrics, width, 100, (("HHHHHHHHHH",),)) > 0,
            text_coverage({"H": box}, metrics, width, 100, (("HHHHHHHHHH",),)) > 0.5,
        ):
            cols = np.flatnonzero(cover.any(axis=0))
            left, right = cols.min(), width - 1 - cols.max()
            assert left >= int(width * SIDE_MARGIN) and right >= int(width * SIDE_MARGIN)
            assert abs(left - right) <= 1
    tall = text_mask({"H": box}, metrics, 1000, 60, (("HH",),))  # the height decides: as before
    rows = np.flatnonzero(tall.any(axis=1))
    assert rows.max() - rows.min() + 1 >= int(60 * 0.7 / 1.05) - 1
