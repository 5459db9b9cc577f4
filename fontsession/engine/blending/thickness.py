"""The examples' stroke thickness by direction, carried onto every glyph (issue 19's contrast).

A blend of templates fits an example's point positions, not its strokes' thickness: the thin
strokes of a Didone ``A`` come out 60-75 % too thick in its best blend (Bodoni Moda), a slab's
even strokes get the stress of the serifs blended with it (Zilla Slab: the right diagonal 23 %
too thick, the left 11 % too thin), and the contrast of every other glyph follows the
templates'.  Yet contrast is a property of the whole font — a pen's: how thick a stroke is
depends on the direction it runs — and one letter shows several directions.

Every stroke of a skeleton model has two sides in the layout (:mod:`.correspondence`): the
side of the dart along the edge and the side of the dart against it, sampled alike, so point
``k`` of the one faces point ``N - 1 - k`` of the other.  Their midpoint is on the stroke's
centre line and their distance is its thickness there.  For each example the ratio of its
thickness to the blend's is read along the middle half of every stroke (away from junctions
and stroke ends), in log, with the global adjustments undone (:func:`undo_adjustments`: the
blend is measured before they are applied, as synthesis applies them after), and fitted as a
function of the centre line's direction ``u``:

    log(t_example / t_blend) ≈ α + β·(u_y² − u_x²) + γ·2·u_x·u_y

— overall, vertical against horizontal, and the diagonal stress — by least squares with a
ridge, so that a letter that shows one direction only (``l``) moves the others little; and
it is carried only in the directions the examples' strokes run in, fading away from them
(:func:`coverage`): an ``A`` says how its bar and its diagonals differ from the blend's,
nothing of the vertical stems it does not have.  In
synthesis every stroke of every blended glyph is scaled about its centre line by the fitted
factor of its own direction, and the points of its corners (stroke ends, junctions) follow the
two sides they join, linearly: serifs and joints move with their strokes and keep their shape.
Synthesis does this before fairing, so that where the two sides of a stroke do not face each
other exactly and the scaled outline wobbles, fairing smooths it as it smooths a blend.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.conversion.skeleton_model import SkeletonModel

#: Ridge on (α, β, γ), against a mean squared log ratio: a coefficient of 0.1 costs as much
#: as a misfit of 0.1·√RIDGE in log ratio.
RIDGE = 0.05
#: The factor stays within these bounds (a stroke at most halved or doubled).
LIMIT = (0.5, 2.0)
#: Only strokes at least this thick (cap units) in both the example and the blend are read.
MIN_THICKNESS = 0.004


def _sides(model: SkeletonModel) -> list[tuple[slice, slice]]:
    """(forward side, backward side) of every edge that has both in the layout."""
    fwd, back = {}, {}
    for el, sl in layout(model).element_slices():
        if el.kind == "side":
            (fwd if el.forward else back)[el.edge] = sl
    return [(fwd[e], back[e]) for e in sorted(fwd) if e in back]


#: Points (along a side of :data:`~.correspondence.N_SIDE`) over which the centre line is
#: smoothed before its direction is read, and the displacement along every loop at the end:
#: the two sides are sampled alike but not exactly opposite, and a direction read point by
#: point is ragged — on a Didone, where the factor swings with direction, so was the outline.
SMOOTH_POINTS = 3.0
#: A half-thickness read more than this many times the side's median is a pairing across a
#: junction (the two sides part there), not the stroke's: it is held at that bound.
HALF_BOUND = 1.5


def _gauss(n_sigma: float) -> np.ndarray:
    k = np.arange(-int(3 * n_sigma), int(3 * n_sigma) + 1)
    g = np.exp(-0.5 * (k / n_sigma) ** 2)
    return g / g.sum()


def _smooth_open(x: np.ndarray, sigma: float = SMOOTH_POINTS) -> np.ndarray:
    """Gaussian smoothing along an open polyline, its ends padded by repetition."""
    if sigma <= 0 or len(x) < 3:
        return x
    g = _gauss(sigma)
    pad = len(g) // 2
    ext = np.concatenate([np.repeat(x[:1], pad, axis=0), x, np.repeat(x[-1:], pad, axis=0)])
    return np.stack([np.convolve(ext[:, d], g, mode="valid") for d in range(x.shape[1])], axis=1)


def _smooth_loop(x: np.ndarray, sigma: float = SMOOTH_POINTS) -> np.ndarray:
    """Gaussian smoothing along a closed loop."""
    if sigma <= 0 or len(x) < 3:
        return x
    g = _gauss(min(sigma, len(x) / 6.0))
    pad = len(g) // 2
    ext = np.concatenate([x[-pad:], x, x[:pad]]) if pad else x
    return np.stack([np.convolve(ext[:, d], g, mode="valid") for d in range(x.shape[1])], axis=1)


def _centre(a: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre line, half-thickness vectors and unit tangents (of the smoothed centre line) of
    a stroke from its two sides (``q`` already reversed to run as ``a`` does)."""
    c = 0.5 * (a + q)
    half = 0.5 * (a - q)
    cs = _smooth_open(c)
    t = np.gradient(cs, axis=0) if len(cs) > 1 else np.zeros_like(cs)
    n = np.linalg.norm(t, axis=1, keepdims=True)
    u = np.divide(t, n, out=np.zeros_like(t), where=n > 1e-12)
    return c, half, u


def basis(u: np.ndarray) -> np.ndarray:
    """(P, 3) the fit's columns for unit directions ``u``: 1, u_y² − u_x², 2·u_x·u_y."""
    return np.stack([np.ones(len(u)), u[:, 1] ** 2 - u[:, 0] ** 2, 2.0 * u[:, 0] * u[:, 1]], axis=1)


#: Degrees: a direction this far from every direction the examples' strokes run in is taken
#: from them at exp(-1/2) of its fitted log factor, and less the further it is.  The fit is
#: a smooth function of direction, but a letter's strokes say nothing about directions it
#: does not have: from an ``A`` (diagonals at ±70°, a horizontal bar) it would set the
#: vertical stems by extrapolation — Alfa Slab One's ×2, Bodoni Moda's ×0.9, where the blend
#: has them right within a few per cent.  Where no example runs, the blend decides.
COVERAGE_DEGREES = 8.0


def angles(u: np.ndarray) -> np.ndarray:
    """Directions of unit vectors ``u`` in degrees, modulo 180 (a stroke has no sense)."""
    return np.degrees(np.arctan2(u[:, 1], u[:, 0])) % 180.0


def coverage(u: np.ndarray, seen: np.ndarray | None) -> np.ndarray:
    """How far each direction ``u`` is one the examples show: 1 on one, falling as a Gaussian
    of :data:`COVERAGE_DEGREES` with the angle to the nearest (``seen`` None: every direction)."""
    if seen is None:
        return np.ones(len(u))
    if len(seen) == 0:
        return np.zeros(len(u))
    d = np.abs(angles(u)[:, None] - np.asarray(seen)[None, :]) % 180.0
    d = np.minimum(d, 180.0 - d).min(axis=1)
    return np.exp(-0.5 * (d / COVERAGE_DEGREES) ** 2)


@dataclass(frozen=True)
class StrokeThickness:
    """The fitted log ratio (α, β, γ) of the examples' thickness to the blend's, by direction."""

    coef: np.ndarray
    points: int = 0  # how many stroke samples the fit read
    #: the directions (degrees modulo 180, to the degree) the fit read strokes in; None: all
    seen: np.ndarray | None = None

    #: synthesis applies it to the blend before fairing (engine.blending.synthesis._edited)
    FAIRED = True

    def __bool__(self) -> bool:
        return bool(np.any(np.abs(self.coef) > 1e-4))

    def factor(self, u: np.ndarray) -> np.ndarray:
        """The thickness factor of strokes running along unit directions ``u``: the fit's, in
        the directions the examples show, fading to none away from them (:func:`coverage`)."""
        return np.clip(np.exp(coverage(u, self.seen) * (basis(u) @ self.coef)), *LIMIT)

    def apply(self, model: SkeletonModel, skin: np.ndarray) -> np.ndarray:
        """``skin`` (in ``model``'s layout) with every stroke made thicker or thinner about its
        centre line by the factor of its direction; corners (stroke ends, junctions) follow
        the two sides they join, and the displacement is smoothed along every loop, so that
        a serif moves with its stem and keeps its shape."""
        if not self:
            return skin
        lay = layout(model)
        disp = np.zeros_like(skin)
        known = np.zeros(len(skin), dtype=bool)
        sides = _sides(model)
        for (fa, fb), d in zip(sides, self._side_displacements(skin, sides), strict=True):
            disp[fa] = d
            disp[fb] = -d[::-1]
            known[fa] = known[fb] = True
        held = _hold_concave_corners(model, skin, disp, known)
        kept = disp.copy()
        start = 0
        for size in lay.face_sizes():
            loop = slice(start, start + size)
            _fill_cyclic(disp[loop], known[loop])
            disp[loop] = _smooth_loop(disp[loop])
            start += size
        disp[held] = kept[held]  # smoothing spread a little into them: held is held
        return skin + disp

    def _side_displacement(self, a: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The displacement of one stroke's side ``a`` (its other side ``q`` reversed)."""
        _, half, u = _centre(a, q)
        h = np.linalg.norm(half, axis=1)
        n = len(h)
        bound = HALF_BOUND * float(np.median(h[n // 4 : n - n // 4]))
        half = _smooth_open(half * np.minimum(1.0, bound / np.maximum(h, 1e-12))[:, None])
        logf = _smooth_open(np.log(self.factor(u))[:, None], 2.0 * SMOOTH_POINTS)[:, 0]
        return (np.exp(logf) - 1.0)[:, None] * half

    def _side_displacements(self, skin: np.ndarray, sides) -> list[np.ndarray]:
        """:meth:`_side_displacement` of every side, those of one length (nearly all: a side
        has N_SIDE points) computed together: the same operations on stacked arrays, the
        smoothing one convolution of the sides laid end to end (each output a dot product
        of the same numbers as one side's own), so the same values as side by side
        (tests/engine/blending/test_thickness.py)."""
        out: list[np.ndarray | None] = [None] * len(sides)
        by_length: dict[int, list[int]] = {}
        for k, (fa, _) in enumerate(sides):
            by_length.setdefault(len(skin[fa]), []).append(k)
        for n, ks in by_length.items():
            if n < 3:
                for k in ks:
                    fa, fb = sides[k]
                    out[k] = self._side_displacement(skin[fa], skin[fb][::-1])
                continue
            a = np.stack([skin[sides[k][0]] for k in ks])
            q = np.stack([skin[sides[k][1]][::-1] for k in ks])
            half = 0.5 * (a - q)
            t = np.gradient(_smooth_open_many(0.5 * (a + q)), axis=1)
            norm = np.linalg.norm(t, axis=2, keepdims=True)
            u = np.divide(t, norm, out=np.zeros_like(t), where=norm > 1e-12)
            h = np.linalg.norm(half, axis=2)
            bound = HALF_BOUND * np.median(h[:, n // 4 : n - n // 4], axis=1)
            half = _smooth_open_many(half * np.minimum(1.0, bound[:, None] / np.maximum(h, 1e-12))[:, :, None])
            factor = np.stack([self.factor(uk) for uk in u])
            logf = _smooth_open_many(np.log(factor)[:, :, None], 2.0 * SMOOTH_POINTS)[:, :, 0]
            d = (np.exp(logf) - 1.0)[:, :, None] * half
            for k, dk in zip(ks, d, strict=True):
                out[k] = dk
        return out


def _smooth_open_many(x: np.ndarray, sigma: float = SMOOTH_POINTS) -> np.ndarray:
    """:func:`_smooth_open` of every ``x[s]`` of an (S, n ≥ 3, d) stack, the same values: the
    padded polylines laid end to end and convolved once per coordinate ('valid': each output
    is the dot product of the kernel with one window, whatever lies beyond it), the windows
    that straddle two polylines left out."""
    if sigma <= 0:
        return x
    g = _gauss(sigma)
    pad = len(g) // 2
    s, n, dims = x.shape
    ext = np.concatenate([np.repeat(x[:, :1], pad, axis=1), x, np.repeat(x[:, -1:], pad, axis=1)], axis=1)
    flat = ext.reshape(s * (n + 2 * pad), dims)
    at = (np.arange(s)[:, None] * (n + 2 * pad) + np.arange(n)[None, :]).ravel()
    cols = [np.convolve(flat[:, k], g, mode="valid")[at] for k in range(dims)]
    return np.stack(cols, axis=1).reshape(s, n, dims)


#: Points of a side over which its displacement fades to none at a concave corner (see
#: below) ...
TAPER_POINTS = 10
#: Points back along each side from which its direction into the corner is read.
CORNER_REACH = 3
#: ... a corner where the two sides would keep less than this share of the corner's span (1: any
#: corner whose sides close in; at an acute one a little is already a fold).
SPAN_KEPT = 1.0


def _hold_concave_corners(model: SkeletonModel, skin: np.ndarray, disp: np.ndarray, known: np.ndarray) -> np.ndarray:
    """In place, and the mask of the points held: where two strokes meet inside the ink — the
    crotch of a ``W`` or an ``M``, the top of an ``A``'s counter — scaling each about its own
    centre line pushes their sides through each other (a thickened ``W`` grew loops there).
    At a concave corner of a junction or a corner vertex whose two sides close in on each
    other (:data:`SPAN_KEPT`) the corner moves by the two sides' common displacement only
    (the crotch of a thickened ``V`` rises, its sides do not cross), and each side's own
    displacement gives way to it over :data:`TAPER_POINTS` points.  A corner is concave when
    the outline turns there against the sense in which the largest loop (the outside) turns;
    stroke ends (caps) follow their sides as before."""
    lay = layout(model)
    slices = lay.element_slices()
    sizes = lay.face_sizes()
    starts = np.cumsum([0, *sizes])
    areas = [_signed_area(skin[a:b]) for a, b in zip(starts[:-1], starts[1:], strict=True)]
    sense = np.sign(areas[int(np.argmax(np.abs(areas)))]) or 1.0
    ramp = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, TAPER_POINTS))  # 0 -> 1, smooth at both ends
    held = np.zeros(len(skin), dtype=bool)
    k = 0
    for face in lay.faces:
        n = len(face)
        items = slices[k : k + n]
        k += n
        for j, (el, sl) in enumerate(items):
            if el.kind != "corner" or model.degree(el.vertex) < 2:
                continue
            (prev_el, prev_sl), (next_el, next_sl) = items[j - 1], items[(j + 1) % n]
            if prev_el.kind != "side" or next_el.kind != "side":
                continue
            a, c = skin[prev_sl.stop - 1], skin[next_sl.start]
            # the turn from the one side's last direction to the next side's first (the corner's
            # own points bunch up in an acute crotch and say little)
            t1 = a - skin[prev_sl.stop - 1 - CORNER_REACH]
            t2 = skin[next_sl.start + CORNER_REACH] - c
            if (t1[0] * t2[1] - t1[1] * t2[0]) * sense >= 0:
                continue
            # only where the two sides close in on each other: the corner's span, from the end
            # of one side to the start of the next, would shrink (a bar thinned between two
            # diagonals opens its corners and follows its sides)
            span = c - a
            moved = (c + disp[next_sl.start]) - (a + disp[prev_sl.stop - 1])
            if float(moved @ span) >= SPAN_KEPT * float(span @ span):
                continue
            common = 0.5 * (disp[prev_sl.stop - 1] + disp[next_sl.start])
            disp[sl] = common
            known[sl] = True
            held[sl] = True
            m = TAPER_POINTS  # a side has N_SIDE (40) points
            end = slice(prev_sl.stop - m, prev_sl.stop)
            start = slice(next_sl.start, next_sl.start + m)
            disp[end] = ramp[::-1, None] * disp[end] + (1.0 - ramp[::-1, None]) * common
            disp[start] = ramp[:, None] * disp[start] + (1.0 - ramp[:, None]) * common
    return held


def _signed_area(loop: np.ndarray) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _fill_cyclic(disp: np.ndarray, known: np.ndarray) -> None:
    """Unknown displacements of a closed loop, in place: linear between the known ones on
    either side (a corner follows the two strokes it joins); all zero when none is known."""
    n = len(disp)
    idx = np.flatnonzero(known)
    if len(idx) == 0 or len(idx) == n:
        return
    # unwrap the loop: known positions, and once more a loop later, so every gap has two ends
    xs = np.concatenate([idx - n, idx, idx + n])
    for d in range(disp.shape[1]):
        ys = np.tile(disp[idx, d], 3)
        disp[~known, d] = np.interp(np.flatnonzero(~known), xs, ys)


def undo_adjustments(
    thickness: np.ndarray, u: np.ndarray, centre: np.ndarray, adj: dict[str, float], lower: bool, x_height: float
) -> np.ndarray:
    """The thickness a stroke must have before the global adjustments (as synthesis applies
    them: the weight as a true offset, then the affine ones) to have ``thickness`` after.

    A strip of thickness t along unit direction d under the linear map J becomes
    t·|det J| / |J·d| thick; the weight adds 2a.  ``u`` are the directions after the map."""
    w, s, h = adj.get("width", 0.0), adj.get("slant", 0.0), adj.get("xheight", 0.0)
    out = np.asarray(thickness, dtype=np.float64).copy()
    if w or s or h:
        hh = np.where(lower & (centre[:, 1] >= 0.0) & (centre[:, 1] <= x_height), h, 0.0)
        # J = [[1 + w, s], [0, 1 + h]] per point; d = J⁻¹·u (normalised) is the direction before
        det = (1.0 + w) * (1.0 + hh)
        dx = (u[:, 0] - s * u[:, 1] / (1.0 + hh)) / (1.0 + w)
        dy = u[:, 1] / (1.0 + hh)
        nd = np.hypot(dx, dy)
        nd = np.where(nd > 1e-12, nd, 1.0)
        dx, dy = dx / nd, dy / nd
        jd = np.hypot((1.0 + w) * dx + s * dy, (1.0 + hh) * dy)
        out = out * jd / det
    return out - 2.0 * adj.get("weight", 0.0)


def stroke_thickness(
    examples, models: list[SkeletonModel], blended: list[np.ndarray], adj: dict[str, float], x_height: float
) -> StrokeThickness:
    """Fit the examples' thickness against the blend's by direction.

    ``examples`` are the examples' :class:`~.convert.GlyphModel`; ``blended`` each one's skin
    as the estimated blend gives it before the global adjustments ``adj``, in the same layout."""
    rows, targets, weights, seen = [], [], [], []
    for ex, model, fit in zip(examples, models, blended, strict=True):
        if ex.skin is None or len(ex.skin) != len(fit):
            continue
        got_r, got_t = [], []
        for fa, fb in _sides(model):
            c_ex, h_ex, u_ex = _centre(ex.skin[fa], ex.skin[fb][::-1])
            _, h_bl, u_bl = _centre(fit[fa], fit[fb][::-1])
            n = len(c_ex)
            mid = slice(n // 4, n - n // 4)
            t_ex = 2.0 * np.linalg.norm(h_ex[mid], axis=1)
            t_bl = 2.0 * np.linalg.norm(h_bl[mid], axis=1)
            target = undo_adjustments(t_ex, u_ex[mid], c_ex[mid], adj, model.char.islower(), x_height)
            ok = (t_bl > MIN_THICKNESS) & (target > MIN_THICKNESS) & (np.linalg.norm(u_bl[mid], axis=1) > 0.5)
            if ok.any():
                seen.append(np.unique(np.round(angles(u_bl[mid][ok]))) % 180.0)
                got_r.append(basis(u_bl[mid][ok]))
                got_t.append(np.log(target[ok] / t_bl[ok]))
        if got_r:
            r, t = np.concatenate(got_r), np.concatenate(got_t)
            rows.append(r)
            targets.append(t)
            weights.append(np.full(len(t), 1.0 / len(t)))  # every example counts alike
    if not rows:
        return StrokeThickness(np.zeros(3))
    X, y, wt = np.concatenate(rows), np.concatenate(targets), np.concatenate(weights)
    wt = wt / wt.sum()
    lhs = X.T @ (X * wt[:, None]) + RIDGE * np.eye(3)
    rhs = X.T @ (y * wt)
    return StrokeThickness(np.linalg.solve(lhs, rhs), len(y), np.unique(np.concatenate(seen)))
