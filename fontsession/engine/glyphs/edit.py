"""Edits of a key character's outline: move one point, transform the whole glyph.

An outline here is an :class:`~fontsession.engine.glyphs.outline.Outline` in
any units (the session keeps key characters in their own font units, so the
distances are font units).  Points are counted as the corrections module
counts them (:func:`contour_points`): contour by contour, every point of
every pen command in order — on-curve and off-curve — the ``moveTo`` point
first, implied points never.

* :func:`move_point` — one point moved by (dx, dy);
* :func:`transform` — scale (about the origin: the baseline at x = 0),
  slant (degrees; positive leans right) and stroke weight: an offset of the
  outline by half of ``weight`` on every side, computed by skia-pathops
  (stroke the outline, then unite with it, or subtract from it to thin).

A result that is degenerate (no area left, non-finite, collapsed) raises
:class:`~fontsession.errors.GlyphError`; nothing is returned half done.
"""

from __future__ import annotations

import math

import numpy as np
import pathops
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen

from fontsession.engine.glyphs.outline import Outline
from fontsession.errors import GlyphError

__all__ = ["contour_points", "move_point", "transform"]


def _contours(outline: Outline) -> list[list[int]]:
    """Command indices of each contour (moveTo … closePath/endPath)."""
    out, cur = [], None
    for i, (op, _) in enumerate(outline.commands):
        if op == "moveTo":
            cur = [i]
            out.append(cur)
        elif cur is not None:
            cur.append(i)
            if op in ("closePath", "endPath"):
                cur = None
        elif op == "qCurveTo":  # a contour of off-curve points only (no moveTo)
            cur = [i]
            out.append(cur)
    return out


def contour_points(outline: Outline) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per contour: the points (N, 2) and an on-curve mask (N,), in command order."""
    result = []
    for cmds in _contours(outline):
        pts, on = [], []
        for i in cmds:
            op, args = outline.commands[i]
            real = [p for p in args if p is not None]
            for k, p in enumerate(real):
                pts.append(p)
                last = k == len(real) - 1
                on.append(op in ("moveTo", "lineTo") or (last and args[-1] is not None))
        result.append((np.asarray(pts, dtype=np.float64).reshape(-1, 2), np.asarray(on, dtype=bool)))
    return result


def move_point(outline: Outline, contour: int, index: int, dx: float, dy: float) -> Outline:
    """The outline with point ``index`` of contour ``contour`` moved by (dx, dy)."""
    contours = _contours(outline)
    if not 0 <= contour < len(contours):
        raise GlyphError(f"there is no contour {contour} (the outline has {len(contours)}: 0–{len(contours) - 1})")
    if not (math.isfinite(dx) and math.isfinite(dy)):
        raise GlyphError("the move is not a finite distance")
    commands = [list(c) for c in outline.commands]
    seen = 0
    for i in contours[contour]:
        op, args = commands[i]
        args = list(args)
        for k, p in enumerate(args):
            if p is None:
                continue
            if seen == index:
                args[k] = (p[0] + dx, p[1] + dy)
                commands[i] = [op, tuple(args)]
                return _checked(Outline(tuple((op, pts) for op, pts in commands), outline.advance))
            seen += 1
    raise GlyphError(f"contour {contour} has no point {index} (it has {seen}: 0–{seen - 1})")


def transform(outline: Outline, scale: tuple[float, float] = (1.0, 1.0), slant: float = 0.0,
              weight: float = 0.0) -> Outline:
    """Scale and slant about the origin, then change the stroke weight by ``weight``.

    The advance width scales with x.  ``weight`` is in the outline's units:
    every stroke gets ``weight`` thicker (``weight / 2`` on each side), or
    thinner when negative.
    """
    sx, sy = (float(scale[0]), float(scale[1]))
    values = (sx, sy, float(slant), float(weight))
    if not all(math.isfinite(v) for v in values):
        raise GlyphError("the transform is not finite")
    if abs(sx) < 1e-6 or abs(sy) < 1e-6:
        raise GlyphError(f"a scale of {sx:g},{sy:g} collapses the outline")
    if not -80.0 < slant < 80.0:
        raise GlyphError(f"a slant of {slant:g}° is not between −80° and 80°")
    t = math.tan(math.radians(slant))
    rec = RecordingPen()
    # x' = sx·x + t·sy·y, y' = sy·y: slant after scaling, so the slant angle holds.
    outline.draw(TransformPen(rec, (sx, 0, t * sy, sy, 0, 0)))
    result = Outline(tuple(rec.value), outline.advance * abs(sx))
    if weight:
        result = _offset(result, weight)
    return _checked(result)


def _path(outline: Outline) -> pathops.Path:
    path = pathops.Path()
    outline.draw(path.getPen())
    path.simplify(fix_winding=True, keep_starting_points=True, clockwise=False)
    return path


def _offset(outline: Outline, weight: float) -> Outline:
    """Grow (weight > 0) or shrink (weight < 0) every stroke by |weight| in total."""
    path = _path(outline)
    ring = pathops.Path()
    path.draw(ring.getPen())
    ring.stroke(abs(weight), pathops.LineCap.BUTT_CAP, pathops.LineJoin.MITER_JOIN, 4.0)
    op = pathops.PathOp.UNION if weight > 0 else pathops.PathOp.DIFFERENCE
    out = pathops.op(path, ring, op, fix_winding=True, keep_starting_points=False, clockwise=False)
    rec = RecordingPen()
    out.draw(rec)
    if not rec.value:
        raise GlyphError(f"a weight change of {weight:g} leaves nothing of the outline")
    return Outline(tuple(rec.value), outline.advance)


def _checked(outline: Outline) -> Outline:
    pts = [p for _, args in outline.commands for p in args if p is not None]
    if not pts or not np.isfinite(np.asarray(pts, dtype=np.float64)).all():
        raise GlyphError("the edited outline has no finite points")
    pen = AreaPen()
    try:
        _path(outline).draw(pen)
    except Exception as exc:  # pathops could not make sense of it
        raise GlyphError(f"the edited outline is degenerate ({type(exc).__name__})") from None
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    size = max(max(xs) - min(xs), max(ys) - min(ys))
    if size <= 0 or abs(pen.value) < 1e-4 * size * size:
        raise GlyphError("the edited outline has (almost) no area left")
    return outline
