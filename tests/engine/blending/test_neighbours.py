"""Only templates near the examples blend (engine.blending.estimate.neighbours).

A least-squares fit of one letter on the simplex takes whatever template cancels the errors
of the others; every other letter then carries that template's design.  The neighbours are
the templates whose own glyph fits the examples within κ times the best single template's
misfit: the rest get no weight.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fontsession import pipeline
from fontsession.engine.blending.estimate import Gram, Problem, nearest_template, neighbours, simplex_lsq_gram

#: Handwriting and condensed display templates: no part of a text grotesque.
FOREIGN = ("patrick-hand-400-normal", "kalam-400-normal", "oswald-400-normal")


def _problem(A: np.ndarray, b: np.ndarray, allowed=None) -> Problem:
    n = A.shape[1]
    gram = Gram.of(A, b)
    return Problem(
        n,
        np.zeros((2, n)),
        np.zeros(2),
        A,
        b,
        np.zeros((n, len(b) // 2, 2)),
        np.zeros((len(b) // 2, 2)),
        np.zeros(len(b) // 2, dtype=bool),
        allowed,
        skin_gram=gram,
    )


def test_the_templates_far_from_the_example_are_left_out():
    rng = np.random.default_rng(3)
    b = rng.normal(size=40)
    # three templates near the example (misfits 1, 2 and 3.5 times the nearest's), two far
    near = [b + s * rng.normal(size=40) for s in (0.1, 0.1 * np.sqrt(2), 0.1 * np.sqrt(3.5))]
    far = [b + 1.0 * rng.normal(size=40), rng.normal(size=40)]
    A = np.column_stack(near + far)
    misfit = ((A - b[:, None]) ** 2).sum(axis=0)
    keep = neighbours(_problem(A, b), 4.0)
    assert keep.tolist() == (misfit <= 4.0 * misfit.min()).tolist()
    assert keep[:3].all() and not keep[3:].any()
    # a fit of the neighbours only puts no weight on the others, and the least squares over
    # all of them does (the far ones cancel the near ones' errors)
    w_all = simplex_lsq_gram(Gram.of(A, b))
    w_near = simplex_lsq_gram(Gram.of(A, b), np.flatnonzero(keep))
    assert w_all[3:].sum() > 0.01
    assert w_near[3:].sum() == 0.0 and w_near.sum() == pytest.approx(1.0)


def test_the_nearest_always_stays_and_kappa_zero_keeps_all_allowed():
    rng = np.random.default_rng(4)
    b = rng.normal(size=20)
    A = rng.normal(size=(20, 6))
    allowed = np.array([True, True, False, True, True, True])
    problem = _problem(A, b, allowed)
    keep = neighbours(problem, 1.0)  # only the best allowed template
    misfit = ((A - b[:, None]) ** 2).sum(axis=0)
    best = int(np.flatnonzero(allowed)[np.argmin(misfit[allowed])])
    assert np.flatnonzero(keep).tolist() == [best]
    assert neighbours(problem, 0.0).tolist() == allowed.tolist()
    assert not neighbours(problem, 100.0)[2]  # never one the problem does not allow


@pytest.fixture(scope="module")
def templates():
    return pipeline.load_templates()


def _held_out(templates, tid):
    family = next(f.family for f in templates.fonts if f.id == tid)
    out = [f.id for f in templates.fonts if f.family == family]
    return dataclasses.replace(
        templates, fonts=[f for f in templates.fonts if f.id not in out], set=templates.set.without(*out)
    )


@pytest.mark.parametrize("tid", ["open-sans-400-normal", "roboto-400-normal", "source-sans-3-400-normal"])
def test_a_grotesque_a_blends_no_handwriting_and_no_display_face(templates, tid, monkeypatch):
    """Each grotesque's ``A``, its family held out: no weight on Patrick Hand, Kalam or
    Oswald — which every one of them takes without the restriction."""
    held = _held_out(templates, tid)
    path = next(f.path for f in templates.fonts if f.id == tid)

    def foreign(kappa):
        monkeypatch.setattr(pipeline, "NEIGHBOURS", kappa)
        gen = pipeline.generate(pipeline.parse_spec(f"{path}:A"), held)
        w = dict(zip(held.set.ids, gen.estimate.skin_weights))
        return sum(w[t] for t in FOREIGN), gen

    without, _ = foreign(0.0)
    assert without > 0.05
    got, gen = foreign(4.0)
    assert got == 0.0
    # still a blend of several sans templates, not one
    assert (gen.estimate.skin_weights > 0.05).sum() >= 3


def test_templates_apart_blend_only_when_one_of_them_is_the_nearest():
    rng = np.random.default_rng(5)
    b = rng.normal(size=40)
    A = np.column_stack([b + s * rng.normal(size=40) for s in (0.1, 0.12, 0.14, 0.17)])
    misfit = ((A - b[:, None]) ** 2).sum(axis=0)
    nearest = int(np.argmin(misfit))
    assert nearest_template(_problem(A, b)) == nearest
    other = next(i for i in np.argsort(misfit) if i != nearest)
    apart = np.zeros(4, dtype=bool)
    apart[other] = True
    # the kind apart is not what the examples call for: left out of the mask
    assert pipeline.called_for(_problem(A, b), apart, None).tolist() == (~apart).tolist()
    mask = np.array([True, True, True, False])
    assert pipeline.called_for(_problem(A, b, mask), apart, mask).tolist() == (mask & ~apart).tolist()
    # the nearest is of that kind: everything stays
    apart[nearest] = True
    assert pipeline.called_for(_problem(A, b), apart, None) is None
    # nothing would be left: the mask as it was
    assert pipeline.called_for(_problem(A, b), np.ones(4, dtype=bool), mask) is mask


@pytest.mark.parametrize("tid", ["open-sans-400-normal", "roboto-400-normal", "lato-400-normal"])
def test_a_text_face_takes_no_hand_drawn_template_from_any_set(templates, tid):
    """A grotesque (its family held out), from ``A`` and from ``A K M g``: the hand-drawn
    templates (Comic Neue, Patrick Hand, Kalam) get no weight, in the estimate nor in its
    posterior or consensus."""
    held = _held_out(templates, tid)
    hand = pipeline.hand_drawn_templates(held.set)
    assert hand is not None and hand.sum() == 3
    path = next(f.path for f in templates.fonts if f.id == tid)
    for chars in ("A", "AKMg"):
        gen = pipeline.generate(pipeline.parse_spec(f"{path}:{chars}"), held, chars="")
        assert gen.estimate.skin_weights[hand].sum() == 0.0, chars
        assert gen.estimate.skeleton_weights[hand].sum() == 0.0, chars


@pytest.mark.parametrize("tid, chars", [("kalam-400-normal", "A"), ("patrick-hand-400-normal", "AKMg")])
def test_hand_drawn_examples_nearest_a_hand_drawn_template_blend_them(templates, tid, chars):
    """Kalam's ``A``, Patrick Hand's ``A K M g`` (each family held out) are nearest a hand-drawn
    template: the hand-drawn templates blend."""
    held = _held_out(templates, tid)
    hand = pipeline.hand_drawn_templates(held.set)
    path = next(f.path for f in templates.fonts if f.id == tid)
    gen = pipeline.generate(pipeline.parse_spec(f"{path}:{chars}"), held, chars="")
    assert gen.estimate.skin_weights[hand].sum() > 0.2
