"""A glyph's final outline from the synthesizer's polygons (DESIGN.md §2.6):
:func:`build_outlines`, the geometry every font format shares:

1. **Orientation by nesting.**  Input contours may come in any orientation.
   A contour lying inside an odd number of others is a hole and is made
   clockwise, every other counter-clockwise; "inside" means at least 75 % of
   up to 16 sample points lie inside (even–odd), so overlapping outer shapes
   (an ``X`` of two bars) stay outer shapes and are united.
2. **Curves.**  Each contour is fitted with :func:`curves.fit_contour` at
   ``spec.tolerance``, keeping the given corners (all the font's contours
   at once, :func:`curves.fit_contours`).
3. **Overlaps.**  skia-pathops ``simplify(fix_winding=True)`` removes
   overlaps and slight self-intersections under the nonzero rule and leaves
   outer contours counter-clockwise, as fontmake does.
4. **Integers.**  Coordinates are rounded; segments that collapse and
   contours of less than 1 unit² are dropped — and, in fitted glyphs, the
   specks and pinholes a blend leaves where a skin crosses itself (less than
   :data:`SPECK` cap heights squared; no design has a counter that small).
"""

from __future__ import annotations

import math

import numpy as np
import pathops
from fontTools.misc.roundTools import otRound
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.basePen import BasePen
from fontTools.pens.recordingPen import RecordingPen

from fontsession.engine.output.curves import draw_contours, fit_contours
from fontsession.engine.output.spec import FontSpec, GlyphShape
from fontsession.errors import FontsessionError, GlyphError

#: Contours below this absolute area (font units²) after rounding are dropped.
MIN_CONTOUR_AREA = 1.0

#: Fitted contours below (SPECK × cap height)² are dropped: blending specks.
SPECK = 0.015


def _signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _inside(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even–odd inside test of ``pts`` against polygon ``poly``."""
    ax, ay = poly[:, 0][None], poly[:, 1][None]
    bx, by = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
    px, py = pts[:, 0][:, None], pts[:, 1][:, None]
    straddle = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = ax + (py - ay) * (bx - ax) / (by - ay)
    return ((straddle & (px < x_at)).sum(axis=1) % 2) == 1


def _nesting_depths(polys: list[np.ndarray], areas: list[float]) -> list[int]:
    boxes = [(p.min(axis=0), p.max(axis=0)) for p in polys]
    depth = [0] * len(polys)
    for j, pj in enumerate(polys):
        sample = pj[np.linspace(0, len(pj) - 1, min(16, len(pj))).astype(int)]
        for i, pi in enumerate(polys):
            if i == j or abs(areas[i]) <= abs(areas[j]):
                continue
            (lo_i, hi_i), (lo_j, hi_j) = boxes[i], boxes[j]
            if np.any(lo_j < lo_i) or np.any(hi_j > hi_i):
                continue
            if _inside(sample, pi).mean() >= 0.75:
                depth[j] += 1
    return depth


def _oriented(shape: GlyphShape) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """Validated contours of ``shape``, outer ones counter-clockwise and
    holes clockwise by nesting depth, each with its corner mask."""
    masks = shape.corners
    if masks is not None and len(masks) != len(shape.contours):
        raise GlyphError(f"{len(masks)} corner masks for {len(shape.contours)} contours", where=repr(shape.char))
    polys, corner_masks, areas = [], [], []
    for k, contour in enumerate(shape.contours):
        p = np.asarray(contour, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
            raise GlyphError(f"contour {k} is not a finite (N, 2) array of points", where=repr(shape.char))
        m = None if masks is None else np.asarray(masks[k], dtype=bool)
        if m is not None and m.shape != (len(p),):
            raise GlyphError(f"corner mask {k} does not match its contour", where=repr(shape.char))
        if len(p) > 1 and np.array_equal(p[0], p[-1]):
            p = p[:-1]
            m = None if m is None else m[:-1]
        a = _signed_area(p) if len(p) >= 3 else 0.0
        if abs(a) < MIN_CONTOUR_AREA:
            continue
        polys.append(p)
        corner_masks.append(m)
        areas.append(a)
    out = []
    for p, m, a, d in zip(polys, corner_masks, areas, _nesting_depths(polys, areas), strict=True):
        if (a > 0) != (d % 2 == 0):
            p = p[::-1]
            m = None if m is None else m[::-1]
        out.append((p, m))
    return out


class _TidyPen(BasePen):
    """Records rounded, cubic-only closed contours without degenerate segments.

    Every form a pen can receive goes through fontTools' :class:`BasePen`,
    which turns quadratic runs into single cubics — implied on-curve points
    and contours with no on-curve point at all (``qCurveTo(..., None)``, as
    TrueType circles often are) included — so nothing here has to know them.
    Open contours (``endPath``) are closed: a glyph outline is a filled area.
    """

    def __init__(self):
        super().__init__(glyphSet=None)
        self.value: list = []
        self._contour: list = []
        self._start = self._cur = None

    @staticmethod
    def _rnd(pt):
        return (otRound(pt[0]), otRound(pt[1]))

    def _moveTo(self, pt):
        self._flush()
        self._start = self._cur = self._rnd(pt)

    def _lineTo(self, pt):
        p = self._rnd(pt)
        if p != self._cur:
            self._contour.append(("lineTo", (p,)))
            self._cur = p

    def _curveToOne(self, pt1, pt2, pt3):
        c1, c2, p = (self._rnd(q) for q in (pt1, pt2, pt3))
        if c1 == c2 == p == self._cur:
            return
        xs, ys = zip(self._cur, c1, c2, p, strict=True)
        if (c1 == self._cur and c2 == p) or (max(xs) - min(xs) <= 1 and max(ys) - min(ys) <= 1):
            self._lineTo(p)  # a straight or a one-unit curve: a line
            return
        self._contour.append(("curveTo", (c1, c2, p)))
        self._cur = p

    def _closePath(self):
        self._flush()

    _endPath = _closePath

    def _flush(self):
        start, body = self._start, self._contour
        self._contour, self._start, self._cur = [], None, None
        if start is None:
            return
        while body and body[-1][0] == "lineTo" and body[-1][1][0] == start:
            body.pop()  # closePath draws the closing line
        body = _without_spikes(start, body)
        if not body:
            return
        rec = [("moveTo", (start,))] + body + [("closePath", ())]
        pen = AreaPen()
        draw_contours(rec, pen)
        if abs(pen.value) >= self.min_area:
            self.value.extend(rec)


def _without_spikes(start, body: list) -> list:
    """Drop lines that run straight back where they came from (A → B → A:
    a zero-width spike that rounding leaves where a blend folds over itself
    by a unit or two; rasterisers and FontBakery dislike the overlapping
    segments)."""
    changed = True
    while changed and len(body) >= 2:
        changed = False
        prev = start
        for i in range(len(body) - 1):
            a, b = body[i], body[i + 1]
            if a[0] == "lineTo" and b[0] == "lineTo" and b[1][0] == prev:
                del body[i : i + 2]
                changed = True
                break
            prev = a[1][-1]
    return body


def _tidy(commands: list, min_area: float = MIN_CONTOUR_AREA) -> list:
    """Rounded, cubic-only contours without degenerate segments."""
    if not all(op in _PLAIN and (op != "curveTo" or len(pts) == 3) for op, pts in commands):
        pen = _TidyPen()
        pen.min_area = max(MIN_CONTOUR_AREA, min_area)
        draw_contours(commands, pen)
        pen._flush()  # a last contour the recording left unclosed
        return pen.value
    return _tidy_plain(commands, max(MIN_CONTOUR_AREA, min_area))


#: Pen calls :func:`_tidy_plain` takes as they are (``curveTo`` with one cubic's three
#: points): what skia-pathops draws of cubic outlines, nearly all the writer sees.
_PLAIN = frozenset(("moveTo", "lineTo", "curveTo", "closePath", "endPath"))


def _tidy_plain(commands: list, min_area: float) -> list:
    """:class:`_TidyPen` for plain pen calls, without a pen's call per point: the same
    rounding, the same segments dropped, the same contours kept (areas as AreaPen
    computes them)."""
    out: list = []
    start = cur = None
    body: list = []

    def flush():
        if start is None:
            return
        while body and body[-1][0] == "lineTo" and body[-1][1][0] == start:
            body.pop()  # closePath draws the closing line
        kept = _without_spikes(start, body)
        if not kept:
            return
        # AreaPen's sums, in its order
        value = 0
        x0, y0 = start
        for op, pts in kept:
            if op == "curveTo":
                (a1, b1), (a2, b2), (a3, b3) = pts
                x1, y1, x2, y2, x3, y3 = a1 - x0, b1 - y0, a2 - x0, b2 - y0, a3 - x0, b3 - y0
                value -= (x1 * (-y2 - y3) + x2 * (y1 - 2 * y3) + x3 * (y1 + 2 * y2)) * 0.15
            x1, y1 = pts[-1]
            value -= (x1 - x0) * (y1 + y0) * 0.5
            x0, y0 = x1, y1
        x1, y1 = start
        value -= (x1 - x0) * (y1 + y0) * 0.5
        if abs(value) >= min_area:
            out.append(("moveTo", (start,)))
            out.extend(kept)
            out.append(("closePath", ()))

    floor = math.floor

    def rnd(q):  # fontTools' otRound of both coordinates, inlined (tens of thousands of points a font)
        return (int(floor(q[0] + 0.5)), int(floor(q[1] + 0.5)))

    for op, pts in commands:
        if op == "moveTo":
            flush()
            body = []
            start = cur = rnd(pts[0])
        elif op == "lineTo":
            p = rnd(pts[0])
            if p != cur:
                body.append(("lineTo", (p,)))
                cur = p
        elif op == "curveTo":
            c1, c2, p = rnd(pts[0]), rnd(pts[1]), rnd(pts[2])
            if c1 == c2 == p == cur:
                continue
            xs, ys = (cur[0], c1[0], c2[0], p[0]), (cur[1], c1[1], c2[1], p[1])
            if (c1 == cur and c2 == p) or (max(xs) - min(xs) <= 1 and max(ys) - min(ys) <= 1):
                if p != cur:  # a straight or a one-unit curve: a line
                    body.append(("lineTo", (p,)))
                    cur = p
                continue
            body.append(("curveTo", (c1, c2, p)))
            cur = p
        else:
            flush()
            start = cur = None
            body = []
    flush()  # a last contour the recording left unclosed
    return out


def _outline(shape: GlyphShape, fitted: list | None, speck: float = 0.0) -> list:
    """The final outline of ``shape``: its given outline, else its ``fitted`` contours."""
    path = pathops.Path()
    pen = path.getPen()
    if shape.outline is not None:
        draw_contours(list(shape.outline), pen)
    else:
        for segments in fitted:
            draw_contours(segments, pen)
    path.simplify(fix_winding=True, keep_starting_points=True, clockwise=False)
    rec = RecordingPen()
    path.draw(rec)
    if shape.outline is not None:
        return _tidy(rec.value)
    # Rounding can leave a fitted outline touching itself where the blend
    # folded over by a unit (a loop of a unit or two, segments running back
    # over each other): simplify the integer outline once more.
    again = pathops.Path()
    draw_contours(_tidy(rec.value, speck * speck), again.getPen())
    again.simplify(fix_winding=True, keep_starting_points=True, clockwise=False)
    rec = RecordingPen()
    again.draw(rec)
    return _tidy(rec.value, speck * speck)


def build_outlines(spec: FontSpec) -> dict[str, list]:
    """Character → final outline: fitted curves with overlaps removed,
    integer coordinates, outer contours counter-clockwise, as a flat list of
    pen calls (``RecordingPen.value`` style, cubic only)."""
    if not spec.tolerance > 0:
        raise FontsessionError(f"curve tolerance must be positive, not {spec.tolerance!r}")
    speck = SPECK * float(spec.cap_height)
    drawn = [g for g in spec.glyphs if g.components is None]
    # every glyph's contours fitted together: the fitter's rounds are shared by the whole font
    contours = {g.char: _oriented(g) for g in drawn if g.outline is None}
    flat = fit_contours([c for cs in contours.values() for c in cs], float(spec.tolerance))
    fitted, k = {}, 0
    for char, cs in contours.items():
        fitted[char], k = flat[k : k + len(cs)], k + len(cs)
    simple = {g.char: _outline(g, fitted.get(g.char), speck) for g in drawn}
    out = dict(simple)
    for g in spec.glyphs:
        if g.components is not None:
            rec: list = []
            for char, dx, dy in validated_components(g, simple):
                rec.extend((op, tuple((x + dx, y + dy) for x, y in pts)) for op, pts in simple[char])
            out[g.char] = rec
    return out


def validated_components(shape: GlyphShape, simple) -> list[tuple[str, int, int]]:
    """Validated components of ``shape``, offsets rounded to font units."""
    comps = []
    if not shape.components:
        raise GlyphError("a composite glyph needs at least one component", where=repr(shape.char))
    for comp in shape.components:
        try:
            char, dx, dy = comp
            dx, dy = float(dx), float(dy)
        except (TypeError, ValueError):
            raise GlyphError(f"component {comp!r} is not (char, dx, dy)", where=repr(shape.char)) from None
        if char not in simple:
            raise GlyphError(f"component {char!r} is not a simple glyph of the font", where=repr(shape.char))
        if not (math.isfinite(dx) and math.isfinite(dy)):
            raise GlyphError("component offsets must be finite", where=repr(shape.char))
        comps.append((char, otRound(dx), otRound(dy)))
    return comps
