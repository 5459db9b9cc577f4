"""What a blend adds that none of its templates has (DESIGN §6, "Blobs").

A knot on a serif, a notch in a hook, a lump at a junction: each makes the
outline turn more than it needs to.  The *excess turning* of a generated
glyph is the total absolute turning of its contours over the weighted mean
of the total absolute turning of the templates it was blended from (the
members of its variant, with the weights that blended its skin).  A clean
blend of clean templates turns about as much as they do (≈ 1.0); a loop
adds a full turn (2π) to a glyph that turns a few times in all.
"""

from __future__ import annotations

import numpy as np

from fontsession.engine.conversion.skeleton_model import SkeletonModel


def total_turning(loop: np.ndarray, eps: float = 1e-9) -> float:
    """Σ |exterior angle| of a closed polygon (radians); repeated points are skipped."""
    p = np.asarray(loop, dtype=np.float64).reshape(-1, 2)
    seg = np.roll(p, -1, axis=0) - p
    keep = np.linalg.norm(seg, axis=1) > eps
    seg = seg[keep]
    if len(seg) < 3:
        return 0.0
    nxt = np.roll(seg, -1, axis=0)
    cross = seg[:, 0] * nxt[:, 1] - seg[:, 1] * nxt[:, 0]
    dot = (seg * nxt).sum(axis=1)
    return float(np.abs(np.arctan2(cross, dot)).sum())


def glyph_turning(contours) -> float:
    return float(sum(total_turning(c) for c in contours))


def excess_turning(ts, models: dict[str, tuple[SkeletonModel, ...]], glyph, weights: np.ndarray,
                   min_weight: float = 1e-3) -> float | None:
    """Turning of ``glyph``'s contours over the weighted mean of its templates' (None if unknown)."""
    from fontsession.engine.blending.synthesis import contours_of

    stack = ts.stack(glyph.char, glyph.variant)
    if stack is None or glyph.char not in models:
        return None
    model = next((m for m in models[glyph.char] if m.variant == glyph.variant), None)
    if model is None:
        return None
    w = stack.member_weights(weights)
    keep = np.flatnonzero(w > min_weight)
    if len(keep) == 0:
        return None
    ref = sum(w[k] * glyph_turning(contours_of(model, stack.skins[k])) for k in keep) / w[keep].sum()
    if ref <= 1e-9:
        return None
    return glyph_turning(glyph.contours) / ref
