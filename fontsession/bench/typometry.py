"""Typographic parameters of a font, read off rasters of its glyphs (DESIGN §6, "Fidelity").

Every measure here works on pixels: the glyph's closed polygons (cap-height units, baseline
y = 0) are filled by FreeType with anti-aliasing at :data:`PX` pixels per cap height, and
widths are sums of coverage along a row or a column, so that they have sub-pixel precision.
Nothing reads the engine's skeletons, skins or correspondence: a generated font and a real
one are measured the same way, and a measure cannot agree with the method it judges.

Each parameter is a set of *items* (one number each, e.g. ``stem:H`` is the thickness of
``H``'s left stem); :func:`font_params` returns every item it could read.  The comparison of
two fonts (:func:`errors`) is per parameter: the mean over its items of ``|log(a / b)|``
(slant: the mean absolute difference in degrees).

* ``stem`` — horizontal thickness of the vertical stems of ``H`` (left), ``n`` (left), ``l``,
  the median of the rows in their straight middle.
* ``thin`` — the thin strokes: the crossbar of ``H`` and the top and bottom of ``o`` (vertical
  thickness at the centre column).
* ``contrast`` — ``o`` and ``O``: mean of top and bottom over mean of the two sides.
* ``xheight``, ``ascender``, ``descender`` — the ink top of ``x v z``, of ``b d h k l``, the
  ink bottom of ``p q`` (absolute).
* ``width`` — ink width of ``H n o``.
* ``stem_ends`` — the widest ink across the last 8% of cap height at the foot and the head of
  the stems of ``I l i`` and at the two feet of ``n``, over the stem's own thickness: 1 for a
  plain sans stem, 2–3 for a bracketed serif, more for a slab, a tail swings it.
* ``terminals`` — ``a c f r``: the mean vertical ink in the outermost 12% of columns on the
  side of the stroke end (``a`` left, ``c f r`` right), in the upper part, over the stem.
* ``slant`` — degrees from vertical of the centre line of the stems of ``H I l``.
"""

from __future__ import annotations

import math

import numpy as np

from .common import clean_contours, contour_pen

PX = 160.0  # pixels per cap height
MARGIN = 4  # pixels around the ink
END_BAND = 0.08  # cap units: how far from a stem's end its foot or head is read
TERMINAL_SHARE = 0.12  # of the ink width: the columns a terminal is read in
PARAMETERS = (
    "stem",
    "thin",
    "contrast",
    "xheight",
    "ascender",
    "descender",
    "width",
    "stem_ends",
    "terminals",
    "slant",
)


class GlyphRaster:
    """Anti-aliased coverage of one glyph, with the conversions between rows and cap units."""

    def __init__(self, contours, px: float = PX):
        cs = clean_contours(contours)
        self.px = px
        if not cs:
            self.cov = np.zeros((0, 0))
            return
        pts = np.concatenate(cs)
        x0, y0 = pts.min(axis=0)
        x1, y1 = pts.max(axis=0)
        self.left = math.floor(x0 * px) - MARGIN  # pixel column 0's left edge, in px
        self.top = math.ceil(y1 * px) + MARGIN  # pixel row 0's top edge, in px
        w = math.ceil(x1 * px) + MARGIN - self.left
        h = self.top - (math.floor(y0 * px) - MARGIN)
        arr = contour_pen(cs).array(
            width=w, height=h, transform=(px, 0, 0, px, -self.left, h - self.top), contain=False
        )
        self.cov = np.clip(np.asarray(arr, dtype=np.float64), 0.0, 1.0)

    @property
    def empty(self) -> bool:
        return self.cov.size == 0 or not (self.cov > 0.5).any()

    def row(self, y: float) -> int:
        return int(round(self.top - y * self.px - 0.5))

    def y(self, row: float) -> float:
        return (self.top - row - 0.5) / self.px

    def x(self, col: float) -> float:
        return (self.left + col + 0.5) / self.px

    def ink_rows(self) -> tuple[float, float]:
        """(bottom, top) of the ink in cap units."""
        rows = np.nonzero((self.cov > 0.5).any(axis=1))[0]
        return self.y(rows[-1] + 0.5), self.y(rows[0] - 0.5)

    def ink_cols(self) -> tuple[int, int]:
        cols = np.nonzero((self.cov > 0.5).any(axis=0))[0]
        return int(cols[0]), int(cols[-1])

    def ink_width(self) -> float:
        a, b = self.ink_cols()
        return (b - a + 1) / self.px


def runs(line: np.ndarray) -> list[tuple[int, int, float]]:
    """The inked stretches of one row or column: (first, last, thickness in px), where a
    stretch is a run of coverage > 0 containing at least one pixel at least half covered
    and its thickness is the sum of its coverage."""
    on = line > 1e-3
    out = []
    if not on.any():
        return out
    edges = np.diff(np.concatenate([[0], on.astype(np.int8), [0]]))
    for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1, strict=True):
        seg = line[a : b + 1]
        if seg.max() >= 0.5:
            out.append((int(a), int(b), float(seg.sum())))
    return out


def _rows_between(g: GlyphRaster, y0: float, y1: float, n: int = 9) -> list[int]:
    return sorted({g.row(y) for y in np.linspace(y0, y1, n)})


def stem_runs(g: GlyphRaster, y0: float, y1: float, which: str = "left") -> list[tuple[int, int, float, int]]:
    """The left- (or right-) most stretch of each row between y0 and y1: (first, last, px, row)."""
    out = []
    for r in _rows_between(g, y0, y1):
        if not 0 <= r < g.cov.shape[0]:
            continue
        rs = runs(g.cov[r])
        if rs:
            a, b, t = rs[0] if which == "left" else rs[-1]
            out.append((a, b, t, r))
    return out


def _median(xs) -> float | None:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.median(xs)) if xs else None


def stem_thickness(g: GlyphRaster, y0: float, y1: float, which: str = "left") -> float | None:
    """Median horizontal thickness (cap units) of a stem over the rows from y0 to y1."""
    got = stem_runs(g, y0, y1, which)
    return _median([t for _, _, t, _ in got]) / g.px if got else None


def stem_angle(g: GlyphRaster, y0: float, y1: float, which: str = "left") -> float | None:
    """Degrees from vertical of a stem's centre line (positive: leaning right)."""
    got = stem_runs(g, y0, y1, which)
    if len(got) < 3:
        return None
    ys = np.array([g.y(r) for *_, r in got])
    # the coverage-weighted centre of each stretch: sub-pixel, so that an outline off the
    # pixel grid does not read as a slant of a pixel over the span (about a degree)
    xs = []
    for a, b, _, r in got:
        w = g.cov[r, a : b + 1]
        xs.append(g.x(float((w * np.arange(a, b + 1)).sum() / w.sum())))
    xs = np.array(xs)
    slope = np.polyfit(ys, xs, 1)[0]
    return math.degrees(math.atan(slope))


def end_spread(g: GlyphRaster, y_mid: float, end: str, which: str = "left") -> float | None:
    """The widest stretch within :data:`END_BAND` of a stem's end (its foot or head), in cap units.

    The stem is followed from ``y_mid`` towards ``end`` ("foot" or "head") row by row, as the
    stretch that overlaps the last one, until no stretch does: that row is the end."""
    r = g.row(y_mid)
    if not 0 <= r < g.cov.shape[0]:
        return None
    rs = runs(g.cov[r])
    if not rs:
        return None
    cur = rs[0] if which == "left" else rs[-1]
    step = 1 if end == "foot" else -1
    seen = [cur]
    while 0 <= r + step < g.cov.shape[0]:
        nxt = [s for s in runs(g.cov[r + step]) if s[0] <= cur[1] + 1 and s[1] >= cur[0] - 1]
        if not nxt:
            break
        # where the stroke forks (a bracket into a serif, a bowl), keep the widest overlap
        cur = max(nxt, key=lambda s: s[2])
        r += step
        seen.append(cur)
    band = int(round(END_BAND * g.px))
    tail = seen[-band:] if band > 0 else seen[-1:]
    return max(s[1] - s[0] + 1 for s in tail) / g.px


def terminal_ink(g: GlyphRaster, side: str, above: float) -> float | None:
    """Mean vertical ink (cap units) of the outermost columns on ``side``, above height ``above``."""
    a, b = g.ink_cols()
    k = max(2, int(round(TERMINAL_SHARE * (b - a + 1))))
    cols = range(b - k + 1, b + 1) if side == "right" else range(a, a + k)
    rmax = g.row(above)
    if rmax <= 0:
        return None
    block = g.cov[:rmax, list(cols)]
    return float(block.sum() / len(cols)) / g.px


def _o_contrast(g: GlyphRaster) -> tuple[float | None, float | None, float | None]:
    """(top, bottom, contrast) of a round letter: vertical thickness at the centre column,
    and their mean over the mean horizontal thickness of the two sides at mid-height."""
    bot, top = g.ink_rows()
    a, b = g.ink_cols()
    col = runs(g.cov[:, (a + b) // 2])
    row = runs(g.cov[g.row((bot + top) / 2.0)]) if 0 <= g.row((bot + top) / 2.0) < g.cov.shape[0] else []
    if len(col) < 2 or len(row) < 2:
        return None, None, None
    t, btm = col[0][2] / g.px, col[-1][2] / g.px
    sides = (row[0][2] + row[-1][2]) / 2.0 / g.px
    return t, btm, ((t + btm) / 2.0) / sides if sides > 0 else None


def font_params(glyphs: dict[str, object], px: float = PX) -> dict[str, dict[str, float]]:
    """{parameter: {item: value}} of a font given as {char: contours in cap units}."""
    ras = {}
    for ch, cs in glyphs.items():
        g = GlyphRaster(cs, px)
        if not g.empty:
            ras[ch] = g
    out: dict[str, dict[str, float]] = {p: {} for p in PARAMETERS}

    def put(param, item, value):
        if value is not None and math.isfinite(value) and value > 0 or (param == "slant" and value is not None):
            out[param][item] = float(value)

    xh = None
    for ch in "xvz":
        if ch in ras:
            put("xheight", ch, ras[ch].ink_rows()[1])
    if out["xheight"]:
        xh = float(np.median(list(out["xheight"].values())))
    for ch in "bdhkl":
        if ch in ras:
            put("ascender", ch, ras[ch].ink_rows()[1])
    for ch in "pq":
        if ch in ras:
            put("descender", ch, -ras[ch].ink_rows()[0])
    for ch in "Hno":
        if ch in ras:
            put("width", ch, ras[ch].ink_width())
    # stems: the straight middles
    spans = {}
    if "H" in ras:
        spans["H"] = (0.2, 0.38)
    if "I" in ras:
        spans["I"] = (0.3, 0.7)
    if "l" in ras:
        top = ras["l"].ink_rows()[1]
        spans["l"] = (0.3 * top, 0.6 * top)
    if xh:
        for ch in "ni":
            if ch in ras:
                spans[ch] = (0.2 * xh, 0.5 * xh)
    stems = {}
    for ch in "Hnl":
        if ch in spans:
            t = stem_thickness(ras[ch], *spans[ch])
            put("stem", ch, t)
            stems[ch] = t
    for ch in "HIl":
        if ch in spans:
            put("slant", ch, stem_angle(ras[ch], *spans[ch]))
    # stem ends, over the stem's own thickness
    for ch in "Ili":
        if ch in spans:
            g = ras[ch]
            t = stem_thickness(g, *spans[ch])
            mid = sum(spans[ch]) / 2.0
            for end in ("foot", "head"):
                w = end_spread(g, mid, end)
                if t and w:
                    put("stem_ends", f"{ch}.{end}", w / t)
    if "n" in spans:
        g = ras["n"]
        mid = sum(spans["n"]) / 2.0
        for which in ("left", "right"):
            t = stem_thickness(g, *spans["n"], which=which)
            w = end_spread(g, mid, "foot", which=which)
            if t and w:
                put("stem_ends", f"n.foot.{which}", w / t)
    # thin strokes and contrast
    if "H" in ras:
        g = ras["H"]
        a, b = g.ink_cols()
        col = [s for s in runs(g.cov[:, (a + b) // 2]) if 0.2 < g.y((s[0] + s[1]) / 2.0) < 0.8]
        if col:
            put("thin", "H.bar", col[0][2] / g.px)
    for ch in "oO":
        if ch in ras:
            t, btm, c = _o_contrast(ras[ch])
            if ch == "o":
                put("thin", "o.top", t)
                put("thin", "o.bottom", btm)
            put("contrast", ch, c)
    # terminals, over the lowercase stem
    stem_lc = stems.get("n") or stems.get("l")
    if stem_lc and xh:
        for ch, side, above in (
            ("a", "left", 0.55 * xh),
            ("c", "right", 0.5 * xh),
            ("r", "right", 0.5 * xh),
            ("f", "right", xh),
        ):
            if ch in ras:
                v = terminal_ink(ras[ch], side, above)
                if v:
                    put("terminals", ch, v / stem_lc)
    return out


def errors(got: dict[str, dict[str, float]], truth: dict[str, dict[str, float]]) -> dict[str, float | None]:
    """{parameter: mean over the items both have of |log(got / truth)| (slant: |degrees|)}."""
    out: dict[str, float | None] = {}
    for p in PARAMETERS:
        items = [k for k in truth.get(p, {}) if k in got.get(p, {})]
        if not items:
            out[p] = None
        elif p == "slant":
            out[p] = float(np.mean([abs(got[p][k] - truth[p][k]) for k in items]))
        else:
            out[p] = float(np.mean([abs(math.log(got[p][k] / truth[p][k])) for k in items]))
    return out
