"""Dense closed polygons back to smooth curves (DESIGN.md §2.6, §7).

The synthesizer produces every glyph as dense closed polygons (100–400 points
per contour in font units).  :func:`fit_contour` turns one of them into a few
lines and cubic Béziers, every input point within ``tolerance`` of the result:

1. **Corners.**  Points marked in ``corners`` stay sharp on-curve points.  More
   are detected where the polygon turns by more than :data:`CORNER_ANGLE`
   between neighbouring chords: at the vertex itself (window 1, always a
   corner) or over a window of two points (a corner blurred over a few
   samples, kept where it is the strict local maximum).
2. **Straight runs.**  Between corners the polygon is simplified with
   Douglas–Peucker at ``tolerance / 2``; an edge that covers at least three
   points and is straight well beyond what any plausible curve would give —
   its apparent radius ``L² / (8·sagitta)`` at least :data:`LINE_RADIUS` ×
   ``tolerance`` — becomes a line.  A whole piece between two corners that is
   straight within ``tolerance`` is a line too.
3. **Curves.**  What is left is fitted with Schneider's algorithm (*An
   algorithm for automatically fitting digitized curves*, Graphics Gems,
   1990): chord-length parameters, a least-squares cubic with fixed end
   tangents, Newton reparameterisation, and a split at the point of maximum
   error with the tangent there shared by both halves.  A curve meets a line
   with the line's direction, so the join is smooth unless it is a corner.
   A contour with neither corners nor lines is split at its 2–4 extreme
   points, and every curve piece at its local x/y extrema, where the tangent
   is snapped to the axis when it is within :data:`EXTREME_SNAP` of it:
   extrema become on-curve points with horizontal/vertical handles, as type
   designers draw them, and each part turns by at most about 90°, so it
   usually takes one cubic (this also halves the fitting time).

The error of a cubic is measured, as Schneider does, between each input point
and the curve *at that point's parameter* — an upper bound of the distance to
the curve, so the tolerance guarantee is strict.

The result is a list of fontTools pen calls in the input orientation, the last
segment ending exactly on the start point::

    [("moveTo", (p,)), ("lineTo", (p,)), ("curveTo", (c1, c2, p)), ..., ("closePath", ())]

:func:`draw_contours` replays such lists into any fontTools pen.

The module does pure computation (numpy only) and imports neither the store
nor the TUI.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = [
    "CORNER_ANGLE",
    "fit_contour",
    "fit_contours",
    "draw_contours",
    "detect_corners",
    "simplify_closed",
    "simplify_closed_all",
]

#: Turning angle (degrees) between neighbouring chords above which a point is
#: a corner.
CORNER_ANGLE = 35.0

#: A Douglas–Peucker edge is a straight run when ``L² / (8·sagitta)`` — the
#: radius of the circle through its ends and its farthest point — is at least
#: this many tolerances (5 em at 1000 upm with a tolerance of 1 unit).  The
#: sagitta is floored at ``0.05 · tolerance``, so an exactly straight run
#: needs ``L ≥ 45 · tolerance``; a circle of radius below 5000·tolerance
#: never yields a line.
LINE_RADIUS = 5000.0

#: A curve meeting a line at a non-corner point takes the line's direction,
#: unless its own tangent there differs by more than this (degrees): then the
#: join is a kink and the curve keeps its own tangent.
KINK_ANGLE = 20.0

#: Tangents at extreme split points within this (degrees) of the axis are
#: snapped onto it.
EXTREME_SNAP = 10.0

#: Newton reparameterisation is tried when the first fit misses by less than
#: this many tolerances, for at most :data:`_MAX_NEWTON` rounds.
_NEWTON_RANGE = 4.0
_MAX_NEWTON = 6

_CORNER, _LINE_END, _SMOOTH = 0, 1, 2


# --------------------------------------------------------------------------
# small geometry helpers
# --------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    n = math.hypot(float(v[0]), float(v[1]))
    if n < 1e-12:
        return np.zeros(2)
    return v / n


def _segment_distance(pts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of ``pts`` to the segment ``a``–``b``."""
    ab = b - a
    den = float(ab @ ab)
    rel = pts - a
    if den < 1e-24:
        return np.hypot(rel[:, 0], rel[:, 1])
    t = np.clip((rel @ ab) / den, 0.0, 1.0)
    d = rel - t[:, None] * ab
    return np.hypot(d[:, 0], d[:, 1])


def _step_lengths(d: np.ndarray) -> np.ndarray:
    """Lengths of the edges ``d[i] → d[i+1]`` of an open polyline."""
    dx = d[1:, 0] - d[:-1, 0]
    dy = d[1:, 1] - d[:-1, 1]
    return np.sqrt(dx * dx + dy * dy)


def _roll(x: np.ndarray, shift: int) -> np.ndarray:
    """``np.roll(x, shift, axis=0)``, the same values: two slices joined, without
    its general-axis bookkeeping (ten microseconds a call, thousands of calls a font)."""
    n = len(x)
    s = shift % n if n else 0
    if s == 0:
        return x.copy()
    return np.concatenate((x[n - s :], x[: n - s]))


def _turn_angles(p: np.ndarray, w: int) -> np.ndarray:
    """Absolute turning angle (radians) at every vertex between the chords
    ``p[i-w] → p[i]`` and ``p[i] → p[i+w]`` (cyclic)."""
    a = p - _roll(p, w)
    b = _roll(p, -w) - p
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
    return np.abs(np.arctan2(cross, dot))


def _clean(points: np.ndarray, corners: np.ndarray | None, eps: float):
    """Drop the closing duplicate and consecutive points closer than ``eps``
    (a dropped point passes its corner flag on to the one kept)."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), not {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or infinite coordinates")
    c = np.zeros(len(p), dtype=bool) if corners is None else np.asarray(corners, dtype=bool).copy()
    if c.shape != (len(p),):
        raise ValueError(f"corners must have shape ({len(p)},), not {c.shape}")
    if len(p) < 2:
        return p, c
    step = np.hypot(*(_roll(p, -1) - p).T)  # i -> i+1 (cyclic)
    keep = step >= eps
    if not keep.any():
        return p[:1], c[:1]
    # a dropped point i coincides with i+1: hand its corner flag forward
    if not keep.all():
        idx = np.flatnonzero(keep)
        # every dropped point maps to the next kept point (cyclically)
        nxt = np.searchsorted(idx, np.arange(len(p)), side="left")
        nxt[nxt == len(idx)] = 0
        merged = np.zeros(len(idx), dtype=bool)
        np.logical_or.at(merged, nxt, c)
        return p[idx], merged
    return p, c


def detect_corners(points: np.ndarray, angle: float = CORNER_ANGLE) -> np.ndarray:
    """Bool mask of the corners of closed polygon ``points`` (see module doc)."""
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 3:
        return np.ones(n, dtype=bool)
    thr = math.radians(angle)
    a1 = _turn_angles(p, 1)
    hard = a1 > thr
    if n < 7:
        return hard
    a2 = _turn_angles(p, 2)
    # blurred corners: strict local maximum of the window-2 angle within ±2
    # points, and no vertex corner nearby
    soft = a2 > thr
    for k in (1, 2):
        soft &= a2 > _roll(a2, k)
        soft &= a2 >= _roll(a2, -k)
    near_hard = hard.copy()
    for k in (1, 2):
        near_hard |= _roll(hard, k) | _roll(hard, -k)
    return hard | (soft & ~near_hard)


# --------------------------------------------------------------------------
# Douglas–Peucker and straight runs
# --------------------------------------------------------------------------


def _douglas_peucker(
    d: np.ndarray, tol: float, fixed: np.ndarray, min_arc: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Douglas–Peucker on the open polyline ``d``, all ranges of one recursion
    level at once (the decisions of the ranges are independent, so this keeps
    exactly the vertices the recursive version keeps).

    ``fixed`` are indices kept from the start (both ends among them).  Ranges
    shorter than ``min_arc`` (arc length) are not split further — the caller
    has no use for edges that short.  Returns the kept indices and, per edge
    between consecutive kept indices, the largest deviation of its points.
    """
    m = len(d)
    seg = _step_lengths(d)
    arc = np.concatenate(([0.0], np.cumsum(seg)))
    keep = np.zeros(m, dtype=bool)
    keep[fixed] = True
    keep[0] = keep[m - 1] = True
    dev = np.zeros(m)
    pts = np.arange(m)  # the points whose range may still split (the others' ranges are final)
    while True:
        k = np.flatnonzero(keep)
        r = np.minimum(np.searchsorted(k, pts, side="right") - 1, len(k) - 2)  # range of each point
        a = d[k[r]]
        ab = d[k[r + 1]] - a
        rel = d[pts] - a
        den = ab[:, 0] ** 2 + ab[:, 1] ** 2
        t = np.divide(
            rel[:, 0] * ab[:, 0] + rel[:, 1] * ab[:, 1],
            den,
            out=np.zeros(len(pts)),
            where=den > 1e-24,
        )
        np.clip(t, 0.0, 1.0, out=t)
        dev[pts] = np.hypot(rel[:, 0] - t * ab[:, 0], rel[:, 1] - t * ab[:, 1])
        dev[k] = 0.0
        rmax = np.maximum.reduceat(dev, k[:-1])
        split = (rmax > tol) & (arc[k[1:]] - arc[k[:-1]] >= min_arc)
        if not split.any():
            return k, rmax
        # a range that did not split keeps its points' deviations: it never splits again, so
        # only the points of the ranges that split are looked at next (the same vertices kept)
        go = split[r]
        cand = np.flatnonzero(go & (dev[pts] == rmax[r]))
        _, first = np.unique(r[cand], return_index=True)
        keep[pts[cand[first]]] = True
        pts = pts[go]


def simplify_closed(contour: np.ndarray, tol: float) -> np.ndarray:
    """A closed polygon's vertices that Douglas–Peucker keeps at ``tol`` (its first point
    among them): the polygon within ``tol`` of every point it drops."""
    c = np.asarray(contour, dtype=np.float64)
    if len(c) < 4:
        return c
    d = np.vstack([c, c[:1]])
    keep, _ = _douglas_peucker(d, tol, np.array([0, len(d) - 1]))
    return d[keep][:-1]


def simplify_closed_all(contours, tol: float) -> list[np.ndarray]:
    """:func:`simplify_closed` of every contour of ``contours``, all in one run of
    Douglas–Peucker: the closed polygons one after another as one polyline, each one's
    first and last point fixed, so no range spans two of them and every one keeps exactly
    the vertices it keeps alone (a font's worth of glyphs at the cost of one)."""
    cs = [np.asarray(c, dtype=np.float64) for c in contours]
    todo = [i for i, c in enumerate(cs) if len(c) >= 4]
    out = list(cs)
    if not todo:
        return out
    pieces = [np.vstack([cs[i], cs[i][:1]]) for i in todo]
    sizes = np.array([len(d) for d in pieces])
    offs = np.cumsum(sizes) - sizes
    keep, _ = _douglas_peucker(np.concatenate(pieces), tol, np.unique(np.concatenate([offs, offs + sizes - 1])))
    for i, d, o, m in zip(todo, pieces, offs, sizes, strict=True):
        lo, hi = np.searchsorted(keep, o), np.searchsorted(keep, o + m)
        out[i] = d[keep[lo:hi] - o][:-1]
    return out


def _run_candidates(p2: np.ndarray, n: int, anchors: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The closed polyline :func:`_straight_runs` simplifies (from the first
    anchor round to it again) and the indices it keeps (the anchors)."""
    a0 = anchors[0]
    return p2[a0 : a0 + n + 1], np.array([a - a0 for a in anchors] + [n])


def _simplified(polylines: list[tuple[np.ndarray, np.ndarray]], tol: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`_douglas_peucker` at half ``tol`` of every ``(d, fixed)`` of
    ``polylines`` — all of them as one polyline whose fixed points hold each
    apart, so one run of it decides every range of every contour."""
    if not polylines:
        return []
    sizes = np.array([len(d) for d, _ in polylines])
    offs = np.cumsum(sizes) - sizes
    d = np.concatenate([d for d, _ in polylines])
    fixed = np.concatenate([f + o for (_, f), o in zip(polylines, offs, strict=True)] + [offs, offs + sizes - 1])
    # no edge shorter than this can pass the line test of _straight_runs
    min_len = math.sqrt(8.0 * LINE_RADIUS * 0.05) * tol
    k, sag = _douglas_peucker(d, 0.5 * tol, np.unique(fixed), min_arc=min_len)
    out = []
    for o, m in zip(offs, sizes, strict=True):
        lo, hi = np.searchsorted(k, o), np.searchsorted(k, o + m)
        out.append((k[lo:hi] - o, sag[lo : hi - 1]))
    return out


def _straight_runs(p2: np.ndarray, n: int, anchors: list[int], corner: np.ndarray, tol: float, simplified):
    """Straight runs ``(s, e)`` in cyclic indices (``0 ≤ s < n``, ``s < e ≤ s + n``):
    Douglas–Peucker edges between ``anchors`` (``simplified``: the kept indices
    and each edge's largest deviation, from :func:`_simplified`) that pass the
    line test of the module doc, merged where they meet at a non-corner point."""
    line_tol = 0.5 * tol
    a0 = anchors[0]
    d = p2[a0 : a0 + n + 1]
    k, sag = simplified
    chord = d[k[1:]] - d[k[:-1]]
    length2 = chord[:, 0] ** 2 + chord[:, 1] ** 2
    straight = (np.diff(k) >= 2) & (length2 >= 8.0 * LINE_RADIUS * tol * np.maximum(sag, 0.05 * tol))
    runs = [(int(k[j]) + a0, int(k[j + 1]) + a0) for j in np.flatnonzero(straight)]
    if not runs:
        return runs
    merged = [runs[0]]
    for s, e in runs[1:]:
        ps, pe = merged[-1]
        if pe == s and not corner[s % n] and _run_fits(p2, ps, e, line_tol):
            merged[-1] = (ps, e)
        else:
            merged.append((s, e))
    if len(merged) > 1:
        ls, le = merged[-1]
        fs, fe = merged[0]
        if le == fs + n and not corner[fs % n] and _run_fits(p2, ls, fe + n, line_tol):
            merged[0] = (ls, fe + n)
            merged.pop()
    out = []
    for s, e in merged:
        s, e = _trim_run(p2[np.arange(s, e + 1) % n], s, e, corner[s % n], corner[e % n], tol)
        out.append((s % n, s % n + (e - s)))
    return out


def _trim_run(d: np.ndarray, s: int, e: int, keep_s: bool, keep_e: bool, tol: float):
    """Move the non-corner ends of the straight run ``d`` (points ``s..e``)
    inwards onto the line itself.

    Douglas–Peucker lets a run reach a little into the curves beside it; the
    line is then slightly tilted.  The total-least-squares line of the run's
    central 70 % decides: end points farther from it than
    ``max(0.05 · tolerance, 3 · rms)`` are left to the neighbouring curves.
    """
    m = len(d)
    if m < 5 or (keep_s and keep_e):
        return s, e
    cut = max(1, int(0.15 * m))
    core = d[cut : m - cut]
    centre = core.mean(axis=0)
    _, _, vt = np.linalg.svd(core - centre, full_matrices=False)
    normal = vt[-1]
    res = np.abs((d - centre) @ normal)
    rms = math.sqrt(float(np.mean(res[cut : m - cut] ** 2)))
    thr = max(0.05 * tol, 3.0 * rms)
    i, j = 0, m - 1
    if not keep_s:
        while i < cut and res[i] > thr:
            i += 1
    if not keep_e:
        while j > m - 1 - cut and res[j] > thr:
            j -= 1
    return s + i, s + j


def _run_fits(p2: np.ndarray, s: int, e: int, tol: float) -> bool:
    n = len(p2) // 2
    if e - s >= n:
        return False
    d = p2[np.arange(s, e + 1) % n]
    return bool(_segment_distance(d[1:-1], d[0], d[-1]).max(initial=0.0) <= tol)


# --------------------------------------------------------------------------
# tangents
# --------------------------------------------------------------------------


def _central_tangent(prev: np.ndarray, here: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """Unit tangent at ``here`` from its neighbours: the derivative of the
    chord-length quadratic through the three points (second-order accurate on
    uneven spacing)."""
    a = here - prev
    b = nxt - here
    h1 = math.hypot(a[0], a[1])
    h2 = math.hypot(b[0], b[1])
    if h1 < 1e-12 or h2 < 1e-12:
        return _unit(nxt - prev)
    t = _unit(b * (h1 / h2) + a * (h2 / h1))
    if not t.any():
        t = _unit(nxt - prev)
    return t


def _end_tangent(d: np.ndarray) -> np.ndarray:
    """Unit tangent at ``d[0]`` pointing into the polyline, one-sided: the
    derivative of the chord-length quadratic through ``d[0..2]`` (in Python
    floats: two-vectors are cheaper so than as arrays)."""
    pts = d[:3].tolist()
    (x0, y0), (x1, y1) = pts[0], pts[1]
    ax, ay = x1 - x0, y1 - y0
    h1 = math.hypot(ax, ay)
    t1 = (ax / h1, ay / h1) if h1 >= 1e-12 else (0.0, 0.0)
    if len(pts) < 3:
        return np.array(t1)
    x2, y2 = pts[2]
    bx, by = x2 - x1, y2 - y1
    h2 = math.hypot(bx, by)
    if h1 < 1e-12 or h2 < 1e-12:
        return np.array(t1)
    # f'(0) of the quadratic through (0, d0), (h1, d1), (h1+h2, d2)
    ca = (h1 + h2) / (h1 * h2) - h1 / (h2 * (h1 + h2))
    cb = h1 / (h2 * (h1 + h2))
    tx, ty = ax * ca - bx * cb, ay * ca - by * cb
    m = math.hypot(tx, ty)
    t = (tx / m, ty / m) if m >= 1e-12 else (0.0, 0.0)
    if t[0] * t1[0] + t[1] * t1[1] < _COS_45:
        return np.array(t1)
    return np.array(t)


_COS_45 = math.cos(math.radians(45.0))


def _angle_between(u: np.ndarray, v: np.ndarray) -> float:
    return abs(math.degrees(math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])))


def _snap_axis(t: np.ndarray, axis: int) -> np.ndarray:
    """Snap unit tangent ``t`` onto axis ``axis`` (0 = x, 1 = y) when close."""
    if abs(t[axis]) >= math.cos(math.radians(EXTREME_SNAP)):
        s = np.zeros(2)
        s[axis] = 1.0 if t[axis] > 0 else -1.0
        return s
    return t


# --------------------------------------------------------------------------
# Schneider's fitter, for many polylines at once
# --------------------------------------------------------------------------
#
# Every polyline to fit (a *job*) is an index range of one array of points;
# the fitter works on all of them together, one recursion level at a time:
# each round fits a cubic to every range still open, with one numpy call
# per step for all of them (segment sums by ``np.add.reduceat``), keeps the
# ranges that fit, runs the Newton rounds on those that nearly fit, and
# splits the rest in two.  Every range is decided exactly as the recursive
# algorithm decides it (only the order of floating-point sums differs), so
# a whole font's curves take a few dozen rounds instead of thousands of
# small numpy calls.


def _basis(u: np.ndarray) -> np.ndarray:
    v = 1.0 - u
    b = np.empty((len(u), 4))
    uv = u * v
    b[:, 0] = v * v * v
    b[:, 1] = 3.0 * uv * v
    b[:, 2] = 3.0 * uv * u
    b[:, 3] = u * u * u
    return b


#: Parameters at which a fitted cubic is checked against the bounding box of its points.
_BULGE_T = np.linspace(0.0, 1.0, 17)[1:-1]
_BULGE_BASIS = _basis(_BULGE_T)


def _first_per_segment(hit: np.ndarray, seg: np.ndarray, offs: np.ndarray) -> np.ndarray:
    """Local index, in each segment, of its first point where ``hit`` is true
    (every segment has one)."""
    where = np.flatnonzero(hit)
    _, first = np.unique(seg[where], return_index=True)
    return where[first] - offs


def _units(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length (zero rows stay zero)."""
    n = np.hypot(v[:, 0], v[:, 1])
    out = np.zeros_like(v)
    ok = n >= 1e-12
    out[ok] = v[ok] / n[ok, None]
    return out


def _central_tangents(prev: np.ndarray, here: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """:func:`_central_tangent` for rows of points."""
    a = here - prev
    b = nxt - here
    h1 = np.hypot(a[:, 0], a[:, 1])
    h2 = np.hypot(b[:, 0], b[:, 1])
    flat = (h1 < 1e-12) | (h2 < 1e-12)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _units(b * (h1 / h2)[:, None] + a * (h2 / h1)[:, None])
    fallback = flat | ~t.any(axis=1)
    if fallback.any():
        t[fallback] = _units(nxt[fallback] - prev[fallback])
    return t


class _Ranges:
    """Index ranges ``[a, a + n)`` of the points ``P``, gathered into one flat array."""

    def __init__(self, P: np.ndarray, a: np.ndarray, n: np.ndarray, t1: np.ndarray, t2: np.ndarray):
        self.P, self.a, self.n, self.t1, self.t2 = P, a, n, t1, t2
        self.offs = np.cumsum(n) - n
        self.last = self.offs + n - 1
        self.seg = np.repeat(np.arange(len(n)), n)
        self.d = P[np.repeat(a - self.offs, n) + np.arange(int(n.sum()))]
        step = np.zeros(len(self.d))
        step[1:] = np.hypot(*(self.d[1:] - self.d[:-1]).T)
        step[self.offs] = 0.0
        cum = np.cumsum(step)
        self.cum = cum - cum[self.offs][self.seg]
        self.arc = self.cum[self.last]

    def subset(self, keep: np.ndarray) -> _Ranges:
        return _Ranges(self.P, self.a[keep], self.n[keep], self.t1[keep], self.t2[keep])

    def points_of(self, keep: np.ndarray) -> np.ndarray:
        return np.repeat(keep, self.n)

    def chord_params(self) -> np.ndarray:
        """Chord-length parameters (evenly spaced where a range has no length)."""
        arc = self.arc[self.seg]
        even = (np.arange(len(self.d)) - self.offs[self.seg]) / (self.n - 1)[self.seg]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(arc > 0, self.cum / arc, even)

    def _sum(self, x: np.ndarray) -> np.ndarray:
        return np.add.reduceat(x, self.offs)

    def fit_once(self, u: np.ndarray):
        """Least-squares cubics through each range's ends with its end tangents
        fixed (Schneider's ``generateBezier``), their points at ``u``, each
        range's largest error and its index."""
        b = _basis(u)
        seg, t1, t2 = self.seg, self.t1, self.t2
        p0, p3 = self.d[self.offs], self.d[self.last]
        b1, b2 = b[:, 1], b[:, 2]
        c00 = self._sum(b1 * b1) * np.einsum("ij,ij->i", t1, t1)
        c01 = self._sum(b1 * b2) * np.einsum("ij,ij->i", t1, t2)
        c11 = self._sum(b2 * b2) * np.einsum("ij,ij->i", t2, t2)
        rest = self.d - (b[:, 0] + b1)[:, None] * p0[seg] - (b2 + b[:, 3])[:, None] * p3[seg]
        x0 = self._sum(b1 * np.einsum("ij,ij->i", rest, t1[seg]))
        x1 = self._sum(b2 * np.einsum("ij,ij->i", rest, t2[seg]))
        det = c00 * c11 - c01 * c01
        chord = np.hypot(*(p3 - p0).T)
        solvable = np.abs(det) > 1e-12 * np.maximum(c00 * c11, 1e-300)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            al = np.where(solvable, (x0 * c11 - x1 * c01) / det, 0.0)
            ar = np.where(solvable, (c00 * x1 - c01 * x0) / det, 0.0)
        eps = 1e-6 * chord
        # Handles longer than the samples' whole arc come from a near-singular system
        # (end tangents along one line: a straight run), not from a fair curve.
        bad = ~(np.isfinite(al) & np.isfinite(ar))
        al, ar = np.where(bad, 0.0, al), np.where(bad, 0.0, ar)
        bad |= (al < eps) | (ar < eps) | (np.maximum(al, ar) > 2.0 * self.arc)
        al = np.where(bad, chord / 3.0, al)  # Schneider's fallback
        ar = np.where(bad, chord / 3.0, ar)
        bez = np.stack((p0, p0 + al[:, None] * t1, p3 + ar[:, None] * t2, p3), axis=1)
        q = np.einsum("nk,nkd->nd", b, bez[seg])
        diff = q - self.d
        err2 = diff[:, 0] ** 2 + diff[:, 1] ** 2
        worst = np.maximum.reduceat(err2, self.offs)
        split = _first_per_segment(err2 == worst[seg], seg, self.offs)
        return bez, q, np.sqrt(worst), split

    def reparameterize(self, bez: np.ndarray, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """One Newton step towards the closest curve point for every sample
        (``q`` is the curve at ``u``)."""
        seg = self.seg
        v = 1.0 - u
        d1 = 3.0 * (bez[:, 1:] - bez[:, :-1])  # derivative control points (M, 3, 2)
        d2 = 2.0 * (d1[:, 1:] - d1[:, :-1])  # (M, 2, 2)
        q1 = (v * v)[:, None] * d1[seg, 0] + (2.0 * u * v)[:, None] * d1[seg, 1] + (u * u)[:, None] * d1[seg, 2]
        q2 = v[:, None] * d2[seg, 0] + u[:, None] * d2[seg, 1]
        diff = q - self.d
        num = diff[:, 0] * q1[:, 0] + diff[:, 1] * q1[:, 1]
        den = q1[:, 0] ** 2 + q1[:, 1] ** 2 + diff[:, 0] * q2[:, 0] + diff[:, 1] * q2[:, 1]
        step = np.divide(num, den, out=np.zeros_like(num), where=np.abs(den) > 1e-12)
        out = np.clip(u - step, 0.0, 1.0)
        out[self.offs], out[self.last] = 0.0, 1.0
        return out

    def bulges(self, bez: np.ndarray, u: np.ndarray, tol: float) -> np.ndarray:
        """Per range, -1 when its cubic stays within ``tol`` of the bounding box
        of its points; else the index of the point (parameters ``u``) nearest to
        where it bulges out furthest.

        The fit's error is measured at the points only: across a long straight
        side between two of them (a bar's flat top between its rounded corners)
        a cubic can bow out by several times the tolerance and still pass."""
        pts = np.einsum("tk,mkd->mtd", _BULGE_BASIS, bez)
        lo = np.minimum.reduceat(self.d, self.offs)
        hi = np.maximum.reduceat(self.d, self.offs)
        excess = np.maximum(lo[:, None] - pts, pts - hi[:, None]).max(axis=2)
        j = np.argmax(excess, axis=1)
        out = np.full(len(bez), -1)
        bulging = excess[np.arange(len(j)), j] > tol
        if bulging.any():
            gap = np.abs(u - _BULGE_T[j][self.seg])
            nearest = _first_per_segment(gap == np.minimum.reduceat(gap, self.offs)[self.seg], self.seg, self.offs)
            out[bulging] = nearest[bulging]
        return out


def _fit_ranges(P: np.ndarray, jobs: list[tuple[int, int, np.ndarray, np.ndarray]], tol: float) -> list[list]:
    """Cubics ``(p0, c1, c2, p3)`` fitting each job's open polyline
    ``P[a..b]`` (``jobs``: ``(a, b, t1, t2)``, ``t1`` pointing into it at the
    start and ``t2`` into it at the end), in order along it."""
    if not jobs:
        return []
    leaf: dict[int, np.ndarray] = {}
    kids: dict[int, tuple[int, int]] = {}
    a = np.array([j[0] for j in jobs], dtype=np.int64)
    b = np.array([j[1] for j in jobs], dtype=np.int64)
    t1 = np.array([j[2] for j in jobs], dtype=np.float64).reshape(-1, 2)
    t2 = np.array([j[3] for j in jobs], dtype=np.float64).reshape(-1, 2)
    node = np.arange(len(jobs))
    count = len(jobs)
    while len(node):
        n = b - a + 1
        # two points: a cubic whose handles keep it within tol of the segment (its
        # control points stand h·sin θ off the chord, the curve at most ¾ of that)
        two = n == 2
        if two.any():
            p0, p1 = P[a[two]], P[b[two]]
            chord = p1 - p0
            length = np.hypot(chord[:, 0], chord[:, 1])
            dist = length / 3.0
            c = _units(chord)
            off = np.maximum(
                np.abs(t1[two, 0] * c[:, 1] - t1[two, 1] * c[:, 0]), np.abs(t2[two, 0] * c[:, 1] - t2[two, 1] * c[:, 0])
            )
            limit = (length > 0) & (off > 1e-12)
            with np.errstate(divide="ignore"):
                dist = np.where(limit, np.minimum(dist, tol / (0.75 * np.where(limit, off, 1.0))), dist)
            bez = np.stack((p0, p0 + dist[:, None] * t1[two], p1 + dist[:, None] * t2[two], p1), axis=1)
            for k, z in zip(node[two], bez, strict=True):
                leaf[int(k)] = z
        rest = ~two
        if not rest.any():
            break
        r = _Ranges(P, a[rest], n[rest], t1[rest], t2[rest])
        ids = node[rest]
        split = _decide(r, tol, ids, leaf)
        # split the ranges that did not fit, the tangent at the split shared by both halves
        todo = split >= 0
        s = np.clip(split[todo], 1, r.n[todo] - 2)
        g = r.a[todo] + s
        tc = _central_tangents(P[g - 1], P[g], P[g + 1])
        left, right, count = _split_nodes(kids, ids[todo], count)
        a = np.concatenate((r.a[todo], g))
        b = np.concatenate((g, r.a[todo] + r.n[todo] - 1))
        t1 = np.concatenate((r.t1[todo], tc))
        t2 = np.concatenate((-tc, r.t2[todo]))
        node = np.concatenate((left, right))
    return _leaves_in_order(kids, leaf, len(jobs))


def _split_nodes(kids: dict, parent: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Two new node ids for each ``parent`` split (the ids from ``count`` on), recorded in
    ``kids``: ``(left ids, right ids, the next free id)``."""
    left = np.arange(count, count + len(parent))
    right = left + len(parent)
    for p, lk, rk in zip(parent.tolist(), left.tolist(), right.tolist(), strict=True):
        kids[p] = (lk, rk)
    return left, right, count + 2 * len(parent)


def _leaves_in_order(kids: dict, leaf: dict, jobs: int) -> list[list]:
    """For each of the first ``jobs`` nodes, its leaves' values in order along the range."""

    def walk(k: int, out: list) -> list:
        while k in kids:
            lk, k = kids[k]
            walk(lk, out)
        out.append(leaf[k])
        return out

    return [walk(k, []) for k in range(jobs)]


def _decide(r: _Ranges, tol: float, ids: np.ndarray, leaf: dict) -> np.ndarray:
    """One round of Schneider's algorithm for the ranges ``r``: the cubic of each
    range that fits goes into ``leaf`` (by its id in ``ids``); returns per range
    the index to split it at, -1 for the ranges that fit."""
    u = r.chord_params()
    bez, q, err, split = r.fit_once(u)
    out = split.copy()
    fits = err <= tol
    if fits.any():
        sub = r.subset(fits)
        bulge = sub.bulges(bez[fits], u[r.points_of(fits)], tol)
        out[fits] = bulge
    near = (err > tol) & (err <= _NEWTON_RANGE * tol)
    if near.any():
        # Newton reparameterisation, for the ranges that nearly fit
        idx = np.flatnonzero(near)
        sub = r.subset(near)
        uu, bb, qq, ee, ss = u[r.points_of(near)], bez[near], q[r.points_of(near)], err[near], split[near]
        live = np.ones(len(idx), dtype=bool)
        for _ in range(_MAX_NEWTON):
            if not live.any():
                break
            cur = sub.subset(live)
            pts = sub.points_of(live)
            u2 = cur.reparameterize(bb[live], uu[pts], qq[pts])
            bez2, q2, err2, split2 = cur.fit_once(u2)
            li = np.flatnonzero(live)
            ok = err2 <= tol
            if ok.any():
                bulge = cur.subset(ok).bulges(bez2[ok], u2[cur.points_of(ok)], tol)
                ss[li[ok]] = bulge
                bb[li[ok]] = bez2[ok]
            stall = ~ok & (err2 >= ee[li] * 0.98)
            go = ~ok & ~stall
            gi = li[go]
            bb[gi], ee[gi], ss[gi] = bez2[go], err2[go], split2[go]
            uu[pts] = np.where(np.repeat(go, cur.n), u2, uu[pts])
            qq[pts] = np.where(np.repeat(go, cur.n)[:, None], q2, qq[pts])
            live[li[~go]] = False
        out[idx] = ss
        bez[idx] = bb
    for k in np.flatnonzero(out < 0):
        leaf[int(ids[k])] = bez[k]
    return out


def _fit_cubic(d: np.ndarray, t1: np.ndarray, t2: np.ndarray, tol: float, out: list) -> None:
    """Append cubics ``(p0, c1, c2, p3)`` fitting the open polyline ``d``;
    ``t1`` points into it at the start, ``t2`` into it at the end."""
    out.extend(_fit_ranges(np.asarray(d, dtype=np.float64), [(0, len(d) - 1, t1, t2)], tol)[0])


def _local_extrema(d: np.ndarray, tol: float) -> list[tuple[int, int]]:
    """Interior points of the open polyline ``d`` where x (axis 0) or y
    (axis 1) has a local extremum: ``[(index, axis_of_tangent), ...]``.

    A sign change of the central difference marks one; changes of the same
    coordinate closer than ``10 · tolerance`` of arc length come in wiggles
    and cancel pairwise.  Extrema keep at least 2 points and ``2 · tolerance``
    of arc length from the ends and from each other.
    """
    m = len(d)
    if m < 7:
        return []
    seg = _step_lengths(d)
    arc = np.concatenate(([0.0], np.cumsum(seg)))
    c = d[2:] - d[:-2]  # central differences at 1 .. m-2
    found: list[tuple[int, int]] = []
    for coord in (0, 1):
        comp = c[:, coord]
        nz = np.flatnonzero(comp)
        if len(nz) < 2:
            continue
        sg = np.sign(comp[nz])
        ch = np.flatnonzero(sg[1:] != sg[:-1])
        if len(ch) == 0:
            continue
        # the extremum: the smaller |difference| of the two around the change
        lo, hi = nz[ch], nz[ch + 1]
        pick = np.where(np.abs(comp[lo]) <= np.abs(comp[hi]), lo, hi) + 1
        # wiggles: runs of changes closer than 10 tol cancel pairwise
        groups: list[list[int]] = [[int(pick[0])]]
        for i in pick[1:]:
            if arc[i] - arc[groups[-1][-1]] < 10.0 * tol:
                groups[-1].append(int(i))
            else:
                groups.append([int(i)])
        for g in groups:
            if len(g) % 2:
                found.append((g[len(g) // 2], 1 - coord))  # x extremum: vertical tangent
    found.sort()
    out: list[tuple[int, int]] = []
    last = 0
    for i, axis in found:
        if i - last < 2 or arc[i] - arc[last] < 2.0 * tol:
            continue
        if m - 1 - i < 2 or arc[-1] - arc[i] < 2.0 * tol:
            continue
        out.append((i, axis))
        last = i
    return out


def _piece_parts(
    d: np.ndarray, t1: np.ndarray, t2: np.ndarray, tol: float
) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """A curve piece split at its local extrema (smooth joins with the tangent
    snapped to the axis): ``(start, end, t1, t2)`` per part, indices into ``d``,
    each part for Schneider's fitter."""
    parts = []
    start = 0
    for i, axis in _local_extrema(d, tol):
        t = _snap_axis(_central_tangent(d[i - 1], d[i], d[i + 1]), axis)
        parts.append((start, i, t1, -t))
        start, t1 = i, t
    parts.append((start, len(d) - 1, t1, t2))
    return parts


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------


def _extreme_splits(p: np.ndarray) -> tuple[list[int], dict[int, np.ndarray]]:
    """2–4 split points at the extremes of a smooth closed contour, with
    their (axis-snapped) tangents."""
    n = len(p)
    cand = [
        (int(np.argmin(p[:, 0])), 1),
        (int(np.argmin(p[:, 1])), 0),
        (int(np.argmax(p[:, 0])), 1),
        (int(np.argmax(p[:, 1])), 0),
    ]
    gap = max(2, n // 16)
    chosen: list[tuple[int, int]] = []
    for i, axis in cand:
        if all(min((i - j) % n, (j - i) % n) >= gap for j, _ in chosen):
            chosen.append((i, axis))
    if len(chosen) < 2:
        i0 = chosen[0][0] if chosen else 0
        chosen = [(i0, -1), ((i0 + n // 2) % n, -1)]
    tangents = {}
    for i, axis in chosen:
        t = _central_tangent(p[i - 1], p[i], p[(i + 1) % n])
        tangents[i] = _snap_axis(t, axis) if axis >= 0 else t
    return sorted(i for i, _ in chosen), tangents


def fit_contour(points: np.ndarray, corners: np.ndarray | None = None, tolerance: float = 1.0) -> list[tuple]:
    """Fit lines and cubics to the closed polygon ``points``.

    ``points`` is ``(N, 2)`` without a repeated closing point; ``corners`` an
    optional bool mask of points that must stay sharp on-curve points (more
    are detected, see the module doc).  Every input point ends up within
    ``tolerance`` of the result.  Returns fontTools pen calls in the input
    orientation, starting at a corner or line end when there is one, the last
    segment ending on the start point; ``[]`` for fewer than 3 distinct
    points.
    """
    return fit_contours([(points, corners)], tolerance)[0]


def fit_contours(contours, tolerance: float = 1.0) -> list[list[tuple]]:
    """:func:`fit_contour` for each ``(points, corners)`` of ``contours``, the
    curves of all of them fitted together (see the fitter's notes): a whole
    font's contours cost about as many numpy calls as one."""
    tol = float(tolerance)
    if not tol > 0:
        raise ValueError(f"tolerance must be positive, not {tolerance!r}")
    prepared = [_prepare(points, corners, tol) for points, corners in contours]
    live = [c for c in prepared if c is not None]
    simplified = iter(_simplified([_run_candidates(c[1], len(c[0]), c[3]) for c in live], tol))
    plans = [None if c is None else _plan(*c, tol, next(simplified)) for c in prepared]
    arrays, jobs, offset = [], [], 0
    for plan in plans:
        if plan is None:
            continue
        p2, pieces = plan[0], plan[1]
        for piece in pieces:
            if piece[0] == "curve":
                s, parts = piece[1], piece[2]
                piece_jobs = []
                for a, b, t1, t2 in parts:
                    piece_jobs.append(len(jobs))
                    jobs.append((offset + s + a, offset + s + b, t1, t2))
                piece.append(piece_jobs)
        arrays.append(p2)
        offset += len(p2)
    fitted = _fit_ranges(np.concatenate(arrays), jobs, tol) if jobs else []
    out = []
    for plan in plans:
        if plan is None:
            out.append([])
            continue
        _, pieces, start_pt = plan
        segments: list[tuple] = [("moveTo", (start_pt,))]
        for piece in pieces:
            if piece[0] == "line":
                segments.append(("lineTo", (piece[1],)))
                continue
            end_pt = piece[3]
            cubics = [bez for j in piece[4] for bez in fitted[j]]
            for k, bez in enumerate(cubics):
                last = k + 1 == len(cubics)
                pt = end_pt if last else (float(bez[3, 0]), float(bez[3, 1]))
                segments.append(
                    ("curveTo", ((float(bez[1, 0]), float(bez[1, 1])), (float(bez[2, 0]), float(bez[2, 1])), pt))
                )
        segments.append(("closePath", ()))
        out.append(segments)
    return out


def _prepare(points: np.ndarray, corners: np.ndarray | None, tol: float):
    """A contour cleaned, its corners found and the anchors its straight runs
    are looked for between: ``(p, p2, corner, anchors)``; None for fewer than
    3 distinct points."""
    p, given = _clean(points, corners, eps=tol * 1e-3)
    n = len(p)
    if n < 3:
        return None
    corner = given | detect_corners(p)
    anchors = [int(i) for i in np.flatnonzero(corner)]
    if not anchors:
        a = int(np.argmin(p[:, 0]))
        far = int(np.argmax(np.hypot(*(p - p[a]).T)))
        anchors = sorted({a, far}) if far != a else [a]
    return p, np.concatenate((p, p)), corner, anchors


def _plan(p: np.ndarray, p2: np.ndarray, corner: np.ndarray, anchors: list[int], tol: float, simplified):
    """Everything of one contour's fit but the curves: ``(p2, pieces, start
    point)``, each piece ``["line", end point]`` or ``["curve", start index,
    parts, end point]`` (parts as :func:`_piece_parts` gives them, indices into
    ``p2`` from the start index)."""
    n = len(p)
    kinds: dict[int, int] = {}  # break index -> _CORNER / _LINE_END / _SMOOTH
    tangents: dict[int, np.ndarray] = {}  # for _SMOOTH breaks
    for i in np.flatnonzero(corner):
        kinds[int(i)] = _CORNER
    runs = _straight_runs(p2, n, anchors, corner, tol, simplified)
    line_at: dict[int, np.ndarray] = {}  # non-corner line end -> line direction
    run_end: dict[int, int] = {}
    for s, e in runs:
        direction = _unit(p2[e] - p2[s])
        run_end[s] = e
        for i in (s, e % n):
            if kinds.get(i) != _CORNER:
                kinds[i] = _LINE_END
                line_at[i] = direction

    if not kinds:
        splits, tangents = _extreme_splits(p)
        for i in splits:
            kinds[i] = _SMOOTH

    breaks = sorted(kinds)
    pieces: list[list] = []
    for j, s in enumerate(breaks):
        e = breaks[j + 1] if j + 1 < len(breaks) else breaks[0] + n
        end_pt = (float(p2[e, 0]), float(p2[e, 1]))  # p2[start + n] is the start point
        d = p2[s : e + 1]
        if run_end.get(s) == e or len(d) == 2:
            pieces.append(["line", end_pt])
            continue
        if kinds[s] != _SMOOTH and kinds[e % n] != _SMOOTH and _segment_distance(d[1:-1], d[0], d[-1]).max() <= tol:
            pieces.append(["line", end_pt])
            continue
        t1 = _piece_tangent(d, kinds[s], line_at.get(s), tangents.get(s), forward=True)
        t2 = _piece_tangent(d[::-1], kinds[e % n], line_at.get(e % n), tangents.get(e % n), forward=False)
        pieces.append(["curve", s, _piece_parts(d, t1, t2, tol), end_pt])
    start = breaks[0]
    return p2, pieces, (float(p[start, 0]), float(p[start, 1]))


def _piece_tangent(
    d: np.ndarray,
    kind: int,
    line_dir: np.ndarray | None,
    smooth_t: np.ndarray | None,
    forward: bool,
) -> np.ndarray:
    """Tangent at ``d[0]`` pointing into polyline ``d`` (``d`` is reversed for
    the end of a piece, then ``forward`` is False)."""
    own = _end_tangent(d)
    sign = 1.0 if forward else -1.0
    if kind == _SMOOTH and smooth_t is not None:
        return sign * smooth_t
    if kind == _LINE_END and line_dir is not None:
        t = sign * line_dir
        if _angle_between(t, own) <= KINK_ANGLE:
            return t
    return own


def draw_contours(contours_segments: Iterable, pen) -> None:
    """Replay pen calls into ``pen``.

    Takes either a list of contours, each a list of ``(op, points)`` as
    returned by :func:`fit_contour`, or one flat list of such calls (a
    ``RecordingPen.value``).
    """
    items = list(contours_segments)
    if items and isinstance(items[0], tuple) and isinstance(items[0][0], str):
        items = [items]
    for contour in items:
        for op, pts in contour:
            getattr(pen, op)(*pts)
