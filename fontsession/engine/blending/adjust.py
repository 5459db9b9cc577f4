"""Global adjustments beyond the blend: heavier, wider, taller x-height, more contrast, slanted.

A linear blend of a few dozen templates cannot say what the examples plainly
say — that this font is heavier or wider than any mixture of them.  Each
adjustment here moves every skin point by a fixed displacement field times
one scalar, so the skin stays linear in (weights, adjustments) and the least
squares keeps its form:

* ``weight``   — along the outward normal, a cap units (emboldening);
* ``contrast`` — along the normal, scaled by n_x² − n_y²: vertical stems
  thicken while horizontals thin (a cap units);
* ``width``    — x scaled by 1 + a (about the glyph's centre in estimation,
  about the origin in synthesis, with the advance);
* ``slant``    — x += a·y (a shear; a = tan of the slant angle);
* ``xheight``  — lowercase only: y between the baseline and the x-height
  stretched by 1 + a, everything above shifted up with it.

The displacement fields of an example are taken from its own outline (its
normals and coordinates), the templates' blend is asked to match what is
left: ``min |A·w + G·a − b|² + Σ λk·ak²`` on the simplex.  Each adjustment
is pulled to zero by a ridge that does not shrink as examples are added
(``λk = m·(PRIOR/σk)²`` with m the number of skin points), so no single
letter can run away with it, and it is clipped to a plausible range.  The
skeleton weights are estimated against the example's skeleton with the
affine adjustments undone, so they are not counted twice.  Synthesis
applies the adjustments to every generated character, after the transfer.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from dataclasses import fields as _dc_fields

import numpy as np

from fontsession.engine.blending.estimate import (
    SKELETON_PRIOR,
    Estimate,
    Problem,
    estimate,
    refine,
    simplex_lsq,
)
from fontsession.engine.conversion.convert import GlyphModel
from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.conversion.skeleton_model import SkeletonModel

ADJUSTMENTS = ("weight", "width", "slant", "xheight", "contrast")
#: σk: the size of a typical adjustment, in its own unit ...
SCALE = {"weight": 0.02, "width": 0.10, "slant": 0.10, "xheight": 0.10, "contrast": 0.02}
#: ... and the largest one allowed.
LIMIT = {"weight": 0.06, "width": 0.30, "slant": 0.35, "xheight": 0.25, "contrast": 0.05}
#: A slant adjustment smaller than this (the tangent of 3°) is upright.  A text face stands
#: upright or leans by its design's angle (obliques and italics 5-20°); a degree or two is what
#: one letter cannot tell from its own asymmetry.  Leaving each upright text template's family
#: out (31 of the 41; hand and italic templates aside), the slant estimated from ``A``, ``H``,
#: ``n``, ``o`` or ``A K M g`` alone: median 0.27°, 99th percentile 2.18°, largest 2.84°
#: (Oswald from ``A``).  Upright corpus fonts came out 0.5-2.4° aslant before this.
UPRIGHT = 0.0524
#: How strongly every adjustment is pulled towards zero: the ridge costs as
#: much as a mean point distance of PRIOR·(a/σ) would.
PRIOR = 0.01
#: The adjustments used by default (chosen on leave-one-template-out).
DEFAULT = ("weight", "width", "slant", "xheight")


def _loop_normals(loop: np.ndarray, smooth: float | None = None, eps: float = 1e-6) -> np.ndarray:
    """Outward unit normals of a closed loop (outer CCW, holes CW: right of the direction).

    Repeated points (an empty corner resamples to one point) share the normal
    of their position, and the normals are smoothed along the loop by a
    Gaussian of ``smooth`` cap units of arc length (default :data:`SMOOTH`):
    an offset along raw normals crosses itself at every sharp corner (a
    swallowtail, a loop no template has); along smoothed ones corners round
    off by about that radius instead.
    """
    p = np.asarray(loop, dtype=np.float64)
    if len(p) < 3:
        return np.zeros_like(p)
    step = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1) > eps
    count = int(step.sum())
    if count < 3:
        return np.zeros_like(p)
    run = np.cumsum(step) - 1  # index of each point's distinct position
    run = (run - run[int(np.argmax(step))]) % count
    uniq = np.zeros((count, 2))
    uniq[run] = p
    e = np.roll(uniq, -1, axis=0) - uniq
    length = np.linalg.norm(e, axis=1)
    perp = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.maximum(length, 1e-12)[:, None]
    nrm = np.roll(perp, 1, axis=0) + perp  # bisector at each point
    sigma = SMOOTH if smooth is None else smooth
    total = float(length.sum())
    if sigma > 0 and total > 0:
        # in arc length, not in points: outlines are sampled densely at corners;
        # the Gaussian is cut at 4σ (e⁻⁸), so only a band of neighbours counts
        s = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        reach = min(4.0 * sigma, total / 2)
        ext = np.concatenate([s, s + total])
        band = int(np.max(np.searchsorted(ext, s + reach, side="right") - np.arange(count))) - 1
        band = max(0, min(band, (count - 1) // 2))
        acc = nrm.copy()
        for k in range(1, band + 1):
            ahead = (np.roll(s, -k) - s) % total  # arc length to the k-th next point
            w = np.exp(-0.5 * (np.minimum(ahead, total - ahead) / sigma) ** 2)[:, None]
            acc += w * np.roll(nrm, -k, axis=0)
            acc += np.roll(w, k, axis=0) * np.roll(nrm, k, axis=0)  # the same pair, seen from the other end
        nrm = acc
        size = np.linalg.norm(nrm, axis=1, keepdims=True)
        return np.where(size > 1e-9, nrm / np.maximum(size, 1e-12), 0.0)[run]
    # unsmoothed: the bisector, lengthened by the miter factor 1/cos(θ/2) (at most MITER),
    # so that straight sides offset exactly and corners stay sharp
    size = np.linalg.norm(nrm, axis=1, keepdims=True)
    cos_half = np.clip(size / 2.0, 1.0 / MITER, 1.0)
    nrm = np.where(size > 1e-9, nrm / np.maximum(size, 1e-12), 0.0) / cos_half
    return nrm[run]


#: Arc length (cap units) over which the normals of a thinning offset are smoothed
#: (emboldening uses exact mitred normals and removes its swallowtails by a union).
SMOOTH = 0.01
MITER = 2.0


def normals(model: SkeletonModel, skin: np.ndarray) -> np.ndarray:
    out = np.zeros_like(skin)
    start = 0
    for size in layout(model).face_sizes():
        out[start : start + size] = _loop_normals(skin[start : start + size], 0.0)
        start += size
    return out


def fields(
    points: np.ndarray, nrm: np.ndarray, char: str, x_height: float, which=ADJUSTMENTS, centre: np.ndarray | None = None
) -> np.ndarray:
    """(P, 2, K) displacement of every point per unit of each adjustment."""
    c = points.mean(axis=0) if centre is None else centre
    out = np.zeros((len(points), 2, len(which)))
    for k, name in enumerate(which):
        if name == "weight":
            out[:, :, k] = nrm
        elif name == "contrast":
            out[:, :, k] = nrm * (nrm[:, :1] ** 2 - nrm[:, 1:] ** 2)
        elif name == "width":
            out[:, 0, k] = points[:, 0] - c[0]
        elif name == "slant":
            out[:, 0, k] = points[:, 1] - c[1]
        elif name == "xheight":
            if char.islower():
                out[:, 1, k] = np.clip(points[:, 1], 0.0, x_height)
        else:
            raise ValueError(f"unknown adjustment {name!r}")
    return out


def apply_points(points: np.ndarray, nrm: np.ndarray, char: str, x_height: float, adj: dict[str, float]) -> np.ndarray:
    """The points with every adjustment applied (synthesis frame: about the origin)."""
    which = tuple(k for k, v in adj.items() if v)
    if not which:
        return points.copy()
    g = fields(points, nrm, char, x_height, which, centre=np.zeros(2))
    return points + g @ np.array([adj[k] for k in which])


#: An adjustment smaller than this (cap units, or a fraction for width,
#: slant and x-height) changes no glyph by a font unit: it is not applied.
NEGLIGIBLE = 5e-4


def apply_glyph(glyph, adj: dict[str, float], x_height: float):
    """A SynthGlyph with the adjustments applied to its contours and advance.

    The weight offset is a true offset of the filled area (:func:`offset`):
    every side moves by the same distance, corners stay corners and
    nothing crosses over, so a heavier or lighter glyph turns exactly as
    much as the blend did.  Contrast and the affine adjustments move the
    points as in estimation (contrast along normals smoothed over about the
    offset, the crossings it leaves removed by a union)."""
    adj = {k: v for k, v in adj.items() if abs(v) >= NEGLIGIBLE}
    if not adj:
        return glyph
    contours = tuple(np.asarray(c, dtype=np.float64) for c in glyph.contours)
    if adj.get("weight", 0.0):
        contours = offset(contours, adj["weight"])
    contrast = adj.get("contrast", 0.0)
    if contrast:
        sigma = max(SMOOTH, abs(contrast))
        contours = tuple(
            c + fields(c, _loop_normals(c, sigma), glyph.char, x_height, ("contrast",))[:, :, 0] * contrast
            for c in contours
        )
        contours = _without_loops(contours, max(1e-5, 0.25 * contrast * contrast))
    affine = {k: v for k, v in adj.items() if k in ("width", "slant", "xheight")}
    if affine:
        contours = tuple(apply_points(c, np.zeros_like(c), glyph.char, x_height, affine) for c in contours)
    advance = glyph.advance * (1.0 + adj.get("width", 0.0)) + 2.0 * adj.get("weight", 0.0)
    skel = glyph.skeleton
    if skel is not None:
        skel = apply_points(skel, np.zeros_like(skel), glyph.char, x_height, affine)
    return replace(glyph, contours=contours, advance=float(advance), skeleton=skel)


#: A mitred corner reaches at most this many offsets from the corner it
#: offsets (beyond that it is bevelled: a hairline spike stays short).
MITRE_LIMIT = 2.0


def offset(contours: tuple[np.ndarray, ...], d: float) -> tuple[np.ndarray, ...]:
    """The filled area of ``contours`` grown (``d`` > 0) or shrunk by ``d`` (Shapely / GEOS buffer).

    The area is the even-odd union of the contours (they do not overlap:
    synthesis removes overlaps first); sides move by ``d`` along their
    normals with mitred corners.  An offset never changes the glyph's
    topology: where the whole of ``d`` would close a counter or cut a
    hairline through (a heavier ``e``'s eye, a lighter Didone ``w``), the
    glyph gets the largest fraction of it (halving, :data:`OFFSET_TRIES`
    times) that keeps every piece and every counter, else none.  Outer
    contours come back counter-clockwise, holes clockwise.
    """
    import shapely
    from shapely.geometry import Polygon

    area = None
    for c in contours:
        if len(c) < 3:
            continue
        p = shapely.make_valid(Polygon(c))
        area = p if area is None else area.symmetric_difference(p)
    if area is None or area.is_empty:
        return contours
    want = _topology(area)
    # the buffer keeps only the vertices it needs (a straight side is two points);
    # long sides are sampled again, at most SIDE_STEP times the glyph's median
    # spacing, since the curve fitter (engine.output.curves) reads a long
    # two-point edge as part of a curve (sampling them as densely as the glyph
    # would store a third more points in every session snapshot)
    sides = np.concatenate([np.linalg.norm(np.diff(c, axis=0, append=c[:1]), axis=1) for c in contours if len(c) >= 3])
    step = float(np.median(sides[sides > 1e-9])) if np.any(sides > 1e-9) else 0.0
    for k in range(OFFSET_TRIES):
        grown = area.buffer(d * 0.5**k, join_style="mitre", mitre_limit=MITRE_LIMIT)
        if _topology(grown) == want:
            if step > 0:
                grown = shapely.segmentize(grown, SIDE_STEP * step)
            return _rings(grown) or contours
    return contours


#: Longest side :func:`offset` leaves, in the glyph's median point spacing.
SIDE_STEP = 3.0
#: How many times :func:`offset` halves an offset that would change a glyph's topology.
OFFSET_TRIES = 4


def _polygons(geom) -> list:
    return [g for g in getattr(geom, "geoms", [geom]) if g.geom_type == "Polygon" and not g.is_empty]


def _topology(geom) -> tuple[int, int]:
    """(pieces, counters) of an area."""
    polys = _polygons(geom)
    return len(polys), sum(len(p.interiors) for p in polys)


def _rings(geom) -> tuple[np.ndarray, ...]:
    """Outer rings counter-clockwise, holes clockwise (empty if nothing is left)."""
    from shapely.geometry.polygon import orient

    out = []
    for poly in _polygons(geom):
        poly = orient(poly, 1.0)
        out.append(np.asarray(poly.exterior.coords, dtype=np.float64)[:-1])
        out.extend(np.asarray(r.coords, dtype=np.float64)[:-1] for r in poly.interiors)
    return tuple(c for c in out if len(c) >= 3)


def _without_loops(contours: tuple[np.ndarray, ...], speck: float = 0.0) -> tuple[np.ndarray, ...]:
    """The union of the contours (nonzero rule): where an emboldened concave curve tighter
    than the offset crosses itself, the swallowtail goes, the envelope stays; the specks it
    leaves (contours of area below ``speck``, cap²) go too."""
    from fontsession.engine.glyphs.outline import _remove_overlaps, polygons

    commands = []
    for c in contours:
        commands.append(("moveTo", (tuple(map(float, c[0])),)))
        commands.extend(("lineTo", (tuple(map(float, p)),)) for p in c[1:])
        commands.append(("closePath", ()))
    try:
        out = polygons(_remove_overlaps(commands))
    except Exception:
        return contours
    out = [c for c in out if abs(_area(c)) >= speck]
    return tuple(out) if out else contours


def _area(c: np.ndarray) -> float:
    x, y = c[:, 0], c[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _undo_affine(points: np.ndarray, char: str, x_height: float, adj: dict[str, float]) -> np.ndarray:
    """Inverse of the affine adjustments (width, slant, x-height) about the origin."""
    p = points.copy()
    xh = adj.get("xheight", 0.0)
    if xh and char.islower():
        y = p[:, 1]
        top = x_height * (1.0 + xh)
        p[:, 1] = np.where(y <= 0.0, y, np.where(y <= top, y / (1.0 + xh), y - xh * x_height))
    p[:, 0] = (p[:, 0] - adj.get("slant", 0.0) * p[:, 1]) / (1.0 + adj.get("width", 0.0))
    return p


def _simplex_lsq_free(A, G, b, ridge, cols, gram=None):
    """argmin |A w + G a − b|² + Σ ridge·a² over w on the simplex (columns ``cols``), a free.

    Solved on the normal equations (``gram``: those of A and b, see
    :class:`~.estimate.Gram`), so its cost does not grow with the number of
    skin points: ``a = a⁺ − a⁻`` with both parts ≥ 0, NNLS on the Cholesky
    factor of ``[A G −G]ᵀ[A G −G] + diag(0, ridge, ridge)``.
    """
    from fontsession.engine.blending.estimate import Gram

    gram = Gram.of(A, b) if gram is None else gram
    n, k = A.shape[1], G.shape[1]
    c = len(cols)
    AG = A[:, cols].T @ G  # (c, k): the one product over every point
    GG = G.T @ G
    Gb = G.T @ b
    N = np.zeros((c + 2 * k, c + 2 * k))
    N[:c, :c] = gram.G[np.ix_(cols, cols)]
    N[:c, c : c + k], N[:c, c + k :] = AG, -AG
    N[c : c + k, :c], N[c + k :, :c] = AG.T, -AG.T
    N[c : c + k, c : c + k] = N[c + k :, c + k :] = GG + np.diag(ridge)
    N[c : c + k, c + k :] = N[c + k :, c : c + k] = -GG
    N[:c, :c] += 1e-12 * max(float(np.trace(N[:c, :c])) / max(c, 1), 1e-300) * np.eye(c)
    r = np.linalg.cholesky(N).T
    qb = np.linalg.solve(r.T, np.concatenate([gram.h[cols], Gb, -Gb]))
    lam = 1e3 * max(float(np.abs(r).max()), 1.0)
    row = np.concatenate([np.ones(c), np.zeros(2 * k)]) * lam
    R = np.vstack([r, row])
    y = np.concatenate([qb, [lam]])
    from scipy.optimize import nnls  # imported when used (0.3-0.7 s)

    sub, _ = nnls(R, y, maxiter=50 * (c + 2 * k))
    w = np.zeros(n)
    w[cols] = sub[:c]
    a = sub[c : c + k] - sub[c + k :]
    s = w.sum()
    w = w / s if s > 0 else np.where(np.isin(np.arange(n), cols), 1.0 / c, 0.0)
    return w, a


#: γ: how strongly the blend is kept to few, coherent styles — the weighted
#: variance of the templates' whole fonts around their blend (mean squared
#: point distance over every glyph, ½·wᵀ·Dist·w) costs γ times a mean squared
#: distance to the examples.  0 switches it off.
COHERENCE = 0.0


def shape_distances(ts) -> np.ndarray:
    """(n, n) mean squared point distance (cap²) between every two templates over their common glyphs."""
    cached = getattr(ts, "_shape_distances", None)
    if cached is not None:
        return cached
    n = ts.n
    total = np.zeros((n, n))
    count = np.zeros((n, n))
    for st in ts.stacks.values():
        full = st.full("skins")  # substitutes included: what a blend really mixes
        x = (full - full.mean(axis=1, keepdims=True)).reshape(n, -1)
        sq = (x * x).sum(axis=1)
        d = (sq[:, None] + sq[None, :] - 2.0 * x @ x.T) / (x.shape[1] / 2)
        total += np.maximum(d, 0.0)
        count += 1
    out = total / np.maximum(count, 1)
    np.fill_diagonal(out, 0.0)
    ts._shape_distances = out
    return out


@dataclass
class CoherentProblem(Problem):
    """J plus γ·α·½·wᵀ·Dist·w: blending templates that disagree costs what a misfit would."""

    coherence: np.ndarray | None = None  # γ·α·½·Dist

    def J(self, w: np.ndarray) -> float:
        base = super().J(w)
        return base if self.coherence is None else base + float(w @ self.coherence @ w)

    def J_grad(self, w: np.ndarray):
        f, g = super().J_grad(w)
        if self.coherence is None:
            return f, g
        cw = self.coherence @ w
        return f + float(w @ cw), g + 2.0 * cw


def estimate_adjusted(
    problem: Problem,
    examples: list[GlyphModel],
    models: list[SkeletonModel],
    x_heights: np.ndarray,
    solver: str = "fast",
    which=DEFAULT,
    *,
    prior: float = PRIOR,
    paper_time_limit: float = 10.0,
    ts=None,
    coherence: float | None = None,
    angular: bool = True,
) -> Estimate:
    """Weights and global adjustments together (fast solver; the paper's search stays pure).

    ``examples`` and ``models`` are in the order their rows were stacked in
    ``problem``; ``x_heights`` are the templates' x-heights (cap units).  ``angular=False``
    skips the refinement by the angular term (SLSQP): the least squares alone.
    """
    which = tuple(which)
    gamma = COHERENCE if coherence is None else coherence
    if solver != "fast" or (not which and not (gamma and ts is not None)):
        return estimate(problem, solver, paper_time_limit=paper_time_limit)
    import time

    t0 = time.perf_counter()
    if gamma and ts is not None:
        from fontsession.engine.blending.estimate import ALPHA

        problem = CoherentProblem(
            **{f.name: getattr(problem, f.name) for f in _dc_fields(Problem)},
            coherence=gamma * ALPHA * 0.5 * shape_distances(ts),
        )
    cols = problem.allowed_index()
    if not which:
        return estimate(problem, solver)
    xh = float(np.median(np.asarray(x_heights)[cols]))
    if problem.scales is None:
        raise ValueError("estimate_adjusted needs a Problem made by Problem.from_rows")
    G = _field_matrix(problem, examples, models, xh, which)
    ridge = _ridge(problem, which, prior)
    lim = np.array([LIMIT[k] for k in which])
    w, a = _simplex_lsq_free(problem.skin_A, G, problem.skin_b, ridge, cols, problem.skin_gram)
    a = np.clip(a, -lim, lim)
    # the angular term, with the adjustments moved onto the target
    ws = refine(_shifted(problem, G, a), w) if angular else w
    return _settled(problem, examples, G, ridge, xh, which, ws, t0, solver)


def _ridge(problem: Problem, which, prior: float = PRIOR) -> np.ndarray:
    """λk = m·(prior/σk)²: the pull of every adjustment towards zero (m skin points)."""
    sigma = np.array([SCALE[k] for k in which])
    return (len(problem.skin_b) / 2) * (prior / sigma) ** 2


def _settled(
    problem: Problem,
    examples,
    G: np.ndarray,
    ridge: np.ndarray,
    xh: float,
    which,
    ws: np.ndarray,
    t0: float,
    solver: str,
) -> Estimate:
    """The estimate with style weights ``ws``: the adjustments once more for them (closed
    form), then the skeleton weights against the examples' skeletons with the affine
    adjustments undone (so they are not counted twice)."""
    import time

    a = _closed_form(G, ridge, problem.skin_b - problem.skin_A @ ws, which)
    shifted = _shifted(problem, G, a)
    t1 = time.perf_counter()
    adj = {k: float(v) for k, v in zip(which, a)}
    skel_b = _skeleton_targets(examples, xh, adj)
    root = np.sqrt(SKELETON_PRIOR)
    cols = problem.allowed_index()
    wt = simplex_lsq(np.vstack([problem.skel_A, root * np.eye(problem.n)]), np.concatenate([skel_b, root * ws]), cols)
    t2 = time.perf_counter()
    skel_problem = replace(shifted, skel_b=skel_b)
    return Estimate(
        ws,
        wt,
        shifted.J(ws),
        skel_problem.I_near(wt, ws),
        {"style_match": t1 - t0, "skeleton_match": t2 - t1},
        solver,
        problem.evaluations,
        adjustments=adj,
    )


def _closed_form(G: np.ndarray, ridge: np.ndarray, r: np.ndarray, which) -> np.ndarray:
    """The adjustments that best explain the residual ``r`` of the weights (ridge-regularised
    least squares, clipped to :data:`LIMIT`); a slant within :data:`UPRIGHT` of vertical is
    none, and the others are solved again without it."""
    lim = np.array([LIMIT[k] for k in which])
    free = list(range(len(which)))
    while True:
        a = np.zeros(len(which))
        if free:
            Gf = G[:, free]
            a[free] = np.clip(np.linalg.solve(Gf.T @ Gf + np.diag(ridge[free]), Gf.T @ r), -lim[free], lim[free])
        k = which.index("slant") if "slant" in which else None
        if k is None or k not in free or abs(a[k]) >= UPRIGHT:
            return a
        free.remove(k)


def _field_matrix(problem: Problem, examples, models, xh: float, which) -> np.ndarray:
    """The adjustments' displacement fields of every example (columns in the order of
    ``which``), their rows weighed as :meth:`Problem.from_rows` weighed the examples' and
    centred per example (moving a whole glyph is free)."""
    G = np.concatenate(
        [
            fk * fields(ex.skin, normals(m, ex.skin), ex.char, xh, which).reshape(-1, len(which))
            for ex, m, fk in zip(examples, models, problem.scales)
        ]
    )
    start = 0
    for ex in examples:
        rows = 2 * len(ex.skin)
        block = G[start : start + rows].reshape(len(ex.skin), 2, -1)
        block -= block.mean(axis=0, keepdims=True)
        G[start : start + rows] = block.reshape(rows, -1)
        start += rows
    return G


def _shifted(problem: Problem, G: np.ndarray, a: np.ndarray) -> Problem:
    """``problem`` with the adjustments ``a`` moved onto its target."""
    return replace(
        problem,
        skin_b=problem.skin_b - G @ a,
        skin_gram=problem.skin_gram.shifted(problem.skin_A, problem.skin_b, G @ a),
    )


def _skeleton_targets(examples, xh: float, adj: dict) -> np.ndarray:
    """The examples' skeletons with the affine adjustments undone, relative to their skins' centroids."""
    out = []
    for ex in examples:
        skin = _undo_affine(ex.skin, ex.char, xh, adj)
        skel = _undo_affine(ex.skeleton, ex.char, xh, adj)
        out.append((skel - skin.mean(axis=0)).ravel())
    return np.concatenate(out)


#: With several examples, this share of the weights is their *consensus* — every example's
#: own estimate, weighed by its letter's precision — and the rest is the joint fit of all of
#: them.  Chosen on leave one family out (`A K M g`, the examples' own estimates refined by
#: the angular term: 0 0.7139, 0.3 0.7175, 0.5 0.7180, 0.7 0.7180, 1 0.7167; by least squares
#: alone, as the pipeline makes them, 0.5 gives 0.7188).
CONSENSUS = 0.5


def with_consensus(
    problem: Problem,
    joint: Estimate,
    solos: list[Estimate],
    precision,
    examples: list[GlyphModel],
    models: list[SkeletonModel],
    x_heights: np.ndarray,
    share: float | None = None,
) -> Estimate:
    """The joint estimate of several examples (``problem``, ``joint``), its weights moved
    ``share`` of the way to the examples' consensus: the mean of ``solos`` (each example's
    estimate alone, in the order of ``examples``) weighed by ``precision``.

    One blend fitted to several letters at once also fits what is peculiar to each — the
    junctions of a ``K``, the middle of an ``M`` — where no blend of the templates follows
    the font; every letter's own blend says what that letter says of the font, and their
    consensus does not chase any one letter.  Measured on leave one family out, from `A`
    alone the other capitals score 0.738; with `K`, `M` and `g` jointly 0.727, by their
    consensus alone 0.736 — but the lowercase 0.702 jointly and 0.699 by consensus: half of
    each keeps both (capitals 0.735, lowercase 0.704).  The adjustments stay the joint fit's,
    which judges them from every letter at once; the penalties are those of the weights
    returned.
    """
    share = CONSENSUS if share is None else share
    if len(solos) != len(examples) or not solos or share <= 0:
        return joint
    p = np.asarray(precision, dtype=np.float64)
    p = p / p.sum()
    ws = (1.0 - share) * joint.skin_weights + share * sum(pk * e.skin_weights for pk, e in zip(p, solos))
    wt = (1.0 - share) * joint.skeleton_weights + share * sum(pk * e.skeleton_weights for pk, e in zip(p, solos))
    adj = dict(joint.adjustments)
    which = tuple(adj)
    if which:
        xh = float(np.median(np.asarray(x_heights)[problem.allowed_index()]))
        shifted = _shifted(
            problem, _field_matrix(problem, examples, models, xh, which), np.array([adj[k] for k in which])
        )
        skel_problem = replace(shifted, skel_b=_skeleton_targets(examples, xh, adj))
    else:
        shifted = skel_problem = problem
    return replace(
        joint,
        skin_weights=ws,
        skeleton_weights=wt,
        penalty=shifted.J(ws),
        skeleton_penalty=skel_problem.I_near(wt, ws),
        seconds=_seconds(joint, *solos),
        optimum=joint.optimum_penalty,
    )


def _seconds(*estimates: Estimate) -> dict[str, float]:
    """The estimates' timings added up, stage by stage."""
    out: dict[str, float] = {}
    for e in estimates:
        for k, v in e.seconds.items():
            out[k] = out.get(k, 0.0) + v
    return out


def with_posterior(
    problem: Problem,
    est: Estimate,
    examples: list[GlyphModel],
    models: list[SkeletonModel],
    x_heights: np.ndarray,
    temperature: float | None = None,
) -> Estimate:
    """The estimate of one example (``problem``, ``est``, fast solver) with its style weights
    replaced by their posterior mean (:mod:`.posterior`), the adjustments held at ``est``'s
    while it is sampled and solved once more for the mean; nothing changes without
    adjustments or without a temperature.

    A single letter has no other letter to agree with: where several examples take their
    consensus (:func:`with_consensus`), one takes the mean of every blend it cannot tell
    from the best, at a temperature low enough to cost ``A`` nothing on either leave-out
    bench (:data:`.posterior.TEMPERATURE` gives the figures: on the unseen corpus
    consistency 0.774 → 0.796, ``A`` 0.6968 → 0.6949).  On top of a consensus it only
    blurred (`A K M g`, leave one family out, 0.7188 → 0.7154 at τ = 0.2 in the letter's
    noise), so several examples do without.
    """
    import time

    from fontsession.engine.blending.posterior import TEMPERATURE, posterior_mean

    tau = TEMPERATURE if temperature is None else temperature
    if tau <= 0 or not est.adjustments or est.solver != "fast":
        return est
    t0 = time.perf_counter()
    which = tuple(est.adjustments)
    cols = problem.allowed_index()
    xh = float(np.median(np.asarray(x_heights)[cols]))
    G = _field_matrix(problem, examples, models, xh, which)
    shifted = _shifted(problem, G, np.array([est.adjustments[k] for k in which]))
    # the example's noise, estimated as a regression's is: from what its best fit leaves
    mean = posterior_mean(shifted.skin_gram, cols, est.skin_weights, tau * shifted.D(est.skin_weights))
    if mean is est.skin_weights:  # an exact fit, or a single template allowed: nothing moves
        return est
    out = _settled(problem, examples, G, _ridge(problem, which), xh, which, mean, t0, est.solver)
    return replace(out, seconds=_seconds(est, out), evaluations=est.evaluations, optimum=est.optimum_penalty)
