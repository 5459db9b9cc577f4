"""Font files from generated glyphs (fontsession.engine.output.export).

A small spec — a ring ``O`` of two circles of opposite orientation, an ``L``,
an ``I`` and an ``X`` of two overlapping bars — is written as OTF, TTF and
UFO, reopened with fontTools / ufoLib2 and checked against the input geometry.
"""

from __future__ import annotations

import math

import numpy as np
import ots
import pytest
import ufoLib2
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from helpers import shaped_kerning

from fontsession.engine.output.export import FontSpec, GlyphShape, build_outlines, glyph_name, write_font
from fontsession.errors import FontsessionError, GlyphError

# -- shapes -------------------------------------------------------------------------------


def circle(r, centre, n=200) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.c_[centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]


def rect(x0, y0, x1, y1, step=10.0) -> np.ndarray:
    """Densely sampled counter-clockwise rectangle."""
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
    out = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        k = max(1, int(math.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(k)[:, None] / k))
    return np.vstack(out)


RING_OUTER, RING_INNER, RING_CENTRE = 350.0, 250.0, (400.0, 350.0)
RING = GlyphShape(
    "O",
    (circle(RING_OUTER, RING_CENTRE), circle(RING_INNER, RING_CENTRE)[::-1].copy()),
    800,
)
ELL = GlyphShape(
    "L",
    (np.array([[80, 0], [500, 0], [500, 100], [180, 100], [180, 700], [80, 700]], float),),
    560,
)
EYE = GlyphShape("I", (rect(80, 0, 180, 700),), 260)
# two bars crossing: union = 600·100 + 100·700 − 100·100
EX = GlyphShape("X", (rect(50, 300, 650, 400), rect(300, 0, 400, 700)), 700)
EX_UNION = 600 * 100 + 100 * 700 - 100 * 100
GLYPHS = (RING, ELL, EYE, EX)
SPEC = FontSpec("Fontsession Test", glyphs=GLYPHS, version="1.250")


def input_bounds(shape: GlyphShape):
    pts = np.vstack(shape.contours)
    return (*pts.min(axis=0), *pts.max(axis=0))


# -- reading fonts back ------------------------------------------------------------------


def split_contours(value):
    out, cur = [], []
    for op, pts in value:
        cur.append((op, pts))
        if op in ("closePath", "endPath"):
            out.append(cur)
            cur = []
    return out


def area(value) -> float:
    pen = AreaPen()
    for op, pts in value:
        getattr(pen, op)(*pts)
    return pen.value


CCW_SIGN = math.copysign(
    1.0,
    area(
        [
            ("moveTo", ((0, 0),)),
            ("lineTo", ((10, 0),)),
            ("lineTo", ((10, 10),)),
            ("lineTo", ((0, 10),)),
            ("closePath", ()),
        ]
    ),
)


def is_ccw(contour) -> bool:
    return area(contour) * CCW_SIGN > 0


class Reader:
    """The same questions asked of a binary font and of a UFO."""

    def __init__(self, path):
        self.path = path
        if path.suffix == ".ufo":
            self.ufo = ufoLib2.Font.open(path)
            self.cmap = {u: g.name for g in self.ufo for u in g.unicodes}
        else:
            self.tt = TTFont(path)
            self.glyph_set = self.tt.getGlyphSet()
            self.cmap = self.tt.getBestCmap()

    def record(self, name) -> list:
        pen = RecordingPen()
        if hasattr(self, "ufo"):
            self.ufo[name].draw(pen)
        else:
            self.glyph_set[name].draw(pen)
        return pen.value

    def bounds(self, name):
        pen = BoundsPen(None)
        for op, pts in self.record(name):
            getattr(pen, op)(*pts)
        return pen.bounds

    def advance(self, name) -> int:
        if hasattr(self, "ufo"):
            return self.ufo[name].width
        return self.tt["hmtx"][name][0]

    def family(self) -> str:
        if hasattr(self, "ufo"):
            return self.ufo.info.familyName
        return self.tt["name"].getDebugName(1)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("fonts")
    return {ext: write_font(SPEC, out / f"test{ext}") for ext in (".otf", ".ttf", ".ufo")}


# -- tests -------------------------------------------------------------------------------


@pytest.mark.parametrize("ext", [".otf", ".ttf", ".ufo"])
def test_every_char_is_mapped_with_its_advance(written, ext):
    font = Reader(written[ext])
    assert font.cmap[0x20] == "space"
    for g in GLYPHS:
        assert font.cmap[ord(g.char)] == glyph_name(g.char)
        assert font.advance(glyph_name(g.char)) == g.advance
    # space: 0.4 × the mean advance of the glyphs
    assert font.advance("space") == round(0.4 * np.mean([g.advance for g in GLYPHS]))
    assert font.record("space") == []
    assert font.family() == SPEC.family


@pytest.mark.parametrize("ext", [".otf", ".ttf", ".ufo"])
def test_bounds_match_the_input(written, ext):
    font = Reader(written[ext])
    for g in GLYPHS:
        got = font.bounds(glyph_name(g.char))
        assert got is not None
        np.testing.assert_allclose(got, input_bounds(g), atol=2.0)


@pytest.mark.parametrize("ext, outer_ccw", [(".otf", True), (".ufo", True), (".ttf", False)])
def test_ring_has_two_contours_of_opposite_direction(written, ext, outer_ccw):
    font = Reader(written[ext])
    contours = split_contours(font.record("O"))
    assert len(contours) == 2
    outer, inner = sorted(contours, key=lambda c: -abs(area(c)))
    assert is_ccw(outer) == outer_ccw
    assert is_ccw(inner) != outer_ccw
    ring = math.pi * (RING_OUTER**2 - RING_INNER**2)
    assert abs(area(font.record("O"))) == pytest.approx(ring, rel=0.01)
    # every other glyph is outer-only and turns the same way
    for name in ("L", "I", "X"):
        for c in split_contours(font.record(name)):
            assert is_ccw(c) == outer_ccw


@pytest.mark.parametrize("ext", [".otf", ".ttf", ".ufo"])
def test_overlaps_are_removed(written, ext):
    font = Reader(written[ext])
    x = font.record("X")
    assert len(split_contours(x)) == 1
    assert abs(area(x)) == pytest.approx(EX_UNION, rel=0.01)
    # the bars alone add up to more: the crossing counts once
    assert sum(abs(area(c)) for c in split_contours(x)) < 600 * 100 + 100 * 700 - 5000


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_binary_fonts_pass_ots(written, ext):
    result = ots.sanitize(str(written[ext]), capture_output=True)
    assert result.returncode == 0, result.stderr or result.stdout


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_binary_tables(written, ext):
    tt = TTFont(written[ext])
    assert ("CFF " in tt) == (ext == ".otf") and ("glyf" in tt) == (ext == ".ttf")
    assert tt.getGlyphOrder()[:2] == [".notdef", "space"]
    assert tt["head"].fontRevision == pytest.approx(1.25)
    assert tt["head"].unitsPerEm == 1000
    name = tt["name"]
    assert name.getDebugName(1) == "Fontsession Test"
    assert name.getDebugName(2) == "Regular"
    assert name.getDebugName(4) == "Fontsession Test Regular"
    assert name.getDebugName(5).startswith("Version 1.250")
    assert name.getDebugName(6) == "FontsessionTest-Regular"
    os2 = tt["OS/2"]
    assert (os2.sTypoAscender, os2.sTypoDescender) == (800, -200)
    assert (os2.sxHeight, os2.sCapHeight) == (500, 700)
    assert os2.fsType == 0 and os2.achVendID == "NONE"
    assert os2.usWinAscent >= 800 and os2.usWinDescent >= 200
    # the same 1.2 em line everywhere
    assert os2.sTypoAscender - os2.sTypoDescender + os2.sTypoLineGap == 1200
    hhea = tt["hhea"]
    assert hhea.ascent - hhea.descent + hhea.lineGap == 1200
    # lsb is the glyph's left edge
    for g in GLYPHS:
        assert tt["hmtx"][glyph_name(g.char)][1] == pytest.approx(input_bounds(g)[0], abs=2)


def test_ufo_info(written):
    ufo = ufoLib2.Font.open(written[".ufo"])
    info = ufo.info
    assert (info.familyName, info.styleName) == ("Fontsession Test", "Regular")
    assert (info.unitsPerEm, info.ascender, info.descender) == (1000, 800, -200)
    assert (info.capHeight, info.xHeight) == (700, 500)
    assert (info.versionMajor, info.versionMinor) == (1, 250)
    assert list(ufo.glyphOrder[:2]) == [".notdef", "space"]
    assert ufo["O"].unicodes == [ord("O")]


def test_win_metrics_cover_the_glyphs(tmp_path):
    descender = GlyphShape("g", (rect(100, -260, 200, 500),), 400)
    tall = GlyphShape("d", (rect(100, 0, 200, 880),), 400)
    path = write_font(FontSpec("Deep", glyphs=(descender, tall)), tmp_path / "deep.otf")
    os2 = TTFont(path)["OS/2"]
    assert os2.usWinDescent >= 260 and os2.usWinAscent >= 880
    # one ascender and descender for every platform
    hhea = TTFont(path)["hhea"]
    assert (
        (hhea.ascent, hhea.descent) == (os2.sTypoAscender, os2.sTypoDescender) == (os2.usWinAscent, -os2.usWinDescent)
    )
    assert ots.sanitize(str(path), capture_output=True).returncode == 0


def test_build_outlines_is_integer_cubic_and_closed():
    out = build_outlines(SPEC)
    assert set(out) == {g.char for g in GLYPHS}
    for value in out.values():
        assert value[0][0] == "moveTo" and value[-1][0] == "closePath"
        for op, pts in value:
            assert op in ("moveTo", "lineTo", "curveTo", "closePath")
            for p in pts:
                assert all(isinstance(v, int) for v in p)
    assert [op for op, _ in out["I"]] == ["moveTo", "lineTo", "lineTo", "lineTo", "closePath"]


def test_hole_orientation_does_not_depend_on_the_input():
    # both circles counter-clockwise: nesting, not orientation, makes the hole
    same = GlyphShape("O", (circle(RING_OUTER, RING_CENTRE), circle(RING_INNER, RING_CENTRE)), 800)
    value = build_outlines(FontSpec("T", glyphs=(same,)))["O"]
    contours = split_contours(value)
    assert len(contours) == 2
    assert sorted(is_ccw(c) for c in contours) == [False, True]
    assert abs(area(value)) == pytest.approx(math.pi * (RING_OUTER**2 - RING_INNER**2), rel=0.01)


def test_style_outside_ribbi_uses_typographic_names(tmp_path):
    spec = FontSpec("Fontsession Test", style="Light", glyphs=(EYE,))
    path = write_font(spec, tmp_path / "l.ttf")
    name = TTFont(path)["name"]
    assert name.getDebugName(1) == "Fontsession Test Light"
    assert name.getDebugName(2) == "Regular"
    assert name.getDebugName(16) == "Fontsession Test"
    assert name.getDebugName(17) == "Light"
    assert name.getBestFamilyName() == "Fontsession Test"
    assert TTFont(path)["OS/2"].usWeightClass == 300


def test_unknown_extension_is_one_readable_line(tmp_path):
    with pytest.raises(FontsessionError) as info:
        write_font(SPEC, tmp_path / "font.woff3")
    message = str(info.value)
    assert "\n" not in message and ".woff3" in message and ".otf" in message
    assert not (tmp_path / "font.woff3").exists()


def test_bad_glyphs_raise_glyph_errors(tmp_path):
    twice = FontSpec("T", glyphs=(EYE, EYE))
    with pytest.raises(GlyphError):
        write_font(twice, tmp_path / "t.otf")
    nan = GlyphShape("N", (np.array([[0.0, 0.0], [np.nan, 1.0], [1.0, 0.0]]),), 500)
    with pytest.raises(GlyphError):
        write_font(FontSpec("T", glyphs=(nan,)), tmp_path / "t.otf")
    with pytest.raises(FontsessionError):
        write_font(FontSpec("T", glyphs=(EYE,), version="one"), tmp_path / "t.otf")


# -- typesetting: no-break space, components, kerning, style classes, names --------------

# An acute over the I of the spec, and an À-like composite: base I + mark shifted
ACUTE = GlyphShape("\u00b4", (rect(0, 0, 60, 120),), 200)
I_ACUTE = GlyphShape("\u00cd", (), 260, components=(("I", 0, 0), ("\u00b4", 100, 760)))
RICH = FontSpec(
    "Fontsession Rich",
    glyphs=GLYPHS + (ACUTE, I_ACUTE),
    revision=12,
    weight_class=700,
    width_class=3,
    italic_angle=-8.0,
    kerning=(("L", "O", -40), ("I", "O", -10), ("X", "O", -10), ("O", "X", 25), ("L", "q", -99)),
)


@pytest.fixture(scope="module")
def rich(tmp_path_factory):
    out = tmp_path_factory.mktemp("rich")
    return {ext: write_font(RICH, out / f"rich{ext}") for ext in (".otf", ".ttf", ".ufo")}


@pytest.mark.parametrize("ext", [".otf", ".ttf", ".ufo"])
def test_no_break_space_is_a_blank_glyph_as_wide_as_the_space(written, ext):
    font = Reader(written[ext])
    nbsp = font.cmap[0xA0]
    assert nbsp != font.cmap[0x20] and font.record(nbsp) == []
    assert font.advance(nbsp) == font.advance("space")


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_windows_names_only_and_a_version_naming_the_revision(rich, ext):
    tt = TTFont(rich[ext])
    assert {rec.platformID for rec in tt["name"].names} == {3}
    assert tt["name"].getDebugName(5) == "Version 1.000; fontsession revision 12"
    assert tt["name"].getDebugName(3).endswith(";r12")
    assert ots.sanitize(str(rich[ext]), capture_output=True).returncode == 0


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_style_classes_and_slant(rich, ext):
    tt = TTFont(rich[ext])
    assert (tt["OS/2"].usWeightClass, tt["OS/2"].usWidthClass) == (700, 3)
    assert tt["post"].italicAngle == pytest.approx(-8.0)
    hhea = tt["hhea"]
    # the caret leans like the letters: run / rise = tan(8°)
    assert hhea.caretSlopeRun / hhea.caretSlopeRise == pytest.approx(math.tan(math.radians(8)), abs=2e-3)


def test_ttf_turns_on_dropout_control(rich):
    prep = [line.split("\t")[0] for line in TTFont(rich[".ttf"])["prep"].program.getAssembly()]
    assert prep == ["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"]


@pytest.mark.parametrize("ext", [".ttf", ".ufo"])
def test_accented_letter_stays_components(rich, ext):
    if ext == ".ufo":
        glyph = ufoLib2.Font.open(rich[ext])[glyph_name("\u00cd")]
        comps = [(c.baseGlyph, c.transformation[4], c.transformation[5]) for c in glyph.components]
        assert not glyph.contours
    else:
        glyph = TTFont(rich[ext])["glyf"][glyph_name("\u00cd")]
        assert glyph.isComposite()
        comps = [(c.glyphName, c.x, c.y) for c in glyph.components]
    assert comps == [("I", 0, 0), ("acute", 100, 760)]


@pytest.mark.parametrize("ext", [".otf", ".ttf", ".ufo"])
def test_accented_letter_draws_its_base_and_its_shifted_mark(rich, ext):
    font = Reader(rich[ext])
    if ext == ".ufo":
        pen = BoundsPen(font.ufo)
        font.ufo[glyph_name("\u00cd")].draw(pen)
        bounds = pen.bounds
    else:
        pen = BoundsPen(font.glyph_set)
        font.glyph_set[glyph_name("\u00cd")].draw(pen)
        bounds = pen.bounds
    i = input_bounds(EYE)
    # the I from (80, 0) to (180, 700), the mark's box (0, 0)-(60, 120) moved by (100, 760)
    assert bounds == pytest.approx((min(i[0], 100), 0, max(i[2], 160), 880), abs=1)
    assert font.advance(glyph_name("\u00cd")) == 260


def test_a_component_must_be_a_simple_glyph_of_the_font(tmp_path):
    for comps in ((("Q", 0, 0),), (("\u00cd", 0, 0),), ()):
        bad = GlyphShape("\u00c1", (), 300, components=comps)
        with pytest.raises(GlyphError):
            write_font(FontSpec("T", glyphs=GLYPHS + (ACUTE, I_ACUTE, bad)), tmp_path / "t.otf")
    assert not (tmp_path / "t.otf").exists()


@pytest.mark.parametrize("ext", [".otf", ".ttf"])
def test_kerning_is_applied_by_a_shaper_pair_by_pair(rich, ext):
    pytest.importorskip("uharfbuzz")
    path = rich[ext]
    assert shaped_kerning(path, "L", "O") == -40
    assert shaped_kerning(path, "I", "O") == shaped_kerning(path, "X", "O") == -10
    assert shaped_kerning(path, "O", "X") == 25
    assert shaped_kerning(path, "O", "L") == 0 and shaped_kerning(path, "I", "X") == 0


def test_kerning_reads_back_as_classes(rich):
    from fontsession.engine.glyphs.font_facts import read_font_facts

    path = rich[".otf"]
    facts = read_font_facts(path, "LOIXq\u00cd", 1.0)
    # every pair whose characters exist, with its value; the pair with q dropped
    from fontsession.engine.glyphs.font_facts import kerning_pairs

    assert sorted(kerning_pairs(facts["kerning"])) == sorted(
        [("L", "O", -40), ("I", "O", -10), ("X", "O", -10), ("O", "X", 25)]
    )
    # I and X kern alike: one left class
    gpos = TTFont(path)["GPOS"].table
    sub = gpos.LookupList.Lookup[0].SubTable[0]
    assert sub.Format == 2
    cd1 = sub.ClassDef1.classDefs
    assert cd1.get("I", 0) == cd1.get("X", 0)


def test_bad_style_classes_are_one_readable_line(tmp_path):
    for kwargs in ({"weight_class": 0}, {"width_class": 12}, {"italic_angle": float("nan")}, {"revision": -1}):
        with pytest.raises(FontsessionError):
            write_font(FontSpec("T", glyphs=(EYE,), **kwargs), tmp_path / "t.otf")


def test_blend_specks_are_dropped_from_fitted_glyphs_only(tmp_path):
    # a 6×6 pinhole (below (0.015 × 700)² ≈ 110 units²) and a 40×40 counter
    pin = rect(100, 100, 106, 106, step=2)[::-1].copy()
    hole = rect(300, 300, 340, 340, step=5)[::-1].copy()
    fitted = GlyphShape("o", (rect(50, 0, 450, 500), pin, hole), 500)
    given = RecordingPen()
    for poly in (rect(50, 0, 450, 500, step=400), pin[::3]):
        given.moveTo(tuple(poly[0]))
        for p in poly[1:]:
            given.lineTo(tuple(p))
        given.closePath()
    drawn = GlyphShape("p", (), 500, outline=tuple(given.value))
    out = build_outlines(FontSpec("T", glyphs=(fitted, drawn)))
    assert len(split_contours(out["o"])) == 2  # outer and the counter
    assert len(split_contours(out["p"])) == 2  # as the user drew it


def test_otf_font_box_and_extents_match_a_recalculation(rich, tmp_path):
    """The OTF's head box, CFF FontBBox and hhea extents are set from the
    outlines' known bounds; fontTools' own recalculation must agree."""
    tt = TTFont(rich[".otf"])
    stored = (
        [tt["head"].xMin, tt["head"].yMin, tt["head"].xMax, tt["head"].yMax],
        list(tt["CFF "].cff.topDictIndex[0].FontBBox),
        [
            tt["hhea"].advanceWidthMax,
            tt["hhea"].minLeftSideBearing,
            tt["hhea"].minRightSideBearing,
            tt["hhea"].xMaxExtent,
        ],
    )
    fresh = TTFont(rich[".otf"])  # recalcBBoxes is on when reading
    for tag in fresh.keys():  # noqa: SIM118 -- a TTFont iterates over its tables' data, not their tags
        fresh[tag]  # decompiled tables are compiled, and recalculated, again
    fresh.save(tmp_path / "again.otf")
    again = TTFont(tmp_path / "again.otf")
    assert stored == (
        [again["head"].xMin, again["head"].yMin, again["head"].xMax, again["head"].yMax],
        list(again["CFF "].cff.topDictIndex[0].FontBBox),
        [
            again["hhea"].advanceWidthMax,
            again["hhea"].minLeftSideBearing,
            again["hhea"].minRightSideBearing,
            again["hhea"].xMaxExtent,
        ],
    )


def test_unit_wiggles_and_spikes_are_tidied_away():
    from fontsession.engine.output.outlines import _tidy

    rec = [
        ("moveTo", ((0, 0),)),
        ("lineTo", ((100, 0),)),
        ("curveTo", ((100.4, 0.6), (100.6, 0.4), (101, 1))),  # a one-unit curve
        ("lineTo", ((101, 50),)),
        ("lineTo", ((130, 50),)),
        ("lineTo", ((101, 50),)),  # a spike
        ("lineTo", ((101, 100),)),
        ("lineTo", ((0, 100),)),
        ("closePath", ()),
    ]
    out = _tidy(rec)
    assert [op for op, _ in out] == ["moveTo", "lineTo", "lineTo", "lineTo", "lineTo", "lineTo", "closePath"]
    assert (130, 50) not in [p for _, pts in out for p in pts]
    assert area(out) == pytest.approx(area(rec), abs=2)


def test_kerning_classes_group_values_within_the_tolerance_and_move_none_further():
    from fontsession.engine.output.export import kern_feature

    pairs = {
        ("A", "V"): -50,
        ("A", "T"): -40,
        ("Agrave", "V"): -48,
        ("Agrave", "T"): -42,
        ("L", "V"): -80,
        ("L", "T"): -70,
        ("A", "W"): -30,
        ("Agrave", "W"): -33,
    }
    order = ["A", "Agrave", "L", "T", "V", "W"]
    exact = kern_feature(pairs, order)
    loose = kern_feature(pairs, order, tolerance=5)
    assert exact.count("@kL") > loose.count("@kL")
    assert "@kL0 = [A Agrave];" in loose and "@kL1 = [L];" in loose
    # every pair keeps its value within the tolerance: read the classes back
    classes = dict(line.split(" = ") for line in loose.splitlines() if line.startswith("@k"))
    members = {name: value.strip("[];").split() for name, value in classes.items()}
    got = {}
    for line in loose.splitlines():
        if line.strip().startswith("pos "):
            _, left, right, v = line.split()
            for a in members[left]:
                for b in members[right]:
                    got[(a, b)] = int(v.rstrip(";"))
    assert set(got) == set(pairs)
    assert all(abs(got[p] - v) <= 5 for p, v in pairs.items())
    assert exact != loose and all(f"{v};" in exact for v in pairs.values())
