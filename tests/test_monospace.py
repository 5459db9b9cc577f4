"""Examples from monospaced fonts make monospaced fonts (and proportional ones proportional).

A font whose letters all set on one advance is monospaced (FontSource);
when every example comes from one, only the monospaced templates blend (as
long as there are three), every glyph is centred on the examples' advance,
the font has no kerning, and the exporter marks it fixed pitch.  Proportional
examples change none of this.
"""

from __future__ import annotations

import numpy as np
import pytest
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from helpers import FONTS, template_font

from fontsession import pipeline
from fontsession.engine.output.export import FontSpec, GlyphShape, fixed_pitch, write_fonts
from fontsession.session import Session

MONO = FONTS / "roboto-mono-latin-400-normal.woff2"
COURIER = FONTS / "courier-prime-latin-400-normal.woff2"
ROBOTO = FONTS / "roboto-latin-400-normal.woff2"


@pytest.fixture(scope="module")
def templates():
    return pipeline.load_templates()


def test_monospaced_fonts_are_told_from_proportional_ones(templates):
    assert template_font("roboto-mono-latin-400-normal").monospaced
    assert template_font("courier-prime-latin-400-normal").monospaced
    assert not template_font("roboto-latin-400-normal").monospaced
    assert not template_font("lora-latin-400-normal").monospaced
    mono = pipeline.monospaced_templates(templates.set)
    ids = [t for t, m in zip(templates.set.ids, mono) if m]
    assert "roboto-mono-400-normal" in ids and "roboto-400-normal" not in ids
    assert mono.sum() >= pipeline.MIN_POSTURE_TEMPLATES


def test_a_monospaced_example_blends_monospaced_templates_on_its_own_advance(templates, tmp_path):
    (ex,) = pipeline.parse_spec(f"{MONO}:A")
    assert ex.monospaced
    gen = pipeline.generate([ex], templates)
    mono = dict(zip(templates.set.ids, pipeline.monospaced_templates(templates.set)))
    w = gen.estimate.skin_weights
    assert sum(wi for t, wi in zip(templates.set.ids, w) if not mono[t]) < 1e-9
    assert gen.cell == pytest.approx(ex.outline.advance)
    for ch in "MWilm.":
        g = gen.glyphs[ch]
        assert g.advance == pytest.approx(gen.cell)
        xs = np.concatenate([c[:, 0] for c in g.contours])
        assert xs.min() == pytest.approx(gen.cell - xs.max(), abs=1e-6)  # centred
    otf, ttf = write_fonts(pipeline.font_spec(gen), [tmp_path / "m.otf", tmp_path / "m.ttf"])
    for path in (otf, ttf):
        with TTFont(path) as font:
            marks = {name for name, cls in font["GDEF"].table.GlyphClassDef.classDefs.items() if cls == 3}
            widths = {font["hmtx"][g][0] for g in font.getGlyphOrder() if g not in marks}
            assert widths == {round(ex.outline.advance * ex.cap_height)}
            assert marks and {font["hmtx"][g][0] for g in marks} == {0}  # combining marks take no room
            assert font["post"].isFixedPitch == 1
            assert (font["OS/2"].panose.bFamilyType, font["OS/2"].panose.bProportion) == (2, 9)
            # no kerning: the GPOS holds the mark attachment only
            assert {r.FeatureTag for r in font["GPOS"].table.FeatureList.FeatureRecord} == {"mark", "mkmk"}
            # composites and borrowed glyphs stay inside their cell too
            gs, cmap = font.getGlyphSet(), font.getBestCmap()
            cell = font["hmtx"][cmap[ord("A")]][0]
            for ch in "ÀÆ&@\u00e9\u201c":
                pen = BoundsPen(gs)
                gs[cmap[ord(ch)]].draw(pen)
                x0, _, x1, _ = pen.bounds
                assert x0 + x1 == pytest.approx(cell, abs=2), ch


def test_proportional_examples_stay_proportional(templates, tmp_path):
    gen = pipeline.generate(pipeline.parse_spec(f"{ROBOTO}:A"), templates)
    assert gen.cell is None
    (otf,) = write_fonts(pipeline.font_spec(gen), [tmp_path / "p.otf"])
    with TTFont(otf) as font:
        assert len({font["hmtx"][g][0] for g in font.getGlyphOrder()}) > 10
        assert font["post"].isFixedPitch == 0 and "GPOS" in font
    # nor blended from monospaced templates
    mono = pipeline.monospaced_templates(templates.set)
    assert gen.estimate.skin_weights[mono].sum() < 1e-9
    # a monospaced and a proportional example together: not monospaced, and
    # every template may blend
    mixed = pipeline.parse_spec(f"{MONO}:A") + pipeline.parse_spec(f"{ROBOTO}:g")
    assert pipeline.generate(mixed, templates).cell is None
    m = pipeline.template_mask(mixed, templates.set)  # the posture rule still applies
    assert m is None or (m[mono].all() and m[~mono & ~templates.set.italic].all())


def test_fixed_pitch_is_one_advance_for_every_glyph_with_a_width():
    sq = (np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]),)
    same = FontSpec("T", glyphs=(GlyphShape("a", sq, 600), GlyphShape("b", sq, 600), GlyphShape("\u0301", sq, 0)))
    assert fixed_pitch(same) == 600
    other = FontSpec("T", glyphs=(GlyphShape("a", sq, 600), GlyphShape("b", sq, 500)))
    assert fixed_pitch(other) is None


def test_a_session_of_monospaced_key_chars_stays_monospaced_when_reopened(small_templates, tmp_path):
    folder, cache = small_templates
    path = tmp_path / "mono.fontsession"
    with Session.create(path, templates=folder, cache=cache) as s:
        s.add([f"{COURIER}:Ag"])
        adv = set(s.font_metrics()["advances"].values())
    assert len(adv) == 2 and 0.0 in adv  # one cell, and the combining marks' zero
    with Session.open(path, cache=cache) as s:
        assert all(s._version(v).monospaced for v in s._key_versions().values())
        assert set(s.font_metrics()["advances"].values()) == adv
