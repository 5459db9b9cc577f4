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

#: A glyph that turns more than this many times as much as its templates (weighted) has a
#: blob: the bound the benchmarks count glyphs within, and the glyph overview flags beyond.
EXCESS_LIMIT = 1.15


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


def skins_turning(skins: np.ndarray, sizes, eps: float = 1e-6) -> np.ndarray:
    """(k,) :func:`glyph_turning` of ``k`` skins of one layout at once (``skins`` (k, N, 2),
    faces of ``sizes`` points): the outlines :func:`~.synthesis.contours_of` cuts from them,
    repeated points (closer than ``eps``) skipped, faces of fewer than three points ignored."""
    skins = np.asarray(skins, dtype=np.float64)
    k = skins.shape[0]
    out = np.zeros(k)
    start = 0
    for n in sizes:
        face = skins[:, start : start + n]
        start += n
        seg = np.roll(face, -1, axis=1) - face  # (k, n, 2)
        keep = np.linalg.norm(seg, axis=2) > eps
        # the previous kept segment of each segment, cyclically (the face read twice over)
        idx = np.where(np.concatenate([keep, keep], axis=1), np.arange(2 * n), -1)
        last = np.maximum.accumulate(idx, axis=1)[:, n - 1 : 2 * n - 1]  # last kept at or before j-1
        prev = np.take_along_axis(np.concatenate([seg, seg], axis=1), last[:, :, None].clip(0), axis=1)
        cross = prev[..., 0] * seg[..., 1] - prev[..., 1] * seg[..., 0]
        dot = (prev * seg).sum(axis=2)
        ang = np.abs(np.arctan2(cross, dot))
        ok = keep & (last >= 0) & (keep.sum(axis=1, keepdims=True) >= 3)
        out += np.where(ok, ang, 0.0).sum(axis=1)
    return out


def member_turning(stack, model: SkeletonModel, members) -> np.ndarray:
    """:func:`glyph_turning` of the members ``members`` (indices) of ``stack``, each its own glyph;
    computed for every member at once, the first time (it does not depend on the weights)."""
    turning = stack.facts.get("glyph_turning")
    if turning is None:
        from fontsession.engine.conversion.correspondence import layout

        turning = stack.facts["glyph_turning"] = skins_turning(stack.skins, layout(model).face_sizes())
    return turning[np.asarray(list(members), dtype=np.int64)]


def glyph_turning(contours) -> float:
    return float(sum(total_turning(c) for c in contours))


def excess_turning(
    ts, models: dict[str, tuple[SkeletonModel, ...]], glyph, weights: np.ndarray, min_weight: float = 1e-3
) -> float | None:
    """Turning of ``glyph``'s contours over the weighted mean of its templates' (None if unknown)."""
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
    ref = float(w[keep] @ member_turning(stack, model, keep)) / w[keep].sum()
    if ref <= 1e-9:
        return None
    return glyph_turning(glyph.contours) / ref
