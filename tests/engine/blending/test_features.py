"""The examples' own stroke ends on every glyph (fontsession.engine.blending.features).

* stroke ends are of a kind by where the model puts them (feet, heads, x-height heads, tails);
* a template's own glyph leaves nothing for the blend to miss;
* an example whose feet are wider than the blend's widens the feet of the glyphs generated
  from it — and only the feet: the stem between them keeps its thickness.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import SMALL_SET_CHARS, SMALL_SET_IDS, cheapest_compatible, template_glyph, template_set

from fontsession.engine.blending.estimate import Problem, estimate, example_rows
from fontsession.engine.blending.features import EndFeatures, _caps, end_features, end_kind
from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.blending.synthesis import synthesize
from fontsession.engine.conversion.templates import models

IDS = list(SMALL_SET_IDS)
TID = "roboto-latin-400-normal"


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, SMALL_SET_CHARS)


def _model(ch, variant="default"):
    return next(m for m in models()[ch] if m.variant == variant)


def _kinds(ch, variant="default"):
    m = _model(ch, variant)
    return {m.vertices[v].name: end_kind(m, v) for v in range(len(m.vertices)) if m.degree(v) == 1}


def test_stroke_ends_are_of_a_kind_by_where_the_model_puts_them():
    assert set(_kinds("A").values()) == {"foot"}
    assert sorted(_kinds("H").values()) == ["foot", "foot", "head", "head"]
    assert _kinds("l", "stem") == {"top": "head", "foot": "foot"}
    assert _kinds("l", "tail")["tail"] is None  # a tail curls across: not a foot
    assert "xhead" in _kinds("n").values() and "foot" in _kinds("n").values()
    assert "tail" in _kinds("p").values()
    assert set(_kinds("c").values()) == {None}  # open ends do not read as one feature
    assert _kinds("r", "plain")["arm"] is None and _kinds("r", "plain")["foot"] == "foot"
    assert all(end_kind(_model("o"), v) is None for v in range(len(_model("o").vertices)))


def _fit(ts, exs):
    problem = Problem.from_rows([example_rows(ts, m, g) for g, m in exs])
    return estimate(problem, "fast")


def _blended(ts, est, g):
    stack = ts.stack(g.char, g.variant)
    return np.tensordot(stack.member_weights(est.skin_weights), stack.skins, axes=1)


def _slab_feet(g, m, spread):
    """``g`` with every foot cap widened: each point moved away from its cap's middle by
    ``spread`` times its distance, horizontally (a wider, flatter foot)."""
    skin = g.skin.copy()
    for _, kind, sl in _caps(m):
        if kind == "foot":
            cap = skin[sl]
            mid = cap[[0, -1]].mean(axis=0)
            t = np.linspace(0.0, 1.0, len(cap))
            bump = np.sin(np.pi * t)  # the cap's two ends stay where the sides meet them
            cap[:, 0] += spread * (cap[:, 0] - mid[0]) * bump
            skin[sl] = cap
    return replace(g, skin=skin)


def test_a_templates_own_glyph_leaves_nothing_to_carry(ts):
    g = cheapest_compatible(template_glyph(TID, "A"))
    m = _model("A", g.variant)
    est = _fit(ts, [(g, m)])
    feats = end_features([g], [m], [_blended(ts, est, g)])
    r = feats.residual("foot", False)
    assert r is not None and np.abs(r).max() < 0.05


def _foot_width(contours, band=0.03):
    """Ink width of the lowest ``band`` cap of a glyph's leftmost stem (from its points)."""
    pts = np.concatenate(contours)
    low = pts[pts[:, 1] < pts[:, 1].min() + band]
    left = low[low[:, 0] < np.median(pts[:, 0])]
    return float(np.ptp(left[:, 0]))


def _stem_width(contours):
    from fontsession.bench.typometry import font_params

    return font_params({"H": contours})["stem"]["H"]


def test_wider_feet_of_the_example_widen_every_foot_and_nothing_else(ts):
    g = cheapest_compatible(template_glyph(TID, "A"))
    m = _model("A", g.variant)
    est = _fit(ts, [(g, m)])
    wide = _slab_feet(g, m, 0.6)
    feats = end_features([wide], [m], [_blended(ts, est, g)])
    assert isinstance(feats, EndFeatures) and feats
    plain, _ = synthesize(ts, models(), "H", est)
    carried, _ = synthesize(ts, models(), "H", est, feats)
    assert _foot_width(carried["H"].contours) > 1.15 * _foot_width(plain["H"].contours)

    # the head of H is a stroke end of another kind: the A has none, so it stays the blend's
    def top(cs):
        return float(np.ptp([p[0] for c in cs for p in c if p[1] > 0.97 * np.concatenate(cs)[:, 1].max()]))

    assert top(carried["H"].contours) == pytest.approx(top(plain["H"].contours), rel=0.05)
    assert _stem_width(carried["H"].contours) == pytest.approx(_stem_width(plain["H"].contours), rel=0.03)
    # and a glyph with no foot of its own (o) is untouched
    o_plain, _ = synthesize(ts, models(), "o", est)
    o_carried, _ = synthesize(ts, models(), "o", est, feats)
    assert all(np.allclose(a, b) for a, b in zip(o_plain["o"].contours, o_carried["o"].contours, strict=True))
