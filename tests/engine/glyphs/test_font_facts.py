"""Kerning, accent placement and style classes read from real template fonts."""

from __future__ import annotations

import pytest
from fontTools.ttLib import TTFont

from fontsession.engine.conversion.templates import OUTPUT_CHARSET
from fontsession.engine.glyphs.catalog import templates_dir
from fontsession.engine.glyphs.font_facts import decompose, kerning_pairs, read_font_facts
from fontsession.engine.glyphs.outline import open_font

FONTS = templates_dir() / "fonts"
LORA = FONTS / "lora-latin-400-normal.woff2"
LORA_ITALIC = FONTS / "lora-latin-400-italic.woff2"
MONO = FONTS / "roboto-mono-latin-400-normal.woff2"


@pytest.fixture(scope="module")
def lora():
    return read_font_facts(LORA, OUTPUT_CHARSET, open_font(LORA).cap_height)


def test_decompose():
    assert decompose("\u00c0") == ("A", "`")
    assert decompose("\u00ed") == ("\u0131", "\u00b4")     # í: dotless i under the acute
    assert decompose("\u00e7") == ("c", "\u00b8")
    assert decompose("\u00c5") == ("A", "\u02da")
    assert decompose("A") is None and decompose("\u00c6") is None and decompose("\u00f8") is None


def test_kerning_matches_what_a_shaper_applies(lora):
    uharfbuzz = pytest.importorskip("uharfbuzz")
    kern = {(a, b): v for a, b, v in kerning_pairs(lora["kerning"])}
    assert len(kern) > 1000
    import io

    sfnt = io.BytesIO()
    tt = TTFont(LORA)
    tt.flavor = None        # HarfBuzz reads sfnt, not WOFF2
    tt.save(sfnt)
    font = uharfbuzz.Font(uharfbuzz.Face(uharfbuzz.Blob(sfnt.getvalue())))
    cap = open_font(LORA).cap_height

    def shaped(pair):
        def width(on):
            buf = uharfbuzz.Buffer()
            buf.add_str(pair)
            buf.guess_segment_properties()
            uharfbuzz.shape(font, buf, {"kern": on})
            return sum(p.x_advance for p in buf.glyph_positions)
        return width(True) - width(False)

    for pair in ["AV", "To", "LT", "Va", "\u00c0V", "T\u00f6", "r,", "AA", "oo"]:
        assert kern.get(tuple(pair), 0.0) * cap == pytest.approx(shaped(pair), abs=0.6), pair
    assert kern[("A", "V")] < 0 and kern[("T", "o")] < 0


def test_marks_sit_above_and_below_their_bases(lora):
    marks = lora["marks"]
    base, mark, dx, dy = marks["\u00c9"]             # É
    assert (base, mark) == ("E", "\u00b4") and dy > -0.05 and abs(dx) < 0.3
    base, mark, _, dy = marks["\u00e7"]               # ç: the cedilla hangs below c
    assert mark == "\u00b8" and dy > -0.05
    assert marks["\u00ed"][0] == "\u0131"
    assert set(marks) <= {c for c in OUTPUT_CHARSET if decompose(c)}


def test_style_classes():
    italic = read_font_facts(LORA_ITALIC, "A", open_font(LORA_ITALIC).cap_height)
    assert italic["italic_angle"] < 0 and italic["weight_class"] == 400
    mono = read_font_facts(MONO, OUTPUT_CHARSET, open_font(MONO).cap_height)
    assert kerning_pairs(mono["kerning"]) == []        # monospaced: nothing to kern
    assert set("AZaz09!?") <= set(mono["chars"])
