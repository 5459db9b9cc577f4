"""Serifs or none: the structural class a blend stays in.

A blend across the split grows what neither side has — half serifs that
turn into knots, hooks on a sans's ``F T f J`` — while a linear blend within
one class keeps its features at matching positions.  So the templates are
split by their catalog tags (serif or slab: with serifs; the rest: without)
and the examples say which side they are on, from their own outlines:

a serif adds corners — each stroke end turns through its bracket, foot and
back — so a glyph with serifs turns more than the same glyph without.  For
each example, its total absolute turning (:func:`blobs.glyph_turning`, on
the converted skin, so every glyph is sampled alike) is placed between the
median turning of the templates of either class that have its variant, on a
log scale: −½ at the median of the sans, +½ at the median of the serifs.
The examples' scores, each clipped to ±1 so that one glyph whose variant
turns unlike its class cannot outvote the rest, are averaged, each weighed
by how far apart its two medians are (in log turning): by how much serifs
change that letter's turning.  An ``A``, ``K`` or ``M`` gains 0.5–0.8 from
serifs; a ``g`` or an ``e`` has no stem ends to put them on and its two
classes lie 0.01–0.05 apart, so its score — the distance from their middle
in units of that gap — is noise magnified, and with an equal vote one
``g`` pulled the mean of an ``A K M g`` under the decisive line.  The blend
keeps to one class when the mean is clearly on one side
(:data:`DECISIVE`) and the blend of that class fits the examples better
than the other class's, and may use every template when not (a hand-drawn
letter, a display face between the two).
"""

from __future__ import annotations

import numpy as np

from fontsession.engine.blending.blobs import glyph_turning, member_turning
from fontsession.engine.blending.morph import TemplateSet
from fontsession.engine.blending.synthesis import contours_of
from fontsession.engine.conversion.skeleton_model import SkeletonModel

#: A mean score at least this far from 0 (half-way between the split and a
#: class's median) decides the class.
DECISIVE = 0.25


def serif_templates(ts: TemplateSet) -> np.ndarray | None:
    """(n,) bool: templates tagged serif or slab; None when no template has tags."""
    if not ts.n or not ts.tags or not any(ts.tags):
        return None
    return np.array([bool({"serif", "slab"} & set(t)) for t in ts.tags])


def _turnings(ts: TemplateSet, model: SkeletonModel, char: str, variant: str) -> np.ndarray | None:
    """Total turning of every member of a stack's skin (cached on the stack)."""
    stack = ts.stack(char, variant)
    return None if stack is None else member_turning(stack, model, range(len(stack.members)))


def serif_score(ts: TemplateSet, examples: list[tuple[SkeletonModel, object]]) -> float | None:
    """Mean clipped score of the examples (``(model, GlyphModel)`` pairs), each weighed by the
    gap between its classes' median log turning: > 0 on the serifs' side, < 0 on the sans';
    None when no example can be placed."""
    serif = serif_templates(ts)
    if serif is None:
        return None
    scores, gaps = [], []
    for model, gm in examples:
        t = _turnings(ts, model, gm.char, gm.variant)
        stack = ts.stack(gm.char, gm.variant)
        if t is None or stack is None:
            continue
        side = serif[stack.members]
        if not side.any() or side.all():
            continue
        with_serifs, without = np.log(np.median(t[side])), np.log(np.median(t[~side]))
        own = glyph_turning(contours_of(model, gm.skin))
        if abs(with_serifs - without) < 1e-9 or own <= 0:
            continue
        x = (np.log(own) - 0.5 * (with_serifs + without)) / (with_serifs - without)
        scores.append(float(np.clip(x, -1.0, 1.0)))
        gaps.append(abs(with_serifs - without))
    return float(np.average(scores, weights=gaps)) if scores else None


def structural_mask(
    ts: TemplateSet,
    examples: list[tuple[SkeletonModel, object]],
    allowed: np.ndarray | None = None,
    fit=None,
    min_templates: int = 3,
) -> np.ndarray | None:
    """The templates of the examples' class within ``allowed`` (None: all).

    ``allowed`` comes back unchanged when the examples' outlines do not
    decide (:func:`serif_score`), when the class is empty there, or when
    ``fit`` (a mask → penalty of the best blend within it) says the other
    class's blend matches the examples better: turning alone cannot tell a
    rough hand-drawn stroke from a serif, a blend's fit alone prefers
    whichever class has the examples' variants, and where they disagree the
    blend keeps every template.  With fewer than ``min_templates`` on the
    other side there is no blend to compare with, and the outlines decide.
    """
    score = serif_score(ts, examples)
    if score is None or abs(score) < DECISIVE:
        return allowed
    serif = serif_templates(ts)
    base = np.ones(ts.n, dtype=bool) if allowed is None else np.asarray(allowed, dtype=bool)
    want, other = (base & serif, base & ~serif) if score > 0 else (base & ~serif, base & serif)
    if not want.any():
        return allowed
    if fit is not None and want.sum() >= min_templates and other.sum() >= min_templates and fit(other) < fit(want):
        return allowed
    return want
