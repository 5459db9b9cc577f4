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
(:data:`~.font_facts.BARRED`) crosses its base — scanned row by row on the
barred glyph itself — as ends relative to the base letter's ink box, heights
and a vertical thickness.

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
    _placement,
    decompose,
    read_font_facts,
)

__all__ = ["bars", "ext_facts", "mark_glyphs", "subset_source", "template_facts"]

#: Ink boxes within this many font units are the same glyph's.
SAME_BOX = 1.5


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


def template_facts(
    path, chars: str, cap_height: float, font=None, ext=(), borrowed: str = "", x_height: float = 0.7
) -> dict:
    """A template's facts (:func:`~.font_facts.read_font_facts` of its file at ``path``, ``font``
    that file already open) with those of its other subsets ``ext`` (their paths, or those
    already open as TTFonts): their facts (:func:`ext_facts`) for the characters the file lacks,
    ``borrowed`` the characters whose outlines are kept from them — a subset that cannot be read
    adds nothing — and ``bars``, the barred letters' bars (:func:`bars`; ``x_height`` the font's,
    in cap heights) from whichever file maps them."""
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
        facts["bars"] = bars([font, *others], font, cap_height, chars, x_height)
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
        marks[ch] = [base, mark, *_placement(bb, mb, mark in BELOW, scale)]
    return marks, mark_names


#: Rows (cap heights apart) at which a barred glyph's ink is scanned (:func:`bars`).
ROW_STEP = 0.01
#: A stem leans at most this much (x per y: an italic's 20°); a steeper run of ink is a bar's.
STEM_SLANT = 0.4
#: Where each barred letter's bar is looked for, as (bottom, top) in cap heights above the
#: baseline, ``x`` standing for the font's x-height: across the stem of ``Ł Đ Ŧ ł`` between the
#: foot and the top stroke, above the bowl of ``đ ħ``, above the crossbar of ``Ħ``, below the
#: crossbar of ``ŧ``.
ZONES = {
    "\u0141": ("0.2", "0.8"),
    "\u0110": ("0.2", "0.8"),
    "\u00d0": ("0.2", "0.8"),
    "\u0166": ("0.2", "0.8"),
    "\u0142": ("0.2", "x+0.15"),
    "\u0111": ("x+0.04", "top"),
    "\u0127": ("x+0.04", "top"),
    "\u0126": ("0.6", "top"),
    "\u0167": ("0.1", "x-0.15"),
}


def _polygons(glyph_set, name: str, scale: float) -> list:
    """The glyph drawn out, overlaps removed, flattened, in cap units."""
    from fontsession.engine.glyphs.outline import _remove_overlaps, flatten_commands

    rec = DecomposingRecordingPen(glyph_set, skipMissingComponents=True, reverseFlipped=True)
    glyph_set[name].draw(rec)
    commands = _remove_overlaps(rec.value)
    scaled = [(op, [None if p is None else (p[0] * scale, p[1] * scale) for p in pts]) for op, pts in commands]
    return flatten_commands(scaled, 0.002)


def _rows(polys: list, ys) -> list[list[tuple[float, float]]]:
    """The ink intervals ``(x0, x1)`` of the overlap-free polygons ``polys`` along each row ``y``."""
    import numpy as np

    if not polys:
        return [[] for _ in ys]
    a = np.vstack(polys)
    b = np.vstack([np.roll(p, -1, axis=0) for p in polys])
    y = np.asarray(ys, dtype=np.float64)[:, None]
    crosses = (a[None, :, 1] <= y) != (b[None, :, 1] <= y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
    out = []
    for k in range(len(ys)):
        xs = np.sort(x[k][crosses[k]])
        out.append([(float(xs[i]), float(xs[i + 1])) for i in range(0, len(xs) - 1, 2)])
    return out


def _zone(spec: tuple[str, str], x_height: float, top: float) -> tuple[float, float]:
    def at(v: str) -> float:
        if v == "top":
            return top
        if v.startswith("x"):
            return x_height + float(v[1:] or 0)
        return float(v)

    return at(spec[0]), at(spec[1])


def bars(fonts, main_cmap_font, cap_height: float, chars: str, x_height: float = 0.7) -> dict:
    """``{barred char: [e0, e1, y0, y1, t]}`` for the :data:`BARRED` letters of ``chars`` that one
    of ``fonts`` (TTFonts, the main one first) maps: the bar's left end ``e0`` and right end ``e1``
    in cap heights from the reference of the base letter's ink box that :data:`BARRED` names, the
    height of its centre line at those ends (``y0``, ``y1``) as shares of the letter's ink top,
    ``t`` its vertical thickness in cap heights.  ``x_height`` (cap heights): the font's.

    Measured on the barred glyph alone, scanned in rows :data:`ROW_STEP` apart: within the
    letter's :data:`ZONES` the stems are the runs of ink about as wide as the zone's median
    stretch (:func:`_stem_lines`, slanted ones too); what is left of the rows once the stems
    are cut out, joined across the stems it crosses and from row to row, is the bar (the largest
    such piece of ink); its thickness and centre line are measured exactly in columns across it.
    The base letter's box is the ink of the other rows: no base glyph is
    subtracted, so a barred letter drawn wider than its base (Roboto's ``Ħ``, Nunito's ``đ``)
    is measured as well as one built from it.  A glyph where no such bar shows — none at least
    0.1 cap long, crossing a stem, within the zone and at most 0.25 cap thick — gives none."""
    out = {}
    scale = 1.0 / float(cap_height)
    for ch in chars:
        spec = BARRED.get(ch)
        if spec is None or ch not in ZONES:
            continue
        src = next((f for f in fonts if ord(ch) in (f.getBestCmap() or {})), None)
        if src is None:
            continue
        try:
            got = _bar(_polygons(src.getGlyphSet(), src.getBestCmap()[ord(ch)], scale), spec, ZONES[ch], x_height)
        except Exception:  # a broken glyph: no bar from this font
            got = None
        if got is not None:
            out[ch] = got
    return out


def _stem_lines(rows, ys, inside, width: float) -> list[tuple[float, float, float]]:
    """The stems along the rows ``inside`` (indices into ``rows``): chains of intervals about
    ``width`` wide, each overlapping the one in the row before by half, at least 0.1 cap long
    and leaning no more than :data:`STEM_SLANT`, as lines ``(slope, offset, half width)`` of their centres against y — an italic's slant too.
    Chains on one line (a stem the bar interrupts) are one stem."""
    import numpy as np

    chains: list[list[tuple[int, float, float]]] = []
    open_: list[list[tuple[int, float, float]]] = []
    for i in inside:
        nxt = []
        for a, b in rows[i]:
            if abs((b - a) - width) > 0.35 * width:
                continue
            for ch in open_:
                _j, pa, pb = ch[-1]
                if min(b, pb) - max(a, pa) >= 0.5 * min(b - a, pb - pa):
                    ch.append((i, a, b))
                    nxt.append(ch)
                    open_.remove(ch)
                    break
            else:
                ch = [(i, a, b)]
                chains.append(ch)
                nxt.append(ch)
        open_ = nxt
    lines = []
    for ch in chains:
        if len(ch) * ROW_STEP < 0.1:
            continue
        y = np.array([ys[i] for i, _a, _b in ch])
        c = np.array([0.5 * (a + b) for _i, a, b in ch])
        m, q = np.polyfit(y, c, 1)
        if abs(m) > STEM_SLANT:  # a steep bar's piece, not a stem
            continue
        hw = float(np.median([0.5 * (b - a) for _i, a, b in ch]))
        at = float(m * np.mean(y) + q)
        if not any(abs((m2 * np.mean(y) + q2) - at) < 0.03 for m2, q2, _h in lines):
            lines.append((float(m), float(q), hw))
    return lines


def _bar(polys, spec, zone, x_height: float):
    """The bar of one barred glyph (:func:`bars`): ``[e0, e1, y0, y1, t]`` or None."""
    from bisect import bisect_left, bisect_right

    import numpy as np

    if not polys:
        return None
    pts = np.vstack(polys)
    top = float(pts[:, 1].max())
    if top <= 0:
        return None
    lo, hi = _zone(zone, x_height, top)
    ys = np.arange(float(pts[:, 1].min()) + ROW_STEP / 2, top, ROW_STEP)
    rows = _rows(polys, ys)
    widest = np.array([max((b - a for a, b in r), default=0.0) for r in rows])
    inside = np.flatnonzero((ys >= lo) & (ys <= hi))
    if len(inside) < 3:
        return None
    base_w = float(np.median(widest[inside]))
    stems = _stem_lines(rows, ys, range(len(rows)), base_w)  # over the whole height: long

    def stem_cuts(y):
        return [(m * y + q - hw - 0.004, m * y + q + hw + 0.004) for m, q, hw in stems]

    # the ink of the zone's rows that is not a stem's: the bar's pieces, joined across the stems
    # they cross and from row to row where they overlap
    pieces = []  # (row, a, b)
    for i in inside:
        cuts = stem_cuts(ys[i])
        for a, b in rows[i]:
            parts = [(a, b)]
            for ca, cb in cuts:
                parts = [q for pa, pb in parts for q in ((pa, min(pb, ca)), (max(pa, cb), pb)) if q[1] - q[0] > 0.01]
            pieces += [(int(i), pa, pb) for pa, pb in parts]
    if not pieces:
        return None
    parent = list(range(len(pieces)))

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    by_row: dict[int, list[int]] = {}
    for n, (i, _a, _b) in enumerate(pieces):
        by_row.setdefault(i, []).append(n)
    for i, members in by_row.items():
        cuts = stem_cuts(ys[i])
        srt = sorted(members, key=lambda n: pieces[n][1])
        for u, v in zip(srt, srt[1:], strict=False):  # side by side across a stem
            gap = (pieces[u][2], pieces[v][1])
            if any(ca <= gap[0] + 0.012 and gap[1] - 0.012 <= cb for ca, cb in cuts):
                parent[find(u)] = find(v)
        for v in by_row.get(i + 1, ()):  # from row to row
            for u in members:
                if min(pieces[u][2], pieces[v][2]) > max(pieces[u][1], pieces[v][1]):
                    parent[find(u)] = find(v)
    # a steep bar leaves a stem on one side a few rows above where it enters on the other: the
    # pieces touching a stem's two sides join where the rows between them cross the stem wider
    touch = 0.012
    for m, q, hw in stems:
        left, right = [], []
        for n, (i, a, b) in enumerate(pieces):
            c = m * ys[i] + q
            if abs(b - (c - hw - 0.004)) <= touch:
                left.append(n)
            elif abs(a - (c + hw + 0.004)) <= touch:
                right.append(n)
        crossed = np.zeros(len(rows) + 1, dtype=np.int64)  # rows where ink crosses the stem wider
        for i in inside:
            if any(a <= m * ys[i] + q <= b and b - a > 2 * hw + 0.02 for a, b in rows[i]):
                crossed[i + 1] = 1
        crossed = np.cumsum(crossed)
        reach = int(0.12 / ROW_STEP)
        right.sort(key=lambda n: pieces[n][0])
        right_rows = [pieces[n][0] for n in right]
        for u in left:
            i = pieces[u][0]
            for v in right[bisect_left(right_rows, i - reach) : bisect_right(right_rows, i + reach)]:
                lo_, hi_ = min(i, pieces[v][0]), max(i, pieces[v][0])
                if crossed[hi_ + 1] > crossed[lo_] and find(u) != find(v):
                    parent[find(u)] = find(v)
    groups: dict[int, list[int]] = {}
    for n in range(len(pieces)):
        groups.setdefault(find(n), []).append(n)
    bar = max(groups.values(), key=lambda g: sum(pieces[n][2] - pieces[n][1] for n in g))
    rows_of = {pieces[n][0] for n in bar}
    if len(rows_of) < 2:
        return None
    x0, x1 = min(pieces[n][1] for n in bar), max(pieces[n][2] for n in bar)
    if x1 - x0 < 0.1 or min(rows_of) == inside[0] or max(rows_of) == inside[-1]:
        return None  # too short, or running out of the zone (a foot, a serif): not a bar
    mid = float(np.mean([ys[i] for i in rows_of]))
    if not any(x0 < m * mid + q < x1 for m, q, _hw in stems):
        return None  # a bar crosses its letter's stem
    # thickness and centre line from columns across it
    # exactly, in columns across it (away from the stems): the ink around the rows it is in
    centres, thick = [], []
    py = np.array([ys[pieces[n][0]] for n in bar])
    pa, pb = np.array([pieces[n][1] for n in bar]), np.array([pieces[n][2] for n in bar])
    cols = [x for x in np.linspace(x0, x1, 26)[1:-1] if not any(ca <= x <= cb for ca, cb in stem_cuts(mid))]
    flipped = [np.asarray(p)[:, ::-1] for p in polys]
    for x, ivs in zip(cols, _rows(flipped, cols), strict=True):
        hit = py[(pa <= x) & (x <= pb)]
        if not len(hit):
            continue
        lo_y, hi_y = float(hit.min()) - ROW_STEP, float(hit.max()) + ROW_STEP
        near = [iv for iv in ivs if iv[1] > lo_y and iv[0] < hi_y]
        if near:
            a, b = max(near, key=lambda iv: min(iv[1], hi_y) - max(iv[0], lo_y))
            centres.append((x, 0.5 * (a + b)))
            thick.append(b - a)
    if len(centres) < 2:
        return None
    cx, cy = np.array(centres).T
    slope, offset = np.polyfit(cx, cy, 1)
    if float(np.median(thick)) > 0.25:
        return None
    # the base letter: the ink of every row the bar is not in
    other = [iv for i, r in enumerate(rows) if i not in rows_of for iv in r]
    if not other:
        return None
    bx0, bx1 = min(a for a, _ in other), max(b for _, b in other)
    at = {"l": bx0, "r": bx1, "c": 0.5 * (bx0 + bx1)}
    _base, ref0, ref1 = spec
    return [
        round(float(x0 - at[ref0]), 5),
        round(float(x1 - at[ref1]), 5),
        round(float((slope * x0 + offset) / top), 5),
        round(float((slope * x1 + offset) / top), 5),
        round(float(np.median(thick)), 5),
    ]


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
