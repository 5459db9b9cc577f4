"""The facts of a template's other subsets (its latin-ext file), and the bars of ``Ł Đ Ħ Ŧ``.

A Fontsource package ships each font in subsets: the template is its latin
subset, and the latin-ext subset of the same instance holds the Latin
Extended-A letters, mostly as components of a base glyph (which the subset
keeps, often unmapped) and a mark glyph (``˘ ˙ ˛`` unmapped too).  What
:func:`ext_facts` reads from such a file, in the main file's cap-height
units, adds to the main file's facts (:func:`~.font_facts.read_font_facts`):

``marks``
    as the main file's: ``{accented char: [base, mark, dx, dy]}``, the base
    glyph found among the components by name or, in a subset without
    glyph names, by its ink box (the main file's base glyph's);
``outlines``
    the outlines a generated font borrows: the marks without a skeleton
    model (:data:`~.font_facts.MARK_SOURCES`) and the letters of the output
    set that are neither modelled nor composed (``ŋ ĸ ſ`` …);
``chars``
    the characters the file maps, and the marks it has an outline of.

:func:`bars` reads, from any file, where the bar of a barred letter
(:data:`~.font_facts.BARRED`) crosses its base: the barred glyph minus its
base glyph (aligned on the base's ink low on the stem), as ends relative to
the base's ink box and a vertical thickness.

Pure: reads the fonts it is given.
"""

from __future__ import annotations

from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen

from fontsession.engine.glyphs.font_facts import (
    BARRED,
    BELOW,
    MARK_SOURCES,
    _mark_contours_bounds,
    decompose,
    read_font_facts,
)

__all__ = ["bars", "ext_facts", "mark_glyphs", "subset_source", "template_facts"]

#: Ink boxes within this many font units are the same glyph's.
SAME_BOX = 1.5
#: Height (share of the base's ink height) where a barred letter is aligned
#: on its base: above serifs, below every bar.
ALIGN_AT = 0.15


def _box(glyph_set, name: str, memo: dict):
    if name not in memo:
        pen = BoundsPen(glyph_set)
        try:
            glyph_set[name].draw(pen)
            memo[name] = pen.bounds
        except Exception:  # a broken glyph has no box
            memo[name] = None
    return memo[name]


def _same(a, b) -> bool:
    return a is not None and b is not None and max(abs(x - y) for x, y in zip(a, b)) <= SAME_BOX


def _split_composite(glyf, glyph_set, name: str, base_name: str | None, base_box, memo: dict):
    """``(base component, other components)`` of a composite glyph, the base
    found by name or by its ink box; None when it has no such one component."""
    glyph = glyf[name]
    if not glyph.isComposite():
        return None
    comps = list(glyph.components)
    base = [c for c in comps if base_name is not None and c.glyphName == base_name]
    if len(base) != 1:
        base = [c for c in comps if _same(_box(glyph_set, c.glyphName, memo), base_box)]
    if len(base) != 1:
        return None
    return base[0], [c for c in comps if c is not base[0]]


def _moved(box, dx: float, dy: float):
    return None if box is None else (box[0] + dx, box[1] + dy, box[2] + dx, box[3] + dy)


def _calls(glyph_set, name: str, scale: float, dx: float = 0.0) -> list | None:
    """The glyph ``name`` drawn out, overlaps removed, in cap units, as JSON-able pen calls."""
    from fontsession.engine.glyphs.outline import _remove_overlaps

    rec = DecomposingRecordingPen(glyph_set, skipMissingComponents=True, reverseFlipped=True)
    try:
        glyph_set[name].draw(rec)
        commands = _remove_overlaps(rec.value)
    except Exception:
        return None
    if not commands:
        return None
    return [[op, [[round((x + dx) * scale, 5), round(y * scale, 5)] for x, y in pts]] for op, pts in commands]


def template_facts(path, chars: str, cap_height: float, font=None, ext=(), borrowed: str = "") -> dict:
    """A template's facts (:func:`~.font_facts.read_font_facts` of its file at ``path``, ``font``
    that file already open) with those of its other subsets ``ext`` (their paths, or those
    already open as TTFonts): their facts (:func:`ext_facts`) for the characters the file lacks,
    ``borrowed`` the characters whose outlines are kept from them — a subset that cannot be read
    adds nothing — and ``bars``, the barred letters' bars (:func:`bars`) from whichever file maps
    them."""
    from fontTools.ttLib import TTFont

    if font is None:
        font = TTFont(str(path), lazy=True)
    facts = read_font_facts(path, chars, cap_height, font)
    others = []
    for other in ext:
        try:
            sub = other if isinstance(other, TTFont) else TTFont(str(other), lazy=True)
            got = ext_facts(sub, font, chars, cap_height, borrowed)
        except Exception:  # an unreadable subset: the main file's facts stand
            continue
        others.append(sub)
        facts["chars"] += "".join(c for c in got["chars"] if c not in facts["chars"])
        facts["marks"].update({k: v for k, v in got["marks"].items() if k not in facts["marks"]})
        facts.setdefault("outlines", {}).update(got["outlines"])
    try:
        facts["bars"] = bars([font, *others], font, cap_height, chars)
    except Exception:
        facts["bars"] = {}
    return facts


def _base_finder(font, main):
    """``base_of(char)``: (glyph name in ``font`` or None, ink box in ``font``'s units) of a base
    letter, from ``font`` where it maps it, else from ``main`` (the same design and units)."""
    cmap, main_cmap = font.getBestCmap() or {}, main.getBestCmap() or {}
    glyph_set, main_set = font.getGlyphSet(), main.getGlyphSet()
    memo: dict = {}
    main_memo: dict = {}

    def base_of(base: str):
        if ord(base) in cmap:
            return cmap[ord(base)], _box(glyph_set, cmap[ord(base)], memo)
        if ord(base) in main_cmap:
            return None, _box(main_set, main_cmap[ord(base)], main_memo)
        return None, None

    return base_of, memo


def mark_glyphs(font, main, cap_height: float) -> dict[str, str]:
    """``{mark: glyph name}`` in ``font`` (a TTFont, another subset of ``main``) of the marks of
    :data:`~.font_facts.MARK_SOURCES` that ``main`` does not map: the glyph ``font`` maps the mark
    to, else the mark component of the first letter of the mark's sources that ``font`` builds
    from a base and one mark."""
    cmap, main_cmap = font.getBestCmap() or {}, main.getBestCmap() or {}
    base_of, memo = _base_finder(font, main)
    wanted = "".join(c for m, cs in MARK_SOURCES.items() if ord(m) not in main_cmap for c in cs)
    _marks, names = _placements(font, wanted, cap_height, main_cmap, base_of, memo)
    out = {}
    for mark, sources in MARK_SOURCES.items():
        if ord(mark) in main_cmap:
            continue
        name = cmap.get(ord(mark)) or next((names[c] for c in sources if c in names), None)
        if name is not None:
            out[mark] = name
    return out


def ext_facts(font, main, chars: str, cap_height: float, borrowed: str) -> dict:
    """The facts of ``font`` (a TTFont: another subset of the TTFont ``main``)
    for the characters ``chars`` that ``main`` does not map; ``borrowed``:
    the characters a generated font takes as drawn (their outlines are kept)."""
    scale = 1.0 / float(cap_height)
    cmap = font.getBestCmap() or {}
    main_cmap = main.getBestCmap() or {}
    glyph_set = font.getGlyphSet()
    hmtx = font["hmtx"].metrics if "hmtx" in font else {}
    base_of, memo = _base_finder(font, main)
    marks, mark_names = _placements(font, chars, cap_height, main_cmap, base_of, memo)

    outlines: dict = {}
    for mark, sources in MARK_SOURCES.items():
        if ord(mark) in main_cmap or mark not in borrowed:
            continue
        name = cmap.get(ord(mark)) or next((mark_names[c] for c in sources if c in mark_names), None)
        calls = None if name is None else _calls(glyph_set, name, scale)
        if calls:
            outlines[mark] = [round(float(hmtx.get(name, (0, 0))[0]) * scale, 5), calls]
    for ch in borrowed:
        name = cmap.get(ord(ch))
        if name is None or ord(ch) in main_cmap or ch in outlines:
            continue
        calls = _calls(glyph_set, name, scale)
        if calls:
            outlines[ch] = [round(float(hmtx.get(name, (0, 0))[0]) * scale, 5), calls]
    have = "".join(ch for ch in chars if ord(ch) in cmap and ord(ch) not in main_cmap)
    have += "".join(m for m in outlines if m not in have)
    return {"chars": have, "marks": marks, "outlines": outlines}


def _placements(font, chars: str, cap_height: float, main_cmap, base_of, memo) -> tuple[dict, dict]:
    """``(marks, mark_names)``: the placement facts of the accented letters of ``chars`` that
    ``font`` maps and ``main_cmap`` does not, and the glyph name of each one's mark component."""
    scale = 1.0 / float(cap_height)
    cmap = font.getBestCmap() or {}
    glyph_set = font.getGlyphSet()
    glyf = font.get("glyf", None)
    marks: dict = {}
    mark_names: dict[str, str] = {}
    for ch in chars:
        parts = decompose(ch)
        name = cmap.get(ord(ch))
        if parts is None or name is None or ord(ch) in main_cmap:
            continue
        base, mark = parts
        base_name, bb = base_of(base)
        if bb is None:
            continue
        split = _split_composite(glyf, glyph_set, name, base_name, bb, memo) if glyf is not None else None
        if split is not None:
            b, others = split
            if len(others) != 1:
                continue
            bb = _moved(_box(glyph_set, b.glyphName, memo), b.x, b.y)
            m = others[0]
            mb = _moved(_box(glyph_set, m.glyphName, memo), m.x, m.y)
            mark_names[ch] = m.glyphName
        else:
            mb = _mark_contours_bounds(glyph_set, name, bb, mark in BELOW, 0.02 / scale)
        if bb is None or mb is None:
            continue
        dx = 0.5 * (mb[0] + mb[2]) - 0.5 * (bb[0] + bb[2])
        dy = (mb[3] - bb[1]) if mark in BELOW else (mb[1] - bb[3])
        marks[ch] = [base, mark, round(dx * scale, 5), round(dy * scale, 5)]
    return marks, mark_names


def _flat(glyph_set, name: str, dx: float = 0.0):
    """The glyph drawn out as a pathops Path (moved right by ``dx``)."""
    import pathops
    from fontTools.pens.transformPen import TransformPen

    path = pathops.Path()
    rec = DecomposingRecordingPen(glyph_set, skipMissingComponents=True, reverseFlipped=True)
    glyph_set[name].draw(rec)
    rec.replay(TransformPen(path.getPen(), (1, 0, 0, 1, dx, 0)))
    path.simplify(fix_winding=True)
    return path


def _left_ink(path, y: float) -> float | None:
    """Where a horizontal line at ``y`` first enters the ink of ``path`` (from the left)."""
    import pathops

    box = path.bounds
    if box is None or not box[1] < y < box[3]:
        return None
    strip = pathops.Path()
    pen = strip.getPen()
    pen.moveTo((box[0] - 1, y - 0.5))
    pen.lineTo((box[2] + 1, y - 0.5))
    pen.lineTo((box[2] + 1, y + 0.5))
    pen.lineTo((box[0] - 1, y + 0.5))
    pen.closePath()
    cut = pathops.op(path, strip, pathops.PathOp.INTERSECTION)
    return None if cut.bounds is None else cut.bounds[0]


def bars(fonts, main_cmap_font, cap_height: float, chars: str) -> dict:
    """``{barred char: [e0, e1, y0, y1, t]}`` for the :data:`BARRED` letters of
    ``chars`` that one of ``fonts`` (TTFonts, the main one first) maps and
    whose base ``main_cmap_font`` maps: the bar's left end ``e0`` and right
    end ``e1`` in cap heights from the reference of the base's ink box that
    :data:`BARRED` names, the height of its centre line at those ends (``y0``
    ``y1``) as shares of the base's ink top, ``t`` its vertical thickness in
    cap heights."""
    scale = 1.0 / float(cap_height)
    main_cmap = main_cmap_font.getBestCmap() or {}
    main_set = main_cmap_font.getGlyphSet()
    out = {}
    for ch in chars:
        spec = BARRED.get(ch)
        if spec is None:
            continue
        base, ref0, ref1 = spec
        src = next((f for f in fonts if ord(ch) in (f.getBestCmap() or {})), None)
        if src is None or ord(base) not in main_cmap:
            continue
        try:
            got = _bar(src, src.getBestCmap()[ord(ch)], main_set, main_cmap[ord(base)], ref0, ref1, scale)
        except Exception:  # pathops or a broken glyph: no bar from this font
            got = None
        if got is not None:
            out[ch] = got
    return out


def _bar(font, name, base_set, base_name, ref0, ref1, scale):
    import pathops

    base = _flat(base_set, base_name)
    barred = _flat(font.getGlyphSet(), name)
    bb, gb = base.bounds, barred.bounds
    if bb is None or gb is None or bb[3] <= bb[1]:
        return None
    y = bb[1] + ALIGN_AT * (bb[3] - bb[1])
    a, b = _left_ink(base, y), _left_ink(barred, y)
    if a is None or b is None:
        return None
    base = _flat(base_set, base_name, b - a)
    bb = base.bounds
    rest = pathops.op(barred, base, pathops.PathOp.DIFFERENCE)
    pieces = []
    for contour in rest.contours:
        box = contour.bounds
        if box is None:
            continue
        w, h = box[2] - box[0], box[3] - box[1]
        area = abs(contour.area)
        pieces.append((area, box, w, h))
    if not pieces:
        return None
    big = max(p[0] for p in pieces)
    pieces = [p for p in pieces if p[0] >= 0.2 * big and min(p[2], p[3]) * scale > 0.005]
    if not pieces:
        return None
    pieces.sort(key=lambda p: p[1][0])
    left, right = pieces[0][1], pieces[-1][1]
    x0, x1 = left[0], max(p[1][2] for p in pieces)
    cl = (0.5 * (left[0] + left[2]), 0.5 * (left[1] + left[3]))
    cr = (0.5 * (right[0] + right[2]), 0.5 * (right[1] + right[3]))
    slope = (cr[1] - cl[1]) / (cr[0] - cl[0]) if cr[0] - cl[0] > 1e-6 else 0.0
    thick = sorted(max(p[3] - abs(slope) * p[2], 0.0) for p in pieces)[len(pieces) // 2]
    if thick * scale < 0.01:
        return None
    y0, y1 = cl[1] + slope * (x0 - cl[0]), cl[1] + slope * (x1 - cl[0])

    def offset(x, ref):
        at = {"l": bb[0], "r": bb[2], "c": 0.5 * (bb[0] + bb[2])}[ref]
        return round((x - at) * scale, 5)

    top = bb[3]
    return [offset(x0, ref0), offset(x1, ref1), round(y0 / top, 5), round(y1 / top, 5), round(thick * scale, 5)]


def subset_source(path, main):
    """Another subset of the template ``main`` (an open
    :class:`~fontsession.engine.glyphs.outline.FontSource`; ``path`` its latin-ext file) as a
    FontSource in ``main``'s cap-height units, or None when it cannot be read or is not of
    ``main``'s units per em.

    Besides what the subset maps it draws the marks of :data:`~.font_facts.MARK_SOURCES` that it
    has only as components (``˘ ˛``, the comma below …, :func:`mark_glyphs`), each moved to sit
    on an advance of its own — ink width plus the side bearings of ``main``'s acute, or a
    twentieth of the cap height each side — as a spacing mark does (a combining glyph's advance
    is zero, its ink anywhere about the origin)."""
    from dataclasses import replace

    from fontsession.engine.glyphs.outline import Outline, map_points, open_font
    from fontsession.errors import FontsessionError

    try:
        src = open_font(path)
        backend = src._backend()
        main_font = main._backend().font
        if src.units_per_em != main.units_per_em or not hasattr(backend, "font"):
            return None
        names = mark_glyphs(backend.font, main_font, main.cap_height)
    except Exception:  # an unreadable subset adds nothing
        return None
    sub = replace(src, cap_height=main.cap_height, x_height=main.x_height)
    sub._cache["backend"] = backend
    # the marks are mapped and moved in copies: the TTFont itself stays as the file has it
    backend.cmap, backend._hmtx = dict(backend.cmap), dict(backend._hmtx)
    side = 0.05 * main.cap_height
    if main.has("\u00b4"):
        try:
            adv, lsb = main.glyph_metrics("\u00b4")
            box = main.outline("\u00b4").bounds()
            if box is not None:
                side = max(0.5 * (lsb + adv - box[2]), 0.0) * main.cap_height
        except FontsessionError:
            pass
    for mark, name in names.items():
        if ord(mark) in backend.cmap:
            continue
        backend.cmap[ord(mark)] = name
        box = _box(backend.glyph_set, name, {})
        adv, _lsb = backend.hmtx(name)
        if box is None or adv > 0:
            continue
        # a combining glyph: onto an advance of its own (the outline cache holds it moved)
        backend._hmtx[name] = (box[2] - box[0] + 2 * side, side)
        try:
            drawn = sub.outline(mark)
        except FontsessionError:
            continue
        dx = (side - box[0]) * sub.scale
        moved = map_points(drawn.commands, lambda p, dx=dx: (p[0] + dx, p[1]))
        sub._cache["outlines"][mark] = Outline(commands=moved, advance=sub.glyph_metrics(mark)[0])
    return sub
