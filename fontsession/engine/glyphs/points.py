"""An outline as a list of points per contour, the way a glyph editor shows it.

A user who moves "point 7 of contour 1" or paints "points 3–12 of contour 0"
means the points of the outline as stored: on-curve and off-curve points in
drawing order, as UFO's point lists have them.  :func:`outline_points` lists
them; :func:`with_points` puts changed coordinates back without changing the
outline's structure.  Both work on an :class:`~.outline.Outline` (or any
RecordingPen value) in whatever units it is in.

Indexing rules, the same everywhere (CLI ``show --json``, ``move-point``,
``assign``, the terminal app):

* a contour starts with its ``moveTo`` point, then every segment's points in
  order (a cubic adds two off-curve points and its end point);
* a closing segment that ends exactly on the start point does not repeat it:
  the start point is index 0 and the closing segment ends there;
* a TrueType contour with no on-curve point at all (``qCurveTo(..., None)``)
  lists its off-curve points only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fontsession.errors import GlyphError


@dataclass(frozen=True)
class _Contour:
    ops: tuple[tuple[str, tuple[int | None, ...]], ...]  # (op, point indices); None = implied
    points: np.ndarray  # (N, 2)
    on_curve: np.ndarray  # (N,) bool


def _parse(commands) -> list[_Contour]:
    contours: list[_Contour] = []
    ops: list = []
    pts: list = []
    on: list = []

    def add(p, is_on) -> int:
        p = (float(p[0]), float(p[1]))
        if is_on and pts and p == pts[0] and on[0]:
            return 0  # ends on the start point: no repeat
        pts.append(p)
        on.append(is_on)
        return len(pts) - 1

    def close(op):
        nonlocal ops, pts, on
        if ops:
            ops.append((op, ()))
            contours.append(
                _Contour(tuple(ops), np.asarray(pts, dtype=np.float64).reshape(-1, 2), np.asarray(on, dtype=bool))
            )
        ops, pts, on = [], [], []

    for op, args in commands:
        if op == "moveTo":
            if ops:
                close("closePath")
            pts.append((float(args[0][0]), float(args[0][1])))
            on.append(True)
            ops.append(("moveTo", (0,)))
        elif op in ("lineTo", "curveTo", "qCurveTo"):
            idx = []
            n = len(args)
            for k, p in enumerate(args):
                if p is None:
                    idx.append(None)
                    continue
                idx.append(add(p, k == n - 1))  # only a segment's last point is on-curve
            ops.append((op, tuple(idx)))
        elif op in ("closePath", "endPath"):
            close(op)
        else:
            raise GlyphError(f"unknown outline operation {op!r}")
    if ops:
        close("closePath")
    return contours


def outline_points(outline) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per contour: ``(points (N, 2), on_curve (N,) bool)``."""
    commands = getattr(outline, "commands", outline)
    return [(c.points.copy(), c.on_curve.copy()) for c in _parse(commands)]


def with_points(outline, contours: list[np.ndarray]):
    """The same outline with every point moved to ``contours[c][i]``.

    ``contours`` must have the shape :func:`outline_points` gives.  Returns an
    :class:`Outline` (same advance) when given one, else a command list.
    """
    from fontsession.engine.glyphs.outline import Outline

    commands = getattr(outline, "commands", outline)
    parsed = _parse(commands)
    if len(contours) != len(parsed):
        raise GlyphError(f"expected {len(parsed)} contours, got {len(contours)}")
    out: list = []
    for c, new in zip(parsed, contours):
        new = np.asarray(new, dtype=np.float64)
        if new.shape != c.points.shape:
            raise GlyphError(f"a contour has {len(c.points)} points, got {len(new)}")
        if not np.all(np.isfinite(new)):
            raise GlyphError("a point is not a finite number")
        for op, idx in c.ops:
            if op in ("closePath", "endPath"):
                out.append((op, ()))
            else:
                out.append((op, tuple(None if i is None else (float(new[i, 0]), float(new[i, 1])) for i in idx)))
    if isinstance(outline, Outline):
        return Outline(tuple(out), outline.advance)
    return out


def point_count(outline) -> list[int]:
    """Points per contour (what CONTOUR / INDEX may address)."""
    return [len(p) for p, _ in outline_points(outline)]


def contour_polyline(outline, contour: int, start: int, end: int, samples: int = 12) -> np.ndarray:
    """The outline between stored points ``start`` and ``end`` of a contour.

    Walks forward (cyclically) from ``start`` to ``end`` and samples every
    segment on the way: the geometric stretch a user means by "points
    start–end".  ``start == end`` gives the whole contour from there.
    """
    commands = getattr(outline, "commands", outline)
    parsed = _parse(commands)
    if not 0 <= contour < len(parsed):
        raise GlyphError(f"there is no contour {contour} (the outline has {len(parsed)})")
    c = parsed[contour]
    n = len(c.points)
    for i in (start, end):
        if not 0 <= i < n:
            raise GlyphError(f"contour {contour} has no point {i} (it has {n})")
    segs = _segments(c)
    # position of every stored point along the contour: (segment, t)
    span = (end - start) % n or n
    wanted = {(start + k) % n for k in range(span + 1)}
    out = []
    pieces = [(deps, pts) for kind, idx in segs for deps, pts in _pieces(c.points, kind, idx, samples)]
    # walking order from ``start`` (the list begins at the contour's point 0)
    pieces.sort(key=lambda piece: (piece[0][0] - start) % n)
    for deps, pts in pieces:
        if all(i in wanted for i in deps):
            out.append(pts)
    if not out:
        # the stretch lies within one segment: its stored points themselves
        return c.points[[i % n for i in range(start, start + span + 1)]]
    return np.concatenate(out)


def _segments(c: _Contour) -> list[tuple[str, tuple[int, ...]]]:
    """Each drawn segment as ``(kind, point indices)``, its start point first.

    kind is "line", "cubic" or "quad" (a quadratic spline with implied
    on-curve points); a contour with no on-curve point is one "closed"
    quadratic spline through its off-curve points.
    """
    kinds = {"lineTo": "line", "curveTo": "cubic", "qCurveTo": "quad"}
    segs = []
    cur = None
    for op, idx in c.ops:
        if op == "moveTo":
            cur = idx[0]
        elif op == "qCurveTo" and idx[-1] is None:
            segs.append(("closed", idx[:-1]))
        elif op in kinds:
            segs.append((kinds[op], (cur,) + idx))
            cur = idx[-1]
        elif op in ("closePath", "endPath") and cur is not None and cur != 0:
            segs.append(("line", (cur, 0)))  # the closing line
    return segs


def _pieces(points: np.ndarray, kind: str, idx: tuple[int, ...], samples: int):
    """A segment as pieces ``(stored points it depends on, samples on the true curve)``.

    A quadratic spline gives one piece per off-curve point, so a stretch can
    start or end inside it.
    """
    t = np.linspace(0.0, 1.0, samples)[:, None]
    ctrl = points[list(idx)]
    if kind == "line":
        return [(idx, ctrl[0] * (1 - t) + ctrl[1] * t)]
    if kind == "cubic":
        b = [(1 - t) ** 3, 3 * (1 - t) ** 2 * t, 3 * (1 - t) * t**2, t**3]
        return [(idx, sum(bi * ci for bi, ci in zip(b, ctrl)))]
    if kind == "closed":
        off, offi = ctrl, idx
    else:
        off, offi = ctrl[1:-1], idx[1:-1]
    mids = 0.5 * (off[:-1] + off[1:])
    if kind == "closed":
        mids = 0.5 * (off + np.roll(off, -1, axis=0))
        starts = np.roll(mids, 1, axis=0)
        ends = mids
    else:
        starts = np.vstack([ctrl[:1], mids])
        ends = np.vstack([mids, ctrl[-1:]])
    out = []
    for k, q in enumerate(off):
        deps = (offi[k],)
        if kind != "closed":
            deps = ((idx[0],) if k == 0 else ()) + deps + ((idx[-1],) if k == len(off) - 1 else ())
        out.append((deps, (1 - t) ** 2 * starts[k] + 2 * (1 - t) * t * q + t**2 * ends[k]))
    return out
