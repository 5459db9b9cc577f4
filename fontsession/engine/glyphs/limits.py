"""How big a glyph outline may be, checked before any expensive step (issue 25).

Overlap removal (skia-pathops) and conversion (triangulation, chordal axis)
grow much faster than linearly with the size of an outline, and with the
number of times its contours cross: a scribbled ``g`` of 5,000 crossing
segments kept ``simplify`` busy for more than six minutes.  Real glyphs are
small: :data:`MEASURED` holds the largest of every measure over the 41
bundled templates and the 66 fonts of the held-out corpus (every character
they map, as :meth:`FontSource.outline` reads it: components decomposed,
overlaps not yet removed), and each limit is a generous multiple of it.

:func:`check` measures the pen commands of one outline — points, segments and
contours by counting, the crossings by a cheap estimate (:func:`crossings`) —
and raises one readable :class:`GlyphError` line naming the file, the
character, what it has and what the limit is.  It runs where outlines enter:
:meth:`FontSource.outline` (fonts) and :func:`load_svg` (drawings), before
overlap removal and again after it, so the CLI, the sessions and the app all
get it.

The module does pure computation (numpy only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fontsession.errors import GlyphError

__all__ = ["Size", "measure", "crossings", "length", "widths", "check", "check_length", "LIMITS", "MEASURED"]


@dataclass(frozen=True)
class Size:
    """What :func:`check` looks at in one outline."""

    points: int  # every point of the pen calls (on- and off-curve)
    segments: int  # lines and curve segments (a quadratic spline of k off-curve points: k)
    contours: int
    crossings: int  # crossings and collinear overlaps of the control polygons' pieces (estimated past EXACT_PAIRS)
    exact: bool = True
    length: float = 0.0  # of the control polygons, in cap heights (conversion samples the boundary by it)
    widths: float = 0.0  # that length in stroke widths (2 · area / length): length² / (2 · area)


#: The largest of each measure over the bundled templates and the held-out corpus
#: (``fontsession bench fuzz --measure`` prints them again; tests/engine/glyphs/test_limits.py
#: checks that no glyph of either reaches a limit).
MEASURED = Size(points=291, segments=206, contours=13, crossings=57, length=13.8, widths=302)

#: The limits: generous multiples of :data:`MEASURED` (points and segments ×10, contours ×7.7,
#: crossings ×8.8), round numbers.  At these sizes overlap removal and conversion take at
#: most a few seconds (tests/engine/glyphs/test_limits.py times the worst cases).
LIMITS = Size(points=3000, segments=2000, contours=100, crossings=500, length=60.0, widths=1500)

#: Below this many pairs of pieces the crossings are counted exactly; above, estimated
#: from this many pairs drawn at random (seeded: the same outline gives the same answer).
EXACT_PAIRS = 1_000_000
SAMPLE_PAIRS = 400_000

_DRAWING_OPS = ("lineTo", "curveTo", "qCurveTo")


def _contours(commands) -> list[list[tuple[float, float]]]:
    """The points of each contour in order (the control polygon), None (implied) points dropped."""
    out: list[list] = []
    cur: list | None = None
    for op, pts in commands:
        if op == "moveTo":
            if cur:
                out.append(cur)
            cur = [pts[0]]
        elif op in _DRAWING_OPS:
            if cur is None:
                cur = []
            cur.extend(p for p in pts if p is not None)
        elif op in ("closePath", "endPath"):
            if cur:
                out.append(cur)
            cur = None
    if cur:
        out.append(cur)
    return out


def _count(commands) -> tuple[int, int, int]:
    points = segments = contours = 0
    for op, pts in commands:
        n = sum(1 for p in pts if p is not None)
        points += n
        if op == "lineTo":
            segments += 1
        elif op == "curveTo":
            segments += max(1, len(pts) - 2)  # a super-bézier of n points: n - 2 cubics
        elif op == "qCurveTo":
            segments += max(1, len(pts) - 1)  # k off-curve points: k quadratics
        elif op in ("closePath", "endPath"):
            contours += 1
    return points, segments, contours


def _pieces(commands) -> np.ndarray:
    """(n, 4) x0 y0 x1 y1 of every piece of every closed control polygon."""
    arrays = []
    for c in _contours(commands):
        if len(c) < 2:
            continue
        a = np.asarray(c, dtype=np.float64).reshape(-1, 2)
        arrays.append(np.hstack([a, np.roll(a, -1, axis=0)]))
    if not arrays:
        return np.zeros((0, 4))
    p = np.vstack(arrays)
    p = p[np.isfinite(p).all(axis=1) & ((p[:, 0] != p[:, 2]) | (p[:, 1] != p[:, 3]))]
    return p


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether pieces a (k,4) and b (k,4) cross properly or overlap along a line (touching at an
    end does not count)."""

    def orient(px, py, qx, qy, rx, ry):
        return np.sign((qx - px) * (ry - py) - (qy - py) * (rx - px))

    ax0, ay0, ax1, ay1 = a.T
    bx0, by0, bx1, by1 = b.T
    with np.errstate(all="ignore"):  # coordinates of 1e308 overflow: such a pair is not counted
        d1 = orient(ax0, ay0, ax1, ay1, bx0, by0)
        d2 = orient(ax0, ay0, ax1, ay1, bx1, by1)
        d3 = orient(bx0, by0, bx1, by1, ax0, ay0)
        d4 = orient(bx0, by0, bx1, by1, ax1, ay1)
        proper = (d1 * d2 < 0) & (d3 * d4 < 0)
        # collinear pieces that overlap (a stretch of edge drawn twice) cost overlap removal as
        # much as crossings do: a hundred copies of one square kept pathops busy for a minute
        flat = (d1 == 0) & (d2 == 0)
        along_x = np.abs(ax1 - ax0) >= np.abs(ay1 - ay0)
        a_lo = np.where(along_x, np.minimum(ax0, ax1), np.minimum(ay0, ay1))
        a_hi = np.where(along_x, np.maximum(ax0, ax1), np.maximum(ay0, ay1))
        b_lo = np.where(along_x, np.minimum(bx0, bx1), np.minimum(by0, by1))
        b_hi = np.where(along_x, np.maximum(bx0, bx1), np.maximum(by0, by1))
        return proper | (flat & (np.maximum(a_lo, b_lo) < np.minimum(a_hi, b_hi)))


def crossings(commands) -> tuple[int, bool]:
    """(crossings, exact): how often the pieces of the control polygons cross each other.

    The control polygon holds its curve, so this counts curve crossings
    closely enough to say "a few" from "thousands".  Up to
    :data:`EXACT_PAIRS` pairs of pieces every pair is tested (pairs whose
    boxes are apart skip the test); beyond, :data:`SAMPLE_PAIRS` random
    pairs are tested and the count scaled up — bounded work for any outline.
    """
    p = _pieces(commands)
    n = len(p)
    pairs = n * (n - 1) // 2
    if pairs == 0:
        return 0, True
    lo = np.minimum(p[:, :2], p[:, 2:])
    hi = np.maximum(p[:, :2], p[:, 2:])
    if pairs <= EXACT_PAIRS:
        total = 0
        step = max(1, 250_000 // n)
        for s in range(0, n, step):
            i = np.arange(s, min(s + step, n))
            # boxes overlap, and j > i only
            m = (
                (lo[i, None, 0] <= hi[None, :, 0])
                & (lo[None, :, 0] <= hi[i, None, 0])
                & (lo[i, None, 1] <= hi[None, :, 1])
                & (lo[None, :, 1] <= hi[i, None, 1])
            )
            m &= np.arange(n)[None, :] > i[:, None]
            ii, jj = np.nonzero(m)
            if len(ii):
                total += int(_cross(p[i[ii]], p[jj]).sum())
        return total, True
    rng = np.random.default_rng(25)
    i = rng.integers(0, n, SAMPLE_PAIRS)
    j = rng.integers(0, n - 1, SAMPLE_PAIRS)
    j = np.where(j >= i, j + 1, j)  # j != i, uniform over the others
    hits = int(_cross(p[i], p[j]).sum())
    return int(round(hits / SAMPLE_PAIRS * pairs)), False


def length(commands) -> float:
    """The length of the closed control polygons (at least that of the curves they hold)."""
    p = _pieces(commands)
    with np.errstate(all="ignore"):
        return float(np.hypot(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]).sum()) if len(p) else 0.0


def widths(commands) -> float:
    """The boundary's length in stroke widths, ``length² / (2 · area)`` (the control polygons'
    area, signed contours summed: an overlap-free outline's ink).  The repair steps of conversion
    sample the boundary every twentieth of a stroke width, so this is what they cost."""
    p = _pieces(commands)
    if not len(p):
        return 0.0
    with np.errstate(all="ignore"):
        k = float(np.hypot(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]).sum())
        area = abs(0.5 * float((p[:, 0] * p[:, 3] - p[:, 2] * p[:, 1]).sum()))
    return k * k / (2 * area) if area > 0 else math.inf


def measure(commands, with_crossings: bool = True) -> Size:
    points, segments, contours = _count(commands)
    k, exact = crossings(commands) if with_crossings else (0, True)
    return Size(points, segments, contours, k, exact, length(commands))


def check_length(commands, where: str) -> float:
    """The boundary length of an outline in cap-height units; :class:`GlyphError` past
    :data:`LIMITS`' — conversion samples the boundary every 0.006 to 0.03 cap heights, so a comb
    of a thousand teeth would be hundreds of thousands of points to triangulate."""
    k = length(commands)
    if k > LIMITS.length:
        raise GlyphError(
            f"a boundary {k:,.0f} cap heights long; a glyph outline has at most {LIMITS.length:,.0f} "
            f"(real fonts: up to {MEASURED.length:.0f})",
            where=where,
        )
    w = widths(commands)
    if w > LIMITS.widths:
        raise GlyphError(
            f"a boundary {w:,.0f} stroke widths long (its strokes are that thin for their length); "
            f"a glyph outline has at most {LIMITS.widths:,.0f} (real fonts: up to {MEASURED.widths:.0f})",
            where=where,
        )
    return k


def _n(x: int, exact: bool = True) -> str:
    if not exact:  # an estimate: two significant figures
        x = int(float(f"{x:.2g}"))
    if x >= 1_000_000:
        return f"{x / 1e6:.1f}".removesuffix(".0") + " million"
    return f"{x:,}"


def check(commands, where: str, *, with_crossings: bool = True, after: str = "") -> Size:
    """The outline's :class:`Size`; :class:`GlyphError` (one line, at ``where``) past a limit.

    Counting costs one pass and the crossings at most :data:`SAMPLE_PAIRS`
    tests whatever the size, so nothing large is ever handed on.  Past a
    limit the line says the most telling excess: the contours, else the
    crossings, the segments, the points.  ``with_crossings=False`` counts
    only (an outline after overlap removal); ``after``: words for such a
    check (``"after overlap removal"``).
    """
    points, segments, contours = _count(commands)
    over = points > LIMITS.points or segments > LIMITS.segments or contours > LIMITS.contours
    stage = f" {after}" if after else ""
    tail = "a glyph outline has at most"
    if contours > LIMITS.contours:  # a dotted texture: the count says it best
        raise GlyphError(
            f"{_n(contours)} contours{stage}; {tail} {_n(LIMITS.contours)} (real fonts: up to {MEASURED.contours})",
            where=where,
        )
    k, exact = crossings(commands) if with_crossings else (0, True)
    if k > LIMITS.crossings:
        about = "" if exact else "~"
        raise GlyphError(
            f"{_n(segments)} segments crossing {about}{_n(k, exact)} times{stage}; {tail} "
            f"{_n(LIMITS.crossings)} crossings (real fonts: up to {MEASURED.crossings})",
            where=where,
        )
    if over:
        for name, value in (("segments", segments), ("points", points)):
            limit = getattr(LIMITS, name)
            if value > limit:
                raise GlyphError(
                    f"{_n(value)} {name}{stage}; {tail} {_n(limit)} (real fonts: up to {getattr(MEASURED, name)})",
                    where=where,
                )
    return Size(points, segments, contours, k, exact)
