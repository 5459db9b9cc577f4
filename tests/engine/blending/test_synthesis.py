"""Generating characters from weights (fontsession.engine.blending.synthesis; DESIGN §2.6).

With all the weight on one template T, every character T has comes out as
T's own glyph (up to the layout's resampling): same filled area, same
bounds, same contours with outer contours counter-clockwise and holes
clockwise.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import (
    SMALL_SET_CHARS,
    SMALL_SET_IDS,
    TEMPLATE_METRICS,
    cheapest_compatible,
    template_font,
    template_glyph,
    template_glyphs,
    template_set,
)

from fontsession.engine.blending.estimate import Estimate
from fontsession.engine.blending.morph import TemplateSet, blend_skeleton, build_template_set
from fontsession.engine.blending.synthesis import contours_of, synthesize
from fontsession.engine.conversion.templates import models
from fontsession.engine.glyphs.outline import polygons, signed_area

IDS = list(SMALL_SET_IDS)
CHARS = SMALL_SET_CHARS
METRICS = {t: TEMPLATE_METRICS for t in IDS}


def best(tid: str, ch: str):
    return cheapest_compatible(template_glyph(tid, ch))


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, CHARS)


def onehot_estimate(n: int, skin: int, skeleton: int | None = None) -> Estimate:
    ws = np.eye(n)[skin]
    wt = np.eye(n)[skin if skeleton is None else skeleton]
    return Estimate(ws, wt, 0.0, 0.0)


def _inside(pt: np.ndarray, poly: np.ndarray) -> bool:
    x, y = pt
    ax, ay = poly[:, 0], poly[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    cross = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = ax + (y - ay) * (bx - ax) / (by - ay)
    return bool(np.sum(cross & (x < xi)) % 2)


def depths(contours) -> list[int]:
    """How many other contours each contour lies inside (0: outer, 1: hole)."""
    out = []
    for i, c in enumerate(contours):
        probe = c[0]
        out.append(sum(_inside(probe, d) for j, d in enumerate(contours) if j != i))
    return out


@pytest.mark.parametrize("tid", IDS)
def test_one_hot_weights_reproduce_the_templates_glyphs(ts, tid):
    t = IDS.index(tid)
    glyphs, failed = synthesize(ts, models(), CHARS, onehot_estimate(ts.n, t))
    has = [ch for ch in CHARS if best(tid, ch) is not None]
    assert len(has) >= 5
    for ch in has:
        assert ch in glyphs, ch
        g = glyphs[ch]
        own = best(tid, ch)
        outline = template_font(tid).outline(ch)
        assert g.char == ch and g.variant == own.variant and not g.example
        assert g.advance == pytest.approx(own.advance, abs=1e-12)
        assert np.allclose(g.skeleton, own.skeleton, atol=1e-12)
        # area with signs: outer CCW positive, holes negative
        area = sum(signed_area(c) for c in g.contours)
        assert area == pytest.approx(outline.area(), rel=0.02), ch
        pts = np.vstack(g.contours)
        bounds = np.concatenate([pts.min(axis=0), pts.max(axis=0)])
        assert np.abs(bounds - np.asarray(outline.bounds())).max() < 0.02, ch
        # as many contours and holes as the glyph itself
        src = polygons(outline)
        assert len(g.contours) == len(src), ch
        assert sorted(depths(g.contours)) == sorted(depths(src)), ch
    assert failed == [ch for ch in CHARS if ch not in glyphs]


@pytest.mark.parametrize("tid", IDS)
def test_contours_are_closed_and_oriented(ts, tid):
    glyphs, _ = synthesize(ts, models(), CHARS, onehot_estimate(ts.n, IDS.index(tid)))
    holes = 0
    for ch, g in glyphs.items():
        assert g.contours
        for c, depth in zip(g.contours, depths(g.contours)):
            assert c.ndim == 2 and c.shape[1] == 2 and len(c) >= 3
            assert np.isfinite(c).all()
            # no repeated points, nor the first point repeated at the end
            step = np.linalg.norm(c - np.roll(c, 1, axis=0), axis=1)
            assert step.min() > 1e-9, ch
            a = signed_area(c)
            if depth % 2 == 0:
                assert a > 0, (ch, "outer contour not counter-clockwise")
            else:
                assert a < 0, (ch, "hole not clockwise")
                holes += 1
    assert holes >= 2  # A and o at least


def test_chars_without_models_or_templates_fail(ts):
    est = onehot_estimate(ts.n, 0)
    glyphs, failed = synthesize(ts, models(), "A!éBo", est)
    # '!' and 'é' have no skeleton model; 'B' has one, but no template in this set
    assert failed == ["!", "é", "B"]
    assert set(glyphs) == {"A", "o"}


def test_a_template_lacking_a_char_gets_its_stand_ins(ts):
    lora = IDS.index("lora-latin-400-normal")
    glyphs = {k: v for k, v in template_glyphs(IDS, CHARS).items() if k != (IDS[lora], "K")}
    small = build_template_set(IDS, glyphs, METRICS)
    stack = small.stack("K", "default")
    assert lora not in stack.members
    sub = int(stack.substitutes()[lora])
    assert sub == int(np.argmin(small.distances[lora, stack.members]))
    out, failed = synthesize(small, models(), "K", onehot_estimate(small.n, lora))
    assert failed == []
    model = next(m for m in models()["K"] if m.variant == "default")
    want = contours_of(model, stack.skins[sub])
    assert len(out["K"].contours) == len(want)
    for a, b in zip(out["K"].contours, want):
        assert np.array_equal(a, b)


def test_skeleton_weights_place_the_outline_and_the_advance(ts, monkeypatch):
    """Style of Lora on the skeleton of Roboto Black: the skeleton and the advance follow ΩT.

    (Without the turning limit: carried that far, Lora's outline turns more than Lora's own,
    and a glyph that does follows its heaviest template — the tests at the end.)"""
    import fontsession.engine.blending.synthesis as synth

    monkeypatch.setattr(synth, "TOWARDS_MAIN", ())
    lora, black = IDS.index("lora-latin-400-normal"), IDS.index("roboto-latin-900-normal")
    glyphs, failed = synthesize(ts, models(), "AHo", onehot_estimate(ts.n, lora, black))
    assert failed == []
    for ch, g in glyphs.items():
        stack = ts.stack(ch, g.variant)
        assert g.variant == best(IDS[lora], ch).variant
        assert np.allclose(g.skeleton, blend_skeleton(stack, np.eye(ts.n)[black]), atol=1e-12)
        assert g.advance == pytest.approx(best(IDS[black], ch).advance, abs=1e-12)
        pts = np.vstack(g.contours)
        assert np.isfinite(pts).all()
        # the outline moved onto the other skeleton: not Lora's own glyph
        own = np.vstack(contours_of(next(m for m in models()[ch] if m.variant == g.variant), best(IDS[lora], ch).skin))
        assert pts.shape == own.shape
        assert np.abs(pts - own).max() > 0.02


def test_synth_glyph_draws_into_a_pen():
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.recordingPen import RecordingPen

    from fontsession.engine.blending.synthesis import SynthGlyph

    outer = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    hole = np.array([[0.25, 0.25], [0.25, 0.75], [0.75, 0.75], [0.75, 0.25]], float)
    g = SynthGlyph("o", "default", (outer, hole), 1.2)
    rec = RecordingPen()
    g.draw(rec)
    assert [op for op, _ in rec.value].count("moveTo") == 2
    assert [op for op, _ in rec.value].count("closePath") == 2
    area = AreaPen()
    g.draw(area)
    assert abs(area.value) == pytest.approx(1.0 - 0.25)


# -- a glyph whose templates' shapes do not mix ------------------------------------------------


def _lora_roboto_black(ts, lora: float = 0.6) -> Estimate:
    w = np.zeros(ts.n)
    w[IDS.index("lora-latin-400-normal")] = lora
    w[IDS.index("roboto-latin-900-normal")] = 1.0 - lora
    return Estimate(w, w, 0.0, 0.0)


def test_a_glyph_within_the_turning_limit_is_the_plain_blend(ts, monkeypatch):
    """Lora's A and Roboto Black's, 60/40, turn 1.12 times as much as the two do: within the
    limit (1.15), so the glyph is blended as it is."""
    import fontsession.engine.blending.synthesis as synth
    from fontsession.engine.blending.blobs import excess_turning

    est = _lora_roboto_black(ts)
    g = synth.synthesize_char(ts, models(), "A", est)
    monkeypatch.setattr(synth, "TOWARDS_MAIN", ())
    plain = synth.synthesize_char(ts, models(), "A", est)
    assert 1.05 < excess_turning(ts, models(), plain, est.skin_weights) <= synth.TURN_LIMIT
    assert len(g.contours) == len(plain.contours)
    assert all(np.array_equal(a, b) for a, b in zip(g.contours, plain.contours))


def test_a_glyph_that_turns_too_much_follows_its_heaviest_template(ts, monkeypatch):
    """The same blend against a limit it breaks: half-way towards Lora (the heaviest) and, as
    no mixture of the two turns as little as one of them, all the way: Lora's own A, skin,
    skeleton and advance."""
    import fontsession.engine.blending.synthesis as synth
    from fontsession.engine.blending.blobs import excess_turning

    est = _lora_roboto_black(ts)
    monkeypatch.setattr(synth, "TURN_LIMIT", 1.0)
    g = synth.synthesize_char(ts, models(), "A", est)
    lora = synth.synthesize_char(ts, models(), "A", onehot_estimate(ts.n, IDS.index("lora-latin-400-normal")))
    assert len(g.contours) == len(lora.contours)
    assert all(np.array_equal(a, b) for a, b in zip(g.contours, lora.contours))
    assert g.advance == lora.advance and np.array_equal(g.skeleton, lora.skeleton)
    # what set it off: the plain blend turns more than its two templates do, on the mean
    monkeypatch.setattr(synth, "TOWARDS_MAIN", ())
    plain = synth.synthesize_char(ts, models(), "A", est)
    assert excess_turning(ts, models(), plain, est.skin_weights) > 1.0


def test_turning_of_a_whole_stack_at_once_is_each_glyphs_own(ts):
    """blobs.skins_turning (every member of a stack in one pass) gives what glyph_turning gives
    for each member's own contours, repeated points skipped alike."""
    from fontsession.engine.blending.blobs import glyph_turning, skins_turning
    from fontsession.engine.conversion.correspondence import layout

    for (ch, variant), stack in ts.stacks.items():
        model = next(m for m in models()[ch] if m.variant == variant)
        got = skins_turning(stack.skins, layout(model).face_sizes())
        want = [glyph_turning(contours_of(model, s)) for s in stack.skins]
        assert got == pytest.approx(want, abs=1e-9)
        assert (got >= 2 * np.pi - 1e-9).all()  # a closed outline turns at least once
