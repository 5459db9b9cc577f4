"""Generating every character from the estimated weights (DESIGN §2.6).

For each character: pick the variant carrying the most skin weight, blend
its skins with ΩS and its skeletons with ΩT, transfer the blended skin onto
the blended skeleton, and cut the result back into contours.  Example
characters are not generated: they stay exactly as the user gave them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fontsession.engine.blending.estimate import Estimate
from fontsession.engine.blending.fairing import fair_many
from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.blending.transfer import transfer
from fontsession.engine.conversion.correspondence import layout
from fontsession.engine.conversion.skeleton_model import SkeletonModel


@dataclass(frozen=True)
class SynthGlyph:
    """A generated (or example) glyph in cap-height units."""

    char: str
    variant: str
    contours: tuple[np.ndarray, ...]  # closed polygons, outer CCW, holes CW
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
        loop = _dedupe(skin[start : start + size])
        if len(loop) >= 3:
            out.append(loop)
        start += size
    return tuple(out)


#: A generated glyph may turn at most this many times as much as its templates do (the bound
#: of the blob measure, engine.blending.blobs) ...
TURN_LIMIT = 1.15
#: ... else it is blended again with its weights (skin and skeleton) moved this far, one step
#: after the other, towards its heaviest template's: where the templates draw a glyph in
#: shapes that do not mix, it follows the one that carries the style.  () switches it off.
TOWARDS_MAIN = (0.5, 1.0)


def _edits(features) -> tuple:
    """``features`` as a tuple of skin edits: one edit, a sequence of them, or None."""
    if not features:
        return ()
    return tuple(e for e in features if e) if isinstance(features, (tuple, list)) else (features,)


def _edited(features, model: SkeletonModel, skin: np.ndarray, faired: bool) -> np.ndarray:
    """``skin`` with those of the edits ``features`` applied whose ``FAIRED`` is ``faired``: an
    edit that rescales the blend (:class:`.thickness.StrokeThickness`, ``FAIRED = True``) goes
    before fairing, which smooths what it leaves uneven; one that carries the examples' own
    shapes (:class:`.features.EndFeatures`) after it, so that fairing does not smooth them."""
    for e in _edits(features):
        if getattr(e, "FAIRED", False) == faired:
            skin = e.apply(model, skin)
    return skin


def _blend(stack, model: SkeletonModel, skin_w: np.ndarray, skel_w: np.ndarray, features=None):
    """Contours, advance and skeleton of the glyph blended with member weights ``skin_w`` (skin)
    and ``skel_w`` (skeleton), with the skin edits ``features`` (:func:`_edited`: the examples'
    stroke ends, :class:`.features.EndFeatures`; their stroke thickness,
    :class:`.thickness.StrokeThickness`) carried onto its own."""
    return _blend_many([(stack, model, skin_w, skel_w)], features)[0]


def _blend_many(jobs, features=None) -> list[tuple]:
    """:func:`_blend` of several ``(stack, model, skin weights, skeleton weights)`` at once, each
    exactly as alone (their fairing runs as one, :func:`.fairing.fair_many`)."""
    skins = [np.tensordot(skin_w, stack.skins, axes=1) for stack, _, skin_w, _ in jobs]
    skins = [_edited(features, model, skin, True) for skin, (_, model, _, _) in zip(skins, jobs, strict=True)]
    if FAIR:
        skins = fair_many(
            [
                (skin, stack, skin_w, layout(model).face_sizes())
                for skin, (stack, model, skin_w, _) in zip(skins, jobs, strict=True)
            ]
        )
    out = []
    for skin, (stack, model, skin_w, skel_w) in zip(skins, jobs, strict=True):
        skin = _edited(features, model, skin, False)
        own = np.tensordot(skin_w, stack.skeletons, axes=1)
        target = np.tensordot(skel_w, stack.skeletons, axes=1)
        moved = transfer(model, skin, own, target)
        # The outline now sits where the ΩT skeleton puts it; so does the advance.
        out.append((contours_of(model, moved), float(skel_w @ stack.advances), target))
    return out


def synthesize_char(
    ts: TemplateSet, models: dict[str, tuple[SkeletonModel, ...]], char: str, est: Estimate, features=None
) -> SynthGlyph | None:
    return _synthesize_many(ts, models, [char], est, features)[char]


def _synthesize_many(
    ts: TemplateSet, models: dict[str, tuple[SkeletonModel, ...]], chars, est: Estimate, features=None
) -> dict[str, SynthGlyph | None]:
    """Every one of ``chars`` (each with a skeleton model) blended, each exactly as alone: the
    blends of one round — the plain blend, each step towards the heaviest template, the
    examples' stroke ends — are made together."""
    from fontsession.engine.blending.blobs import glyph_turning, member_turning

    out: dict[str, SynthGlyph | None] = {}
    todo = {}  # char -> [stack, model, skin_w0, skel_w0, skin_w, skel_w, (contours, advance, target)]
    for char in chars:
        stack = ts.pick_variant(char, est.skin_weights)
        if stack is None:
            out[char] = None
            continue
        model = next(m for m in models[char] if m.variant == stack.variant)
        skin_w0 = stack.member_weights(est.skin_weights)
        skel_w0 = stack.member_weights(est.skeleton_weights)
        todo[char] = [stack, model, skin_w0, skel_w0, skin_w0, skel_w0, None]

    def blend(group, with_features=None):
        done = _blend_many([(g[0], g[1], g[4], g[5]) for g in group], with_features)
        for g, result in zip(group, done, strict=True):
            g[6] = result

    blend(list(todo.values()))
    if TOWARDS_MAIN:
        going = []
        for g in todo.values():
            stack, model, skin_w0 = g[0], g[1], g[2]
            used = np.flatnonzero(skin_w0 > 0)
            main = np.zeros(len(skin_w0))
            main[int(np.argmax(skin_w0))] = 1.0
            going.append((g, used, member_turning(stack, model, used), main))
        for t in TOWARDS_MAIN:
            over = []
            for g, used, turns, main in going:
                ref = float(g[4][used] @ turns)
                if ref <= 1e-9 or glyph_turning(g[6][0]) <= TURN_LIMIT * ref:
                    continue
                g[4] = (1.0 - t) * g[2] + t * main
                # the skeleton too: Lora's skin carried onto Roboto Black's skeleton turns more than
                # either (moving the skin alone leaves 11 of 197 corpus generations over the bound)
                g[5] = (1.0 - t) * g[3] + t * main
                over.append((g, used, turns, main))
            if not over:
                break
            blend([g for g, *_ in over])
            going = over
    if _edits(features):
        # the examples' stroke ends go onto the blend the turning limit settled on: they are
        # the example's design, not a blend of shapes that do not mix
        blend(list(todo.values()), features)
    for char, g in todo.items():
        contours, advance, target = g[6]
        out[char] = SynthGlyph(char, g[0].variant, contours, advance, False, target)
    return out


def synthesize(
    ts: TemplateSet, models: dict[str, tuple[SkeletonModel, ...]], chars: str, est: Estimate, features=None
) -> tuple[dict[str, SynthGlyph], list[str]]:
    out: dict[str, SynthGlyph] = {}
    failed: list[str] = []
    if est.adjustments:
        from fontsession.engine.blending.adjust import apply_glyph

        x_height = float(est.skin_weights @ ts.metrics[:, 2])
    made = _synthesize_many(ts, models, [ch for ch in chars if ch in models], est, features)
    for ch in chars:
        g = made.get(ch)
        if g is None:
            failed.append(ch)
        else:
            out[ch] = apply_glyph(g, est.adjustments, x_height) if est.adjustments else g
    return out, failed
