"""The blend weights as a posterior mean (fontsession.engine.blending.posterior).

The sampler is checked against the posterior it samples, computed another
way: on two templates the mean of a Gaussian cut to [0, 1] in closed form, on
three by integrating over a fine grid of the triangle.  Then its limits: a
cold posterior is the least-squares optimum, a hot one the simplex's centre.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import truncnorm

from fontsession.engine.blending.estimate import Gram, simplex_lsq_gram
from fontsession.engine.blending.posterior import _truncated, posterior_mean


def _gram(rng, n, m=60):
    A = rng.normal(size=(2 * m, n))
    b = A @ rng.dirichlet(np.ones(n)) + 0.3 * rng.normal(size=2 * m)
    return Gram.of(A, b), A, b


def _energy(A, b, w, T):
    r = A @ w - b
    return float(r @ r) / (len(b) / 2) / T


def test_two_templates_match_the_truncated_gaussian():
    rng = np.random.default_rng(1)
    gram, A, b = _gram(rng, 2)
    T = 0.05
    # w = (1 − t, t): D(t) is a parabola in t, the posterior a Gaussian cut to [0, 1]
    d = A[:, 1] - A[:, 0]
    r0 = A[:, 0] - b
    m = len(b) / 2
    curv = float(d @ d) / m / T  # energy = curv·t² + 2·lin·t + const
    lin = float(d @ r0) / m / T
    mu, sd = -lin / curv, np.sqrt(0.5 / curv)
    exact = truncnorm.mean((0 - mu) / sd, (1 - mu) / sd, loc=mu, scale=sd)
    got = posterior_mean(gram, np.arange(2), simplex_lsq_gram(gram), T, chains=64, steps=3000)
    assert got[1] == pytest.approx(exact, abs=0.01)
    assert got.sum() == pytest.approx(1.0)


def test_three_templates_match_the_integral_over_the_triangle():
    rng = np.random.default_rng(2)
    gram, A, b = _gram(rng, 3)
    T = 0.2
    k = 400
    grid = [(i / k, j / k) for i in range(k + 1) for j in range(k + 1 - i)]
    W = np.array([(x, y, 1.0 - x - y) for x, y in grid])
    e = np.array([_energy(A, b, w, T) for w in W])
    p = np.exp(-(e - e.min()))
    exact = (p[:, None] * W).sum(axis=0) / p.sum()
    got = posterior_mean(gram, np.arange(3), simplex_lsq_gram(gram), T, chains=64, steps=4000)
    np.testing.assert_allclose(got, exact, atol=0.015)
    # and it is not simply the optimum: the posterior has moved off it
    assert np.abs(exact - simplex_lsq_gram(gram)).max() > 0.05


def test_cold_is_the_optimum_and_hot_is_the_centre():
    rng = np.random.default_rng(3)
    gram, _, _ = _gram(rng, 6)
    cols = np.array([0, 2, 3, 5])
    best = simplex_lsq_gram(gram, np.isin(np.arange(6), cols))
    cold = posterior_mean(gram, cols, best, 1e-7)
    np.testing.assert_allclose(cold, best, atol=0.01)
    hot = posterior_mean(gram, cols, best, 1e6)
    np.testing.assert_allclose(hot[cols], 0.25, atol=0.02)  # the mean of a flat simplex
    assert hot[[1, 4]].tolist() == [0.0, 0.0]  # templates not allowed stay out
    assert posterior_mean(gram, cols, best, 0.0) is best  # no temperature: the optimum itself


def test_the_estimate_is_a_function_of_its_input():
    rng = np.random.default_rng(4)
    gram, _, _ = _gram(rng, 8)
    start = simplex_lsq_gram(gram)
    a = posterior_mean(gram, np.arange(8), start, 0.1)
    b = posterior_mean(gram, np.arange(8), start, 0.1)
    assert a.tolist() == b.tolist()


def test_truncated_draws_stay_in_their_interval_and_follow_the_law():
    rng = np.random.default_rng(5)
    n = 20000
    mu, sd = np.full(n, 0.3), np.full(n, 0.2)
    lo, hi = np.zeros(n), np.full(n, 0.4)
    t = _truncated(mu, sd, lo, hi, rng.random(n))
    assert t.min() >= 0.0 and t.max() <= 0.4
    a, b = (0 - 0.3) / 0.2, (0.4 - 0.3) / 0.2
    assert t.mean() == pytest.approx(truncnorm.mean(a, b, loc=0.3, scale=0.2), abs=0.005)
    # an interval far in the tail (both ends many deviations above the mean) still draws
    # inside it, near its lower end, instead of rounding to a bound outside it
    far = _truncated(np.zeros(4), np.full(4, 0.01), np.full(4, 0.5), np.full(4, 0.6), rng.random(4))
    assert np.all((far >= 0.5) & (far <= 0.6))
    assert np.all(far < 0.52)
