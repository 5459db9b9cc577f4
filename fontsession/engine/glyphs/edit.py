"""Edits of a key character's outline: move one point, transform the whole glyph.

An outline here is an :class:`~fontsession.engine.glyphs.outline.Outline` in
any units (the session keeps key characters in their own font units, so the
distances are font units).  Points are counted as
:func:`~fontsession.engine.glyphs.points.outline_points` counts them (the
indices ``show --json`` lists and ``assign`` paints).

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
from fontsession.engine.glyphs.points import outline_points, with_points
from fontsession.errors import GlyphError

__all__ = ["move_point", "transform"]


def move_point(outline: Outline, contour: int, index: int, dx: float, dy: float) -> Outline:
    """The outline with point ``index`` of contour ``contour`` moved by (dx, dy)."""
    contours = [p for p, _ in outline_points(outline)]
    if not 0 <= contour < len(contours):
        raise GlyphError(f"there is no contour {contour} (the outline has {len(contours)}: 0–{len(contours) - 1})")
    n = len(contours[contour])
    if not 0 <= index < n:
        raise GlyphError(f"contour {contour} has no point {index} (it has {n}: 0–{n - 1})")
    if not (math.isfinite(dx) and math.isfinite(dy)):
        raise GlyphError("the move is not a finite distance")
    contours[contour][index] += (dx, dy)
    return _checked(with_points(outline, contours))


def transform(
    outline: Outline, scale: tuple[float, float] = (1.0, 1.0), slant: float = 0.0, weight: float = 0.0
) -> Outline:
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
