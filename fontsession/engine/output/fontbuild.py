"""The font itself, format-neutral (:func:`build_font`), and as a binary
``TTFont`` (:func:`build_ttfont`).

The glyph set is ``.notdef`` (a box with a counter, half an em wide),
``space`` and one glyph per character, named by the Adobe Glyph List
(``uniXXXX`` / ``uXXXXX`` outside it).  The space is 0.4 × the mean advance
of the given glyphs, bounded to 0.15–0.4 em (a quarter em without glyphs):
a condensed style gets a narrower space, as it should, and one odd glyph
cannot make it absurd.  A ``" "`` among the glyphs replaces it.

Binary fonts are built with ``fontTools.fontBuilder.FontBuilder`` in its
documented call order; both flavours pass OTS.  The module imports neither
the store nor the TUI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fontTools.agl import UV2AGL
from fontTools.misc.roundTools import otRound
from fontTools.pens.boundsPen import BoundsPen

from fontsession.engine.output.curves import draw_contours
from fontsession.engine.output.kerning import (
    KernClasses,
    build_gpos,
    kern_classes,
    kern_feature,
    kern_tolerance,
    kerning_bases,
    kerning_pairs,
)
from fontsession.engine.output.metrics import caret_slope, font_metrics, os2_values
from fontsession.engine.output.names import Names
from fontsession.engine.output.outlines import build_outlines, validated_components
from fontsession.engine.output.spec import FontSpec
from fontsession.errors import FontsessionError, GlyphError

#: Maximum distance (font units) between a cubic and its TrueType quadratics.
CU2QU_MAX_ERR = 1.0


def glyph_name(char: str) -> str:
    """AGL name of ``char`` (``uniXXXX`` / ``uXXXXX`` where it has none)."""
    cp = ord(char)
    return UV2AGL.get(cp) or (f"uni{cp:04X}" if cp <= 0xFFFF else f"u{cp:05X}")


@dataclass
class Built:
    """The font, format-neutral: what every writer needs."""

    names: Names
    order: list[str]
    cmap: dict[int, str]
    outlines: dict[str, list]  # glyph name -> pen calls, outer CCW
    advances: dict[str, int]
    bounds: dict[str, tuple | None]
    metrics: dict[str, int]
    components: dict[str, list[tuple[str, int, int]]]  # glyph name -> (glyph name, dx, dy)
    kerning: dict[tuple[str, str], int]  # (left, right) glyph names -> value
    spec: FontSpec | None = None  # what it was built from (its mark attachment)
    kern_as: tuple[tuple[str, str, bool, bool], ...] = ()  # glyph names: kerned as another (Ł as L)

    def kern_feature(self) -> str:
        """The ``kern`` feature of :attr:`kerning` (a UFO's features.fea), classes grouped at
        :data:`~.kerning.KERN_CLASS_TOLERANCE`."""
        marks = self.spec is not None and bool(self.spec.marks)
        return kern_feature(self.kerning, self.order, kern_tolerance(self.metrics["upm"]), marks, self.kern_as)

    def kern_classes(self) -> KernClasses:
        """The classes of :attr:`kerning` the binary fonts' GPOS is built from (the same as
        :meth:`kern_feature`'s)."""
        return kern_classes(self.kerning, self.order, kern_tolerance(self.metrics["upm"]), self.kern_as)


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


def build_font(spec: FontSpec) -> Built:
    """The glyph set, cmap, outlines, names, metrics and kerning of ``spec``,
    checked: what every format is written from."""
    names = Names.of(spec)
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
            raise GlyphError(f"advance {g.advance!r} is not a width in 0–65535", where=repr(g.char))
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
    for char in (" ", "\u00a0"):  # every font needs both (FontBakery's whitespace check)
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
            components[name] = [(glyph_name(c), dx, dy) for c, dx, dy in validated_components(g, simple)]
    bounds = {name: _bounds(rec) for name, rec in outlines.items() if name not in components}
    for name, comps in components.items():  # a composite's box: its components', moved
        moved = [
            (b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy) for c, dx, dy in comps if (b := bounds.get(c)) is not None
        ]
        bounds[name] = (
            (min(b[0] for b in moved), min(b[1] for b in moved), max(b[2] for b in moved), max(b[3] for b in moved))
            if moved
            else None
        )
    kerning = kerning_pairs(spec.kerning, cmap)
    kern_as = kerning_bases(spec.kern_as, cmap) if kerning else ()
    metrics = font_metrics(spec, bounds, cell is not None)
    return Built(names, order, cmap, outlines, advances, bounds, metrics, components, kerning, spec, kern_as)


def build_ttfont(built: Built, ttf: bool):
    """``built`` as a fontTools ``TTFont``: TrueType (``glyf``) outlines if
    ``ttf``, else CFF."""
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.cu2quPen import Cu2QuPen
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
        char_strings = _charstrings(built)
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
    rise, run = caret_slope(m["italic_angle"], m["upm"])
    fb.setupHorizontalHeader(
        ascent=m["win_ascent"],
        descent=-m["win_descent"],
        lineGap=m["hhea_gap"],
        caretSlopeRise=rise,
        caretSlopeRun=run,
    )
    # Windows names only: Mac (platform 1) names are obsolete and FontBakery
    # fails fonts that carry them.
    fb.setupNameTable(built.names.name_strings(), mac=False)
    fb.setupOS2(**os2_values(built.names, m))
    fb.font["OS/2"].recalcCodePageRanges(fb.font)
    if m["fixed_pitch"]:  # PANOSE: Latin Text, monospaced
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
    marks = _mark_lookups(built, fb.font)
    if built.kerning or marks:  # class pair adjustments and marks built with otlLib, not parsed from text
        glyph_map = fb.font.getReverseGlyphMap()
        flag = 0x0008 if marks else 0  # IgnoreMarks: a mark between two letters keeps their pair
        fb.font["GPOS"] = build_gpos(built.kern_classes(), glyph_map, marks, fb.font, flag)
    if marks:
        from fontsession.engine.output.marks import build_gdef, filtering_sets, mark_glyphs

        spec = built.spec
        sets = filtering_sets(spec, built.cmap)
        fb.font["GDEF"] = build_gdef(built.cmap, mark_glyphs(spec, built.cmap), sets, fb.font.getReverseGlyphMap())
    if not ttf:
        _set_cff_bounds(fb.font, built, lsb)
    return fb.font


def _charstrings(built: Built) -> dict:
    """The CFF charstrings of ``built``'s glyphs: each simple glyph drawn (fontTools'
    ``T2CharStringPen``, specialised), each composite its components' programs one after the
    other, the first move of each from where the one before ended (:func:`_joined`) — the same
    outline as drawing the composite out, without specialising and compiling it again."""
    from fontTools.misc.psCharStrings import T2CharString
    from fontTools.pens.t2CharStringPen import T2CharStringPen

    out, ends = {}, {}
    for name in built.order:
        if name in built.components:
            continue
        pen = T2CharStringPen(built.advances[name], None)
        draw_contours(built.outlines[name], pen)
        cs = pen.getCharString()
        cs.compile()
        out[name] = cs
        ends[name] = _ends(built.outlines[name])
    for name, comps in built.components.items():
        data = _joined(built.advances[name], comps, out, ends)
        if data is not None:
            out[name] = T2CharString(bytecode=data)
            continue
        pen = T2CharStringPen(built.advances[name], None)
        draw_contours(built.outlines[name], pen)
        out[name] = pen.getCharString()
    return out


def _ends(calls) -> tuple | None:
    """``(first point, last point)`` of an outline's pen calls (where a charstring of it starts
    and leaves the current point), integers, or None for an empty outline or any other point."""
    points = [p for _op, pts in calls for p in pts if p is not None]
    if not points or any(not float(v).is_integer() for p in (points[0], points[-1]) for v in p):
        return None
    return (int(points[0][0]), int(points[0][1])), (int(points[-1][0]), int(points[-1][1]))


def _number_end(data: bytes, i: int) -> int | None:
    """Where the Type 2 number at ``data[i]`` ends, or None when an operator is there."""
    b = data[i]
    if 32 <= b <= 246:
        return i + 1
    if 247 <= b <= 254:
        return i + 2
    if b == 28:
        return i + 3
    if b == 255:
        return i + 5
    return None


def _body(data: bytes) -> bytes | None:
    """A compiled charstring ``width dx dy rmoveto … endchar`` (or its ``hmoveto``/``vmoveto``
    form) less its width, its first move and its ``endchar``; None for any other shape."""
    i = _number_end(data, 0) if data else None  # the width
    while i is not None and i < len(data) and _number_end(data, i) is not None:
        i = _number_end(data, i)
    if i is None or i >= len(data) or data[i] not in (4, 21, 22) or data[-1] != 14:
        return None
    return data[i + 1 : -1]


def _joined(width: int, comps, charstrings: dict, ends: dict) -> bytes | None:
    """A composite's charstring as bytes: the width, then each component's program after its
    first move, that move made from where the previous component ended; None when a component
    is not a simple glyph of integer points drawn by a charstring of the usual shape."""
    from fontTools.misc.psCharStrings import encodeIntT2

    out = [encodeIntT2(int(width))]
    at = (0, 0)
    for base, dx, dy in comps:
        cs, end = charstrings.get(base), ends.get(base)
        if cs is None or end is None or cs.bytecode is None or not (float(dx).is_integer() and float(dy).is_integer()):
            return None
        body = _body(cs.bytecode)
        if body is None:
            return None
        (x0, y0), (x1, y1) = end
        out += [encodeIntT2(int(x0 + dx - at[0])), encodeIntT2(int(y0 + dy - at[1])), bytes([21]), body]
        at = (int(x1 + dx), int(y1 + dy))
    out.append(bytes([14]))
    return b"".join(out)


def _mark_lookups(built: Built, font) -> list:
    """The ``mark`` and ``mkmk`` lookups of ``built``'s spec (:mod:`.marks`), or none."""
    if built.spec is None or not built.spec.marks:
        return []
    from fontsession.engine.output.marks import mark_lookups

    return mark_lookups(built.spec, built.cmap, font)


def _set_cff_bounds(font, built: Built, lsb: dict[str, int]) -> None:
    """Font box and hhea extents from the outlines' bounds, which are known:
    fontTools would otherwise run every charstring twice more to find them."""
    boxes = {name: b for name, b in built.bounds.items() if b is not None}
    font.recalcBBoxes = False
    if boxes:
        box = [
            math.floor(min(b[0] for b in boxes.values())),
            math.floor(min(b[1] for b in boxes.values())),
            math.ceil(max(b[2] for b in boxes.values())),
            math.ceil(max(b[3] for b in boxes.values())),
        ]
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


def _setup_smart_dropout(font) -> None:
    """A ``prep`` program turning on dropout control at every size (what
    ufo2ft writes; rasterisers otherwise lose thin strokes at small sizes)."""
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import ttProgram

    prep = newTable("prep")
    prep.program = ttProgram.Program()
    prep.program.fromAssembly(["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"])
    font["prep"] = prep
