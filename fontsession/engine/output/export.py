"""Generated glyphs as real font files: OTF, TTF and UFO (DESIGN.md §2.6, §7).

The synthesizer hands over every glyph as dense closed polygons in font units
(:class:`GlyphShape`); a :class:`FontSpec` adds names and vertical metrics.
:func:`write_font` writes the font, choosing the format by extension:

``.otf``
    CFF outlines, cubic, outer contours counter-clockwise;
``.ttf``
    ``glyf`` outlines, quadratic (fontTools' cu2qu, ``max_err`` 1 unit),
    outer contours clockwise as TrueType expects;
``.ufo``
    a ufoLib2 source directory, cubic, counter-clockwise.

:func:`build_outlines` is the geometry shared by all three:

1. **Orientation by nesting.**  Input contours may come in any orientation.
   A contour lying inside an odd number of others is a hole and is made
   clockwise, every other counter-clockwise; "inside" means at least 75 % of
   up to 16 sample points lie inside (even–odd), so overlapping outer shapes
   (an ``X`` of two bars) stay outer shapes and are united.
2. **Curves.**  Each contour is fitted with :func:`curves.fit_contour` at
   ``spec.tolerance``, keeping the given corners.
3. **Overlaps.**  skia-pathops ``simplify(fix_winding=True)`` removes
   overlaps and slight self-intersections under the nonzero rule and leaves
   outer contours counter-clockwise, as fontmake does.
4. **Integers.**  Coordinates are rounded; segments that collapse and
   contours of less than 1 unit² are dropped — and, in fitted glyphs, the
   specks and pinholes a blend leaves where a skin crosses itself (less than
   :data:`SPECK` cap heights squared; no design has a counter that small).

The glyph set is ``.notdef`` (a box with a counter, half an em wide),
``space`` and one glyph per character, named by the Adobe Glyph List
(``uniXXXX`` / ``uXXXXX`` outside it).  The space is 0.4 × the mean advance
of the given glyphs, bounded to 0.15–0.4 em (a quarter em without glyphs):
a condensed style gets a narrower space, as it should, and one odd glyph
cannot make it absurd.  A ``" "`` among the glyphs replaces it.

Vertical metrics: one ascender and descender everywhere (``hhea``,
``sTypo*``, ``usWin*``, as FontBakery asks): the spec's, widened to every
glyph's bounds so that nothing clips on Windows; the typo and hhea line gap
make the line 1.2 em where the glyphs allow, and ``USE_TYPO_METRICS`` is
set, so every platform spaces lines alike.

Binary fonts are built with ``fontTools.fontBuilder.FontBuilder`` in its
documented call order; both flavours pass OTS.  The module imports neither
the store nor the TUI.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pathops
from fontTools.agl import UV2AGL
from fontTools.misc.roundTools import otRound
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.basePen import BasePen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen

from fontsession.engine.output.curves import draw_contours, fit_contour
from fontsession.errors import FontsessionError, GlyphError

__all__ = ["GlyphShape", "FontSpec", "build_outlines", "write_font", "write_fonts", "glyph_name", "FORMATS"]

#: Extensions :func:`write_font` understands.
FORMATS = (".otf", ".ttf", ".ufo")

#: Maximum distance (font units) between a cubic and its TrueType quadratics.
CU2QU_MAX_ERR = 1.0

#: Registered-vendor placeholder for fonts of no registered vendor.
VENDOR_ID = "NONE"

#: Contours below this absolute area (font units²) after rounding are dropped.
MIN_CONTOUR_AREA = 1.0

#: Fitted contours below (SPECK × cap height)² are dropped: blending specks.
SPECK = 0.015

_WEIGHTS = {
    "thin": 100,
    "hairline": 100,
    "extralight": 200,
    "ultralight": 200,
    "light": 300,
    "regular": 400,
    "book": 400,
    "normal": 400,
    "medium": 500,
    "semibold": 600,
    "demibold": 600,
    "bold": 700,
    "extrabold": 800,
    "ultrabold": 800,
    "black": 900,
    "heavy": 900,
}


@dataclass(frozen=True)
class GlyphShape:
    """One generated glyph."""

    #: The character, a single code point.
    char: str
    #: Closed polygons in font units, y up, without repeated closing points;
    #: any orientation, may overlap or self-intersect slightly.
    contours: tuple[np.ndarray, ...]
    #: Advance width in font units.
    advance: float
    #: Optional bool mask per contour: points that must stay sharp corners.
    corners: tuple[np.ndarray, ...] | None = None
    #: Optional outline to use as it is instead of fitting ``contours``:
    #: pen calls (RecordingPen value) in font units — an example character,
    #: which the font keeps exactly as the user gave it.
    outline: tuple | None = None
    #: Optional components instead of an outline: ``(char, dx, dy)`` per
    #: component, each an other glyph of the spec shifted by (dx, dy) font
    #: units — an accented letter as its base letter and its mark.  TTF and
    #: UFO keep them as components; CFF, which has none, draws them out.
    components: tuple[tuple[str, float, float], ...] | None = None


@dataclass(frozen=True)
class FontSpec:
    """Everything :func:`write_font` needs."""

    #: Family name, e.g. ``"Fontsession Sans"``.
    family: str
    #: Style name; ``Regular``, ``Bold``, ``Italic`` and ``Bold Italic`` are
    #: style-linked, any other goes to the typographic (16/17) names.
    style: str = "Regular"
    units_per_em: int = 1000
    ascender: int = 800
    descender: int = -200
    cap_height: int = 700
    x_height: int = 500
    #: The glyphs, one per character.
    glyphs: tuple[GlyphShape, ...] = ()
    #: Font revision, ``"major.minor"`` (head.fontRevision, name ID 5).
    version: str = "1.000"
    #: Curve fitting tolerance in font units.
    tolerance: float = 1.0
    #: The session revision the font was exported from, if any: named in
    #: the version string (name ID 5) and the unique identifier (name ID 3).
    revision: int | None = None
    #: OS/2 usWeightClass (1–1000); None: from the style name.
    weight_class: int | None = None
    #: OS/2 usWidthClass (1–9).
    width_class: int = 5
    #: post.italicAngle in degrees, counter-clockwise (an italic leans right:
    #: negative); also sets the hhea caret slope.
    italic_angle: float = 0.0
    #: Kerning pairs ``(left char, right char, value in font units)``,
    #: written as a GPOS ``kern`` feature (class kerning where rows agree).
    kerning: tuple[tuple[str, str, float], ...] = ()


# --------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------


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
        raise GlyphError(
            f"{len(masks)} corner masks for {len(shape.contours)} contours", where=repr(shape.char)
        )
    polys, corner_masks, areas = [], [], []
    for k, contour in enumerate(shape.contours):
        p = np.asarray(contour, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
            raise GlyphError(
                f"contour {k} is not a finite (N, 2) array of points", where=repr(shape.char)
            )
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
    for p, m, a, d in zip(polys, corner_masks, areas, _nesting_depths(polys, areas)):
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
        xs, ys = zip(self._cur, c1, c2, p)
        if (c1 == self._cur and c2 == p) or (max(xs) - min(xs) <= 1 and max(ys) - min(ys) <= 1):
            self._lineTo(p)   # a straight or a one-unit curve: a line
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
                del body[i:i + 2]
                changed = True
                break
            prev = a[1][-1]
    return body


def _tidy(commands: list, min_area: float = MIN_CONTOUR_AREA) -> list:
    """Rounded, cubic-only contours without degenerate segments."""
    pen = _TidyPen()
    pen.min_area = max(MIN_CONTOUR_AREA, min_area)
    draw_contours(commands, pen)
    pen._flush()  # a last contour the recording left unclosed
    return pen.value


def _outline(shape: GlyphShape, tolerance: float, speck: float = 0.0) -> list:
    path = pathops.Path()
    pen = path.getPen()
    if shape.outline is not None:
        draw_contours(list(shape.outline), pen)
    else:
        for poly, mask in _oriented(shape):
            draw_contours(fit_contour(poly, mask, tolerance), pen)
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
    simple = {g.char: _outline(g, float(spec.tolerance), speck)
              for g in spec.glyphs if g.components is None}
    out = dict(simple)
    for g in spec.glyphs:
        if g.components is not None:
            rec: list = []
            for char, dx, dy in _components(g, simple):
                draw_contours(simple[char], TransformPen(_Recorder(rec), (1, 0, 0, 1, dx, dy)))
            out[g.char] = rec
    return out


class _Recorder(RecordingPen):
    """A RecordingPen appending to a given list."""

    def __init__(self, value: list):
        super().__init__()
        self.value = value


def _components(shape: GlyphShape, simple) -> list[tuple[str, int, int]]:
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
            raise GlyphError(f"component {char!r} is not a simple glyph of the font",
                             where=repr(shape.char))
        if not (math.isfinite(dx) and math.isfinite(dy)):
            raise GlyphError("component offsets must be finite", where=repr(shape.char))
        comps.append((char, otRound(dx), otRound(dy)))
    return comps


# --------------------------------------------------------------------------
# the font
# --------------------------------------------------------------------------


def glyph_name(char: str) -> str:
    """AGL name of ``char`` (``uniXXXX`` / ``uXXXXX`` where it has none)."""
    cp = ord(char)
    return UV2AGL.get(cp) or (f"uni{cp:04X}" if cp <= 0xFFFF else f"u{cp:05X}")


def _ps_part(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._]", "", text)


def _revision(version: str) -> float:
    m = re.fullmatch(r"\s*(?:[Vv]ersion\s+)?(\d+)(?:\.(\d{1,3}))?\s*", str(version))
    if not m:
        raise FontsessionError(f"version {version!r} is not like '1.000'")
    major, minor = int(m.group(1)), m.group(2) or "0"
    if major > 32767:
        raise FontsessionError(f"version {version!r}: major version above 32767")
    return round(major + int(minor.ljust(3, "0")) / 1000.0, 3)


@dataclass
class _Names:
    family: str
    style: str
    ribbi: bool
    full: str
    ps: str
    unique: str
    version: str  # "Version 1.000"
    revision: float
    weight: int
    bold: bool
    italic: bool

    @classmethod
    def of(cls, spec: FontSpec) -> "_Names":
        family = " ".join(str(spec.family).split())
        if spec.revision is not None and (not isinstance(spec.revision, int) or spec.revision < 0):
            raise FontsessionError(f"revision {spec.revision!r} is not a revision number")
        style = " ".join(str(spec.style).split()) or "Regular"
        if not family:
            raise FontsessionError("the family name is empty")
        key = style.lower().replace(" ", "").replace("-", "")
        italic = "italic" in key or "oblique" in key
        rest = key.replace("italic", "").replace("oblique", "")
        weight = _WEIGHTS.get(rest, 400) if rest else 400
        if spec.weight_class is not None:
            if not 1 <= int(spec.weight_class) <= 1000:
                raise FontsessionError(f"weight class {spec.weight_class!r} is not in 1–1000")
            weight = int(spec.weight_class)
        bold = rest == "bold"
        ribbi = style in ("Regular", "Bold", "Italic", "Bold Italic")
        revision = _revision(spec.version)
        ps = (_ps_part(family) or "Untitled") + "-" + (_ps_part(style) or "Regular")
        ps = ps[:63]
        session = "" if spec.revision is None else f"; fontsession revision {spec.revision}"
        return cls(
            family=family,
            style=style,
            ribbi=ribbi,
            full=f"{family} {style}",
            ps=ps,
            unique=f"{revision:.3f};{VENDOR_ID};{ps}" + ("" if spec.revision is None else f";r{spec.revision}"),
            version=f"Version {revision:.3f}{session}",
            revision=revision,
            weight=weight,
            bold=bold,
            italic=italic,
        )

    def name_strings(self) -> dict:
        strings = {
            "familyName": self.family,
            "styleName": self.style,
            "uniqueFontIdentifier": self.unique,
            "fullName": self.full,
            "version": self.version,
            "psName": self.ps,
        }
        if not self.ribbi:
            strings["familyName"] = f"{self.family} {self.style}"
            strings["styleName"] = "Italic" if self.italic else "Regular"
            strings["typographicFamily"] = self.family
            strings["typographicSubfamily"] = self.style
        return strings


@dataclass
class _Built:
    """The font, format-neutral: what every writer needs."""

    names: _Names
    order: list[str]
    cmap: dict[int, str]
    outlines: dict[str, list]  # glyph name -> pen calls, outer CCW
    advances: dict[str, int]
    bounds: dict[str, tuple | None]
    metrics: dict[str, int]
    components: dict[str, list[tuple[str, int, int]]]  # glyph name -> (glyph name, dx, dy)
    kerning: dict[tuple[str, str], int]                # (left, right) glyph names -> value


def fixed_pitch(spec: FontSpec) -> int | None:
    """The one advance every glyph of ``spec`` with a width has (a monospaced
    font: its space, ``.notdef`` and metadata follow), else None."""
    widths = {otRound(float(g.advance)) for g in spec.glyphs if otRound(float(g.advance)) > 0}
    return widths.pop() if len(widths) == 1 and len(spec.glyphs) > 1 else None


def _notdef(spec: FontSpec, width: int | None = None) -> tuple[list, int]:
    upm = spec.units_per_em
    width = otRound(0.5 * upm) if width is None else width
    margin, stroke = otRound(0.05 * upm), max(1, otRound(0.05 * upm))
    top = max(spec.cap_height, 2 * stroke + 1)
    x0, x1, y0, y1 = margin, width - margin, 0, top
    outer = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]  # counter-clockwise
    a0, a1, b0, b1 = x0 + stroke, x1 - stroke, y0 + stroke, y1 - stroke
    inner = [(a0, b0), (a0, b1), (a1, b1), (a1, b0)]  # clockwise: the counter
    rec: list = []
    for ring in (outer, inner):
        rec.append(("moveTo", (ring[0],)))
        rec.extend(("lineTo", (p,)) for p in ring[1:])
        rec.append(("closePath", ()))
    return rec, width


def _space_advance(spec: FontSpec) -> int:
    upm = spec.units_per_em
    advances = [float(g.advance) for g in spec.glyphs if g.char != " "]
    if not advances:
        return otRound(0.25 * upm)
    return otRound(min(max(0.4 * float(np.mean(advances)), 0.15 * upm), 0.4 * upm))


def _bounds(rec: list) -> tuple | None:
    pen = BoundsPen(None)
    draw_contours(rec, pen)
    return pen.bounds


def _prepare(spec: FontSpec) -> _Built:
    names = _Names.of(spec)
    upm = int(spec.units_per_em)
    if not 16 <= upm <= 16384:
        raise FontsessionError(f"units per em must be 16–16384, not {spec.units_per_em!r}")
    seen: set[str] = set()
    for g in spec.glyphs:
        if not isinstance(g.char, str) or len(g.char) != 1:
            raise GlyphError("a glyph must be one character", where=repr(g.char))
        if g.char in seen:
            raise GlyphError("the character is given twice", where=repr(g.char))
        if not (math.isfinite(float(g.advance)) and 0 <= float(g.advance) <= 65535):
            raise GlyphError(
                f"advance {g.advance!r} is not a width in 0–65535", where=repr(g.char)
            )
        seen.add(g.char)

    by_char = build_outlines(spec)
    cell = fixed_pitch(spec)
    notdef, notdef_width = _notdef(spec, cell)
    order = [".notdef"]
    outlines = {".notdef": notdef}
    advances = {".notdef": notdef_width}
    cmap: dict[int, str] = {}
    by_shape = {g.char: g for g in spec.glyphs}
    space_advance = otRound(float(by_shape[" "].advance)) if " " in seen else (cell or _space_advance(spec))
    for char in (" ", "\u00a0"):   # every font needs both (FontBakery's whitespace check)
        if char not in seen:
            name = glyph_name(char)
            order.append(name)
            outlines[name] = []
            advances[name] = space_advance
            cmap[ord(char)] = name
    components: dict[str, list[tuple[str, int, int]]] = {}
    for g in spec.glyphs:
        name = glyph_name(g.char)
        order.append(name)
        outlines[name] = by_char[g.char]
        advances[name] = otRound(float(g.advance))
        cmap[ord(g.char)] = name
        if g.components is not None:
            simple = {c for c in by_char if by_shape[c].components is None}
            components[name] = [(glyph_name(c), dx, dy) for c, dx, dy in _components(g, simple)]
    bounds = {name: _bounds(rec) for name, rec in outlines.items()}
    kerning: dict[tuple[str, str], int] = {}
    for pair in spec.kerning:
        try:
            left, right, value = pair
            value = otRound(float(value))
        except (TypeError, ValueError):
            raise FontsessionError(f"kerning pair {pair!r} is not (left, right, value)") from None
        pair_names = [cmap.get(ord(c)) if isinstance(c, str) and len(c) == 1 else None
                      for c in (left, right)]
        if value and None not in pair_names:
            kerning[(pair_names[0], pair_names[1])] = value

    boxes = [b for b in bounds.values() if b is not None]
    y_max = max([b[3] for b in boxes], default=spec.ascender)
    y_min = min([b[1] for b in boxes], default=spec.descender)
    asc = max(int(spec.ascender), math.ceil(y_max), 0)
    desc = min(int(spec.descender), math.floor(y_min), 0)
    typo_gap = max(0, otRound(1.2 * upm) - (asc - desc))
    win_ascent, win_descent = asc, -desc
    hhea_gap = typo_gap
    metrics = dict(
        ascender=asc,
        descender=desc,
        typo_gap=typo_gap,
        win_ascent=win_ascent,
        win_descent=win_descent,
        hhea_gap=hhea_gap,
        cap_height=int(spec.cap_height),
        x_height=int(spec.x_height),
        upm=upm,
        width_class=int(spec.width_class),
        italic_angle=float(spec.italic_angle),
        fixed_pitch=int(cell is not None),
    )
    if not 1 <= metrics["width_class"] <= 9:
        raise FontsessionError(f"width class {spec.width_class!r} is not in 1–9")
    if not (math.isfinite(metrics["italic_angle"]) and -60 < metrics["italic_angle"] < 60):
        raise FontsessionError(f"italic angle {spec.italic_angle!r} is not in −60–60 degrees")
    return _Built(names, order, cmap, outlines, advances, bounds, metrics, components, kerning)


def _os2_values(built: _Built) -> dict:
    m, n = built.metrics, built.names
    upm = m["upm"]
    fs_selection = 0x80  # USE_TYPO_METRICS
    if n.italic:
        fs_selection |= 0x01
    if n.bold:
        fs_selection |= 0x20
    if not (n.italic or n.bold):
        fs_selection |= 0x40  # REGULAR
    script_x, script_y = otRound(0.65 * upm), otRound(0.6 * upm)
    stroke = otRound(0.05 * upm)
    return dict(
        version=4,
        usWeightClass=n.weight,
        usWidthClass=m["width_class"],
        fsType=0,
        fsSelection=fs_selection,
        achVendID=VENDOR_ID,
        sTypoAscender=m["ascender"],
        sTypoDescender=m["descender"],
        sTypoLineGap=m["typo_gap"],
        usWinAscent=m["win_ascent"],
        usWinDescent=m["win_descent"],
        sxHeight=m["x_height"],
        sCapHeight=m["cap_height"],
        ySubscriptXSize=script_x,
        ySubscriptYSize=script_y,
        ySubscriptYOffset=otRound(0.075 * upm),
        ySuperscriptXSize=script_x,
        ySuperscriptYSize=script_y,
        ySuperscriptYOffset=otRound(0.35 * upm),
        yStrikeoutSize=stroke,
        yStrikeoutPosition=otRound(0.5 * m["x_height"] + 0.5 * stroke),
        usDefaultChar=0,
        usBreakChar=0x20,
        usMaxContext=0,
    )


def _write_binary(built: _Built, path: Path, ttf: bool) -> None:
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.cu2quPen import Cu2QuPen
    from fontTools.pens.t2CharStringPen import T2CharStringPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    m, n = built.metrics, built.names
    fb = FontBuilder(m["upm"], isTTF=ttf)
    fb.updateHead(fontRevision=n.revision, macStyle=(1 if n.bold else 0) | (2 if n.italic else 0))
    fb.setupGlyphOrder(built.order)
    fb.setupCharacterMap(built.cmap)
    if ttf:
        glyphs = {}
        glyph_names = dict.fromkeys(built.order)  # what components may refer to
        for name in built.order:
            tt_pen = TTGlyphPen(glyph_names)
            if name in built.components:
                for base, dx, dy in built.components[name]:
                    tt_pen.addComponent(base, (1, 0, 0, 1, dx, dy))
            else:
                # outer contours clockwise, as TrueType expects
                quad_pen = Cu2QuPen(tt_pen, CU2QU_MAX_ERR, reverse_direction=True)
                draw_contours(built.outlines[name], quad_pen)
            glyphs[name] = tt_pen.glyph()
        fb.setupGlyf(glyphs)
        glyf = fb.font["glyf"]
        lsb = {name: getattr(glyf[name], "xMin", 0) for name in built.order}
    else:
        char_strings = {}
        for name in built.order:
            cs_pen = T2CharStringPen(built.advances[name], None)
            draw_contours(built.outlines[name], cs_pen)
            char_strings[name] = cs_pen.getCharString()
        font_info = {
            "FullName": n.full,
            "FamilyName": n.family,
            "Weight": n.style,
            "version": f"{n.revision:.3f}",
        }
        fb.setupCFF(n.ps, font_info, char_strings, {})
        # the outlines' bounds are known: no need to run every charstring again
        lsb = {name: otRound(b[0]) if (b := built.bounds[name]) else 0 for name in built.order}
    fb.setupHorizontalMetrics({name: (built.advances[name], lsb[name]) for name in built.order})
    rise, run = _caret_slope(m["italic_angle"], m["upm"])
    fb.setupHorizontalHeader(
        ascent=m["win_ascent"], descent=-m["win_descent"], lineGap=m["hhea_gap"],
        caretSlopeRise=rise, caretSlopeRun=run,
    )
    # Windows names only: Mac (platform 1) names are obsolete and FontBakery
    # fails fonts that carry them.
    fb.setupNameTable(built.names.name_strings(), mac=False)
    fb.setupOS2(**_os2_values(built))
    fb.font["OS/2"].recalcCodePageRanges(fb.font)
    if m["fixed_pitch"]:     # PANOSE: Latin Text, monospaced
        fb.font["OS/2"].panose.bFamilyType, fb.font["OS/2"].panose.bProportion = 2, 9
    upm = m["upm"]
    fb.setupPost(
        keepGlyphNames=ttf,  # CFF carries the names itself: post format 3
        italicAngle=m["italic_angle"],
        underlinePosition=-otRound(0.075 * upm),
        underlineThickness=otRound(0.05 * upm),
        isFixedPitch=m["fixed_pitch"],
    )
    if ttf:
        _setup_smart_dropout(fb.font)
    if built.kerning:
        fb.addOpenTypeFeatures(kern_feature(built.kerning, built.order, _kern_tolerance(built)))
    if not ttf:
        _set_cff_bounds(fb.font, built, lsb)
    fb.save(str(path))


def _set_cff_bounds(font, built: _Built, lsb: dict[str, int]) -> None:
    """Font box and hhea extents from the outlines' bounds, which are known:
    fontTools would otherwise run every charstring twice more to find them."""
    boxes = {name: b for name, b in built.bounds.items() if b is not None}
    font.recalcBBoxes = False
    if boxes:
        box = [math.floor(min(b[0] for b in boxes.values())), math.floor(min(b[1] for b in boxes.values())),
               math.ceil(max(b[2] for b in boxes.values())), math.ceil(max(b[3] for b in boxes.values()))]
    else:
        box = [0, 0, 0, 0]
    font["CFF "].cff.topDictIndex[0].FontBBox = box
    head = font["head"]
    head.xMin, head.yMin, head.xMax, head.yMax = box
    hhea = font["hhea"]
    hhea.advanceWidthMax = max(built.advances.values())
    widths = {name: math.ceil(b[2]) - math.floor(b[0]) for name, b in boxes.items()}
    if widths:
        hhea.minLeftSideBearing = min(lsb[n] for n in widths)
        hhea.minRightSideBearing = min(built.advances[n] - lsb[n] - w for n, w in widths.items())
        hhea.xMaxExtent = max(lsb[n] + w for n, w in widths.items())
    else:
        hhea.minLeftSideBearing = hhea.minRightSideBearing = hhea.xMaxExtent = 0


def _caret_slope(angle: float, upm: int) -> tuple[int, int]:
    if not angle:
        return 1, 0
    return upm, otRound(-upm * math.tan(math.radians(angle)))


def _setup_smart_dropout(font) -> None:
    """A ``prep`` program turning on dropout control at every size (what
    ufo2ft writes; rasterisers otherwise lose thin strokes at small sizes)."""
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import ttProgram

    prep = newTable("prep")
    prep.program = ttProgram.Program()
    prep.program.fromAssembly(["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"])
    font["prep"] = prep


#: Kerning values within this many font units per 1000 of the em count as
#: equal when glyphs are grouped into kerning classes (:func:`kern_feature`):
#: half a percent of the em, the grid designers kern on.  Exact classes made
#: the GPOS of a blend of ten templates 54 KB where this gives 26 KB.
KERN_CLASS_TOLERANCE = 5


def kern_feature(kerning: dict[tuple[str, str], int], order: list[str], tolerance: int = 0) -> str:
    """A feaLib ``kern`` feature for glyph-pair values, as class kerning.

    Left glyphs whose rows agree (within ``tolerance`` font units against
    every right glyph: ``A`` and its accented forms, usually) share a left
    class, right glyphs whose columns agree a right class; every non-zero
    class pair is one ``pos @L @R v;``, its value the class's first member's.
    With ``tolerance`` 0 the factorisation is exact; above it no pair moves
    by more than ``tolerance`` — a blend of many templates gives values that
    differ by a unit everywhere, and exact classes would then be nearly one
    per glyph, the class matrix (and the font) several times larger.
    """
    import numpy as np

    rank = {name: i for i, name in enumerate(order)}
    lefts = sorted({a for (a, _) in kerning}, key=rank.get)
    rights = sorted({b for (_, b) in kerning}, key=rank.get)
    li = {a: i for i, a in enumerate(lefts)}
    ri = {b: j for j, b in enumerate(rights)}
    m = np.zeros((len(lefts), len(rights)), dtype=np.int64)
    for (a, b), v in kerning.items():
        m[li[a], ri[b]] = v

    def classes(rows: np.ndarray) -> list[list[int]]:
        """Greedy grouping: each row joins the first class whose first row it is within tolerance of."""
        reps: list[int] = []
        groups: list[list[int]] = []
        for i in range(len(rows)):
            if reps:
                ok = np.flatnonzero(np.abs(rows[reps] - rows[i]).max(axis=1) <= tolerance)
                if len(ok):
                    groups[ok[0]].append(i)
                    continue
            reps.append(i)
            groups.append([i])
        return groups

    row_groups = classes(m)
    reduced = m[[g[0] for g in row_groups]]
    col_groups = classes(reduced.T)
    lines = []
    for j, members in enumerate(col_groups):
        lines.append(f"@kR{j} = [{' '.join(rights[k] for k in members)}];")
    body = []
    for i, members in enumerate(row_groups):
        lines.append(f"@kL{i} = [{' '.join(lefts[k] for k in members)}];")
        for j, cols in enumerate(col_groups):
            v = int(reduced[i, cols[0]])
            if v:
                body.append(f"    pos @kL{i} @kR{j} {v};")
    return "\n".join(lines + ["feature kern {"] + body + ["} kern;", ""])


def _kern_tolerance(built: _Built) -> int:
    return int(round(KERN_CLASS_TOLERANCE * built.metrics["upm"] / 1000))


def _write_ufo(built: _Built, path: Path) -> None:
    import ufoLib2

    m, n = built.metrics, built.names
    font = ufoLib2.Font()
    info = font.info
    info.familyName = n.family
    info.styleName = n.style
    info.unitsPerEm = m["upm"]
    info.ascender = m["ascender"]
    info.descender = m["descender"]
    info.capHeight = m["cap_height"]
    info.xHeight = m["x_height"]
    major, minor = f"{n.revision:.3f}".split(".")
    info.versionMajor, info.versionMinor = int(major), int(minor)
    info.postscriptFontName = n.ps
    info.postscriptFullName = n.full
    info.openTypeNameUniqueID = n.unique
    info.openTypeNameVersion = n.version
    if not n.ribbi:
        info.styleMapFamilyName = f"{n.family} {n.style}"
        info.styleMapStyleName = "italic" if n.italic else "regular"
    info.openTypeOS2VendorID = VENDOR_ID
    info.openTypeOS2Type = []  # fsType 0: installable
    info.openTypeOS2WeightClass = n.weight
    info.openTypeOS2TypoAscender = m["ascender"]
    info.openTypeOS2TypoDescender = m["descender"]
    info.openTypeOS2TypoLineGap = m["typo_gap"]
    info.openTypeOS2WinAscent = m["win_ascent"]
    info.openTypeOS2WinDescent = m["win_descent"]
    info.openTypeOS2Selection = [7]  # USE_TYPO_METRICS
    info.openTypeHheaAscender = m["win_ascent"]
    info.openTypeHheaDescender = -m["win_descent"]
    info.openTypeHheaLineGap = m["hhea_gap"]
    unicodes: dict[str, list[int]] = {}
    for cp, name in built.cmap.items():
        unicodes.setdefault(name, []).append(cp)
    for name in built.order:
        glyph = font.newGlyph(name)
        glyph.width = built.advances[name]
        glyph.unicodes = sorted(unicodes.get(name, []))
        if name in built.components:
            pen = glyph.getPen()
            for base, dx, dy in built.components[name]:
                pen.addComponent(base, (1, 0, 0, 1, dx, dy))
        else:
            draw_contours(built.outlines[name], glyph.getPen())
    font.glyphOrder = built.order
    if built.kerning:
        font.features.text = kern_feature(built.kerning, built.order, _kern_tolerance(built))
    info.openTypeOS2WidthClass = m["width_class"]
    info.italicAngle = m["italic_angle"]
    if m["fixed_pitch"]:
        info.postscriptIsFixedPitch = True
        info.openTypeOS2Panose = [2, 0, 0, 9, 0, 0, 0, 0, 0, 0]
    font.save(path, overwrite=True)


def write_font(spec: FontSpec, path: str | Path) -> Path:
    """Write ``spec`` as a font; the extension (``.otf``, ``.ttf``, ``.ufo``)
    chooses the format.  Returns the path written."""
    return write_fonts(spec, [path])[0]


def write_fonts(spec: FontSpec, paths) -> list[Path]:
    """Write ``spec`` in several formats (by extension), fitting its curves once."""
    paths = [Path(p) for p in paths]
    for path in paths:
        if path.suffix.lower() not in FORMATS:
            shown = path.suffix.lower() or "no extension"
            raise FontsessionError(
                f"cannot write a font with {shown!s}; use .otf, .ttf or .ufo", where=str(path)
            )
    built = _prepare(spec)
    for path in paths:
        try:
            if path.suffix.lower() == ".ufo":
                _write_ufo(built, path)
            else:
                _write_binary(built, path, ttf=path.suffix.lower() == ".ttf")
        except OSError as exc:
            raise FontsessionError(f"cannot write: {exc.strerror or exc}", where=str(path)) from exc
    return paths
