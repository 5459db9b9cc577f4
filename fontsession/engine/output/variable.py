"""A variable TrueType font of two weights (issue 23): :func:`compatible_glyph` makes one glyph's
Regular and Bold outlines compatible by construction, :func:`build_variable` puts them into a
``wght`` 400–700 font with fontTools' ``varLib``.

A glyph's masters are compatible when they have the same contours, the same points, in the same
order and direction.  Fitting each master on its own gives neither, so here the two polygonal
outlines are first put into correspondence and then fitted *once*, together:

1. **Contours.**  Each master's polygons (the synthesizer's, or a kept outline flattened) are
   united with skia-pathops (overlaps and self-crossings gone, specks dropped), outer contours
   clockwise as TrueType wants.  Both masters must then have as many contours, paired by
   centre and size (``scipy``'s assignment), each pair turning the same way; otherwise the
   raw contours are tried, overlaps kept (the glyph's ``OVERLAP_SIMPLE`` flag set, as variable
   fonts do).
2. **Points.**  The corners of the two contours are matched (mutual nearest in the contour's
   own box, kept in cyclic order); a contour without shared corners is anchored at its
   extreme points.  Between consecutive anchors both masters are resampled by arc length to
   the same number of points, so point ``i`` of the Regular corresponds to point ``i`` of the
   Bold.
3. **Curves.**  Every piece between anchors is fitted in both masters at once: a line when
   both are straight, else Schneider's least-squares cubic per master, split where *either*
   master's error exceeds the tolerance, so both get the same segments.  The cubics go to
   quadratics with ``fontTools.cu2qu.curves_to_quadratic`` over both masters together (same
   number of off-curve points).
4. **Checks.**  The halfway outline must keep every contour's turning and at least half of
   the smaller master's area, else the correspondence is wrong and the glyph gets no
   variation (the Regular in both masters) — counted, never silent.

The module imports neither the store nor the TUI.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.output.curves import _end_tangent, detect_corners

#: Distance (font units) between a fitted cubic and its polygon, both masters.
FIT_TOLERANCE = 0.75
#: Distance between a cubic and its TrueType quadratics.
QUAD_TOLERANCE = 0.5
#: The longest step (font units) between the points two masters are sampled at.
MAX_SPACING = 2.0
#: Contours of the united outline below (SPECK × cap height)² are dropped.
SPECK = 0.015
#: Corners further apart than this (fraction of the contour's box) are not one corner.
CORNER_MATCH = 0.2


def _area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


class _FlattenPen:
    """Pen calls to polygons (curves sampled every few units), closed contours only."""

    def __init__(self):
        self.polys: list[np.ndarray] = []
        self._pts: list = []

    def moveTo(self, p):
        self._close()
        self._pts = [tuple(p)]

    def lineTo(self, p):
        self._pts.append(tuple(p))

    def curveTo(self, *pts):
        from fontTools.pens.basePen import decomposeSuperBezierSegment

        for c1, c2, p in decomposeSuperBezierSegment(pts) if len(pts) > 3 else [pts]:
            self._cubic(c1, c2, p)

    def _cubic(self, c1, c2, p):
        p0 = np.array(self._pts[-1], float)
        c = np.array([p0, c1, c2, p], float)
        length = float(np.hypot(*np.diff(c, axis=0).T).sum())
        n = int(min(64, max(4, length / 6)))
        t = np.linspace(0, 1, n + 1)[1:, None]
        b = (1 - t) ** 3 * c[0] + 3 * (1 - t) ** 2 * t * c[1] + 3 * (1 - t) * t**2 * c[2] + t**3 * c[3]
        self._pts.extend(map(tuple, b))

    def qCurveTo(self, *pts):
        from fontTools.pens.basePen import decomposeQuadraticSegment

        if pts[-1] is None:
            return  # an all-off-curve contour: not in what the writer gives
        for q, p in decomposeQuadraticSegment(pts):
            p0 = np.array(self._pts[-1], float)
            q = np.array(q, float)
            self._cubic(p0 + 2 / 3 * (q - p0), np.array(p, float) + 2 / 3 * (q - np.array(p, float)), p)

    def closePath(self):
        self._close()

    endPath = closePath

    def _close(self):
        if len(self._pts) >= 3:
            p = np.array(self._pts, float)
            if np.allclose(p[0], p[-1]):
                p = p[:-1]
            if len(p) >= 3:
                self.polys.append(p)
        self._pts = []


def polygons(shape) -> list[np.ndarray]:
    """The polygons of one simple glyph (a :class:`~.spec.GlyphShape`): its contours, or its kept
    outline flattened."""
    if shape.outline is None:
        return [np.asarray(c, float) for c in shape.contours if len(c) >= 3]
    from fontsession.engine.output.curves import draw_contours

    pen = _FlattenPen()
    draw_contours(list(shape.outline), pen)
    pen._close()
    return pen.polys


def _path(polys) -> object:
    """A skia-pathops path of closed polygons (its own calls: a pen's cost four times as much)."""
    import pathops

    path = pathops.Path()
    for p in polys:
        pts = p.tolist()
        path.moveTo(*pts[0])
        line = path.lineTo
        for x, y in pts[1:]:
            line(x, y)
        path.close()
    return path


def united(polys: list[np.ndarray], speck: float) -> list[np.ndarray]:
    """``polys`` united under the nonzero rule (skia-pathops), outer contours counter-clockwise,
    contours below ``speck``² dropped.  Lines in, lines out: each contour is its points."""
    path = _path(polys)
    path.simplify(fix_winding=True, clockwise=False)
    out = []
    for contour in path.contours:
        p = np.array(contour.points, dtype=np.float64).reshape(-1, 2)
        if len(p) > 1 and np.array_equal(p[0], p[-1]):
            p = p[:-1]
        if len(p) >= 3 and abs(_area(p)) >= max(1.0, speck * speck):
            out.append(p)
    return out


def _oriented(polys: list[np.ndarray]) -> list[np.ndarray]:
    """Raw polygons, outer counter-clockwise and holes clockwise by nesting (as the writer does)."""
    from fontsession.engine.output.outlines import _oriented as orient
    from fontsession.engine.output.spec import GlyphShape

    return [p for p, _ in orient(GlyphShape("x", tuple(polys), 0.0))]


# -- correspondence -------------------------------------------------------------------------------


def _pair_contours(a: list[np.ndarray], b: list[np.ndarray]) -> list[int] | None:
    """For each contour of ``a`` the index of its contour in ``b``, or None."""
    if len(a) != len(b) or not a:
        return None
    if len(a) == 1:
        order = [0]
    else:
        from scipy.optimize import linear_sum_assignment

        def desc(p):
            lo, hi = p.min(axis=0), p.max(axis=0)
            return np.concatenate(((lo + hi) / 2, hi - lo))

        size = max(float(np.ptp(np.concatenate(a), axis=0).max()), 1.0)
        da, db = np.array([desc(p) for p in a]) / size, np.array([desc(p) for p in b]) / size
        cost = np.abs(da[:, None, :] - db[None, :, :]).sum(axis=2)
        rows, cols = linear_sum_assignment(cost)
        order = [int(c) for _, c in sorted(zip(rows, cols, strict=True))]
    for i, j in enumerate(order):
        if (_area(a[i]) > 0) != (_area(b[j]) > 0):
            return None
    return order


def _normalised(p: np.ndarray) -> np.ndarray:
    lo, hi = p.min(axis=0), p.max(axis=0)
    return (p - (lo + hi) / 2) / max(float((hi - lo).max()), 1e-9)


def _cyclic_increasing(pairs: list[tuple[int, int]], nb: int) -> list[tuple[int, int]]:
    """The longest run of ``pairs`` (sorted by their first index) whose second indices also
    increase cyclically."""
    if len(pairs) <= 1:
        return pairs
    best: list[tuple[int, int]] = []
    for s in range(len(pairs)):
        rot = pairs[s:] + pairs[:s]
        base = rot[0][1]
        keys = [(j - base) % nb for _, j in rot]
        # longest increasing subsequence (quadratic: a contour has a few dozen corners)
        n = len(keys)
        length, prev = [1] * n, [-1] * n
        for i in range(n):
            for k in range(i):
                if keys[k] < keys[i] and length[k] + 1 > length[i]:
                    length[i], prev[i] = length[k] + 1, k
        i = int(np.argmax(length))
        seq = []
        while i >= 0:
            seq.append(rot[i])
            i = prev[i]
        if len(seq) > len(best):
            best = seq[::-1]
        if len(best) == len(pairs):
            break
    return sorted(best)


def _extremes(a: np.ndarray, b: np.ndarray, pairs: list) -> list:
    """``pairs`` with the contours' extreme points added (left, bottom, right, top), each
    paired with the other's, in cyclic order."""
    extreme = []
    for f in (lambda p: p[:, 0], lambda p: p[:, 1], lambda p: -p[:, 0], lambda p: -p[:, 1]):
        i, j = int(np.argmin(f(a))), int(np.argmin(f(b)))
        if all(i != p for p, _ in pairs + extreme) and all(j != q for _, q in pairs + extreme):
            extreme.append((i, j))
    return _cyclic_increasing(sorted(pairs + extreme), len(b))


def _corner_directions(p: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions into and out of the corners ``idx`` of closed polygon ``p``, over 2 %
    of its length each side (a corner's own geometry, beside where it is)."""
    cum, length = _arc(p)
    reach = 0.02 * length
    here = p[idx]
    before = _at(p, cum, length, cum[idx] - reach)
    after = _at(p, cum, length, cum[idx] + reach)

    def unit(v):
        n = np.hypot(v[:, 0], v[:, 1])[:, None]
        return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-12)

    return unit(here - before), unit(after - here)


#: Corners are one corner only if their directions in and out agree within this (cosine, 60°).
CORNER_TURN_MATCH = 0.5


def _corner_pairs(a: np.ndarray, b: np.ndarray, ca: np.ndarray, cb: np.ndarray) -> list:
    """Corners of ``a`` and ``b`` that are mutual nearest in the contours' own boxes, among those
    that turn alike (their directions in and out within 60°)."""
    na, nb = _normalised(a), _normalised(b)
    ia, ib = np.flatnonzero(ca), np.flatnonzero(cb)
    pairs: list[tuple[int, int]] = []
    if len(ia) and len(ib):
        d = np.hypot(*(na[ia][:, None, :] - nb[ib][None, :, :]).transpose(2, 0, 1))
        in_a, out_a = _corner_directions(a, ia)
        in_b, out_b = _corner_directions(b, ib)
        alike = (in_a @ in_b.T >= CORNER_TURN_MATCH) & (out_a @ out_b.T >= CORNER_TURN_MATCH)
        d = np.where(alike, d, np.inf)
        near_b, near_a = d.argmin(axis=1), d.argmin(axis=0)
        for k, j in enumerate(near_b):
            if near_a[j] == k and d[k, j] <= CORNER_MATCH:
                pairs.append((int(ia[k]), int(ib[j])))
    return _cyclic_increasing(sorted(pairs), len(b))


#: Points each contour is resampled to when the best cyclic shift between the masters is sought.
SHIFT_SAMPLES = 128


def _shift_pairs(a: np.ndarray, b: np.ndarray, ca: np.ndarray, cb: np.ndarray, snap: float = 0.03) -> list:
    """Every corner of ``a`` paired with the point of ``b`` at the same place along the contour,
    once ``b`` is turned to its best start (the cyclic shift nearest ``a`` in the contours'
    boxes), moved onto a corner of ``b`` within ``snap`` of the way round."""
    k = SHIFT_SAMPLES
    ra, rb = _normalised(_resample(a, 0, 0, k + 1)[:-1]), _normalised(_resample(b, 0, 0, k + 1)[:-1])
    shift = int(np.argmin(_shift_costs(ra, rb)))
    fa, fb = _fractions(a), _fractions(b)
    ib = np.flatnonzero(cb)
    pairs = []
    for i in np.flatnonzero(ca):
        want = (fa[i] + shift / k) % 1.0
        j = int(np.argmin(np.abs((fb - want + 0.5) % 1.0 - 0.5)))
        if len(ib):
            gap = np.abs((fb[ib] - want + 0.5) % 1.0 - 0.5)
            if gap.min() <= snap:
                j = int(ib[np.argmin(gap)])
        pairs.append((int(i), j))
    if not pairs:
        j = int(np.argmin(np.abs((fb - shift / k + 0.5) % 1.0 - 0.5)))
        pairs = [(0, j)]
    return _cyclic_increasing(sorted(set(pairs)), len(b))


def _shift_costs(na: np.ndarray, nb: np.ndarray) -> np.ndarray:
    """``cost[s]`` = the summed squared distance between ``na`` and ``nb`` turned by ``s``
    points (``np.roll(nb, -s)``), every ``s`` at once by FFT correlation."""
    fa, fb = np.fft.rfft(na, axis=0), np.fft.rfft(nb, axis=0)
    corr = np.fft.irfft(np.conj(fa) * fb, n=len(na), axis=0).sum(axis=1)
    return (na * na).sum() + (nb * nb).sum() - 2.0 * corr


def _fractions(p: np.ndarray) -> np.ndarray:
    """Each point's place along closed polygon ``p``, 0 at point 0, as a fraction of the way round."""
    step = np.hypot(*(np.roll(p, -1, axis=0) - p).T)
    cum = np.concatenate(([0.0], np.cumsum(step)[:-1]))
    return cum / max(float(step.sum()), 1e-12)


def _anchors(a: np.ndarray, b: np.ndarray, how: str = "corners"):
    """Corresponding anchor indices of contours ``a`` and ``b``: ``(ia, ib, corner_a, corner_b)``
    — their corners matched (``how="corners"``) or placed by the best shift (``"shift"``, moved
    onto nearby corners of ``b``; ``"slide"``, not)."""
    ca, cb = detect_corners(a), detect_corners(b)
    if how == "corners":
        pairs = _corner_pairs(a, b, ca, cb)
    else:  # "shift", or "slide": the shift's places as they are, not moved onto corners
        pairs = _shift_pairs(a, b, ca, cb, 0.03 if how == "shift" else 0.0)
    if len(pairs) < 2:  # a round contour: its extreme points (as many as agree)
        pairs = _extremes(a, b, pairs)
    return (
        [i for i, _ in pairs],
        [j for _, j in pairs],
        [bool(ca[i]) for i, _ in pairs],
        [bool(cb[j]) for _, j in pairs],
    )


def _resample(p: np.ndarray, s: int, e: int, n: int) -> np.ndarray:
    """``n`` points at even arc length along closed polygon ``p`` from index ``s`` to ``e``
    (cyclic, ``e == s`` meaning all the way round), both ends included."""
    m = len(p)
    span = (e - s) % m or m
    idx = (s + np.arange(span + 1)) % m
    seg = p[idx]
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(seg, axis=0).T))))
    if cum[-1] <= 0:
        return np.repeat(seg[:1], n, axis=0)
    t = np.linspace(0.0, cum[-1], n)
    return np.column_stack((np.interp(t, cum, seg[:, 0]), np.interp(t, cum, seg[:, 1])))


def _arc(p: np.ndarray) -> tuple[np.ndarray, float]:
    """Arc length from point 0 to each point of closed polygon ``p``, and the whole length."""
    step = np.hypot(*(np.roll(p, -1, axis=0) - p).T)
    return np.concatenate(([0.0], np.cumsum(step)[:-1])), float(step.sum())


def _at(p: np.ndarray, cum: np.ndarray, length: float, t: np.ndarray) -> np.ndarray:
    """The points of closed polygon ``p`` at arc lengths ``t`` (any, taken round the contour)."""
    t = np.mod(t, length)
    x = np.concatenate((cum, [length]))
    q = np.vstack((p, p[:1]))
    return np.column_stack((np.interp(t, x, q[:, 0]), np.interp(t, x, q[:, 1])))


#: Samples a piece between anchors is warped at (:func:`_warps`).
WARP_SAMPLES = 32


def _warps(a, cum_a, len_a, b, cum_b, len_b, spans, frame_a, frame_b) -> list:
    """Per piece ``(sa, ea, sb, eb)`` of ``spans`` (arc lengths along ``a`` and ``b``), ``(U,
    V)``: where along the piece of ``b`` (fractions ``V``) each place along the piece of ``a``
    (fractions ``U``) corresponds — dynamic time warping of the two pieces in their contours'
    own boxes (``frame``: centre and size), position and direction both counted, so that a
    bowl meets the bowl and a terminal the terminal even where one master's stretch of it is
    longer than the other's.  Monotone, 0 to 0 and 1 to 1; all pieces warped at once."""
    if not spans:
        return []
    k = WARP_SAMPLES
    u = np.linspace(0.0, 1.0, k)
    sp = np.array(spans, dtype=np.float64)  # (P, 4)
    pa = (_at(a, cum_a, len_a, (sp[:, :1] + (sp[:, 1:2] - sp[:, :1]) * u).ravel()) - frame_a[0]) / frame_a[1]
    pb = (_at(b, cum_b, len_b, (sp[:, 2:3] + (sp[:, 3:4] - sp[:, 2:3]) * u).ravel()) - frame_b[0]) / frame_b[1]
    pa, pb = pa.reshape(len(sp), k, 2), pb.reshape(len(sp), k, 2)

    def tangents(p):
        t = np.gradient(p, axis=1)
        n = np.hypot(t[..., 0], t[..., 1])[..., None]
        return np.divide(t, n, out=np.zeros_like(t), where=n > 1e-12)

    ta, tb = tangents(pa), tangents(pb)
    d = pa[:, :, None, :] - pb[:, None, :, :]
    cost = np.hypot(d[..., 0], d[..., 1])  # (P, k, k)
    d = ta[:, :, None, :] - tb[:, None, :, :]
    cost += 0.25 * np.hypot(d[..., 0], d[..., 1])
    acc = np.empty_like(cost)
    acc[:, 0] = np.cumsum(cost[:, 0], axis=1)
    inf = np.full((len(sp), 1), np.inf)
    zero = np.zeros((len(sp), 1))
    for i in range(1, k):
        prev = acc[:, i - 1]
        m = cost[:, i] + np.minimum(prev, np.concatenate((inf, prev[:, :-1]), axis=1))
        pre = np.concatenate((zero, np.cumsum(cost[:, i], axis=1)[:, :-1]), axis=1)  # row i before j
        acc[:, i] = pre + np.minimum.accumulate(m - pre, axis=1)
    out = []
    ramp = np.linspace(0.0, 1e-9, k)
    for table in acc.tolist():  # the way back, in Python floats: a few dozen steps a piece
        i, j = k - 1, k - 1
        total, count = [0.0] * k, [0] * k
        total[i], count[i] = float(j), 1
        while i or j:
            best = None
            for di, dj in ((1, 1), (1, 0), (0, 1)):
                pi, pj = i - di, j - dj
                if pi >= 0 and pj >= 0 and (best is None or table[pi][pj] < table[best[0]][best[1]]):
                    best = (pi, pj)
            i, j = best
            total[i] += j
            count[i] += 1
        v = np.maximum.accumulate(np.array(total) / np.array(count) / (k - 1))
        v[0], v[-1] = 0.0, 1.0
        out.append((u, v + ramp))  # strictly increasing, for np.interp both ways
    return out


def corresponding(a: np.ndarray, b: np.ndarray, how: str = "corners", warp: bool = True):
    """Contours ``a`` and ``b`` (the same turning) resampled point for point: ``(pa, pb, breaks,
    corner_a, corner_b)`` — ``pa``/``pb`` open polylines from the first anchor round to it again
    (last point = first), ``breaks`` the indices of the anchors and of every other corner of
    either contour (0 and the last included), ``corner_a``/``corner_b`` whether each break is a
    corner of that contour.  A corner of one contour without a partner in the other stays a
    corner there, its place in the other found by :func:`_warps` (``warp``) or by arc length
    between the anchors around it."""
    ia, ib, _, _ = _anchors(a, b, how)
    if not ia:
        return None
    ca, cb = detect_corners(a), detect_corners(b)
    cum_a, len_a = _arc(a)
    cum_b, len_b = _arc(b)
    if len_a <= 0 or len_b <= 0:
        return None
    # samples as dense as the denser contour's points, and at least every MAX_SPACING units: a
    # polygon sparse where it is straight (a built glyph's, simplified) keeps its small round
    # ends, which a spacing from its mean point distance would cut to a chord
    spacing = min(max(1.0, min(len_a / len(a), len_b / len(b))), MAX_SPACING)
    corners_a, corners_b = np.flatnonzero(ca), np.flatnonzero(cb)

    def frame(p):
        lo, hi = p.min(axis=0), p.max(axis=0)
        return (lo + hi) / 2, max(float((hi - lo).max()), 1e-9)

    frame_a, frame_b = frame(a), frame(b)
    pieces_a, pieces_b, breaks, ka, kb = [], [], [0], [], []
    m = len(ia)
    spans = []
    for k in range(m):
        sa, sb = cum_a[ia[k]], cum_b[ib[k]]
        ea = cum_a[ia[(k + 1) % m]] if m > 1 else sa + len_a
        eb = cum_b[ib[(k + 1) % m]] if m > 1 else sb + len_b
        ea += len_a if ea <= sa else 0.0
        eb += len_b if eb <= sb else 0.0
        spans.append((sa, ea, sb, eb))
    long = [k for k, (sa, ea, sb, eb) in enumerate(spans) if warp and max(ea - sa, eb - sb) > 8 * spacing]
    warped = dict(zip(long, _warps(a, cum_a, len_a, b, cum_b, len_b, [spans[k] for k in long], frame_a, frame_b)))
    straight = (np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    for k, (sa, ea, sb, eb) in enumerate(spans):
        wu, wv = warped.get(k, straight)  # the warp: fractions along a's piece, along b's
        # every corner of either contour inside the piece: [corner in a, corner in b, fraction
        # along a's piece, along b's] — a corner's own fraction exact, the other's by the warp
        cuts = [[bool(ca[ia[k]]), bool(cb[ib[k]]), 0.0, 0.0]]
        for corners, cum, length, s0, e0, mine in (
            (corners_a, cum_a, len_a, sa, ea, 0),
            (corners_b, cum_b, len_b, sb, eb, 1),
        ):
            for i in corners:
                f = ((cum[i] - s0) % length) / (e0 - s0)
                fa = f if mine == 0 else float(np.interp(f, wv, wu))
                if not 1e-6 < fa < 1 - 1e-6:
                    continue
                near = [c for c in cuts if abs(c[2] - fa) < 0.01 and not c[mine]]
                if near:  # the other's corner there: one break, each on its own corner
                    near[0][mine] = True
                    near[0][2 + mine] = f
                else:
                    cut = [mine == 0, mine == 1, fa, f if mine == 1 else float(np.interp(f, wu, wv))]
                    cuts.append(cut)
        cuts.sort(key=lambda c: c[2])
        if any(q[3] <= p[3] for p, q in zip(cuts, cuts[1:], strict=False)):
            return None  # corners in another order in the two: not this way
        for j, (cka, ckb, f, fb) in enumerate(cuts):
            g, gb = (cuts[j + 1][2], cuts[j + 1][3]) if j + 1 < len(cuts) else (1.0, 1.0)
            span = max((ea - sa) * (g - f), (eb - sb) * (gb - fb))
            n = int(min(400, max(2, round(span / spacing) + 1)))
            u = np.linspace(f, g, n)
            # the warp, pinned to both ends' own fractions
            t = np.linspace(0.0, 1.0, n)
            v = np.interp(u, wu, wv)
            v += (fb - v[0]) * (1 - t) + (gb - v[-1]) * t
            ra = _at(a, cum_a, len_a, sa + (ea - sa) * u)
            rb = _at(b, cum_b, len_b, sb + (eb - sb) * v)
            pieces_a.append(ra if not pieces_a else ra[1:])
            pieces_b.append(rb if not pieces_b else rb[1:])
            breaks.append(breaks[-1] + n - 1)
            ka.append(cka)
            kb.append(ckb)
    pa, pb = np.concatenate(pieces_a), np.concatenate(pieces_b)
    pa[-1], pb[-1] = pa[0], pb[0]
    return pa, pb, breaks, ka + ka[:1], kb + kb[:1]


# -- fitting both masters at once -------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1e-12 else v


def _straight(d: np.ndarray, tol: float) -> bool:
    a, b = d[0], d[-1]
    ab = b - a
    n = float(np.hypot(*ab))
    if n < 1e-9:
        return float(np.hypot(*(d - a).T).max()) <= tol
    dist = np.abs((d[:, 0] - a[0]) * ab[1] - (d[:, 1] - a[1]) * ab[0]) / n
    return float(dist.max()) <= tol


def _tangent(p: np.ndarray, i: int, corner: bool, forward: bool) -> np.ndarray:
    """Tangent at ``p[i]`` of a closed polyline (last point = first) pointing into the piece
    that starts (``forward``) or ends there: one-sided at a corner, central elsewhere."""
    n = len(p)
    if not corner:
        prev = p[i - 1] if i > 0 else p[n - 2]
        nxt = p[i + 1] if i < n - 1 else p[1]
        t = _unit(nxt - prev)
        return t if forward else -t
    if forward:
        return _end_tangent(p[i : i + 3])
    return _end_tangent(p[max(0, i - 2) : i + 1][::-1])


def _fit_jobs(points: list[np.ndarray], jobs: list, tol: float) -> list[list]:
    """Cubics for each job ``(a, b, [t1 per master], [t2 per master])`` over the masters'
    ``points`` (the same layout), all jobs fitted together round by round (the fitter's
    ranges, :class:`~.curves._Ranges`, one per master); a range is split, in every master at
    once, where the master with the larger error errs most.  Per job, a list of cubics, each
    a list of ``(4, 2)`` control points per master."""
    from fontsession.engine.output.curves import _central_tangents, _leaves_in_order, _Ranges, _split_nodes

    if not jobs:
        return []
    masters = len(points)
    a = np.array([j[0] for j in jobs], dtype=np.int64)
    b = np.array([j[1] for j in jobs], dtype=np.int64)
    t1 = [np.array([j[2][m] for j in jobs], dtype=np.float64).reshape(-1, 2) for m in range(masters)]
    t2 = [np.array([j[3][m] for j in jobs], dtype=np.float64).reshape(-1, 2) for m in range(masters)]
    node = np.arange(len(jobs))
    leaf: dict[int, list] = {}
    kids: dict[int, tuple[int, int]] = {}
    count = len(jobs)
    rounds = 0
    while len(node):
        rounds += 1
        n = b - a + 1
        two = n == 2
        for k in np.flatnonzero(two):  # a straight cubic: handles a third along the chord
            leaf[int(node[k])] = [
                np.array([P[a[k]], P[a[k]] + (P[b[k]] - P[a[k]]) / 3, P[b[k]] - (P[b[k]] - P[a[k]]) / 3, P[b[k]]])
                for P in points
            ]
        rest = ~two
        if not rest.any():
            break
        ids, ar, nr = node[rest], a[rest], n[rest]
        fits, errs, splits = [], [], []
        for m, P in enumerate(points):
            r = _Ranges(P, ar, nr, t1[m][rest], t2[m][rest])
            u = r.chord_params()
            bez, q, err, split = r.fit_once(u)
            u2 = r.reparameterize(bez, u, q)  # one Newton step, kept where it helps
            bez2, _, err2, split2 = r.fit_once(u2)
            better = err2 < err
            bez[better], err[better], split[better] = bez2[better], err2[better], split2[better]
            fits.append(bez)
            errs.append(err)
            splits.append(split)
        worst = np.maximum.reduce(errs)
        which = np.argmax(np.stack(errs), axis=0)
        split = np.choose(which, splits)
        done = (worst <= tol) | (nr < 5) | (rounds > 14)
        for k in np.flatnonzero(done):
            leaf[int(ids[k])] = [fits[m][k] for m in range(masters)]
        todo = ~done
        if not todo.any():
            break
        s = np.clip(split[todo], 1, nr[todo] - 2)
        g = ar[todo] + s
        tcs = [_central_tangents(P[g - 1], P[g], P[g + 1]) for P in points]
        left, right, count = _split_nodes(kids, ids[todo], count)
        end = ar[todo] + nr[todo] - 1
        a, b = np.concatenate((ar[todo], g)), np.concatenate((g, end))
        t1 = [np.concatenate((t1[m][rest][todo], tcs[m])) for m in range(masters)]
        t2 = [np.concatenate((-tcs[m], t2[m][rest][todo])) for m in range(masters)]
        node = np.concatenate((left, right))
    return _leaves_in_order(kids, leaf, len(jobs))


# -- a glyph ------------------------------------------------------------------------------------------


@dataclass
class Prepared:
    """One glyph's masters put into correspondence, ready to be fitted."""

    contours: list  # (pa, pb, breaks, corners_a, corners_b) per contour
    overlap: bool  # contours overlap: OVERLAP_SIMPLE is set
    how: str  # "united" or "overlapping"


def _crosses_itself(p: np.ndarray) -> bool:
    """Polygon ``p`` loops over itself: its area under the nonzero rule (skia-pathops) is not
    its signed area (beyond a unit or a thousandth)."""
    path = _path([p])
    path.simplify(fix_winding=True, clockwise=False)
    return abs(path.area - abs(_area(p))) > max(4.0, 1e-3 * abs(_area(p)))


#: Points a contour is resampled to for its total turning (:func:`_turning`).
TURNING_SAMPLES = 200
#: The halfway contour may turn this much (degrees, summed) more than the more turning master.
EXTRA_TURNING = 90.0


def _turning(p: np.ndarray) -> float:
    """Total absolute turning (degrees) of the closed polyline ``p`` (last point = first),
    resampled evenly: 360 for a convex contour, more for every bend back; a fold adds ~360."""
    cum, length = _arc(p[:-1])
    if length <= 0:
        return 0.0
    q = _at(p[:-1], cum, length, np.linspace(0.0, length, TURNING_SAMPLES, endpoint=False))
    d = np.roll(q, -1, axis=0) - q
    ang = np.arctan2(d[:, 1], d[:, 0])
    turn = (np.diff(np.concatenate((ang, ang[:1]))) + np.pi) % (2 * np.pi) - np.pi
    return float(np.degrees(np.abs(turn).sum()))


def _between_ok(pa: np.ndarray, pb: np.ndarray) -> bool:
    """The outline halfway between two corresponding contours turns as they do, keeps half
    their area, does not loop over itself and bends no more than they do (a wrong
    correspondence folds it)."""
    aa, ab = _area(pa), _area(pb)
    mid = (pa + pb) / 2
    am = _area(mid)
    if (am > 0) != (aa > 0) or abs(am) < 0.5 * min(abs(aa), abs(ab)):
        return False
    if _turning(mid) > max(_turning(pa), _turning(pb)) + EXTRA_TURNING:
        return False
    return not _crosses_itself(mid)


def _unturned(pa: np.ndarray, pb: np.ndarray) -> bool:
    """No cyclic shift of ``pb``'s points (sampled) lies nearer ``pa``'s than no shift, in the
    contours' own boxes: the correspondence starts where it should (what ``interpolatable``
    calls a wrong start point otherwise)."""
    n = len(pa) - 1
    idx = np.linspace(0, n, min(n, SHIFT_SAMPLES), endpoint=False).astype(int)
    na, nb = _normalised(pa[idx]), _normalised(pb[idx])
    cost = _shift_costs(na, nb)
    best = int(np.argmin(cost))
    near = min(best, len(idx) - best) <= max(1, len(idx) // 32)  # a few samples: the shapes differ
    return near or cost[0] <= 1.05 * cost[best] + 1e-9


#: The ways a contour pair is put into correspondence, tried in turn: anchors (matched
#: corners, the best shift moved onto corners, the best shift as it is) and whether the pieces
#: between them are warped (:func:`_warps`) or matched by arc length.
ANCHORINGS = (
    ("corners", True),
    ("corners", False),
    ("shift", True),
    ("shift", False),
    ("slide", True),
    ("slide", False),
)


def prepare_glyph(polys_a, polys_b, speck: float) -> Prepared | None:
    """One glyph's two masters (polygons in font units) as corresponding contours, or None."""
    for how in ("united", "overlapping"):
        if how == "united":
            a, b = united(polys_a, speck), united(polys_b, speck)
        else:
            a, b = _oriented(polys_a), _oriented(polys_b)
        order = _pair_contours(a, b)
        if order is None:
            continue
        done = []
        for i, j in enumerate(order):
            ra, rb = a[i][::-1].copy(), b[j][::-1].copy()  # TrueType: outer clockwise
            for anchors, warp in ANCHORINGS:
                c = corresponding(ra, rb, anchors, warp)
                if c is not None and _unturned(c[0], c[1]) and _between_ok(c[0], c[1]):
                    done.append(c)
                    break
            else:
                break
        else:
            return Prepared(done, how == "overlapping" and len(a) > 1, how)
    return None


def fit_glyphs(prepared: dict, tol: float = FIT_TOLERANCE) -> dict:
    """Name -> ``[Regular glyph, Bold glyph]`` (fontTools glyf glyphs, compatible) for each
    :class:`Prepared` of ``prepared``, all fitted together; a glyph whose TrueType masters came
    out different is left out."""
    from fontTools.ttLib.tables._g_l_y_f import flagOverlapSimple

    arrays: list[list[np.ndarray]] = [[], []]
    jobs: list = []
    plans: dict = {}
    offset = 0
    for name, prep in prepared.items():
        contours = []
        for pa, pb, breaks, ka, kb in prep.contours:
            masters = [pa, pb]
            pieces = []
            for k in range(len(breaks) - 1):
                s, e = breaks[k], breaks[k + 1]
                if _straight(pa[s : e + 1], tol) and _straight(pb[s : e + 1], tol):
                    pieces.append(("line", [tuple(p[e]) for p in masters]))
                    continue
                t1 = [_tangent(p, s, kind[k], True) for p, kind in zip(masters, (ka, kb), strict=True)]
                t2 = [_tangent(p, e, kind[k + 1], False) for p, kind in zip(masters, (ka, kb), strict=True)]
                pieces.append(("curve", len(jobs)))
                jobs.append((offset + s, offset + e, t1, t2))
            contours.append(([tuple(pa[0]), tuple(pb[0])], pieces))
            arrays[0].append(pa)
            arrays[1].append(pb)
            offset += len(pa)
        plans[name] = contours
    fitted = _fit_jobs([np.concatenate(x) for x in arrays], jobs, tol) if jobs else []
    out = {}
    for name, contours in plans.items():
        segs = []
        for starts, pieces in contours:
            body = []
            for kind, what in pieces:
                if kind == "line":
                    body.append(("line", what))
                else:
                    for cubic in fitted[what]:
                        body.append(("curve", [(tuple(c[1]), tuple(c[2]), tuple(c[3])) for c in cubic]))
            segs.append((starts, body))
        glyphs = _glyphs(segs, 2)
        if glyphs is None:
            continue
        if prepared[name].overlap:
            for g in glyphs:
                g.flags[0] |= flagOverlapSimple
        out[name] = glyphs
    return out


def _glyphs(contours: list, masters: int):
    """The TrueType glyphs of each master from :func:`fit_together`'s contours, cubics made
    quadratic over all masters at once; None if they came out different."""
    from fontTools.cu2qu import curves_to_quadratic
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    pens = [TTGlyphPen(None) for _ in range(masters)]
    for starts, segments in contours:
        if not segments:
            continue
        for m in range(masters):
            pens[m].moveTo(_r(starts[m]))
        cur = list(starts)
        for kind, per in segments:
            if kind == "line":
                for m in range(masters):
                    pens[m].lineTo(_r(per[m]))
                    cur[m] = per[m]
                continue
            curves = [[cur[m], per[m][0], per[m][1], per[m][2]] for m in range(masters)]
            quads = curves_to_quadratic(curves, [QUAD_TOLERANCE] * masters)
            for m in range(masters):
                pens[m].qCurveTo(*(_r(p) for p in quads[m][1:]))
                cur[m] = per[m][2]
        for pen in pens:
            pen.closePath()
    glyphs = [pen.glyph() for pen in pens]
    ref = glyphs[0]
    for g in glyphs[1:]:
        if g.numberOfContours != ref.numberOfContours:
            return None
        if ref.numberOfContours > 0 and (
            list(g.endPtsOfContours) != list(ref.endPtsOfContours)
            or [f & 1 for f in g.flags] != [f & 1 for f in ref.flags]
        ):
            return None
    return glyphs


def _r(p):
    return (float(p[0]), float(p[1]))


# -- the font ------------------------------------------------------------------------------------------


#: The weights of the masters and the named instances: ``wght`` 400 (default) to 700.
MASTERS = {"Regular": 400, "Bold": 700}


@dataclass
class Variation:
    """What varies in a variable font and what does not."""

    glyphs: int = 0  # glyphs of the font (.notdef and the spaces included)
    outlines: int = 0  # simple glyphs drawn in both masters
    compatible: int = 0  # ... of which vary (the rest keep the Regular in both)
    overlapping: int = 0  # compatible only with their overlaps kept (OVERLAP_SIMPLE)
    composites: int = 0  # composites whose component offsets vary
    fixed: list = field(default_factory=list)  # characters that do not vary: Regular in both

    def as_json(self) -> dict:
        return {
            "glyphs": self.glyphs,
            "outlines": self.outlines,
            "compatible": self.compatible,
            "overlapping": self.overlapping,
            "composites": self.composites,
            "not_varied": "".join(self.fixed),
        }


def build_variable(regular, bold, regular_ttf=None):
    """A variable TrueType font, ``wght`` 400–700, from the format-neutral fonts ``regular`` and
    ``bold`` (:class:`~.fontbuild.Built`, their specs' polygons refitted here compatibly): the
    Regular's names, metrics, kerning and marks, both masters' outlines and advances.  Returns
    ``(TTFont, Variation)``.  ``regular_ttf``: the Regular's TrueType font if the caller has
    built it already (it is changed)."""
    import copy

    from fontTools.designspaceLib import AxisDescriptor, DesignSpaceDocument, InstanceDescriptor, SourceDescriptor
    from fontTools.otlLib.builder import buildStatTable
    from fontTools.varLib import build as varlib_build

    from fontsession.engine.output.fontbuild import build_ttfont, glyph_name

    reg_tt = build_ttfont(regular, ttf=True) if regular_ttf is None else regular_ttf
    bold_tt = copy.deepcopy(reg_tt)
    rs = {glyph_name(g.char): g for g in regular.spec.glyphs}
    bs = {glyph_name(g.char): g for g in bold.spec.glyphs}
    speck = SPECK * float(regular.spec.cap_height)
    info = Variation(glyphs=len(regular.order))
    prepared = {}
    for name, g in rs.items():
        if g.components is not None:
            continue
        info.outlines += 1
        h = bs.get(name)
        if h is None or h.components is not None:
            continue
        prep = prepare_glyph(polygons(g), polygons(h), speck)
        if prep is not None:
            prepared[name] = prep
    fitted = fit_glyphs(prepared)
    for name, g in rs.items():
        if g.components is None and name not in fitted:
            info.fixed.append(g.char)
    info.compatible = len(fitted)
    info.overlapping = sum(1 for n in fitted if prepared[n].overlap)
    rg, bg = reg_tt["glyf"], bold_tt["glyf"]
    for name, (a, b) in fitted.items():
        rg[name], bg[name] = a, b
    for name, comps in regular.components.items():
        other = bold.components.get(name)
        if other is not None and [c[0] for c in other] == [c[0] for c in comps]:
            for comp, (_, dx, dy) in zip(bg[name].components, other, strict=True):
                comp.x, comp.y = dx, dy
            info.composites += 1
    fixed_names = {glyph_name(c) for c in info.fixed}
    for tt, built in ((reg_tt, regular), (bold_tt, bold)):
        glyf, hmtx = tt["glyf"], tt["hmtx"]
        for name in regular.order:
            glyph = glyf[name]
            glyph.recalcBounds(glyf)
            width = hmtx[name][0]
            if built is bold and name in bold.advances and name not in fixed_names:
                width = bold.advances[name]
            hmtx[name] = (width, getattr(glyph, "xMin", 0) if glyph.numberOfContours else 0)

    doc = DesignSpaceDocument()
    axis = AxisDescriptor()
    axis.tag, axis.name = "wght", "Weight"
    axis.minimum, axis.default, axis.maximum = MASTERS["Regular"], MASTERS["Regular"], MASTERS["Bold"]
    doc.addAxis(axis)
    family = regular.names.family
    for style, tt in (("Regular", reg_tt), ("Bold", bold_tt)):
        src = SourceDescriptor()
        src.font, src.name = tt, style
        src.familyName, src.styleName = family, style
        src.location = {"Weight": MASTERS[style]}
        doc.addSource(src)
    for style, value in MASTERS.items():
        inst = InstanceDescriptor()
        inst.familyName, inst.styleName = family, style
        inst.postScriptFontName = f"{regular.names.ps.split('-')[0]}-{style}"
        inst.location = {"Weight": value}
        doc.addInstance(inst)
    vf, _, _ = varlib_build(doc, exclude=["STAT"])
    weight = [
        {"value": 400, "name": "Regular", "flags": 0x2, "linkedValue": 700},
        {"value": 700, "name": "Bold"},
    ]
    buildStatTable(vf, [{"tag": "wght", "name": "Weight", "values": weight}], elidedFallbackName=2, macNames=False)
    return vf, info
