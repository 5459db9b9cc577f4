"""Caching conversions: GlyphModel serialisation and the template database's
invalidation rules (fontsession.engine.conversion.convert, fontsession.engine.conversion.templates,
fontsession.store.template_db).
"""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from fontsession.engine.conversion import convert as convert_mod
from fontsession.engine.conversion import templates as templates_mod
from fontsession.engine.conversion.convert import GlyphModel
from fontsession.engine.conversion.skeleton_model import validate
from fontsession.engine.conversion.templates import convert_char, model_version, models
from fontsession.engine.glyphs.outline import open_font
from fontsession.store.cache import TemplateCache
from fontsession.store.template_db import load_template_glyphs

ROOT = Path(__file__).resolve().parents[3]
FONT = ROOT / "templates" / "fonts" / "roboto-latin-400-normal.woff2"
CHARS = "AHOgx"
META = ("char", "variant", "compatible", "reason", "cost", "advance", "lsb")


def assert_same_model(a: GlyphModel, b: GlyphModel) -> None:
    for name in META:
        va, vb = getattr(a, name), getattr(b, name)
        assert type(va) is type(vb), name
        assert va == vb or (isinstance(va, float) and math.isnan(va) and math.isnan(vb)), name
    for name in ("skin", "skeleton"):
        va, vb = getattr(a, name), getattr(b, name)
        if va is None:
            assert vb is None, name
        else:
            assert vb is not None and vb.dtype == np.float64 and va.shape == vb.shape, name
            assert np.array_equal(va, vb), name


# -- GlyphModel bytes ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def roboto_g():
    font = open_font(FONT)
    return [c.model for c in convert_char(font, "g", models()["g"])]


def test_round_trip_of_a_compatible_model(roboto_g):
    gm = next(m for m in roboto_g if m.compatible)
    assert gm.skin is not None and gm.skin.size > 0 and math.isfinite(gm.cost)
    back = GlyphModel.from_bytes(gm.to_bytes())
    assert_same_model(gm, back)
    # exact: bit-for-bit the same floats
    assert back.skin.tobytes() == gm.skin.astype(np.float64).tobytes()
    assert back.advance == gm.advance and back.advance > 0


def test_round_trip_of_an_incompatible_model(roboto_g):
    gm = next(m for m in roboto_g if not m.compatible)
    assert gm.reason and gm.skin is None and gm.cost == float("inf")
    back = GlyphModel.from_bytes(gm.to_bytes())
    assert_same_model(gm, back)
    assert back.skin is None and back.skeleton is None


def test_round_trip_of_unusual_values():
    skin = np.array([[0.1, -2.5e-17], [1e300, -0.0], [np.pi, 1 / 3]])
    gm = GlyphModel(
        "§",
        "odd_one",
        False,
        "the stroke a–b is ‘too short’ ✓",
        skin,
        skin[:1] * 2,
        cost=float("inf"),
        advance=0.123456789012345,
        lsb=-0.0,
    )
    back = GlyphModel.from_bytes(gm.to_bytes())
    assert_same_model(gm, back)
    assert math.copysign(1.0, back.lsb) == -1.0


# -- the template database -----------------------------------------------------------------------


@pytest.fixture
def template_dir(tmp_path: Path) -> Path:
    d = tmp_path / "templates"
    d.mkdir()
    shutil.copy(FONT, d / FONT.name)
    return d


def n_conversions(table, chars=CHARS) -> int:
    return sum(len(table.get(c, ())) for c in chars)


def load(template_dir, cache):
    return load_template_glyphs(template_dir, cache, chars=CHARS, jobs=1)


def assert_same_glyphs(r1, r2, skip=()):
    assert r1.glyphs.keys() == r2.glyphs.keys()
    for key in r1.glyphs:
        if key[1] in skip:
            continue
        a, b = r1.glyphs[key], r2.glyphs[key]
        assert [m.variant for m in a] == [m.variant for m in b]
        for ma, mb in zip(a, b):
            assert_same_model(ma, mb)


def test_second_load_comes_from_the_cache(template_dir, tmp_path):
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r1 = load(template_dir, cache)
        assert len(r1.fonts) == 1
        fid = r1.fonts[0].id
        assert r1.computed == n_conversions(models()) > 0
        assert set(r1.glyphs) == {(fid, c) for c in CHARS}
        for c in CHARS:
            assert [m.variant for m in r1.glyphs[(fid, c)]] == [m.variant for m in models()[c]]
        assert any(m.compatible for ms in r1.glyphs.values() for m in ms)
        assert glyph_rows(cache) == r1.computed

        r2 = load(template_dir, cache)
        assert r2.computed == 0
        assert_same_glyphs(r1, r2)
    # ... and from a fresh connection to the same file
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r3 = load(template_dir, cache)
        assert r3.computed == 0
        assert_same_glyphs(r1, r3)


def glyph_versions(cache):
    """Converter versions of glyph rows (the cache also keeps one font-metrics row per font)."""
    return {v for v in cache.stats()["converters"] if not v.startswith(("metrics-", "facts-"))}


def glyph_rows(cache):
    return sum(n for v, n in cache.stats()["converters"].items() if not v.startswith(("metrics-", "facts-")))


def test_a_new_converter_version_recomputes_everything(template_dir, tmp_path, monkeypatch):
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r1 = load(template_dir, cache)
        old_versions = glyph_versions(cache)
        m = models()["A"][0]
        before = model_version(m)
        # model_version reads the name templates imported from convert: bump both.
        monkeypatch.setattr(convert_mod, "CONVERTER_VERSION", "test-bump")
        monkeypatch.setattr(templates_mod, "CONVERTER_VERSION", "test-bump")
        assert model_version(m) != before and model_version(m).startswith("test-bump")
        r2 = load(template_dir, cache)
        assert r2.computed == r1.computed == n_conversions(models())
        assert_same_glyphs(r1, r2)  # same code, same results
        versions = glyph_versions(cache)
        assert versions.isdisjoint(old_versions)  # the old rows were pruned
        assert glyph_rows(cache) == r1.computed
        r3 = load(template_dir, cache)
        assert r3.computed == 0


def test_editing_one_model_invalidates_only_that_character(template_dir, tmp_path, monkeypatch):
    table = models()
    (x_model,) = table["x"]
    i = x_model.index("cross")
    cross = x_model.vertices[i]
    moved = dataclasses.replace(cross, prior=(cross.prior[0], cross.prior[1] + 0.01))
    edited = dataclasses.replace(x_model, vertices=x_model.vertices[:i] + (moved,) + x_model.vertices[i + 1 :])
    assert validate(edited) == []
    assert model_version(edited) != model_version(x_model)
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r1 = load(template_dir, cache)
        # models() caches the default table under the key None; the database
        # reads it through models(), so seed that cache with the edited table.
        new_table = dict(table)
        new_table["x"] = (edited,)
        monkeypatch.setitem(templates_mod._MODELS, None, new_table)
        assert models()["x"] == (edited,)
        r2 = load(template_dir, cache)
        assert r2.computed == len(new_table["x"]) == 1
        assert_same_glyphs(r1, r2, skip="x")
        fid = r1.fonts[0].id
        assert [m.variant for m in r2.glyphs[(fid, "x")]] == ["default"]
        assert glyph_rows(cache) == r1.computed  # the stale 'x' row was pruned
        r3 = load(template_dir, cache)
        assert r3.computed == 0


# -- metrics and facts -------------------------------------------------------------------------


def direct_extras(path):
    """A template's metrics and facts read straight from the file (no pool, no worker's font)."""
    from fontsession.engine.conversion.templates import OUTPUT_CHARSET
    from fontsession.engine.glyphs.extended import template_facts
    from fontsession.engine.glyphs.font_facts import borrowed_chars, borrowed_outlines

    src = open_font(path)
    cap = src.cap_height
    facts = template_facts(path, OUTPUT_CHARSET, cap)
    facts["outlines"] = borrowed_outlines(src, borrowed_chars(OUTPUT_CHARSET, models()))
    return (src.ascender / cap, src.descender / cap, src.x_height / cap, 1.0), facts


def test_metrics_and_facts_read_in_the_pool_equal_the_files(template_dir, tmp_path):
    metrics, facts = direct_extras(FONT)
    assert facts["kerning"]["value"] and facts["marks"] and facts["outlines"]
    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r1 = load_template_glyphs(template_dir, cache, chars=CHARS, jobs=2)  # worker processes
        fid = r1.fonts[0].id
        assert r1.metrics == {fid: metrics} and r1.facts == {fid: facts}
        r2 = load(template_dir, cache)  # from the cache
        # read from the cache, a template's facts stay JSON until something reads them
        assert isinstance(r2.facts.undecoded(fid), bytes)
        assert r2.facts.get(fid) == facts and r2.facts.undecoded(fid) is r2.facts[fid]
        assert r2.computed == 0 and r2.metrics == r1.metrics and r2.facts == r1.facts


def test_missing_facts_alone_are_read_again(template_dir, tmp_path, monkeypatch):
    from fontsession.store import template_db

    with TemplateCache(tmp_path / "c.sqlite") as cache:
        r1 = load(template_dir, cache)
        monkeypatch.setattr(template_db, "FACTS_VERSION", "facts-test-bump")
        r2 = load(template_dir, cache)
        assert r2.computed == 0  # the glyphs come from the cache
        assert r2.facts == r1.facts == {r1.fonts[0].id: direct_extras(FONT)[1]}
        assert r2.metrics == r1.metrics
        assert cache.stats()["converters"]["facts-test-bump"] == 1
