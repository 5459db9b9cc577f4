"""The blend weights as a posterior mean, not a least-squares optimum.

One letter rarely singles out one blend: many mixtures of the templates fit an
``A`` almost equally well, and the optimum jumps between them for small
differences in the example (the least squares on the simplex lands on a face,
and which face is decided by a few points).  Two letters of one font then pick
different templates, and the fonts they generate disagree.  The posterior mean
averages over every blend the example cannot tell apart from the best:

    p(w) ∝ exp(−D(w) / T)  on the simplex,

with ``D`` the mean squared point distance of the blend to the example and
``T`` :data:`TEMPERATURE` times ``D`` at the optimum — the example's noise
estimated as a regression's is, from what its best fit leaves.  A template's
own glyph, fitted exactly, stays that template; an example no blend follows
well averages over more.  Even a font with a near twin in the database
spreads, though (see :data:`TEMPERATURE`): that is why the temperature is low.

``D`` is quadratic, so the posterior is a Gaussian cut to the simplex.  It is
sampled by moving weight between two templates at a time (each move an exact
draw from its one-dimensional conditional, a truncated Gaussian), with many
chains side by side from the optimum; the sampler's seed is fixed, so an
estimate is a function of its example.
"""

from __future__ import annotations

import numpy as np

from fontsession.engine.blending.estimate import Gram

#: τ: the posterior's temperature in units of the optimum's D (0: the optimum itself).  The
#: largest tried that costs ``A`` nothing on both leave-out benches: leave one template out
#: (where a held-out font keeps its family's other weights, near twins) ``A`` 0.7051 →
#: 0.7052 at 0.05 but 0.7020 at 0.15; leave one family out (33 families, fonts from ``A``,
#: ``M``, ``F``, ``K`` alone) consistency 0.759 → 0.781, ``A`` 0.7005 → 0.7026, and at 0.15
#: 0.796 and 0.7006.  On the unseen corpus (66 fonts) 0.05 gives consistency 0.774 → 0.796
#: and ``A`` 0.6968 → 0.6949 (the oracle template: 0.6897); 0.15 gave 0.807 but ``A``
#: 0.6894, below the oracle.  Fonts with a near twin in the database lose most there (Noto
#: Sans, whose optimum is 0.42 Open Sans): one letter's posterior spreads over dozens of
#: templates, each a little, because a mixture of many fits one letter almost as well as
#: the right few.
TEMPERATURE = 0.05
#: Chains, and moves per chain (the second half of them is averaged).
CHAINS = 256
STEPS = 200
SEED = 20100614


def posterior_mean(
    gram: Gram,
    cols: np.ndarray,
    start: np.ndarray,
    temperature: float,
    *,
    chains: int = CHAINS,
    steps: int = STEPS,
    seed: int = SEED,
) -> np.ndarray:
    """E[w] under ``exp(−‖A w − b‖² / (m·temperature))`` on the simplex over ``cols``
    (``m`` the number of points: ‖·‖²/m is D), from chains that start at ``start``."""
    n = len(gram.h)
    cols = np.asarray(cols)
    k = len(cols)
    if temperature <= 0 or k < 2:
        return start
    G = gram.G[np.ix_(cols, cols)]
    h = gram.h[cols]
    scale = (gram.m / 2) * temperature  # energy = (wᵀGw − 2hᵀw) / scale
    rng = np.random.default_rng(seed)
    W = np.tile(np.asarray(start, dtype=np.float64)[cols], (chains, 1))
    R = W @ G - h  # (Gw − h) per chain
    diag = np.diag(G)
    rows = np.arange(chains)
    total = np.zeros(k)
    kept = 0
    for step in range(steps):
        i = rng.integers(0, k, chains)
        j = (i + rng.integers(1, k, chains)) % k
        q = np.maximum(diag[i] + diag[j] - 2.0 * G[i, j], 1e-12 * max(float(diag.max()), 1e-300))
        g = R[rows, i] - R[rows, j]
        mu = -g / q
        sd = np.sqrt(scale / (2.0 * q))
        lo, hi = -W[rows, i], W[rows, j]
        t = _truncated(mu, sd, lo, hi, rng.random(chains))
        W[rows, i] += t
        W[rows, j] -= t
        R += t[:, None] * (G[i] - G[j])
        if step >= steps // 2:
            total += W.sum(axis=0)
            kept += chains
    out = np.zeros(n)
    out[cols] = np.clip(total / kept, 0.0, None)
    return out / out.sum()


def _truncated(mu, sd, lo, hi, u):
    """Draws of N(mu, sd²) cut to [lo, hi] by the inverse CDF, on the side of the
    mean nearer the interval (so that a far tail does not round to one)."""
    a, b = (lo - mu) / sd, (hi - mu) / sd
    flip = a > 0  # the interval lies above the mean: mirror it
    a2 = np.where(flip, -b, a)
    b2 = np.where(flip, -a, b)
    from scipy.special import ndtr, ndtri  # imported when used (a tenth of a second or more)

    pa, pb = ndtr(a2), ndtr(b2)
    z = ndtri(np.clip(pa + u * (pb - pa), 1e-300, 1.0 - 1e-16))
    z = np.where(flip, -z, z)
    t = mu + sd * z
    ok = np.isfinite(t) & (pb - pa > 1e-300)
    t = np.where(ok, t, np.where(np.abs(lo - mu) < np.abs(hi - mu), lo, hi))
    return np.clip(t, lo, hi)
