"""The stacks' facts (turning, letter noise) kept in the template cache beside the conversions."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from helpers import FONTS

from fontsession import pipeline
from fontsession.engine.blending import stack_facts
from fontsession.store.cache import TemplateCache
from fontsession.store.template_db import prime_stack_facts


@pytest.fixture
def cache_copy(small_templates, tmp_path):
    """(template folder, a private copy of the warm cache, facts included)."""
    folder, cache = small_templates
    mine = tmp_path / "templates.sqlite"
    shutil.copy(cache, mine)
    return folder, mine


def fresh_facts(stack, model):
    """The facts of a copy of ``stack`` computed from nothing."""
    import dataclasses

    bare = dataclasses.replace(stack, facts={})
    return stack_facts.compute(bare, model)


def model_of(char, variant):
    from fontsession.engine.conversion.templates import models

    return next(m for m in models()[char] if m.variant == variant)


def test_a_second_load_reads_every_stack_fact_from_the_cache(cache_copy, monkeypatch):
    folder, path = cache_copy
    monkeypatch.setattr(stack_facts, "compute", lambda *a: pytest.fail("computed again"))
    with TemplateCache(path) as c:
        ts = pipeline.load_templates(folder, c).set
    assert len(ts.stacks) > 50
    for (_ch, _variant), stack in ts.stacks.items():
        assert set(stack.facts) == {"turns", "glyph_turning", "noise"}
        assert stack.facts["turns"].shape == stack.skins.shape[:2]
    monkeypatch.undo()
    # and what was read is exactly what computing them gives
    for key in [("A", "default"), ("g", "single"), ("K", "default")]:
        stack = ts.stacks.get(key) or next(s for (c, _), s in ts.stacks.items() if c == key[0])
        fresh = fresh_facts(stack, model_of(stack.char, stack.variant))
        assert np.array_equal(fresh["turns"], stack.facts["turns"])
        assert np.array_equal(fresh["glyph_turning"], stack.facts["glyph_turning"])
        assert fresh["noise"] == stack.facts["noise"]


def test_facts_of_a_changed_stack_are_never_read(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        ts = pipeline.load_templates(folder, c).set
        stack = next(s for (ch, _), s in ts.stacks.items() if ch == "O")
        old = stack.facts["glyph_turning"].copy()
        # the same stack with its first member's skin dented: another digest, new facts
        stack.skins = stack.skins.copy()
        stack.skins[0, ::7] *= 1.05
        stack.facts.clear()
        assert prime_stack_facts(ts, c) == 1
        assert not np.array_equal(stack.facts["glyph_turning"], old)
        fresh = fresh_facts(stack, model_of(stack.char, stack.variant))
        assert np.array_equal(fresh["glyph_turning"], stack.facts["glyph_turning"])
        assert prime_stack_facts(ts, c) == 0  # and now it is stored too


def test_an_unreadable_stored_fact_is_computed_again_and_replaced(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        n = c.db.execute(
            "UPDATE conversions SET payload = x'7b7d0a00' WHERE converter = ? AND char = 'A'", [stack_facts.VERSION]
        ).rowcount
        assert n >= 1
        # the stored template set holds the facts too: without it, the load builds the set
        # from the conversions and reads the facts' rows
        assert c.drop_sets() > 0
    with TemplateCache(path) as c:
        ts = pipeline.load_templates(folder, c).set
        stack = next(s for (ch, _), s in ts.stacks.items() if ch == "A")
        assert stack.facts["turns"].shape == stack.skins.shape[:2]
        assert prime_stack_facts(ts, c) == 0


def test_generation_is_the_same_with_stored_or_computed_facts(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        templates = pipeline.load_templates(folder, c)
    spec = f"{FONTS / 'roboto-latin-400-normal.woff2'}:AKg"
    a = pipeline.generate(pipeline.parse_spec(spec), templates)
    for stack in templates.set.stacks.values():
        stack.facts.clear()
    b = pipeline.generate(pipeline.parse_spec(spec), templates)
    assert np.array_equal(a.estimate.skin_weights, b.estimate.skin_weights)
    assert a.glyphs.keys() == b.glyphs.keys()
    for ch in a.glyphs:
        for x, y in zip(a.glyphs[ch].contours, b.glyphs[ch].contours):
            assert np.array_equal(np.asarray(x), np.asarray(y))


def test_facts_round_trip_exactly_and_never_fit_another_stack(cache_copy):
    folder, path = cache_copy
    with TemplateCache(path) as c:
        ts = pipeline.load_templates(folder, c).set
    stack = next(iter(ts.stacks.values()))
    back = stack_facts.decode(stack_facts.encode(stack.facts))
    assert back["noise"] == stack.facts["noise"]
    for k in ("turns", "glyph_turning"):
        assert back[k].dtype == np.float64 and np.array_equal(back[k], stack.facts[k])
    other = next(s for s in ts.stacks.values() if s.skins.shape[1] != stack.skins.shape[1])
    with pytest.raises(ValueError):
        stack_facts.prime(other, back)
    with pytest.raises(ValueError):
        stack_facts.decode(stack_facts.encode(stack.facts)[:-8])
    assert stack_facts.digest(stack) != stack_facts.digest(other)
