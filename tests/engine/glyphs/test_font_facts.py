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
    assert decompose("\u00ed") == ("\u0131", "\u00b4")  # í: dotless i under the acute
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
    tt.flavor = None  # HarfBuzz reads sfnt, not WOFF2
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
    base, mark, dx, dy = marks["\u00c9"]  # É
    assert (base, mark) == ("E", "\u00b4") and dy > -0.05 and abs(dx) < 0.3
    base, mark, _, dy = marks["\u00e7"]  # ç: the cedilla hangs below c
    assert mark == "\u00b8" and dy > -0.05
    assert marks["\u00ed"][0] == "\u0131"
    assert set(marks) <= {c for c in OUTPUT_CHARSET if decompose(c)}


def test_style_classes():
    italic = read_font_facts(LORA_ITALIC, "A", open_font(LORA_ITALIC).cap_height)
    assert italic["italic_angle"] < 0 and italic["weight_class"] == 400
    mono = read_font_facts(MONO, OUTPUT_CHARSET, open_font(MONO).cap_height)
    assert kerning_pairs(mono["kerning"]) == []  # monospaced: nothing to kern
    assert set("AZaz09!?") <= set(mono["chars"])


def _kerning_pair_by_pair(font, chars_of, scale):
    """The kerning as :func:`read_font_facts` read it before class kerning
    was walked by nonzero class: every (first, second) pair of every
    subtable checked in turn, the first subtable of a lookup that defines a
    pair winning."""
    from fontsession.engine.glyphs.font_facts import _pair_subtables, _value

    total, wanted = {}, set(chars_of)
    for subs in _pair_subtables(font):
        seen = set()
        for st in subs:
            if st.Format == 1:
                for first, pset in zip(st.Coverage.glyphs, st.PairSet):
                    for rec in pset.PairValueRecord if first in wanted else ():
                        key = (first, rec.SecondGlyph)
                        if rec.SecondGlyph in wanted and key not in seen:
                            seen.add(key)
                            total[key] = total.get(key, 0) + _value(rec.Value1)
            elif st.Format == 2:
                cd1, cd2 = st.ClassDef1.classDefs, st.ClassDef2.classDefs
                for first in (g for g in st.Coverage.glyphs if g in wanted):
                    row = st.Class1Record[cd1.get(first, 0)].Class2Record
                    for second in wanted:
                        c2 = cd2.get(second, 0)
                        key = (first, second)
                        if c2 < len(row) and key not in seen:
                            seen.add(key)
                            total[key] = total.get(key, 0) + _value(row[c2].Value1)
    left, right, value = [], [], []
    for (a, b), v in sorted(total.items()):
        for ca in chars_of[a] if v else ():
            for cb in chars_of[b]:
                left.append(ca)
                right.append(cb)
                value.append(round(v * scale, 5))
    return {"left": "".join(left), "right": "".join(right), "value": value}


def test_kerning_equals_the_pair_by_pair_reading_for_every_template():
    from fontsession.engine.glyphs.catalog import load_catalog
    from fontsession.engine.glyphs.font_facts import _kerning

    kerned = 0
    for f in load_catalog():
        font = TTFont(f.path, lazy=True)
        cmap = font.getBestCmap()
        chars_of = {}
        for ch in OUTPUT_CHARSET:
            if ord(ch) in cmap:
                chars_of.setdefault(cmap[ord(ch)], []).append(ch)
        got = _kerning(font, chars_of, 0.0015)
        assert got == _kerning_pair_by_pair(font, chars_of, 0.0015), f.id
        kerned += bool(got["value"])
    assert kerned >= 30  # the others are monospaced or not kerned


@pytest.mark.parametrize("path", [LORA, LORA_ITALIC, MONO])
def test_facts_of_the_open_font_equal_the_facts_of_the_file(path):
    import json

    from fontsession.engine.glyphs.font_facts import decoded_sfnt

    src = open_font(path)
    font = decoded_sfnt(src)
    assert font is src._backend().font  # the FontSource's own decode, not a new one
    own = read_font_facts(path, OUTPUT_CHARSET, src.cap_height, font)
    assert json.dumps(own) == json.dumps(read_font_facts(path, OUTPUT_CHARSET, src.cap_height))


def test_a_collection_is_not_read_through_its_open_font(tmp_path):
    from fontTools.ttLib import TTCollection

    from fontsession.engine.glyphs.font_facts import decoded_sfnt

    tt = TTFont(LORA)
    tt.flavor = None
    collection = TTCollection()
    collection.fonts = [tt]
    path = tmp_path / "lora.ttc"
    collection.save(path)
    src = open_font(path)  # the first font of the collection
    assert src.has("A") and decoded_sfnt(src) is None
    with pytest.raises(Exception):  # noqa: B017 -- as before: a collection has no facts, whatever fontTools raises
        read_font_facts(path, "A", src.cap_height)
