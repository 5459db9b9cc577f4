"""Geometry repairs for glyphs drawn in other pieces or counters than their skeleton model has.

Used only when a glyph fits none of its character's variants as drawn
(:func:`.convert.convert_polygons` tries them last), and only to find the
glyph's *skeleton*: the outline an example writes into a font is never the
repaired one.

* A **mark inside a counter** (the dot or detached slash of a monospaced
  ``0``) is decoration of that counter: it is set aside, and the glyph is
  fitted without it.
* **Pieces that touch or nearly touch** (a ``K`` whose arm stands detached
  beside the stem, closer than :data:`BRIDGE_GAP` stroke widths) are joined by
  a *bridge*: the convex hull of both outlines within a small disc around
  their nearest points, united with them (skia-pathops).  Outside that disc
  the outline — and so the skin's correspondence — is what was drawn.
* A **counter left open by a narrow gap** (a hand-drawn ``D`` whose bowl
  stops short of the stem, a slab ``R`` whose bowl does not quite reach it, a
  script ``O`` whose stroke ends beside its start) is closed by the same kind
  of bridge across the narrowest slot of background, narrower than
  :data:`COUNTER_GAP` stroke widths, that encloses a counter of at least
  :data:`MIN_COUNTER` square stroke widths.
* A **counter the model does not have** — a script letter's loop, the small
  triangle where a W's middle strokes cross — is filled (smallest first,
  up to :data:`MAX_LOOP` square stroke widths), so that the skeleton runs through it.
* A **stroke end the drawing lacks** (the left arm of Ubuntu's ``f`` and
  ``t`` crossbar) is stood in for by a short stub (:func:`stub`), one at
  most, where the outline comes nearest to that end's prior: the skin then
  says the stroke is as short as can be.

A *piece* is an outer contour with the holes directly inside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.glyphs.outline import polygons, resample, signed_area

#: Pieces closer than this many stroke widths (2·area / perimeter) are bridged.
BRIDGE_GAP = 0.5
#: The bridge welds the outlines within this many stroke widths of the
#: midpoint of the gap (plus half the gap).
BRIDGE_RADIUS = 0.5
#: A slot of background narrower than this many stroke widths may be bridged
#: to close a counter the model has and the drawing leaves open.
COUNTER_GAP = 1.0
#: ... if the counter it closes has at least this area, in square stroke widths
#: (smaller enclosures are notches, not counters).
MIN_COUNTER = 1.0
#: ... and the two sides of the slot are at least this far apart along the
#: outline, in stroke widths (so a stroke's end is never bridged to itself).
MIN_LOOP = 4.0
#: A counter the model does not have (a script letter's loop, the little
#: triangles where a W's middle strokes cross) is filled for fitting when its
#: area is at most this many square stroke widths (over the corpus such
#: loops measure 0.6-2.9; a Bodoni W's space between crossing strokes, which
#: is no loop, 12-30).
MAX_LOOP = 3.0
#: A stroke end the model has and the drawing lacks (Ubuntu's f and t have
#: no left arm on their crossbar) may be stood in for by a stub this many
#: stroke widths long and thick, out of the outline where it comes nearest to
#: that end's prior.
STUB_LENGTH = 0.75
STUB_THICKNESS = 0.8
#: Boundary sampling used to measure gaps, in stroke widths.
_PROBE = 0.05

#: At most this many more pieces than the model are bridged one by one (the most a
#: glyph of the templates or the corpus has is 13 contours, counters included): past
#: it the glyph is a texture (a letter of 3,000 dots) and the search would take minutes.
MAX_BRIDGES = 16


@dataclass
class Repaired:
    """Polygons to fit, and what was done to get them from the drawn outline."""

    polys: list[np.ndarray]
    notes: list[str] = field(default_factory=list)
    set_aside: list[np.ndarray] = field(default_factory=list)  # decorations, not fitted
    bridges: list[np.ndarray] = field(default_factory=list)  # the hulls that were united


def stroke_width(polys: list[np.ndarray]) -> float:
    """Typical stroke width of the ink: 2·area / perimeter."""
    area = abs(sum(signed_area(p) for p in polys))
    perim = sum(float(np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1).sum()) for p in polys)
    return 2.0 * area / max(perim, 1e-9)


def _inside(pt: np.ndarray, poly: np.ndarray) -> bool:
    x, y = pt
    ax, ay = poly[:, 0], poly[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    cond = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = ax + (y - ay) * (bx - ax) / (by - ay)
    return bool(np.sum(cond & (x < xint)) % 2)


def pieces(polys: list[np.ndarray]) -> list[list[int]]:
    """Contour indices of every piece: ``[outer, hole, hole, ...]``.

    ``polys`` are oriented by nesting depth (outer contours counter-clockwise,
    holes clockwise, as :func:`..glyphs.outline.polygons` returns them); a
    hole belongs to the smallest outer contour around it.
    """
    areas = [signed_area(p) for p in polys]
    outers = [i for i, a in enumerate(areas) if a > 0]
    out = {i: [i] for i in outers}
    for h, a in enumerate(areas):
        if a > 0:
            continue
        around = [o for o in outers if abs(areas[o]) > abs(a) and _inside(polys[h][0], polys[o])]
        if around:
            out[min(around, key=lambda o: areas[o])].append(h)
    return [out[i] for i in outers]


def count_pieces(polys: list[np.ndarray]) -> int:
    return sum(1 for p in polys if signed_area(p) > 0)


def _counter_marks(polys: list[np.ndarray], groups: list[list[int]]) -> list[int]:
    """Pieces (indices into ``groups``) lying inside a counter of another piece."""
    holes = [h for g in groups for h in g[1:]]
    out = []
    for k, g in enumerate(groups):
        outer = polys[g[0]]
        if any(
            signed_area(polys[h]) < 0
            and abs(signed_area(polys[h])) > signed_area(outer)
            and _inside(outer[0], polys[h])
            for h in holes
            if h not in g
        ):
            out.append(k)
    return out


def _dense(poly: np.ndarray, spacing: float) -> np.ndarray:
    return resample(poly, spacing, corner_angle=180.0)


def piece_gap(polys, a: list[int], b: list[int], spacing: float):
    """Smallest boundary distance between two pieces, and where they are that close.

    Returns ``(gap, pa, pb)``: ``pa`` and ``pb`` are the points of either
    boundary within ``gap`` + 2 spacings of the other (a stretch where the
    pieces run side by side, or a single point where they touch).
    """
    from scipy.spatial import cKDTree  # on demand: 0.3 s of every start

    pa = np.concatenate([_dense(polys[i], spacing) for i in a])
    pb = np.concatenate([_dense(polys[i], spacing) for i in b])
    da, ja = cKDTree(pb).query(pa)
    gap = float(da.min())
    near = da <= gap + 2 * spacing
    return gap, pa[near], pb[ja[near]]


def _union(polys: list[np.ndarray]) -> list[np.ndarray]:
    """Union (nonzero rule) of oriented polygons, as oriented polygons again."""
    import pathops
    from fontTools.pens.recordingPen import RecordingPen

    path = pathops.Path(fillType=pathops.FillType.WINDING)
    pen = path.getPen()
    for p in polys:
        pen.moveTo(tuple(map(float, p[0])))
        for q in p[1:]:
            pen.lineTo(tuple(map(float, q)))
        pen.closePath()
    path.simplify(fix_winding=True, keep_starting_points=True, clockwise=False)
    rec = RecordingPen()
    path.draw(rec)
    return polygons(rec.value)


def bridge(polys: list[np.ndarray], a: list[int], b: list[int], width: float):
    """Join pieces ``a`` and ``b`` (contour index lists); None if they are too far apart.

    Returns ``(new_polys, hull, gap)``: the contours of the joined piece
    replace those of ``a`` and ``b``, every other contour is kept as it is.
    """
    from scipy.spatial import ConvexHull  # on demand: 0.3 s of every start

    spacing = max(_PROBE * width, 1e-4)
    gap, pa, pb = piece_gap(polys, a, b, spacing)
    if gap >= BRIDGE_GAP * width:
        return None
    contact = np.concatenate([pa, pb])
    mid = contact.mean(axis=0)
    r = BRIDGE_RADIUS * width + 0.5 * gap + float(np.linalg.norm(contact - mid, axis=1).max())
    near = []
    for i in a + b:
        pts = _dense(polys[i], spacing)
        near.append(pts[np.linalg.norm(pts - mid, axis=1) <= r])
    near = np.concatenate(near)
    if len(near) < 3:
        return None
    try:
        hull = near[ConvexHull(near).vertices]
    except Exception:  # degenerate (collinear) neighbourhood
        return None
    joined = _union([polys[i] for i in a + b] + [hull])
    rest = [p for i, p in enumerate(polys) if i not in a and i not in b]
    return rest + joined, hull, gap


def count_counters(polys: list[np.ndarray]) -> int:
    return sum(1 for p in polys if signed_area(p) < 0)


def _ink(pts: np.ndarray, polys: list[np.ndarray]) -> np.ndarray:
    """Which points are inside the glyph (even-odd over all contours)."""
    from fontsession.engine.glyphs.outline import points_inside

    return points_inside(pts, polys)


def _slots(polys: list[np.ndarray], width: float, spacing: float, most: int | None = None):
    """Narrow slots of background between two stretches of one contour, narrowest first.

    Yields ``(gap, a, b)``: points ``a`` and ``b`` of the same contour, fewer
    than :data:`COUNTER_GAP` stroke widths apart but at least
    :data:`MIN_LOOP` apart along the contour either way, with background
    (not ink) all along the segment between them; slots closer than a stroke
    width to a narrower one are the same slot and are skipped; at most ``most`` of them
    (the search stops there: a comb of teeth has a slot at every pair of points).
    """
    from scipy.spatial import cKDTree  # on demand: 0.3 s of every start

    cands = []  # (gap, a, b) of every pair of points close across and far along, in order
    for poly in polys:
        pts = _dense(poly, spacing)
        if len(pts) < 8:
            continue
        seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
        total = float(seg.sum())
        pairs = cKDTree(pts).query_pairs(COUNTER_GAP * width, output_type="ndarray")
        if not len(pairs):
            continue
        i, j = pairs[:, 0], pairs[:, 1]
        along = np.abs(s[i] - s[j])
        along = np.minimum(along, total - along)
        keep = along >= MIN_LOOP * width
        i, j = i[keep], j[keep]
        if len(i):
            cands.append((np.linalg.norm(pts[i] - pts[j], axis=1), pts[i], pts[j]))
    if not cands:
        return []
    d = np.concatenate([c[0] for c in cands])
    pa = np.concatenate([c[1] for c in cands])
    pb = np.concatenate([c[2] for c in cands])
    order = np.argsort(d, kind="stable")  # narrowest first, ties in the order found
    # Background along the chord (its inner three quarters), tested a block of pairs at a
    # time in that order, so that the search ends as soon as ``most`` slots are kept.
    t = np.linspace(0.125, 0.875, 7)
    kept = []
    block = 512
    for start in range(0, len(order), block):
        idx = order[start : start + block]
        chord = pa[idx][:, None, :] * (1 - t)[None, :, None] + pb[idx][:, None, :] * t[None, :, None]
        ink = _ink(chord.reshape(-1, 2), polys).reshape(len(idx), len(t))
        for k in idx[~ink.any(axis=1)]:
            a, b = pa[k], pb[k]
            mid = 0.5 * (a + b)
            if all(np.linalg.norm(mid - 0.5 * (ka + kb)) > width for _, ka, kb in kept):
                kept.append((float(d[k]), a, b))
                if most is not None and len(kept) >= most:
                    return kept
    return kept


def _small_counter(polys: list[np.ndarray], width: float) -> int | None:
    """The smallest counter, if it is at most :data:`MAX_LOOP` square stroke widths."""
    holes = [(abs(signed_area(p)), i) for i, p in enumerate(polys) if signed_area(p) < 0]
    if not holes:
        return None
    area, i = min(holes)
    return i if area <= MAX_LOOP * width**2 else None


def close_counter(polys: list[np.ndarray], width: float):
    """Bridge the narrowest slot that closes a counter: ``(new_polys, hull, gap)`` or None."""
    from scipy.spatial import ConvexHull  # on demand: 0.3 s of every start

    spacing = max(_PROBE * width, 1e-4)
    have = count_counters(polys)
    for gap, a, b in _slots(polys, width, spacing, most=6):
        mid = 0.5 * (a + b)
        r = BRIDGE_RADIUS * width + 0.5 * gap
        near = np.concatenate(
            [pts[np.linalg.norm(pts - mid, axis=1) <= r] for pts in (_dense(p, spacing) for p in polys)]
        )
        if len(near) < 3:
            continue
        try:
            hull = near[ConvexHull(near).vertices]
        except Exception:  # degenerate (collinear) neighbourhood
            continue
        joined = _union(list(polys) + [hull])
        holes = [p for p in joined if signed_area(p) < 0]
        if len(holes) <= have or count_pieces(joined) != count_pieces(polys):
            continue
        if min(abs(signed_area(h)) for h in holes) < MIN_COUNTER * width**2:
            continue
        return joined, hull, gap
    return None


def stub(polys: list[np.ndarray], at: np.ndarray, width: float):
    """The glyph with a stub stroke out of its outline where the outline comes
    nearest to ``at``, along the outline's normal there: ``(new_polys, stub)``,
    or None for an empty glyph.  (The ink box's edge is often the drawn
    stroke's, so ``at`` — a prior in that box — may lie inside the ink.)"""
    at = np.asarray(at, dtype=np.float64)
    spacing = max(_PROBE * width, 1e-4)
    best = None
    for poly in polys:
        pts = _dense(poly, spacing)
        if len(pts) < 3:
            continue
        i = int(np.argmin(np.linalg.norm(pts - at, axis=1)))
        d = float(np.linalg.norm(pts[i] - at))
        if best is None or d < best[0]:
            best = (d, pts, i)
    if best is None:
        return None
    _, pts, i = best
    t = pts[(i + 1) % len(pts)] - pts[i - 1]
    t = t / max(float(np.linalg.norm(t)), 1e-12)
    n = np.array([t[1], -t[0]])  # the ink is left of the contour: outward is right
    p, h = pts[i], 0.5 * STUB_THICKNESS * width * t
    a, b = p - 0.25 * width * n, p + STUB_LENGTH * width * n
    rect = np.array([a - h, b - h, b + h, a + h])
    if signed_area(rect) < 0:
        rect = rect[::-1].copy()
    return _union(list(polys) + [rect]), rect


def repair(polys: list[np.ndarray], n_pieces: int, n_counters: int | None = None) -> Repaired | str:
    """Polygons with ``n_pieces`` pieces (and ``n_counters`` counters) for fitting,
    or the reason there are none.

    First marks inside counters are set aside (smallest first), then the
    nearest pieces are bridged, as long as the glyph has more pieces than
    ``n_pieces``; then small counters are filled while it has more than
    ``n_counters``, and while it has fewer the narrowest slot that closes one
    is bridged.
    """
    out = Repaired(list(polys))
    have = count_pieces(polys)
    if have < n_pieces:
        return f"the glyph has {have} separate pieces, the model {n_pieces}"
    width = stroke_width(polys)
    reason = _join_pieces(out, n_pieces, width)
    if reason:
        return reason
    while n_counters is not None and count_counters(out.polys) > n_counters:
        hole = _small_counter(out.polys, width)
        if hole is None:
            break
        out.polys = [p for i, p in enumerate(out.polys) if i != hole]
        out.notes.append("a loop the model does not have is filled")
    while n_counters is not None and count_counters(out.polys) < n_counters:
        got = close_counter(out.polys, width)
        if got is None:
            break  # the fit will say how many counters it found
        out.polys, hull, gap = got
        out.bridges.append(hull)
        out.notes.append(f"a counter open by {gap / width:.2f} stroke widths is closed")
    return out


def _join_pieces(out: Repaired, n_pieces: int, width: float) -> str | None:
    """Set marks in counters aside, then bridge the nearest pieces, down to ``n_pieces``;
    the reason if that is not possible."""
    while count_pieces(out.polys) > n_pieces:
        groups = pieces(out.polys)
        marks = _counter_marks(out.polys, groups)
        if not marks:
            break
        k = min(marks, key=lambda k: signed_area(out.polys[groups[k][0]]))
        drop = set(groups[k])
        out.set_aside.extend(out.polys[i] for i in sorted(drop))
        out.polys = [p for i, p in enumerate(out.polys) if i not in drop]
        out.notes.append("a mark inside the counter is decoration")
    from scipy.spatial import cKDTree

    while count_pieces(out.polys) > n_pieces:
        groups = pieces(out.polys)
        if len(groups) - n_pieces > MAX_BRIDGES:  # a texture, not a broken glyph: O(pieces³) otherwise
            return (
                f"the glyph has {len(groups)} separate pieces, the model {n_pieces} "
                f"(at most {MAX_BRIDGES} more are bridged)"
            )
        spacing = max(_PROBE * width, 1e-4)
        dense = [np.concatenate([_dense(out.polys[i], spacing) for i in g]) for g in groups]
        trees = [cKDTree(d) for d in dense]
        best = None
        for x in range(len(groups)):
            for y in range(x + 1, len(groups)):
                gap = float(trees[y].query(dense[x])[0].min())  # piece_gap's gap, each piece sampled once
                if best is None or gap < best[0]:
                    best = (gap, x, y)
        gap, x, y = best
        got = bridge(out.polys, groups[x], groups[y], width)
        if got is None:
            return (
                f"the glyph has {count_pieces(out.polys)} separate pieces, the model {n_pieces} "
                f"(the nearest two are {gap / width:.1f} stroke widths apart; "
                f"pieces closer than {BRIDGE_GAP} are joined)"
            )
        out.polys, hull, gap = got
        out.bridges.append(hull)
        out.notes.append(f"two pieces {gap / width:.2f} stroke widths apart are bridged")
    return None
