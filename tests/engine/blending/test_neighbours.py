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
from fontsession.engine.blending.estimate import Gram, Problem, neighbours, simplex_lsq_gram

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
