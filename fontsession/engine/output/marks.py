"""Mark attachment: where combining marks sit on letters (:func:`anchors`), and the ``mark`` and
``mkmk`` lookups (:func:`mark_lookups`), the ``GDEF`` table (:func:`build_gdef`) and the UFO's
feature text and anchors (:func:`mark_feature`, :func:`ufo_anchors`) that say so.

What is written follows ufo2ft's mark feature writer (the model; none of its code):

* every combining mark has one attachment anchor, ``_top`` style, in one class
  (:data:`CLASSES`: ``top``, ``bottom``, ``cedilla``, ``ogonek``, ``topright``): for a mark above
  the middle of its ink's bottom, for a mark below the middle of its ink's top;
* every letter has one anchor per class (``top`` …), where that class's marks attach;
* one ``mark`` lookup (mark-to-base) holds all the classes; one ``mkmk`` lookup (mark-to-mark)
  per class whose marks stack (``top``, ``bottom``), each with a mark filtering set of that
  class's marks, so that ``o`` + U+0308 + U+0327 + U+0301 stacks the acute on the diaeresis and
  the cedilla stays under the ``o``;
* ``GDEF`` classes the glyphs: combining marks 3, every other glyph with a character 1.

The anchors come from the same blend of the templates' placements as the precomposed letters
(:func:`~.typesetting.blend_marks`), so that ``a`` + U+0301 sets as ``á`` does: the placements
of a class (each the offset of a mark from its base's ink) are split into a term per letter and
a term per mark (:func:`split_offsets`, least squares); a letter's anchor is its ink's top
(bottom) centre moved by its term, a mark's anchor the middle of its ink's bottom (top) moved
back by its own.  A letter no template builds on takes the mean term of the letters of its case
(from the ink's centre; from its right edge for the marks that hang right, ``ogonek`` and
``topright``), else the :data:`~.typesetting.DEFAULT_GAP` centred.

Pure: no store, no files.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from fontTools.misc.roundTools import otRound

from fontsession.engine.glyphs.font_facts import ACCENT_MARKS, BELOW
from fontsession.engine.output.spec import GlyphShape

__all__ = [
    "CLASSES",
    "STACKING",
    "anchors",
    "build_gdef",
    "mark_class",
    "mark_feature",
    "mark_lookups",
    "split_offsets",
    "ufo_anchors",
]

#: The anchor classes, in the order the ``mark`` lookup numbers them.
CLASSES = ("top", "bottom", "cedilla", "ogonek", "topright")
#: The classes whose marks stack on one another (``mkmk``).
STACKING = ("top", "bottom")
#: Classes placed from the base's right edge rather than its centre (they hang right).
_FROM_RIGHT = frozenset({"ogonek", "topright"})
_BELOW_CLASSES = frozenset({"bottom", "cedilla", "ogonek"})

_CEDILLA = "\u00b8"
_OGONEK = "\u02db"
_TOPRIGHT = "\u0315"
_DOTLESS = {"\u0131": "i", "\u0237": "j"}


def mark_class(spacing: str) -> str:
    """The anchor class of a mark drawn with the spacing mark ``spacing``."""
    if spacing == _CEDILLA:
        return "cedilla"
    if spacing == _OGONEK:
        return "ogonek"
    if spacing == _TOPRIGHT:
        return "topright"
    return "bottom" if spacing in BELOW else "top"


Box = tuple[float, float, float, float]
Anchor = tuple[str, str, float, float]


def split_offsets(
    rows: list[tuple[str, str, float, float]],
) -> tuple[dict[str, tuple[float, float]], dict[str, tuple[float, float]], float]:
    """``(base terms, mark terms, residual)`` of the offsets ``rows`` — ``(base, mark, dx, dy)``
    of one anchor class, one per accented letter — written as a base's term plus a mark's,
    ``(dx, dy) ≈ base[b] + mark[m]``, in the least-squares sense, the marks' terms centred
    (their mean over the rows is zero); ``residual`` the largest distance of a row from its
    fit.  An anchor holds one point per base and one per mark: this is the nearest a base with
    a combining mark comes to its precomposed letter (a grave and an acute over one ``a``
    differ, and so do they over every other letter)."""
    bases = sorted({r[0] for r in rows})
    marks = sorted({r[1] for r in rows})
    if not rows:
        return {}, {}, 0.0
    bi = {b: k for k, b in enumerate(bases)}
    mi = {m: len(bases) + k for k, m in enumerate(marks)}
    a = np.zeros((len(rows) + 1, len(bases) + len(marks)))
    rhs = np.zeros((len(rows) + 1, 2))
    for k, (b, m, dx, dy) in enumerate(rows):
        a[k, bi[b]] = a[k, mi[m]] = 1.0
        rhs[k] = dx, dy
    for m, col in mi.items():  # the gauge: the marks' terms average zero over the rows
        a[-1, col] = sum(1.0 for r in rows if r[1] == m) / len(rows)
    sol, *_ = np.linalg.lstsq(a, rhs, rcond=None)
    fit = a[:-1] @ sol
    residual = float(np.max(np.linalg.norm(fit - rhs[:-1], axis=1)))
    return (
        {b: (float(sol[k, 0]), float(sol[k, 1])) for b, k in bi.items()},
        {m: (float(sol[k, 0]), float(sol[k, 1])) for m, k in mi.items()},
        residual,
    )


def anchors(
    shapes: Mapping[str, GlyphShape],
    placements: Mapping[str, tuple[str, str, float, float]],
    cap_height: float,
    bounds: Callable[[GlyphShape], Box | None],
) -> tuple[tuple[Anchor, ...], tuple[Anchor, ...], tuple[Anchor, ...]]:
    """``(marks, bases, mark_bases)`` of the font ``shapes`` (its final glyphs, font units):

    * ``marks``: ``(combining char, class, x, y)``, every combining mark's attachment point;
    * ``bases``: ``(letter, class, x, y)``, the points the marks of each class attach to;
    * ``mark_bases``: ``(combining char, class, x, y)``, the points on a mark the next mark of
      its class attaches to (stacked marks: ``o`` + U+0308 + U+0301).

    ``placements``: :func:`~.typesetting.blend_marks` (cap heights); ``bounds(shape)``: a
    glyph's ink box, composites included.  The combining marks are the glyphs of ``shapes``
    that :data:`~fontsession.engine.glyphs.font_facts.ACCENT_MARKS` names, the letters every
    other alphabetic glyph with an advance.  The placements of each class are split into a
    term per base and one per mark (:func:`split_offsets`): the base's term moves its anchor
    from its ink's top (bottom) centre, the mark's moves the mark's anchor the other way."""
    from fontsession.engine.output.typesetting import DEFAULT_GAP, OGONEK_PLACEMENT

    combining: dict[str, tuple[str, str, Box]] = {}
    for ch, spacing in ACCENT_MARKS.items():
        if ch in shapes:
            box = bounds(shapes[ch])
            if box is not None:
                combining[ch] = (mark_class(spacing), spacing, box)
    if not combining:
        return (), (), ()
    used = {cls for cls, _, _ in combining.values()}
    boxes: dict[str, Box | None] = {}

    def box_of(ch: str) -> Box | None:
        if ch not in boxes:
            boxes[ch] = bounds(shapes[ch]) if ch in shapes else None
        return boxes[ch]

    # the blended offsets (cap heights) by class: dx from the base's ink centre (from its right
    # edge for the classes that hang right), dy from its top (bottom)
    rows: dict[str, list[tuple[str, str, float, float]]] = {}
    spacing_marks = set(ACCENT_MARKS.values())
    for base, mark, dx, dy in placements.values():
        if mark not in spacing_marks:  # ŀ's middle dot: no combining mark sets like it
            continue
        cls = mark_class(mark)
        if cls in _FROM_RIGHT:
            bb = box_of(base)
            if bb is None:
                continue
            dx -= 0.5 * (bb[2] - bb[0]) / cap_height
        rows.setdefault(cls, []).append((base, mark, float(dx), float(dy)))
        if base in _DOTLESS:  # í's placement is i's too: over its dot, the same gap above
            rows[cls].append((_DOTLESS[base], mark, float(dx), float(dy)))
    base_terms, mark_terms = {}, {}
    for cls, got in rows.items():
        b, m, _residual = split_offsets(got)
        base_terms[cls], mark_terms[cls] = b, m

    marks, bases, mark_bases = [], [], []
    for ch, (cls, spacing, box) in combining.items():
        mx, my = mark_terms.get(cls, {}).get(spacing, (0.0, 0.0))
        cx = 0.5 * (box[0] + box[2])
        below = cls in _BELOW_CLASSES
        marks.append((ch, cls, cx - mx * cap_height, (box[3] if below else box[1]) - my * cap_height))
        if cls in STACKING:
            gaps = [abs(r[3]) for r in rows.get(cls, ())]
            gap = max(float(np.median(gaps)) if gaps else DEFAULT_GAP, 0.25 * DEFAULT_GAP) * cap_height
            mark_bases.append((ch, cls, cx, box[1] - gap if below else box[3] + gap))
    defaults = {"top": (0.0, DEFAULT_GAP), "bottom": (0.0, -DEFAULT_GAP), "cedilla": (0.0, 0.0)}
    defaults.update({"ogonek": OGONEK_PLACEMENT, "topright": (DEFAULT_GAP, -DEFAULT_GAP)})
    by_case: dict[tuple[str, bool], tuple[float, float]] = {}
    for cls, terms in base_terms.items():
        for upper in (False, True):
            got = [v for b, v in terms.items() if b.isupper() == upper]
            if got:
                by_case[(cls, upper)] = (float(np.mean([v[0] for v in got])), float(np.mean([v[1] for v in got])))
    for ch, g in shapes.items():
        if not ch.isalpha() or ch in combining or g.advance <= 0:
            continue
        box = box_of(ch)
        if box is None:
            continue
        for cls in CLASSES:
            if cls not in used:
                continue
            got = base_terms.get(cls, {}).get(ch)
            if got is None:
                got = by_case.get((cls, ch.isupper())) or by_case.get((cls, not ch.isupper())) or defaults[cls]
            dx, dy = got
            x = (box[2] if cls in _FROM_RIGHT else 0.5 * (box[0] + box[2])) + dx * cap_height
            y = (box[1] if cls in _BELOW_CLASSES else box[3]) + dy * cap_height
            bases.append((ch, cls, x, y))
    return tuple(marks), tuple(bases), tuple(mark_bases)


def _named(entries, cmap: Mapping[int, str]):
    """``(glyph name, class, x, y)`` of the entries whose character ``cmap`` maps and whose
    class is one of :data:`CLASSES`."""
    for ch, cls, x, y in entries:
        if isinstance(ch, str) and len(ch) == 1 and ord(ch) in cmap and cls in CLASSES:
            yield cmap[ord(ch)], cls, otRound(float(x)), otRound(float(y))


def _attachment(spec, cmap: Mapping[int, str]):
    """``(marks, bases, stacks)`` of the spec by glyph name: ``{mark: (class, (x, y))}``,
    ``{base: {class: (x, y)}}`` (only classes some mark has), ``{class: {mark: (x, y)}}``
    (only stacking classes, only marks of that class)."""
    marks = {name: (cls, (x, y)) for name, cls, x, y in _named(spec.marks, cmap)}
    present = {cls for cls, _ in marks.values()}
    bases: dict[str, dict[str, tuple[int, int]]] = {}
    for name, cls, x, y in _named(spec.bases, cmap):
        if name not in marks and cls in present:
            bases.setdefault(name, {})[cls] = (x, y)
    stacks: dict[str, dict[str, tuple[int, int]]] = {}
    for name, cls, x, y in _named(spec.mark_bases, cmap):
        if name in marks and marks[name][0] == cls and cls in STACKING:
            stacks.setdefault(cls, {})[name] = (x, y)
    return marks, bases, stacks


def mark_glyphs(spec, cmap: Mapping[int, str]) -> set[str]:
    """The names of the spec's combining marks (GDEF class 3)."""
    return {name for name, _cls, _x, _y in _named(spec.marks, cmap)}


def mark_lookups(spec, cmap: Mapping[int, str], font) -> list[tuple[str, object]]:
    """``[(feature tag, otTables.Lookup), …]``: the ``mark`` lookup (mark-to-base, every class)
    and one ``mkmk`` lookup (mark-to-mark) per stacking class, filtered to that class's marks
    (mark filtering set ``k`` for the ``k``-th stacking class present, as :func:`build_gdef`
    numbers them), built with fontTools' otlLib builders for the TTFont ``font`` (its glyph
    order); empty when the spec has no marks or no letter to put them on."""
    from fontTools.otlLib.builder import MarkBasePosBuilder, MarkMarkPosBuilder, buildAnchor

    marks, bases, stacks = _attachment(spec, cmap)
    if not marks or not bases:
        return []
    mark2base = MarkBasePosBuilder(font, None)
    for name, (cls, (x, y)) in marks.items():
        mark2base.marks[name] = (cls, buildAnchor(x, y))
    for name, by_class in bases.items():
        mark2base.bases[name] = {cls: buildAnchor(x, y) for cls, (x, y) in by_class.items()}
    out = [("mark", mark2base.build())]
    for k, cls in enumerate(c for c in STACKING if c in stacks):
        mkmk = MarkMarkPosBuilder(font, None)
        for name, (c, (x, y)) in marks.items():
            if c == cls:
                mkmk.marks[name] = (cls, buildAnchor(x, y))
        for name, (x, y) in stacks[cls].items():
            mkmk.baseMarks[name] = {cls: buildAnchor(x, y)}
        mkmk.lookupflag = 0x0010  # UseMarkFilteringSet
        mkmk.markFilterSet = k
        out.append(("mkmk", mkmk.build()))
    return out


def filtering_sets(spec, cmap: Mapping[int, str]) -> list[list[str]]:
    """The mark filtering sets of :func:`mark_lookups`' ``mkmk`` lookups: per stacking class
    present, the names of its marks."""
    marks, bases, stacks = _attachment(spec, cmap)
    if not marks or not bases:
        return []
    return [sorted(n for n, (c, _) in marks.items() if c == cls) for cls in STACKING if cls in stacks]


def build_gdef(cmap: Mapping[int, str], marks: set[str], sets: list[list[str]], glyph_map: Mapping[str, int]):
    """A ``GDEF`` table (version 1.2) classing every glyph with a character — the combining
    marks ``marks`` as marks (3), every other one as a base (1): what shapers need to skip and
    stack marks, and FontBakery checks — with the mark filtering sets ``sets``."""
    from fontTools.otlLib.builder import buildMarkGlyphSetsDef
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import otTables as ot

    class_def = ot.GlyphClassDef()
    class_def.classDefs = {name: 3 if name in marks else 1 for name in set(cmap.values())}
    gdef = ot.GDEF()
    gdef.Version = 0x00010002 if sets else 0x00010000
    gdef.GlyphClassDef = class_def
    gdef.AttachList = None
    gdef.LigCaretList = None
    gdef.MarkAttachClassDef = None
    if sets:
        gdef.MarkGlyphSetsDef = buildMarkGlyphSetsDef(sets, dict(glyph_map))
    table = newTable("GDEF")
    table.table = gdef
    return table


def mark_feature(spec, cmap: Mapping[int, str]) -> str:
    """The spec's mark attachment as feaLib text (a UFO's ``features.fea``): mark classes,
    a ``GDEF`` table block, the ``mark`` feature and the ``mkmk`` feature with a lookup per
    stacking class — the same attachments, lookups and glyph classes as the binary fonts'
    (:func:`mark_lookups`, :func:`build_gdef`); empty without marks."""
    marks, bases, stacks = _attachment(spec, cmap)
    if not marks or not bases:
        return ""
    lines = [
        f"markClass {name} <anchor {x} {y}> @MC_{cls};"
        for cls in CLASSES
        for name, (c, (x, y)) in sorted(marks.items())
        if c == cls
    ]
    others = sorted(set(cmap.values()) - set(marks))
    lines += [
        f"@GDEF_bases = [{' '.join(others)}];",
        f"@GDEF_marks = [{' '.join(sorted(marks))}];",
        "table GDEF {",
        "    GlyphClassDef @GDEF_bases, , @GDEF_marks, ;",
        "} GDEF;",
        "",
        "feature mark {",
        "    lookup mark2base {",
    ]
    for name, by_class in bases.items():
        parts = " ".join(f"<anchor {x} {y}> mark @MC_{cls}" for cls, (x, y) in sorted(by_class.items(), key=_rank))
        lines.append(f"        pos base {name} {parts};")
    lines += ["    } mark2base;", "} mark;"]
    if stacks:
        lines += ["", "feature mkmk {"]
        for cls in STACKING:
            if cls not in stacks:
                continue
            members = sorted(n for n, (c, _) in marks.items() if c == cls)
            lines += [
                f"    lookup mark2mark_{cls} {{",
                f"        @MFS_mark2mark_{cls} = [{' '.join(members)}];",
                f"        lookupflag UseMarkFilteringSet @MFS_mark2mark_{cls};",
            ]
            for name, (x, y) in sorted(stacks[cls].items()):
                lines.append(f"        pos mark {name} <anchor {x} {y}> mark @MC_{cls};")
            lines.append(f"    }} mark2mark_{cls};")
        lines.append("} mkmk;")
    return "\n".join(lines) + "\n"


def _rank(item) -> int:
    return CLASSES.index(item[0])


def ufo_anchors(spec, cmap: Mapping[int, str]) -> dict[str, list[tuple[str, int, int]]]:
    """glyph name → its anchors as a UFO names them (``top`` on a letter and on a mark the next
    one stacks on, ``_top`` on a mark), for font editors and ufo2ft."""
    marks, bases, stacks = _attachment(spec, cmap)
    out: dict[str, list[tuple[str, int, int]]] = {}
    for name, by_class in bases.items():
        out.setdefault(name, []).extend((cls, x, y) for cls, (x, y) in sorted(by_class.items(), key=_rank))
    for name, (cls, (x, y)) in marks.items():
        out.setdefault(name, []).append((f"_{cls}", x, y))
    for cls, members in stacks.items():
        for name, (x, y) in members.items():
            out.setdefault(name, []).append((cls, x, y))
    return out
