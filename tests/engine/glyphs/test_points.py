"""Outline point lists: what move-point and assign index, for every contour form."""

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from helpers import FONTS

from fontsession.engine.glyphs.outline import Outline, open_font
from fontsession.engine.glyphs.points import contour_polyline, outline_points, with_points
from fontsession.errors import GlyphError

SQUARE = [("moveTo", ((0, 0),)), ("lineTo", ((1, 0),)), ("lineTo", ((1, 1),)), ("lineTo", ((0, 1),)), ("closePath", ())]
#: A TrueType circle: four off-curve points, no on-curve point at all.
OFF_CIRCLE = [("qCurveTo", ((1, 0), (1, 1), (0, 1), (0, 0), None)), ("closePath", ())]
#: A closing cubic that ends on the start point (the start is not repeated).
CUBIC_CLOSED = [("moveTo", ((0, 0),)), ("lineTo", ((2, 0),)), ("curveTo", ((2, 1), (1, 2), (0, 0))), ("closePath", ())]


def area(commands):
    pen = AreaPen()
    for op, pts in commands:
        getattr(pen, op)(*pts)
    return pen.value


def test_lines_list_each_corner_once():
    ((pts, on),) = outline_points(SQUARE)
    assert pts.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert on.all()


def test_all_off_curve_contour_lists_only_off_curve_points():
    ((pts, on),) = outline_points(OFF_CIRCLE)
    assert len(pts) == 4 and not on.any()


def test_closing_point_is_not_repeated():
    ((pts, on),) = outline_points(CUBIC_CLOSED)
    assert len(pts) == 4  # (0,0) (2,0) and two off-curve points
    assert on.tolist() == [True, True, False, False]


@pytest.mark.parametrize("commands", [SQUARE, OFF_CIRCLE, CUBIC_CLOSED])
def test_with_points_round_trips_and_moves_exactly_one_point(commands):
    contours = [p for p, _ in outline_points(commands)]
    assert area(with_points(commands, contours)) == pytest.approx(area(commands))
    moved = [c.copy() for c in contours]
    moved[0][1] += (0.5, 0.0)
    again = outline_points(with_points(commands, moved))
    diff = np.abs(again[0][0] - contours[0]).sum(axis=1)
    assert np.flatnonzero(diff).tolist() == [1]


def test_moving_the_start_point_moves_the_closing_segment_too():
    contours = [p for p, _ in outline_points(CUBIC_CLOSED)]
    contours[0][0] = (-1.0, 0.0)
    cmds = with_points(CUBIC_CLOSED, contours)
    assert cmds[0] == ("moveTo", ((-1.0, 0.0),))
    assert cmds[2][1][-1] == (-1.0, 0.0)  # the closing cubic ends at the moved start


def test_real_glyph_round_trip_keeps_the_outline():
    o = open_font(FONTS / "lora-latin-400-normal.woff2").outline("g")
    contours = [p for p, _ in outline_points(o)]
    o2 = with_points(o, contours)
    assert isinstance(o2, Outline) and o2 == o


def test_with_points_rejects_wrong_shapes_and_nan():
    contours = [p for p, _ in outline_points(SQUARE)]
    with pytest.raises(GlyphError):
        with_points(SQUARE, [contours[0][:3]])
    bad = contours[0].copy()
    bad[2] = (np.nan, 0)
    with pytest.raises(GlyphError):
        with_points(SQUARE, [bad])


def test_contour_polyline_follows_the_stretch_between_two_points():
    line = contour_polyline(SQUARE, 0, 1, 2)  # the right side
    assert np.allclose(line[:, 0], 1.0)
    assert line[:, 1].min() == pytest.approx(0) and line[:, 1].max() == pytest.approx(1)
    wrap = contour_polyline(SQUARE, 0, 3, 1)  # left side, then bottom (walks forward, wraps)
    assert {tuple(p) for p in np.round(wrap, 6)} >= {(0.0, 1.0), (0.0, 0.0), (1.0, 0.0)}
    arc = contour_polyline(OFF_CIRCLE, 0, 0, 1)  # part of the quadratic circle
    r = np.linalg.norm(arc - 0.5, axis=1)
    assert np.all(r > 0.45) and np.all(r < 0.75)  # on the curve, not through the middle
    with pytest.raises(GlyphError):
        contour_polyline(SQUARE, 1, 0, 1)
    with pytest.raises(GlyphError):
        contour_polyline(SQUARE, 0, 0, 9)
