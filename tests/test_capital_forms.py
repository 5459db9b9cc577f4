"""Lowercase key characters from all-caps and small-caps faces (capital forms).

A face whose lowercase is drawn as its capitals (engine.glyphs.casing) gives
lowercase examples that convert as their capitals, scaled to cap height;
when every lowercase example is one, the generated font is all caps at the
examples' height — also through a session, which keeps that across reopening.
"""

from __future__ import annotations

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from helpers import FONTS, capitals_font, shaped_kerning

from fontsession import pipeline
from fontsession.engine.output.export import KERN_CLASS_TOLERANCE, write_fonts
from fontsession.session import Session
from fontsession.store.cache import TemplateCache

SMALL = 0.78
ROBOTO = FONTS / "roboto-latin-400-normal.woff2"


@pytest.fixture(scope="module")
def templates(small_templates):
    folder, cache = small_templates
    with TemplateCache(cache) as c:
        return pipeline.load_templates(folder, c)


@pytest.fixture(scope="module")
def fonts(tmp_path_factory):
    root = tmp_path_factory.mktemp("capitals")
    return {"caps": capitals_font(root / "caps.ttf"), "small": capitals_font(root / "small.ttf", scale=SMALL)}


def measure(font: TTFont, ch: str) -> tuple[float, float]:
    """(height of the ink, area) of ``ch`` in font units."""
    gs, cmap = font.getGlyphSet(), font.getBestCmap()
    b, a = BoundsPen(gs), AreaPen(gs)
    gs[cmap[ord(ch)]].draw(b)
    gs[cmap[ord(ch)]].draw(a)
    return b.bounds[3] - b.bounds[1], abs(a.value)


@pytest.mark.parametrize("kind", ["caps", "small"])
def test_a_capital_form_converts_as_its_capital_at_cap_height(templates, fonts, kind):
    (a, cap_a) = pipeline.parse_spec(f"{fonts[kind]}:aA")
    assert a.capital_form and not cap_a.capital_form
    ts = templates.set
    ma, mA = pipeline.convert_example(a, ts), pipeline.convert_example(cap_a, ts)
    assert (ma.char, ma.variant) == ("A", mA.variant)
    assert ma.scale * a.outline.bounds()[3] == pytest.approx(1.0)
    if kind == "small":
        assert ma.scale == pytest.approx(1 / SMALL, rel=0.02)
    # the scaled small capital is the capital: same skin, same skeleton
    assert np.abs(ma.skin - mA.skin).max() < 2e-3
    assert np.abs(ma.skeleton - mA.skeleton).max() < 2e-3


def test_an_ordinary_lowercase_is_no_capital_form(templates):
    (a,) = pipeline.parse_spec(f"{ROBOTO}:a")
    assert not a.capital_form
    assert pipeline.convert_example(a, templates.set).char == "a"


def test_small_caps_examples_make_a_small_caps_font(templates, fonts, tmp_path):
    gen = pipeline.generate(pipeline.parse_spec(f"{fonts['small']}:ae"), templates)
    assert gen.lowercase_capitals == pytest.approx(SMALL, rel=0.02)
    (otf,) = write_fonts(pipeline.font_spec(gen), [tmp_path / "small.otf"])
    with TTFont(otf) as font:
        assert font["OS/2"].sxHeight == pytest.approx(SMALL * font["OS/2"].sCapHeight, rel=0.03)
        r = gen.lowercase_capitals
        for lc in "bgkqz\u0131\u00e6":  # generated, and composed or borrowed ones
            h, area = measure(font, lc)
            H, AREA = measure(font, lc.upper() if lc != "\u0131" else "I")
            assert h == pytest.approx(r * H, rel=0.01), lc
            assert area == pytest.approx(r * r * AREA, rel=0.02), lc
        # the examples are written as given
        assert measure(font, "a")[0] == pytest.approx(SMALL * measure(font, "A")[0], rel=0.05)


def test_a_real_lowercase_example_keeps_the_lowercase(templates, fonts):
    exs = pipeline.parse_spec(f"{fonts['caps']}:a") + pipeline.parse_spec(f"{ROBOTO}:n")
    gen = pipeline.generate(exs, templates)
    assert gen.lowercase_capitals is None
    b = gen.glyphs["b"]
    assert max(c[:, 1].max() for c in b.contours) > 1.02  # b's ascender rises above the caps


def test_a_session_keeps_a_capital_form_across_reopening(fonts, small_templates, tmp_path):
    folder, cache = small_templates
    path = tmp_path / "caps.fontsession"
    with Session.create(path, templates=folder, cache=cache) as s:
        s.add([f"{fonts['small']}:e"])
        kc = s.key_char("e")
        assert kc.state == "ok"
        # the skeleton is drawn on the glyph as imported: inside its box
        ys = [y for _, y in kc.vertices.values()]
        assert max(ys) <= SMALL * kc.cap_height * 1.05
        before = s.glyphs()
    with Session.open(path, cache=cache) as s:
        v = s._version(s._key_versions()["e"])
        assert v.capital_form and v.model.char == "E"
        after = s.glyphs()

        def h(g):
            return max(c[:, 1].max() for c in g) - min(c[:, 1].min() for c in g)

        assert h(after["x"]) == pytest.approx(h(before["x"]))
        assert h(after["x"]) == pytest.approx(SMALL * h(after["X"]), rel=0.02)


def test_a_session_from_before_capital_forms_opens_and_keeps_its_key_chars(small_templates, tmp_path):
    # a file as fontsession wrote it before migration m003: no capital_form column
    folder, cache = small_templates
    path = tmp_path / "old.fontsession"
    with Session.create(path, templates=folder, cache=cache) as s:
        s.add([f"{ROBOTO}:an"])
        weights = s.revision().skin_weights
    import sqlite3

    con = sqlite3.connect(path)
    con.execute("ALTER TABLE key_chars DROP COLUMN capital_form")
    con.execute("ALTER TABLE key_chars DROP COLUMN monospaced")
    con.execute("DELETE FROM _sqlite_migrations WHERE name = 'm003_font_kind'")
    con.commit()
    con.close()
    with Session.open(path, cache=cache) as s:
        cols = {c.name for c in s.file.db["key_chars"].columns}
        assert {"capital_form", "monospaced"} <= cols
        assert [k.char for k in s.key_chars()] == ["a", "n"]
        assert all(k.state == "ok" for k in s.key_chars())
        assert not any(s._version(v).capital_form for v in s._key_versions().values())
        assert s.revision().skin_weights == weights


def test_an_all_caps_font_kerns_its_lowercase_as_its_capitals(templates, fonts, tmp_path):
    gen = pipeline.generate(pipeline.parse_spec(f"{fonts['small']}:a"), templates)
    spec = pipeline.font_spec(gen)
    kern = {(a, b): v for a, b, v in spec.kerning}
    r = gen.lowercase_capitals
    assert kern.get(("A", "V")), "the templates kern AV"
    assert kern[("a", "v")] == pytest.approx(r * kern[("A", "V")])
    assert kern[("A", "v")] == pytest.approx(r * kern[("A", "V")])
    # no pair of the templates' own lowercase is left (ß has no one-letter capital:
    # it keeps the borrowed lowercase shape, and that shape's kerning)
    lower = {(a, b) for a, b in kern if (a.islower() or b.islower()) and "ß" not in (a, b)}
    assert lower and all((a.upper(), b.upper()) in kern for a, b in lower)
    (otf,) = write_fonts(spec, [tmp_path / "k.otf"])
    # kerning classes group values within KERN_CLASS_TOLERANCE units per 1000 of the em
    tol = KERN_CLASS_TOLERANCE * spec.units_per_em / 1000 + 1
    assert shaped_kerning(otf, "a", "v") == pytest.approx(round(kern[("a", "v")]), abs=tol)


def test_the_blob_measure_skips_lowercase_that_is_an_example_capital(templates, fonts):
    """An all-caps font's ``h`` from an ``H`` example is that example, scaled: not a blend to measure."""
    from fontsession.bench.corpus import glyph_blobs

    gen = pipeline.generate(pipeline.parse_spec(f"{fonts['caps']}:Hg"), templates)
    assert gen.lowercase_capitals is not None and gen.glyphs["H"].example
    measured = glyph_blobs(gen)
    assert "h" not in measured and "H" not in measured and "g" not in measured
    assert {"n", "N", "o"} <= set(measured)  # the blends are measured, lowercase as capitals
    assert measured["n"] == pytest.approx(measured["N"], rel=1e-6)


def test_the_blob_measure_uses_the_templates_a_font_was_generated_from(templates, fonts):
    """Leave-one-out generates from a database without one template: the blob measure reads the
    weights against that database, not the whole one (their indices differ)."""
    import dataclasses

    from fontsession.bench.corpus import glyph_blobs

    drop = templates.set.ids[0]
    held = dataclasses.replace(
        templates, fonts=[f for f in templates.fonts if f.id != drop], set=templates.set.without(drop)
    )
    gen = pipeline.generate(pipeline.parse_spec(f"{fonts['caps']}:Hg"), held)
    assert gen.templates.set.n == templates.set.n - 1
    measured = glyph_blobs(gen)
    assert {"N", "O"} <= set(measured)
    # a clean blend of clean templates turns about as much as they do
    assert all(0.8 < x < 1.5 for x in measured.values()), measured
