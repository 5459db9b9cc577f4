"""The morphable model (fontsession.engine.blending.morph; DESIGN §2.2).

Built from real conversions of four template fonts: Roboto Regular and
Black, Lora and Abril Fatface, chars ``A M g o``.  The ``g`` of these fonts
comes in three variants (Roboto single-storey, Lora double-storey, Abril
open-tailed) and some variants fail to convert, so stacks have different
members; ``M`` converts compatibly as two variants in every font.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import TEMPLATE_METRICS, cheapest_compatible, template_glyph, template_glyphs, template_set

from fontsession.engine.blending.morph import (
    TemplateSet,
    blend_advance,
    blend_skeleton,
    blend_skin,
    build_template_set,
    template_distances,
)

IDS = [
    "roboto-latin-400-normal",
    "lora-latin-400-normal",
    "roboto-latin-900-normal",
    "abril-fatface-latin-400-normal",
]
CHARS = "AMgo"
METRICS = {t: TEMPLATE_METRICS for t in IDS}


def glyphs() -> dict:
    return template_glyphs(IDS, CHARS)


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, CHARS, tags={IDS[1]: ("serif",)}, italic={IDS[0]: False})


def best_compatible(tid: str, ch: str):
    return cheapest_compatible(template_glyph(tid, ch))


def onehot(n: int, i: int) -> np.ndarray:
    w = np.zeros(n)
    w[i] = 1.0
    return w


# -- the fixture is what the tests assume ---------------------------------------------------------


def test_fixture_has_incompatible_and_multi_variant_conversions():
    gl = glyphs()
    assert any(not g.compatible for gms in gl.values() for g in gms)
    # a template glyph that converts compatibly as two variants
    assert any(sum(g.compatible for g in gms) >= 2 for gms in gl.values())
    # and the g's do not all agree on the variant
    assert len({best_compatible(t, "g").variant for t in IDS}) >= 2


# -- stacks --------------------------------------------------------------------------------------


def test_stacks_hold_only_compatible_models(ts):
    assert ts.ids == IDS and ts.n == len(IDS)
    for (ch, variant), s in ts.stacks.items():
        assert s.char == ch and s.variant == variant and s.n_templates == ts.n
        assert len(s.members) == len(s.skins) == len(s.skeletons) == len(s.advances) > 0
        assert list(s.members) == sorted(set(s.members.tolist()))
        for k, i in enumerate(s.members):
            g = next(g for g in glyphs()[(IDS[i], ch)] if g.variant == variant)
            assert g.compatible
            assert np.array_equal(s.skins[k], g.skin)
            assert np.array_equal(s.skeletons[k], g.skeleton)
            assert s.advances[k] == g.advance


def test_each_template_is_in_exactly_one_variant_per_char_its_best(ts):
    for ch in CHARS:
        stacks = ts.variants(ch)
        members = np.concatenate([s.members for s in stacks])
        assert len(members) == len(set(members.tolist())), ch  # at most one variant
        for i, tid in enumerate(IDS):
            best = best_compatible(tid, ch)
            holding = [s.variant for s in stacks if i in s.members]
            if best is None:
                assert holding == []
            else:
                assert holding == [best.variant], (tid, ch)
    # e.g. every M fits "arched" too, but is blended only as its best variant
    assert {s.variant for s in ts.variants("M")} == {best_compatible(t, "M").variant for t in IDS}


def test_glyphs_of_unknown_templates_are_ignored():
    gl = dict(glyphs())
    gl[("stranger", "A")] = gl[(IDS[0], "A")]
    ts = build_template_set(IDS, gl, METRICS)
    assert ts.ids == IDS
    assert len(ts.stack("A", "default").members) == len(IDS)


def test_full_gives_every_template_its_substitutes_arrays(ts):
    for s in ts.stacks.values():
        full = s.full("skins")
        assert full.shape == (ts.n,) + s.skins.shape[1:]
        for t in range(ts.n):
            assert np.array_equal(full[t], s.skins[s.substitutes()[t]])


# -- blending -------------------------------------------------------------------------------------


def test_one_hot_blend_is_exactly_that_template(ts):
    for s in ts.stacks.values():
        for k, i in enumerate(s.members):
            w = onehot(ts.n, i)
            assert np.array_equal(blend_skin(s, w), s.skins[k])
            assert np.array_equal(blend_skeleton(s, w), s.skeletons[k])
            assert blend_advance(s, w) == s.advances[k]


def test_half_half_blend_is_the_midpoint(ts):
    checked = 0
    for s in ts.stacks.values():
        if len(s.members) < 2:
            continue
        w = np.zeros(ts.n)
        w[s.members[:2]] = 0.5
        assert np.allclose(blend_skin(s, w), 0.5 * (s.skins[0] + s.skins[1]), rtol=0, atol=1e-12)
        assert np.allclose(blend_skeleton(s, w), 0.5 * (s.skeletons[0] + s.skeletons[1]), rtol=0, atol=1e-12)
        assert blend_advance(s, w) == pytest.approx(0.5 * (s.advances[0] + s.advances[1]), abs=1e-12)
        checked += 1
    assert checked >= 4


def test_missing_template_lends_its_weight_to_the_nearest_member(ts):
    lent = 0
    for s in ts.stacks.values():
        sub = s.substitutes()
        assert sub.shape == (ts.n,)
        assert np.array_equal(sub[s.members], np.arange(len(s.members)))
        for t in range(ts.n):
            if t in s.members:
                continue
            nearest = int(np.argmin(ts.distances[t, s.members]))
            assert sub[t] == nearest, (s.char, s.variant, IDS[t])
            mw = s.member_weights(onehot(ts.n, t))
            assert np.array_equal(mw, onehot(len(s.members), nearest))
            assert np.array_equal(blend_skin(s, onehot(ts.n, t)), s.skins[nearest])
            lent += 1
    assert lent >= 3  # the g stacks lack most templates


def test_member_weights_sum_to_one_never_negative(ts):
    rng = np.random.default_rng(3)
    for s in ts.stacks.values():
        for _ in range(20):
            w = rng.dirichlet(np.full(ts.n, 0.5))
            mw = s.member_weights(w)
            assert mw.shape == (len(s.members),)
            assert (mw >= 0).all()
            assert mw.sum() == pytest.approx(1.0, abs=1e-12)
            # own weight plus what the templates it stands in for lend it
            want = np.array([w[s.substitutes() == k].sum() for k in range(len(s.members))])
            assert np.allclose(mw, want, rtol=0, atol=1e-12)
        # unnormalised weights are normalised
        assert np.allclose(s.member_weights(3.0 * w), s.member_weights(w), rtol=0, atol=1e-12)


def test_pick_variant_follows_own_weight(ts):
    lora, roboto = IDS.index("lora-latin-400-normal"), IDS.index("roboto-latin-400-normal")
    assert ts.pick_variant("g", onehot(ts.n, lora)).variant == best_compatible(IDS[lora], "g").variant
    assert ts.pick_variant("g", onehot(ts.n, roboto)).variant == best_compatible(IDS[roboto], "g").variant
    assert ts.pick_variant("B", onehot(ts.n, 0)) is None


def test_variants_read_only_the_stacks_of_their_character(ts):
    """A stored set's stacks are read when first asked for: looking for one character's
    variants must not read every stack (it once read the whole set, 0.1 s an overview)."""
    import dataclasses
    from collections.abc import Mapping

    class Counting(Mapping):
        def __init__(self, stacks):
            self.stacks, self.read = stacks, []

        def __getitem__(self, key):
            self.read.append(key)
            return self.stacks[key]

        def __iter__(self):
            return iter(self.stacks)

        def __len__(self):
            return len(self.stacks)

    counting = Counting(ts.stacks)
    lazy = dataclasses.replace(ts, stacks=counting)
    for ch in "gAB":
        counting.read.clear()
        want = [s for (c, _v), s in ts.stacks.items() if c == ch]
        assert lazy.variants(ch) == want
        assert counting.read == [key for key in ts.stacks if key[0] == ch]
    assert len([k for k in ts.stacks if k[0] == "g"]) > 1  # a character of several variants was asked


# -- distances ----------------------------------------------------------------------------------


def test_template_distances_symmetric_zero_diagonal(ts):
    d = template_distances(ts)
    assert d.shape == (ts.n, ts.n)
    assert np.allclose(d, d.T, rtol=1e-12, atol=1e-12)
    assert np.array_equal(np.diag(d), np.zeros(ts.n))
    off = d[~np.eye(ts.n, dtype=bool)]
    assert np.isfinite(off).all() and (off > 0).all()
    assert np.array_equal(ts.distances, d)


def test_a_duplicate_template_is_at_distance_zero():
    gl = dict(glyphs())
    for ch in CHARS:
        gl[("copy", ch)] = gl[(IDS[1], ch)]
    ts = build_template_set(IDS + ["copy"], gl, {**METRICS, "copy": METRICS[IDS[1]]})
    d = ts.distances
    assert d[1, 4] == pytest.approx(0.0, abs=1e-9)
    assert d[0, 4] == pytest.approx(d[0, 1], rel=1e-9)


def test_templates_without_common_glyphs_are_infinitely_far():
    gl = {("a", "A"): glyphs()[(IDS[0], "A")], ("b", "o"): glyphs()[(IDS[1], "o")]}
    ts = build_template_set(["a", "b"], gl, {"a": METRICS[IDS[0]], "b": METRICS[IDS[1]]})
    assert np.isinf(ts.distances[0, 1]) and np.isinf(ts.distances[1, 0])
    assert ts.distances[0, 0] == 0.0 and ts.distances[1, 1] == 0.0
    # each stands in for the other where it is the only one
    assert np.array_equal(ts.stack("A", "default").substitutes(), [0, 0])
    assert np.array_equal(ts.stack("o", "default").substitutes(), [0, 0])


# -- leaving one template out ---------------------------------------------------------------------


@pytest.mark.parametrize("drop", IDS)
def test_without_removes_the_template_everywhere(ts, drop):
    j = IDS.index(drop)
    keep = [i for i in range(ts.n) if i != j]
    out = ts.without(drop)
    assert out.ids == [IDS[i] for i in keep] and out.n == ts.n - 1
    assert np.array_equal(out.metrics, ts.metrics[keep])
    assert out.tags == [ts.tags[i] for i in keep]
    assert np.array_equal(out.italic, ts.italic[keep])
    assert np.array_equal(out.distances, ts.distances[np.ix_(keep, keep)])
    old_to_new = {old: new for new, old in enumerate(keep)}
    for key, s in ts.stacks.items():
        kept_rows = [k for k, i in enumerate(s.members) if i != j]
        if not kept_rows:
            assert key not in out.stacks
            continue
        t = out.stacks[key]
        assert t.n_templates == out.n
        assert t.members.tolist() == [old_to_new[int(s.members[k])] for k in kept_rows]
        assert np.array_equal(t.skins, s.skins[kept_rows])
        assert np.array_equal(t.skeletons, s.skeletons[kept_rows])
        assert np.array_equal(t.advances, s.advances[kept_rows])
        sub = t.substitutes()
        assert sub.shape == (out.n,) and (sub >= 0).all() and (sub < len(t.members)).all()
        assert np.array_equal(sub[t.members], np.arange(len(t.members)))
        for u in range(out.n):
            if u not in t.members:
                assert sub[u] == int(np.argmin(out.distances[u, t.members]))
        # a kept template's one-hot blend is unchanged
        for k, i in zip(kept_rows, t.members):
            assert np.array_equal(blend_skin(t, onehot(out.n, int(i))), s.skins[k])
        rng = np.random.default_rng(0)
        mw = t.member_weights(rng.dirichlet(np.ones(out.n)))
        assert (mw >= 0).all() and mw.sum() == pytest.approx(1.0, abs=1e-12)
    assert all(drop != out.ids[i] for s in out.stacks.values() for i in s.members)


@pytest.mark.parametrize("drop", IDS)
def test_without_stacks_match_a_fresh_build(ts, drop):
    rest = [t for t in IDS if t != drop]
    fresh = build_template_set(rest, glyphs(), METRICS)
    out = ts.without(drop)
    assert set(out.stacks) == set(fresh.stacks)
    for key, s in fresh.stacks.items():
        assert np.array_equal(out.stacks[key].members, s.members)
        assert np.array_equal(out.stacks[key].skins, s.skins)


def test_without_an_unknown_id_changes_nothing(ts):
    out = ts.without("no-such-template")
    assert out.ids == ts.ids
    assert set(out.stacks) == set(ts.stacks)
    for key, s in ts.stacks.items():
        assert np.array_equal(out.stacks[key].members, s.members)
        assert np.array_equal(out.stacks[key].substitutes(), s.substitutes())


# -- a conversion that runs against all the others --------------------------------------------------


def _w_crossed(ids, swap=None, rng=None):
    """GlyphModels of the crossed ``w`` for ``ids``, skeletons at the model's priors plus a little
    noise; the template ``swap`` has two vertices exchanged (bottom-left placed at the top)."""
    from fontsession.engine.conversion.convert import GlyphModel
    from fontsession.engine.conversion.templates import models

    model = next(m for m in models()["w"] if m.variant == "crossed")
    names = [v.name for v in model.vertices]
    base = np.array([v.prior for v in model.vertices], dtype=np.float64)
    rng = rng or np.random.default_rng(0)
    out = {}
    for tid in ids:
        sk = base + rng.normal(scale=0.02, size=base.shape)
        if tid == swap:
            a, b = names.index("bot_l"), names.index("top_l")
            sk[[a, b]] = sk[[b, a]]
        out[(tid, "w")] = [
            GlyphModel("w", "crossed", True, skin=np.zeros((4, 2)), skeleton=sk, cost=1.0),
            GlyphModel("w", "zigzag", True, skin=np.zeros((6, 2)), skeleton=np.zeros((5, 2)), cost=2.0),
        ]
    return out


def test_a_conversion_whose_edge_runs_against_every_other_falls_back_to_its_next_variant():
    ids = ["a", "b", "c", "d", "e"]
    metrics = {t: (1.0, -0.25, 0.5, 1.0) for t in ids}
    ts = build_template_set(ids, _w_crossed(ids, swap="c"), metrics)
    assert [ids[i] for i in ts.stack("w", "crossed").members] == ["a", "b", "d", "e"]
    assert [ids[i] for i in ts.stack("w", "zigzag").members] == ["c"]  # its next best conversion
    clean = build_template_set(ids, _w_crossed(ids), metrics)
    assert len(clean.stack("w", "crossed").members) == 5 and clean.stack("w", "zigzag") is None


def test_without_several_removes_each_of_them(ts):
    drop = IDS[:2]
    out = ts.without(*drop)
    assert out.ids == IDS[2:] and out.n == ts.n - 2
    assert np.array_equal(out.metrics, ts.metrics[2:])
    assert np.array_equal(out.distances, ts.distances[2:, 2:])
    for key, s in out.stacks.items():
        assert s.n_templates == out.n
        assert np.array_equal(
            s.skins, ts.stacks[key].skins[[k for k, i in enumerate(ts.stacks[key].members) if IDS[i] not in drop]]
        )
    # the same as leaving them out one at a time
    one_by_one = ts.without(drop[0]).without(drop[1])
    assert one_by_one.ids == out.ids
    for key, s in out.stacks.items():
        assert np.array_equal(one_by_one.stacks[key].members, s.members)
        assert np.array_equal(one_by_one.stacks[key].substitutes(), s.substitutes())
