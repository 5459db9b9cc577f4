"""What a font knows beyond its outlines: kerning, mark placement, style classes.

:func:`read_font_facts` reads, once per template font, everything the
exporter blends besides the glyphs themselves, as a small JSON-able dict in
cap-height units (so that it blends linearly and can be cached beside the
conversions):

``kerning``
    ``{"left": str, "right": str, "value": [...]}``, one pair per position
    (``left[k]``, ``right[k]``, ``value[k]``; compact, so that 36 fonts'
    tens of thousands of pairs load in milliseconds — :func:`kerning_pairs`
    iterates them): every horizontal pair adjustment of the
    font's ``kern`` feature between two characters of ``chars``, class kerning
    (PairPos format 2) expanded to character pairs through the cmap, pairs of
    several lookups summed, and within a lookup the first subtable that
    defines a pair winning, as a shaper applies them;
``marks``
    ``{accented char: [base char, mark char, dx, dy]}`` for every accented
    letter the font builds from components (or draws out with the mark as
    separate contours beyond the base's box): ``dx`` is the mark's ink centre
    minus the base's ink centre, ``dy`` the gap between the mark's ink and the
    base's (mark bottom − base top for marks above, mark top − base bottom for
    marks below), so the placement carries over to a base of another height;
``pieces``
    ``{char: gap}`` for the characters made of one piece repeated
    (:data:`PIECES`: ``" “ ” „ « » …``): the mean gap between the ink of
    consecutive pieces (negative where they overlap, as guillemets may);
``chars``
    the characters of ``chars`` the font maps;
``outlines`` (added by :func:`borrowed_outlines`)
    ``{char: [advance, pen calls]}`` for the characters a generated font
    takes as drawn from its weightiest template (no model, not composed).
``weight_class``, ``width_class``, ``italic_angle``
    OS/2 ``usWeightClass``/``usWidthClass`` and ``post.italicAngle``.

Pure: reads the file it is given and nothing else.
"""

from __future__ import annotations

import unicodedata

from fontTools.pens.basePen import BasePen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ttLib import TTFont

__all__ = [
    "ACCENT_MARKS",
    "BARRED",
    "BELOW",
    "MARK_OVERRIDES",
    "MARK_SOURCES",
    "PIECES",
    "FACTS_VERSION",
    "borrowed_chars",
    "borrowed_outlines",
    "decoded_sfnt",
    "decompose",
    "kerning_pairs",
    "read_font_facts",
]

#: Bumped whenever what :func:`read_font_facts` returns changes (cache key).
FACTS_VERSION = "facts-11"

#: Combining mark → the spacing mark the output font draws it with.
ACCENT_MARKS = {
    "\u0300": "`",  # grave
    "\u0301": "\u00b4",  # acute
    "\u0302": "\u02c6",  # circumflex
    "\u0303": "\u02dc",  # tilde
    "\u0304": "\u00af",  # macron
    "\u0308": "\u00a8",  # dieresis
    "\u030a": "\u02da",  # ring
    "\u030c": "\u02c7",  # caron
    "\u0327": "\u00b8",  # cedilla
    "\u0306": "\u02d8",  # breve
    "\u0307": "\u02d9",  # dot above
    "\u030b": "\u02dd",  # double acute
    "\u0328": "\u02db",  # ogonek
    # marks without a spacing form: their glyph is the combining mark itself
    "\u0326": "\u0326",  # comma below (Romanian, Latvian)
    "\u0312": "\u0312",  # turned comma above (Latvian g)
    "\u0315": "\u0315",  # comma above right: the vertical caron of d l L t
}

#: Letters whose mark is not the one their decomposition names, as type
#: designers draw them (and the templates do): the vertical caron (an
#: apostrophe-like mark right of the stem) on ``ď ľ Ľ ť``, the comma below
#: under the Latvian letters Unicode decomposes with a cedilla, a turned
#: comma over ``ģ``, and the middle dot beside ``l`` in ``ŀ Ŀ``.
MARK_OVERRIDES = {
    "\u010f": ("d", "\u0315"),
    "\u013e": ("l", "\u0315"),
    "\u013d": ("L", "\u0315"),
    "\u0165": ("t", "\u0315"),
    "\u0122": ("G", "\u0326"),
    "\u0123": ("g", "\u0312"),
    "\u0136": ("K", "\u0326"),
    "\u0137": ("k", "\u0326"),
    "\u013b": ("L", "\u0326"),
    "\u013c": ("l", "\u0326"),
    "\u0145": ("N", "\u0326"),
    "\u0146": ("n", "\u0326"),
    "\u0156": ("R", "\u0326"),
    "\u0157": ("r", "\u0326"),
    "\u013f": ("L", "\u00b7"),
    "\u0140": ("l", "\u00b7"),
}

#: Letters made of a base letter crossed by a bar (no decomposition):
#: char -> (base, where each end of the bar is measured from on the base's
#: ink box: ``l`` its left edge, ``r`` its right edge, ``c`` its centre).
BARRED = {
    "\u0141": ("L", "l", "l"),  # Ł
    "\u0142": ("l", "c", "c"),  # ł
    "\u0110": ("D", "l", "l"),  # Đ
    "\u00d0": ("D", "l", "l"),  # Ð, the same letter as Đ
    "\u0111": ("d", "r", "r"),  # đ
    "\u0126": ("H", "l", "r"),  # Ħ
    "\u0127": ("h", "l", "l"),  # ħ
    "\u0166": ("T", "c", "c"),  # Ŧ
    "\u0167": ("t", "c", "c"),  # ŧ
}

#: Marks whose outline a generated font borrows from a template (they have
#: no skeleton model): read from the template's cmap, or, where its subset
#: does not map them (˘ ˙ ˛ and the combining-only ones), from the mark
#: component of the first of these letters the template builds from one.
MARK_SOURCES = {
    "\u02c7": "\u017e\u0161\u010d\u017d",  # caron: ž š č
    "\u02d8": "\u0103\u011f\u0102",  # breve: ă ğ
    "\u02d9": "\u017c\u0117\u017b",  # dot above: ż ė
    "\u02db": "\u0105\u0119\u0104",  # ogonek: ą ę
    "\u02dd": "\u0151\u0171\u0150",  # double acute: ő ű
    "\u0326": "\u0219\u021b\u0137\u0218",  # comma below: ș ț ķ
    "\u0312": "\u0123",  # turned comma: ģ
    "\u0315": "\u010f\u013e\u0165\u013d",  # vertical caron: ď ľ ť
}

#: Characters drawn as one piece repeated: char → (piece, count).
PIECES = {
    '"': ("'", 2),
    "\u201c": ("\u2018", 2),
    "\u201d": ("\u2019", 2),
    "\u201e": ("\u201a", 2),
    "\u00ab": ("\u2039", 2),
    "\u00bb": ("\u203a", 2),
    "\u2026": (".", 3),
}

#: Spacing marks that hang below their base.
BELOW = frozenset({"\u00b8", "\u02db", "\u0326"})


def decompose(char: str) -> tuple[str, str] | None:
    """``(base char, spacing mark)`` of a letter with one accent, else None.

    ``i`` and ``j`` take their dotless forms under a mark above.
    :data:`MARK_OVERRIDES` name the marks of letters drawn otherwise than
    their decomposition says.
    """
    if char in MARK_OVERRIDES:
        return MARK_OVERRIDES[char]
    parts = unicodedata.decomposition(char).split()
    if len(parts) != 2 or parts[0].startswith("<"):
        return None
    base, comb = chr(int(parts[0], 16)), chr(int(parts[1], 16))
    mark = ACCENT_MARKS.get(comb)
    if mark is None or unicodedata.decomposition(base):
        return None
    if mark not in BELOW:
        base = {"i": "\u0131", "j": "\u0237"}.get(base, base)
    return base, mark


def _value(rec) -> int:
    return int(getattr(rec, "XAdvance", 0) or 0) if rec is not None else 0


def _pair_subtables(font: TTFont):
    """Lookups of the ``kern`` feature (in lookup order), each a list of
    PairPos subtables."""
    if "GPOS" not in font:
        return []
    table = font["GPOS"].table
    if table.FeatureList is None or table.LookupList is None:
        return []
    indices = sorted(
        {i for fr in table.FeatureList.FeatureRecord if fr.FeatureTag == "kern" for i in fr.Feature.LookupListIndex}
    )
    out = []
    for i in indices:
        lookup = table.LookupList.Lookup[i]
        subs = []
        for st in lookup.SubTable:
            if lookup.LookupType == 9:
                if st.ExtensionLookupType != 2:
                    continue
                st = st.ExtSubTable
            elif lookup.LookupType != 2:
                continue
            subs.append(st)
        out.append(subs)
    return out


def _class_kerning(st, wanted: set[str], seen: dict, total: dict) -> None:
    """Add the pairs of one class-kerning subtable (PairPos format 2) to
    ``total``: ``first`` × every wanted glyph of each second class, except
    the pairs ``seen`` holds; then mark them seen.

    Per first glyph this only walks the second classes with a nonzero value
    (once per first class), not every wanted glyph: a pair with value 0
    adds nothing, it only has to be marked seen, which one shared set of
    the subtable's second glyphs (per row length) does."""
    cd1, cd2 = st.ClassDef1.classDefs, st.ClassDef2.classDefs
    by_class2: dict[int, list[str]] = {}
    for g in wanted:
        by_class2.setdefault(cd2.get(g, 0), []).append(g)
    covered: dict[int, frozenset[str]] = {}  # row length -> the second glyphs it reaches
    rows: dict[int, tuple] = {}  # first class -> (row length, [(seconds, value)])
    for first in st.Coverage.glyphs:
        if first not in wanted:
            continue
        c1 = cd1.get(first, 0)
        got = rows.get(c1)
        if got is None:
            row = st.Class1Record[c1].Class2Record
            values = [_value(rec.Value1) for rec in row]
            got = rows[c1] = (len(row), [(by_class2[c2], v) for c2, v in enumerate(values) if v and c2 in by_class2])
        n, nonzero = got
        reach = covered.get(n)
        if reach is None:
            reach = covered[n] = frozenset(g for c2 in range(n) for g in by_class2.get(c2, ()))
        done = seen.get(first)
        if done is None:
            seen[first] = reach
            for seconds, v in nonzero:
                for second in seconds:
                    key = (first, second)
                    total[key] = total.get(key, 0) + v
            continue
        if reach <= done:
            continue
        for seconds, v in nonzero:
            for second in seconds:
                if second not in done:
                    key = (first, second)
                    total[key] = total.get(key, 0) + v
        seen[first] = done | reach


def _kerning(font: TTFont, chars_of: dict[str, list[str]], scale: float) -> dict:
    total: dict[tuple[str, str], int] = {}
    wanted = set(chars_of)
    for subs in _pair_subtables(font):
        # first glyph -> the second glyphs an earlier subtable of this lookup
        # already defined a pair with (the first one to define a pair wins).
        seen: dict[str, set[str] | frozenset[str]] = {}
        for st in subs:
            if st.Format == 1:
                for first, pset in zip(st.Coverage.glyphs, st.PairSet):
                    if first not in wanted:
                        continue
                    done = seen.get(first)
                    if not isinstance(done, set):  # none yet, or a class subtable's (shared)
                        done = seen[first] = set(done or ())
                    for rec in pset.PairValueRecord:
                        second = rec.SecondGlyph
                        if second in wanted and second not in done:
                            done.add(second)
                            v = _value(rec.Value1)
                            if v:
                                key = (first, second)
                                total[key] = total.get(key, 0) + v
            elif st.Format == 2:
                _class_kerning(st, wanted, seen, total)
    left, right, value = [], [], []
    scaled: dict[int, float] = {}  # a font has a few hundred distinct values
    for (a, b), v in sorted(total.items()):
        if v:
            x = scaled.get(v)
            if x is None:
                x = scaled[v] = round(v * scale, 5)
            for ca in chars_of[a]:
                for cb in chars_of[b]:
                    left.append(ca)
                    right.append(cb)
                    value.append(x)
    return {"left": "".join(left), "right": "".join(right), "value": value}


def kerning_pairs(kerning: dict | None):
    """``(left, right, value)`` of every pair of a facts ``kerning`` entry."""
    if not kerning:
        return []
    return list(zip(kerning["left"], kerning["right"], kerning["value"]))


def _bounds(glyph_set, name: str, dx: float = 0.0, dy: float = 0.0, ink: dict | None = None):
    """Ink box of glyph ``name`` moved by (dx, dy); ``ink`` memoises the
    unmoved boxes by name (bases and marks recur across accented letters)."""
    if ink is None:
        ink = {}
    if name not in ink:
        pen = BoundsPen(glyph_set)
        glyph_set[name].draw(pen)
        ink[name] = pen.bounds
    if ink[name] is None:
        return None
    x0, y0, x1, y1 = ink[name]
    return (x0 + dx, y0 + dy, x1 + dx, y1 + dy)


def _mark_contours_bounds(glyph_set, name: str, base, below: bool, eps: float):
    """Ink box of the contours of a drawn-out accented glyph that lie wholly
    beyond its base (above its top, or below its bottom): its mark."""
    if base is None:
        return None
    boxes = _contour_boxes(glyph_set, name)
    if below:
        mark = [b for b in boxes if b[3] < base[1] + eps]
    else:
        mark = [b for b in boxes if b[1] > base[3] - eps]
    if not mark or len(mark) == len(boxes):
        return None
    return (min(b[0] for b in mark), min(b[1] for b in mark), max(b[2] for b in mark), max(b[3] for b in mark))


def _marks(font: TTFont, cmap: dict[int, str], chars: str, scale: float) -> dict:
    if "glyf" not in font:
        return {}
    glyf, glyph_set = font["glyf"], font.getGlyphSet()
    ink: dict = {}
    out = {}
    for ch in chars:
        parts = decompose(ch)
        name = cmap.get(ord(ch))
        if parts is None or name is None:
            continue
        base, mark = parts
        base_name = cmap.get(ord(base))
        if base_name is None:
            continue
        glyph = glyf[name]
        if glyph.isComposite():
            comps = glyph.components
            base_comp = [c for c in comps if c.glyphName == base_name]
            others = [c for c in comps if c.glyphName != base_name]
            if len(base_comp) != 1 or len(others) != 1:
                continue
            b, m = base_comp[0], others[0]
            bb = _bounds(glyph_set, b.glyphName, b.x, b.y, ink)
            mb = _bounds(glyph_set, m.glyphName, m.x, m.y, ink)
        else:
            bb = _bounds(glyph_set, base_name, ink=ink)
            mb = _mark_contours_bounds(glyph_set, name, bb, mark in BELOW, 0.02 / scale)
        if bb is None or mb is None:
            continue
        out[ch] = [base, mark, *_placement(bb, mb, mark in BELOW, scale)]
    return out


def _placement(bb, mb, below: bool, scale: float) -> tuple[float, float]:
    """A mark's placement on its base from their boxes, in cap units: the offset of its centre
    from the base's, across; up, its bottom over the base's top (below: its top under the
    base's bottom)."""
    dx = 0.5 * (mb[0] + mb[2]) - 0.5 * (bb[0] + bb[2])
    dy = (mb[3] - bb[1]) if below else (mb[1] - bb[3])
    return round(dx * scale, 5), round(dy * scale, 5)


class _BoxesPen(BasePen):
    """The ink box of every contour (BasePen turns TrueType's implied and
    all-off-curve quadratics into plain segments)."""

    def __init__(self):
        super().__init__(None)
        self.boxes: list[tuple] = []
        self._pen = None

    def _moveTo(self, pt):
        self._flush()
        self._pen = BoundsPen(None)
        self._pen.moveTo(pt)

    def _lineTo(self, pt):
        self._pen.lineTo(pt)

    def _curveToOne(self, p1, p2, p3):
        self._pen.curveTo(p1, p2, p3)

    def _qCurveToOne(self, p1, p2):
        self._pen.qCurveTo(p1, p2)

    def _flush(self):
        if self._pen is not None and self._pen.bounds is not None:
            self.boxes.append(self._pen.bounds)
        self._pen = None

    _closePath = _endPath = _flush


def _contour_boxes(glyph_set, name: str) -> list[tuple]:
    rec = DecomposingRecordingPen(glyph_set)
    glyph_set[name].draw(rec)  # components drawn out
    pen = _BoxesPen()
    rec.replay(pen)
    pen._flush()
    return pen.boxes


def _pieces(font: TTFont, cmap: dict[int, str], scale: float) -> dict:
    glyph_set = font.getGlyphSet()
    out = {}
    for ch, (_, count) in PIECES.items():
        name = cmap.get(ord(ch))
        if name is None:
            continue
        boxes = sorted(_contour_boxes(glyph_set, name))
        if len(boxes) != count:
            continue
        gaps = [b[0] - a[2] for a, b in zip(boxes, boxes[1:])]
        out[ch] = round(sum(gaps) / len(gaps) * scale, 5)
    return out


#: Superior figure → its figure: what :func:`_superiors` compares.
SUPERIORS = {"\u00b9": "1", "\u00b2": "2", "\u00b3": "3"}


def _superiors(font: TTFont, cmap: dict[int, str], scale: float) -> list[float] | None:
    """``[height, top, ink, advance]`` of the font's superior figures, the median over ``¹ ² ³``:
    the ink height over the figure's, the top of the ink (cap heights), the ink area over the
    figure's, the advance over the figure's; None where it draws none of them."""
    from fontTools.pens.areaPen import AreaPen

    glyph_set = font.getGlyphSet()
    rows = []
    for sup, fig in SUPERIORS.items():
        names = cmap.get(ord(sup)), cmap.get(ord(fig))
        if None in names:
            continue
        got = []
        try:
            for name in names:
                box, area = BoundsPen(glyph_set), AreaPen(glyph_set)
                glyph_set[name].draw(box)
                glyph_set[name].draw(area)
                got.append((box.bounds, abs(area.value), glyph_set[name].width))
        except Exception:  # a broken glyph: no measure from it
            continue
        (bs, a_sup, w_sup), (bf, a_fig, w_fig) = got
        if bs is None or bf is None or bf[3] <= bf[1] or a_fig <= 0 or w_fig <= 0:
            continue
        rows.append(((bs[3] - bs[1]) / (bf[3] - bf[1]), bs[3] * scale, a_sup / a_fig, w_sup / w_fig))
    if not rows:
        return None
    return [round(sorted(col)[len(col) // 2], 5) for col in zip(*rows, strict=True)]


def borrowed_chars(charset: str, modelled) -> str:
    """The characters of ``charset`` that are neither modelled, nor accented
    letters, nor repeated pieces, nor blank: the ones a font borrows."""
    return "".join(
        c for c in charset if c not in modelled and decompose(c) is None and c not in PIECES and c not in " \u00a0"
    )


def borrowed_outlines(source, chars: str) -> dict:
    """``{char: [advance, pen calls]}`` in cap units from an open
    :class:`~fontsession.engine.glyphs.outline.FontSource` (decomposed,
    overlaps removed), for the characters of ``chars`` it draws."""
    from fontsession.engine.glyphs.outline import map_points
    from fontsession.errors import FontsessionError

    out = {}
    for ch in chars:
        if not source.has(ch):
            continue
        try:
            outline = source.outline(ch)
        except FontsessionError:
            continue
        calls = [
            [op, list(pts)]
            for op, pts in map_points(outline.commands, lambda p: [round(float(p[0]), 5), round(float(p[1]), 5)])
        ]
        out[ch] = [round(float(outline.advance), 5), calls]
    return out


def decoded_sfnt(source) -> TTFont | None:
    """The :class:`TTFont` an open
    :class:`~fontsession.engine.glyphs.outline.FontSource` already decoded,
    when it is one font of a plain sfnt/WOFF/WOFF2 file (what
    ``TTFont(path)`` reads); None for a UFO or a font collection."""
    font = getattr(source._backend(), "font", None)
    if not isinstance(font, TTFont) or hasattr(getattr(font, "reader", None), "numFonts"):
        return None
    return font


def read_font_facts(path, chars: str, cap_height: float, font: TTFont | None = None) -> dict:
    """The facts of the font at ``path`` for the characters ``chars``,
    lengths in units of ``cap_height`` (font units).

    ``font``: that file already open (:func:`decoded_sfnt`), read instead of
    decoding the file again; the facts are the same.  A template's facts with
    those of its other subsets: :func:`.extended.template_facts`."""
    if font is None:
        font = TTFont(str(path), lazy=True)
    return _read_facts(font, chars, cap_height)


def _read_facts(font: TTFont, chars: str, cap_height: float) -> dict:
    cmap = font.getBestCmap() or {}
    scale = 1.0 / float(cap_height)
    chars_of: dict[str, list[str]] = {}
    for ch in chars:
        name = cmap.get(ord(ch))
        if name is not None:
            chars_of.setdefault(name, []).append(ch)
    os2 = font.get("OS/2", None)
    post = font.get("post", None)
    return {
        "chars": "".join(ch for ch in chars if ord(ch) in cmap),
        "kerning": _kerning(font, chars_of, scale),
        "marks": _marks(font, cmap, chars, scale),
        "pieces": _pieces(font, cmap, scale),
        "superiors": _superiors(font, cmap, scale),
        "weight_class": int(os2.usWeightClass) if os2 is not None else 400,
        "width_class": int(os2.usWidthClass) if os2 is not None else 5,
        "italic_angle": float(post.italicAngle) if post is not None else 0.0,
    }
