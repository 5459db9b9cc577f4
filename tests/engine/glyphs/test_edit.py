"""Outline edits: one point moved, scale/slant/weight of the whole glyph."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen

from fontsession.engine.glyphs.edit import move_point, transform
from fontsession.engine.glyphs.outline import Outline
from fontsession.engine.glyphs.points import outline_points
from fontsession.errors import GlyphError


def square(x0=0.0, y0=0.0, size=100.0):
    return [
        ("moveTo", ((x0, y0),)),
        ("lineTo", ((x0 + size, y0),)),
        ("lineTo", ((x0 + size, y0 + size),)),
        ("lineTo", ((x0, y0 + size),)),
        ("closePath", ()),
    ]


def ring_outline():
    """A 100-unit square with a 60-unit square hole: the stroke is 20 units wide."""
    inner = [
        ("moveTo", ((20.0, 20.0),)),
        ("lineTo", ((20.0, 80.0),)),
        ("lineTo", ((80.0, 80.0),)),
        ("lineTo", ((80.0, 20.0),)),
        ("closePath", ()),
    ]
    return Outline(tuple(square() + inner), 120.0)


def area(outline) -> float:
    pen = AreaPen()
    outline.draw(pen)
    return abs(pen.value)


def bounds(outline):
    pen = BoundsPen(None)
    outline.draw(pen)
    return pen.bounds


def test_move_point_moves_that_point_only():
    o = ring_outline()
    moved = move_point(o, 1, 2, 5.0, -3.0)
    before, after = outline_points(o), outline_points(moved)
    assert after[1][0][2].tolist() == [85.0, 77.0]
    changed = [(c, i) for c in range(2) for i in range(4) if not np.array_equal(before[c][0][i], after[c][0][i])]
    assert changed == [(1, 2)]
    # the hole's corner (80, 80) moved to (85, 77): the triangle it spans with its
    # neighbours (20, 80) and (80, 20) grew from 1800 to ½·|65·(−60) − (−3)·60| = 1860
    assert area(moved) == pytest.approx(area(o) - 60.0, abs=1e-9)


@pytest.mark.parametrize(
    "contour, index, message", [(2, 0, "no contour 2"), (0, 4, "contour 0 has no point 4"), (-1, 0, "no contour -1")]
)
def test_move_point_out_of_range(contour, index, message):
    with pytest.raises(GlyphError, match=message):
        move_point(ring_outline(), contour, index, 1.0, 1.0)


def test_scale_and_slant():
    o = ring_outline()
    scaled = transform(o, (1.5, 0.5))
    assert area(scaled) == pytest.approx(0.75 * area(o))
    assert bounds(scaled) == pytest.approx((0, 0, 150, 50))
    assert scaled.advance == pytest.approx(180.0)
    slanted = transform(o, slant=20)
    assert area(slanted) == pytest.approx(area(o))  # a shear keeps the area
    x0, y0, x1, y1 = bounds(slanted)
    assert x1 == pytest.approx(100 + 100 * math.tan(math.radians(20)))
    assert (x0, y0, y1) == pytest.approx((0, 0, 100))


def test_weight_thickens_and_thins_every_stroke():
    o = ring_outline()
    heavy = transform(o, weight=10)  # 5 units more on every side
    assert bounds(heavy) == pytest.approx((-5, -5, 105, 105), abs=0.01)
    assert area(heavy) == pytest.approx(110**2 - 50**2, rel=1e-3)
    light = transform(o, weight=-10)
    assert bounds(light) == pytest.approx((5, 5, 95, 95), abs=0.01)
    assert area(light) == pytest.approx(90**2 - 70**2, rel=1e-3)


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"weight": -40}, "nothing of the outline|no area"),
        ({"scale": (0.0, 1.0)}, "collapses"),
        ({"slant": 85}, "slant"),
        ({"scale": (float("nan"), 1.0)}, "not finite"),
    ],
)
def test_degenerate_transforms_raise(kw, message):
    with pytest.raises(GlyphError, match=message):
        transform(ring_outline(), **kw)


def test_edits_draw_into_any_pen():
    rec = RecordingPen()
    transform(ring_outline(), (2.0, 2.0)).draw(rec)
    assert rec.value[0] == ("moveTo", ((0.0, 0.0),)) and rec.value[2] == ("lineTo", ((200.0, 200.0),))
