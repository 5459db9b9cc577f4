"""Mark attachment: where combining marks sit on letters (:func:`anchors`) and the ``mark`` and
``mkmk`` lookups and ``GDEF`` glyph classes that say so (:func:`mark_lookups`, :func:`build_gdef`,
:func:`mark_feature` for a UFO's ``features.fea``).

What the lookups hold follows ufo2ft's mark feature writer (the model; none of its code): each
combining mark has one anchor per class it belongs to (``_top``: the middle of its ink's
bottom; ``_bottom``, ``_ogonek``: the middle of its ink's top), each base letter one anchor per
class, and each mark an anchor for the marks stacked on it (``mkmk``).  The base anchors come
from the same blend of the templates' placements as the precomposed letters
(:func:`~.typesetting.blend_marks`): a base's anchor of a class is its ink's top (bottom) centre
moved by the mean blended offset of the accented letters built on it with marks of that class,
so that ``a`` + U+0301 sets as ``á`` does.  A base no template builds on takes the mean offset
of all the letters (capitals or lowercase, as it is) of that class, else is centred
:data:`~.typesetting.DEFAULT_GAP` above (below).

Pure: no store, no files.
"""

from __future__ import annotations

import numpy as np

from fontsession.engine.glyphs.font_facts import ACCENT_MARKS, BELOW
from fontsession.engine.output.spec import GlyphShape

__all__ = ["CLASSES", "anchors", "build_gdef", "mark_class", "mark_feature", "mark_lookups"]

#: The anchor classes, in lookup order.
CLASSES = ("top", "bottom", "ogonek", "topright")

_OGONEK = "\u02db"
_TOPRIGHT = "\u0315"


def mark_class(spacing: str) -> str:
    """The anchor class of a mark drawn with the spacing mark ``spacing``."""
    if spacing == _OGONEK:
        return "ogonek"
    if spacing == _TOPRIGHT:
        return "topright"
    return "bottom" if spacing in BELOW else "top"


def anchors(
    shapes: dict[str, GlyphShape],
    placements: dict[str, tuple[str, str, float, float]],
    cap_height: float,
    bounds,
) -> tuple[tuple, tuple, tuple]:
    """``(marks, bases, mark_bases)`` of the font ``shapes`` (its final glyphs, font units):

    * ``marks``: ``(combining char, class, x, y)``, every combining mark's attachment point;
    * ``bases``: ``(letter, class, x, y)``, the points the marks of each class attach to;
    * ``mark_bases``: ``(combining char, class, x, y)``, the points on a mark the next mark of
      its class attaches to (stacked marks: ``o`` + U+0308 + U+0301).

    ``placements``: :func:`~.typesetting.blend_marks`; ``bounds(shape)``: a glyph's ink box
    (composites included)."""
    from fontsession.engine.output.typesetting import DEFAULT_GAP

    combining = {}
    for ch, spacing in ACCENT_MARKS.items():
        if ch in shapes:
            box = bounds(shapes[ch])
            if box is not None:
                combining[ch] = (mark_class(spacing), box)
    if not combining:
        return (), (), ()
    used = {cls for cls, _ in combining.values()}
    # the blended offsets, by base letter and class, and by class and case
    by_base: dict[tuple[str, str], list] = {}
    by_case: dict[tuple[str, bool], list] = {}
    for _ch, (base, mark, dx, dy) in placements.items():
        cls = mark_class(mark)
        key = {"\u0131": "i", "\u0237": "j"}.get(base, base)
        by_base.setdefault((key, cls), []).append((dx, dy))
        if base in ("\u0131", "\u0237"):
            by_base.setdefault((base, cls), []).append((dx, dy))
        by_case.setdefault((cls, base.isupper()), []).append((dx, dy))
    marks, bases, mark_bases = [], [], []
    for ch, (cls, box) in combining.items():
        cx = 0.5 * (box[0] + box[2])
        below = cls in ("bottom", "ogonek")
        marks.append((ch, cls, cx, box[3] if below else box[1]))
        if cls in ("top", "bottom"):
            gaps = [dy for (_b, c), v in by_base.items() if c == cls for _dx, dy in v]
            gap = abs(float(np.median(gaps))) if gaps else DEFAULT_GAP
            gap = max(gap, 0.25 * DEFAULT_GAP) * cap_height
            mark_bases.append((ch, cls, cx, box[1] - gap if below else box[3] + gap))
    for ch, g in shapes.items():
        if not ch.isalpha() or ch in combining or g.advance <= 0:
            continue
        box = bounds(g)
        if box is None:
            continue
        cx = 0.5 * (box[0] + box[2])
        for cls in CLASSES:
            if cls not in used:
                continue
            got = by_base.get((ch, cls))
            if got is None and cls == "topright":
                continue  # only the letters the templates give a vertical caron
            if got is None:
                got = by_case.get((cls, ch.isupper()))
            below = cls in ("bottom", "ogonek")
            if got:
                dx, dy = (float(np.mean([v[k] for v in got])) for k in (0, 1))
            else:
                dx, dy = 0.0, (-1.0 if below else 1.0) * DEFAULT_GAP
            if cls == "topright":
                # the vertical caron's placement is its ink centre's: its anchor sits on that
                # mark's attachment point, the middle of its ink's bottom
                bases.append((ch, cls, cx + dx * cap_height, box[3] + dy * cap_height))
                continue
            y = (box[1] + dy * cap_height) if below else (box[3] + dy * cap_height)
            bases.append((ch, cls, cx + dx * cap_height, y))
    return tuple(marks), tuple(bases), tuple(mark_bases)


def _anchor(x: float, y: float):
    from fontTools.misc.roundTools import otRound
    from fontTools.otlLib.builder import buildAnchor

    return buildAnchor(otRound(x), otRound(y))


def mark_lookups(spec, cmap: dict[int, str], glyph_map: dict[str, int]) -> list[tuple[str, object]]:
    """``[(feature tag, otTables.Lookup), …]``: one ``mark`` lookup (mark-to-base) and one ``mkmk``
    lookup (mark-to-mark) from the spec's anchors, for the glyphs ``cmap`` names; empty when it
    has no marks."""
    from fontTools.otlLib.builder import buildLookup, buildMarkBasePosSubtable
    from fontTools.ttLib.tables import otTables as ot

    def name(ch):
        return cmap.get(ord(ch)) if isinstance(ch, str) and len(ch) == 1 else None

    marks = {}
    for ch, cls, x, y in spec.marks:
        if name(ch) is not None and cls in CLASSES:
            marks[name(ch)] = (CLASSES.index(cls), _anchor(x, y))
    if not marks:
        return []
    present = {c for c, _ in marks.values()}
    bases: dict[str, dict] = {}
    for ch, cls, x, y in spec.bases:
        n = name(ch)
        if n is not None and n not in marks and cls in CLASSES and CLASSES.index(cls) in present:
            bases.setdefault(n, {})[CLASSES.index(cls)] = _anchor(x, y)
    out = []
    if bases:
        # one class numbering for the subtable: the classes its marks use, from 0
        order = sorted(present)
        renum = {c: k for k, c in enumerate(order)}
        sub = buildMarkBasePosSubtable(
            {m: (renum[c], a) for m, (c, a) in marks.items()},
            {b: {renum[c]: a for c, a in anchors_.items()} for b, anchors_ in bases.items()},
            glyph_map,
        )
        out.append(("mark", buildLookup([sub], table="GPOS")))
    stack: dict[str, dict] = {}
    for ch, cls, x, y in spec.mark_bases:
        n = name(ch)
        if n in marks and cls in CLASSES:
            stack.setdefault(n, {})[CLASSES.index(cls)] = _anchor(x, y)
    if stack:
        used = sorted({c for a in stack.values() for c in a})
        renum = {c: k for k, c in enumerate(used)}
        mark1 = {m: (renum[c], a) for m, (c, a) in marks.items() if c in renum}
        base = buildMarkBasePosSubtable(mark1, {m: {renum[c]: a for c, a in v.items()} for m, v in stack.items()}, glyph_map)
        sub = ot.MarkMarkPos()
        sub.Format = 1
        sub.Mark1Coverage = base.MarkCoverage
        sub.Mark2Coverage = base.BaseCoverage
        sub.ClassCount = base.ClassCount
        sub.Mark1Array = base.MarkArray
        sub.Mark2Array = ot.Mark2Array()
        records = []
        for rec in base.BaseArray.BaseRecord:
            r = ot.Mark2Record()
            r.Mark2Anchor = rec.BaseAnchor
            records.append(r)
        sub.Mark2Array.Mark2Record = records
        sub.Mark2Array.Mark2Count = len(records)
        lookup = buildLookup([sub], table="GPOS")
        out.append(("mkmk", lookup))
    return out


def lookup_data(lookup, font) -> bytes:
    """A lookup compiled on its own: its bytes, offsets relative to its own start (what a
    ``LookupList`` points at)."""
    from fontTools.ttLib.tables.otBase import OTTableWriter

    writer = OTTableWriter(tableTag="GPOS")
    lookup.compile(writer, font)
    return writer.getAllData()


def build_gdef(cmap: dict[int, str], mark_names: set[str]):
    """A ``GDEF`` table classing every glyph with a character: the combining marks
    ``mark_names`` as marks (3), every other one as a base (1) — what shapers need to skip and
    stack marks (and FontBakery checks)."""
    from fontTools.otlLib.builder import buildClassDef
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import otTables as ot

    classes = {}
    for name in set(cmap.values()):
        classes[name] = 3 if name in mark_names else 1
    gdef = ot.GDEF()
    gdef.Version = 0x00010000
    gdef.GlyphClassDef = buildClassDef(classes)
    gdef.AttachList = None
    gdef.LigCaretList = None
    gdef.MarkAttachClassDef = None
    table = newTable("GDEF")
    table.table = gdef
    return table


def mark_feature(spec, cmap: dict[int, str]) -> str:
    """The ``mark`` and ``mkmk`` features of the spec's anchors as feaLib text (a UFO's
    ``features.fea``), the same attachments as :func:`mark_lookups`."""
    from fontTools.misc.roundTools import otRound

    def name(ch):
        return cmap.get(ord(ch)) if isinstance(ch, str) and len(ch) == 1 else None

    lines = []
    marks = {}
    for ch, cls, x, y in spec.marks:
        if name(ch) is not None:
            marks[name(ch)] = cls
            lines.append(f"markClass {name(ch)} <anchor {otRound(x)} {otRound(y)}> @mark_{cls};")
    if not marks:
        return ""
    classes = set(marks.values())
    body = []
    for ch, cls, x, y in spec.bases:
        if name(ch) is not None and name(ch) not in marks and cls in classes:
            body.append(f"    pos base {name(ch)} <anchor {otRound(x)} {otRound(y)}> mark @mark_{cls};")
    lines += ["feature mark {", *body, "} mark;"]
    body = []
    for ch, cls, x, y in spec.mark_bases:
        if name(ch) in marks and cls in classes:
            body.append(f"    pos mark {name(ch)} <anchor {otRound(x)} {otRound(y)}> mark @mark_{cls};")
    if body:
        lines += ["feature mkmk {", *body, "} mkmk;"]
    return "\n".join(lines) + "\n"
