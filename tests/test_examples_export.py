"""Every character of every template, as an example, reaches OTF and TTF intact.

Example glyphs go into the font exactly as the user gave them (pipeline.font_spec
→ engine.output.export).  One font per template holds all its characters as
examples; each is written as OTF and TTF, reopened with fontTools and compared
with the template's own glyph, read independently (fontTools decomposition +
skia-pathops overlap removal): the character is in the cmap, its glyph has
ink, the same number of contours and nearly the same area.

The weights of a blend are not what is tested here (and estimating them from
62 examples × 36 templates would take minutes), so the ``Generated`` holds
the examples alone; ``fontsession bench examples`` runs the whole pipeline.
"""

from __future__ import annotations

import pathops
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from fontTools.ttLib import TTFont
from helpers import ROOT

from fontsession import pipeline
from fontsession.engine.blending.synthesis import SynthGlyph
from fontsession.engine.conversion.templates import CHARSET
from fontsession.engine.glyphs.catalog import load_catalog
from fontsession.engine.glyphs.outline import polygons

TEMPLATES = load_catalog(ROOT / "templates")


def examples_only(examples) -> pipeline.Generated:
    """What generate() returns when every character is an example."""
    first = examples[0]
    glyphs = {
        ex.char: SynthGlyph(ex.char, "example", tuple(polygons(ex.outline)), ex.outline.advance, True)
        for ex in examples
    }
    return pipeline.Generated(
        glyphs,
        [],
        None,
        examples,
        None,
        units_per_em=first.units_per_em,
        cap_height=first.cap_height,
        ascender=(first.ascender or 0.9 * first.cap_height),
        descender=(first.descender or 0.0),
        x_height=0.7 * first.cap_height,
        family=pipeline._family_name(first),
    )


def contours_and_area(commands) -> tuple[int, float]:
    """Contours and filled area (nonzero) after overlap removal, by skia-pathops."""
    path = pathops.Path()
    pen = path.getPen()
    for op, pts in commands:
        getattr(pen, op)(*pts)
    path.simplify(fix_winding=True, clockwise=False)
    rec = RecordingPen()
    path.draw(rec)
    area = AreaPen()
    for op, pts in rec.value:
        getattr(area, op)(*pts)
    return sum(op == "closePath" for op, _ in rec.value), abs(area.value)


def source_glyph(font: TTFont, ch: str):
    glyph_set = font.getGlyphSet()
    rec = DecomposingRecordingPen(glyph_set, reverseFlipped=True)
    glyph_set[font.getBestCmap()[ord(ch)]].draw(rec)
    return contours_and_area(rec.value)


@pytest.mark.parametrize("template", TEMPLATES, ids=[t.id for t in TEMPLATES])
def test_every_char_of_the_template_as_an_example_exports(template, tmp_path):
    examples = pipeline.parse_spec(f"{template.path}:{CHARSET}")
    assert [ex.char for ex in examples] == list(CHARSET)
    gen = examples_only(examples)
    with TTFont(template.path) as source:
        expected = {ch: source_glyph(source, ch) for ch in CHARSET}
    for ext in (".otf", ".ttf"):
        out = pipeline.write_output(gen, tmp_path / f"examples{ext}")
        with TTFont(out) as font:
            assert ("CFF " in font) == (ext == ".otf") and ("glyf" in font) == (ext == ".ttf")
            cmap = font.getBestCmap()
            glyph_set = font.getGlyphSet()
            for ch in CHARSET:
                assert ord(ch) in cmap, (ext, ch)
                rec = RecordingPen()
                glyph_set[cmap[ord(ch)]].draw(rec)
                assert rec.value, (ext, ch)
                n, area = contours_and_area(rec.value)
                n_src, area_src = expected[ch]
                assert n == n_src, (ext, ch, n, n_src)
                # integer coordinates (and TrueType's quadratics) move the area a little
                assert area == pytest.approx(area_src, rel=0.01, abs=40), (ext, ch)
