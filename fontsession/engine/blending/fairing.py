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
:data:`EXCESS` times the templates' weighted turning or wiggle over the
same stretch widened :data:`REACH` times
(plus :data:`SLACK` or :data:`WIGGLE_SLACK`), the points of that window are
smoothed — steps of the uniform Laplacian, on those points only — until it
does not, or :data:`STEPS` steps have been taken; only the windows that
reach a moved point are measured again.  Stretches that turn as their
templates do are never moved.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from fontsession.engine.conversion.correspondence import loop_neighbours

#: Points on either side of a point that its window spans ...
WINDOW = 4
#: ... and, REACH times as many, the templates' windows it is compared with (the
#: templates' points correspond within a few places: one turns a corner at a point
#: that another spreads over several).
REACH = 2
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
#: Steps taken between two checks of the windows.
CHECK = 2


@lru_cache(maxsize=1024)
def _neighbours(sizes: tuple[int, ...]):
    """Index arrays over a layout of faces (``sizes``): previous and next point of every point
    within its face, the ±WINDOW points of its window, and which points lie on faces long
    enough to have windows."""
    prev, nxt = loop_neighbours(sizes)
    win, valid, start = [], [], 0
    offsets = np.arange(-WINDOW, WINDOW + 1)
    for n in sizes:
        win.append(start + (np.arange(n)[:, None] + offsets[None, :]) % n)
        valid.append(np.full(n, n >= 2 * WINDOW + 3))
        start += n
    return prev, nxt, np.concatenate(win), np.concatenate(valid)


def _signed_turns(loops: np.ndarray, prev: np.ndarray, nxt: np.ndarray, at: np.ndarray | None = None) -> np.ndarray:
    """Turning angle (counter-clockwise > 0) at every point of points (..., N, 2), or at the
    points ``at`` only; 0 at repeated points."""
    here = loops if at is None else loops[..., at, :]
    p, q = (prev, nxt) if at is None else (prev[at], nxt[at])
    a = here - loops[..., p, :]
    b = loops[..., q, :] - here
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dot = (a * b).sum(axis=-1)
    ok = ((a * a).sum(axis=-1) > 1e-18) & ((b * b).sum(axis=-1) > 1e-18)
    return np.where(ok, np.arctan2(cross, dot), 0.0)


@lru_cache(maxsize=2048)
def _window_plan(sizes: tuple[int, ...], w: int):
    """Index arrays for :func:`_window_sums`: every face extended by ``w`` points at either end
    (cyclically), and where each point's window starts and ends in the running sum of that."""
    ext, lo, start, at = [], [], 0, 0
    for n in sizes:
        ext.append(start + np.arange(-w, n + w) % n)
        lo.append(at + np.arange(n))
        start += n
        at += n + 2 * w
    lo = np.concatenate(lo) if lo else np.zeros(0, dtype=np.int64)
    ext = np.concatenate(ext) if ext else np.zeros(0, dtype=np.int64)
    return ext, lo, lo + 2 * w + 1


def _window_sums(a: np.ndarray, sizes: tuple[int, ...], w: int = WINDOW) -> np.ndarray:
    """Sums over the ±``w`` points of every point, cyclic within each face, along the last axis."""
    ext, lo, hi = _window_plan(tuple(sizes), w)
    cs = np.cumsum(a[..., ext], axis=-1)
    cs = np.concatenate([np.zeros(cs.shape[:-1] + (1,)), cs], axis=-1)
    return cs[..., hi] - cs[..., lo]


def _windows(loops: np.ndarray, sizes: tuple[int, ...], w: int = WINDOW) -> np.ndarray:
    """(2, ..., N): over the ±``w`` points of every point, the turning and the *wiggle* — the
    turning that goes back and forth (Σ|θ| − |Σθ|: 0 on a stretch that bends one way only)."""
    prev, nxt, _, _ = _neighbours(tuple(sizes))
    return _windows_of(_signed_turns(loops, prev, nxt), sizes, w)


def _windows_of(t: np.ndarray, sizes: tuple[int, ...], w: int = WINDOW) -> np.ndarray:
    """:func:`_windows` from the turning angles ``t`` (..., N)."""
    total = _window_sums(np.abs(t), sizes, w)
    return np.stack([total, total - np.abs(_window_sums(t, sizes, w))])


def member_signed_turns(stack, sizes) -> np.ndarray:
    """(k, N): the signed turning at every point of every member skin of ``stack``, computed
    the first time (it does not depend on the weights)."""
    turns = stack.facts.get("turns")
    if turns is None:
        prev, nxt, _, _ = _neighbours(tuple(sizes))
        turns = stack.facts["turns"] = _signed_turns(stack.skins, prev, nxt)
    return turns


def member_turns(stack, sizes, members=None) -> np.ndarray:
    """(2, k, N): :func:`_windows` (over REACH·WINDOW points) of the member skins of ``stack``
    (``members``: those indices only, default all), computed for every member the first time
    and kept beside the turning they come from (each member's windows are its own: taking
    some of them is exactly computing those alone)."""
    turns = member_signed_turns(stack, sizes)
    kept = stack.facts.get("_turn_windows")
    if kept is None or kept[0] is not turns:
        kept = stack.facts["_turn_windows"] = (turns, _windows_of(turns, tuple(sizes), REACH * WINDOW))
    windows = kept[1]
    if members is not None:
        windows = windows[:, np.asarray(list(members), dtype=np.int64)]
    return windows


def fair(skin: np.ndarray, stack, weights: np.ndarray, sizes) -> np.ndarray:
    """``skin`` (the blend of ``stack``'s member skins with member ``weights``), faired."""
    return fair_many([(skin, stack, weights, sizes)])[0]


def _budget(stack, weights: np.ndarray, sizes: tuple[int, ...]) -> np.ndarray:
    """(2, N): how much each window of a blend of ``stack`` with member ``weights`` may turn and wiggle."""
    used = [int(k) for k in np.flatnonzero(weights > 0)]  # only the blended templates' turning counts
    budget = EXCESS * np.tensordot(member_turns(stack, sizes, used), weights[used], axes=([1], [0]))
    budget += np.array([[SLACK], [WIGGLE_SLACK]])
    return budget


def fair_many(jobs) -> list[np.ndarray]:
    """:func:`fair` of several blends ``(skin, stack, weights, sizes)`` at once, each faired
    exactly as alone: their points are independent, so the smoothing steps of all of them run
    as one (a blend that needs none is returned as it is)."""
    jobs = [(skin, stack, weights, tuple(sizes)) for skin, stack, weights, sizes in jobs]
    out = [job[0] for job in jobs]
    if not jobs:
        return out
    # one layout of all the blends, each blend's index arrays moved to its points
    starts = np.cumsum([0] + [len(job[0]) for job in jobs])
    parts = [_neighbours(job[3]) for job in jobs]
    prev, nxt, win = (np.concatenate([part[k] + s for part, s in zip(parts, starts, strict=False)]) for k in (0, 1, 2))
    valid = np.concatenate([part[3] for part in parts])
    layout = tuple(n for job in jobs for n in job[3])
    loop = np.concatenate([job[0] for job in jobs])
    budget = np.concatenate([_budget(stack, weights, sizes) for _, stack, weights, sizes in jobs], axis=1)
    t = _signed_turns(loop, prev, nxt)
    # the first look: every window of each blend, summed within that blend (as alone)
    windows = np.concatenate(
        [_windows_of(t[a:b], job[3]) for job, a, b in zip(jobs, starts[:-1], starts[1:], strict=True)], axis=1
    )
    bad = (np.where(valid, windows - budget, 0.0) > 0).any(axis=0)
    mv = p = q = np.empty(0, dtype=np.int64)  # the points the last step moved (none yet)
    moved = False
    for step in range(STEPS):
        if step % CHECK == 0:
            if step:
                # only windows that reach a moved point can have changed: turning changes at
                # the moved points and their neighbours, windows within WINDOW of those
                # (a window holds the points whose windows hold it: each set is a mask's dilation)
                changed = np.zeros(len(loop), dtype=np.int64)
                changed[mv] = changed[p] = changed[q] = 1
                near_mask = _window_sums(changed, layout) > 0
                near = np.flatnonzero(near_mask)
                reach = np.flatnonzero(_window_sums(near_mask.astype(np.int64), layout) > 0)
                t[reach] = _signed_turns(loop, prev, nxt, reach)
                total = np.abs(t[win[near]]).sum(axis=1)
                wiggle = total - np.abs(t[win[near]].sum(axis=1))
                bad[near] = ((np.stack([total, wiggle]) > budget[:, near]).any(axis=0)) & valid[near]
            if not bad.any():
                break
            # every point within WINDOW of a flagged one
            mv = np.flatnonzero(_window_sums(bad.astype(np.int64), layout) > 0)
            p, q = prev[mv], nxt[mv]
        loop[mv] += RATE * (0.5 * (loop[p] + loop[q]) - loop[mv])
        moved = True
    if moved:
        for i, (a, b) in enumerate(zip(starts[:-1], starts[1:], strict=True)):
            if (loop[a:b] != jobs[i][0]).any():
                out[i] = loop[a:b]
    return out
