"""Superior figures, fractions, the degree sign and the broken bar built from the font's own glyphs
(engine.output.constructed), on glyphs of known geometry: their heights, tops, ink areas,
advances and the clearance between a fraction's parts, measured on the polygons they give."""

from __future__ import annotations

import numpy as np
import pathops
import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from helpers import rect, shoelace

from fontsession.engine.glyphs.font_facts import _superiors
from fontsession.engine.output import constructed as C
from fontsession.engine.output.spec import GlyphShape

CAP = 700.0


def ring(x0, y0, x1, y1, t) -> list[np.ndarray]:
    """A square ring: its outer contour and its hole (stroke ``t``)."""
    return [rect(x0, y0, x1, y1), rect(x0 + t, y0 + t, x1 - t, y1 - t)[::-1]]


def dense(p: np.ndarray, n: int = 40) -> np.ndarray:
    """The polygon with ``n`` points on every side, as a generated glyph's are dense."""
    q = np.roll(p, -1, axis=0)
    return np.vstack([a + (b - a) * t for a, b in zip(p, q, strict=True) for t in np.linspace(0, 1, n, endpoint=False)])


def glyph(ch, polys, advance) -> GlyphShape:
    return GlyphShape(ch, tuple(dense(np.asarray(p, float)) for p in polys), float(advance))


def shapes() -> dict[str, GlyphShape]:
    out = {f: glyph(f, ring(50, 0, 450, 700, 100), 500) for f in "1234"}
    slash = np.array([(0, -100), (100, -100), (400, 800), (300, 800)], float)
    out["/"] = glyph("/", [slash], 400)
    out["\u02da"] = glyph("\u02da", ring(100, 560, 300, 760, 50), 400)
    out["|"] = glyph("|", [rect(100, -200, 180, 900)], 280)
    return out


def box(polys):
    a = np.vstack(polys)
    return (*a.min(axis=0), *a.max(axis=0))


def ink(polys) -> float:
    """The union's area (pathops), whatever the contours' orientation."""
    path = pathops.Path()
    for p in polys:
        path.moveTo(*p[0])
        for q in p[1:]:
            path.lineTo(*q)
        path.close()
    return abs(pathops.simplify(path, fix_winding=True).area)


FIGURE_INK = 400 * 700 - 200 * 500  # a ring 400 × 700, its stroke 100


@pytest.mark.parametrize("share", [0.45, 0.30])
def test_a_superior_has_the_templates_height_top_ink_and_advance(share):
    sup = (0.6, 1.05, share, 0.7)
    got = C.superiors(shapes(), sup, "\u00b2", CAP)["\u00b2"]
    x0, y0, x1, y1 = box(got.contours)
    assert y1 - y0 == pytest.approx(0.6 * 700, rel=0.02)  # the figure's 700 units high
    assert y1 == pytest.approx(1.05 * CAP, abs=1.0)
    assert ink(got.contours) == pytest.approx(share * FIGURE_INK, rel=0.01)
    assert got.advance == pytest.approx(0.7 * 500, abs=1.0)
    assert x0 == pytest.approx(got.advance - x1, abs=1.0)  # the figure's equal side bearings
    # heavier than the figure scaled to 60% (36% of its ink) where the templates' are, lighter where not
    scaled = 0.36 * FIGURE_INK
    assert (ink(got.contours) > scaled) == (share > 0.36)
    # still a ring: the hole kept, one outer contour and one inner
    assert len(got.contours) == 2


def test_the_fraction_stands_on_the_baseline_its_parts_clear_of_each_other():
    sup = (0.6, 1.0, 0.45, 0.7)
    got = C.fractions(shapes(), sup, "\u00bd", CAP)["\u00bd"]
    x0, y0, x1, y1 = box(got.contours)
    assert y0 == pytest.approx(0.0, abs=1.0) and y1 == pytest.approx(CAP, abs=1.0)
    # the parts do not touch: the contours' signed areas (holes negative) add up to the union's
    # ink, which an overlap would count twice
    assert abs(sum(shoelace(p) for p in got.contours)) == pytest.approx(ink(got.contours), rel=0.005)
    # numerator up and left, denominator down and right, the slash between
    outer = np.sign(max((shoelace(p) for p in got.contours), key=abs))
    big = [p for p in got.contours if np.sign(shoelace(p)) == outer]  # the holes aside
    centres = sorted((p[:, 0].mean(), p[:, 1].mean()) for p in big)
    assert len(big) == 3 and centres[0][1] > centres[1][1] > centres[2][1]
    assert got.advance > x1 - x0


def test_the_degree_sign_is_the_ring_at_the_templates_size():
    got = C.degree(shapes(), (0.4, 1.0), "\u00b0", CAP)["\u00b0"]
    x0, y0, x1, y1 = box(got.contours)
    assert y1 - y0 == pytest.approx(0.4 * CAP, abs=1.0) and y1 == pytest.approx(CAP, abs=1.0)
    assert x1 - x0 == pytest.approx(0.4 * CAP, abs=1.0)  # the ring is square: so is the sign
    assert len(got.contours) == 2


def test_the_broken_bar_is_the_bar_with_the_templates_gap():
    got = C.broken_bar(shapes(), (0.3, 0.5), "\u00a6", CAP)["\u00a6"]
    low, high = sorted(got.contours, key=lambda p: p[:, 1].min())
    assert low[:, 1].min() == pytest.approx(-200, abs=0.5) and low[:, 1].max() == pytest.approx(0.3 * CAP, abs=0.5)
    assert high[:, 1].min() == pytest.approx(0.5 * CAP, abs=0.5) and high[:, 1].max() == pytest.approx(900, abs=0.5)
    assert box(got.contours)[0] == pytest.approx(100, abs=0.5) and got.advance == 280


def test_nothing_is_built_without_its_source_or_where_the_font_has_the_glyph():
    s = shapes()
    del s["/"]
    assert C.fractions(s, C.DEFAULT_SUPERIOR, "\u00bc\u00bd\u00be", CAP) == {}
    s = shapes()
    s["\u00b2"] = glyph("\u00b2", [rect(0, 0, 10, 10)], 20)  # an example the user gave
    assert "\u00b2" not in C.superiors(s, C.DEFAULT_SUPERIOR, "\u00b2", CAP)
    assert C.broken_bar(shapes(), (0.3, 2.0), "\u00a6", CAP) == {}  # a gap beyond the bar


def test_the_blend_weighs_the_templates_that_draw_superiors_and_falls_back_to_the_median():
    facts = [{"superiors": [0.5, 1.0, 0.4, 0.6]}, {"superiors": [0.7, 1.2, 0.6, 0.8]}, {}]
    assert C.blend_superiors(facts, [0.25, 0.75, 0.0]) == pytest.approx((0.65, 1.15, 0.55, 0.75))
    assert C.blend_superiors([{}, None], [1.0, 1.0]) == C.DEFAULT_SUPERIOR


def _font_with(glyphs: dict[str, tuple[int, list]]) -> object:
    """A TTFont with the named glyphs, each ``(advance, rectangles)``."""
    fb = FontBuilder(1000, isTTF=True)
    order = [".notdef", *glyphs]
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({ord(c): c for c in glyphs})
    drawn = {".notdef": TTGlyphPen(None).glyph()}
    for name, (_adv, rects) in glyphs.items():
        pen = TTGlyphPen(None)
        for x0, y0, x1, y1 in rects:
            pen.moveTo((x0, y0))
            for p in ((x0, y1), (x1, y1), (x1, y0)):
                pen.lineTo(p)
            pen.closePath()
        drawn[name] = pen.glyph()
    fb.setupGlyf(drawn)
    fb.setupHorizontalMetrics({n: (glyphs[n][0] if n in glyphs else 500, 0) for n in order})
    fb.setupHorizontalHeader()
    return fb.font


def test_a_templates_superiors_are_measured_on_its_file():
    """``¹`` 60 × 420 units at 300–720 over a ``1`` 100 × 700: 0.6 of its height, top 720/700 cap,
    0.36 of its ink, advance 300/500; ``²`` a square twice ``2``'s ink share: the median of them."""
    font = _font_with(
        {
            "1": (500, [(200, 0, 300, 700)]),
            "\u00b9": (300, [(120, 300, 180, 720)]),
            "2": (500, [(0, 0, 400, 700)]),
            "\u00b2": (400, [(0, 300, 240, 720)]),
        }
    )
    cmap = font.getBestCmap()
    got = _superiors(font, cmap, 1 / CAP)
    # ¹: [0.6, 720/700, 0.36, 0.6]; ²: [0.6, 720/700, 0.36, 0.8] → the median of two takes the upper
    assert got == pytest.approx([0.6, 720 / 700, 0.36, 0.8], abs=1e-4)
    assert _superiors(_font_with({"1": (500, [(0, 0, 10, 10)])}), {49: "1"}, 1 / CAP) is None


def plus_shapes() -> dict[str, GlyphShape]:
    """A plus of two strokes 80 thick (bar 0–500 at 300–380, stem 210–290 from 90 to 590) and a
    square period 100 wide."""
    cross = np.array(
        [
            (0, 300),
            (210, 300),
            (210, 90),
            (290, 90),
            (290, 300),
            (500, 300),
            (500, 380),
            (290, 380),
            (290, 590),
            (210, 590),
            (210, 380),
            (0, 380),
        ],
        float,
    )
    return {"+": glyph("+", [cross], 600), ".": glyph(".", [rect(0, 0, 100, 100)], 250)}


def _rects(rs) -> list:
    """Pen calls of rectangles (cap units), as the templates' lent outlines are kept."""
    calls = []
    for x0, y0, x1, y1 in rs:
        calls += [
            ["moveTo", [[x0, y0]]],
            ["lineTo", [[x1, y0]]],
            ["lineTo", [[x1, y1]]],
            ["lineTo", [[x0, y1]]],
            ["closePath", []],
        ]
    return calls


FACTS = [
    {
        "outlines": {
            # ÷: a bar at 0.5 cap, dots 0.14 cap high 0.3 cap above and below; ±: a plus 0.6 high
            # with its top at 0.8, a bar centred at 0.05; ×: 0.5 high about 0.45; ¬: 0.6 × 0.3, top 0.55
            "\u00f7": [1, _rects([(0, 0.13, 0.14, 0.27), (0, 0.46, 0.6, 0.54), (0, 0.73, 0.14, 0.87)])],
            "\u00b1": [1, _rects([(0, 0.01, 0.6, 0.09), (0, 0.2, 0.6, 0.8)])],
            "\u00d7": [1, _rects([(0, 0.2, 0.5, 0.7)])],
            "\u00ac": [1, _rects([(0, 0.25, 0.6, 0.55)])],
        }
    }
]


def _thickness_at(polys, x: float) -> float:
    ys = C._crossings(polys, x, 0)
    return ys[-1] - ys[0]


def test_the_math_signs_are_pieces_of_the_plus_where_the_templates_put_theirs():
    got = C.math_signs(plus_shapes(), FACTS, [1.0], "\u00f7\u00b1\u00d7\u00ac", CAP)
    assert set(got) == set("\u00f7\u00b1\u00d7\u00ac")
    # ÷: the plus's bar, two periods 0.14 cap high centred 0.3 cap above and below it
    div = sorted(got["\u00f7"].contours, key=lambda p: p[:, 1].mean())
    assert len(div) == 3
    bar = box([div[1]])
    assert bar == pytest.approx((0, 300, 500, 380), abs=0.6)
    for dot, side in ((div[0], -1), (div[2], 1)):
        x0, y0, x1, y1 = box([dot])
        assert y1 - y0 == pytest.approx(0.14 * CAP, abs=0.6)
        assert 0.5 * (y0 + y1) == pytest.approx(340 + side * 0.3 * CAP, abs=0.6)
        assert 0.5 * (x0 + x1) == pytest.approx(250, abs=0.6)
    # ±: the plus 0.6 cap high, its top at 0.8, its strokes still 80 thick; the bar under it
    pm = got["\u00b1"].contours
    small = [p for p in pm if p[:, 1].max() > 0.3 * CAP]
    low = [p for p in pm if p[:, 1].max() <= 0.3 * CAP]
    sx0, sy0, sx1, sy1 = box(small)
    assert sy1 - sy0 == pytest.approx(0.6 * CAP, rel=0.01) and sy1 == pytest.approx(0.8 * CAP, abs=1)
    assert _thickness_at(small, sx0 + 5) == pytest.approx(80, abs=2)
    bx0, by0, bx1, by1 = box(low)
    assert 0.5 * (by0 + by1) == pytest.approx(0.05 * CAP, abs=0.6) and by1 - by0 == pytest.approx(80, abs=0.6)
    assert (bx0, bx1) == pytest.approx((sx0, sx1), abs=1)
    # ×: the plus turned 45°, as high as the templates' and as wide, its strokes 80 thick across
    tx0, ty0, tx1, ty1 = box(got["\u00d7"].contours)
    assert ty1 - ty0 == pytest.approx(0.5 * CAP, rel=0.01) and tx1 - tx0 == pytest.approx(ty1 - ty0, rel=0.01)
    assert 0.5 * (ty0 + ty1) == pytest.approx(0.45 * CAP, abs=1)
    ys = C._crossings(got["\u00d7"].contours, tx0 + 0.3 * (tx1 - tx0), 0)  # down through two arms
    assert len(ys) == 4 and ys[1] - ys[0] == pytest.approx(80 * np.sqrt(2), rel=0.03)  # 80 across: 80·√2 upright
    # ¬: 0.6 × 0.3 cap, its top at 0.55, the bar as thick as the plus's and the drop as its stem
    (neg,) = got["\u00ac"].contours
    nx0, ny0, nx1, ny1 = box([neg])
    assert (nx1 - nx0, ny1 - ny0, ny1) == pytest.approx((0.6 * CAP, 0.3 * CAP, 0.55 * CAP), abs=0.6)
    assert _thickness_at([neg], nx0 + 5) == pytest.approx(80, abs=0.6)
    assert C._crossings([neg], ny0 + 5, 1)[-1] - C._crossings([neg], ny0 + 5, 1)[0] == pytest.approx(80, abs=0.6)


def test_no_math_signs_from_a_plus_that_is_not_two_strokes():
    s = plus_shapes()
    s["+"] = glyph("+", ring(0, 0, 400, 400, 80), 500)  # a ring: its left side is one stroke, its top two
    assert C.math_signs(s, FACTS, [1.0], "\u00f7\u00b1\u00d7\u00ac", CAP) == {}
    assert C.blend_times([{}], [1.0]) == C.DEFAULT_TIMES  # no template draws one: the median


def test_a_letter_with_a_stroke_through_it_as_the_templates_draw_theirs():
    """The lent ``$``: a ring 0.6 wide, 0–1 cap, sides 0.1 thick, and a stroke 0.06 wide from
    −0.15 to 1.15 through it, 0.02 right of its centre: measured as such, and the font's ``S``
    (here a ring 400 × 700, sides 100) built into one of the same proportions."""
    ring_cap = ring(0.0, 0.0, 0.6, 1.0, 0.1)
    stub = rect(0.29, -0.15, 0.35, 1.15)
    import pathops

    lent = C._from_path(pathops.op(C._path(ring_cap), C._path([stub]), pathops.PathOp.UNION, fix_winding=True))
    m = C._stroked_measure(lent)
    assert m is not None
    bottom, top, b0, b1, width, offset, slope = m
    assert (bottom, top) == pytest.approx((-0.15, 1.15), abs=0.001) and slope == pytest.approx(0.0, abs=1e-6)
    assert (b0, b1) == pytest.approx((0.0, 1.0), abs=0.02)  # within a row of the scan
    assert width == pytest.approx(0.06 / 0.1, rel=0.02) and offset == pytest.approx(0.02, abs=0.002)
    calls = []
    for p in lent:
        calls += [["moveTo", [list(p[0])]], *(["lineTo", [list(q)]] for q in p[1:]), ["closePath", []]]
    s = {"S": glyph("S", ring(50, 0, 450, 700, 100), 500)}
    got = C.stroked(s, [{"outlines": {"$": [0.7, calls]}}], [1.0], "$", CAP)["$"]
    x0, y0, x1, y1 = box(got.contours)
    assert (y0, y1) == pytest.approx((-0.15 * CAP, 1.15 * CAP), abs=0.5)
    # the stroke above the letter: 0.6 of the letter's side (100) wide, 0.02 cap right of its centre
    xs = C._crossings(got.contours, 1.1 * CAP, 1)
    assert len(xs) == 2 and xs[1] - xs[0] == pytest.approx(60, rel=0.03)
    assert 0.5 * (xs[0] + xs[1]) == pytest.approx(250 + 0.02 * CAP, abs=1)
    assert got.advance == 500


def test_a_leaning_stroke_through_a_letter_is_measured_along_its_line():
    """The lent ``Ø``: the ring with a stroke 0.06 wide (across rows) from (0.0, −0.1) to (0.6, 1.1):
    its slope is 0.5 (dx/dy), its centre at the letter's middle row the letter's centre."""
    import pathops

    lean = np.array([(-0.03, -0.1), (0.03, -0.1), (0.63, 1.1), (0.57, 1.1)])
    lent = C._from_path(
        pathops.op(C._path(ring(0.0, 0.0, 0.6, 1.0, 0.1)), C._path([lean]), pathops.PathOp.UNION, fix_winding=True)
    )
    bottom, top, b0, b1, width, offset, slope = C._stroked_measure(lent)
    assert (bottom, top) == pytest.approx((-0.1, 1.1), abs=0.001)
    assert slope == pytest.approx(0.5, abs=0.01) and offset == pytest.approx(0.0, abs=0.005)
    assert width == pytest.approx(0.06 / 0.1, rel=0.03)


@pytest.mark.parametrize("underlined", [False, True])
def test_an_ordinal_is_its_letter_as_a_superior_underlined_where_the_templates_underline(underlined):
    """The lent ``º``: a ring 0.5 cap high with its top at 1.0 (and, underlined, a bar 0.07 thick
    0.1 under it): the font's ``o`` (a ring 400 × 500, sides 100) made into one of that height
    and top, heavier than scaled as the superiors are, with the bar where the templates have it."""
    rs = [(0.0, 0.5, 0.4, 1.0)] + ([(0.0, 0.33, 0.4, 0.4)] if underlined else [])
    facts = [{"outlines": {"\u00ba": [0.6, _rects(rs)]}}]
    s = {"o": glyph("o", ring(50, 0, 450, 500, 100), 500)}
    sup = (0.6, 1.0, 0.46, 0.7)  # the superiors' ink share: the scale to the power 1.52
    got = C.ordinals(s, sup, facts, [1.0], "\u00ba", CAP)["\u00ba"]
    letter = [p for p in got.contours if p[:, 1].max() > 0.45 * CAP]
    x0, y0, x1, y1 = box(letter)
    assert y1 - y0 == pytest.approx(0.5 * CAP, rel=0.02) and y1 == pytest.approx(CAP, abs=1)
    scale = 0.5 * CAP / 500
    power = np.log(0.46) / np.log(0.6)
    assert ink(letter) == pytest.approx(scale**power * FIGURE_INK * (400 * 500 - 200 * 300) / FIGURE_INK, rel=0.02)
    bars = [p for p in got.contours if p[:, 1].max() <= 0.45 * CAP]
    assert len(bars) == (1 if underlined else 0)
    if underlined:
        bx0, by0, bx1, by1 = box(bars)
        assert by1 - by0 == pytest.approx(0.07 * CAP, abs=0.5) and by1 == pytest.approx(y0 - 0.1 * CAP, abs=0.5)
        assert (bx0, bx1) == pytest.approx((x0, x1), abs=0.5)
    assert got.advance == pytest.approx(0.6 * CAP, abs=1)


def test_micro_is_the_u_with_its_left_stem_carried_down_to_the_templates_descender():
    u = np.array([(50, 500), (50, 0), (450, 0), (450, 500), (350, 500), (350, 100), (150, 100), (150, 500)], float)
    s = {"u": glyph("u", [u], 500)}
    facts = [{"outlines": {"\u00b5": [0.7, _rects([(0.0, -0.3, 0.1, 0.7), (0.1, 0.0, 0.6, 0.1)])]}}]
    got = C.micro(s, facts, [1.0], "\u00b5", CAP)["\u00b5"]
    x0, y0, x1, y1 = box(got.contours)
    assert y0 == pytest.approx(-0.3 * CAP, abs=0.5) and (x0, x1, y1) == pytest.approx((50, 450, 500), abs=0.5)
    below = C._crossings(got.contours, -0.1 * CAP, 1)  # one run under the baseline, the left stem's
    assert below == pytest.approx([50, 150], abs=0.5)
    assert ink(got.contours) == pytest.approx(ink([u]) + 100 * 0.3 * CAP, rel=0.005)
    assert C.micro(s, [{}], [1.0], "\u00b5", CAP)["\u00b5"].contours[0][:, 1].min() == pytest.approx(
        C.DEFAULT_MICRO[0] * CAP, abs=0.5
    )


def _union(rs) -> list[np.ndarray]:
    import pathops

    return C._from_path(pathops.simplify(C._path([rect(*r) for r in rs]), fix_winding=True))


def test_the_yen_bars_are_found_between_stem_rows_and_put_across_the_fonts_y():
    # a ¥ in cap units: a stem 0.06 wide on a foot serif, two bars 0.6 wide, a wide top (its arms)
    lent = _union(
        [
            (0.27, 0.0, 0.33, 0.7),
            (0.15, 0.0, 0.45, 0.03),
            (0.0, 0.2, 0.6, 0.27),
            (0.0, 0.38, 0.6, 0.45),
            (0.0, 0.7, 0.6, 1.0),
        ]
    )
    bars = C._yen_bars(lent)
    assert len(bars) == 2  # not the foot serif (no stem below it), not the arms (none above)
    for got, want in zip(bars, [(0.2, 0.27, 0.6), (0.38, 0.45, 0.6)], strict=True):
        assert got == pytest.approx(want, abs=0.006)
    calls = []
    for p in lent:
        calls += [["moveTo", [list(p[0])]], *(["lineTo", [list(q)]] for q in p[1:]), ["closePath", []]]
    s = {"Y": glyph("Y", [np.array([(210, 0), (290, 0), (290, 400), (500, 700), (0, 700), (210, 400)], float)], 500)}
    got = C.yen(s, [{"outlines": {"\u00a5": [0.6, calls]}}], [1.0], "\u00a5", CAP)["\u00a5"]
    across = C._crossings(got.contours, 0.235 * CAP, 1)  # through the lower bar: 0.6 cap, on the stem's centre
    assert across == pytest.approx([250 - 0.3 * CAP, 250 + 0.3 * CAP], abs=0.5)
    assert C._crossings(got.contours, 0.33 * CAP, 1) == pytest.approx([210, 290], abs=0.5)  # the stem between


def test_the_euro_is_the_c_with_the_templates_two_bars():
    # a € in cap units: a C (a ring 0.7 wide, sides 0.1, open at the right) and two bars from
    # 0.1 left of it to 0.45 right of its side, 0.06 thick at 0.37 and 0.57
    c_cap = [(0.0, 0.0, 0.1, 1.0), (0.0, 0.0, 0.7, 0.1), (0.0, 0.9, 0.7, 1.0)]
    bars_cap = [(-0.1, 0.37, 0.45, 0.43), (-0.1, 0.57, 0.45, 0.63)]
    lent = _union(c_cap + bars_cap)
    found = C._euro_bars(lent)
    assert len(found) == 2
    for got, (_x0, y0, _x1, y1) in zip(found, bars_cap, strict=True):
        bottom, top, reach, span = got
        assert (bottom, top) == pytest.approx((y0, y1), abs=0.01)
        assert reach == pytest.approx(0.1, abs=0.005) and span == pytest.approx(0.45, abs=0.005)
    calls = []
    for p in lent:
        calls += [["moveTo", [list(p[0])]], *(["lineTo", [list(q)]] for q in p[1:]), ["closePath", []]]
    c = glyph("C", _union([(50, 0, 150, 700), (50, 0, 550, 70), (50, 630, 550, 700)]), 600)
    got = C.euro({"C": c}, [{"outlines": {"\u20ac": [0.8, calls]}}], [1.0], "\u20ac", CAP)["\u20ac"]
    x0 = box(got.contours)[0]
    assert x0 == pytest.approx(50, abs=0.5)  # moved right by what the bars reach past the C's bearing
    assert got.advance == pytest.approx(600 + 0.1 * CAP, abs=0.5)
    across = C._crossings(got.contours, 0.40 * CAP, 1)  # through the lower bar: one run
    assert across == pytest.approx([50, 50 + 0.1 * CAP + 0.45 * CAP], abs=1)


def test_registered_is_the_copyright_ring_round_a_small_r_where_its_c_was():
    c_inner = _union([(250, 200, 300, 500), (250, 200, 450, 240), (250, 460, 450, 500)])  # a C 300 high
    copyright_ = glyph("\u00a9", [*ring(100, 50, 600, 650, 60), *c_inner], 700)
    r = glyph("R", ring(50, 0, 450, 700, 100), 500)  # a "R": a ring 400 × 700
    got = C.registered({"\u00a9": copyright_, "R": r}, (0.6, 1.0, 0.46, 0.7), "\u00ae", CAP)["\u00ae"]
    outer = box(got.contours)
    assert outer == pytest.approx((100, 50, 600, 650), abs=0.5)  # the ring, as it was
    letter = [p for p in got.contours if p[:, 0].min() > 170]
    lx0, ly0, lx1, ly1 = box(letter)
    assert ly1 - ly0 == pytest.approx(300, rel=0.02)  # the C's height (its width, 200, allows 171)
    assert 0.5 * (lx0 + lx1) == pytest.approx(350, abs=1) and 0.5 * (ly0 + ly1) == pytest.approx(350, abs=1)
    assert got.advance == 700 and len(got.contours) == 4  # the ring's two contours and the R's
