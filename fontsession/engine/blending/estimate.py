"""Estimating the blending weights from examples (paper §5.2; DESIGN §2.5).

Skeleton first, then style:

* ``I(ΩT)`` — mean squared distance between the blended skeleton and the
  example's skeleton, over every vertex of every example;
* ``J(ΩS) = α·D(ΩS) + β·A(ΩS)`` — ``D`` the mean squared distance and ``A``
  the mean squared angle between corresponding skin points (tangent
  directions) of the blend and the examples.

Every glyph is compared centred on its own skin centroid, in cap-height
units.  Several examples are one system: their rows are stacked, so two
examples pull on the same weights rather than being averaged afterwards.

Two solvers minimise exactly the same ``I`` and ``J``:

* ``paper`` — the paper's search, kept as the reference: the M best single
  templates as start points, a priority queue, ±ρ expansions of one weight
  at a time, a threshold and a time limit;
* ``fast`` — blending is linear in the weights, so ``I`` and ``D`` are
  quadratics: constrained least squares on the simplex (weights ≥ 0,
  summing to one) gives their exact minimum; a local refinement (SLSQP with
  analytic gradients) then adds the angular term.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field

import numpy as np

from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.conversion.convert import GlyphModel
from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.conversion.skeleton_model import SkeletonModel

#: D is scaled so that a mean distance of 1% of the cap height costs 1 ...
ALPHA = 1.0 / 0.01**2
#: ... and A so that a mean angle of 0.1 rad costs 1.
BETA = 1.0 / 0.1**2
#: μ: how strongly the skeleton weights are pulled towards the style weights
#: (per skeleton coordinate, in squared cap units per unit of weight²).
SKELETON_PRIOR = 1
#: s: a ridge that spreads the style weights: s²·|w|² is added to D (cap²), so
#: a blend of one template costs as much as a mean point distance of s more.
SPREAD = 0.02


class EstimateError(ValueError):
    """An example cannot be matched (no template has its variant)."""


@dataclass
class ExampleRows:
    """The least-squares rows one example contributes; cached per example."""

    char: str
    variant: str
    skel_A: np.ndarray  # (rows, n)
    skel_b: np.ndarray  # (rows,)
    skin_A: np.ndarray  # (rows, n)
    skin_b: np.ndarray
    tangents: np.ndarray  # (n, P, 2) template tangents
    target_tangents: np.ndarray  # (P, 2)
    skin_gram: Gram | None = None  # normal equations of the skin rows (computed once)
    #: the stack the rows come from, whose :func:`letter_noise` gives :attr:`precision`
    stack: object = field(default=None, repr=False, compare=False)
    _precision: float | None = field(default=None, repr=False)
    #: estimates from this example alone, by what else they depend on (kept by whoever keeps
    #: the rows: a session re-estimating after another key character changes reuses them)
    solo: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.skin_gram is None:
            self.skin_gram = Gram.of(self.skin_A, self.skin_b)

    @property
    def precision(self) -> float:
        """1 / :func:`letter_noise` of the example's (char, variant) — how closely the templates'
        blends reproduce that letter of a font they do not contain; 1 without a stack.  Computed
        when first asked for (a session builds every key character's rows when it opens, and
        needs their precision only when it estimates)."""
        if self._precision is None:
            self._precision = 1.0 / letter_noise(self.stack) if self.stack is not None else 1.0
        return self._precision

    @precision.setter
    def precision(self, value: float) -> None:
        self._precision = float(value)


@dataclass(frozen=True)
class Gram:
    """Normal equations of ``||A w − b||²``: ``G = AᵀA``, ``h = Aᵀb``, ``c = bᵀb``, ``m`` rows.

    Everything the least-squares terms need, in n×n, however many rows the
    examples have: stacking examples adds their Grams, so adding or editing
    one example costs one small product, and every evaluation of ``D`` or a
    solve on the simplex is independent of the number of skin points.
    """

    G: np.ndarray
    h: np.ndarray
    c: float
    m: int

    @classmethod
    def of(cls, A: np.ndarray, b: np.ndarray) -> Gram:
        return cls(A.T @ A, A.T @ b, float(b @ b), len(b))

    def scaled(self, f: float) -> Gram:
        """The Gram of the rows multiplied by ``f``."""
        f2 = f * f
        return Gram(self.G * f2, self.h * f2, self.c * f2, self.m)

    @staticmethod
    def total(grams: list[Gram]) -> Gram:
        return Gram(sum(g.G for g in grams), sum(g.h for g in grams), sum(g.c for g in grams), sum(g.m for g in grams))

    def shifted(self, A: np.ndarray, b: np.ndarray, d: np.ndarray) -> Gram:
        """The Gram of ``A`` and ``b − d`` (one product over the rows, not two)."""
        return Gram(self.G, self.h - A.T @ d, float(self.c - 2.0 * (b @ d) + d @ d), self.m)

    def sq(self, w: np.ndarray) -> float:
        """``||A w − b||²`` (never negative)."""
        return max(float(w @ self.G @ w - 2.0 * self.h @ w + self.c), 0.0)


def _tangents(model: SkeletonModel, skin: np.ndarray) -> np.ndarray:
    """Central-difference tangents along each face loop of the layout."""
    out = np.empty_like(skin)
    start = 0
    for size in layout(model).face_sizes():
        loop = skin[start : start + size]
        out[start : start + size] = np.roll(loop, -1, axis=0) - np.roll(loop, 1, axis=0)
        start += size
    return out


def example_rows(ts: TemplateSet, model: SkeletonModel, example: GlyphModel) -> ExampleRows:
    """Rows of I and D (and the tangents of A) for one example glyph."""
    stack = ts.stack(example.char, example.variant)
    if stack is None:
        raise EstimateError(f"no template has a compatible {example.char!r} of the {example.variant!r} kind")
    skins = stack.full("skins")
    skels = stack.full("skeletons")
    centres = skins.mean(axis=1, keepdims=True)  # (n, 1, 2)
    skins_c = skins - centres
    skels_c = skels - centres
    ex_centre = example.skin.mean(axis=0, keepdims=True)
    ex_skin = example.skin - ex_centre
    ex_skel = example.skeleton - ex_centre
    n = ts.n
    tangents = np.stack([_tangents(model, s) for s in skins])
    return ExampleRows(
        example.char,
        example.variant,
        skels_c.reshape(n, -1).T.copy(),
        ex_skel.ravel(),
        skins_c.reshape(n, -1).T.copy(),
        ex_skin.ravel(),
        tangents,
        _tangents(model, example.skin),
        stack=stack,
    )


def letter_noise(stack) -> float:
    """What a letter of a font says about the font's blend weights, as a variance: the mean
    squared point distance (cap²) left when each template's glyph of ``stack`` is fitted by the
    best blend of the *other* templates' (leave one out, substitutes included).

    A letter every font draws in its own proportions (``K``, a ``g`` few templates share)
    leaves more unexplained than one they all draw alike (``H``, ``o``), so several examples are
    weighed as measurements of different precision: one example that no blend can follow does
    not drag the weights of every other character after it.  A property of the database,
    computed once per stack.
    """
    cached = stack.facts.get("noise")
    if cached is not None:
        return cached
    full = stack.full("skins")
    full = (full - full.mean(axis=1, keepdims=True)).reshape(stack.n_templates, -1)
    owner = stack.members[stack.substitutes()]  # whose glyph each template's column really is
    G = full @ full.T  # template t's glyph is column t: Xᵀy = G[:, t]
    res = []
    for t in stack.members:
        others = np.flatnonzero(owner != t)
        if len(others) == 0:
            continue
        gram = Gram(G, G[:, t].copy(), float(G[t, t]), full.shape[1])
        res.append(gram.sq(simplex_lsq_gram(gram, others)) / (full.shape[1] / 2))
    noise = float(np.mean(res)) if res else 1.0
    noise = max(noise, NOISE_FLOOR)
    stack.facts["noise"] = noise
    return noise


#: A letter's noise is never taken as less than this (cap²; 1% of the cap height, squared, is
#: 1e-4): a database of near copies would otherwise give one letter all the say.
NOISE_FLOOR = 1e-4


def example_scales(rows: list[ExampleRows]) -> np.ndarray:
    """The factor on each example's skin rows: every example counts once, however many points
    its layout has, times the square root of its precision relative to the others' (so a
    single example is weighed as it is)."""
    if len(rows) == 1:  # weighed as it is (its precision is not even needed)
        return np.ones(1)
    sizes = np.array([len(r.skin_b) for r in rows], dtype=np.float64)
    precision = np.array([r.precision for r in rows], dtype=np.float64)
    return np.sqrt(sizes.mean() / sizes * precision / precision.mean())


@dataclass
class Problem:
    """I and J for a set of examples, over the weights of every template."""

    n: int
    skel_A: np.ndarray
    skel_b: np.ndarray
    skin_A: np.ndarray
    skin_b: np.ndarray
    tangents: np.ndarray  # (n, P, 2)
    target: np.ndarray  # (P, 2)
    mask: np.ndarray  # (P,) points whose example tangent is defined
    allowed: np.ndarray | None = None  # (n,) templates the blend may use (None: all)
    evaluations: int = 0
    skin_gram: Gram | None = None  # normal equations of skin_A, skin_b
    scales: np.ndarray | None = None  # (examples,) the factor each example's skin rows carry

    def __post_init__(self) -> None:
        if self.skin_gram is None:
            self.skin_gram = Gram.of(self.skin_A, self.skin_b)

    def allowed_index(self) -> np.ndarray:
        return np.arange(self.n) if self.allowed is None else np.flatnonzero(self.allowed)

    @classmethod
    def from_rows(cls, rows: list[ExampleRows], allowed: np.ndarray | None = None) -> Problem:
        if not rows:
            raise EstimateError("no examples")
        n = rows[0].skel_A.shape[1]
        f = example_scales(rows)  # each example counts once, times its relative precision
        skin_gram = Gram.total([r.skin_gram.scaled(fk) for r, fk in zip(rows, f)])
        if SPREAD:
            skin_gram = Gram(
                skin_gram.G + SPREAD**2 * (skin_gram.m / 2) * np.eye(n), skin_gram.h, skin_gram.c, skin_gram.m
            )
        rows = [
            ExampleRows(
                r.char,
                r.variant,
                r.skel_A,
                r.skel_b,
                r.skin_A * fk,
                r.skin_b * fk,
                r.tangents,
                r.target_tangents,
                r.skin_gram,
            )
            for r, fk in zip(rows, f)
        ]
        target = np.concatenate([r.target_tangents for r in rows])
        norm = np.linalg.norm(target, axis=1)
        scale = np.median(norm[norm > 0]) if np.any(norm > 0) else 1.0
        return cls(
            n,
            np.concatenate([r.skel_A for r in rows]),
            np.concatenate([r.skel_b for r in rows]),
            np.concatenate([r.skin_A for r in rows]),
            np.concatenate([r.skin_b for r in rows]),
            np.concatenate([r.tangents for r in rows], axis=1),
            target,
            norm > 1e-3 * scale,
            None if allowed is None or not np.any(allowed) else np.asarray(allowed, dtype=bool),
            skin_gram=skin_gram,
            scales=f,
        )

    # -- penalties ------------------------------------------------------------------

    def I(self, w: np.ndarray) -> float:
        self.evaluations += 1
        r = self.skel_A @ w - self.skel_b
        return float(r @ r) / (len(r) / 2)

    def I_near(self, w: np.ndarray, style: np.ndarray) -> float:
        """The skeleton objective: I plus the pull towards the style weights."""
        d = w - style
        return self.I(w) + SKELETON_PRIOR * float(d @ d) / (len(self.skel_b) / 2)

    def D(self, w: np.ndarray) -> float:
        g = self.skin_gram
        return g.sq(w) / (g.m / 2)

    def _angles(self, w: np.ndarray):
        t = np.tensordot(w, self.tangents, axes=1)  # (P, 2)
        e = self.target
        cross = e[:, 0] * t[:, 1] - e[:, 1] * t[:, 0]
        dot = (e * t).sum(axis=1)
        theta = np.arctan2(cross, dot)
        return t, np.where(self.mask, theta, 0.0)

    def A(self, w: np.ndarray) -> float:
        _, theta = self._angles(w)
        return float(np.sum(theta**2) / max(self.mask.sum(), 1))

    def J(self, w: np.ndarray) -> float:
        self.evaluations += 1
        return ALPHA * self.D(w) + BETA * self.A(w)

    def J_grad(self, w: np.ndarray) -> tuple[float, np.ndarray]:
        self.evaluations += 1
        g = self.skin_gram
        m = g.m / 2
        d = g.sq(w) / m
        gd = 2.0 * (g.G @ w - g.h) / m
        t, theta = self._angles(w)
        k = max(self.mask.sum(), 1)
        a = float(np.sum(theta**2) / k)
        tt = np.maximum((t**2).sum(axis=1), 1e-18)
        dtheta = np.stack([-t[:, 1] / tt, t[:, 0] / tt], axis=1)  # (P, 2)
        coef = (2.0 * theta / k)[:, None] * dtheta
        ga = np.einsum("npc,pc->n", self.tangents, coef)
        return ALPHA * d + BETA * a, ALPHA * gd + BETA * ga


# -- solvers ---------------------------------------------------------------------------


def _columns(n: int, allowed: np.ndarray | None) -> np.ndarray:
    """Template indices from ``allowed``: None (all), a boolean mask, or indices."""
    if allowed is None:
        return np.arange(n)
    allowed = np.asarray(allowed)
    return np.flatnonzero(allowed) if allowed.dtype == bool else allowed.astype(np.int64)


def nearest_template(problem: Problem) -> int:
    """The template ``problem`` allows whose own glyphs fit the examples best (least misfit D)."""
    cols = problem.allowed_index()
    g = problem.skin_gram
    d = np.diag(g.G)[cols] - 2.0 * g.h[cols]  # ‖A e_t − b‖² − c, t alone
    return int(cols[int(np.argmin(d))])


def neighbours(problem: Problem, kappa: float) -> np.ndarray:
    """The templates ``problem`` allows whose own glyphs fit the examples within ``kappa``
    times the misfit D of the best single one: those that may blend.

    The least squares on the simplex fits one letter's points with whatever cancels the
    errors of the others — a grotesque's ``A`` took 0.15 Patrick Hand and 0.11 Oswald — and
    every other letter then carries those templates' designs: handwriting in a sans, a
    condensed display face in a text face.  A blend interpolates between designs like the
    example; a template far from it (D more than κ times the nearest's) is left out.  The
    best single template always stays, and so does every template when κ ≤ 0.
    """
    cols = problem.allowed_index()
    keep = np.zeros(problem.n, dtype=bool)
    if kappa <= 0:
        keep[cols] = True
        return keep
    g = problem.skin_gram
    d = np.maximum(np.diag(g.G)[cols] - 2.0 * g.h[cols] + g.c, 0.0)  # ‖A e_t − b‖², t alone
    keep[cols[d <= kappa * d.min()]] = True
    return keep


def simplex_lsq(
    A: np.ndarray, b: np.ndarray, allowed: np.ndarray | None = None, start: np.ndarray | None = None
) -> np.ndarray:
    """argmin ||A w − b||² subject to w ≥ 0, Σ w = 1 (exact, via NNLS).

    A is first reduced to its n×n triangular factor, so the cost does not
    grow with the number of rows; the sum constraint is a heavily weighted
    extra row.  Columns outside ``allowed`` get weight zero.

    ``start`` (weights of a similar problem, e.g. the previous revision's)
    warm-starts the active set: if the least-squares solution on its support
    satisfies the optimality (KKT) conditions, it is the unique minimum and
    NNLS is skipped; otherwise NNLS runs as without it.  Either way the
    answer is the same.
    """
    return simplex_lsq_gram(Gram.of(A, b), allowed, start)


def simplex_lsq_gram(gram: Gram, allowed: np.ndarray | None = None, start: np.ndarray | None = None) -> np.ndarray:
    """:func:`simplex_lsq` from the normal equations (``||A w − b||²`` = ``||R w − R⁻ᵀh||²`` + const
    with ``RᵀR = G``); a tiny ridge keeps R defined when templates coincide."""
    n = len(gram.h)
    cols = _columns(n, allowed)
    G = gram.G[np.ix_(cols, cols)]
    ridge = 1e-12 * max(float(np.trace(G)) / max(len(cols), 1), 1e-300)
    r = np.linalg.cholesky(G + ridge * np.eye(len(cols))).T
    qb = np.linalg.solve(r.T, gram.h[cols])
    lam = 1e3 * max(float(np.abs(r).max()), 1.0)
    R = np.vstack([r, lam * np.ones((1, len(cols)))])
    y = np.concatenate([qb, [lam]])
    sub = _active_set_guess(R, y, None if start is None else np.asarray(start)[cols])
    if sub is None:
        from scipy.optimize import nnls  # scipy.optimize: 0.3-0.7 s to import, so only when used

        sub, _ = nnls(R, y, maxiter=50 * len(cols))
    w = np.zeros(n)
    w[cols] = sub
    s = w.sum()
    if s <= 0:
        w[cols] = 1.0 / len(cols)
        return w
    return w / s


def _active_set_guess(R: np.ndarray, y: np.ndarray, start: np.ndarray | None) -> np.ndarray | None:
    """The NNLS solution on the support of ``start``, if it is optimal (KKT), else None."""
    if start is None:
        return None
    support = np.flatnonzero(start > 1e-9)
    if len(support) == 0:
        return None
    sol, *_ = np.linalg.lstsq(R[:, support], y, rcond=None)
    if np.any(sol <= 0):
        return None
    w = np.zeros(R.shape[1])
    w[support] = sol
    grad = R.T @ (R @ w - y)
    tol = 1e-9 * max(float(np.abs(R.T @ y).max()), 1.0)
    if np.any(grad < -tol):
        return None
    return w


def refine(problem: Problem, w0: np.ndarray) -> np.ndarray:
    """Local minimum of J on the simplex near ``w0`` (SLSQP, analytic gradient)."""
    from scipy.optimize import minimize  # imported when used (0.3-0.7 s)

    n = problem.n
    ok = np.zeros(n, dtype=bool)
    ok[problem.allowed_index()] = True
    res = minimize(
        problem.J_grad,
        w0,
        jac=True,
        method="SLSQP",
        bounds=[(0.0, 1.0) if ok[i] else (0.0, 0.0) for i in range(n)],
        constraints=[{"type": "eq", "fun": lambda w: w.sum() - 1.0, "jac": lambda w: np.ones(n)}],
        options={"maxiter": 100, "ftol": 1e-10},
    )
    w = np.clip(res.x, 0.0, None)
    w = w / w.sum() if w.sum() > 0 else w0
    return w if problem.J(w) <= problem.J(w0) else w0


def paper_search(
    f,
    n: int,
    *,
    starts: int = 5,
    rho: float = 0.05,
    threshold: float = 1e-4,
    time_limit: float = 10.0,
    allowed: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """The paper's search: best-first expansion by ±ρ on one template at a time.

    Returns the best weights found and the number of expansions.
    """
    t0 = time.perf_counter()
    eye = np.eye(n)
    cols = [int(i) for i in _columns(n, allowed)]
    pure = [(f(eye[i]), i) for i in cols]
    pure.sort()
    queue: list[tuple[float, int, np.ndarray]] = []
    seen: set[bytes] = set()
    counter = 0
    best_w, best_p = eye[pure[0][1]].copy(), pure[0][0]
    thr = threshold * max(best_p, 1e-12)
    for p, i in pure[:starts]:
        heapq.heappush(queue, (p, counter, eye[i].copy()))
        counter += 1
        seen.add(np.round(eye[i], 6).tobytes())
    expansions = 0
    while queue and time.perf_counter() - t0 < time_limit:
        p, _, w = heapq.heappop(queue)
        expansions += 1
        for i in cols:
            for step in (rho, -rho):
                w2 = w.copy()
                w2[i] = max(0.0, w2[i] + step)
                s = w2.sum()
                if s <= 0:
                    continue
                w2 /= s
                key = np.round(w2, 6).tobytes()
                if key in seen:
                    continue
                seen.add(key)
                p2 = f(w2)
                if p - p2 > thr:
                    heapq.heappush(queue, (p2, counter, w2))
                    counter += 1
                    if p2 < best_p:
                        best_p, best_w = p2, w2
    return best_w, expansions


@dataclass
class Estimate:
    skin_weights: np.ndarray
    skeleton_weights: np.ndarray
    penalty: float  # final J
    skeleton_penalty: float  # final I
    seconds: dict[str, float] = field(default_factory=dict)
    solver: str = "fast"
    evaluations: int = 0
    adjustments: dict[str, float] = field(default_factory=dict)  # global adjustments (blending.adjust)
    #: J at the solver's optimum, before a consensus or a posterior mean moved the weights
    #: off it (None: the weights are the optimum, ``penalty`` is it)
    optimum: float | None = None

    @property
    def optimum_penalty(self) -> float:
        """J at the solver's optimum, whether or not the weights returned are it."""
        return self.penalty if self.optimum is None else self.optimum


def estimate(
    problem: Problem,
    solver: str = "fast",
    *,
    warm: Estimate | None = None,
    start: np.ndarray | None = None,
    paper_time_limit: float = 10.0,
) -> Estimate:
    """Style weights minimising J, then skeleton weights minimising I near them.

    The skeleton of one letter has a handful of vertices and says little about
    the structure of the others (a geometric sans can match a serif's ``A``);
    so the skeleton weights minimise ``I(ΩT) + μ·|ΩT − ΩS|²``: they leave the
    style weights only where the examples' skeletons ask for it.

    ``start`` warm-starts the least-squares step (:func:`simplex_lsq`)
    without changing its result; ``warm`` adds a second refinement from a
    previous estimate and keeps it when it ends lower.
    """
    cols = problem.allowed_index()
    t0 = time.perf_counter()
    if solver == "fast":
        w0 = simplex_lsq_gram(problem.skin_gram, cols, start)
        ws = refine(problem, w0)
        if warm is not None and problem.J(warm.skin_weights) < problem.J(ws):
            ws = refine(problem, warm.skin_weights)
        t1 = time.perf_counter()
        root = np.sqrt(SKELETON_PRIOR)
        wt = simplex_lsq(
            np.vstack([problem.skel_A, root * np.eye(problem.n)]), np.concatenate([problem.skel_b, root * ws]), cols
        )
    elif solver == "paper":
        ws, _ = paper_search(problem.J, problem.n, time_limit=paper_time_limit, allowed=cols)
        t1 = time.perf_counter()
        wt, _ = paper_search(
            lambda w: problem.I_near(w, ws), problem.n, time_limit=paper_time_limit * 0.2, allowed=cols
        )
    else:
        raise EstimateError(f"unknown solver {solver!r} (use 'fast' or 'paper')")
    t2 = time.perf_counter()
    return Estimate(
        ws,
        wt,
        problem.J(ws),
        problem.I_near(wt, ws),
        {"style_match": t1 - t0, "skeleton_match": t2 - t1},
        solver,
        problem.evaluations,
    )
