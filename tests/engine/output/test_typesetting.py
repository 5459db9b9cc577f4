"""Blending the templates' kerning, accent placement and style classes
(fontsession.engine.output.typesetting), on small made-up facts."""

from __future__ import annotations

import numpy as np
import pytest

from fontsession.engine.output.export import GlyphShape
from fontsession.engine.output.typesetting import (
    blend_kerning,
    blend_marks,
    blend_style,
    composites,
    dotless,
    shape_bounds,
    style_name,
)


def kern(*triples):
    return {
        "left": "".join(t[0] for t in triples),
        "right": "".join(t[1] for t in triples),
        "value": [t[2] for t in triples],
    }


A = {
    "kerning": kern(["A", "V", -0.10], ["T", "o", -0.08], ["L", "T", -0.2]),
    "marks": {"\u00c1": ["A", "\u00b4", 0.02, 0.06]},
    "weight_class": 300,
    "width_class": 5,
    "italic_angle": 0.0,
}
B = {
    "kerning": kern(["A", "V", -0.06], ["T", "o", 0.04]),
    "marks": {"\u00c1": ["A", "\u00b4", -0.02, 0.10]},
    "weight_class": 700,
    "width_class": 3,
    "italic_angle": -10.0,
}
MONO = {"kerning": kern(), "marks": {}, "weight_class": 400, "width_class": 5, "italic_angle": 0.0}


def test_kerning_blends_linearly_over_the_templates_that_kern():
    k = blend_kerning([A, B], np.array([0.25, 0.75]))
    assert k[("A", "V")] == pytest.approx(0.25 * -0.10 + 0.75 * -0.06)
    assert k[("T", "o")] == pytest.approx(0.25 * -0.08 + 0.75 * 0.04)
    # L T: only a quarter of the weight kerns it — the weighted templates do not agree it matters
    assert ("L", "T") not in k
    assert ("L", "T") in blend_kerning([A, B], np.array([0.5, 0.5]))


def test_templates_without_kerning_do_not_vote_unless_they_carry_the_weight():
    k = blend_kerning([A, MONO], np.array([0.6, 0.4]))
    assert k[("A", "V")] == pytest.approx(-0.10)  # as A alone
    assert blend_kerning([A, MONO], np.array([0.3, 0.7])) == {}  # mostly monospaced: none
    assert blend_kerning([A, None], np.array([0.0, 1.0])) == {}


def test_tiny_kerning_is_dropped():
    tiny = {"kerning": kern(["A", "V", -0.003])}
    assert blend_kerning([tiny], np.array([1.0])) == {}


def test_marks_and_style_blend():
    m = blend_marks([A, B], np.array([0.25, 0.75]))
    assert m["\u00c1"] == pytest.approx(("A", "\u00b4", 0.25 * 0.02 - 0.75 * 0.02, 0.25 * 0.06 + 0.75 * 0.10))
    weight, width, angle = blend_style([A, B], np.array([0.25, 0.75]))
    assert weight == 600 and width == 4 and angle == pytest.approx(-7.5)
    assert style_name(600, False) == "SemiBold" and style_name(400, True) == "Italic"
    assert style_name(700, True) == "Bold Italic"


def box(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def test_dotless_i_drops_the_dot_only():
    i = GlyphShape("i", (box(50, 0, 130, 500), box(55, 600, 125, 680)), 200)
    d = dotless(i)
    assert d.char == "\u0131" and len(d.contours) == 1
    assert shape_bounds(d) == (50, 0, 130, 500) and d.advance == 200
    assert dotless(GlyphShape("i", (box(50, 0, 130, 500),), 200)) is None


def test_composites_place_the_mark_where_the_templates_do():
    cap = 700.0
    shapes = {
        "A": GlyphShape("A", (box(10, 0, 610, 700),), 620),
        "\u00b4": GlyphShape("\u00b4", (box(400, 500, 500, 600),), 300),
        "c": GlyphShape("c", (box(20, 0, 420, 500),), 450),
        "\u00b8": GlyphShape("\u00b8", (box(0, -200, 80, -20),), 200),
    }
    places = {"\u00c1": ("A", "\u00b4", 0.05, 0.1), "\u00e7": ("c", "\u00b8", 0.0, 0.02)}
    out = composites(shapes, places, "\u00c1\u00e7\u00c9", cap)
    assert set(out) == {"\u00c1", "\u00e7"}  # no E: no É
    (base, bx, by), (mark, tx, ty) = out["\u00c1"].components
    assert (base, bx, by) == ("A", 0.0, 0.0) and mark == "\u00b4"
    # mark centre = base centre + 0.05 cap; mark bottom = base top + 0.1 cap
    assert 450 + tx == pytest.approx(310 + 0.05 * cap)
    assert 500 + ty == pytest.approx(700 + 0.1 * cap)
    assert out["\u00c1"].advance == 620
    (_, _, _), (mark, tx, ty) = out["\u00e7"].components
    # below: mark top = base bottom + 0.02 cap
    assert -20 + ty == pytest.approx(0 + 0.02 * cap)
    assert 40 + tx == pytest.approx(220)


def test_repeated_pieces_are_spaced_like_the_templates():
    from fontsession.engine.output.typesetting import repeated

    cap = 700.0
    shapes = {
        ".": GlyphShape(".", (box(40, 0, 120, 80),), 200),
        "\u2019": GlyphShape("\u2019", (box(50, 500, 110, 700),), 180),
    }
    facts = [{"pieces": {"\u2026": 0.2, "\u201d": 0.05}}, {"pieces": {"\u2026": 0.1}}]
    out = repeated(shapes, facts, np.array([0.5, 0.5]), cap)
    assert set(out) == {"\u2026", "\u201d"}  # no ‘ or ‹: no “ or «
    dots = out["\u2026"].components
    assert [c[0] for c in dots] == ["."] * 3
    pitch = 80 + 0.15 * cap  # ink width + the blended gap
    assert [c[1] for c in dots] == pytest.approx([0, pitch, 2 * pitch])
    assert out["\u2026"].advance == pytest.approx(200 + 2 * pitch)
    quote = out["\u201d"].components
    assert quote[1][1] == pytest.approx(60 + 0.05 * cap)  # only the first template has ”


def test_math_signs_share_one_advance_and_stay_centred():
    from fontsession.engine.output.typesetting import math_widths

    shapes = {
        "+": GlyphShape("+", (box(50, 100, 450, 500),), 500),
        "=": GlyphShape("=", (box(20, 200, 580, 400),), 600),
        "<": GlyphShape("<", (box(60, 100, 460, 500),), 560),
        "A": GlyphShape("A", (box(10, 0, 610, 700),), 620),
    }
    out = math_widths(shapes)
    assert set(out) == {"+", "=", "<"}
    assert {g.advance for g in out.values()} == {560.0}
    for c, g in out.items():
        x0, _, x1, _ = shape_bounds(g)
        assert x1 - x0 == pytest.approx(shape_bounds(shapes[c])[2] - shape_bounds(shapes[c])[0])
        assert x0 == pytest.approx(560 - x1)  # equal side bearings


def test_shifting_an_all_off_curve_contour_keeps_its_implied_point():
    # a TrueType circle has no on-curve point: qCurveTo(..., None)
    from fontsession.engine.output.export import GlyphShape
    from fontsession.engine.output.typesetting import shifted

    circle = (("qCurveTo", ((10, 0), (10, 10), (0, 10), (0, 0), None)), ("closePath", ()))
    moved = shifted(GlyphShape("o", (), 20.0, outline=circle), 5.0, 30.0)
    assert moved.advance == 30.0
    assert moved.outline[0][1] == ((15, 0), (15, 10), (5, 10), (5, 0), None)


# -- Latin Extended-A ------------------------------------------------------------------------


def _box_glyph(char, x0, y0, x1, y1, advance):
    return GlyphShape(char, (np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float),), advance)


def test_marks_no_template_has_are_drawn_from_the_fonts_own():
    from fontsession.engine.output.typesetting import fallback_marks

    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    ring = np.stack([150 + 60 * np.cos(t), 620 + 60 * np.sin(t)], axis=1)
    shapes = {
        "\u02c6": GlyphShape("\u02c6", (np.array([[0, 560], [100, 700], [200, 560], [100, 620.0]]),), 260.0),
        "\u02da": GlyphShape("\u02da", (ring, ring[::-1] * 0.5 + np.array([75, 310])), 300.0),
        "\u00b8": _box_glyph("\u00b8", 50, -200, 120, 0, 200),
        "\u00b4": _box_glyph("\u00b4", 60, 560, 140, 700, 200),
        ".": _box_glyph(".", 40, 0, 120, 80, 160),
        "\u00a8": _box_glyph("\u00a8", 40, 580, 200, 660, 240),
        ",": _box_glyph(",", 40, -120, 120, 80, 160),
        "\u2018": _box_glyph("\u2018", 40, 500, 120, 700, 160),
        "\u2019": _box_glyph("\u2019", 40, 500, 120, 700, 160),
    }
    got = fallback_marks(shapes, "\u02c7\u02d8\u02db\u02dd\u02d9\u0326\u0312\u0315")
    assert set(got) == set("\u02c7\u02d8\u02db\u02dd\u02d9\u0326\u0312\u0315")
    caron = np.asarray(got["\u02c7"].contours[0])  # the circumflex upside down: its point at the bottom
    assert caron[1].tolist() == [100, 560] and shape_bounds(got["\u02c7"]) == shape_bounds(shapes["\u02c6"])
    breve = shape_bounds(got["\u02d8"])  # the ring's lower half
    assert breve[1] == pytest.approx(560, abs=0.5) and breve[3] == pytest.approx(620, abs=0.5)
    assert shape_bounds(got["\u02db"]) == shape_bounds(shapes["\u00b8"])
    assert len(got["\u02dd"].contours) == 2 and got["\u02dd"].advance == pytest.approx(260)
    assert shape_bounds(got["\u02d9"])[1] == 580  # the full stop raised to the dieresis
    assert fallback_marks({**shapes, **got}, "\u02c7") == {}  # a mark the font has stays its own


def test_ij_and_n_apostrophe_are_their_two_glyphs():
    from fontsession.engine.output.typesetting import pairs

    shapes = {c: _box_glyph(c, 20, 0, 80, 500, 100) for c in "IJijn\u2019"}
    got = pairs(shapes, "\u0132\u0133\u0149")
    assert got["\u0149"].components == (("\u2019", 0.0, 0.0), ("n", 90.0, 0.0))  # ’ closer: half its right side
    assert got["\u0132"].advance == 200


def test_the_new_letters_kern_as_their_bases():
    from fontsession.engine.output.typesetting import kerning_bases

    pairs_ = {("L", "T"): -0.1, ("T", "o"): -0.08, ("A", "T"): -0.05, ("T", "\u0105"): -0.02}
    got = {c: (b, left, right) for c, b, left, right in kerning_bases(pairs_, "LTAoa\u0141\u0164\u00f3\u0105\u013d")}
    assert got["\u0141"] == ("L", True, False)  # Ł as L where L is the left glyph (L kerns as no right glyph)
    assert got["\u0164"] == ("T", True, True)  # Ť as T on both sides
    assert got["\u00f3"] == ("o", False, True)  # ó as o
    assert "\u0105" not in got  # ą: the templates kern it themselves (and a kerns with nothing)
    assert "\u013d" not in got  # Ľ: its caron stands out right (and L kerns as no right glyph)


def _calls(*rects):
    out = []
    for x0, y0, x1, y1 in rects:  # counter-clockwise, as FontSource gives an example's outline
        out += [("moveTo", ((x0, y0),)), ("lineTo", ((x1, y0),)), ("lineTo", ((x1, y1),)), ("lineTo", ((x0, y1),))]
        out.append(("closePath", ()))
    return tuple(out)


def test_an_examples_l_and_i_give_their_barred_dotless_and_dot_forms_too():
    """The example characters are kept as given (outlines, not contours): Ł from an example's
    L is that outline with the bar drawn in, ı and ˙ that i's outline without and with only
    its dot — not a template's glyphs."""
    from fontsession.engine.output.typesetting import barred, tittle

    ell = GlyphShape("L", (), 500.0, outline=_calls((60, 0, 140, 700), (60, 0, 450, 80)))
    got = barred({"L": ell}, {"\u0141": (-0.03, 0.25, 0.45, 0.6, 0.07)}, "\u0141", 700.0)["\u0141"]
    assert got.outline is not None and len(got.outline) == 15  # the L's two rectangles and the bar
    # the bar starts 0.03 cap left of the stem: the whole letter moves right by that, its advance grows
    x0, y0, x1, y1 = shape_bounds(got)
    assert (x0, x1) == pytest.approx((60, 450 + 21)) and got.advance == pytest.approx(500 + 21)
    i = GlyphShape("i", (), 200.0, outline=_calls((50, 0, 130, 500), (55, 600, 125, 680)))
    assert shape_bounds(dotless(i)) == (50, 0, 130, 500) and dotless(i).advance == 200
    dot = tittle(i)
    assert shape_bounds(dot) == (50, 600, 120, 680) and dot.advance == pytest.approx(170)


def test_without_templates_for_them_the_barred_letters_take_the_usual_bar_and_the_ogonek_hangs_right():
    """A folder of Latin-only fonts has no Ł or ą to measure: Ł is the base with the bundled
    templates' median bar, as thick as the font's hyphen, and an ogonek sits under the right
    of its base, into it, as the templates' median puts it."""
    from fontsession.engine.output.typesetting import DEFAULT_BARS, OGONEK_PLACEMENT, barred

    ell = _box_glyph("L", 60, 0, 140, 700, 500)
    hyphen = _box_glyph("-", 40, 250, 260, 320, 300)
    got = barred({"L": ell, "-": hyphen}, {}, "\u0141", 700.0)["\u0141"]
    bar = np.asarray(got.contours[-1])
    _e0, _e1, y0, y1, _t = DEFAULT_BARS["\u0141"]
    assert bar[:, 1].max() - bar[:, 1].min() == pytest.approx(70 + abs(y1 - y0) * 700, abs=1)  # the hyphen's 70
    a = _box_glyph("a", 40, 0, 440, 500, 480)
    ogonek = _box_glyph("\u02db", 10, -200, 110, 20, 140)
    made = composites({"a": a, "\u02db": ogonek}, {}, "\u0105", 700.0)["\u0105"]
    (_, _, _), (_, tx, ty) = made.components
    assert 60 + tx == pytest.approx(440 + OGONEK_PLACEMENT[0] * 700)  # its centre from a's right edge
    assert 20 + ty == pytest.approx(OGONEK_PLACEMENT[1] * 700)  # its top into a's bottom
