"""Dense polygons back to curves (fontsession.engine.output.curves).

Every fit is checked against an independent oracle: the Béziers are evaluated
densely and the distance of every input point to that polyline is measured.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from fontTools.pens.recordingPen import RecordingPen
from helpers import FONTS, shoelace

from fontsession.engine.output import curves
from fontsession.engine.output.curves import detect_corners, draw_contours, fit_contour

# -- independent geometry ------------------------------------------------------------


def evaluate(segments, samples: int = 200) -> np.ndarray:
    """Dense polyline through the fitted contour (lines and cubics)."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    out, cur = [], None
    for op, pts in segments:
        if op == "moveTo":
            cur = np.array(pts[0])
        elif op == "lineTo":
            q = np.array(pts[0])
            out.append(cur + (q - cur) * t)
            cur = q
        elif op == "curveTo":
            c1, c2, q = (np.array(p) for p in pts)
            out.append((1 - t) ** 3 * cur + 3 * t * (1 - t) ** 2 * c1 + 3 * t * t * (1 - t) * c2 + t**3 * q)
            cur = q
    return np.vstack(out)


def distance_to_polyline(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    a, b = poly[:-1], poly[1:]
    ab = b - a
    best = np.empty(len(pts))
    for i in range(0, len(pts), 64):
        q = pts[i : i + 64]
        t = np.einsum("pij,ij->pi", q[:, None] - a[None], ab) / np.maximum((ab * ab).sum(1), 1e-300)
        t = np.clip(t, 0.0, 1.0)
        d = np.linalg.norm(q[:, None] - (a[None] + t[..., None] * ab[None]), axis=2)
        best[i : i + 64] = d.min(axis=1)
    return best


def max_error(points, segments) -> float:
    return float(distance_to_polyline(np.asarray(points, float), evaluate(segments)).max())


def on_curve(segments) -> list[tuple[float, float]]:
    return [tuple(pts[-1]) for op, pts in segments if op in ("moveTo", "lineTo", "curveTo")]


def ops(segments) -> list[str]:
    return [op for op, _ in segments]


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def joins(segments):
    """(incoming direction, outgoing direction, point) at every on-curve point
    of the closed contour, from the control polygon."""
    body = [(op, [np.array(p) for p in pts]) for op, pts in segments if op in ("lineTo", "curveTo")]
    start = np.array(segments[0][1][0])
    out = []
    for k, (op, pts) in enumerate(body):
        prev_end = start if k == 0 else body[k - 1][1][-1]
        nxt_op, nxt = body[(k + 1) % len(body)]
        end = pts[-1]
        incoming = end - (pts[-2] if op == "curveTo" else prev_end)
        outgoing = (nxt[0] if nxt_op == "curveTo" else nxt[-1]) - end
        out.append((unit(incoming), unit(outgoing), end))
    return out


def angle(u, v) -> float:
    return abs(math.degrees(math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)))


# -- shapes -----------------------------------------------------------------------------


def circle(r=300.0, n=200, centre=(0.0, 0.0)) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.c_[centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]


def densify(corners, step=5.0) -> np.ndarray:
    corners = np.asarray(corners, float)
    out = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        k = max(1, int(math.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(k)[:, None] / k))
    return np.vstack(out)


def rounded_rect(w=400.0, h=300.0, r=60.0, step=5.0) -> np.ndarray:
    """Counter-clockwise, starting at the right end of the top side's arc."""
    cx = [w / 2 - r, -w / 2 + r, -w / 2 + r, w / 2 - r]
    cy = [h / 2 - r, h / 2 - r, -h / 2 + r, -h / 2 + r]
    pts = []
    for k in range(4):
        a0 = k * np.pi / 2
        m = int(math.ceil(r * np.pi / 2 / step))
        th = a0 + np.arange(m) / m * np.pi / 2
        pts.append(np.c_[cx[k] + r * np.cos(th), cy[k] + r * np.sin(th)])
        nk, th1 = (k + 1) % 4, a0 + np.pi / 2
        a = np.array([cx[k] + r * np.cos(th1), cy[k] + r * np.sin(th1)])
        b = np.array([cx[nk] + r * np.cos(th1), cy[nk] + r * np.sin(th1)])
        q = int(math.ceil(np.linalg.norm(b - a) / step))
        pts.append(a + (b - a) * (np.arange(q)[:, None] / q))
    return np.vstack(pts)


SQUARE = np.array([[0.0, 0.0], [500.0, 0.0], [500.0, 500.0], [0.0, 500.0]])
ELL = np.array([[0.0, 0.0], [400.0, 0.0], [400.0, 100.0], [100.0, 100.0], [100.0, 700.0], [0.0, 700.0]])


# -- tests ------------------------------------------------------------------------------


@pytest.mark.parametrize("reverse", [False, True])
def test_circle_fits_with_few_smooth_curves(reverse):
    pts = circle()
    if reverse:
        pts = pts[::-1].copy()
    segs = fit_contour(pts, None, 1.0)
    assert ops(segs)[0] == "moveTo" and ops(segs)[-1] == "closePath"
    assert ops(segs).count("lineTo") == 0
    assert 2 <= ops(segs).count("curveTo") <= 8
    assert max_error(pts, segs) <= 1.0
    # closed exactly, orientation kept
    assert segs[-2][1][-1] == segs[0][1][0]
    assert np.sign(shoelace(evaluate(segs))) == np.sign(shoelace(pts))
    # no corner anywhere: every join is tangent-continuous
    for inc, out, _ in joins(segs):
        assert angle(inc, out) < 0.5


def test_circle_is_split_at_extremes_with_axis_tangents():
    segs = fit_contour(circle(), None, 1.0)
    pts = np.array(on_curve(segs))
    # every on-curve point is one of the four extremes
    assert len(pts) == len({tuple(p) for p in pts}) + 1  # start repeated at the end
    for p in pts:
        assert min(abs(p[0]), abs(p[1])) < 1e-6 and abs(np.hypot(*p) - 300) < 1e-6
    for inc, _out, p in joins(segs):
        axis = 1 if abs(p[0]) > abs(p[1]) else 0  # x extreme -> vertical tangent
        assert abs(inc[axis]) == pytest.approx(1.0)


@pytest.mark.parametrize("dense", [False, True])
def test_square_keeps_its_four_corners_as_lines(dense):
    pts = densify(SQUARE) if dense else SQUARE
    segs = fit_contour(pts, None, 1.0)
    assert ops(segs) == ["moveTo"] + ["lineTo"] * 4 + ["closePath"]
    assert set(on_curve(segs)) == {tuple(p) for p in SQUARE}
    assert max_error(pts, segs) <= 1e-9


def test_l_shape_keeps_six_corners():
    pts = densify(ELL, step=4.0)
    segs = fit_contour(pts, None, 1.0)
    assert ops(segs) == ["moveTo"] + ["lineTo"] * 6 + ["closePath"]
    assert set(on_curve(segs)) == {tuple(p) for p in ELL}


def test_rounded_rectangle_keeps_straight_sides_as_lines():
    pts = rounded_rect()
    segs = fit_contour(pts, None, 1.0)
    assert ops(segs).count("lineTo") == 4
    assert 4 <= ops(segs).count("curveTo") <= 8
    assert max_error(pts, segs) <= 1.0
    body = [(op, pts_) for op, pts_ in segs if op in ("lineTo", "curveTo")]
    start = segs[0][1][0]
    prev = start
    sides = []
    for op, p in body:
        if op == "lineTo":
            a, b = np.array(prev), np.array(p[0])
            sides.append((a, b))
        prev = p[-1]
    for a, b in sides:
        # exactly horizontal or vertical, and (nearly) the whole straight part
        assert min(abs(a[0] - b[0]), abs(a[1] - b[1])) < 1e-6
        length = np.linalg.norm(b - a)
        assert length == pytest.approx(280.0, abs=6) or length == pytest.approx(180.0, abs=6)
    # the arcs leave the sides tangentially: no kink anywhere
    for inc, out, _ in joins(segs):
        assert angle(inc, out) < 0.5


def test_given_corner_mask_is_kept():
    pts = circle(n=120)
    mask = np.zeros(len(pts), bool)
    mask[[10, 70]] = True
    segs = fit_contour(pts, mask, 1.0)
    on = set(on_curve(segs))
    assert tuple(pts[10]) in on and tuple(pts[70]) in on
    assert max_error(pts, segs) <= 1.0
    # a marked point in the middle of a straight side stays on-curve too
    sq = densify(SQUARE, step=10.0)
    mask = np.zeros(len(sq), bool)
    mid = 25  # (250, 0)
    assert tuple(sq[mid]) == (250.0, 0.0)
    mask[mid] = True
    segs = fit_contour(sq, mask, 1.0)
    assert (250.0, 0.0) in set(on_curve(segs))
    assert ops(segs).count("lineTo") == 5


def blurred_square(side=500.0, arm=3.0, step=10.0) -> np.ndarray:
    """A square whose corners turn in three steps of 30° with 3-unit arms:
    no single vertex turns by more than 35°."""
    pts, p, d = [], np.zeros(2), np.array([1.0, 0.0])
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    for _ in range(4):
        n = int(side / step)
        pts.extend(p + d * k * step for k in range(n))
        p = p + d * n * step
        for t in range(3):
            d = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
            if t < 2:
                pts.append(p)
                p = p + d * arm
    return np.array(pts)


def test_blurred_corner_is_detected():
    pts = blurred_square()
    found = np.flatnonzero(detect_corners(pts))
    assert len(found) == 4
    assert len(np.flatnonzero(detect_corners(circle()))) == 0
    segs = fit_contour(pts, None, 1.0)
    assert ops(segs).count("curveTo") == 0
    assert max_error(pts, segs) <= 1e-9


def test_noisy_and_closing_duplicate_input():
    rng = np.random.default_rng(3)
    pts = circle(n=300) + rng.normal(0.0, 0.15, (300, 2))
    pts = np.vstack([pts, pts[:1]])  # repeated closing point
    segs = fit_contour(pts, None, 1.0)
    assert max_error(pts, segs) <= 1.0
    assert ops(segs).count("curveTo") <= 16


def test_degenerate_and_invalid_input():
    assert fit_contour(np.array([[0.0, 0.0], [1.0, 1.0]]), None, 1.0) == []
    tri = np.array([[0.0, 0.0], [100.0, 0.0], [50.0, 80.0]])
    assert ops(fit_contour(tri, None, 1.0)) == ["moveTo"] + ["lineTo"] * 3 + ["closePath"]
    with pytest.raises(ValueError):
        fit_contour(np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 0.0]]), None, 1.0)
    with pytest.raises(ValueError):
        fit_contour(np.zeros((5, 3)), None, 1.0)
    with pytest.raises(ValueError):
        fit_contour(tri, None, 0.0)


def test_draw_contours_replays_into_any_pen():
    a = fit_contour(circle(), None, 1.0)
    b = fit_contour(densify(SQUARE), None, 1.0)
    pen = RecordingPen()
    draw_contours([a, b], pen)
    assert pen.value == a + b
    flat = RecordingPen()
    draw_contours(a + b, flat)  # a flat RecordingPen.value works as well
    assert flat.value == a + b


def _template_contours():
    from fontsession.engine.glyphs.outline import open_font, polygons, resample

    fonts = sorted(FONTS.glob("*"))[:3]
    if not fonts:
        pytest.skip("no template fonts")
    out = []
    for path in fonts:
        src = open_font(path)
        for ch in "aegOS&":
            try:
                outline = src.outline(ch)
            except Exception:
                continue
            for poly in polygons(outline, 0.0005):
                out.append(resample(poly * 700.0, 5.0))  # cap height 700 units
    return out


def test_real_glyph_contours_within_tolerance_and_fast():
    contours = _template_contours()
    assert len(contours) >= 20
    start = time.perf_counter()
    fits = [fit_contour(c, None, 1.0) for c in contours]
    per_contour = (time.perf_counter() - start) / len(contours)
    for c, segs in zip(contours, fits):
        assert max_error(c, segs) <= 1.0
        # far fewer segments than points
        assert len(segs) < len(c) / 8
    # measured ~3.5 ms on a loaded 2-core machine; the bound is generous
    assert per_contour < 0.030


def test_a_straight_run_with_tangents_along_it_stays_near_its_points():
    """Three nearly collinear points whose end tangents lie along the run make the
    least-squares system near-singular; the cubic must not shoot its handles off
    (a synthesized q once got control points 200 000 units away: the font writer crashed)."""
    d = np.array(
        [
            [56.86567115607068, 336.8352516548021],
            [52.44244642407096, 323.65503821101504],
            [48.91176982584592, 310.04906523276026],
        ]
    )
    t1 = np.array([-0.21335144, -0.97697552])
    t2 = np.array([0.21334554, 0.97697681])
    out: list = []
    curves._fit_cubic(d, t1 / np.linalg.norm(t1), t2 / np.linalg.norm(t2), 1.0, out)
    pts = np.vstack(out)
    assert np.all(pts.min(axis=0) >= d.min(axis=0) - 5) and np.all(pts.max(axis=0) <= d.max(axis=0) + 5)


def _bounds_of_calls(calls):
    """The exact bounds of the drawn curves (not of their control points)."""
    from fontTools.pens.boundsPen import BoundsPen

    pen = BoundsPen(None)
    draw_contours(calls, pen)
    x0, y0, x1, y1 = pen.bounds
    return np.array([x0, y0]), np.array([x1, y1])


def test_a_long_flat_side_between_rounded_corners_does_not_bow_out():
    """A bar's top: rounded corners sampled densely, the flat between them one long segment.
    Errors measured at the points alone let one cubic bow 3 units over it (seen in an export)."""
    t = np.linspace(0.0, np.pi / 2, 8)
    r = 8.0
    right = np.stack([162.0 + r * np.cos(t), 712.0 + r * np.sin(t)], axis=1)  # (170,712) → (162,720)
    left = np.stack([108.0 - r * np.sin(t), 712.0 + r * np.cos(t)], axis=1)  # (108,720) → (100,712)
    top = np.concatenate([right, left])
    outline = np.concatenate([[[170.0, 0.0]], top, [[100.0, 0.0]]])
    calls = fit_contour(outline, None, 1.0)
    lo, hi = _bounds_of_calls(calls)
    # the curve never stands more than the tolerance above the flat top (it stood 3 above)
    assert hi[1] <= 720.0 + 1.0 + 1e-9, hi
    assert lo[0] >= 100.0 - 1.0 - 1e-9 and hi[0] <= 170.0 + 1.0 + 1e-9


def test_roll_is_numpys():
    """The slices ``_roll`` joins give ``np.roll(x, k, axis=0)`` exactly, for every shift."""
    from fontsession.engine.output.curves import _roll

    rng = np.random.default_rng(3)
    for x in (rng.normal(size=(7, 2)), rng.normal(size=5), rng.random(6) > 0.5, np.zeros((1, 2))):
        for k in range(-9, 10):
            got = _roll(x, k)
            assert got.dtype == x.dtype and np.array_equal(got, np.roll(x, k, axis=0))
            assert got is not x


# -- Douglas–Peucker against the plain recursion ------------------------------------------


def _recursive_dp(d: np.ndarray, tol: float, fixed, min_arc: float = 0.0) -> list[int]:
    """The textbook recursion: split a range at its farthest point (the first of equals)
    while that is farther than ``tol`` from the chord and the range is at least ``min_arc``
    long — point-to-segment distance computed as the module does, one range at a time."""
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(d, axis=0).T))))
    keep = set(int(i) for i in fixed) | {0, len(d) - 1}

    def split(i: int, j: int) -> None:
        if j - i < 2 or arc[j] - arc[i] < min_arc:
            return
        ab, rel = d[j] - d[i], d[i + 1 : j] - d[i]
        den = ab[0] ** 2 + ab[1] ** 2
        t = (rel[:, 0] * ab[0] + rel[:, 1] * ab[1]) / den if den > 1e-24 else np.zeros(len(rel))
        t = np.clip(t, 0.0, 1.0)
        dev = np.hypot(rel[:, 0] - t * ab[0], rel[:, 1] - t * ab[1])
        if dev.max() > tol:
            m = i + 1 + int(np.argmax(dev))
            keep.add(m)
            split(i, m)
            split(m, j)

    ends = sorted(keep)
    for i, j in zip(ends, ends[1:]):
        split(i, j)
    return sorted(keep)


@pytest.mark.parametrize("tol,min_arc", [(0.25, 0.0), (2.0, 0.0), (1.0, 30.0)])
def test_douglas_peucker_keeps_what_the_recursion_keeps(tol, min_arc):
    rng = np.random.default_rng(7)
    lines = [np.cumsum(rng.normal(size=(n, 2)) * 3.0, axis=0) for n in (3, 40, 400)]
    lines += [np.vstack([c, c[:1]]) for c in (circle(), rounded_rect(), densify(ELL), *_template_contours()[:6])]
    for d in lines:
        fixed = np.unique(np.r_[0, len(d) - 1, rng.integers(0, len(d), 2)])
        kept, _sag = curves._douglas_peucker(d, tol, fixed, min_arc)
        assert kept.tolist() == _recursive_dp(d, tol, fixed, min_arc)


def test_simplifying_many_closed_contours_at_once_is_simplifying_each():
    contours = [circle(), rounded_rect(), densify(SQUARE), SQUARE[:3], np.zeros((0, 2)), *_template_contours()[:8]]
    together = curves.simplify_closed_all(contours, 0.25)
    assert len(together) == len(contours)
    for c, t in zip(contours, together):
        assert np.array_equal(t, curves.simplify_closed(c, 0.25))
    assert len(together[0]) < len(contours[0])  # it does simplify
    assert curves.simplify_closed_all([], 0.25) == []
