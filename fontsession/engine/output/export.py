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
   contours of less than 1 unit² are dropped.

The glyph set is ``.notdef`` (a box with a counter, half an em wide),
``space`` and one glyph per character, named by the Adobe Glyph List
(``uniXXXX`` / ``uXXXXX`` outside it).  The space is 0.4 × the mean advance
of the given glyphs, bounded to 0.15–0.4 em (a quarter em without glyphs):
a condensed style gets a narrower space, as it should, and one odd glyph
cannot make it absurd.  A ``" "`` among the glyphs replaces it.

Vertical metrics: ``sTypo*`` are the spec's ascender and descender with a
line gap making the line 1.2 em; ``usWin*`` cover the spec's metrics and every
glyph's bounds (no clipping on Windows); ``hhea`` uses the win values with a
line gap restoring the same 1.2 em line where the glyphs allow, and
``USE_TYPO_METRICS`` is set, so every platform spaces lines alike.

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
        if c1 == self._cur and c2 == p:
            self._lineTo(p)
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
        if not body:
            return
        rec = [("moveTo", (start,))] + body + [("closePath", ())]
        pen = AreaPen()
        draw_contours(rec, pen)
        if abs(pen.value) >= MIN_CONTOUR_AREA:
            self.value.extend(rec)


def _tidy(commands: list) -> list:
    """Rounded, cubic-only contours without degenerate segments."""
    pen = _TidyPen()
    draw_contours(commands, pen)
    pen._flush()  # a last contour the recording left unclosed
    return pen.value


def _outline(shape: GlyphShape, tolerance: float) -> list:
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
    return _tidy(rec.value)


def build_outlines(spec: FontSpec) -> dict[str, list]:
    """Character → final outline: fitted curves with overlaps removed,
    integer coordinates, outer contours counter-clockwise, as a flat list of
    pen calls (``RecordingPen.value`` style, cubic only)."""
    if not spec.tolerance > 0:
        raise FontsessionError(f"curve tolerance must be positive, not {spec.tolerance!r}")
    return {g.char: _outline(g, float(spec.tolerance)) for g in spec.glyphs}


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
        style = " ".join(str(spec.style).split()) or "Regular"
        if not family:
            raise FontsessionError("the family name is empty")
        key = style.lower().replace(" ", "").replace("-", "")
        italic = "italic" in key or "oblique" in key
        rest = key.replace("italic", "").replace("oblique", "")
        weight = _WEIGHTS.get(rest, 400) if rest else 400
        bold = rest == "bold"
        ribbi = style in ("Regular", "Bold", "Italic", "Bold Italic")
        revision = _revision(spec.version)
        ps = (_ps_part(family) or "Untitled") + "-" + (_ps_part(style) or "Regular")
        ps = ps[:63]
        return cls(
            family=family,
            style=style,
            ribbi=ribbi,
            full=f"{family} {style}",
            ps=ps,
            unique=f"{revision:.3f};{VENDOR_ID};{ps}",
            version=f"Version {revision:.3f}",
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


def _notdef(spec: FontSpec) -> tuple[list, int]:
    upm = spec.units_per_em
    width = otRound(0.5 * upm)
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
    notdef, notdef_width = _notdef(spec)
    order = [".notdef"]
    outlines = {".notdef": notdef}
    advances = {".notdef": notdef_width}
    cmap: dict[int, str] = {}
    if " " not in seen:
        order.append("space")
        outlines["space"] = []
        advances["space"] = _space_advance(spec)
        cmap[0x20] = "space"
    for g in spec.glyphs:
        name = glyph_name(g.char)
        order.append(name)
        outlines[name] = by_char[g.char]
        advances[name] = otRound(float(g.advance))
        cmap[ord(g.char)] = name
    bounds = {name: _bounds(rec) for name, rec in outlines.items()}

    boxes = [b for b in bounds.values() if b is not None]
    y_max = max([b[3] for b in boxes], default=spec.ascender)
    y_min = min([b[1] for b in boxes], default=spec.descender)
    asc, desc = int(spec.ascender), int(spec.descender)
    typo_gap = max(0, otRound(1.2 * upm) - (asc - desc))
    win_ascent = max(asc, math.ceil(y_max), 0)
    win_descent = max(-desc, math.ceil(-y_min), 0)
    hhea_gap = max(0, (asc - desc + typo_gap) - (win_ascent + win_descent))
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
    )
    return _Built(names, order, cmap, outlines, advances, bounds, metrics)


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
        for name in built.order:
            tt_pen = TTGlyphPen(None)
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
        lsb = {}
        for name, cs in char_strings.items():
            b = cs.calcBounds(None)
            lsb[name] = otRound(b[0]) if b else 0
    fb.setupHorizontalMetrics({name: (built.advances[name], lsb[name]) for name in built.order})
    fb.setupHorizontalHeader(
        ascent=m["win_ascent"], descent=-m["win_descent"], lineGap=m["hhea_gap"]
    )
    fb.setupNameTable(built.names.name_strings())
    fb.setupOS2(**_os2_values(built))
    fb.font["OS/2"].recalcCodePageRanges(fb.font)
    upm = m["upm"]
    fb.setupPost(
        keepGlyphNames=ttf,  # CFF carries the names itself: post format 3
        underlinePosition=-otRound(0.075 * upm),
        underlineThickness=otRound(0.05 * upm),
    )
    fb.save(str(path))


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
        draw_contours(built.outlines[name], glyph.getPen())
    font.glyphOrder = built.order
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
