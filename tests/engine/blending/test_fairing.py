"""Fairing a blend where it turns more than its templates (engine.blending.fairing).

Two templates draw the same square, one with a tooth cut into a side: their
blend keeps every turn of the tooth at half its depth, so over that stretch
it turns twice what the templates do on average — a notch neither has at
that size.  Fairing smooths that stretch and only that stretch.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from fontsession.engine.blending import fairing
from fontsession.engine.blending.blobs import total_turning

N = 120


def circle(angles, r=1.0):
    return np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)


def stack_of(*skins):
    return types.SimpleNamespace(skins=np.stack(skins), facts={})


def square(notch: float = 0.0):
    """A unit square, 30 points a side; ``notch`` deep, a tooth cut into its bottom side (points 10–20)."""
    side = np.linspace(0, 1, 30, endpoint=False)
    pts = np.concatenate(
        [
            np.stack([side, 0 * side], 1),
            np.stack([1 + 0 * side, side], 1),
            np.stack([1 - side, 1 + 0 * side], 1),
            np.stack([0 * side, 1 - side], 1),
        ]
    )
    tooth = np.interp(np.arange(10, 21), [10, 12, 18, 20], [0, 1, 1, 0])
    pts[10:21, 1] += notch * tooth
    return pts


@pytest.fixture
def bunched():
    """(a square with a notch, the same square without): a blend keeps every turn of the notch, at half the depth."""
    return square(0.2), square(0.0)


def _window_excess(loop, st, w):
    budget = fairing.EXCESS * np.tensordot(fairing.member_turns(st, [N]), w, axes=([1], [0]))
    budget += np.array([[fairing.SLACK], [fairing.WIGGLE_SLACK]])
    return fairing._windows(loop, (N,)) - budget


def test_a_dent_no_template_has_is_smoothed_away_and_nothing_else_moves(bunched):
    a, b = bunched
    st, w = stack_of(a, b), np.array([0.5, 0.5])
    blend = 0.5 * (a + b)
    assert _window_excess(blend, st, w).max() > 0  # the blend folds there
    before = total_turning(blend)
    out = fairing.fair(blend, st, w, [N])
    assert _window_excess(out, st, w).max() <= 1e-9
    assert total_turning(out) < before
    moved = np.flatnonzero(np.linalg.norm(out - blend, axis=1) > 1e-12)
    assert len(moved) and moved.min() >= 10 - 3 * fairing.WINDOW and moved.max() <= 20 + 3 * fairing.WINDOW
    # the corners of the square, turning as the templates do, stay where they were
    for corner in (30, 60, 90, 0):
        assert np.allclose(out[corner], blend[corner])


def test_templates_that_agree_point_by_point_are_blended_untouched():
    t = np.linspace(0, 2 * np.pi, N, endpoint=False)
    ellipse = circle(t) * [2.0, 0.5] + [0.3, 0.1]  # the same points, stretched and moved
    st, w = stack_of(circle(t), ellipse), np.array([0.3, 0.7])
    blend = 0.3 * circle(t) + 0.7 * ellipse
    assert fairing.fair(blend, st, w, [N]) is blend


def test_member_turning_is_computed_once_per_stack(bunched, monkeypatch):
    st = stack_of(*bunched)
    calls = []
    turns = fairing._signed_turns
    monkeypatch.setattr(fairing, "_signed_turns", lambda loops, *a: calls.append(len(loops)) or turns(loops, *a))
    only = fairing.member_turns(st, [N], [1])
    first = fairing.member_turns(st, [N])
    assert calls == [2]  # both members' turning, once
    assert np.array_equal(fairing.member_turns(st, [N]), first) and calls == [2]
    assert np.array_equal(only[:, 0], first[:, 1])
    assert np.array_equal(first, fairing._windows(st.skins, (N,), fairing.REACH * fairing.WINDOW))
    assert first.shape == (2, 2, N)
    # the templates' windows reach REACH·WINDOW points either way: each point's turning
    # counts in 2·REACH·WINDOW + 1 of them, and the plain square turns 2π in all
    reach = fairing.REACH * fairing.WINDOW
    assert first[0, 1].sum() == pytest.approx((2 * reach + 1) * 2 * np.pi)
    # it never turns back; the notched one does, about the notch only
    assert np.abs(first[1, 1]).max() < 1e-9
    assert first[1, 0, 10 - reach - 2 : 21 + reach + 2].sum() == pytest.approx(first[1, 0].sum())
    assert first[1, 0].max() > 1.0


def clustered_square(cluster: int = 10, shift: int = 30):
    """A square, 30 points a quarter: ``cluster`` of them on its corner, the rest along the next side."""
    corners = np.array([(1, 1), (-1, 1), (-1, -1), (1, -1)], dtype=np.float64)
    pts = []
    for q in range(4):
        a, b = corners[q], corners[(q + 1) % 4]
        pts += [a] * cluster + [a + (b - a) * f for f in np.linspace(0, 1, 30 - cluster, endpoint=False)]
    return np.roll(np.array(pts), shift, axis=0)


def test_a_blend_of_two_convex_shapes_that_wiggles_is_made_convex_again():
    """A circle, and a square whose points crowd on its corners: point by point they blend into a
    loop that turns back and forth where the square's points rush along a side."""
    t = np.linspace(0, 2 * np.pi, N, endpoint=False)
    sq = clustered_square()
    st, w = stack_of(circle(t), sq), np.array([0.5, 0.5])
    blend = 0.5 * (circle(t) + sq)
    assert total_turning(circle(t)) == pytest.approx(2 * np.pi) and total_turning(sq) == pytest.approx(2 * np.pi)
    assert total_turning(blend) > 2 * np.pi + 1.0  # it turns back and forth
    out = fairing.fair(blend, st, w, [N])
    assert total_turning(out) < 2 * np.pi + 0.5
    # (the square turns all at once on its corners, so windows next to them keep some
    # excess after the STEPS steps, less than before; and the wiggle is gone)
    assert _window_excess(out, st, w)[0].max() < _window_excess(blend, st, w)[0].max()
    assert _window_excess(out, st, w)[1].max() <= 1e-9 < _window_excess(blend, st, w)[1].max()


def test_window_sums_are_the_sums_over_each_points_window_within_its_face():
    """Faces of 5, 12 and 3 points: each point's sum runs over the ±w points around it,
    wrapping within its own face only (a face shorter than the window wraps more than once)."""
    from fontsession.engine.blending.fairing import _window_sums

    sizes = (5, 12, 3)
    a = np.random.default_rng(1).normal(size=(2, sum(sizes)))
    for w in (1, 4, 8):
        got = _window_sums(a, sizes, w)
        start = 0
        for n in sizes:
            for i in range(n):
                idx = start + (i + np.arange(-w, w + 1)) % n
                assert np.allclose(got[:, start + i], a[:, idx].sum(axis=1), atol=1e-12)
            start += n


def _reference_fair(skin, stack, weights, sizes):
    """fair() as it was written first (np.unique for the moved points' neighbourhoods): the
    faster index sets must give exactly its result."""
    sizes = tuple(sizes)
    prev, nxt, win, valid = fairing._neighbours(sizes)
    used = [int(k) for k in np.flatnonzero(weights > 0)]
    budget = fairing.EXCESS * np.tensordot(fairing.member_turns(stack, sizes, used), weights[used], axes=([1], [0]))
    budget += np.array([[fairing.SLACK], [fairing.WIGGLE_SLACK]])
    t = fairing._signed_turns(skin, prev, nxt)
    bad = (np.where(valid, fairing._windows_of(t, sizes) - budget, 0.0) > 0).any(axis=0)
    if not bad.any():
        return skin
    loop = skin.copy()
    mv = p = q = np.empty(0, dtype=np.int64)
    for step in range(fairing.STEPS):
        if step % fairing.CHECK == 0:
            if step:
                near = np.unique(win[np.unique(np.concatenate([mv, p, q]))])
                reach = np.unique(win[near])
                t[reach] = fairing._signed_turns(loop, prev, nxt, reach)
                total = np.abs(t[win[near]]).sum(axis=1)
                wiggle = total - np.abs(t[win[near]].sum(axis=1))
                bad[near] = ((np.stack([total, wiggle]) > budget[:, near]).any(axis=0)) & valid[near]
                if not bad.any():
                    break
            mv = np.flatnonzero(bad[win].any(axis=1))
            p, q = prev[mv], nxt[mv]
        loop[mv] += fairing.RATE * (0.5 * (loop[p] + loop[q]) - loop[mv])
    return loop


@pytest.mark.parametrize("seed", range(6))
def test_fair_is_exactly_the_reference(seed):
    rng = np.random.default_rng(seed)
    base = square()
    members = [base + rng.normal(scale=0.004, size=base.shape) for _ in range(3)]
    st = stack_of(*members)
    w = rng.dirichlet(np.ones(3))
    skin = np.tensordot(w, st.skins, axes=1)
    skin[5:9] += rng.normal(scale=0.05, size=(4, 2))  # a lump no template has
    sizes = (len(base),)
    want = _reference_fair(skin, st, w, sizes)
    got = fairing.fair(skin, st, w, sizes)
    assert not np.array_equal(want, skin)  # the lump was faired: the loop ran
    assert np.array_equal(got, want)


def test_blends_faired_together_come_out_exactly_as_each_alone(bunched):
    """fair_many runs the smoothing of several blends as one: each comes out bit for bit as
    fair gives it alone, one needing no fairing as it was given (the same array)."""
    a, b = bunched
    t = np.linspace(0, 2 * np.pi, N, endpoint=False)
    clean = (0.3 * circle(t) + 0.7 * circle(t) * [2.0, 0.5], stack_of(circle(t), circle(t) * [2.0, 0.5]), [0.3, 0.7])
    deep = (0.5 * (square(0.4) + b), stack_of(square(0.4), b), [0.5, 0.5])
    shallow = (0.5 * (a + b), stack_of(a, b), [0.5, 0.5])
    jobs = [(skin, st, np.array(w), [N]) for skin, st, w in (shallow, clean, deep)]
    alone = [fairing.fair(*job) for job in jobs]
    together = fairing.fair_many(jobs)
    assert together[1] is jobs[1][0]
    assert not np.array_equal(together[0], jobs[0][0]) and not np.array_equal(together[2], jobs[2][0])
    assert all(np.array_equal(x, y) for x, y in zip(alone, together, strict=True))
    assert not np.array_equal(together[0], together[2])
