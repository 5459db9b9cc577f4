"""Tests for fontsession.engine.glyphs.svg_import: an SVG drawing → Outline."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
try:  # the package may not be installed into the venv
    import fontsession  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(ROOT))

from helpers import svg  # noqa: E402

from fontsession.engine.glyphs.outline import Outline, polygons, signed_area  # noqa: E402
from fontsession.engine.glyphs.svg_import import load_svg  # noqa: E402
from fontsession.errors import FontFileError, FontsessionError, GlyphError  # noqa: E402


def approx_bounds(o: Outline, expected, tol=1e-6):
    b = o.bounds()
    assert b is not None
    assert np.allclose(b, expected, atol=tol), (b, expected)


# --------------------------------------------------------------------------
# frames and units
# --------------------------------------------------------------------------


def test_square_is_unit_height(tmp_path):
    o = load_svg(svg(tmp_path, '<path d="M20 30 H60 V70 H20 Z"/>'))
    assert isinstance(o, Outline)
    # baseline at the ink bottom, cap height = ink height; 10 % side bearings
    approx_bounds(o, (0.1, 0.0, 1.1, 1.0))
    assert o.advance == pytest.approx(1.2)
    assert o.area() == pytest.approx(1.0)
    assert o.contour_count == 1
    # y is flipped, and outer contours come out counter-clockwise (y up)
    (poly,) = polygons(o)
    assert signed_area(poly) > 0


def test_y_is_flipped(tmp_path):
    # a triangle whose wide side is at the top of the SVG (small y)
    o = load_svg(svg(tmp_path, '<path d="M0 0 L100 0 L50 100 Z"/>'))
    (poly,) = polygons(o)
    top = poly[poly[:, 1] > 0.99]
    bottom = poly[poly[:, 1] < 0.01]
    assert np.ptp(top[:, 0]) == pytest.approx(1.0)  # the wide side is at the top
    assert len(bottom) == 1


def test_cap_height_scales_y_extent(tmp_path):
    # viewBox 100 high → 10 units per SVG unit; the square is 40 → 400 em units
    p = svg(tmp_path, '<path d="M20 30 H60 V70 H20 Z"/>')
    o = load_svg(p, cap_height=800)
    approx_bounds(o, (0.05, 0.0, 0.55, 0.5))
    assert o.advance == pytest.approx(0.6)
    o2 = load_svg(p, cap_height=400)
    approx_bounds(o2, (0.1, 0.0, 1.1, 1.0))


def test_width_height_without_viewbox(tmp_path):
    body = '<rect x="0" y="0" width="50" height="50"/>'
    p = svg(tmp_path, body, attrs='width="200px" height="200px"')
    o = load_svg(p, cap_height=500)  # 50 of 200 → 250 em units
    approx_bounds(o, (0.05, 0.0, 0.55, 0.5))


def test_group_transform_applied(tmp_path):
    body = '<g transform="translate(10,20) scale(2,3)"><path d="M0 0 H10 V10 H0 Z"/></g><path d="M0 0 H10 V10 H0 Z"/>'
    o = load_svg(svg(tmp_path, body), cap_height=500)  # 1 SVG unit = 10 em
    # ink: x 0..30, y (SVG) 0..50 → 50 * 10 / 500 = 1 cap high
    b = o.bounds()
    assert b[3] - b[1] == pytest.approx(1.0)
    assert b[2] - b[0] == pytest.approx(30 * 10 / 500)
    # scaled square (20 x 30) + unit square (10 x 10), disjoint
    assert o.area() == pytest.approx((20 * 30 + 10 * 10) * 100 / 500**2)
    assert o.contour_count == 2


def test_nested_and_element_transforms(tmp_path):
    body = (
        '<g transform="translate(50 0)"><g transform="rotate(90)">'
        '<rect width="10" height="40" transform="matrix(1 0 0 1 0 -10)"/></g></g>'
    )
    # rotate(90): (x, y) → (-y, x): rect x 0..10, y -10..30 → x -30..10, y 0..10
    o = load_svg(svg(tmp_path, body), cap_height=100)  # 1 SVG unit = 10 em = 0.1 cap
    b = o.bounds()
    assert b[2] - b[0] == pytest.approx(4.0)
    assert b[3] - b[1] == pytest.approx(1.0)


def test_skew_transform(tmp_path):
    o = load_svg(svg(tmp_path, '<rect width="10" height="10" transform="skewX(45)"/>'))
    b = o.bounds()
    assert b[2] - b[0] == pytest.approx(2.0)  # skewed by its own height
    assert o.area() == pytest.approx(1.0)


# --------------------------------------------------------------------------
# shapes
# --------------------------------------------------------------------------


@pytest.mark.parametrize("rule,inner", [
    ("evenodd", "M30 30 H70 V70 H30 Z"),  # same direction, even-odd
    ("nonzero", "M30 30 V70 H70 V30 Z"),  # opposite direction, nonzero
])  # fmt: skip
def test_ring_one_path_two_subpaths(tmp_path, rule, inner):
    d = "M10 10 H90 V90 H10 Z " + inner
    o = load_svg(svg(tmp_path, f'<path fill-rule="{rule}" d="{d}"/>'))
    assert o.contour_count == 2
    assert o.area() == pytest.approx(1.0 - 0.5**2)
    outer, hole = sorted(polygons(o), key=lambda p: -abs(signed_area(p)))
    assert signed_area(outer) > 0 > signed_area(hole)


def test_same_direction_nonzero_fills_the_hole(tmp_path):
    d = "M10 10 H90 V90 H10 Z M30 30 H70 V70 H30 Z"
    o = load_svg(svg(tmp_path, f'<path d="{d}"/>'))
    assert o.contour_count == 1
    assert o.area() == pytest.approx(1.0)


def test_fill_rule_from_style(tmp_path):
    d = "M10 10 H90 V90 H10 Z M30 30 H70 V70 H30 Z"
    o = load_svg(svg(tmp_path, f'<g style="fill-rule:evenodd"><path d="{d}"/></g>'))
    assert o.contour_count == 2


def test_rect(tmp_path):
    o = load_svg(svg(tmp_path, '<rect x="10" y="10" width="80" height="40"/>'))
    approx_bounds(o, (0.2, 0.0, 2.2, 1.0))
    assert o.area() == pytest.approx(2.0)


def test_rounded_rect(tmp_path):
    o = load_svg(svg(tmp_path, '<rect width="40" height="40" rx="10"/>'))
    # 1 x 1 square minus four corners of (0.25² - π 0.25² / 4)
    expected = 1.0 - 4 * (0.25**2 - math.pi * 0.25**2 / 4)
    assert o.area() == pytest.approx(expected, rel=1e-3)


def test_circle_area(tmp_path):
    o = load_svg(svg(tmp_path, '<circle cx="50" cy="50" r="30"/>'), cap_height=600)
    r = 300 / 600  # 30 SVG units = 300 em units = 0.5 cap
    assert o.area() == pytest.approx(math.pi * r * r, rel=0.01)
    approx_bounds(o, (0.1, 0.0, 1.1, 1.0), tol=1e-3)


def test_ellipse(tmp_path):
    o = load_svg(svg(tmp_path, '<ellipse cx="50" cy="50" rx="40" ry="20"/>'))
    # ink height 40 → cap; rx = 1, ry = 0.5 cap
    assert o.area() == pytest.approx(math.pi * 1.0 * 0.5, rel=0.01)


def test_polygon(tmp_path):
    o = load_svg(svg(tmp_path, '<polygon points="0,100 50,0 100,100"/>'))
    assert o.area() == pytest.approx(0.5)
    assert o.advance == pytest.approx(1.2)


def test_shapes_united(tmp_path):
    body = '<rect width="60" height="20"/><rect x="20" width="20" height="60"/>'
    o = load_svg(svg(tmp_path, body))  # a T: 60x20 bar + 20x40 stem below
    assert o.contour_count == 1
    assert o.area() == pytest.approx((60 * 20 + 20 * 40) / 60**2)


def test_fill_none_ignored(tmp_path):
    body = (
        '<rect width="10" height="10"/>'
        '<rect x="50" width="50" height="100" fill="none" stroke="black"/>'
        '<circle cx="80" cy="80" r="20" style="fill: none; stroke: red"/>'
        '<g fill="none"><rect y="50" width="50" height="50"/></g>'
        '<defs><rect id="d" width="100" height="100"/></defs>'
    )
    o = load_svg(svg(tmp_path, body))
    approx_bounds(o, (0.1, 0.0, 1.1, 1.0))
    assert o.area() == pytest.approx(1.0)


def test_fill_none_from_stylesheet(tmp_path):
    body = (
        "<style>.st0{fill:none;stroke:#000} rect.solid { fill: #000 }</style>"
        '<rect class="st0" width="100" height="100"/>'
        '<rect class="solid st0" width="10" height="20"/>'
    )
    o = load_svg(svg(tmp_path, body))
    approx_bounds(o, (0.05, 0.0, 0.55, 1.0))


def test_use_element(tmp_path):
    body = '<defs><rect id="b" width="10" height="10"/></defs><use href="#b"/><use href="#b" x="20"/>'
    o = load_svg(svg(tmp_path, body))
    assert o.contour_count == 2
    assert o.area() == pytest.approx(2.0)


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------


def one_line(exc: FontsessionError, path: Path) -> str:
    text = str(exc)
    assert "\n" not in text
    assert path.name in text
    return text


def test_open_path_raises(tmp_path):
    p = svg(tmp_path, '<path id="stem" d="M10 10 L90 10 L90 90"/>', name="open.svg")
    with pytest.raises(GlyphError) as info:
        load_svg(p)
    text = one_line(info.value, p)
    assert "open" in text and "stem" in text


def test_open_subpath_among_closed_raises(tmp_path):
    body = '<path d="M0 0 H10 V10 H0 Z"/><path d="M0 0 H10 V10 H0 Z M20 20 L30 30 L20 30"/>'
    p = svg(tmp_path, body, name="mixed.svg")
    with pytest.raises(GlyphError) as info:
        load_svg(p)
    text = one_line(info.value, p)
    assert "open" in text and "<path> no. 2" in text and "subpath 2" in text


def test_path_without_z_but_returning_to_start_is_closed(tmp_path):
    o = load_svg(svg(tmp_path, '<path d="M0 0 L10 0 L10 10 L0 10 L0 0"/>'))
    assert o.area() == pytest.approx(1.0)


@pytest.mark.parametrize(
    "body,name",
    [
        ("", "empty.svg"),
        ('<path d="M0 0 L10 10" fill="none" stroke="black"/>', "s.svg"),
    ],
    ids=["empty", "only-strokes"],
)
def test_svg_without_filled_path_raises(tmp_path, body, name):
    p = svg(tmp_path, body, name=name)
    with pytest.raises(GlyphError) as info:
        load_svg(p)
    assert "no filled path" in one_line(info.value, p)


@pytest.mark.parametrize(
    "text,name",
    [
        ("this is not a drawing\n", "notes.svg"),
        ("<html><body/></html>", "page.svg"),
    ],
    ids=["text-file", "xml-but-not-svg"],
)
def test_file_that_is_not_svg_raises(tmp_path, text, name):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    with pytest.raises(FontFileError) as info:
        load_svg(p)
    assert "not an SVG" in one_line(info.value, p)


def test_missing_and_empty_file_raise(tmp_path):
    p = tmp_path / "nothere.svg"
    with pytest.raises(FontFileError) as info:
        load_svg(p)
    one_line(info.value, p)
    q = tmp_path / "zero.svg"
    q.write_bytes(b"")
    with pytest.raises(FontFileError) as info:
        load_svg(q)
    one_line(info.value, q)


@pytest.mark.parametrize("body,attrs", [
    ('<path d="M0 0 L nan 5 L 5 5 Z"/>', 'viewBox="0 0 100 100"'),
    ('<path d="M0 0 L 1e999 5 L 5 5 Z"/>', 'viewBox="0 0 100 100"'),
    ('<rect width="inf" height="10"/>', 'viewBox="0 0 100 100"'),
    ('<rect width="10" height="10"/>', 'viewBox="0 0 NaN 100"'),
    ('<g transform="scale(1e308)"><rect width="1e10" height="10"/></g>', 'viewBox="0 0 100 100"'),
])  # fmt: skip
def test_non_finite_numbers_raise(tmp_path, body, attrs):
    p = svg(tmp_path, body, attrs=attrs, name="nan.svg")
    with pytest.raises(GlyphError) as info:
        load_svg(p)
    assert "non-finite" in one_line(info.value, p)


@pytest.mark.parametrize("body", [
    '<path d="M0 0 L 10 % Z"/>',
    '<rect width="10" height="10" transform="shear(3)"/>',
    '<rect width="10em" height="10"/>',
    '<polygon points="0,0 10,x 5,5"/>',
])  # fmt: skip
def test_malformed_numbers_raise(tmp_path, body):
    p = svg(tmp_path, body, name="bad.svg")
    with pytest.raises(GlyphError) as info:
        load_svg(p)
    one_line(info.value, p)


def test_bad_cap_height(tmp_path):
    p = svg(tmp_path, '<rect width="10" height="10"/>')
    for bad in (0, -5, float("nan"), "abc"):
        with pytest.raises(GlyphError):
            load_svg(p, cap_height=bad)
