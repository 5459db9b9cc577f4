"""Fair a blend where it turns more than its templates do (DESIGN §6, "Blobs").

The templates of a (character, variant) correspond point by point, but not
always feature by feature: one template's terminal owns a long stretch of
the outline where another's owns a short cap and its side the rest (the
fit puts the bounding chords where each glyph's shape says).  Blending such
stretches point by point folds the outline into a knob or a notch that no
template has — a lumpy ``J`` hook, a kinked ``r`` arm.

Because the points correspond, so does their turning: at every point of the
layout the blend should turn about as much as its templates do there, over
any short stretch, and wiggle (turn back and forth) as little.  Where, over
a window of ±:data:`WINDOW` points, the blend turns or wiggles more than
:data:`EXCESS` times the templates' weighted turning or wiggle there (plus
:data:`SLACK` or :data:`WIGGLE_SLACK`), those points are smoothed — a few steps of the uniform
Laplacian, on those points only — until it does not, or :data:`STEPS` steps
have been taken.  Stretches that turn as their templates do are never moved.
"""

from __future__ import annotations

import numpy as np

#: Points on either side of a point that its window spans.
WINDOW = 4
#: A window of the blend may turn this much more than its templates' do ...
EXCESS = 1.15
#: ... plus this many radians of turning, and of wiggle (a window of a clean
#: blend of clean templates wiggles by little more than rounding).
SLACK = 0.15
WIGGLE_SLACK = 0.02
#: At most this many smoothing steps.
STEPS = 30
#: How far each step moves a point towards its neighbours' midpoint.
RATE = 0.5


def _signed_turns(loops: np.ndarray) -> np.ndarray:
    """Turning angle at every point of (..., n, 2) closed loops (counter-clockwise > 0); 0 at repeated points."""
    ext = np.concatenate([loops[..., -1:, :], loops, loops[..., :1, :]], axis=-2)
    d = np.diff(ext, axis=-2)
    prev, nxt = d[..., :-1, :], d[..., 1:, :]
    cross = prev[..., 0] * nxt[..., 1] - prev[..., 1] * nxt[..., 0]
    dot = (prev * nxt).sum(axis=-1)
    seg = (d * d).sum(axis=-1) > 1e-18
    return np.where(seg[..., :-1] & seg[..., 1:], np.arctan2(cross, dot), 0.0)


def _turns(loops: np.ndarray) -> np.ndarray:
    """|turning angle| at every point of (..., n, 2) closed loops."""
    return np.abs(_signed_turns(loops))


def _windows(loops: np.ndarray) -> np.ndarray:
    """(2, ..., n): over the window of every point, the turning and the *wiggle* — the turning
    that goes back and forth (Σ|θ| − |Σθ|: 0 on a stretch that bends one way only)."""
    t = _signed_turns(loops)
    total = _window_sums(np.abs(t))
    return np.stack([total, total - np.abs(_window_sums(t))])


def _window_sums(a: np.ndarray) -> np.ndarray:
    """Cyclic sums over ±WINDOW points along the last axis."""
    w, n = WINDOW, a.shape[-1]
    ext = np.concatenate([a[..., n - w:], a, a[..., :w]], axis=-1)
    cs = np.concatenate([np.zeros(a.shape[:-1] + (1,)), np.cumsum(ext, axis=-1)], axis=-1)
    return cs[..., 2 * w + 1:] - cs[..., :n]


def _excess(loop: np.ndarray, budget: np.ndarray) -> np.ndarray:
    """Points whose window turns, or wiggles, more than its budget (2, n)."""
    return (_windows(loop) > budget).any(axis=0)


def member_turns(stack, sizes) -> np.ndarray:
    """(2, k, N): :func:`_windows` at every layout point of every member skin of ``stack``, face by
    face (computed once per stack: it does not depend on the weights)."""
    cached = getattr(stack, "_window_turns", None)
    if cached is None:
        cached = np.zeros((2,) + stack.skins.shape[:2])
        start = 0
        for n in sizes:
            sl = slice(start, start + n)
            cached[:, :, sl] = _windows(stack.skins[:, sl])
            start += n
        stack._window_turns = cached
    return cached


def fair(skin: np.ndarray, stack, weights: np.ndarray, sizes) -> np.ndarray:
    """``skin`` (the blend of ``stack``'s member skins with member ``weights``), faired face by face."""
    budget_all = EXCESS * np.tensordot(member_turns(stack, sizes), weights, axes=([1], [0]))
    budget_all += np.array([[SLACK], [WIGGLE_SLACK]])
    out = skin
    start = 0
    for n in sizes:
        sl = slice(start, start + n)
        start += n
        if n < 2 * WINDOW + 3:
            continue
        budget = budget_all[:, sl]
        loop = skin[sl]
        bad = _excess(loop, budget)
        if not bad.any():
            continue
        loop = loop.copy()
        prev, nxt = (np.arange(n) - 1) % n, (np.arange(n) + 1) % n
        for _ in range(STEPS):
            # the flagged windows: every point within WINDOW of a flagged one
            move = _window_sums(bad.astype(np.float64)) > 0
            mid = 0.5 * (loop[prev] + loop[nxt])
            loop[move] += RATE * (mid[move] - loop[move])
            bad = _excess(loop, budget)
            if not bad.any():
                break
        if out is skin:
            out = skin.copy()
        out[sl] = loop
    return out
