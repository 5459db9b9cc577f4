"""Estimating the blending weights (fontsession.engine.blending.estimate; DESIGN §2.5).

* ``simplex_lsq`` is exact least squares on the simplex;
* on a small real database (5 template fonts × ``AKMgHo``) a template's own
  glyphs are recognised as that template, by either solver;
* the fast solver is never worse than the paper's search on the same
  problem (its penalty is never higher);
* several examples are one stacked system, not an average of single fits;
* ``allowed`` restricts the blend;
* the spread prior (``SPREAD``) moves weight off a single template by the
  amount its ridge says, and no further.

The solver tests run without the spread prior (``unspread``): they check
that the solvers minimise I and J exactly; the prior's own tests are at the end.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import (
    SMALL_SET_CHARS,
    SMALL_SET_IDS,
    cheapest_compatible,
    template_glyph,
    template_set,
)
from scipy.optimize import minimize

from fontsession.engine.blending.estimate import (
    Estimate,
    EstimateError,
    ExampleRows,
    Problem,
    estimate,
    example_rows,
    paper_search,
    simplex_lsq,
)
from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.conversion.templates import models

IDS = list(SMALL_SET_IDS)
CHARS = SMALL_SET_CHARS


@pytest.fixture(autouse=True)
def unspread(request, monkeypatch):
    """I and J as the paper has them (no prior), except for the tests of the prior."""
    import fontsession.engine.blending.estimate as est_module

    if "spread" not in request.node.name:
        monkeypatch.setattr(est_module, "SPREAD", 0.0)


HELD_OUT = ["oswald-latin-400-normal", "playfair-display-latin-400-normal", "roboto-slab-latin-400-normal"]


def best(tid: str, ch: str):
    g = cheapest_compatible(template_glyph(tid, ch))
    assert g is not None, (tid, ch)
    return g


@pytest.fixture(scope="module")
def ts() -> TemplateSet:
    return template_set(IDS, CHARS)


def rows_for(ts: TemplateSet, tid: str, chars: str) -> list[ExampleRows]:
    out = []
    for ch in chars:
        g = best(tid, ch)
        model = next(m for m in models()[ch] if m.variant == g.variant)
        out.append(example_rows(ts, model, g))
    return out


def objective(A, b, w):
    r = A @ w - b
    return float(r @ r)


# -- simplex_lsq -------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_simplex_lsq_recovers_weights_on_the_simplex(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(200, 6))
    w_true = rng.dirichlet(np.ones(6))
    if seed % 2:
        w_true[rng.integers(6)] = 0.0  # on a face of the simplex
        w_true /= w_true.sum()
    w = simplex_lsq(A, A @ w_true)
    assert np.abs(w - w_true).max() < 1e-6


@pytest.mark.parametrize("seed", range(6))
def test_simplex_lsq_stays_on_the_simplex_and_is_optimal(seed):
    rng = np.random.default_rng(100 + seed)
    A = rng.normal(size=(200, 6))
    # far outside the cone of the columns (and on the wrong side of it)
    b = (
        100.0 * rng.normal(size=200) - 50.0 * A @ np.ones(6)
        if seed % 2
        else A @ rng.dirichlet(np.ones(6)) + 3.0 * rng.normal(size=200)
    )
    w = simplex_lsq(A, b)
    assert (w >= 0).all()
    assert w.sum() == pytest.approx(1.0, abs=1e-12)
    # KKT: the gradient is equal on the support and no smaller off it
    g = 2 * A.T @ (A @ w - b)
    scale = np.abs(g).max()
    support = w > 1e-9
    lam = g[support].mean()
    assert np.ptp(g[support]) < 1e-5 * scale
    assert (g[~support] >= lam - 1e-5 * scale).all()
    # and no simplex point found otherwise is better
    f = objective(A, b, w)
    for v in rng.dirichlet(np.ones(6), size=200):
        assert f <= objective(A, b, v) + 1e-9 * f
    res = minimize(
        lambda x: objective(A, b, x),
        np.full(6, 1 / 6),
        method="SLSQP",
        bounds=[(0, 1)] * 6,
        constraints=[{"type": "eq", "fun": lambda x: x.sum() - 1}],
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert f <= objective(A, b, res.x) + 1e-7 * f


def test_simplex_lsq_respects_allowed():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(200, 6))
    w_true = np.array([0.5, 0.0, 0.2, 0.0, 0.3, 0.0])
    allowed = np.array([1, 3, 5])  # none of the true ones
    w = simplex_lsq(A, A @ w_true, allowed)
    assert np.array_equal(w[[0, 2, 4]], np.zeros(3))
    assert (w >= 0).all() and w.sum() == pytest.approx(1.0, abs=1e-12)
    sub = simplex_lsq(A[:, allowed], A @ w_true)
    assert np.allclose(w[allowed], sub, atol=1e-9)
    # allowing the true ones recovers them
    w2 = simplex_lsq(A, A @ w_true, np.array([0, 2, 4]))
    assert np.abs(w2 - w_true).max() < 1e-6
    # a single allowed column gets everything
    assert np.array_equal(simplex_lsq(A, A @ w_true, np.array([3])), np.eye(6)[3])


def test_simplex_lsq_accepts_a_boolean_mask_like_problem_allowed():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(200, 6))
    b = A @ np.array([0.5, 0.0, 0.2, 0.0, 0.3, 0.0])
    mask = np.array([False, True, False, True, False, True])
    assert np.allclose(simplex_lsq(A, b, mask), simplex_lsq(A, b, np.flatnonzero(mask)), atol=1e-12)


def test_paper_search_accepts_a_boolean_mask_like_problem_allowed():
    f = lambda w: float((w - np.eye(4)[3]) @ (w - np.eye(4)[3]))  # noqa: E731
    w, _ = paper_search(f, 4, allowed=np.array([False, False, True, True]), time_limit=0.2)
    assert w[0] == 0.0 and w[1] == 0.0 and w[3] > 0.9


# -- self recovery on real data ------------------------------------------------------------------


@pytest.mark.parametrize("chars", ["A", "AKMg"])
@pytest.mark.parametrize("tid", IDS)
def test_fast_solver_recognises_a_templates_own_glyphs(ts, tid, chars):
    t = IDS.index(tid)
    p = Problem.from_rows(rows_for(ts, tid, chars))
    est = estimate(p)
    assert est.solver == "fast"
    assert est.skin_weights[t] >= 0.9, est.skin_weights
    assert est.penalty == pytest.approx(0.0, abs=1e-9)
    assert est.skeleton_weights[t] >= 0.9, est.skeleton_weights
    assert est.skeleton_penalty == pytest.approx(0.0, abs=1e-9)
    for w in (est.skin_weights, est.skeleton_weights):
        assert (w >= 0).all() and w.sum() == pytest.approx(1.0, abs=1e-9)
    assert est.penalty == pytest.approx(p.J(est.skin_weights), abs=1e-12)
    assert est.skeleton_penalty == pytest.approx(p.I_near(est.skeleton_weights, est.skin_weights), abs=1e-12)
    assert set(est.seconds) == {"style_match", "skeleton_match"}


def test_paper_solver_recognises_a_templates_own_glyph(ts):
    t = IDS.index("lora-latin-400-normal")
    p = Problem.from_rows(rows_for(ts, IDS[t], "A"))
    fast = estimate(p)
    paper = estimate(p, solver="paper", paper_time_limit=0.3)
    assert paper.solver == "paper"
    assert paper.skin_weights[t] >= 0.9
    assert paper.penalty == pytest.approx(0.0, abs=1e-9)
    assert paper.penalty >= fast.penalty - 1e-9


def _fast_vs_paper(ts, tid, chars):
    p = Problem.from_rows(rows_for(ts, tid, chars))
    fast = estimate(p)
    paper = estimate(p, solver="paper", paper_time_limit=1.0)
    # both are evaluated on the same problem
    assert fast.penalty == pytest.approx(p.J(fast.skin_weights), abs=1e-12)
    assert paper.penalty == pytest.approx(p.J(paper.skin_weights), abs=1e-12)
    assert paper.penalty >= fast.penalty - 1e-9, (paper.penalty, fast.penalty)
    return fast, paper


def test_fast_solver_is_never_worse_than_the_paper_search(ts):
    """The issue's requirement, on a font that is not in the database."""
    _fast_vs_paper(ts, HELD_OUT[0], "AKMg")


@pytest.mark.slow
@pytest.mark.parametrize("tid,chars", [(HELD_OUT[0], "Ko"), (HELD_OUT[1], "A"), (HELD_OUT[2], "A")])
def test_fast_solver_is_never_worse_than_the_paper_search_more(ts, tid, chars):
    _fast_vs_paper(ts, tid, chars)


def test_warm_start_is_never_worse(ts):
    p = Problem.from_rows(rows_for(ts, HELD_OUT[1], "AK"))
    cold = estimate(p)
    other = Estimate(np.full(ts.n, 1.0 / ts.n), np.full(ts.n, 1.0 / ts.n), 0.0, 0.0)
    assert estimate(p, warm=other).penalty <= cold.penalty + 1e-12
    assert estimate(p, warm=cold).penalty <= cold.penalty + 1e-12


def test_analytic_gradient_of_J_matches_finite_differences(ts):
    p = Problem.from_rows(rows_for(ts, HELD_OUT[0], "Ao"))
    w = np.random.default_rng(1).dirichlet(np.ones(ts.n))
    f, g = p.J_grad(w)
    assert f == pytest.approx(p.J(w), rel=1e-12)
    h = 1e-6
    fd = np.array([(p.J(w + h * e) - p.J(w - h * e)) / (2 * h) for e in np.eye(ts.n)])
    assert np.allclose(g, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


# -- several examples are one system ------------------------------------------------------------


def test_rows_of_several_examples_stack(ts):
    ra, rk = rows_for(ts, IDS[0], "AK")
    p = Problem.from_rows([ra, rk])
    pa, pk = Problem.from_rows([ra]), Problem.from_rows([rk])
    assert p.n == pa.n == pk.n == ts.n
    assert p.skel_A.shape == (pa.skel_A.shape[0] + pk.skel_A.shape[0], ts.n)
    assert p.skin_A.shape == (pa.skin_A.shape[0] + pk.skin_A.shape[0], ts.n)
    assert p.skel_b.shape[0] == p.skel_A.shape[0] and p.skin_b.shape[0] == p.skin_A.shape[0]
    assert p.tangents.shape == (ts.n, pa.target.shape[0] + pk.target.shape[0], 2)
    assert p.target.shape[0] == p.mask.shape[0] == p.tangents.shape[1]
    # every example counts once, times its precision relative to the other's: its skin rows
    # are scaled by sqrt(mean size / its size · precision / mean precision)
    na, nk = len(pa.skin_b), len(pk.skin_b)
    qa, qk = ra.precision / ((ra.precision + rk.precision) / 2), rk.precision / ((ra.precision + rk.precision) / 2)
    fa, fk = np.sqrt((na + nk) / 2 / na * qa), np.sqrt((na + nk) / 2 / nk * qk)
    assert np.allclose(p.skin_A, np.vstack([fa * pa.skin_A, fk * pk.skin_A]), rtol=1e-12)
    assert np.allclose(p.scales, [fa, fk], rtol=1e-12)
    assert np.array_equal(p.skel_b, np.concatenate([pa.skel_b, pk.skel_b]))
    # so D of the joint problem is the precision-weighted mean of the two examples' D
    w = np.random.default_rng(0).dirichlet(np.ones(ts.n))
    assert p.D(w) == pytest.approx(0.5 * (qa * pa.D(w) + qk * pk.D(w)), rel=1e-12)
    # a single example is weighed as it is, whatever its letter
    assert np.allclose(pa.skin_A, ra.skin_A) and pa.scales == pytest.approx([1.0])


def test_letters_the_templates_draw_alike_are_more_precise(ts):
    """letter_noise: what the other templates' best blend leaves of each template's glyph.

    H is drawn alike by every template, K in each font's own proportions, so an
    H says more about a font's blend than a K does."""
    from fontsession.engine.blending.estimate import NOISE_FLOOR, letter_noise

    (rh,) = rows_for(ts, IDS[0], "H")
    (rk,) = rows_for(ts, IDS[0], "K")
    assert rh.precision > rk.precision > 0
    for rows in (rh, rk):
        stack = ts.stack(rows.char, rows.variant)
        assert rows.precision == pytest.approx(1.0 / letter_noise(stack))
        assert letter_noise(stack) >= NOISE_FLOOR


def test_letter_noise_is_the_leave_one_out_residual():
    """Three templates on a line: the middle one is the others' even blend (no residual), the
    outer ones are no blend of the others (the nearer one is the best they can do)."""
    from fontsession.engine.blending.estimate import NOISE_FLOOR, letter_noise
    from fontsession.engine.blending.morph import VariantStack

    base = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    bump = np.array([[0.0, 0.0], [0.0, 0.0], [0.1, 0.0], [0.0, 0.0]])  # one point moves right
    skins = np.stack([base - bump, base, base + bump])
    stack = VariantStack("H", "default", np.arange(3), skins, np.zeros((3, 1, 2)), np.ones(3), 3)

    # each glyph is compared centred on its own centroid, as the estimate compares them
    def c(s):
        return (s - s.mean(axis=0)).ravel()

    outer = np.sum((c(skins[0]) - c(skins[1])) ** 2) / 4
    expected = (outer + 0.0 + outer) / 3
    assert letter_noise(stack) == pytest.approx(max(expected, NOISE_FLOOR), rel=1e-6)
    # identical templates leave nothing: the floor keeps one letter from getting all the say
    same = VariantStack("H", "default", np.arange(3), np.stack([base] * 3), np.zeros((3, 1, 2)), np.ones(3), 3)
    assert letter_noise(same) == NOISE_FLOOR


def test_a_less_precise_example_pulls_less():
    """As in the joint-minimiser test below, but the first example is 4x as precise: the
    minimum of 1.6·2(x − 1)² + 0.4·2·(2x)² moves from x = 1/5 to x = 1/2."""
    one = _toy_rows("A", [[1.0, 0.0]] * 2, [1.0] * 2)
    two = _toy_rows("B", [[2.0, 0.0]] * 2, [0.0] * 2)
    one.precision, two.precision = 4.0, 1.0
    joint = Problem.from_rows([one, two])
    assert np.allclose(simplex_lsq(joint.skin_A, joint.skin_b), [0.5, 0.5], atol=1e-9)


def _toy_rows(char, skin_A, skin_b) -> ExampleRows:
    skin_A = np.asarray(skin_A, float)
    rows = len(skin_A)
    tang = np.tile([[1.0, 0.0]], (rows // 2, 1))
    return ExampleRows(
        char,
        "default",
        np.zeros((2, 2)),
        np.zeros(2),
        skin_A,
        np.asarray(skin_b, float),
        np.stack([tang, tang]),
        tang.copy(),
    )


def test_joint_minimiser_is_not_the_average_of_single_fits():
    """Two templates; one example says 'the first', another, more sharply, 'the second'.

    Alone each picks its template; stacked, the rows pull on the same
    weights: (x - 1)²·2 + (2x)²·2 is least at x = 1/5 — not at the average 1/2.
    """
    one = _toy_rows("A", [[1.0, 0.0]] * 2, [1.0] * 2)  # residual x - 1
    two = _toy_rows("B", [[2.0, 0.0]] * 2, [0.0] * 2)  # residual 2x
    w1 = estimate(Problem.from_rows([one])).skin_weights
    w2 = estimate(Problem.from_rows([two])).skin_weights
    assert np.allclose(w1, [1, 0], atol=1e-6) and np.allclose(w2, [0, 1], atol=1e-6)
    joint = Problem.from_rows([one, two])
    assert np.allclose(simplex_lsq(joint.skin_A, joint.skin_b), [0.2, 0.8], atol=1e-9)
    w = estimate(joint).skin_weights
    assert np.allclose(w, [0.2, 0.8], atol=1e-3), w
    avg = 0.5 * (w1 + w2)
    assert joint.J(w) < joint.J(avg) - 1e-3


@pytest.mark.parametrize("tid", HELD_OUT[:2])
def test_joint_solution_beats_averaged_single_solutions(ts, tid):
    ra, ro = rows_for(ts, tid, "Ao")
    joint = Problem.from_rows([ra, ro])
    wa = estimate(Problem.from_rows([ra])).skin_weights
    wo = estimate(Problem.from_rows([ro])).skin_weights
    wj = estimate(joint).skin_weights
    assert joint.J(wj) <= joint.J(0.5 * (wa + wo)) + 1e-9


# -- allowed masks --------------------------------------------------------------------------------


@pytest.mark.parametrize("solver", ["fast", "paper"])
def test_a_single_allowed_template_gets_all_the_weight(ts, solver):
    t = IDS.index("abril-fatface-latin-400-normal")
    allowed = np.zeros(ts.n, dtype=bool)
    allowed[t] = True
    # the example is Lora's: unconstrained, Abril would get nothing
    p = Problem.from_rows(rows_for(ts, "lora-latin-400-normal", "AK"), allowed)
    est = estimate(p, solver, paper_time_limit=0.2)
    assert np.allclose(est.skin_weights, np.eye(ts.n)[t], atol=1e-12)
    assert np.allclose(est.skeleton_weights, np.eye(ts.n)[t], atol=1e-12)


def test_allowed_templates_only(ts):
    allowed = np.array([True, False, True, False, True])
    p = Problem.from_rows(rows_for(ts, "lora-latin-400-normal", "AKo"), allowed)
    est = estimate(p)
    for w in (est.skin_weights, est.skeleton_weights):
        assert np.array_equal(w[~allowed], np.zeros(2))
        assert w.sum() == pytest.approx(1.0, abs=1e-9) and (w >= 0).all()
    # the unconstrained problem does better (Lora itself is excluded above)
    free = estimate(Problem.from_rows(rows_for(ts, "lora-latin-400-normal", "AKo")))
    assert free.penalty < est.penalty


# -- errors ------------------------------------------------------------------------------------------


def test_errors(ts):
    with pytest.raises(EstimateError):
        Problem.from_rows([])
    p = Problem.from_rows(rows_for(ts, IDS[0], "A"))
    with pytest.raises(EstimateError, match="solver"):
        estimate(p, solver="magic")
    lone = template_set(IDS[:1], "g")
    lora_g = best("lora-latin-400-normal", "g")
    assert lone.stack("g", lora_g.variant) is None
    model = next(m for m in models()["g"] if m.variant == lora_g.variant)
    with pytest.raises(EstimateError, match="'g'"):
        example_rows(lone, model, lora_g)


# -- the spread prior ------------------------------------------------------------------------------


@pytest.mark.parametrize("tid", ["roboto-latin-400-normal", "lora-latin-400-normal"])
def test_spread_keeps_a_templates_own_glyphs_leading_but_shares_weight(ts, tid, monkeypatch):
    import fontsession.engine.blending.estimate as est_module

    t = IDS.index(tid)
    rows = rows_for(ts, tid, "AKMg")
    monkeypatch.setattr(est_module, "SPREAD", 0.0)
    alone = estimate(Problem.from_rows(rows)).skin_weights
    monkeypatch.setattr(est_module, "SPREAD", 0.02)
    spread = estimate(Problem.from_rows(rows)).skin_weights
    assert alone[t] > 0.99
    assert 0.6 < spread[t] < alone[t] - 0.05  # still the template that carries the style
    assert (spread > 0.01).sum() > (alone > 0.01).sum()
    assert (spread >= 0).all() and spread.sum() == pytest.approx(1.0)


def test_spread_is_a_ridge_on_the_weights(monkeypatch):
    """With the prior, D(w) is the mean squared distance plus s²·|w|²: on two identical
    templates the minimum is the even split (|w|² least), not either template."""
    import fontsession.engine.blending.estimate as est_module

    rows = _toy_rows("A", [[1.0, 1.0]] * 4, [1.0] * 4)  # both templates match exactly
    monkeypatch.setattr(est_module, "SPREAD", 0.02)
    p = Problem.from_rows([rows])
    w = simplex_lsq_gram_of(p)
    assert np.allclose(w, [0.5, 0.5], atol=1e-6)
    plain = float(np.sum((p.skin_A @ w - p.skin_b) ** 2)) / (len(p.skin_b) / 2)
    assert p.D(w) == pytest.approx(plain + 0.02**2 * float(w @ w))


def simplex_lsq_gram_of(p: Problem) -> np.ndarray:
    from fontsession.engine.blending.estimate import simplex_lsq_gram

    return simplex_lsq_gram(p.skin_gram)
