"""Generating every character from the estimated weights (DESIGN §2.6).

For each character: pick the variant carrying the most skin weight, blend
its skins with ΩS and its skeletons with ΩT, transfer the blended skin onto
the blended skeleton, and cut the result back into contours.  Example
characters are not generated: they stay exactly as the user gave them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.blending.estimate import Estimate
from fontsession.engine.blending.fairing import fair
from fontsession.engine.blending.morph import TemplateSet, blend_advance, blend_skeleton, blend_skin
from fontsession.engine.conversion.skeleton_model import SkeletonModel
from fontsession.engine.blending.transfer import transfer


@dataclass(frozen=True)
class SynthGlyph:
    """A generated (or example) glyph in cap-height units."""

    char: str
    variant: str
    contours: tuple[np.ndarray, ...]     # closed polygons, outer CCW, holes CW
    advance: float
    example: bool = False
    skeleton: np.ndarray | None = None

    def draw(self, pen) -> None:
        """Replay the contours into any fontTools pen (cap-height units)."""
        for c in self.contours:
            pen.moveTo(tuple(map(float, c[0])))
            for p in c[1:]:
                pen.lineTo(tuple(map(float, p)))
            pen.closePath()


#: Fair the blend where it turns more than its templates (engine.blending.fairing).
FAIR = True


def _dedupe(loop: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """Drop consecutive repeats (empty corners resample to one point)."""
    keep = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1) > eps
    if not keep.any():
        return loop[:1]
    return loop[keep]


def contours_of(model: SkeletonModel, skin: np.ndarray) -> tuple[np.ndarray, ...]:
    out, start = [], 0
    for size in layout(model).face_sizes():
        loop = _dedupe(skin[start:start + size])
        if len(loop) >= 3:
            out.append(loop)
        start += size
    return tuple(out)


def synthesize_char(ts: TemplateSet, models: dict[str, tuple[SkeletonModel, ...]], char: str,
                    est: Estimate) -> SynthGlyph | None:
    stack = ts.pick_variant(char, est.skin_weights)
    if stack is None:
        return None
    model = next(m for m in models[char] if m.variant == stack.variant)
    skin = blend_skin(stack, est.skin_weights)
    if FAIR:
        skin = fair(skin, stack, stack.member_weights(est.skin_weights), layout(model).face_sizes())
    own = blend_skeleton(stack, est.skin_weights)
    target = blend_skeleton(stack, est.skeleton_weights)
    moved = transfer(model, skin, own, target)
    # The outline now sits where the ΩT skeleton puts it; so does the advance.
    advance = blend_advance(stack, est.skeleton_weights)
    return SynthGlyph(char, stack.variant, contours_of(model, moved), advance, False, target)


def synthesize(ts: TemplateSet, models: dict[str, tuple[SkeletonModel, ...]], chars: str,
               est: Estimate) -> tuple[dict[str, SynthGlyph], list[str]]:
    out: dict[str, SynthGlyph] = {}
    failed: list[str] = []
    if est.adjustments:
        from fontsession.engine.blending.adjust import apply_glyph

        x_height = float(est.skin_weights @ ts.metrics[:, 2])
    for ch in chars:
        if ch not in models:
            failed.append(ch)
            continue
        g = synthesize_char(ts, models, ch, est)
        if g is None:
            failed.append(ch)
        else:
            out[ch] = apply_glyph(g, est.adjustments, x_height) if est.adjustments else g
    return out, failed
