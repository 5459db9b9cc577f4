"""Glyphs built from the font's own, where a template's would be a stranger: superior figures,
fractions, the degree sign and the broken bar (issue 24).

Each is made of glyphs the font already has — generated, or the user's own — and sized and placed
the way the weighted templates size and place theirs (the same blend of their measurements as
for accents, bars and kerning), so that it is in the font's style whatever the style is:

* ``¹ ² ³`` (:func:`superiors`): the figure, scaled to the height the templates' superiors have
  over their figures, its top where theirs is, and made heavier (or lighter) than a plain scaling
  leaves it until its ink is the share of the figure's that the templates' is — a superior
  scaled to 60% keeps 36% of the ink, the templates' keep about half: their strokes are drawn
  heavier to match the text beside them. The offset is found by bisection on the ink area of the
  outline grown or shrunk by a mitred stroke (skia-pathops);
* ``¼ ½ ¾`` (:func:`fractions`): the numerator a superior figure, the denominator the same figure
  size standing on the baseline, and between them the font's ``/`` scaled to reach from the
  baseline to the superiors' top and weighted like them, each figure's box clear of the slash
  (the numerator left of it at the numerator's foot, the denominator right of it at its head);
* ``°`` (:func:`degree`): the ring accent ``˚``, scaled to the height of the templates' degree
  sign, its top where theirs is;
* ``¦`` (:func:`broken_bar`): the ``|`` with the templates' gap cut out of it;
* ``÷ ± × ¬`` (:func:`math_signs`): pieces of the font's ``+`` — its horizontal bar (the plus
  cut by the band its left arm spans) and the plus itself, scaled with its strokes kept as thick
  — and its period: ``÷`` the bar with two periods at the templates' size and distance, ``±`` the
  plus at the templates' size and height over the bar, ``×`` the plus turned 45° at the size of
  the templates' ``×``, ``¬`` the bar as wide as theirs with a drop of the plus's stem width.

Measured on the templates' files (:func:`~fontsession.engine.glyphs.font_facts.read_font_facts`:
``superiors``) or on the outlines they lend (``outlines``: the degree sign and the broken bar).
Where no weighted template has a measure, the bundled templates' median stands in.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fontsession.engine.glyphs.outline import signed_area
from fontsession.engine.output.spec import GlyphShape
from fontsession.engine.output.typesetting import _weighted

__all__ = [
    "CONSTRUCTED",
    "blend_superiors",
    "broken_bar",
    "constructed",
    "degree",
    "euro",
    "fractions",
    "math_signs",
    "micro",
    "ordinals",
    "registered",
    "stroked",
    "superiors",
    "yen",
]

#: Superior figure → its figure.
SUPERIOR_OF = {"\u00b9": "1", "\u00b2": "2", "\u00b3": "3"}
#: Fraction → (numerator figure, denominator figure).
FRACTION_OF = {"\u00bc": ("1", "4"), "\u00bd": ("1", "2"), "\u00be": ("3", "4")}
DEGREE, RING = "\u00b0", "\u02da"
BROKEN_BAR = "\u00a6"
DIVIDE, PLUS_MINUS, TIMES, NOT = "\u00f7", "\u00b1", "\u00d7", "\u00ac"
MICRO = "\u00b5"
YEN = "\u00a5"
EURO = "\u20ac"
REGISTERED, COPYRIGHT = "\u00ae", "\u00a9"
#: Ordinal indicators → their letter.
ORDINAL_OF = {"\u00aa": "a", "\u00ba": "o"}
#: Letters with a vertical stroke through them: sign → its letter.
STROKED = {"$": "S", "\u00a2": "c", "\u00d8": "O", "\u00f8": "o"}
#: Every character built here, and what it is built from (for the glyph's origin).
CONSTRUCTED = {
    **{c: (f, f"{f} as a superior") for c, f in SUPERIOR_OF.items()},
    **{c: (n, f"{n}/{d} from the figures and /") for c, (n, d) in FRACTION_OF.items()},
    DEGREE: (RING, f"{RING} as the degree sign"),
    BROKEN_BAR: ("|", "| with a gap"),
    DIVIDE: ("+", "the bar of + and two ."),
    PLUS_MINUS: ("+", "+ over its bar"),
    TIMES: ("+", "+ turned 45°"),
    NOT: ("+", "the bar of + with a drop"),
    **{c: (b, f"{b} with a vertical stroke") for c, b in STROKED.items()},
    **{c: (b, f"{b} as a superior") for c, b in ORDINAL_OF.items()},
    MICRO: ("u", "u with a descender"),
    YEN: ("Y", "Y with bars across its stem"),
    EURO: ("C", "C with two bars"),
    REGISTERED: (COPYRIGHT, "the ring of © round a small R"),
}

#: ``[height, top, ink, advance]`` of a superior where no weighted template draws one: the median
#: over the 41 bundled templates (2026-12-22): its ink height over its figure's, the top of its
#: ink in cap heights, its ink area over its figure's, its advance over its figure's.
DEFAULT_SUPERIOR = (0.593, 1.06, 0.456, 0.702)
#: ``[height, top]`` of the degree sign (cap heights) where no weighted template has one (the
#: median of the 31 that draw it as an outline of their own).
DEFAULT_DEGREE = (0.403, 1.014)
#: ``[bottom, top]`` of the broken bar's gap, cap heights (the median of the 41).
DEFAULT_GAP = (0.317, 0.52)
#: The math signs where no weighted template draws one (medians of the 41, cap heights):
#: ``÷`` (dot height, dot centre over the bar's), ``±`` (plus height, plus top, bar centre),
#: ``×`` (ink height, ink centre), ``¬`` (ink width, ink height, top).
DEFAULT_DIVIDE = (0.159, 0.252)
DEFAULT_PLUS_MINUS = (0.642, 0.856, 0.053)
DEFAULT_TIMES = (0.591, 0.464)
DEFAULT_NOT = (0.637, 0.331, 0.543)
#: ``$ ¢ Ø ø`` where no weighted template draws one (medians of the 37, 41, 28 and 32 of the 41
#: whose sign is a stroke through the letter showing at both ends, cap heights): the ink's
#: bottom and top, the letter's bottom and top inside it, the stroke's width over the letter's
#: left side (:func:`_left_side`), its centre's offset from the letter's and its slope (dx/dy).
DEFAULT_STROKED = {
    "$": (-0.143, 1.142, 0.011, 0.985, 0.601, 0.014, 0.0),
    "\u00a2": (-0.165, 0.905, 0.008, 0.733, 0.631, 0.003, 0.004),
    "\u00d8": (-0.077, 1.064, 0.004, 1.0, 0.595, 0.0, 0.592),
    "\u00f8": (-0.093, 0.805, -0.001, 0.734, 0.549, 0.001, 0.585),
}
#: ``ª º`` where no weighted template draws one (medians of the 41, cap heights): the letter's
#: height and top, the advance, the share of templates that underline it (4 of 41), the bar's
#: thickness and its gap under the letter.
DEFAULT_ORDINAL = (0.486, 1.014, 0.611, 0.0, 0.068, 0.102)
#: ``µ``'s descender bottom where no weighted template draws one (cap heights; median of the 38 of
#: 41 whose µ has one run of ink below the baseline, at its left).
DEFAULT_MICRO = (-0.286,)
#: ``¥``'s bars where no weighted template draws one: two, each (bottom, top, width) in cap
#: heights (medians of the 24 of 41 that draw two; 10 draw one, :func:`_yen_bars` finds none
#: in 7, whose bars touch the fork or the foot).
DEFAULT_YEN = ((0.222, 0.298, 0.602), (0.392, 0.47, 0.602))
#: ``€``'s bars where no weighted template draws one: each (bottom, top, reach left of the C,
#: span right of its left side)
#: in cap heights (see :func:`_euro_bars`; the medians of the 38 of 40 bundled templates' whose
#: two it finds).
DEFAULT_EURO = ((0.371, 0.435, 0.104, 0.464), (0.558, 0.629, 0.103, 0.485))
#: The gap kept between a fraction's figures and its slash, in cap heights.
FRACTION_GAP = 0.04
#: The weight offset is searched within this share of the cap height either way.
MAX_OFFSET = 0.06


def _mean(rows: list[tuple[float, Sequence[float]]], default: Sequence[float]) -> tuple[float, ...]:
    total = sum(w for w, _ in rows)
    if total <= 0:
        return tuple(float(v) for v in default)
    return tuple(float(v) for v in sum(w * np.asarray(r, dtype=np.float64) for w, r in rows) / total)


def blend_superiors(facts: Sequence[dict | None], weights) -> tuple[float, ...]:
    """``(height, top, ink, advance)`` of a superior figure (see :data:`DEFAULT_SUPERIOR`), blended
    over the weighted templates that draw superiors."""
    rows = [(w, f["superiors"]) for w, f in _weighted(facts, weights) if len(f.get("superiors") or ()) == 4]
    return _mean(rows, DEFAULT_SUPERIOR)


def _lent(facts: Sequence[dict | None], weights, ch: str, measure) -> list[tuple[float, object]]:
    """(weight, ``measure(polygons)``) of the weighted templates whose lent outline of ``ch`` reads
    (polygons in cap heights) and gives a measure (not None)."""
    from fontsession.engine.glyphs.outline import flatten_commands

    out = []
    for w, f in _weighted(facts, weights):
        got = (f.get("outlines") or {}).get(ch)
        if not got:
            continue
        try:
            calls = [(op, [None if p is None else tuple(p) for p in pts or ()]) for op, pts in got[1]]
            m = measure([p for p in flatten_commands(calls, 0.002) if len(p) >= 3])
        except Exception:  # a lent outline that cannot be read: no measure from it
            continue
        if m is not None:
            out.append((w, m))
    return out


def _outline_boxes(facts: Sequence[dict | None], weights, ch: str) -> list[tuple[float, list]]:
    """(weight, the ink boxes of each contour in cap heights) of the weighted templates' ``ch``."""
    return _lent(facts, weights, ch, lambda polys: [(*p.min(axis=0), *p.max(axis=0)) for p in polys] or None)


def blend_degree(facts: Sequence[dict | None], weights) -> tuple[float, float]:
    """``(height, top)`` of the degree sign's ink, cap heights, as the weighted templates draw it."""
    rows = []
    for w, boxes in _outline_boxes(facts, weights, DEGREE):
        b = np.asarray(boxes)
        rows.append((w, (b[:, 3].max() - b[:, 1].min(), b[:, 3].max())))
    return _mean(rows, DEFAULT_DEGREE)


def blend_gap(facts: Sequence[dict | None], weights) -> tuple[float, float]:
    """``(bottom, top)`` of the broken bar's gap, cap heights: between its two pieces."""
    rows = []
    for w, boxes in _outline_boxes(facts, weights, BROKEN_BAR):
        if len(boxes) != 2:
            continue
        low, high = sorted(boxes, key=lambda b: b[1])
        if high[1] > low[3]:
            rows.append((w, (low[3], high[1])))
    return _mean(rows, DEFAULT_GAP)


def _lent_boxes(facts, weights, ch: str, count: int) -> list[tuple[float, list]]:
    """The weighted templates' ``ch`` drawn in ``count`` contours: (weight, their boxes, lowest first)."""
    return [(w, sorted(b, key=lambda x: x[1])) for w, b in _outline_boxes(facts, weights, ch) if len(b) == count]


def blend_divide(facts, weights) -> tuple[float, ...]:
    rows = []
    for w, b in _lent_boxes(facts, weights, DIVIDE, 3):
        low, bar, high = b
        mid = 0.5 * (bar[1] + bar[3])
        rows.append((w, (0.5 * ((low[3] - low[1]) + (high[3] - high[1])), 0.5 * (high[1] + high[3]) - mid)))
    return _mean(rows, DEFAULT_DIVIDE)


def blend_plus_minus(facts, weights) -> tuple[float, ...]:
    rows = [
        (w, (hi[3] - hi[1], hi[3], 0.5 * (lo[1] + lo[3]))) for w, (lo, hi) in _lent_boxes(facts, weights, PLUS_MINUS, 2)
    ]
    return _mean(rows, DEFAULT_PLUS_MINUS)


def blend_times(facts, weights) -> tuple[float, ...]:
    rows = [(w, (b[0][3] - b[0][1], 0.5 * (b[0][1] + b[0][3]))) for w, b in _lent_boxes(facts, weights, TIMES, 1)]
    return _mean(rows, DEFAULT_TIMES)


def blend_not(facts, weights) -> tuple[float, ...]:
    rows = [(w, (b[0][2] - b[0][0], b[0][3] - b[0][1], b[0][3])) for w, b in _lent_boxes(facts, weights, NOT, 1)]
    return _mean(rows, DEFAULT_NOT)


def _stroked_measure(polys: Sequence[np.ndarray]) -> tuple[float, ...] | None:
    """``(bottom, top, body bottom, body top, stroke width over the letter's side, stroke offset,
    stroke slope)`` of a letter with a stroke through it (cap units), scanned in rows: the rows
    whose ink is one run under a third of the glyph's width are the stroke alone (above and below
    the letter), the others the letter. The stroke's centre line is fitted to those rows' centres
    (x against y; slope 0 for ``$``, leaning for ``Ø``), its offset taken at the letter's middle;
    its width is across the rows (horizontal)."""
    x0, y0, x1, y1 = _box(polys)
    rows = np.linspace(y0, y1, 82)[1:-1]
    spans = []
    for y in rows:
        xs = _crossings(polys, float(y), 1)
        pairs = list(zip(xs[0::2], xs[1::2], strict=False))
        spans.append((sum(b - a for a, b in pairs), pairs))
    body = [y for y, (ink, _) in zip(rows, spans, strict=True) if ink > (x1 - x0) / 3]
    stub = [(y, p[0]) for y, (ink, p) in zip(rows, spans, strict=True) if 0 < ink <= (x1 - x0) / 3 and len(p) == 1]
    if not body:
        return None
    b0, b1 = min(body), max(body)
    below, above = [r for r in stub if r[0] < b0], [r for r in stub if r[0] > b1]
    if len(below) < 2 or len(above) < 2:  # the stroke must show at both ends to be a line
        return None
    ys = np.array([y for y, _ in stub])
    cs = np.array([0.5 * (a + b) for _, (a, b) in stub])
    slope, at = np.polyfit(ys - 0.5 * (b0 + b1), cs, 1)
    # the stroke's width over the letter's left side (the median of its leftmost run of ink in the
    # letter's rows): a heavy letter has a heavy stroke, a light one a light one
    width = float(np.median([b - a for _, (a, b) in stub])) / max(_left_side(polys, b0, b1), 1e-9)
    mid = [p for ink, p in spans if ink > (x1 - x0) / 3]
    letter = 0.5 * (min(a for p in mid for a, _ in p) + max(b for p in mid for _, b in p))
    return y0, y1, float(b0), float(b1), width, float(at) - letter, float(slope)


def _left_side(polys: Sequence[np.ndarray], y0: float, y1: float) -> float:
    """The median width of the leftmost run of ink along rows between ``y0`` and ``y1``."""
    runs = []
    for y in np.linspace(y0, y1, 42)[1:-1]:
        xs = _crossings(polys, float(y), 1)
        if len(xs) >= 2:
            runs.append(xs[1] - xs[0])
    return float(np.median(runs)) if runs else 0.0


def blend_stroked(facts, weights, ch: str) -> tuple[float, ...]:
    """``$ ¢ Ø ø``'s measures (:func:`_stroked_measure`), blended over the weighted templates."""
    return _mean(_lent(facts, weights, ch, _stroked_measure), DEFAULT_STROKED[ch])


# -- outlines as polygons, through skia-pathops ----------------------------------------------


#: Douglas–Peucker tolerance (font units) of the polygons built on: the dense polygons of a
#: generated glyph hold a point every unit or so, and skia-pathops' time goes with the points.
SIMPLIFY = 0.5


def _polygons(shape: GlyphShape) -> list[np.ndarray]:
    """The glyph's ink as polygons, outer ones counter-clockwise and holes clockwise."""
    from fontsession.engine.glyphs.outline import flatten_commands
    from fontsession.engine.output.curves import simplify_closed
    from fontsession.engine.output.outlines import _oriented

    if shape.outline is not None:  # an example, as given: flattened finely
        contours = tuple(flatten_commands(list(shape.outline), 0.25))
        shape = GlyphShape(shape.char, contours, shape.advance)
    return [simplify_closed(p, SIMPLIFY) for p, _ in _oriented(shape)]


def _path(polys: Sequence[np.ndarray]):
    import pathops

    path = pathops.Path()
    for p in polys:
        path.moveTo(*map(float, p[0]))
        for q in p[1:]:
            path.lineTo(*map(float, q))
        path.close()
    return path


def _from_path(path) -> list[np.ndarray]:
    from fontTools.pens.recordingPen import RecordingPen

    from fontsession.engine.glyphs.outline import flatten_commands

    rec = RecordingPen()
    path.draw(rec)
    return flatten_commands(rec.value, 0.25) if rec.value else []  # lines only: no curve is made


def _area(path) -> float:
    return abs(float(path.area))


def _offset(polys: Sequence[np.ndarray], d: float):
    """The ink grown by ``d`` font units all round (``d`` < 0: shrunk), mitred corners."""
    import pathops

    path = _path(polys)
    clean = pathops.simplify(path, fix_winding=True)
    if abs(d) < 1e-6:
        return clean
    ring = pathops.Path()
    clean.draw(ring.getPen())
    ring.stroke(2.0 * abs(d), pathops.LineCap.BUTT_CAP, pathops.LineJoin.MITER_JOIN, 4.0)
    op = pathops.PathOp.UNION if d > 0 else pathops.PathOp.DIFFERENCE
    return pathops.op(clean, ring, op, fix_winding=True)


def _perimeter(polys: Sequence[np.ndarray]) -> float:
    return float(sum(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum() for p in polys))


def _weighted_to(polys: Sequence[np.ndarray], ink: float, cap: float) -> tuple[list[np.ndarray], float]:
    """``polys`` grown or shrunk until their ink area is ``ink`` (font units²): the polygons and
    the offset. The area grows by about the perimeter times the offset: a first step from that,
    then the secant, within :data:`MAX_OFFSET` cap heights, to 0.2% of the ink."""
    bound = MAX_OFFSET * cap
    a0 = _area(_offset(polys, 0.0))
    d0, f0 = 0.0, a0 - ink
    d1 = float(np.clip(-f0 / max(_perimeter(polys), 1e-9), -bound, bound))
    path = _offset(polys, d1)
    for _ in range(6):
        f1 = _area(path) - ink
        if abs(f1) <= 0.002 * ink or f1 == f0:
            break
        d0, d1, f0 = d1, float(np.clip(d1 - f1 * (d1 - d0) / (f1 - f0), -bound, bound)), f1
        path = _offset(polys, d1)
    return _from_path(path), d1


def _source(shapes: dict[str, GlyphShape], ch: str, base: str, chars: str):
    """``(base glyph, its polygons)`` where ``ch`` is asked for, not yet drawn, and its ``base``
    is a glyph of the font's own with ink; else None."""
    g = shapes.get(base)
    if ch not in chars or ch in shapes or g is None or g.components:
        return None
    polys = _polygons(g)
    return (g, polys) if polys else None


def _box(polys: Sequence[np.ndarray]) -> tuple[float, float, float, float]:
    a = np.vstack(polys)
    return float(a[:, 0].min()), float(a[:, 1].min()), float(a[:, 0].max()), float(a[:, 1].max())


def _moved(polys: Sequence[np.ndarray], dx: float, dy: float, s: float = 1.0) -> list[np.ndarray]:
    return [np.asarray(p, dtype=np.float64) * s + np.array([dx, dy]) for p in polys]


def _small_figure(fig: GlyphShape, sup: Sequence[float], cap: float):
    """The figure as a superior standing on the baseline: (polygons, weight offset, side bearings
    (left, right) in font units), or None where the figure has no ink."""
    polys = _polygons(fig)
    if not polys:
        return None
    x0, y0, x1, y1 = _box(polys)
    if y1 <= y0:
        return None
    height, _top, ink, advance = sup
    area = _area(_offset(polys, 0.0))
    # scaled so that, grown by d all round, its ink is the templates' height: d found at one
    # scale, the scale corrected for it, d found again (a smaller scale needs a little more)
    s, d = height, 0.0
    for _ in range(4):
        s = max(height - 2.0 * d / (y1 - y0), 0.1)
        small, d = _weighted_to(_moved(polys, -x0 * s, -y0 * s, s), ink * area, cap)
    if not small:
        return None
    bx0, by0, bx1, _ = _box(small)
    small = _moved(small, -bx0, -by0)
    # side bearings: the figure's, in proportion, to the advance the templates give a superior
    room = max(advance * fig.advance - (bx1 - bx0), 0.0)
    left, right = max(x0, 0.0), max(fig.advance - x1, 0.0)
    share = left / (left + right) if left + right > 0 else 0.5
    return small, d, (room * share, room * (1.0 - share))


def _small_figures(shapes: dict[str, GlyphShape], sup: Sequence[float], cap: float):
    """``figure → _small_figure`` of the font's figures, each made once, on first use."""
    made: dict[str, object] = {}

    def get(figure: str):
        if figure not in made:
            fig = shapes.get(figure)
            made[figure] = None if fig is None or fig.components else _small_figure(fig, sup, cap)
        return made[figure]

    return get


def superiors(shapes: dict[str, GlyphShape], sup: Sequence[float], chars: str, cap: float, small=None):
    """``¹ ² ³`` of ``chars`` from the font's ``1 2 3`` (see the module)."""
    small = small or _small_figures(shapes, sup, cap)
    out = {}
    for ch, figure in SUPERIOR_OF.items():
        if ch not in chars or ch in shapes:
            continue
        got = small(figure)
        if got is None:
            continue
        polys, _d, (left, right) = got
        _, _, w, h = _box(polys)
        contours = tuple(_moved(polys, left, sup[1] * cap - h))
        out[ch] = GlyphShape(ch, contours, left + w + right)
    return out


def _slash_edges(polys: Sequence[np.ndarray], y: float) -> tuple[float, float] | None:
    """The left and right ends of the slash's ink across the line at height ``y``."""
    xs = []
    for p in polys:
        q = np.roll(p, -1, axis=0)
        cross = (p[:, 1] - y) * (q[:, 1] - y) <= 0
        for a, b in zip(p[cross], q[cross], strict=True):
            if a[1] != b[1]:
                xs.append(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
    return (min(xs), max(xs)) if xs else None


def fractions(shapes: dict[str, GlyphShape], sup: Sequence[float], chars: str, cap: float, small=None):
    """``¼ ½ ¾`` of ``chars`` (see the module)."""
    small = small or _small_figures(shapes, sup, cap)
    out = {}
    slash = shapes.get("/")
    if slash is None or slash.components:
        return out
    sp = _polygons(slash)
    if not sp:
        return out
    top = sup[1] * cap
    for ch, (num, den) in FRACTION_OF.items():
        if ch not in chars or ch in shapes:
            continue
        n, d = small(num), small(den)
        if n is None or d is None:
            continue
        x0, y0, _x1, y1 = _box(sp)
        # the slash weighted like the figures (its ink grown by the numerator's offset) and, so
        # grown, reaching from the baseline to the superiors' top
        grow = n[1]
        k = (top - 2.0 * grow) / (y1 - y0)
        bar = _from_path(_offset(_moved(sp, -x0 * k, -y0 * k + grow, k), grow))
        if not bar:
            continue
        (npolys, _, (nl, _nr)), (dpolys, _, (_dl, dr)) = n, d
        nw, nh = _box(npolys)[2:]
        dw, dh = _box(dpolys)[2:]
        gap = FRACTION_GAP * cap
        upper = _slash_edges(bar, top - nh)  # the slash leans: clear of it at the figure's near corner
        lower = _slash_edges(bar, dh)
        if upper is None or lower is None:
            continue
        numerator = _moved(npolys, upper[0] - gap - nw, top - nh)
        denominator = _moved(dpolys, lower[1] + gap, 0.0)
        parts = [*numerator, *bar, *denominator]
        bx0, _, bx1, _ = _box(parts)
        shift = nl - bx0
        out[ch] = GlyphShape(ch, tuple(_moved(parts, shift, 0.0)), bx1 - bx0 + nl + dr)
    return out


def degree(shapes: dict[str, GlyphShape], size: Sequence[float], chars: str, cap: float) -> dict[str, GlyphShape]:
    """``°`` from the ring accent: scaled to the templates' height, its top where theirs is,
    centred on an advance as much wider than its ink as the ring's."""
    got = _source(shapes, DEGREE, RING, chars)
    if got is None:
        return {}
    ring, polys = got
    x0, y0, x1, y1 = _box(polys)
    if y1 <= y0:
        return {}
    height, top = size
    s = height * cap / (y1 - y0)
    small = _moved(polys, -x0 * s, -y1 * s + top * cap, s)
    side = max(0.5 * (ring.advance - (x1 - x0)), 0.05 * cap)
    return {DEGREE: GlyphShape(DEGREE, tuple(_moved(small, side, 0.0)), (x1 - x0) * s + 2 * side)}


def broken_bar(shapes: dict[str, GlyphShape], gap: Sequence[float], chars: str, cap: float) -> dict[str, GlyphShape]:
    """``¦`` from ``|``: the templates' gap cut out of it."""
    import pathops

    got = _source(shapes, BROKEN_BAR, "|", chars)
    if got is None:
        return {}
    bar, polys = got
    x0, y0, x1, y1 = _box(polys)
    g0, g1 = gap[0] * cap, gap[1] * cap
    if not y0 < g0 < g1 < y1:
        return {}
    cut = _path([np.array([(x0 - 1, g0), (x1 + 1, g0), (x1 + 1, g1), (x0 - 1, g1)])])
    pieces = _from_path(pathops.op(_path(polys), cut, pathops.PathOp.DIFFERENCE, fix_winding=True))
    if len(pieces) < 2:
        return {}
    return {BROKEN_BAR: GlyphShape(BROKEN_BAR, tuple(pieces), bar.advance)}


def _crossings(polys: Sequence[np.ndarray], at: float, axis: int) -> list[float]:
    """Where the polygons' edges cross the line ``axis`` = ``at`` (x = at for axis 0), along the other axis."""
    other = 1 - axis
    out = []
    for p in polys:
        q = np.roll(p, -1, axis=0)
        hit = (p[:, axis] - at) * (q[:, axis] - at) <= 0
        for a, b in zip(p[hit], q[hit], strict=True):
            if a[axis] != b[axis]:
                out.append(a[other] + (at - a[axis]) * (b[other] - a[other]) / (b[axis] - a[axis]))
    return sorted(out)


def _rotated(polys: Sequence[np.ndarray], centre, degrees: float) -> list[np.ndarray]:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    m = np.array([[c, s], [-s, c]])
    return [(np.asarray(p) - centre) @ m + centre for p in polys]


class _Plus:
    """The font's ``+`` in pieces: its polygons, box, centre, its bar's band and polygons, its
    bar's thickness and its stem's width."""

    def __init__(self, plus: GlyphShape):
        import pathops

        self.polys = _polygons(plus)
        x0, y0, x1, y1 = self.box = _box(self.polys)
        self.centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
        arm = _crossings(self.polys, x0 + 0.05 * (x1 - x0), 0)  # across the left arm
        stem = _crossings(self.polys, y1 - 0.05 * (y1 - y0), 1)  # across the top arm
        if len(arm) != 2 or len(stem) != 2:
            raise ValueError("not a plus of two strokes")
        self.band, self.stem = (arm[0], arm[1]), stem[1] - stem[0]
        self.thick = arm[1] - arm[0]
        if not (self.thick < 0.5 * (y1 - y0) and self.stem < 0.5 * (x1 - x0)):
            raise ValueError("not a plus of two strokes")  # a box or a ring: its arms as wide as it
        band = _path([np.array([(x0 - 1, arm[0]), (x1 + 1, arm[0]), (x1 + 1, arm[1]), (x0 - 1, arm[1])])])
        self.bar = _from_path(pathops.op(_path(self.polys), band, pathops.PathOp.INTERSECTION, fix_winding=True))

    def scaled(self, polys, height: float, cap: float, thick: float) -> list[np.ndarray]:
        """``polys`` scaled about their centre to an ink ``height`` with strokes ``thick`` thick
        as before (grown back by what the scale took off), centred where they were. The growth
        adds to the height — 2d on a level stroke end, more on a slanted one — so the scale is
        corrected by the height it gave, three times."""
        x0, y0, x1, y1 = _box(polys)
        c = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
        k, out = height / (y1 - y0), []
        for _ in range(3):
            d = 0.5 * thick * (1.0 - k)
            out = _from_path(_offset([(np.asarray(p) - c) * k + c for p in polys], d))
            if not out:
                return []
            got = _box(out)
            k *= height / (got[3] - got[1])
        return out


def math_signs(shapes: dict[str, GlyphShape], facts, weights, chars: str, cap: float) -> dict[str, GlyphShape]:
    """``÷ ± × ¬`` of ``chars`` from the font's ``+`` and ``.`` (see the module), on the plus's
    advance (:func:`~.typesetting.math_widths` centres them with the other signs)."""
    plus = shapes.get("+")
    want = [c for c in (DIVIDE, PLUS_MINUS, TIMES, NOT) if c in chars and c not in shapes]
    if not want or plus is None or plus.components:
        return {}
    try:
        p = _Plus(plus)
    except ValueError:  # a plus the pieces cannot be found in
        return {}
    if not p.bar:
        return {}
    out = {}
    cx, cy = p.centre
    adv = plus.advance
    if DIVIDE in want and (dot := shapes.get(".")) is not None and not dot.components:
        size, gap = blend_divide(facts, weights)
        dp = _polygons(dot)
        if dp:
            x0, y0, x1, y1 = _box(dp)
            k = size * cap / (y1 - y0)
            mid = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
            up = [(q - mid) * k + (cx, cy + gap * cap) for q in dp]
            down = [(q - mid) * k + (cx, cy - gap * cap) for q in dp]
            out[DIVIDE] = GlyphShape(DIVIDE, (*p.bar, *up, *down), adv)
    if PLUS_MINUS in want:
        height, top, bar_y = blend_plus_minus(facts, weights)
        small = p.scaled(p.polys, height * cap, cap, p.thick)
        if small:
            sx0, _, sx1, sy1 = _box(small)
            small = _moved(small, 0.0, top * cap - sy1)
            bx0, _, bx1, _ = _box(p.bar)
            k = (sx1 - sx0) / (bx1 - bx0)  # the bar as wide as the small plus, as thick as the plus's
            bar = [np.column_stack([(q[:, 0] - cx) * k + cx, q[:, 1] - cy + bar_y * cap]) for q in p.bar]
            out[PLUS_MINUS] = GlyphShape(PLUS_MINUS, (*small, *bar), adv)
    if TIMES in want:
        height, centre = blend_times(facts, weights)
        turned = p.scaled(_rotated(p.polys, p.centre, 45.0), height * cap, cap, p.thick)
        if turned:
            out[TIMES] = GlyphShape(TIMES, tuple(_moved(turned, 0.0, centre * cap - cy)), adv)
    if NOT in want:
        width, height, top = blend_not(facts, weights)
        x0 = cx - 0.5 * width * cap
        x1, y1 = x0 + width * cap, top * cap
        t = p.thick
        outline = np.array(
            [
                (x0, y1 - t),
                (x0, y1),
                (x1, y1),
                (x1, y1 - height * cap),
                (x1 - p.stem, y1 - height * cap),
                (x1 - p.stem, y1 - t),
            ]
        )
        if width * cap > 2 * p.stem and height * cap > 1.5 * t:
            out[NOT] = GlyphShape(NOT, (outline,), adv)
    return out


def blend_ordinal(facts, weights, ch: str) -> tuple[float, ...]:
    """``ª``'s or ``º``'s measures (:data:`DEFAULT_ORDINAL`), blended over the weighted templates;
    a lowest contour flat and wide (under a fifth of the height, over half the width) is a bar."""
    rows, bars = [], []
    for w, boxes in _outline_boxes(facts, weights, ch):
        b = sorted(boxes, key=lambda x: x[1])
        x0, x1 = min(x[0] for x in b), max(x[2] for x in b)
        y0, y1 = b[0][1], max(x[3] for x in b)
        low = b[0]
        bar = len(b) > 1 and low[3] - low[1] < 0.2 * (y1 - y0) and low[2] - low[0] > 0.5 * (x1 - x0)
        rest = b[1:] if bar else b
        ly0, ly1 = min(x[1] for x in rest), max(x[3] for x in rest)
        rows.append((w, (ly1 - ly0, ly1, 0.0, float(bar))))
        if bar:
            bars.append((w, (low[3] - low[1], ly0 - low[3])))
    advs = []
    for w, f in _weighted(facts, weights):
        got = (f.get("outlines") or {}).get(ch)
        if got:
            advs.append((w, (float(got[0]),)))
    h, top, _, share = _mean([(w, r) for w, r in rows], (*DEFAULT_ORDINAL[:2], 0.0, DEFAULT_ORDINAL[3]))
    (adv,) = _mean(advs, DEFAULT_ORDINAL[2:3])
    t, gap = _mean(bars, DEFAULT_ORDINAL[4:])
    return h, top, adv, share, t, gap


def blend_micro(facts, weights) -> tuple[float, ...]:
    """The bottom of ``µ``'s descender (cap heights), as the weighted templates draw it."""
    rows = [(w, (min(b[1] for b in boxes),)) for w, boxes in _outline_boxes(facts, weights, MICRO)]
    return _mean([r for r in rows if r[1][0] < -0.05], DEFAULT_MICRO)


def micro(shapes: dict[str, GlyphShape], facts, weights, chars: str, cap: float) -> dict[str, GlyphShape]:
    """``µ`` of ``chars``: the font's ``u`` with its left stem carried down to the templates'
    descender, as wide as the stem is at the ``u``'s middle."""
    import pathops

    got = _source(shapes, MICRO, "u", chars)
    if got is None:
        return {}
    u, polys = got
    x0, y0, x1, y1 = _box(polys)
    xs = _crossings(polys, 0.5 * (y0 + y1), 1)
    if len(xs) < 4:  # not two stems across the middle
        return {}
    (bottom,) = blend_micro(facts, weights)
    stem = np.array([(xs[0], bottom * cap), (xs[1], bottom * cap), (xs[1], 0.5 * (y0 + y1)), (xs[0], 0.5 * (y0 + y1))])
    joined = _from_path(pathops.op(_path(polys), _path([stem]), pathops.PathOp.UNION, fix_winding=True))
    return {MICRO: GlyphShape(MICRO, tuple(joined), u.advance)} if joined else {}


def _yen_bars(polys: Sequence[np.ndarray]) -> list[tuple[float, float, float]]:
    """The bars across a ``¥``'s stem (cap units), bottom up: scanned in rows up to 0.6 of its
    height, a row of one run of ink at least 1.8 times as wide as the stem (the narrowest such
    run) is a bar's; consecutive ones are one bar, (bottom, top, width) — where plain stem rows
    lie on both sides of it (a foot serif has none below, the fork of the arms none above)."""
    x0, y0, x1, y1 = _box(polys)
    rows = np.linspace(y0, y0 + 0.6 * (y1 - y0), 121)[1:-1]
    runs = []
    for y in rows:
        xs = _crossings(polys, float(y), 1)
        runs.append(xs[1] - xs[0] if len(xs) == 2 else None)
    single = [r for r in runs if r is not None]
    if not single:
        return []
    stem = min(single)
    kind = ["bar" if r is not None and r > 1.8 * stem else "stem" if r is not None else "other" for r in runs]
    bars, k = [], 0
    while k < len(rows):
        if kind[k] != "bar":
            k += 1
            continue
        j = k
        while j + 1 < len(rows) and kind[j + 1] == "bar":
            j += 1
        if k > 0 and j + 1 < len(rows) and kind[k - 1] == kind[j + 1] == "stem" and j > k:
            bars.append((float(rows[k]), float(rows[j]), float(np.median([runs[i] for i in range(k, j + 1)]))))
        k = j + 1
    return bars


def blend_yen(facts, weights) -> tuple[tuple[float, float, float], ...]:
    """``¥``'s bars as most of the weighted templates draw them (one or two), each averaged."""
    by_count: dict[int, list] = {}
    for w, bars in _lent(facts, weights, YEN, _yen_bars):
        if 1 <= len(bars) <= 2:
            by_count.setdefault(len(bars), []).append((w, np.asarray(bars).ravel()))
    if not by_count:
        return DEFAULT_YEN
    count = max(by_count, key=lambda n: sum(w for w, _ in by_count[n]))
    flat = _mean(by_count[count], np.ravel(DEFAULT_YEN[:count]))
    return tuple(tuple(flat[3 * i : 3 * i + 3]) for i in range(count))


def yen(shapes: dict[str, GlyphShape], facts, weights, chars: str, cap: float) -> dict[str, GlyphShape]:
    """``¥`` of ``chars``: the font's ``Y`` with the templates' bars across its stem, centred on it."""
    import pathops

    got = _source(shapes, YEN, "Y", chars)
    if got is None:
        return {}
    y, polys = got
    x0, y0, x1, y1 = _box(polys)
    xs = _crossings(polys, y0 + 0.1 * (y1 - y0), 1)
    if len(xs) != 2:  # not one stem at its foot
        return {}
    mid = 0.5 * (xs[0] + xs[1])
    bars = [
        np.array(
            [
                (mid - 0.5 * w * cap, b * cap),
                (mid + 0.5 * w * cap, b * cap),
                (mid + 0.5 * w * cap, t * cap),
                (mid - 0.5 * w * cap, t * cap),
            ]
        )
        for b, t, w in blend_yen(facts, weights)
        if t > b and w > 0
    ]
    joined = _from_path(pathops.op(_path(polys), _path(bars), pathops.PathOp.UNION, fix_winding=True))
    return {YEN: GlyphShape(YEN, tuple(joined), y.advance)} if joined else {}


def _euro_bars(polys: Sequence[np.ndarray]) -> list[tuple[float, float, float, float]]:
    """The bars of a ``€`` (cap units), bottom up, as (bottom, top, reach, span): scanned in rows, a
    row whose ink starts at least 0.03 cap left of where the bowl alone would (the running median
    of the rows' leftmost ink) is a bar's; consecutive ones are one bar, its reach how far left
    of the bowl it starts, its span how far right of the bowl's left side its ink (the bar and
    the stroke it crosses, one run) ends."""
    x0, y0, x1, y1 = _box(polys)
    rows = np.linspace(y0, y1, 161)[1:-1]
    cross = [_crossings(polys, float(y), 1) for y in rows]
    left = np.array([xs[0] if xs else np.nan for xs in cross])
    ends = np.array([xs[1] if len(xs) >= 2 else np.nan for xs in cross])
    ok = np.isfinite(left)
    if ok.sum() < 10:
        return []
    # the bowl's left side without the bars: the running median of the leftmost ink over a
    # window of rows more than twice a bar's thickness (a bar is a short plateau in it)
    from scipy.ndimage import median_filter

    filled = np.where(ok, left, np.nanmax(left))
    bowl = median_filter(filled, size=41, mode="nearest")
    bar = ok & (left < bowl - 0.03)
    out, k = [], 0
    while k < len(rows):
        if not bar[k]:
            k += 1
            continue
        j = k
        while j + 1 < len(rows) and bar[j + 1]:
            j += 1
        if j > k:
            reach = float(np.median(bowl[k : j + 1] - left[k : j + 1]))
            span = float(np.nanmedian(ends[k : j + 1] - bowl[k : j + 1]))
            out.append((float(rows[k]), float(rows[j]), reach, span))
        k = j + 1
    return out


def blend_euro(facts, weights) -> tuple[tuple[float, ...], ...]:
    """``€``'s two bars as the weighted templates draw them (those whose two are found)."""
    rows = [(w, np.ravel(bars)) for w, bars in _lent(facts, weights, EURO, _euro_bars) if len(bars) == 2]
    flat = _mean(rows, np.ravel(DEFAULT_EURO))
    return tuple(tuple(flat[4 * i : 4 * i + 4]) for i in range(2))


def euro(shapes: dict[str, GlyphShape], facts, weights, chars: str, cap: float) -> dict[str, GlyphShape]:
    """``€`` of ``chars``: the font's ``C`` with two bars reaching left of its bowl and right into
    its counter as far as the templates' do, as thick as theirs; the advance grows by the reach."""
    import pathops

    got = _source(shapes, EURO, "C", chars)
    if got is None:
        return {}
    c, polys = got
    x0, y0, x1, y1 = _box(polys)
    bars = []
    for b, t, reach, span in blend_euro(facts, weights):
        xs = _crossings(polys, 0.5 * (b + t) * cap, 1)
        if len(xs) < 2 or t <= b:
            return {}
        a, z = xs[0] - reach * cap, max(xs[0] + span * cap, xs[1])  # at least into the stroke
        bars.append(np.array([(a, b * cap), (z, b * cap), (z, t * cap), (a, t * cap)]))
    joined = _from_path(pathops.op(_path(polys), _path(bars), pathops.PathOp.UNION, fix_winding=True))
    if not joined:
        return {}
    shift = max(x0 - _box(joined)[0], 0.0)  # the bars reach past the C's side bearing: moved right
    return {EURO: GlyphShape(EURO, tuple(_moved(joined, shift, 0.0)), c.advance + shift)}


def registered(shapes: dict[str, GlyphShape], sup: Sequence[float], chars: str, cap: float) -> dict[str, GlyphShape]:
    """``®`` of ``chars``: the ring of the font's ``©`` (its outermost contour and the one just
    inside it) round the font's ``R``, scaled into the box of the ``©``'s ``C`` and centred where
    it is, as much heavier than a plain scaling as the superior figures are."""
    got = _source(shapes, REGISTERED, COPYRIGHT, chars)
    r = shapes.get("R")
    if got is None or r is None or r.components:
        return {}
    c, polys = got
    areas = [abs(signed_area(p)) for p in polys]
    order = np.argsort(areas)[::-1]
    if len(polys) < 3:
        return {}
    ring = [polys[order[0]], polys[order[1]]]
    inner = [polys[k] for k in order[2:]]
    ix0, iy0, ix1, iy1 = _box(inner)
    rp = _polygons(r)
    if not rp:
        return {}
    rx0, ry0, rx1, ry1 = _box(rp)
    s = min((iy1 - iy0) / (ry1 - ry0), (ix1 - ix0) / (rx1 - rx0))  # in the C's box, both ways
    s_fig, _, ink_fig, _ = sup
    power = np.log(ink_fig) / np.log(s_fig) if 0 < s_fig < 1 and 0 < ink_fig < 1 else 1.5
    if not 0 < s < 1:
        return {}
    small = _small_figure(r, (s, 1.0, s**power, 1.0), cap)
    if small is None:
        return {}
    letter, _d, _ = small
    _, _, w, h = _box(letter)
    cx, cy = 0.5 * (ix0 + ix1), 0.5 * (iy0 + iy1)
    placed = _moved(letter, cx - 0.5 * w, cy - 0.5 * h)
    return {REGISTERED: GlyphShape(REGISTERED, (*ring, *placed), c.advance)}


def ordinals(shapes: dict[str, GlyphShape], sup: Sequence[float], facts, weights, chars: str, cap: float):
    """``ª º`` of ``chars``: the font's ``a`` and ``o`` as superiors — at the height and top of the
    templates' ordinals, as much heavier than a plain scaling as the superior figures are (their
    ink share follows the same power of the scale) — underlined where most of the weighted
    templates underline theirs."""
    out = {}
    s_fig, _, ink_fig, _ = sup
    power = np.log(ink_fig) / np.log(s_fig) if 0 < s_fig < 1 and 0 < ink_fig < 1 else 1.5
    for ch, base in ORDINAL_OF.items():
        got = _source(shapes, ch, base, chars)
        if got is None:
            continue
        g, polys = got
        h, top, adv, share, t, gap = blend_ordinal(facts, weights, ch)
        x0, y0, x1, y1 = _box(polys)
        s = h * cap / (y1 - y0)
        if not 0 < s < 1:
            continue
        got = _small_figure(g, (s, top, s**power, adv * cap / g.advance), cap)
        if got is None:
            continue
        small, _d, (left, right) = got
        _, _, w, hh = _box(small)
        contours = _moved(small, left, top * cap - hh)
        if share > 0.5:  # underlined: a bar as wide as the letter, under it
            ly = top * cap - hh - gap * cap
            contours.append(np.array([(left, ly - t * cap), (left + w, ly - t * cap), (left + w, ly), (left, ly)]))
        out[ch] = GlyphShape(ch, tuple(contours), left + w + right)
    return out


def stroked(shapes: dict[str, GlyphShape], facts, weights, chars: str, cap: float) -> dict[str, GlyphShape]:
    """``$ ¢ Ø ø`` of ``chars``: the font's ``S`` (``c O o``) scaled to the letter's height inside
    the templates' sign, its strokes kept as thick, with a stroke through it as wide, as far up and
    down, as far off its centre and leaning as theirs — as wide, that is, against the letter's
    left side as theirs is against their letter's."""
    import pathops

    out = {}
    for ch, base in STROKED.items():
        got = _source(shapes, ch, base, chars)
        if got is None:
            continue
        g, polys = got
        bottom, top, b0, b1, width, offset, slope = blend_stroked(facts, weights, ch)
        x0, y0, x1, y1 = _box(polys)
        if not (top > b1 > b0 > bottom and width > 0 and y1 > y0):
            continue
        across = _crossings(polys, 0.5 * (y0 + y1), 1)
        thick = across[1] - across[0] if len(across) >= 2 else 0.0  # its left stroke, mid-height
        k = (b1 - b0) * cap / (y1 - y0)
        c = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
        body = [(np.asarray(p) - c) * k + c for p in polys]
        body = _from_path(_offset(body, 0.5 * thick * (1.0 - k)))
        if not body:
            continue
        bx0, by0, bx1, by1 = _box(body)
        body = _moved(body, 0.0, b0 * cap - by0)
        mid = 0.5 * (bx0 + bx1) + offset * cap
        width = width * _left_side(body, b0 * cap, b1 * cap) / cap  # the share of its letter's side
        half, level = 0.5 * width * cap, 0.5 * (b0 + b1) * cap
        foot, head = mid + slope * (bottom * cap - level), mid + slope * (top * cap - level)
        bar = np.array(
            [
                (foot - half, bottom * cap),
                (foot + half, bottom * cap),
                (head + half, top * cap),
                (head - half, top * cap),
            ]
        )
        joined = _from_path(pathops.op(_path(body), _path([bar]), pathops.PathOp.UNION, fix_winding=True))
        if joined:
            out[ch] = GlyphShape(ch, tuple(joined), g.advance)
    return out


def constructed(shapes: dict[str, GlyphShape], facts: Sequence[dict | None], weights, chars: str, cap: float):
    """Every glyph of this module that ``chars`` asks for and the font can build."""
    sup = blend_superiors(facts, weights)
    small = _small_figures(shapes, sup, cap)
    out = superiors(shapes, sup, chars, cap, small)
    out.update(fractions(shapes, sup, chars, cap, small))
    out.update(ordinals(shapes, sup, facts, weights, chars, cap))
    out.update(degree(shapes, blend_degree(facts, weights), chars, cap))
    out.update(broken_bar(shapes, blend_gap(facts, weights), chars, cap))
    out.update(math_signs(shapes, facts, weights, chars, cap))
    out.update(stroked(shapes, facts, weights, chars, cap))
    out.update(micro(shapes, facts, weights, chars, cap))
    out.update(yen(shapes, facts, weights, chars, cap))
    out.update(euro(shapes, facts, weights, chars, cap))
    out.update(registered(shapes, sup, chars, cap))
    return out
