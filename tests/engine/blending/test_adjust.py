"""Global adjustments beyond the blend and the coherence penalty (fontsession.engine.blending.adjust).

* each adjustment does to an outline what it says (area, width, shear);
* estimated jointly with the weights, a template's own glyphs made wider
  or heavier are recognised as that template *plus* that adjustment;
* without a reason to adjust, nothing is adjusted;
* the coherence penalty keeps a blend off templates that disagree.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import SMALL_SET_CHARS, SMALL_SET_IDS, cheapest_compatible, rect, shoelace, template_glyph, template_set

from fontsession.engine.blending.adjust import (
    CoherentProblem,
    apply_glyph,
    estimate_adjusted,
    normals,
    shape_distances,
    with_consensus,
)
from fontsession.engine.blending.estimate import Problem, example_rows
from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.blending.synthesis import SynthGlyph, synthesize
from fontsession.engine.conversion.templates import models

IDS = list(SMALL_SET_IDS)


@pytest.fixture(autouse=True)
def unspread(monkeypatch):
    """Without the spread prior: a template's own glyphs are that template alone."""
    import fontsession.engine.blending.estimate as est_module

    monkeypatch.setattr(est_module, "SPREAD", 0.0)


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, SMALL_SET_CHARS)


def square_glyph(char="o"):
    return SynthGlyph(char, "default", (rect(0.0, 0.0, 0.5, 0.5)[::1].copy(),), 0.6)


def dense_square(n=50):
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    side = [
        np.stack([t, np.zeros(n)], 1),
        np.stack([np.ones(n), t], 1),
        np.stack([1 - t, np.ones(n)], 1),
        np.stack([np.zeros(n), 1 - t], 1),
    ]
    return 0.5 * np.concatenate(side)  # counter-clockwise, 0.5 × 0.5


def test_weight_offsets_along_the_outward_normal():
    sq = dense_square()
    assert shoelace(sq) > 0
    g = SynthGlyph("o", "default", (sq,), 0.6)
    out = apply_glyph(g, {"weight": 0.01}, 0.5)
    # a true offset with mitred corners: the area grows by exactly perimeter · d + 4 d²
    grown = shoelace(out.contours[0]) - shoelace(sq)
    assert grown == pytest.approx(2.0 * 0.01 + 4 * 0.01**2)
    assert out.advance == pytest.approx(0.6 + 0.02)
    thinner = apply_glyph(g, {"weight": -0.01}, 0.5)
    assert shoelace(thinner.contours[0]) < shoelace(sq)


def test_a_hole_gets_smaller_when_heavier():
    hole = dense_square()[::-1] * 0.5 + 0.1  # clockwise
    g = SynthGlyph("o", "default", (dense_square(), hole), 0.6)
    out = apply_glyph(g, {"weight": 0.01}, 0.5)
    assert abs(shoelace(out.contours[1])) < abs(shoelace(hole))


def test_width_and_slant_are_affine():
    sq = dense_square()
    g = SynthGlyph("H", "default", (sq,), 0.6)
    wide = apply_glyph(g, {"width": 0.2}, 0.5)
    assert np.ptp(wide.contours[0][:, 0]) == pytest.approx(0.5 * 1.2)
    assert np.ptp(wide.contours[0][:, 1]) == pytest.approx(0.5)
    assert wide.advance == pytest.approx(0.72)
    slanted = apply_glyph(g, {"slant": 0.2}, 0.5)
    top = slanted.contours[0][np.argmax(slanted.contours[0][:, 1])]
    assert top[0] >= 0.5 * 0.2 - 1e-9  # the top moved right by 0.2·y
    assert shoelace(slanted.contours[0]) == pytest.approx(shoelace(sq))  # a shear keeps the area


def test_xheight_stretches_lowercase_only_up_to_the_x_height():
    sq = dense_square() * 2.0  # 0 … 1 tall
    low = apply_glyph(SynthGlyph("h", "default", (sq,), 1.0), {"xheight": 0.1}, 0.5)
    assert low.contours[0][:, 1].max() == pytest.approx(1.0 + 0.1 * 0.5)
    assert low.contours[0][:, 1].min() == pytest.approx(0.0)
    cap = apply_glyph(SynthGlyph("H", "default", (sq,), 1.0), {"xheight": 0.1}, 0.5)
    assert np.allclose(cap.contours[0], sq)


def _example(tid, ch):
    g = cheapest_compatible(template_glyph(tid, ch))
    return g, next(m for m in models()[ch] if m.variant == g.variant)


def _problem(ts, exs):
    return Problem.from_rows([example_rows(ts, m, g) for g, m in exs])


@pytest.mark.parametrize("tid", ["roboto-latin-400-normal", "lora-latin-400-normal"])
def test_a_templates_own_glyphs_need_no_adjustment(ts, tid):
    exs = [_example(tid, ch) for ch in "AKMg"]
    est = estimate_adjusted(
        _problem(ts, exs),
        [g for g, _ in exs],
        [m for _, m in exs],
        ts.metrics[:, 2],
        which=("weight", "width", "slant", "xheight", "contrast"),
    )
    assert est.skin_weights[IDS.index(tid)] > 0.9
    assert all(abs(v) < 0.005 for v in est.adjustments.values()), est.adjustments


def test_a_wider_heavier_template_is_that_template_plus_the_adjustment(ts):
    from dataclasses import replace

    tid = "roboto-latin-400-normal"
    exs = []
    for ch in "AKMH":
        g, m = _example(tid, ch)
        skin = g.skin.copy()
        skin = skin + 0.015 * normals(m, skin)
        skin[:, 0] *= 1.12
        skel = g.skeleton.copy()
        skel[:, 0] *= 1.12
        exs.append((replace(g, skin=skin, skeleton=skel), m))
    est = estimate_adjusted(
        _problem(ts, exs), [g for g, _ in exs], [m for _, m in exs], ts.metrics[:, 2], which=("weight", "width")
    )
    assert est.skin_weights[IDS.index(tid)] > 0.6, est.skin_weights
    # the ridge shrinks the adjustments a little, never flips or doubles them
    assert 0.06 < est.adjustments["width"] < 0.14, est.adjustments
    assert 0.007 < est.adjustments["weight"] < 0.02, est.adjustments
    # the skeleton weights are found with the width undone: still that template
    assert est.skeleton_weights[IDS.index(tid)] > 0.6, est.skeleton_weights
    # and every generated glyph comes out wider than the template's own
    glyphs, _ = synthesize(ts, models(), "o", est)
    own = cheapest_compatible(template_glyph(tid, "o")).skin
    assert np.ptp(np.concatenate(glyphs["o"].contours)[:, 0]) > 1.05 * np.ptp(own[:, 0])


def _sheared(tid, chars, shear):
    exs = []
    for ch in chars:
        g, m = _example(tid, ch)
        skin, skel = g.skin.copy(), g.skeleton.copy()
        skin[:, 0] += shear * skin[:, 1]
        skel[:, 0] += shear * skel[:, 1]
        exs.append((replace(g, skin=skin, skeleton=skel), m))
    return exs


@pytest.mark.parametrize("degrees", [8.0, 14.0])
def test_an_oblique_is_the_upright_template_plus_its_slant(ts, degrees):
    exs = _sheared("roboto-latin-400-normal", "AKMH", np.tan(np.radians(degrees)))
    est = estimate_adjusted(
        _problem(ts, exs),
        [g for g, _ in exs],
        [m for _, m in exs],
        ts.metrics[:, 2],
        which=("weight", "width", "slant"),
    )
    got = np.degrees(np.arctan(est.adjustments["slant"]))
    assert 0.75 * degrees < got < 1.1 * degrees, est.adjustments


def test_a_slant_of_a_degree_or_two_is_upright(ts):
    from fontsession.engine.blending.adjust import UPRIGHT

    shear = 0.5 * UPRIGHT  # about 1.5 degrees: what one letter's asymmetry gives
    exs = _sheared("roboto-latin-400-normal", "AKMH", shear)
    which = ("weight", "width", "slant")
    est = estimate_adjusted(_problem(ts, exs), [g for g, _ in exs], [m for _, m in exs], ts.metrics[:, 2], which=which)
    assert est.adjustments["slant"] == 0.0
    # the other adjustments are solved again without it, not left as they were with it
    assert abs(est.adjustments["width"]) < 0.02 and abs(est.adjustments["weight"]) < 0.005, est.adjustments
    from fontsession.bench.typometry import font_params

    glyphs, _ = synthesize(ts, models(), "H", est)
    # the generated H stands upright, read off its raster as a type designer would
    assert abs(font_params({"H": glyphs["H"].contours})["slant"]["H"]) < 0.3


def test_shape_distances_symmetric_and_zero_on_the_diagonal(ts):
    d = shape_distances(ts)
    assert d.shape == (ts.n, ts.n)
    assert np.allclose(d, d.T) and np.allclose(np.diag(d), 0.0) and (d >= 0).all()
    assert d[0, 2] > 0 and d[0, 1] > 0


def test_coherence_pulls_the_blend_towards_fewer_templates(ts):
    exs = [_example("roboto-latin-400-normal", ch) for ch in "AKMg"]
    # a held-out-like example: a mixture of two quite different templates
    from dataclasses import replace

    mixed = []
    for (g, m), ch in zip(exs, "AKMg"):
        other, _ = _example("lora-latin-400-normal", ch)
        if other.variant != g.variant:
            continue
        mixed.append(
            (replace(g, skin=0.65 * g.skin + 0.35 * other.skin, skeleton=0.65 * g.skeleton + 0.35 * other.skeleton), m)
        )
    p = _problem(ts, mixed)
    args = ([g for g, _ in mixed], [m for _, m in mixed], ts.metrics[:, 2])
    free = estimate_adjusted(p, *args, which=(), ts=ts, coherence=0.0)
    tight = estimate_adjusted(p, *args, which=(), ts=ts, coherence=5.0)

    def spread(w):
        return float(w @ shape_distances(ts) @ w)

    assert free.skin_weights[1] == pytest.approx(0.35, abs=0.05)
    assert spread(tight.skin_weights) < 0.8 * spread(free.skin_weights)
    assert tight.skin_weights[0] > free.skin_weights[0]  # towards the template that carries the style
    assert isinstance(
        CoherentProblem(
            **{k: getattr(p, k) for k in ("n", "skel_A", "skel_b", "skin_A", "skin_b", "tangents", "target", "mask")}
        ),
        Problem,
    )


def test_excess_turning_of_a_templates_own_glyph_is_one(ts):
    from fontsession.engine.blending.blobs import excess_turning
    from fontsession.engine.blending.estimate import Estimate

    w = np.zeros(ts.n)
    w[IDS.index("lora-latin-400-normal")] = 1.0
    est = Estimate(w, w, 0.0, 0.0)
    glyphs, _ = synthesize(ts, models(), "AKo", est)
    for g in glyphs.values():
        assert excess_turning(ts, models(), g, w) == pytest.approx(1.0, abs=1e-6)


def test_emboldening_a_tight_concave_curve_leaves_no_loop_or_speck():
    from fontsession.engine.blending.blobs import total_turning

    # an L with a sharp inner corner: emboldened by more than nothing, it must stay one contour
    ell = np.array([[0, 0], [0.5, 0], [0.5, 0.1], [0.1, 0.1], [0.1, 0.7], [0, 0.7]], float)
    dense = np.concatenate([np.linspace(a, b, 30, endpoint=False) for a, b in zip(ell, np.roll(ell, -1, axis=0))])
    out = apply_glyph(SynthGlyph("L", "default", (dense,), 0.6), {"weight": 0.03}, 0.5)
    assert len(out.contours) == 1
    # a true offset: every corner stays one corner, so the outline turns exactly as much
    # (a swallowtail or speck would add a whole turn, 2π, more)
    assert total_turning(out.contours[0]) == pytest.approx(total_turning(dense), abs=1e-6)
    xs, ys = out.contours[0][:, 0], out.contours[0][:, 1]
    assert xs.min() == pytest.approx(-0.03) and ys.max() == pytest.approx(0.73)  # mitred: sharp
    thin = apply_glyph(SynthGlyph("L", "default", (dense,), 0.6), {"weight": -0.02}, 0.5)
    assert len(thin.contours) == 1
    assert shoelace(thin.contours[0]) < shoelace(dense)
    assert shoelace(out.contours[0]) > shoelace(dense)


def test_a_close_call_goes_to_the_variant_of_the_heaviest_template(ts):
    stacks = ts.variants("g")
    if len(stacks) < 2:
        pytest.skip("the small set has one kind of g")
    a, b = stacks[0], stacks[1]
    w = np.zeros(ts.n)
    # variant a: one template at 0.45; variant b: the rest spread thinly, 0.55 in all
    w[a.members[0]] = 0.45
    others = [i for i in b.members]
    w[others] = 0.55 / len(others)
    assert ts.pick_variant("g", w, margin=0.0).variant == b.variant
    if 0.55 / len(others) < 0.45:
        assert ts.pick_variant("g", w, margin=0.15).variant == a.variant
    # a clear lead still wins
    w2 = np.zeros(ts.n)
    w2[a.members[0]] = 0.3
    w2[others] = 0.7 / len(others)
    assert ts.pick_variant("g", w2, margin=0.15).variant == b.variant


def test_an_offset_never_closes_a_counter():
    outer = dense_square()  # 0.5 × 0.5
    hole = (dense_square()[::-1] * 0.08) + 0.21  # a 0.04 × 0.04 counter, clockwise
    g = SynthGlyph("o", "default", (outer, hole), 0.6)
    kept = apply_glyph(g, {"weight": 0.01}, 0.5)
    assert len(kept.contours) == 2 and shoelace(kept.contours[1]) < 0  # still a hole, smaller
    assert abs(shoelace(kept.contours[1])) == pytest.approx(0.02**2, rel=1e-6)
    # 0.03 would fill it: the glyph takes the largest halving that keeps it (0.015)
    out = apply_glyph(g, {"weight": 0.03}, 0.5)
    assert len(out.contours) == 2
    assert abs(shoelace(out.contours[1])) == pytest.approx(0.01**2, rel=1e-6)
    assert shoelace(out.contours[0]) == pytest.approx(0.53**2, rel=1e-6)


def test_thinning_never_cuts_a_hairline_away():
    stem = np.array([[0, 0], [0.1, 0], [0.1, 0.7], [0, 0.7]], float)
    hair = np.array([[0.3, 0], [0.31, 0], [0.31, 0.7], [0.3, 0.7]], float)
    g = SynthGlyph("H", "default", (stem, hair), 0.6)
    out = apply_glyph(g, {"weight": -0.01}, 0.5)  # the whole of it would remove the hairline
    assert len(out.contours) == 2
    # the largest halving that keeps it: 0.0025 off every side
    assert min(np.ptp(c[:, 0]) for c in out.contours) == pytest.approx(0.01 - 2 * 0.0025)
    assert max(np.ptp(c[:, 0]) for c in out.contours) == pytest.approx(0.1 - 2 * 0.0025)


def test_an_offset_outline_has_no_long_bare_sides():
    """The curve fitter reads a long two-point edge as part of a curve: an offset
    must not leave the straight sides of a glyph as bare corner-to-corner edges."""
    from fontsession.engine.blending.adjust import SIDE_STEP

    sq = dense_square()  # 200 points, 0.01 apart
    out = apply_glyph(SynthGlyph("o", "default", (sq,), 0.6), {"weight": 0.02}, 0.5).contours[0]
    sides = np.linalg.norm(np.diff(out, axis=0, append=out[:1]), axis=1)
    assert sides.max() <= SIDE_STEP * 0.01 + 1e-9
    assert len(out) >= 4 * round(0.54 / (SIDE_STEP * 0.01))  # every side cut into equal steps


# -- several examples: the joint fit and the examples' consensus ----------------------------------


def _mixed_examples(ts):
    """An `A` of Roboto and a `K` of Lora: two letters whose own blends disagree."""
    return [_example("roboto-latin-400-normal", "A"), _example("lora-latin-400-normal", "K")]


def _estimates(ts, exs, which=("weight", "width")):
    rows = [example_rows(ts, m, g) for g, m in exs]
    gms, sms = [g for g, _ in exs], [m for _, m in exs]
    problem = Problem.from_rows(rows)
    joint = estimate_adjusted(problem, gms, sms, ts.metrics[:, 2], which=which)
    solos = [
        estimate_adjusted(Problem.from_rows([r]), [g], [m], ts.metrics[:, 2], which=which)
        for r, g, m in zip(rows, gms, sms)
    ]
    return problem, joint, solos, [r.precision for r in rows], gms, sms


def test_the_consensus_moves_the_joint_weights_towards_each_examples_own(ts):
    problem, joint, solos, prec, gms, sms = _estimates(ts, _mixed_examples(ts))
    assert np.abs(solos[0].skin_weights - solos[1].skin_weights).sum() > 0.5  # the letters disagree
    p = np.asarray(prec) / sum(prec)
    mean = p[0] * solos[0].skin_weights + p[1] * solos[1].skin_weights
    for share in (0.0, 0.5, 1.0):
        est = with_consensus(problem, joint, solos, prec, gms, sms, ts.metrics[:, 2], share=share)
        assert np.allclose(est.skin_weights, (1 - share) * joint.skin_weights + share * mean, atol=1e-12)
        assert est.skin_weights.min() >= 0 and est.skin_weights.sum() == pytest.approx(1.0)
        assert est.skeleton_weights.sum() == pytest.approx(1.0)
        assert est.adjustments == joint.adjustments  # judged from every letter at once
    # the penalty is that of the weights returned: the joint fit's own when nothing moves ...
    same = with_consensus(problem, joint, [joint, joint], prec, gms, sms, ts.metrics[:, 2], share=1.0)
    assert np.allclose(same.skin_weights, joint.skin_weights, atol=1e-12)
    assert same.penalty == pytest.approx(joint.penalty, rel=1e-9)
    assert same.skeleton_penalty == pytest.approx(joint.skeleton_penalty, rel=1e-9)
    # ... and more than it for weights away from the joint optimum
    far = with_consensus(problem, joint, solos, prec, gms, sms, ts.metrics[:, 2], share=1.0)
    assert far.penalty > joint.penalty
    # ... while the joint optimum's is remembered (the speed bench compares solvers there)
    assert joint.optimum is None and joint.optimum_penalty == joint.penalty
    assert far.optimum_penalty == joint.penalty


def test_generation_from_several_examples_is_half_joint_half_consensus(ts, monkeypatch):
    from helpers import FONTS

    from fontsession import pipeline
    from fontsession.engine.blending import adjust

    templates = pipeline.Templates([], ts, 0.0, 0)

    def weights(share):
        monkeypatch.setattr(adjust, "CONSENSUS", share)
        examples = pipeline.parse_spec(f"{FONTS / 'roboto-latin-400-normal.woff2'}:A") + pipeline.parse_spec(
            f"{FONTS / 'lora-latin-400-normal.woff2'}:K"
        )
        return pipeline.generate(examples, templates, chars="o").estimate.skin_weights

    w0, w1, half = weights(0.0), weights(1.0), weights(0.5)
    assert np.abs(w1 - w0).sum() > 0.05
    assert np.allclose(half, 0.5 * (w0 + w1), atol=1e-9)


def test_each_examples_own_estimate_is_made_once_and_kept_with_its_rows(ts, monkeypatch):
    from helpers import FONTS

    from fontsession import pipeline
    from fontsession.engine.blending import adjust

    templates = pipeline.Templates([], ts, 0.0, 0)
    monkeypatch.setattr(pipeline, "STRUCTURAL", False)  # the same templates may blend each time
    alone = []
    real = adjust.estimate_adjusted

    def counting(problem, *a, **k):
        if k.get("angular") is False:
            alone.append(len(problem.scales))
        return real(problem, *a, **k)

    monkeypatch.setattr(pipeline, "estimate_adjusted", counting)
    spec = lambda tid, ch: pipeline.parse_spec(f"{FONTS / (tid + '.woff2')}:{ch}")[0]  # noqa: E731
    examples = [spec("roboto-latin-400-normal", "A"), spec("lora-latin-400-normal", "K")]
    for ex in examples:
        ex.model = pipeline.convert_example(ex, ts)
    rows = [pipeline.rows_of(ex, ts) for ex in examples]
    first = pipeline.assemble(examples, rows, templates, chars="o")
    assert alone == [1, 1]  # one estimate per example, alone
    again = pipeline.assemble(examples, rows, templates, chars="o")
    assert alone == [1, 1]  # kept: nothing estimated twice
    assert np.array_equal(first.estimate.skin_weights, again.estimate.skin_weights)
    third = spec("roboto-slab-latin-400-normal", "H")
    third.model = pipeline.convert_example(third, ts)
    pipeline.assemble(examples + [third], rows + [pipeline.rows_of(third, ts)], templates, chars="o")
    assert alone == [1, 1, 1]  # only the new one


# -- one example: the posterior mean --------------------------------------------------------------


def test_one_examples_weights_are_their_posterior_mean(ts):
    from fontsession.engine.blending.adjust import with_posterior
    from fontsession.engine.blending.posterior import posterior_mean

    ((g, m),) = [_example("merriweather-latin-400-normal", "K")]  # a font the set does not have
    problem = Problem.from_rows([example_rows(ts, m, g)])
    best = estimate_adjusted(problem, [g], [m], ts.metrics[:, 2], which=("weight", "width"))
    post = with_posterior(problem, best, [g], [m], ts.metrics[:, 2], temperature=0.15)
    # the mean of the posterior sampled with the best estimate's adjustments on the target, at
    # τ times what the best fit leaves
    from fontsession.engine.blending.adjust import _field_matrix, _shifted

    xh = float(np.median(ts.metrics[:, 2]))
    G = _field_matrix(problem, [g], [m], xh, ("weight", "width"))
    shifted = _shifted(problem, G, np.array([best.adjustments["weight"], best.adjustments["width"]]))
    misfit = shifted.D(best.skin_weights)
    assert misfit > 0
    mean = posterior_mean(shifted.skin_gram, problem.allowed_index(), best.skin_weights, 0.15 * misfit)
    assert np.array_equal(post.skin_weights, mean)
    assert np.abs(post.skin_weights - best.skin_weights).sum() > 0.02  # it moved off the optimum
    assert post.skeleton_weights.sum() == pytest.approx(1.0)
    # the penalty is that of the weights used, above the optimum it remembers
    assert post.optimum == pytest.approx(best.penalty, rel=1e-12)
    assert post.penalty > best.penalty
    # no temperature: the optimum itself
    assert with_posterior(problem, best, [g], [m], ts.metrics[:, 2], temperature=0.0) is best


def test_a_templates_own_glyph_keeps_a_sharp_posterior(ts):
    """What the best fit leaves is the posterior's unit: a template's own glyph, fitted
    exactly, stays that template."""
    from fontsession.engine.blending.adjust import with_posterior

    ((g, m),) = [_example("roboto-latin-400-normal", "o")]
    problem = Problem.from_rows([example_rows(ts, m, g)])
    best = estimate_adjusted(problem, [g], [m], ts.metrics[:, 2], which=("weight", "width"))
    post = with_posterior(problem, best, [g], [m], ts.metrics[:, 2], temperature=0.15)
    i = IDS.index("roboto-latin-400-normal")
    assert best.skin_weights[i] > 0.99
    assert post.skin_weights[i] > 0.99


def test_generation_takes_the_posterior_from_one_example_and_the_consensus_from_several(ts, monkeypatch):
    from helpers import FONTS

    from fontsession import pipeline
    from fontsession.engine.blending import posterior

    templates = pipeline.Templates([], ts, 0.0, 0)

    def weights(tau, chars):
        monkeypatch.setattr(posterior, "TEMPERATURE", tau)
        examples = [
            pipeline.parse_spec(f"{FONTS / 'open-sans-latin-400-normal.woff2'}:A")[0],
            pipeline.parse_spec(f"{FONTS / 'merriweather-latin-400-normal.woff2'}:K")[0],
        ][:chars]
        return pipeline.generate(examples, templates, chars="o").estimate

    one_best, one_post = weights(0.0, 1), weights(0.15, 1)
    assert np.abs(one_post.skin_weights - one_best.skin_weights).sum() > 0.02
    assert one_post.optimum == pytest.approx(one_best.penalty, rel=1e-9)
    # the same example again: the same weights (the sampler's seed is fixed)
    assert np.array_equal(weights(0.15, 1).skin_weights, one_post.skin_weights)
    two_best, two_post = weights(0.0, 2), weights(0.15, 2)
    assert np.array_equal(two_post.skin_weights, two_best.skin_weights)
