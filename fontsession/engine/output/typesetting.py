"""What turns a set of glyphs into a font people can type with.

The templates' own kerning, accent placement and style classes (read by
:mod:`fontsession.engine.glyphs.font_facts`, in cap-height units) are
blended with the font's skin weights, exactly like the glyphs:

* **kerning** (:func:`blend_kerning`): a kerning value is a length, so it
  blends linearly; a template that does not kern a pair kerns it by 0.
  Templates without any kerning do not vote (Fontsource's Open Sans, for
  one, lost its ``kern`` feature in subsetting); when such templates carry
  most of the weight — a monospaced blend — the font gets no kerning, as
  monospaced fonts have none.  A pair is kept where the voting templates that
  kern it carry at least :data:`KERN_SUPPORT` of the voting weight and the
  blended value is at least :data:`KERN_MIN` cap heights: the pairs the
  templates that carry the weight agree matter.
* **accented letters** (:func:`composites`): each is its base letter plus
  its spacing mark as components, the mark placed where the weighted
  templates place theirs — the blended offset of the mark's ink centre from
  the base's, and the blended gap between the mark and the top (bottom, for
  a cedilla) of the base — measured on *this* font's base and mark.
* **style classes** (:func:`blend_style`): OS/2 weight and width class and
  the italic angle, blended and rounded.

Pure: no store, no files.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence

import numpy as np
from fontTools.pens.boundsPen import BoundsPen

from fontsession.engine.glyphs.font_facts import BELOW, PIECES, decompose
from fontsession.engine.output.curves import draw_contours
from fontsession.engine.output.spec import GlyphShape

__all__ = [
    "KERN_MIN",
    "KERN_SUPPORT",
    "blend_kerning",
    "blend_marks",
    "blend_style",
    "MATH_SIGNS",
    "composites",
    "decompose",
    "dotless",
    "math_widths",
    "repeated",
    "shape_bounds",
    "style_name",
]

#: Smallest kerning kept, in cap heights (5 units of a 700-unit cap).
KERN_MIN = 0.007
#: Share of the voting weight that must kern a pair for it to be kept.
KERN_SUPPORT = 0.4
#: Weights below this do not count: such a template takes no part in any blend of facts.
WEIGHTED = 1e-4
#: Mark placement where no weighted template builds the letter from
#: components: centred, this far (cap heights) from the base.
DEFAULT_GAP = 0.06

_WEIGHT_NAMES = {
    100: "Thin",
    200: "ExtraLight",
    300: "Light",
    400: "Regular",
    500: "Medium",
    600: "SemiBold",
    700: "Bold",
    800: "ExtraBold",
    900: "Black",
}


def _weighted(facts: Sequence[dict | None], weights) -> list[tuple[float, dict]]:
    w = np.asarray(weights, dtype=np.float64)
    return [(float(w[i]), f) for i, f in enumerate(facts) if f and w[i] > WEIGHTED]


def blend_kerning(
    facts: Sequence[dict | None], weights, min_value: float = KERN_MIN, support: float = KERN_SUPPORT
) -> dict[tuple[str, str], float]:
    """(left, right) → kerning in cap heights, blended over the templates."""
    items = _weighted(facts, weights)
    total = sum(w for w, _ in items)
    voters = [(w, f["kerning"]) for w, f in items if (f.get("kerning") or {}).get("value")]
    vote = sum(w for w, _ in voters)
    if total <= 0 or vote < 0.5 * total:
        return {}
    # every pair as one integer (left and right code points), all templates at once
    keys = np.concatenate([_codes(k["left"]) << 21 | _codes(k["right"]) for _, k in voters])
    values = np.concatenate([w * np.asarray(k["value"], dtype=np.float64) for w, k in voters])
    backs = np.concatenate([np.full(len(k["value"]), w) for w, k in voters])
    pairs, inverse = np.unique(keys, return_inverse=True)
    value = np.bincount(inverse, weights=values) / vote
    backing = np.bincount(inverse, weights=backs)
    keep = np.flatnonzero((backing >= support * vote) & (np.abs(value) >= min_value))
    return {(chr(int(pairs[i]) >> 21), chr(int(pairs[i]) & 0x1FFFFF)): float(value[i]) for i in keep}


def kerning_as_capitals(pairs: dict[tuple[str, str], float], r: float) -> dict[tuple[str, str], float]:
    """Kerning for a font whose lowercase letters are its capitals scaled by
    ``r``: every pair with a lowercase letter is replaced by its capitals'
    pair, scaled by ``r`` (``av`` and ``Av`` kern as ``AV``)."""

    def capital(c: str) -> str:
        return c.upper() if c.islower() and len(c.upper()) == 1 else c

    out = {k: v for k, v in pairs.items() if k == (capital(k[0]), capital(k[1]))}
    for (a, b), v in list(out.items()):
        for la in {a, a.lower() if len(a.lower()) == 1 else a}:
            for lb in {b, b.lower() if len(b.lower()) == 1 else b}:
                if (la, lb) != (a, b):
                    out[(la, lb)] = v * r
    return out


def _codes(text: str) -> np.ndarray:
    return np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32).astype(np.int64)


def blend_marks(facts: Sequence[dict | None], weights) -> dict[str, tuple[str, str, float, float]]:
    """accented char → (base, mark, dx, dy), dx and dy in cap heights, over
    the weighted templates that build the letter from components."""
    items = _weighted(facts, weights)
    acc: dict[str, list] = {}
    for w, f in items:
        for ch, (base, mark, dx, dy) in (f.get("marks") or {}).items():
            a = acc.setdefault(ch, [base, mark, 0.0, 0.0, 0.0])
            if (a[0], a[1]) != (base, mark):
                continue
            a[2] += w * dx
            a[3] += w * dy
            a[4] += w
    return {ch: (a[0], a[1], a[2] / a[4], a[3] / a[4]) for ch, a in acc.items() if a[4] > 0}


def repeated(
    shapes: dict[str, GlyphShape], facts: Sequence[dict | None], weights, cap_height: float
) -> dict[str, GlyphShape]:
    """``" “ ” „ « » …`` as their single piece repeated (components), the
    pieces as far apart as the weighted templates set theirs (their blended
    ink gap); the side bearings are the single piece's."""
    items = _weighted(facts, weights)
    out = {}
    for ch, (piece, count) in PIECES.items():
        if ch in shapes or piece not in shapes or shapes[piece].components:
            continue
        box = shape_bounds(shapes[piece])
        if box is None:
            continue
        have = [(w, f["pieces"][ch]) for w, f in items if ch in (f.get("pieces") or {})]
        total = sum(w for w, _ in have)
        gap = sum(w * g for w, g in have) / total if total > 0 else DEFAULT_PIECE_GAP
        pitch = (box[2] - box[0]) + gap * cap_height
        comps = tuple((piece, k * pitch, 0.0) for k in range(count))
        out[ch] = GlyphShape(ch, (), shapes[piece].advance + (count - 1) * pitch, components=comps)
    return out


#: Gap between repeated pieces where no weighted template has the character.
DEFAULT_PIECE_GAP = 0.08


#: Math signs share one advance in a font (so that columns of figures and
#: signs align; FontBakery's ``math_signs_width``).
MATH_SIGNS = "+<=>\u00ac\u00b1\u00d7\u00f7"


def shifted(shape: GlyphShape, dx: float, advance: float) -> GlyphShape:
    """``shape`` moved right by ``dx`` font units, with a new advance."""
    from dataclasses import replace

    from fontsession.engine.glyphs.outline import map_points

    if shape.outline is not None:
        outline = map_points(shape.outline, lambda p: (p[0] + dx, p[1]))
        return replace(shape, outline=outline, advance=advance)
    contours = tuple(np.asarray(c, dtype=np.float64) + np.array([dx, 0.0]) for c in shape.contours)
    return replace(shape, contours=contours, advance=advance)


def centring_shift(box, advance: float) -> float:
    """How far to move ink of bounding box ``box`` right to centre it on ``advance``."""
    return 0.5 * (advance - (box[2] - box[0])) - box[0]


def monospaced(change: dict[str, GlyphShape], cell: float, shapes: dict[str, GlyphShape]) -> dict[str, GlyphShape]:
    """The glyphs of ``change`` on one advance ``cell``, each centred on it; a
    composite is centred as a whole, its components keeping their places
    relative to each other (``shapes``: every glyph, for the components)."""
    from dataclasses import replace

    moved: dict[str, float] = {}  # how far each drawn glyph moves
    out = {}
    for ch, g in shapes.items():
        if g.components:
            continue
        box = shape_bounds(g)
        moved[ch] = 0.0 if box is None or ch not in change else centring_shift(box, cell)
        if ch in change:
            out[ch] = shifted(g, moved[ch], cell)
    for ch, g in change.items():
        if not g.components:
            continue
        if any(c not in moved for c, _, _ in g.components):
            out[ch] = replace(g, advance=cell)
            continue
        box = shape_bounds(g, shapes)
        dx = 0.0 if box is None else centring_shift(box, cell)
        comps = tuple((c, x + dx - moved[c], y) for c, x, y in g.components)
        out[ch] = replace(g, components=comps, advance=cell)
    return out


def math_widths(shapes: dict[str, GlyphShape]) -> dict[str, GlyphShape]:
    """The math signs of ``shapes`` on their median advance, each re-centred
    (its side bearings shared out evenly)."""
    signs = [c for c in MATH_SIGNS if c in shapes and not shapes[c].components]
    if len(signs) < 2:
        return {}
    width = float(np.median([shapes[c].advance for c in signs]))
    out = {}
    for c in signs:
        box = shape_bounds(shapes[c])
        if box is None:
            continue
        out[c] = shifted(shapes[c], centring_shift(box, width), width)
    return out


def blend_style(facts: Sequence[dict | None], weights) -> tuple[int, int, float]:
    """(usWeightClass to the nearest 100, usWidthClass, italic angle)."""
    items = [(w, f) for w, f in _weighted(facts, weights) if "weight_class" in f]
    if not items:
        return 400, 5, 0.0
    total = sum(w for w, _ in items)
    weight = sum(w * f["weight_class"] for w, f in items) / total
    width = sum(w * f.get("width_class", 5) for w, f in items) / total
    angle = sum(w * f.get("italic_angle", 0.0) for w, f in items) / total
    return (
        int(min(900, max(100, round(weight / 100.0) * 100))),
        int(min(9, max(1, round(width)))),
        round(float(angle), 2),
    )


def style_name(weight_class: int, italic: bool) -> str:
    name = _WEIGHT_NAMES.get(int(round(weight_class / 100.0)) * 100, "Regular")
    if italic:
        return "Italic" if name == "Regular" else f"{name} Italic"
    return name


def shape_bounds(
    shape: GlyphShape, shapes: dict[str, GlyphShape] | None = None
) -> tuple[float, float, float, float] | None:
    """Ink box of a glyph shape (its outline, else its polygons; a composite's
    from its components in ``shapes``)."""
    if shape.components and shapes is not None:
        boxes = []
        for c, dx, dy in shape.components:
            b = shape_bounds(shapes[c], shapes) if c in shapes else None
            if b is not None:
                boxes.append((b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy))
        if not boxes:
            return None
        a = np.array(boxes)
        return float(a[:, 0].min()), float(a[:, 1].min()), float(a[:, 2].max()), float(a[:, 3].max())
    got = _BOXES.get(id(shape))
    if got is not None and got[0] is shape:
        _BOXES.move_to_end(id(shape))
        return got[1]
    if shape.outline is not None:
        pen = BoundsPen(None)
        draw_contours(list(shape.outline), pen)
        box = pen.bounds
    else:
        pts = [np.asarray(c, dtype=np.float64) for c in shape.contours if len(c)]
        if pts:
            allp = np.vstack(pts)
            x0, y0 = allp.min(axis=0)
            x1, y1 = allp.max(axis=0)
            box = float(x0), float(y0), float(x1), float(y1)
        else:
            box = None
    # a font's glyphs are measured again and again (every composite, every anchor): remembered
    # by identity (a GlyphShape is immutable; the entry holds it, so its id is not reused)
    _BOXES[id(shape)] = (shape, box)
    while len(_BOXES) > _BOXES_MAX:
        _BOXES.popitem(last=False)
    return box


#: The ink boxes :func:`shape_bounds` remembers: the simple glyphs of a few fonts.
_BOXES_MAX = 1024
_BOXES: OrderedDict = OrderedDict()


def _dot_index(contours) -> int | None:
    """The contour of an ``i`` or ``j`` that lies wholly above all the others (its dot), or None."""
    if len(contours) < 2:
        return None
    tops = [float(np.min(np.asarray(c)[:, 1])) for c in contours]
    k = int(np.argmax(tops))
    rest = [c for j, c in enumerate(contours) if j != k]
    return k if tops[k] > max(float(np.max(np.asarray(c)[:, 1])) for c in rest) else None


def dotless(i: GlyphShape, char: str = "\u0131") -> GlyphShape | None:
    """``ı`` from a generated ``i``: the same contours without the dot (the
    contour lying wholly above all the others); from an example's ``i``, its
    outline without that contour."""
    if i.outline is not None:
        got = _outline_dot(i)
        if got is None:
            return None
        return GlyphShape(char, (), i.advance, outline=tuple(call for c in got[1] for call in c))
    k = _dot_index(i.contours)
    if k is None:
        return None
    rest = [c for j, c in enumerate(i.contours) if j != k]
    corners = None if i.corners is None else tuple(m for j, m in enumerate(i.corners) if j != k)
    return GlyphShape(char, tuple(rest), i.advance, corners)


#: Where an ogonek goes when no weighted template places one: its ink centre this far (cap
#: heights) from the base's right edge, its top this far above the base's bottom — the median of
#: the 104 ogonek letters of the bundled templates (2026-12-22).
OGONEK_PLACEMENT = (-0.164, 0.037)

#: Marks set beside their base's stem (``ŀ``'s middle dot, ``ď``'s vertical caron): where no
#: weighted template places one, this gap (cap heights) right of the base's ink.
_BESIDE = {"\u00b7": 0.06, "\u0315": 0.03}


def composites(
    shapes: dict[str, GlyphShape], placements: dict[str, tuple[str, str, float, float]], chars: str, cap_height: float
) -> dict[str, GlyphShape]:
    """Accented letters of ``chars`` as components of their base and mark
    glyphs in ``shapes`` (font units), placed by ``placements`` (cap
    heights; :func:`blend_marks`) or, without one, centred
    :data:`DEFAULT_GAP` from the base."""
    out = {}
    for ch in chars:
        parts = decompose(ch)
        if parts is None or ch in shapes:
            continue
        base, mark = parts
        if base not in shapes or mark not in shapes or shapes[base].components or shapes[mark].components:
            continue
        bb, mb = shape_bounds(shapes[base]), shape_bounds(shapes[mark])
        if bb is None or mb is None:
            continue
        p = placements.get(ch)
        below = mark in BELOW
        placed = p is not None and (p[0], p[1]) == parts
        dx, dy = (p[2], p[3]) if placed else (0.0, (-1 if below else 1) * DEFAULT_GAP)
        tx = 0.5 * (bb[0] + bb[2]) + dx * cap_height - 0.5 * (mb[0] + mb[2])
        if not placed and mark in _BESIDE:  # no template to follow: beside the stem, as drawn
            tx = bb[2] + _BESIDE[mark] * cap_height - mb[0]
            ty = 0.0 if mark == "\u00b7" else bb[3] - mb[3]
        elif not placed and mark == "\u02db":  # under the right of the base, into it, as usual
            ox, oy = OGONEK_PLACEMENT
            tx = bb[2] + ox * cap_height - 0.5 * (mb[0] + mb[2])
            ty = bb[1] + oy * cap_height - mb[3]
        elif below:
            ty = bb[1] + dy * cap_height - mb[3]
        else:
            ty = bb[3] + dy * cap_height - mb[1]
        advance = shapes[base].advance
        if mark in _BESIDE:  # a mark right of the stem keeps half the base's right side bearing
            advance = max(advance, tx + mb[2] + 0.5 * max(advance - bb[2], 0.0))
        out[ch] = GlyphShape(ch, (), advance, components=((base, 0.0, 0.0), (mark, tx, ty)))
    return out


# -- Latin Extended-A: new marks, barred letters, combining marks, kerning by base -------------------


def _split_outline(outline) -> list[tuple]:
    """An outline's pen calls, contour by contour."""
    out, cur = [], []
    for op, pts in outline:
        cur.append((op, pts))
        if op in ("closePath", "endPath"):
            out.append(tuple(cur))
            cur = []
    if cur:
        out.append(tuple(cur))
    return out


def _outline_dot(shape: GlyphShape) -> tuple[tuple, list[tuple]] | None:
    """``(dot, rest)`` of an outline glyph (an example's ``i``): the contour lying wholly above all
    the others, and the others; None when there is no such one."""
    contours = _split_outline(shape.outline)
    if len(contours) < 2:
        return None
    boxes = []
    for c in contours:
        pen = BoundsPen(None)
        draw_contours(list(c), pen)
        boxes.append(pen.bounds)
    if any(b is None for b in boxes):
        return None
    k = int(np.argmax([b[1] for b in boxes]))
    if boxes[k][1] <= max(b[3] for j, b in enumerate(boxes) if j != k):
        return None
    return contours[k], [c for j, c in enumerate(contours) if j != k]


def tittle(i: GlyphShape, char: str = "\u02d9") -> GlyphShape | None:
    """``˙`` (dot above) from a generated ``i``: its dot (the contour lying wholly above all the
    others), on an advance of the dot's width and the ``i``'s left side bearing either side."""
    if i.outline is not None:
        from fontsession.engine.glyphs.outline import map_points

        got, box = _outline_dot(i), shape_bounds(i)
        if got is None or box is None:
            return None
        pen = BoundsPen(None)
        draw_contours(list(got[0]), pen)
        side, dx = max(box[0], 0.0), max(box[0], 0.0) - pen.bounds[0]
        dot = map_points(got[0], lambda p: (p[0] + dx, p[1]))
        return GlyphShape(char, (), pen.bounds[2] - pen.bounds[0] + 2 * side, outline=dot)
    k = _dot_index(i.contours)
    if k is None:
        return None
    dot = np.asarray(i.contours[k], dtype=np.float64)
    box = shape_bounds(i)
    side = max(box[0], 0.0) if box is not None else 0.0
    dot = dot + np.array([side - float(dot[:, 0].min()), 0.0])
    corners = None if i.corners is None else (i.corners[k],)
    return GlyphShape(char, (dot,), float(dot[:, 0].max()) + side, corners)


def blend_bars(facts: Sequence[dict | None], weights) -> dict[str, tuple[float, ...]]:
    """barred char → its bar ``(e0, e1, y0, y1, t)`` (:func:`~fontsession.engine.glyphs.extended.bars`),
    blended over the weighted templates that have it."""
    items = _weighted(facts, weights)
    acc: dict[str, list] = {}
    for w, f in items:
        for ch, bar in (f.get("bars") or {}).items():
            if len(bar) != 5:
                continue
            a = acc.setdefault(ch, [np.zeros(5), 0.0])
            a[0] += w * np.asarray(bar, dtype=np.float64)
            a[1] += w
    return {ch: tuple(float(v) for v in a[0] / a[1]) for ch, a in acc.items() if a[1] > 0}


#: Bars where no weighted template draws one (a folder of Latin-only fonts): the median over the
#: bundled templates whose bar :func:`~fontsession.engine.glyphs.extended.bars` measures
#: (2026-12-22, 20–36 of them a letter), ``(e0, e1, y0, y1, t)`` as :func:`blend_bars` gives
#: them; the thickness is the font's hyphen's when it has one (the templates' bars are about as
#: thick as their hyphens).
DEFAULT_BARS = {
    "\u00d0": (-0.102, 0.401, 0.508, 0.508, 0.088),
    "\u0110": (-0.102, 0.401, 0.508, 0.508, 0.088),
    "\u0111": (-0.402, 0.073, 0.82, 0.82, 0.074),
    "\u0126": (-0.068, 0.065, 0.762, 0.762, 0.075),
    "\u0127": (-0.062, 0.401, 0.812, 0.812, 0.073),
    "\u0141": (-0.019, 0.438, 0.383, 0.646, 0.096),
    "\u0142": (-0.209, 0.199, 0.418, 0.604, 0.094),
    "\u0166": (-0.268, 0.263, 0.507, 0.507, 0.086),
    "\u0167": (-0.234, 0.196, 0.443, 0.443, 0.072),
}


def barred(shapes: dict[str, GlyphShape], bars: dict[str, tuple[float, ...]], chars: str, cap_height: float):
    """The barred letters of ``chars`` (``Ł ł Đ Ð đ Ħ ħ Ŧ ŧ``) as their generated base with a bar
    placed, long and thick as the weighted templates draw theirs (:func:`blend_bars`); where the
    bar reaches beyond the base's ink, the side bearing moves out with it."""
    from fontsession.engine.glyphs.font_facts import BARRED

    out = {}
    hyphen = shapes.get("-")
    hb = shape_bounds(hyphen) if hyphen is not None and not hyphen.components else None
    for ch in chars:
        spec, bar = BARRED.get(ch), bars.get(ch)
        if bar is None and ch == "\u0110":  # Đ is drawn as Ð
            bar = bars.get("\u00d0")
        if bar is None and ch in DEFAULT_BARS:  # no weighted template has it: the usual bar,
            bar = DEFAULT_BARS[ch]  # as thick as the font's hyphen where it has one
            if hb is not None and hb[3] > hb[1]:
                bar = (*bar[:4], (hb[3] - hb[1]) / cap_height)
        if spec is None or bar is None or ch in shapes:
            continue
        base, ref0, ref1 = spec
        g = shapes.get(base)
        if g is None or g.components:
            continue
        bb = shape_bounds(g)
        if bb is None or bb[3] <= 0:
            continue
        e0, e1, y0, y1, t = bar
        at = {"l": bb[0], "r": bb[2], "c": 0.5 * (bb[0] + bb[2])}
        x0, x1 = at[ref0] + e0 * cap_height, at[ref1] + e1 * cap_height
        if not x1 - x0 > 0.02 * cap_height:
            continue
        ya, yb, h = y0 * bb[3], y1 * bb[3], 0.5 * t * cap_height
        poly = np.array([(x0, ya - h), (x1, yb - h), (x1, yb + h), (x0, ya + h)], dtype=np.float64)
        shift = max(bb[0] - x0, 0.0)
        grow = shift + max(x1 - bb[2], 0.0)
        if g.outline is not None:  # an example's outline, kept as given, with the bar drawn in
            from fontsession.engine.glyphs.outline import map_points

            bar_calls = (("moveTo", (tuple(poly[0]),)), *(("lineTo", (tuple(p),)) for p in poly[1:]), ("closePath", ()))
            outline = map_points((*g.outline, *bar_calls), lambda p, s=shift: (p[0] + s, p[1]))
            out[ch] = GlyphShape(ch, (), g.advance + grow, outline=outline)
            continue
        contours = tuple(np.asarray(c, dtype=np.float64) + np.array([shift, 0.0]) for c in (*g.contours, poly))
        corners = None
        if g.corners is not None:
            corners = (*g.corners, np.ones(4, dtype=bool))
        out[ch] = GlyphShape(ch, contours, g.advance + grow, corners)
    return out


#: The combining marks a font draws (each from a spacing mark, :func:`combining`).
COMBINING_MARKS = frozenset(
    "\u0300\u0301\u0302\u0303\u0304\u0306\u0307\u0308\u030a\u030b\u030c\u0312\u0315\u0326\u0327\u0328"
)

#: Letters set as two letters side by side: char → (left, right).
PAIRS = {"\u0132": ("I", "J"), "\u0133": ("i", "j"), "\u0149": ("\u2019", "n")}


def pairs(shapes: dict[str, GlyphShape], chars: str) -> dict[str, GlyphShape]:
    """``Ĳ ĳ ŉ`` as their two glyphs, one after the other (components)."""
    out = {}
    for ch in chars:
        parts = PAIRS.get(ch)
        if parts is None or ch in shapes or any(p not in shapes or shapes[p].components for p in parts):
            continue
        a, b = (shapes[p] for p in parts)
        step = a.advance
        box = shape_bounds(a)
        if ch == "\u0149" and box is not None and box[2] < step:  # ’n: the apostrophe set close
            step = box[2] + 0.5 * (step - box[2])
        out[ch] = GlyphShape(ch, (), step + b.advance, components=((parts[0], 0.0, 0.0), (parts[1], step, 0.0)))
    return out


def combining(shapes: dict[str, GlyphShape], chars: str) -> dict[str, GlyphShape]:
    """The combining marks of ``chars``: each the spacing mark it is drawn with
    (:data:`~fontsession.engine.glyphs.font_facts.ACCENT_MARKS`) as a component, its ink centred
    on the origin, on a zero advance; a mark that is its own glyph (the comma-like ones, which
    have no spacing form: generated from their models) keeps its outline on a zero advance."""
    from dataclasses import replace

    from fontsession.engine.glyphs.font_facts import ACCENT_MARKS

    out = {}
    for ch in chars:
        spacing = ACCENT_MARKS.get(ch)
        if spacing is None:
            continue
        if spacing == ch:
            if ch in shapes and not shapes[ch].components:
                out[ch] = replace(shapes[ch], advance=0.0)
            continue
        if ch in shapes or spacing not in shapes or shapes[spacing].components:
            continue
        box = shape_bounds(shapes[spacing])
        if box is None:
            continue
        out[ch] = GlyphShape(ch, (), 0.0, components=((spacing, -0.5 * (box[0] + box[2]), 0.0),))
    return out


def kern_base(char: str) -> str | None:
    """The letter whose kerning ``char`` takes: an accented letter's base (``Ś`` → ``S``, ``ı``
    under a mark → ``i``), a barred letter's (``Ł`` → ``L``), ``ŀ`` → ``l``; None for others."""
    from fontsession.engine.glyphs.font_facts import BARRED

    if char in BARRED:
        return BARRED[char][0]
    parts = decompose(char)
    if parts is None:
        return None
    return {"\u0131": "i", "\u0237": "j"}.get(parts[0], parts[0])


#: Letters whose mark reaches beyond the base's right side (the vertical caron, ``ŀ``'s dot): they
#: take the base's kerning on their left side only.
_RIGHT_MARKED = frozenset("\u010f\u013e\u013d\u0165\u013f\u0140")


def kerning_bases(pairs_: dict[tuple[str, str], float], chars) -> tuple[tuple[str, str, bool, bool], ...]:
    """``(letter, base, as left, as right)`` for every letter of ``chars`` that kerns as its base
    (:func:`kern_base`, a base that is in ``chars`` too): ``Ł`` as ``L``, ``Ś`` as ``S``; ``as
    left`` when it takes the base's pairs as the left glyph of a pair, ``as right`` as the right
    one — on each side only where the templates' kerning ``pairs_`` gives the letter no pair of
    its own, and as the left glyph never for ``ď ľ Ľ ť ŀ Ŀ``, whose mark stands out right.  The
    export puts each letter into its base's kerning classes (``FontSpec.kern_as``): pairs of two
    such letters (``Ł`` + ``Ť``) kern as their bases, and no pair is written out."""
    present = set(chars)
    lefts = {a for a, _ in pairs_}
    rights = {b for _, b in pairs_}
    out = []
    for c in chars:
        base = kern_base(c)
        if base is None or base not in present or base == c:
            continue
        as_left = c not in lefts and c not in _RIGHT_MARKED and base in lefts
        as_right = c not in rights and base in rights
        if as_left or as_right:
            out.append((c, base, as_left, as_right))
    return tuple(out)


def _built_letters() -> frozenset:
    from fontsession.engine.glyphs.font_facts import BARRED

    return frozenset(BARRED) | frozenset(PAIRS) | (COMBINING_MARKS - {"\u0312", "\u0315", "\u0326"})


#: What :func:`~fontsession.pipeline.complete_font` makes from other glyphs before it borrows
#: anything: the barred letters, ``Ĳ ĳ ŉ``, and the combining marks drawn with a spacing mark (the
#: comma-like ones have no spacing form: they are their own glyphs, generated).
BUILT_LETTERS = _built_letters()


# -- marks no template has: drawn from the font's own glyphs -------------------------------------


def _mapped(shape: GlyphShape, char: str, f) -> GlyphShape:
    """``shape`` as ``char`` with every point ``p`` (an (n, 2) array of them) replaced by ``f(p)``."""
    from dataclasses import replace

    from fontsession.engine.glyphs.outline import map_points

    if shape.outline is not None:
        outline = map_points(shape.outline, lambda p: tuple(float(v) for v in f(np.asarray([p], float))[0]))
        return replace(shape, char=char, outline=outline)
    contours = tuple(f(np.asarray(c, dtype=np.float64)) for c in shape.contours)
    return replace(shape, char=char, contours=contours)


def _flipped(shape: GlyphShape, char: str, box, axis: int) -> GlyphShape:
    """``shape`` mirrored about its ink box's middle line: ``axis`` 1 upside down, 0 left to right."""
    mid = box[axis] + box[axis + 2]

    def f(p):
        q = p.copy()
        q[:, axis] = mid - q[:, axis]
        return q

    return _mapped(shape, char, f)


def _cup(ring: GlyphShape, char: str, box) -> GlyphShape | None:
    """The lower half of ``ring``'s ink (a ``˘`` cut from ``˚``), or None."""
    import pathops

    if ring.outline is not None:
        return None
    path = pathops.Path()
    pen = path.getPen()
    for c in ring.contours:
        pts = np.asarray(c, dtype=np.float64)
        if len(pts) < 3:
            continue
        pen.moveTo(tuple(pts[0]))
        for p in pts[1:]:
            pen.lineTo(tuple(p))
        pen.closePath()
    half = pathops.Path()
    pen = half.getPen()
    y = 0.5 * (box[1] + box[3])
    x0, y0, x1 = box[0] - 1, box[1] - 1, box[2] + 1
    for p in ((x0, y0), (x1, y0), (x1, y), (x0, y)):
        (pen.moveTo if p == (x0, y0) else pen.lineTo)(p)
    pen.closePath()
    try:
        cut = pathops.op(path, half, pathops.PathOp.INTERSECTION, fix_winding=True)
    except pathops.PathOpsError:
        return None
    from fontTools.pens.recordingPen import RecordingPen

    rec = RecordingPen()
    cut.draw(rec)
    contours, points = [], []
    for op, pts in rec.value:
        if op == "moveTo":
            points = [pts[0]]
        elif op in ("lineTo", "curveTo", "qCurveTo"):
            points.append(pts[-1])
        elif op in ("closePath", "endPath") and len(points) >= 3:
            contours.append(np.asarray(points, dtype=np.float64))
    if not contours:
        return None
    return GlyphShape(char, tuple(contours), ring.advance)


def _doubled(acute: GlyphShape, char: str, box) -> GlyphShape:
    """Two of ``acute`` side by side (``˝``), overlapping by a quarter of its ink width."""
    from dataclasses import replace

    step = 0.75 * (box[2] - box[0])
    if acute.outline is not None:
        from fontsession.engine.glyphs.outline import map_points

        moved = map_points(acute.outline, lambda p: (p[0] + step, p[1]))
        return replace(acute, char=char, outline=(*acute.outline, *moved), advance=acute.advance + step)
    moved = tuple(np.asarray(c, dtype=np.float64) + np.array([step, 0.0]) for c in acute.contours)
    corners = None if acute.corners is None else (*acute.corners, *acute.corners)
    return GlyphShape(char, (*acute.contours, *moved), acute.advance + step, corners)


#: Marks no weighted template draws, each from a glyph of the font's own (what it is drawn
#: from, how): the caron a circumflex upside down, the breve the lower half of the ring, the
#: ogonek a cedilla mirrored, the double acute two acutes, the dot above the full stop, the
#: comma marks the comma and the quotes.
FALLBACK_MARKS = {
    "\u02c7": ("\u02c6", "flip"),
    "\u02d8": ("\u02da", "cup"),
    "\u02db": ("\u00b8", "mirror"),
    "\u02dd": ("\u00b4", "double"),
    "\u02d9": (".", "copy"),
    "\u0326": (",", "copy"),
    "\u0312": ("\u2018", "copy"),
    "\u0315": ("\u2019", "copy"),
}


def fallback_marks(shapes: dict[str, GlyphShape], chars: str) -> dict[str, GlyphShape]:
    """The marks of ``chars`` (:data:`FALLBACK_MARKS`) that ``shapes`` lacks, drawn from the
    font's own glyphs: what a font whose templates have no such mark (a folder of Latin-only
    fonts) puts on its Central European letters rather than nothing."""
    from dataclasses import replace

    out = {}
    for ch in chars:
        how = FALLBACK_MARKS.get(ch)
        if how is None or ch in shapes:
            continue
        source, kind = how
        g = shapes.get(source)
        if g is None or g.components:
            continue
        box = shape_bounds(g)
        if box is None:
            continue
        if kind == "flip":
            out[ch] = _flipped(g, ch, box, 1)
        elif kind == "mirror":
            out[ch] = _flipped(g, ch, box, 0)
        elif kind == "cup":
            got = _cup(g, ch, box)
            if got is not None:
                out[ch] = got
        elif kind == "double":
            out[ch] = _doubled(g, ch, box)
        else:
            out[ch] = replace(g, char=ch)
            high = shapes.get("\u00a8")  # the full stop raised to the dieresis' dots
            hb = shape_bounds(high) if ch == "\u02d9" and high is not None and not high.components else None
            if hb is not None:
                out[ch] = _mapped(out[ch], ch, lambda p, dy=hb[1] - box[1]: p + np.array([0.0, dy]))
    return out
